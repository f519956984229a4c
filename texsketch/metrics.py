r"""Automatic metrics: offline proxies of the user study's five criteria (§4).

The study rates color consistency, aesthetics, semantic correctness, sketch fidelity and
artifact level. Without raters, ablations still need numbers; these are measurable
stand-ins, each computed from the input sketch, an output image and the sketch's regions
(segment the *input*, so other methods' outputs are measured on the same partition):

=====================  ===================================================  ============
metric                 what it measures                                     better
=====================  ===================================================  ============
``ink_kept``           fraction of input ink pixels still dark              higher
``edge_f``             edge F-measure, input lines vs output edges (±tol)   higher
``bleeding``           boundary-band pixels coloured like the neighbour     lower*
``holes``              region area in paper-white holes (≥ ``min_hole``)    lower
``coverage``           fraction of region area coloured (not paper)         higher
``colorfulness``       Hasler & Süsstrunk (2003) M3                         (style)
``contrast``           median CIEDE2000 between adjacent regions            higher
``texture_grain``      within-region luminance energy, fine scale           (style)
``texture_stroke``     within-region luminance energy, stroke scale         (style)
=====================  ===================================================  ============

\* watercolor bleeds on purpose: compare bleeding within a style, not across styles.
``style_diversity`` compares the style variants of one sketch (Gram matrices of Gabor
responses). ``summarize`` gives a mean and a 95 % bootstrap interval per group.

Images are ``(H, W, 3) uint8`` RGB (or float in [0, 1]); sketches ``(H, W)`` float in
[0, 1] with 1 = paper white; a pixel is ink where the sketch is below ``ink`` (0.5).
"""

from __future__ import annotations

import csv
import hashlib
import io
import math
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

import cv2
import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy import ndimage as ndi
from scipy.stats import bootstrap
from skimage.color import deltaE_ciede2000, rgb2lab
from skimage.feature import canny
from skimage.filters import gabor_kernel

from .errors import InputError
from .io import load_sketch, read_image, write_text
from .segmentation import Regions, segment

__all__ = [
    "METRICS",
    "HIGHER_IS_BETTER",
    "ink_kept",
    "edge_f_measure",
    "bleeding",
    "white_holes",
    "coverage",
    "colorfulness",
    "adjacent_contrast",
    "texture_energy",
    "texture_statistics",
    "gram_distance",
    "style_diversity",
    "evaluate",
    "summarize",
    "bootstrap_ci",
    "summary_table",
    "load_output",
    "write_csv",
]

#: The per-image metrics :func:`evaluate` returns, in report order.
METRICS = ("ink_kept", "edge_f", "edge_precision", "edge_recall", "bleeding", "holes",
           "coverage", "colorfulness", "contrast", "texture_grain", "texture_stroke")
#: Direction of each metric (None: a property of the style, neither better nor worse).
HIGHER_IS_BETTER = {"ink_kept": True, "edge_f": True, "edge_precision": True,
                    "edge_recall": True, "bleeding": False, "holes": False, "coverage": True,
                    "colorfulness": None, "contrast": True, "texture_grain": None,
                    "texture_stroke": None}
#: Band-pass scales (σ_fine, σ_coarse) in px of the texture energies: paper grain / tooth
#: (periods ≈ 3–8 px) and strokes / stipples (≈ 8–25 px).
TEXTURE_SCALES = {"grain": (0.7, 2.0), "stroke": (2.0, 6.0)}
#: CIELAB of paper white, the reference of uncoloured pixels.
_WHITE_LAB = np.array([100.0, 0.0, 0.0])

#: An input partition: a :class:`~texsketch.segmentation.Regions` or an integer label map.
RegionsLike = Regions | ArrayLike
FloatArray = NDArray[np.float64]


# inputs ----------------------------------------------------------------------------------
def _rgb01(image: ArrayLike, name: str = "image") -> FloatArray:
    a = np.asarray(image)
    if a.ndim != 3 or a.shape[2] not in (3, 4):
        raise InputError(f"{name}: expected an (H, W, 3) RGB image, got shape {a.shape}")
    a = a[..., :3]
    if a.dtype == np.uint8:
        return a.astype(np.float64) / 255.0
    if a.dtype == np.uint16:
        return a.astype(np.float64) / 65535.0
    a = np.asarray(a, np.float64)
    if not np.isfinite(a).all():
        raise InputError(f"{name}: contains NaN or infinite values")
    return np.clip(a, 0.0, 1.0)


def _gray01(sketch: ArrayLike, shape: tuple[int, ...], name: str = "sketch") -> FloatArray:
    s = np.asarray(sketch, np.float64)
    if s.ndim == 3:  # an RGB sketch: its luminance
        s = s[..., :3] @ np.array([0.299, 0.587, 0.114])
    if s.shape != tuple(shape):
        raise InputError(f"{name}: shape {s.shape} does not match the image {tuple(shape)}")
    if np.asarray(sketch).dtype == np.uint8:
        s = s / 255.0
    return s


def _labels(regions: RegionsLike, shape: tuple[int, ...]) -> NDArray[np.int32]:
    lab = np.asarray(getattr(regions, "labels", regions))
    if lab.shape != tuple(shape):
        raise InputError(f"regions: shape {lab.shape} does not match the image {tuple(shape)}")
    if not np.issubdtype(lab.dtype, np.integer):
        raise InputError(f"regions: expected an integer label map, got dtype {lab.dtype}")
    return lab.astype(np.int32)


_LAB_CACHE: dict[tuple[tuple[int, ...], bytes], FloatArray] = {}


def _lab(rgb01: FloatArray) -> FloatArray:
    """CIELAB of an RGB image; the last image's result is kept.

    :func:`evaluate` asks for the same image's Lab in several metrics.
    """
    key = (rgb01.shape, hashlib.blake2b(np.ascontiguousarray(rgb01).tobytes(),
                                        digest_size=16).digest())
    if key not in _LAB_CACHE:
        _LAB_CACHE.clear()
        _LAB_CACHE[key] = rgb2lab(rgb01)
        _LAB_CACHE[key].setflags(write=False)
    return _LAB_CACHE[key]


