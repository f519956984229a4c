"""Artifact level (§4): bleeding, blotches, colour noise, paper-white holes, coverage."""

from __future__ import annotations

import hashlib
import math

import cv2
import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy import ndimage as ndi
from skimage.color import deltaE_ciede2000, rgb2lab

from ._common import (
    _WHITE_LAB,
    FloatArray,
    RegionsLike,
    _de,
    _gray01,
    _ink,
    _lab,
    _labels,
    _region_refs,
    _rgb01,
)

__all__ = ["bleeding", "blotches", "color_noise", "white_holes", "coverage"]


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


def _refs_table(refs: dict[int, FloatArray], n: int) -> FloatArray:
    """Region reference colours as a lookup table; row 0 (no region) is paper white."""
    table = np.zeros((n, 3))
    table[0] = _WHITE_LAB
    for i, v in refs.items():
        table[i] = v
    return table


_DENOISED_CACHE: dict[bytes, FloatArray] = {}


def _denoised_lab(rgb01: FloatArray) -> FloatArray:
    """CIELAB of the 3 × 3 median of the image: single-pixel noise and grain removed.

    The last image's result is kept (bleeding, blotches and texture ask for it).
    """
    u8 = np.clip(np.rint(rgb01 * 255), 0, 255).astype(np.uint8)
    key = hashlib.blake2b(u8.tobytes() + repr(u8.shape).encode(), digest_size=16).digest()
    if key not in _DENOISED_CACHE:
        _DENOISED_CACHE.clear()
        _DENOISED_CACHE[key] = np.asarray(rgb2lab(cv2.medianBlur(u8, 3)), np.float64)
        _DENOISED_CACHE[key].setflags(write=False)
    return _DENOISED_CACHE[key]


