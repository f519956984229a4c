r"""Controlled degradations of a good output, the test bench of the metrics' validation.

Each degradation damages one thing a metric claims to measure, at five strengths (level 1
is mild, level 5 strong; level 0 is the image unchanged), the way image-quality metrics
are validated on graded distortions (e.g. TID2013, KADID-10k). Random ones draw their
disc positions, colours and noise once per seed, so level *k* holds the damage of level
*k − 1* and more: the strengths are nested by construction.

=====================  ======================  =================================================
degradation            criterion               level *k* = 1 … 5
=====================  ======================  =================================================
``line erosion``       sketch fidelity         ink pixels mixed *k*/5 toward their 3 × 3 maximum
``line blur``          sketch fidelity         Gaussian σ = 0.4 *k* px within 2 px of the ink
``bleeding``           artifacts (bleeding)    each region's colour pushed *k* px into the
                                               region of lower label across every boundary
``desaturation``       colour                  CIELAB chroma × (1 − *k*/5)
``colour noise``       artifacts (noise)       Gaussian noise σ = 6 *k* (of 255) per channel
``blotches``           artifacts (blotches)    6 *k* discs of random colours in the regions,
                                               clear of the lines
``texture flattening`` texture                 region pixels mixed *k*/5 toward the region mean
``hue shift``          semantic plausibility   CIELAB hue rotated by 36 *k* degrees
``holes``              coverage                6 *k* paper-white discs in the regions
``implausible hues``   semantic plausibility   *k*/5 of the regions, smallest first: hue +
                                               180°, chroma at least 30 (a grey one purple)
=====================  ======================  =================================================

Discs have radius max(2, side / 40) px. Ink pixels (sketch < ``ink``) are never touched
by ``bleeding``; the region interiors (ink and its 1-px neighbours excluded) receive the
discs.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

import cv2
import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy import ndimage as ndi
from skimage.color import lab2rgb, rgb2lab

from ..errors import InputError
from ..seeds import derive_seed
from ._common import RegionsLike, _gray01, _labels

__all__ = ["Degradation", "DEGRADATIONS", "LEVELS", "degrade"]

#: The strengths of every degradation (0 = unchanged is the reference).
LEVELS = (1, 2, 3, 4, 5)
_U8 = NDArray[np.uint8]


@dataclass(frozen=True)
class _Ctx:
    image: _U8
    sketch: NDArray[np.float64]
    labels: NDArray[np.int32]
    ink: NDArray[np.bool_]
    interior: NDArray[np.bool_]
    seed: int


@dataclass(frozen=True)
class Degradation:
    """One controlled degradation and what it must move.

    Parameters
    ----------
    name : str
        The key in :data:`DEGRADATIONS`.
    criterion : str
        What it damages (a study criterion or the property a metric measures).
    strength : str
        What level *k* (1 … 5) means.
    targets : mapping of str to int
        The metrics that must track it and their direction: -1 falls, +1 rises with the
        strength.
    apply : callable
        ``apply(ctx, level) -> (H, W, 3) uint8``.
    """

    name: str
    criterion: str
    strength: str
    targets: Mapping[str, int]
    apply: Callable[[_Ctx, int], _U8] = field(repr=False)


def _u8(x: ArrayLike) -> _U8:
    return np.clip(np.rint(x), 0, 255).astype(np.uint8)


def _rng(ctx: _Ctx, name: str) -> np.random.Generator:
    return np.random.default_rng(derive_seed(ctx.seed, "degradation", name))


def _line_erosion(ctx: _Ctx, k: int) -> _U8:
    grown = cv2.dilate(ctx.image, np.ones((3, 3), np.uint8))  # paper wins: ink erodes
    band = ndi.binary_dilation(ctx.ink)
    out = ctx.image.astype(np.float64)
    out[band] += k / 5 * (grown[band] - out[band])
    return _u8(out)


def _line_blur(ctx: _Ctx, k: int) -> _U8:
    blurred = cv2.GaussianBlur(ctx.image.astype(np.float32), (0, 0), 0.4 * k)
    band = ndi.binary_dilation(ctx.ink, iterations=2)
    out = ctx.image.copy()
    out[band] = _u8(blurred[band])
    return out


def _bleeding(ctx: _Ctx, k: int) -> _U8:
    out = ctx.image.copy()
    lab = ctx.labels
    for i in range(1, int(lab.max()) + 1):
        own = lab == i
        src = own & ctx.interior
        if not src.any():
            continue
        near = ndi.distance_transform_edt(~own) <= k
        _, (iy, ix) = ndi.distance_transform_edt(~src, return_indices=True)
        tgt = near & (lab < i) & ~ctx.ink
        out[tgt] = ctx.image[iy[tgt], ix[tgt]]
    return out


def _desaturation(ctx: _Ctx, k: int) -> _U8:
    lab = rgb2lab(ctx.image)
    lab[..., 1:] *= 1 - k / 5
    return _u8(_lab2rgb(lab) * 255)


def _lab2rgb(lab: NDArray[np.float64]) -> NDArray[np.float64]:
    # colours pushed out of the sRGB gamut are clipped (skimage warns about it)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        return np.asarray(lab2rgb(lab), np.float64)


def _noise(ctx: _Ctx, k: int) -> _U8:
    n = _rng(ctx, "colour noise").standard_normal(ctx.image.shape)
    return _u8(ctx.image + 6.0 * k * n)


def _discs(ctx: _Ctx, name: str, k: int, *, off_lines: bool = False
           ) -> tuple[list[tuple[int, int]], NDArray[np.int64], int]:
    """6·k disc centres in the region interiors (the first 6·k of 30 draws) and colours.

    With ``off_lines`` the discs keep 1 px from the lines where the regions allow it (the
    centres lie deepest inside otherwise).
    """
    g = _rng(ctx, name)
    r = max(2, max(ctx.image.shape[:2]) // 40)
    where = ctx.interior
    if off_lines and where.any():
        depth = ndi.distance_transform_edt(where)
        where = depth >= min(r + 2, depth.max())
    yy, xx = np.nonzero(where)
    if yy.size == 0:
        return [], np.zeros((0, 3), np.int64), r
    pick = g.integers(0, yy.size, 6 * LEVELS[-1])
    colours = g.integers(0, 256, (6 * LEVELS[-1], 3))
    centres = [(int(xx[p]), int(yy[p])) for p in pick[:6 * k]]
    return centres, colours[:6 * k], r


def _blotches(ctx: _Ctx, k: int) -> _U8:
    centres, colours, r = _discs(ctx, "blotches", k, off_lines=True)
    out = np.ascontiguousarray(ctx.image.copy())
    for c, col in zip(centres, colours, strict=True):
        cv2.circle(out, c, r, tuple(int(v) for v in col), -1)
    return out


def _holes(ctx: _Ctx, k: int) -> _U8:
    centres, _, r = _discs(ctx, "holes", k)
    m = np.zeros(ctx.image.shape[:2], np.uint8)
    for c in centres:
        cv2.circle(m, c, r, 1, -1)
    out = ctx.image.copy()
    out[(m > 0) & ctx.interior] = 255
    return out


def _flatten(ctx: _Ctx, k: int) -> _U8:
    inside = (ctx.labels > 0) & ~ctx.ink
    lab = ctx.labels[inside]
    n = int(ctx.labels.max()) + 1
    cnt = np.maximum(np.bincount(lab, minlength=n), 1)
    out = ctx.image.astype(np.float64)
    for c in range(3):
        ch = out[..., c]
        mean = np.bincount(lab, weights=ch[inside], minlength=n) / cnt
        ch[inside] += k / 5 * (mean[lab] - ch[inside])
    return _u8(out)


def _hue(ctx: _Ctx, k: int) -> _U8:
    lab = rgb2lab(ctx.image)
    t = np.deg2rad(36.0 * k)
    a, b = lab[..., 1].copy(), lab[..., 2].copy()
    lab[..., 1] = a * np.cos(t) - b * np.sin(t)
    lab[..., 2] = a * np.sin(t) + b * np.cos(t)
    return _u8(_lab2rgb(lab) * 255)


#: The CIELAB hue (degrees) a near-grey region is given by ``implausible hues``: purple.
_GREY_TO_HUE = 300.0


def _implausible(ctx: _Ctx, k: int) -> _U8:
    """k/5 of the regions, smallest first: hue + 180°, chroma ≥ 30.

    The complement of a region's hue is outside the colour families that accepted it; a
    near-grey region (chroma < 10, whose hue is noise) turns purple instead. Lightness is
    kept, so shading, texture and lines stay. Small parts go first and the largest last,
    so a drawing dominated by one region loses plausibility in steps, not at once.
    """
    ids = np.unique(ctx.labels[ctx.labels > 0])
    if ids.size == 0:
        return ctx.image.copy()
    area = np.bincount(ctx.labels.ravel(), minlength=int(ids.max()) + 1)[ids]
    order = ids[np.lexsort((ids, area))]  # by area, ties by id; nested in k
    chosen = order[:math.ceil(k / 5 * ids.size)]
    lab = rgb2lab(ctx.image)
    mask = np.isin(ctx.labels, chosen) & ~ctx.ink
    a, b = lab[..., 1], lab[..., 2]
    chroma = np.hypot(a, b)
    hue = np.arctan2(b, a) + np.pi
    for i in chosen:  # a region's own median colour decides: grey or coloured
        own = (ctx.labels == i) & ~ctx.ink
        if own.any() and np.median(chroma[own]) < 10:
            hue[own] = np.deg2rad(_GREY_TO_HUE)
    c = np.maximum(chroma, 30.0)
    lab[..., 1] = np.where(mask, c * np.cos(hue), a)
    lab[..., 2] = np.where(mask, c * np.sin(hue), b)
    return _u8(_lab2rgb(lab) * 255)


#: Every degradation by name, in report order, with the metrics it must move.
DEGRADATIONS: dict[str, Degradation] = {d.name: d for d in (
    Degradation("line erosion", "sketch fidelity",
                "ink pixels mixed k/5 toward their 3x3 maximum", {"line_fidelity": -1},
                _line_erosion),
    Degradation("line blur", "sketch fidelity", "Gaussian sigma = 0.4k px within 2 px of ink",
                {"line_fidelity": -1}, _line_blur),
    Degradation("bleeding", "artifacts", "colour pushed k px across region boundaries",
                {"bleeding": +1}, _bleeding),
    Degradation("desaturation", "colour", "CIELAB chroma x (1 - k/5)",
                {"colorfulness": -1, "contrast": -1}, _desaturation),
    Degradation("colour noise", "artifacts", "Gaussian noise sigma = 6k of 255 per channel",
                {"color_noise": +1}, _noise),
    Degradation("blotches", "artifacts", "6k discs of random colours, clear of the lines",
                {"blotches": +1}, _blotches),
    Degradation("texture flattening", "texture", "region pixels mixed k/5 toward their mean",
                {"texture_grain": -1, "texture_stroke": -1}, _flatten),
    Degradation("hue shift", "semantic plausibility", "CIELAB hue rotated by 36k degrees",
                {}, _hue),
    Degradation("holes", "coverage", "6k paper-white discs",
                {"coverage": -1, "holes": +1}, _holes),
    Degradation("implausible hues", "semantic plausibility",
                "k/5 of the regions, smallest first: hue + 180 deg, chroma >= 30 "
                "(a grey region purple)", {"semantic_plausibility": -1}, _implausible),
)}


def degrade(image: ArrayLike, kind: str, level: int, *, sketch: ArrayLike,
            regions: RegionsLike, seed: int = 0, ink: float = 0.5) -> _U8:
    """Damage a good output with one of :data:`DEGRADATIONS` at a strength 0 … 5.

    Parameters
    ----------
    image : (H, W, 3) array_like of uint8
        A good output (the reference).
    kind : str
        A name of :data:`DEGRADATIONS`.
    level : int
        The strength, 0 (unchanged) to 5.
    sketch : (H, W) array_like
        The input sketch, float in [0, 1] (1 = paper) or ``uint8``.
    regions : Regions or (H, W) array_like of int
        The segmentation of the input (0 = no region).
    seed : int, optional
        The seed of the random disc positions, colours and noise.
    ink : float, optional
        The ink threshold.

    Returns
    -------
    (H, W, 3) ndarray of uint8
        The degraded copy (``image`` is not modified).

    Raises
    ------
    InputError
        An unknown ``kind``, a level outside 0 … 5 or an image that is not RGB uint8.

    References
    ----------
    .. [1] N. Ponomarenko et al., "Image database TID2013: peculiarities, results and
       perspectives", Signal Processing: Image Communication 30, 57–77, 2015.

    Examples
    --------
    >>> img = np.full((32, 32, 3), (200, 60, 60), np.uint8)
    >>> lab = np.ones((32, 32), np.int32)
    >>> gray = degrade(img, "desaturation", 5, sketch=np.ones((32, 32)), regions=lab)
    >>> bool(np.ptp(gray[0, 0].astype(int)) <= 1)
    True
    >>> same = degrade(img, "holes", 0, sketch=np.ones((32, 32)), regions=lab)
    >>> bool((same == img).all())
    True
    """
    if kind not in DEGRADATIONS:
        raise InputError(f"kind: unknown degradation {kind!r}; "
                         f"choose from {', '.join(DEGRADATIONS)}")
    if isinstance(level, bool) or not isinstance(level, int | np.integer) \
            or not 0 <= level <= LEVELS[-1]:
        raise InputError(f"level: expected an integer 0 … {LEVELS[-1]}, got {level!r}")
    img = np.asarray(image)
    if img.ndim != 3 or img.shape[2] != 3 or img.dtype != np.uint8:
        raise InputError(f"image: expected an (H, W, 3) uint8 RGB image, got "
                         f"{img.dtype} {img.shape}")
    s = _gray01(sketch, img.shape[:2])
    labels = _labels(regions, img.shape[:2])
    if level == 0:
        return img.copy()
    inkm = s < ink
    ctx = _Ctx(img, s, labels, inkm, (labels > 0) & ~ndi.binary_dilation(inkm), int(seed))
    return DEGRADATIONS[kind].apply(ctx, int(level))