def _ink(sketch: FloatArray, ink: float, grow: int = 0) -> NDArray[np.bool_]:
    m = sketch < ink
    if grow:
        m = ndi.binary_dilation(m, iterations=grow)
    return m


def _luma(rgb01: FloatArray) -> FloatArray:
    """Rec. 601 luma in [0, 1]."""
    return rgb01 @ np.array([0.299, 0.587, 0.114])


def _region_refs(lab: FloatArray, labels: NDArray[np.int32],
                 keep: NDArray[np.bool_]) -> dict[int, FloatArray]:
    """Median CIELAB colour of each region over its ``keep`` pixels (all pixels if none)."""
    refs = {}
    for i, sl in enumerate(ndi.find_objects(labels), start=1):
        if sl is None:
            continue
        own = labels[sl] == i
        sel = own & keep[sl]
        if not sel.any():
            sel = own
        refs[i] = np.median(lab[sl][sel], axis=0)
    return refs


def _de(a: ArrayLike, b: ArrayLike) -> FloatArray:
    return np.asarray(deltaE_ciede2000(a, b), np.float64)


# sketch fidelity -----------------------------------------------------------------------
def ink_kept(sketch: ArrayLike, image: ArrayLike, *, ink: float = 0.5) -> float:
    """Fraction of the input's ink pixels whose output luma is still dark.

    A pixel is ink where the sketch is below ``ink``; it is kept where the output's
    Rec. 601 luma is below ``ink`` too. 1.0 when every line survives (the §3.5
    compositing multiplies the lines back), 0.0 when the output paints over all of them.

    Parameters
    ----------
    sketch : (H, W) array_like
        The input sketch, float in [0, 1] (1 = paper) or ``uint8``.
    image : (H, W, 3) array_like
        The output, ``uint8`` RGB or float in [0, 1].
    ink : float, optional
        The ink threshold on both sides.

    Returns
    -------
    float
        The kept fraction in [0, 1]; NaN for a sketch without ink.

    References
    ----------
    .. [1] TexSketch, §3.5 "Compositing and Post-Processing" (the lines overlaid on
       the composite) and §4 (the sketch-fidelity criterion of the user study).

    Examples
    --------
    >>> sk = np.ones((8, 8)); sk[4, :] = 0
    >>> out = np.full((8, 8, 3), 255, np.uint8); out[4, :4] = 0
    >>> ink_kept(sk, out)
    0.5
    """
    rgb = _rgb01(image)
    s = _gray01(sketch, rgb.shape[:2])
    m = s < ink
    if not m.any():
        return math.nan
    return float(np.mean(_luma(rgb)[m] < ink))


def edge_f_measure(sketch: ArrayLike, image: ArrayLike, *, tolerance: float = 2.0,
                   sigma: float = 1.0) -> dict[str, float]:
    """Edge F-measure between the input's lines and the output's edges.

    Canny edges (σ = ``sigma``) of the sketch and of the output's luma are matched with a
    distance ``tolerance`` in px (the usual boundary-benchmark relaxation [2]_):
    precision = output edges within the tolerance of an input edge, recall = input edges
    within the tolerance of an output edge, F = 2PR / (P + R). Recall is the fidelity of
    the lines; precision falls with edges the input does not have (texture, bleeding).

    Parameters
    ----------
    sketch : (H, W) array_like
        The input sketch, float in [0, 1] (1 = paper) or ``uint8``.
    image : (H, W, 3) array_like
        The output, ``uint8`` RGB or float in [0, 1].
    tolerance : float, optional
        Largest distance in px between matched edge pixels (finite, ≥ 0).
    sigma : float, optional
        Gaussian σ of the Canny detector [1]_, in px.

    Returns
    -------
    dict of str to float
        ``{"f": F, "precision": P, "recall": R}``; all NaN when the sketch has no edges,
        P = 1 when the output has none.

    Raises
    ------
    InputError
        A negative or non-finite ``tolerance``, or images of different sizes.

    References
    ----------
    .. [1] J. Canny, "A computational approach to edge detection", IEEE TPAMI 8(6),
       679–698, 1986.
    .. [2] D. R. Martin, C. C. Fowlkes and J. Malik, "Learning to detect natural image
       boundaries using local brightness, color, and texture cues", IEEE TPAMI 26(5),
       530–549, 2004 (the BSDS boundary benchmark).

    Examples
    --------
    A square drawn in ink, reproduced exactly, then not at all:

    >>> sk = np.ones((32, 32)); sk[8:24, 8:24] = 0
    >>> same = np.repeat((sk * 255).astype(np.uint8)[..., None], 3, axis=2)
    >>> edge_f_measure(sk, same)
    {'f': 1.0, 'precision': 1.0, 'recall': 1.0}
    >>> edge_f_measure(sk, np.full((32, 32, 3), 255, np.uint8))
    {'f': 0.0, 'precision': 1.0, 'recall': 0.0}
    """
    if not (tolerance >= 0 and math.isfinite(tolerance)):
        raise InputError(f"tolerance: expected a finite number ≥ 0, got {tolerance!r}")
    rgb = _rgb01(image)
    s = _gray01(sketch, rgb.shape[:2])
    e_in = canny(s, sigma=sigma)
    e_out = canny(_luma(rgb), sigma=sigma)
    if not e_in.any():
        return {"f": math.nan, "precision": math.nan, "recall": math.nan}
    d_in = ndi.distance_transform_edt(~e_in)
    d_out = ndi.distance_transform_edt(~e_out) if e_out.any() else np.full(s.shape, np.inf)
    p = float(np.mean(d_in[e_out] <= tolerance)) if e_out.any() else 1.0
    r = float(np.mean(d_out[e_in] <= tolerance))
    f = 0.0 if p + r == 0 else 2 * p * r / (p + r)
    return {"f": f, "precision": p, "recall": r}