def bleeding(sketch: ArrayLike, image: ArrayLike, regions: RegionsLike, *,
             reach: float = 6.0, tolerance: float = 10.0, margin: float = 5.0,
             ink: float = 0.5) -> float:
    """Fraction of the pixels near region boundaries coloured like the region across.

    Every region's reference colour is its median CIELAB colour away from the boundaries
    (paper white outside every region). The image is read through a 3 × 3 median filter,
    so per-pixel noise and grain are not colour. A pixel within ``reach`` px of a boundary
    with a region (in another region or on the paper around; ink and its 1-px neighbours
    excluded) is a *candidate* when the
    two regions' references differ by more than 2 × ``tolerance`` (CIEDE2000 [1]_), its
    own difference exceeds ``tolerance`` and it is closer to the reference across by more
    than ``margin``. Colour that bleeds comes from the boundary, so only candidates
    connected (8-neighbours) to the line's edge count. 0 for a clean fill and for an
    uncoloured page (no two regions differ); watercolor bleeds on purpose.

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
    margin : float, optional
        How much closer (CIEDE2000) to the reference across a bled pixel must be.
    ink : float, optional
        The ink threshold; ink pixels and their 1-px neighbours are not tested.

    Returns
    -------
    float
        The bled fraction of the band in [0, 1]; NaN when no region borders another.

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
    got = _bled(s, rgb, labels, reach, tolerance, margin, ink)
    if got is None:
        return math.nan
    bled, tested = got
    return float(bled[tested].mean()) if tested.any() else 0.0


_BLED_CACHE: dict[bytes, tuple[NDArray[np.bool_], NDArray[np.bool_]] | None] = {}


def _bled(s: FloatArray, rgb: FloatArray, labels: NDArray[np.int32], reach: float,
          tolerance: float, margin: float, ink: float
          ) -> tuple[NDArray[np.bool_], NDArray[np.bool_]] | None:
    """The bled pixels and the tested band of :func:`bleeding`; None without boundaries.

    The last image's result is kept (:func:`blotches` asks for the same mask).
    """
    h = hashlib.blake2b(digest_size=16)
    for a in (s, rgb, labels):
        h.update(np.ascontiguousarray(a).tobytes())
    h.update(repr((s.shape, reach, tolerance, margin, ink)).encode())
    key = h.digest()
    if key not in _BLED_CACHE:
        _BLED_CACHE.clear()
        _BLED_CACHE[key] = _bled_uncached(s, rgb, labels, reach, tolerance, margin, ink)
    return _BLED_CACHE[key]


def _bled_uncached(s: FloatArray, rgb: FloatArray, labels: NDArray[np.int32], reach: float,
                   tolerance: float, margin: float, ink: float
                   ) -> tuple[NDArray[np.bool_], NDArray[np.bool_]] | None:
    across, dist = _other_side(labels)
    if across is None or dist is None:
        return None
    # paper showing in a region is a hole (white_holes), not bleeding: the colour that
    # bleeds comes from a region (across > 0), into another or onto the paper around
    band = (dist <= reach) & (across > 0)
    if not band.any():
        return None
    line = _ink(s, ink, grow=1)
    tested = band & ~line
    bled = np.zeros(labels.shape, bool)
    if not tested.any():
        return bled, tested
    lab = _denoised_lab(rgb)
    table = _refs_table(_region_refs(lab, labels, (dist > reach) & ~line),
                        int(labels.max()) + 1)
    px, own, oth = lab[tested], table[labels[tested]], table[across[tested]]
    d_own, d_oth = _de(px, own), _de(px, oth)
    cand = np.zeros(labels.shape, bool)
    cand[tested] = (_de(own, oth) > 2 * tolerance) & (d_own > tolerance) \
        & (d_oth + margin < d_own)
    comp, n = ndi.label(cand, structure=np.ones((3, 3)))
    if n == 0:
        return bled, tested
    # the line's edge: the pixels next to the untested line band (or the label boundary)
    start = (ndi.binary_dilation(line) & ~line) | (dist < 1)
    keep = np.zeros(n + 1, bool)
    keep[np.unique(comp[start & cand])] = True
    keep[0] = False
    return keep[comp], tested


def blotches(sketch: ArrayLike, image: ArrayLike, regions: RegionsLike, *,
             tolerance: float = 15.0, lightness_weight: float = 3.0, min_size: int = 5,
             ink: float = 0.5) -> float:
    """Fraction of the region area in blotches: patches off the region's colour.

    Read through a 3 × 3 median filter (single-pixel noise and grain are not blotches),
    a region pixel is *off* when its CIEDE2000 difference [1]_ to the region's median
    colour exceeds ``tolerance`` with the lightness term weighted down by
    ``lightness_weight`` (k_L: shading and texture change lightness, a blotch changes
    colour). Paper-white pixels (holes, see :func:`white_holes`) and the pixels
    :func:`bleeding` finds bled (at its defaults) are not off, and a patch that touches
    a line is bleeding's, not a blotch. A blotch is a connected set (8-neighbours) of
    at least ``min_size`` off pixels.

    Parameters
    ----------
    sketch : (H, W) array_like
        The input sketch, float in [0, 1] (1 = paper) or ``uint8``.
    image : (H, W, 3) array_like
        The output, ``uint8`` RGB or float in [0, 1].
    regions : Regions or (H, W) array_like of int
        The segmentation of the input (0 = no region).
    tolerance : float, optional
        CIEDE2000 difference to the region colour above which a pixel is off.
    lightness_weight : float, optional
        The parametric factor k_L of CIEDE2000 (≥ 1 down-weights lightness).
    min_size : int, optional
        Smallest blotch in px.
    ink : float, optional
        The ink threshold; ink pixels and their 1-px neighbours are not measured.

    Returns
    -------
    float
        The blotched fraction of the region area in [0, 1]; NaN without region pixels.

    References
    ----------
    .. [1] G. Sharma, W. Wu and E. N. Dalal, "The CIEDE2000 color-difference formula:
       implementation notes, supplementary test data, and mathematical observations",
       Color Research & Application 30(1), 21–30, 2005.
    .. [2] TexSketch, §4: the artifact-level criterion of the user study (texture
       discontinuities, rendering noise).

    Examples
    --------
    A red region with a 6 × 6 green blotch (the 3 × 3 median rounds off its 4 corners:
    32 px) and one green pixel (noise, not a blotch):

    >>> img = np.zeros((32, 32, 3), np.uint8); img[..., 0] = 255
    >>> img[4:10, 4:10] = (0, 200, 0); img[20, 20] = (0, 200, 0)
    >>> blotches(np.ones((32, 32)), img, np.ones((32, 32), np.int32)), 32 / 32**2
    (0.03125, 0.03125)
    """
    rgb = _rgb01(image)
    s = _gray01(sketch, rgb.shape[:2])
    labels = _labels(regions, rgb.shape[:2])
    inside = (labels > 0) & ~_ink(s, ink, grow=1)
    if not inside.any():
        return math.nan
    mask = _off_colour(s, rgb, labels, inside, tolerance, lightness_weight, ink)
    comp, n = ndi.label(mask, structure=np.ones((3, 3)))
    if n == 0:
        return 0.0
    sizes = np.bincount(comp.ravel())
    sizes[0] = 0
    # a patch that starts at a line is bleeding's (or the style's line work), not a blotch
    edge = ndi.binary_dilation(_ink(s, ink, grow=1)) & inside
    sizes[np.unique(comp[edge])] = 0
    return float(sizes[sizes >= min_size].sum() / inside.sum())


def _off_colour(s: FloatArray, rgb: FloatArray, labels: NDArray[np.int32],
                inside: NDArray[np.bool_], tolerance: float, lightness_weight: float,
                ink: float) -> NDArray[np.bool_]:
    """The region pixels off their region's colour, neither paper nor bled (any size)."""
    lab = _denoised_lab(rgb)
    table = _refs_table(_region_refs(lab, labels, inside), int(labels.max()) + 1)
    px = lab[inside]
    d_own = np.asarray(deltaE_ciede2000(px, table[labels[inside]], kL=lightness_weight))
    off = (d_own > tolerance) & ~_paper_like(px[None], 5.0)[0]
    got = _bled(s, rgb, labels, 6.0, 10.0, 5.0, ink)  # bleeding's defaults
    if got is not None:
        off &= ~got[0][inside]
    mask = np.zeros(labels.shape, bool)
    mask[inside] = off
    return mask