# bleeding and artifacts ----------------------------------------------------------------
def _other_side(labels: NDArray[np.int32]
                ) -> tuple[NDArray[np.int64], FloatArray] | tuple[None, None]:
    """For every pixel, the label across the nearest region boundary and its distance.

    Boundaries are the 4-neighbour label changes; the distance is in px.
    """
    lab = labels
    other = np.full(lab.shape, -1, np.int64)
    edge = np.zeros(lab.shape, bool)
    for axis in (0, 1):
        for shift in (1, -1):
            nb = np.roll(lab, shift, axis=axis)
            # no wrap-around across the image border
            idx = [slice(None)] * 2
            idx[axis] = slice(0, 1) if shift == 1 else slice(-1, None)
            nb[tuple(idx)] = lab[tuple(idx)]
            diff = nb != lab
            edge |= diff
            other = np.where(diff, np.maximum(other, nb), other)
    if not edge.any():
        return None, None
    dist, (iy, ix) = ndi.distance_transform_edt(~edge, return_indices=True)
    lab_b, oth_b = lab[iy, ix], other[iy, ix]
    across = np.where(lab_b != lab, lab_b, oth_b)
    return across, dist


def bleeding(sketch: ArrayLike, image: ArrayLike, regions: RegionsLike, *,
             reach: float = 6.0, tolerance: float = 10.0, ink: float = 0.5) -> float:
    """Fraction of the pixels near region boundaries coloured like the region across.

    Every region's reference colour is its median CIELAB colour away from the boundaries
    (paper white for pixels outside every region). A pixel within ``reach`` px of a
    boundary (ink pixels excluded) *bleeds* when its CIEDE2000 difference [1]_ to its own
    reference exceeds ``tolerance`` and it is closer to the reference of the region on the
    other side of the nearest boundary. 0 for a clean fill; watercolor bleeds on purpose.

    Parameters
    ----------
    sketch : (H, W) array_like
        The input sketch, float in [0, 1] (1 = paper) or ``uint8``.
    image : (H, W, 3) array_like
        The output, ``uint8`` RGB or float in [0, 1].
    regions : Regions or (H, W) array_like of int
        The segmentation of the input (0 = no region).
    reach : float, optional
        Width in px of the band on either side of a boundary that is tested.
    tolerance : float, optional
        CIEDE2000 difference to the own reference below which a pixel never bleeds.
    ink : float, optional
        The ink threshold; ink pixels and their 1-px neighbours are not tested.

    Returns
    -------
    float
        The bled fraction of the band in [0, 1]; NaN when there are no boundary pixels.

    References
    ----------
    .. [1] G. Sharma, W. Wu and E. N. Dalal, "The CIEDE2000 color-difference formula:
       implementation notes, supplementary test data, and mathematical observations",
       Color Research & Application 30(1), 21–30, 2005.
    .. [2] TexSketch, §4: the artifact-level criterion of the user study (colour
       bleeding).

    Examples
    --------
    Red and blue halves; the red runs 4 columns into the blue. The band is the 14
    columns within 6 px of the two boundary columns, 4 of them bleed:

    >>> lab = np.ones((32, 32), np.int32); lab[:, 16:] = 2
    >>> img = np.zeros((32, 32, 3), np.uint8); img[:, :16, 0] = 255; img[:, 16:, 2] = 255
    >>> bleeding(np.ones((32, 32)), img, lab)
    0.0
    >>> img[:, 16:20] = (255, 0, 0)
    >>> round(bleeding(np.ones((32, 32)), img, lab), 4), round(4 / 14, 4)
    (0.2857, 0.2857)
    """
    rgb = _rgb01(image)
    s = _gray01(sketch, rgb.shape[:2])
    labels = _labels(regions, rgb.shape[:2])
    across, dist = _other_side(labels)
    if across is None or dist is None:
        return math.nan
    lab = _lab(rgb)
    line = _ink(s, ink, grow=1)
    refs = _region_refs(lab, labels, (dist > reach) & ~line)
    band = (dist <= reach) & ~line & (across >= 0)
    if not band.any():
        return math.nan
    table = np.zeros((int(labels.max()) + 1, 3))
    table[0] = _WHITE_LAB
    for i, v in refs.items():
        table[i] = v
    px = lab[band]
    own = table[labels[band]]
    oth = table[across[band]]
    d_own, d_oth = _de(px, own), _de(px, oth)
    return float(np.mean((d_own > tolerance) & (d_oth < d_own)))


def _paper_like(lab: FloatArray, tolerance: float) -> NDArray[np.bool_]:
    """CIEDE2000 to paper white ≤ ``tolerance``.

    Only light pixels can be that close (ΔE00 ≥ |ΔL*| / S_L with S_L ≤ 1.7 near
    L* = 100), so only they are measured.
    """
    out = np.zeros(lab.shape[:-1], bool)
    light = lab[..., 0] >= 100.0 - 1.8 * tolerance
    if light.any():
        sub = lab[light]
        out[light] = _de(sub, np.broadcast_to(_WHITE_LAB, sub.shape)) <= tolerance
    return out


def white_holes(sketch: ArrayLike, image: ArrayLike, regions: RegionsLike, *,
                min_hole: int = 9, tolerance: float = 5.0, ink: float = 0.5) -> float:
    """Fraction of the area of coloured regions lying in paper-white holes.

    A hole is a connected set (8-connectivity) of at least ``min_hole`` non-ink pixels of a
    region whose colour is within ``tolerance`` (CIEDE2000 [1]_) of paper white, in a
    region whose own reference colour is not. Isolated light specks (grain) are not holes.

    Parameters
    ----------
    sketch : (H, W) array_like
        The input sketch, float in [0, 1] (1 = paper) or ``uint8``.
    image : (H, W, 3) array_like
        The output, ``uint8`` RGB or float in [0, 1].
    regions : Regions or (H, W) array_like of int
        The segmentation of the input (0 = no region).
    min_hole : int, optional
        Smallest hole in px.
    tolerance : float, optional
        CIEDE2000 difference to paper white below which a pixel counts as paper.
    ink : float, optional
        The ink threshold; ink pixels and their 1-px neighbours are not measured.

    Returns
    -------
    float
        The hole fraction in [0, 1]; NaN when no region is coloured.

    References
    ----------
    .. [1] G. Sharma, W. Wu and E. N. Dalal, "The CIEDE2000 color-difference formula:
       implementation notes, supplementary test data, and mathematical observations",
       Color Research & Application 30(1), 21–30, 2005.
    .. [2] TexSketch, §4: the artifact-level criterion of the user study.

    Examples
    --------
    A red region with a 10 × 10 white hole and a 2 × 2 white speck (grain, not a hole):

    >>> img = np.zeros((32, 32, 3), np.uint8); img[..., 0] = 255
    >>> img[4:14, 4:14] = 255; img[20:22, 20:22] = 255
    >>> white_holes(np.ones((32, 32)), img, np.ones((32, 32), np.int32)), 100 / 32**2
    (0.09765625, 0.09765625)
    """
    rgb = _rgb01(image)
    s = _gray01(sketch, rgb.shape[:2])
    labels = _labels(regions, rgb.shape[:2])
    lab = _lab(rgb)
    line = _ink(s, ink, grow=1)
    inside = (labels > 0) & ~line
    refs = _region_refs(lab, labels, inside)
    colored = [i for i, v in refs.items() if _de(v, _WHITE_LAB) > tolerance]
    area = inside & np.isin(labels, colored)
    if not area.any():
        return math.nan
    white = area & _paper_like(lab, tolerance)
    comp, n = ndi.label(white, structure=np.ones((3, 3)))
    if n == 0:
        return 0.0
    sizes = np.bincount(comp.ravel())
    sizes[0] = 0
    return float(sizes[sizes >= min_hole].sum() / area.sum())


def coverage(sketch: ArrayLike, image: ArrayLike, regions: RegionsLike, *,
             tolerance: float = 5.0, ink: float = 0.5) -> float:
    """Fraction of the region area (ink excluded) whose colour is not paper white.

    A pixel is coloured when its CIEDE2000 difference [1]_ to paper white exceeds
    ``tolerance``. 1.0 = every region pixel coloured.

    Parameters
    ----------
    sketch : (H, W) array_like
        The input sketch, float in [0, 1] (1 = paper) or ``uint8``.
    image : (H, W, 3) array_like
        The output, ``uint8`` RGB or float in [0, 1].
    regions : Regions or (H, W) array_like of int
        The segmentation of the input (0 = no region).
    tolerance : float, optional
        CIEDE2000 difference to paper white below which a pixel counts as paper.
    ink : float, optional
        The ink threshold; ink pixels and their 1-px neighbours are not measured.

    Returns
    -------
    float
        The coloured fraction in [0, 1]; NaN without region pixels.

    References
    ----------
    .. [1] G. Sharma, W. Wu and E. N. Dalal, "The CIEDE2000 color-difference formula:
       implementation notes, supplementary test data, and mathematical observations",
       Color Research & Application 30(1), 21–30, 2005.

    Examples
    --------
    Two regions, one green, one left white:

    >>> lab = np.ones((16, 16), np.int32); lab[:, 8:] = 2
    >>> img = np.full((16, 16, 3), 255, np.uint8); img[:, :8] = (0, 255, 0)
    >>> coverage(np.ones((16, 16)), img, lab)
    0.5
    """
    rgb = _rgb01(image)
    s = _gray01(sketch, rgb.shape[:2])
    labels = _labels(regions, rgb.shape[:2])
    inside = (labels > 0) & ~_ink(s, ink, grow=1)
    if not inside.any():
        return math.nan
    return float(1.0 - np.mean(_paper_like(_lab(rgb[inside][None]), tolerance)))


# color -----------------------------------------------------------------------------------
def colorfulness(image: ArrayLike) -> float:
    """Hasler & Süsstrunk's colourfulness M3 on the 0–255 scale.

    rg = R − G, yb = ½(R + G) − B; M = √(σ_rg² + σ_yb²) + 0.3·√(μ_rg² + μ_yb²) [1]_.
    0 for any gray image; 0.3·√(255² + 127.5²) ≈ 85.5 for flat pure red.

    Parameters
    ----------
    image : (H, W, 3) array_like
        An RGB image, ``uint8`` or float in [0, 1].

    Returns
    -------
    float
        The colourfulness M3, ≥ 0.

    References
    ----------
    .. [1] D. Hasler and S. Süsstrunk, "Measuring colourfulness in natural images",
       Proc. SPIE 5007, Human Vision and Electronic Imaging VIII, 87–95, 2003 (metric M3).

    Examples
    --------
    >>> red = np.zeros((4, 4, 3), np.uint8); red[..., 0] = 255
    >>> round(colorfulness(red), 2)
    85.53
    >>> colorfulness(np.full((4, 4, 3), 90, np.uint8))
    0.0
    """
    rgb = _rgb01(image) * 255.0
    r, g, b = rgb[..., 0], rgb[..., 1], rgb[..., 2]
    rg = r - g
    yb = 0.5 * (r + g) - b
    return float(np.hypot(rg.std(), yb.std()) + 0.3 * np.hypot(rg.mean(), yb.mean()))