def _artifact_pixels(s: FloatArray, rgb: FloatArray, labels: NDArray[np.int32],
                     ink: float) -> NDArray[np.bool_]:
    """Pixels the artifact metrics flag, grown by 1 px: bled, off-colour, paper in colour.

    :func:`texsketch.metrics.texture_energy` leaves them out: artifacts are not texture.
    """
    inside = (labels > 0) & ~_ink(s, ink, grow=1)
    if not inside.any():
        return np.zeros(labels.shape, bool)
    # off-colour at blotches' defaults, or far off in lightness too (a ±0.2 luma grain
    # is ΔE00 ≈ 20)
    out = _off_colour(s, rgb, labels, inside, 15.0, 3.0, ink) \
        | _off_colour(s, rgb, labels, inside, 30.0, 1.0, ink)
    got = _bled(s, rgb, labels, 6.0, 10.0, 5.0, ink)
    if got is not None:
        out |= got[0]
    lab = _denoised_lab(rgb)
    refs = _region_refs(lab, labels, inside)
    colored = [i for i, v in refs.items() if _de(v, _WHITE_LAB) > 5.0]
    out |= inside & np.isin(labels, colored) & _paper_like(lab, 5.0)
    return np.asarray(ndi.binary_dilation(out), bool)


#: Immerkær's noise operator: the difference of two Laplacians, blind to planes [1].
_NOISE_KERNEL = np.array([[1, -2, 1], [-2, 4, -2], [1, -2, 1]], np.float32)


def color_noise(sketch: ArrayLike, image: ArrayLike, regions: RegionsLike, *,
                ink: float = 0.5) -> float:
    """Per-pixel colour noise inside the regions: a robust σ of the chroma (a*, b*).

    Immerkær's operator [1]_ (a 3 × 3 difference of Laplacians, Σ N² = 36) is applied to
    CIELAB a* and b*; σ = 1.4826 · median|N ∗ I| / 6 over the region pixels at least 2 px
    from ink (the median instead of Immerkær's mean, so region edges and sparse blotches
    do not count), averaged over a* and b*. Lightness is left out: paper grain and strokes
    are the style's texture, random chroma is noise. In CIELAB units; 0 for a flat fill.

    Parameters
    ----------
    sketch : (H, W) array_like
        The input sketch, float in [0, 1] (1 = paper) or ``uint8``.
    image : (H, W, 3) array_like
        The output, ``uint8`` RGB or float in [0, 1].
    regions : Regions or (H, W) array_like of int
        The segmentation of the input (0 = no region).
    ink : float, optional
        The ink threshold.

    Returns
    -------
    float
        The noise σ in CIELAB units, ≥ 0; NaN without region pixels.

    References
    ----------
    .. [1] J. Immerkær, "Fast noise variance estimation", Computer Vision and Image
       Understanding 64(2), 300–302, 1996.

    Examples
    --------
    >>> flat = np.full((32, 32, 3), (200, 60, 60), np.uint8)
    >>> lab = np.ones((32, 32), np.int32)
    >>> color_noise(np.ones((32, 32)), flat, lab)
    0.0
    >>> rng = np.random.default_rng(0)
    >>> noisy = np.clip(flat + rng.normal(0, 20, flat.shape), 0, 255).astype(np.uint8)
    >>> color_noise(np.ones((32, 32)), noisy, lab) > 5
    True
    """
    rgb = _rgb01(image)
    s = _gray01(sketch, rgb.shape[:2])
    labels = _labels(regions, rgb.shape[:2])
    inside = (labels > 0) & ~_ink(s, ink, grow=1)
    core = ndi.binary_erosion(inside)
    if not core.any():
        core = inside
    if not core.any():
        return math.nan
    lab = _lab(rgb).astype(np.float32)
    sig = [1.4826 * float(np.median(np.abs(cv2.filter2D(
        np.ascontiguousarray(lab[..., c]), -1, _NOISE_KERNEL,
        borderType=cv2.BORDER_REFLECT))[core])) / 6.0 for c in (1, 2)]
    return float(np.mean(sig))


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