def adjacent_contrast(sketch: ArrayLike, image: ArrayLike, regions: RegionsLike, *,
                      ink: float = 0.5) -> float:
    """Median CIEDE2000 difference between the colours of adjacent regions.

    Each region's colour is its median CIELAB colour (ink excluded); adjacency is that of
    :meth:`texsketch.segmentation.Regions.adjacency` (regions that touch or face each
    other across a line). The colour difference is CIEDE2000 [1]_.

    Parameters
    ----------
    sketch : (H, W) array_like
        The input sketch, float in [0, 1] (1 = paper) or ``uint8``.
    image : (H, W, 3) array_like
        The output, ``uint8`` RGB or float in [0, 1].
    regions : Regions or (H, W) array_like of int
        The segmentation of the input (0 = no region).
    ink : float, optional
        The ink threshold; ink pixels and their 1-px neighbours do not count.

    Returns
    -------
    float
        The median ΔE00 over adjacent pairs; NaN with fewer than two adjacent regions.

    References
    ----------
    .. [1] G. Sharma, W. Wu and E. N. Dalal, "The CIEDE2000 color-difference formula:
       implementation notes, supplementary test data, and mathematical observations",
       Color Research & Application 30(1), 21–30, 2005.
    .. [2] TexSketch, §3.2 "Semantic Color Assignment" (perceptually distinct colours
       across adjacent boundaries).

    Examples
    --------
    White next to black differ by ΔE00 = 100:

    >>> lab = np.ones((16, 32), np.int32); lab[:, 16:] = 2
    >>> img = np.full((16, 32, 3), 255, np.uint8); img[:, 16:] = 0
    >>> round(adjacent_contrast(np.ones((16, 32)), img, lab), 2)
    100.0
    """
    rgb = _rgb01(image)
    s = _gray01(sketch, rgb.shape[:2])
    labels = _labels(regions, rgb.shape[:2])
    reg = regions if isinstance(regions, Regions) else Regions.from_labels(labels)
    refs = _region_refs(_lab(rgb), labels, ~_ink(s, ink, grow=1))
    pairs = sorted({(min(a, b), max(a, b)) for a, nb in reg.adjacency().items() for b in nb
                    if a in refs and b in refs and a != b})
    if not pairs:
        return math.nan
    a = np.array([refs[i] for i, _ in pairs])
    b = np.array([refs[j] for _, j in pairs])
    return float(np.median(_de(a, b)))


# texture -----------------------------------------------------------------------------------
def _residual(sketch: ArrayLike, image: ArrayLike, regions: RegionsLike,
              ink: float) -> tuple[NDArray[np.float32], NDArray[np.bool_]]:
    """Luma with each region's mean removed, and the pixels where texture is measured.

    The residual is 0 on ink and outside regions; the mask holds the region pixels at
    least 2 px from ink.
    """
    rgb = _rgb01(image)
    s = _gray01(sketch, rgb.shape[:2])
    labels = _labels(regions, rgb.shape[:2])
    y = _luma(rgb)
    inside = (labels > 0) & ~_ink(s, ink, grow=1)
    n = int(labels.max()) + 1
    cnt = np.bincount(labels[inside], minlength=n)
    mean = np.bincount(labels[inside], weights=y[inside], minlength=n) / np.maximum(cnt, 1)
    z = np.where(inside, y - mean[labels], 0.0).astype(np.float32)
    core = ndi.binary_erosion(inside, iterations=2)
    return z, (core if core.any() else inside)


def texture_energy(sketch: ArrayLike, image: ArrayLike, regions: RegionsLike, *,
                   scales: Mapping[str, tuple[float, float]] | None = None,
                   ink: float = 0.5) -> dict[str, float]:
    """Within-region luminance energy per scale (RMS of a band-pass, luma in [0, 1]).

    Each region's mean luma is removed first (so the steps between regions and the lines
    do not count), ink and the pixels outside regions are set to 0, and the result is
    filtered by a difference of Gaussians G(σ_fine) − G(σ_coarse) for each
    ``scales[name] = (σ_fine, σ_coarse)``. The energy is the RMS over region pixels at
    least 2 px from ink. A flat fill gives 0; a grating of amplitude A gives ∝ A at its
    scale.

    Parameters
    ----------
    sketch : (H, W) array_like
        The input sketch, float in [0, 1] (1 = paper) or ``uint8``.
    image : (H, W, 3) array_like
        The output, ``uint8`` RGB or float in [0, 1].
    regions : Regions or (H, W) array_like of int
        The segmentation of the input (0 = no region).
    scales : mapping of str to (float, float), optional
        Band-pass scales ``{name: (σ_fine, σ_coarse)}`` in px, 0 < σ_fine < σ_coarse;
        default :data:`TEXTURE_SCALES` (``grain`` and ``stroke``).
    ink : float, optional
        The ink threshold.

    Returns
    -------
    dict of str to float
        The energy per scale name; NaN for every scale without region pixels.

    Raises
    ------
    InputError
        A scale pair that is not 0 < σ_fine < σ_coarse.

    References
    ----------
    .. [1] TexSketch, §3.4.5 "Gabor Noise" (the paper-grain scale) and §3.4.3
       "Stochastic Primitives" (the stroke scale).

    Examples
    --------
    A vertical grating of period 4 px is grain, not strokes; a flat fill has neither:

    >>> x = 0.5 + 0.1 * np.sin(np.pi / 2 * np.arange(48))
    >>> img = np.repeat(np.broadcast_to(x, (48, 48))[..., None], 3, axis=2)
    >>> e = texture_energy(np.ones((48, 48)), img, np.ones((48, 48), np.int32))
    >>> e["grain"] > 3 * e["stroke"] > 0
    True
    >>> flat = texture_energy(np.ones((48, 48)), np.full((48, 48, 3), 0.5),
    ...                       np.ones((48, 48), np.int32))
    >>> {k: round(v, 9) for k, v in flat.items()}
    {'grain': 0.0, 'stroke': 0.0}
    """
    scales = dict(TEXTURE_SCALES if scales is None else scales)
    z, core = _residual(sketch, image, regions, ink)
    if not core.any():
        return {k: math.nan for k in scales}
    out = {}
    for name, (s1, s2) in scales.items():
        if not 0 < s1 < s2:
            raise InputError(f"scales[{name!r}]: expected 0 < σ_fine < σ_coarse, got {(s1, s2)}")
        band = cv2.GaussianBlur(z, (0, 0), s1) - cv2.GaussianBlur(z, (0, 0), s2)
        out[name] = float(np.sqrt(np.mean(band[core].astype(np.float64) ** 2)))
    return out


#: Gabor bank of :func:`texture_statistics`: frequencies (cycles/px) × orientations.
GABOR_FREQUENCIES = (0.25, 0.125, 0.0625)
GABOR_ORIENTATIONS = 4


def texture_statistics(image: ArrayLike, *, sketch: ArrayLike | None = None,
                       regions: RegionsLike | None = None, ink: float = 0.5) -> FloatArray:
    """Gram matrix of Gabor response magnitudes of the luma, ``(K, K)`` float64.

    A zero-mean complex Gabor bank (:data:`GABOR_FREQUENCIES` × :data:`GABOR_ORIENTATIONS`
    orientations, ``skimage.filters.gabor_kernel``) filters the luma; the K response
    magnitudes form F (K × N) and G = F Fᵀ / N — the texture statistics of Gatys et al.
    [1]_, on a fixed filter bank instead of a network. With ``sketch`` and ``regions``
    the luma is that of :func:`texture_energy` (region means removed, lines blanked) and
    only the region pixels count, so the statistics describe the texture, not the drawing.

    Parameters
    ----------
    image : (H, W, 3) array_like
        An RGB image, ``uint8`` or float in [0, 1].
    sketch : (H, W) array_like, optional
        The input sketch; give it together with ``regions``.
    regions : Regions or (H, W) array_like of int, optional
        The segmentation of the input; give it together with ``sketch``.
    ink : float, optional
        The ink threshold (with ``sketch``).

    Returns
    -------
    (K, K) ndarray of float64
        The Gram matrix, K = 12 (3 frequencies × 4 orientations); symmetric, ≥ 0.

    Raises
    ------
    InputError
        Only one of ``sketch`` and ``regions``, or no region pixels.

    References
    ----------
    .. [1] L. A. Gatys, A. S. Ecker and M. Bethge, "Texture synthesis using
       convolutional neural networks", NeurIPS 28, 262–270, 2015.

    Examples
    --------
    A flat image has no texture at any frequency or orientation:

    >>> g = texture_statistics(np.full((16, 16, 3), 0.5))
    >>> g.shape, bool(np.abs(g).max() < 1e-9)
    ((12, 12), True)
    """
    if (sketch is None) != (regions is None):
        raise InputError("texture_statistics: give both sketch and regions, or neither")
    if sketch is None or regions is None:
        y = _luma(_rgb01(image)).astype(np.float32)
        m = np.ones(y.shape, bool)
    else:
        y, m = _residual(sketch, image, regions, ink)
    if not m.any():
        raise InputError("regions: no region pixels to measure texture on")
    feats = []
    for f in GABOR_FREQUENCIES:
        for k in range(GABOR_ORIENTATIONS):
            ker = gabor_kernel(f, theta=math.pi * k / GABOR_ORIENTATIONS)
            re = (ker.real - ker.real.mean()).astype(np.float32)
            im = ker.imag.astype(np.float32)
            a = cv2.filter2D(y, -1, re, borderType=cv2.BORDER_REFLECT)
            b = cv2.filter2D(y, -1, im, borderType=cv2.BORDER_REFLECT)
            feats.append(np.hypot(a, b)[m])
    F = np.array(feats, np.float64)
    return F @ F.T / F.shape[1]


def gram_distance(g1: ArrayLike, g2: ArrayLike) -> float:
    """Normalised distance ‖G₁ − G₂‖_F / (‖G₁‖_F + ‖G₂‖_F) between two Gram matrices.

    0 for equal statistics (and for two textureless images), 1 between texture and a
    flat fill (whose Gram matrix is 0).

    Parameters
    ----------
    g1, g2 : (K, K) array_like
        Gram matrices, e.g. of :func:`texture_statistics`.

    Returns
    -------
    float
        The distance in [0, 1].

    References
    ----------
    .. [1] L. A. Gatys, A. S. Ecker and M. Bethge, "Texture synthesis using
       convolutional neural networks", NeurIPS 28, 262–270, 2015.

    Examples
    --------
    >>> gram_distance(np.eye(2), np.eye(2)), gram_distance(np.eye(2), np.zeros((2, 2)))
    (0.0, 1.0)
    >>> round(gram_distance(np.eye(2), 3 * np.eye(2)), 12)  # ‖2I‖ / (‖I‖ + ‖3I‖)
    0.5
    """
    a, b = np.asarray(g1, np.float64), np.asarray(g2, np.float64)
    den = np.linalg.norm(a) + np.linalg.norm(b)
    return 0.0 if den == 0 else float(np.linalg.norm(a - b) / den)


def style_diversity(images: Sequence[ArrayLike] | Mapping[str, ArrayLike], *,
                    sketch: ArrayLike | None = None,
                    regions: RegionsLike | None = None) -> float:
    """Mean pairwise :func:`gram_distance` between the style variants of one sketch.

    ``images`` are two or more outputs of the *same* sketch (e.g. base, cel, watercolor);
    with its ``sketch`` and ``regions`` the statistics are those of the region interiors
    (see :func:`texture_statistics`), which is what a style changes.

    Parameters
    ----------
    images : sequence or mapping of (H, W, 3) array_like
        The variants (a mapping's values, e.g. ``{style: image}``).
    sketch : (H, W) array_like, optional
        The input sketch; give it together with ``regions``.
    regions : Regions or (H, W) array_like of int, optional
        The segmentation of the input.

    Returns
    -------
    float
        The mean Gram distance over pairs, in [0, 1].

    Raises
    ------
    InputError
        Fewer than two images.

    References
    ----------
    .. [1] L. A. Gatys, A. S. Ecker and M. Bethge, "Texture synthesis using
       convolutional neural networks", NeurIPS 28, 262–270, 2015.
    .. [2] TexSketch, §5 "Style Controllability".

    Examples
    --------
    A textured image against itself and against a flat fill:

    >>> x = 0.5 + 0.2 * np.sin(np.pi / 4 * np.arange(32))
    >>> tex = np.repeat(np.broadcast_to(x, (32, 32))[..., None], 3, axis=2)
    >>> flat = np.full((32, 32, 3), 0.5)
    >>> style_diversity([tex, tex]), round(style_diversity({"tex": tex, "flat": flat}), 9)
    (0.0, 1.0)
    """
    imgs = list(images.values() if isinstance(images, Mapping) else images)
    if len(imgs) < 2:
        raise InputError(f"images: style diversity needs at least 2 variants, got {len(imgs)}")
    grams = [texture_statistics(im, sketch=sketch, regions=regions) for im in imgs]
    d = [gram_distance(grams[i], grams[j])
         for i in range(len(grams)) for j in range(i + 1, len(grams))]
    return float(np.mean(d))


# one image, many images ------------------------------------------------------------------
def evaluate(sketch: ArrayLike | str | Path, image: ArrayLike,
             regions: RegionsLike | None = None, *, ink: float = 0.5,
             tolerance: float = 2.0) -> dict[str, float]:
    """Every per-image metric of :data:`METRICS` for one output of one sketch.

    ``regions`` is the segmentation of the *input*, so outputs of any method are measured
    on the same partition. An output of another size is resized to the sketch's (area
    interpolation) first; a gray output is taken as RGB.

    Parameters
    ----------
    sketch : (H, W) array_like, str or path-like
        The input sketch, anything :func:`texsketch.load_sketch` accepts.
    image : (H', W', 3) or (H', W') array_like
        The output, ``uint8`` or float in [0, 1].
    regions : Regions or (H, W) array_like of int, optional
        The segmentation of the input; default ``texsketch.segment(sketch)``.
    ink : float, optional
        The ink threshold of every metric.
    tolerance : float, optional
        The edge-matching tolerance of :func:`edge_f_measure`, in px.

    Returns
    -------
    dict of str to float
        ``{metric: value}`` for every name of :data:`METRICS`, in that order.

    Raises
    ------
    InputError
        An image that is not gray or RGB(A), or a bad sketch.

    References
    ----------
    .. [1] TexSketch, §4 "Results and Comparison": the five criteria of the user study
       (colour consistency, aesthetics, semantic correctness, sketch fidelity, artifact
       level) these metrics stand in for.

    Examples
    --------
    A square outlined in ink and filled red, the lines kept:

    >>> sk = np.ones((32, 32), np.float32); sk[8:24, 8:24] = 0; sk[10:22, 10:22] = 1
    >>> lab = np.zeros((32, 32), np.int32); lab[10:22, 10:22] = 1
    >>> img = np.repeat((sk * 255).astype(np.uint8)[..., None], 3, axis=2)
    >>> img[10:22, 10:22] = (220, 40, 40)
    >>> m = evaluate(sk, img, lab)
    >>> list(m) == list(METRICS)
    True
    >>> m["ink_kept"], m["coverage"], m["holes"], m["bleeding"]
    (1.0, 1.0, 0.0, 0.0)
    """
    s = load_sketch(sketch)
    img = np.asarray(image)
    if img.ndim == 2:
        img = np.repeat(img[..., None], 3, axis=2)
    if img.ndim != 3 or img.shape[2] not in (3, 4):
        raise InputError(f"image: expected an (H, W, 3) RGB image, got shape {img.shape}")
    img = img[..., :3]
    if img.shape[:2] != s.shape:
        img = cv2.resize(np.ascontiguousarray(img), (s.shape[1], s.shape[0]),
                         interpolation=cv2.INTER_AREA)
    if regions is None:
        regions = segment(s)
    e = edge_f_measure(s, img, tolerance=tolerance)
    tex = texture_energy(s, img, regions, ink=ink)
    return {
        "ink_kept": ink_kept(s, img, ink=ink),
        "edge_f": e["f"], "edge_precision": e["precision"], "edge_recall": e["recall"],
        "bleeding": bleeding(s, img, regions, ink=ink),
        "holes": white_holes(s, img, regions, ink=ink),
        "coverage": coverage(s, img, regions, ink=ink),
        "colorfulness": colorfulness(img),
        "contrast": adjacent_contrast(s, img, regions, ink=ink),
        "texture_grain": tex["grain"],
        "texture_stroke": tex["stroke"],
    }


def bootstrap_ci(values: Iterable[float | None], *, level: float = 0.95,
                 n_boot: int = 2000, seed: int = 0) -> tuple[float, float, float]:
    """Mean and percentile-bootstrap interval of the finite ``values``.

    ``None``, NaN and infinite values are dropped; the interval is
    ``scipy.stats.bootstrap``'s percentile interval [1]_ with a seeded generator, so a
    re-run gives the same bounds.

    Parameters
    ----------
    values : iterable of float or None
        The sample.
    level : float, optional
        The confidence level of the interval.
    n_boot : int, optional
        The number of bootstrap resamples.
    seed : int, optional
        Seed of the resampling generator.

    Returns
    -------
    tuple of float
        ``(mean, lo, hi)``; all NaN without finite values, ``lo`` and ``hi`` NaN with
        one value, all equal when every value is the same.

    References
    ----------
    .. [1] B. Efron and R. J. Tibshirani, "An Introduction to the Bootstrap", Chapman &
       Hall, 1993, ch. 13 (percentile intervals).

    Examples
    --------
    >>> bootstrap_ci([2.0, 2.0, None, float("nan")])
    (2.0, 2.0, 2.0)
    >>> mean, lo, hi = bootstrap_ci([1.0, 2.0, 3.0, 4.0])
    >>> mean, 1.0 <= lo < mean < hi <= 4.0
    (2.5, True)
    """
    v = np.asarray([x for x in values if x is not None and np.isfinite(x)], np.float64)
    if v.size == 0:
        return math.nan, math.nan, math.nan
    mean = float(v.mean())
    if v.size < 2 or np.all(v == v[0]):
        return (mean, mean, mean) if v.size >= 2 else (mean, math.nan, math.nan)
    res = bootstrap((v,), np.mean, confidence_level=level, n_resamples=n_boot,
                    method="percentile", random_state=np.random.default_rng(seed))
    return mean, float(res.confidence_interval.low), float(res.confidence_interval.high)


def summarize(rows: Iterable[Mapping[str, Any]], *, by: Sequence[str] = ("method",),
              metrics: Sequence[str] | None = None, level: float = 0.95,
              n_boot: int = 2000, seed: int = 0) -> list[dict[str, Any]]:
    """Mean and bootstrap CI over images of each metric, per group of ``by`` keys.

    Parameters
    ----------
    rows : iterable of mapping
        One mapping per image, e.g. :func:`evaluate` plus ``method``/``style`` keys.
        Missing, ``None`` and non-finite values of a metric are left out.
    by : sequence of str, optional
        The keys that form a group.
    metrics : sequence of str, optional
        The metrics to summarize; default :data:`METRICS`.
    level, n_boot, seed : optional
        The interval of :func:`bootstrap_ci`: confidence level (float), resamples (int)
        and seed (int).

    Returns
    -------
    list of dict
        One dict per group and metric, groups in order of appearance: the group keys,
        ``metric``, ``n`` (finite values), ``mean``, ``lo``, ``hi``.

    Examples
    --------
    >>> rows = [{"method": "a", "coverage": 0.5}, {"method": "a", "coverage": 0.7},
    ...         {"method": "b", "coverage": 0.9}]
    >>> for r in summarize(rows, metrics=["coverage"]):
    ...     print(r["method"], r["n"], round(r["mean"], 3))
    a 2 0.6
    b 1 0.9
    """
    names = list(METRICS if metrics is None else metrics)
    groups: dict[tuple[Any, ...], list[Mapping[str, Any]]] = {}
    for r in rows:
        groups.setdefault(tuple(r.get(k) for k in by), []).append(r)
    out = []
    for key, rs in groups.items():
        for m in names:
            vals = [float(v) for v in (r.get(m) for r in rs)
                    if v is not None and np.isfinite(float(v))]
            mean, lo, hi = bootstrap_ci(vals, level=level, n_boot=n_boot, seed=seed)
            out.append({**dict(zip(by, key, strict=True)), "metric": m, "n": len(vals),
                        "mean": mean, "lo": lo, "hi": hi})
    return out


def load_output(path: str | Path, *, shape: tuple[int, int] | None = None
                ) -> NDArray[np.uint8]:
    """An output image file as ``(H, W, 3) uint8`` RGB, transparency composited on white.

    Parameters
    ----------
    path : str or path-like
        An image file (PNG, JPEG, TIFF, BMP, WebP; gray, gray + alpha, palette, RGB or
        RGBA; 8 or 16 bit; EXIF orientation applied), read in colour.
    shape : (int, int), optional
        ``(H, W)`` to resize to (area interpolation) when the image has another size.

    Returns
    -------
    (H, W, 3) ndarray of uint8
        The RGB image.

    Raises
    ------
    InputError
        A missing, unreadable or too large file.

    Examples
    --------
    Half-transparent red over white paper is pink:

    >>> import tempfile
    >>> from texsketch.io import save_image
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     p = save_image(f"{tmp}/out.png", np.array([[[255, 0, 0, 128]]] * 2, np.uint8))
    ...     load_output(p).tolist(), load_output(p, shape=(4, 2)).shape
    ([[[255, 127, 127]], [[255, 127, 127]]], (4, 2, 3))
    """
    a = read_image(path)
    if a.ndim == 2:
        a = np.repeat(a[..., None], 3, axis=2)
    if a.shape[2] == 2:  # gray + alpha
        a = np.concatenate([np.repeat(a[..., :1], 3, axis=2), a[..., 1:]], axis=2)
    if a.shape[2] == 4:
        a = a[..., :3] * a[..., 3:] + (1 - a[..., 3:])
    img = np.clip(np.rint(a[..., :3] * 255), 0, 255).astype(np.uint8)
    if shape is not None and img.shape[:2] != tuple(shape):
        return np.asarray(cv2.resize(img, (shape[1], shape[0]), interpolation=cv2.INTER_AREA),
                          np.uint8)
    return img


def summary_table(summary: Sequence[Mapping[str, Any]], *,
                  metrics: Sequence[str] | None = None) -> str:
    """A plain-text table of :func:`summarize` output: one row per group.

    Each cell is the mean of a metric (``[lo, hi]`` omitted; they are in the CSV), ``-``
    where it is missing or not finite.

    Parameters
    ----------
    summary : sequence of mapping
        The rows of :func:`summarize` (grouped by ``method`` and/or ``style``).
    metrics : sequence of str, optional
        The columns, in order; default every metric of ``summary``.

    Returns
    -------
    str
        The table, columns aligned, no trailing newline.

    Examples
    --------
    >>> rows = [{"method": "a", "coverage": 0.5, "holes": 0.0},
    ...         {"method": "b", "coverage": 0.75, "holes": float("nan")}]
    >>> print(summary_table(summarize(rows, metrics=["coverage", "holes"])))
    method  coverage  holes
    a       0.500     0.000
    b       0.750     -
    """
    keys = [k for k in ("method", "style") if summary and k in summary[0]]
    groups: dict[tuple[Any, ...], dict[str, float]] = {}
    for r in summary:
        groups.setdefault(tuple(r.get(k) for k in keys), {})[r["metric"]] = r["mean"]
    cols = list(metrics) if metrics else list(dict.fromkeys(r["metric"] for r in summary))
    head = [*keys, *cols]
    body = [[*map(str, g), *(f"{v[c]:.3f}" if c in v and np.isfinite(v[c]) else "-"
                             for c in cols)] for g, v in groups.items()]
    width = [max(len(str(x)) for x in col) for col in zip(head, *body, strict=True)]
    lines = ["  ".join(str(x).ljust(w) for x, w in zip(row, width, strict=True)).rstrip()
             for row in [head, *body]]
    return "\n".join(lines)


def write_csv(path: str | Path, rows: Iterable[Mapping[str, Any]],
              columns: Sequence[str]) -> Path:
    """Write metric rows as a CSV file (atomically, UTF-8); floats with 6 significant digits.

    Parameters
    ----------
    path : str or path-like
        The CSV file; parent folders are created.
    rows : iterable of mapping
        One mapping per row, e.g. :func:`evaluate` results or :func:`summarize` rows;
        keys outside ``columns`` are ignored.
    columns : sequence of str
        The header, in order.

    Returns
    -------
    Path
        The written path.

    Examples
    --------
    >>> import tempfile
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     p = write_csv(f"{tmp}/m.csv", [{"method": "a", "coverage": 2 / 3, "x": 1}],
    ...                   ["method", "coverage"])
    ...     print(p.read_text(), end="")
    method,coverage
    a,0.666667
    """
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=list(columns), extrasaction="ignore", lineterminator="\n")
    w.writeheader()
    for r in rows:
        w.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in r.items()})
    return write_text(path, buf.getvalue())
