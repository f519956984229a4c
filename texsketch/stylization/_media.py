"""Per-pixel primitives of the further media (pencil, ink, marker, halftone, gouache, wash).

The paper's future work (§6) is "additional OSL-based rendering styles, such as ...
pencil rendering"; these are the primitives the presets ``pencil``, ``crosshatch``,
``marker``, ``gouache``, ``inkwash`` and ``halftone`` add to §3.4. Each is a pure function
of the pixel position, the baked input values at that pixel, the style parameters and a
seed (the agreed shape of :func:`texsketch.stylization.shade`), and each mirrors one
function of ``osl/lib/media.h`` with the same parameter names and float32 arithmetic.
Lines and passes are indexed by an integer m across them, ``hash2(m, ...)`` jitters each
one, and a pixel visits only the lines that can reach it, in increasing m, as the OSL
loop does.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..color import hsl_to_rgb
from ._hash import hash2, to_unit
from ._noise import simplex2
from ._primitives import remap

__all__ = ["hatch_layer", "marker_layer", "screen_dots", "limit_palette", "value_lightness",
           "drybrush", "granulation"]

F32 = NDArray[np.float32]
f32 = np.float32


def _lines(across: F32, spacing: float, width: float, jitter: float) -> tuple[range, F32]:
    """The line indices m a pixel must visit, as k0 + range(n), and k0 per pixel."""
    reach = f32(0.5 * width + 0.5 + 0.5 * jitter * spacing)
    k0 = np.floor((across - reach) / f32(spacing))
    n = int(math.ceil(2 * float(reach) / spacing)) + 2
    return range(n), k0


def _line_centre(m: F32, spacing: float, jitter: float, salt: ArrayLike, seed: int) -> F32:
    """Centre of line m across the lines, px: (m + jitter·(h(m, salt) − ½))·spacing."""
    h = to_unit(hash2(m.astype(np.int64), salt, seed)) - f32(0.5)
    return ((m + f32(jitter) * h) * f32(spacing)).astype(np.float32)


def hatch_layer(x: ArrayLike, y: ArrayLike, labels: ArrayLike, contour_dist: ArrayLike,
                tone: ArrayLike, *, angles: Sequence[float], follow: Sequence[float],
                thresholds: Sequence[float], softness: float, spacing: float, width: float,
                jitter: float, wobble: float, wobble_scale: float, pressure: float,
                pressure_scale: float, angle_jitter: float, seed: int) -> F32:
    """Hatching: up to three layers of parallel lines, each drawn where the tone is high.

    Layer k is a set of lines ``spacing`` px apart, either at the angle θ_k (rotated per
    region by up to ``angle_jitter``) or, with ``follow[k]`` = 1, parallel to the region's
    contour: the iso-lines of the distance to the region's edge, i.e. along the direction
    field of §3.3.4. A smooth simplex displacement makes the lines wavy, each line is
    offset at random by up to ``jitter`` spacings, and its pressure varies along it.
    Layer k fades in over ``softness`` as the tone passes ``thresholds[k]``, so darker
    tones get more layers (cross-hatching). Layers combine as 1 − Π(1 − c_k).

    Parameters
    ----------
    x, y : array_like of float32
        Pixel coordinates (column, row).
    labels : array_like of int
        Region id of each pixel (the per-region angle jitter is hashed from it).
    contour_dist : array_like of float32
        Exact distance to the region's edge, px (``ShaderInputs.contour_dist``).
    tone : array_like of float32
        Hatch tone in [0, 1] (from M_shadow and the base lightness).
    angles, follow, thresholds : sequence of float
        Per layer: θ_k (rad), the contour-following flag, the tone threshold.
    softness : float
        Tone range over which a layer fades in.
    spacing, width : float
        Distance between lines and their width, px.
    jitter : float
        Random offset of each line, in spacings.
    wobble, wobble_scale : float
        Amplitude (px) and feature size (px) of the waviness.
    pressure, pressure_scale : float
        Depth of the pressure variation along a line (1 = down to zero) and its length, px.
    angle_jitter : float
        Largest random rotation of θ_k per region, rad.
    seed : int
        ξ; ``seed + 3`` seeds the pressure, ``seed + 5`` the wobble, ``seed + 6`` the angles.

    Returns
    -------
    ndarray of float32
        Coverage in [0, 1].

    Examples
    --------
    >>> yy, xx = np.mgrid[0:16, 0:16].astype(np.float32)
    >>> lab = np.ones((16, 16), np.int32)
    >>> c = hatch_layer(xx, yy, lab, np.zeros((16, 16), np.float32), np.ones((16, 16)),
    ...                 angles=[0.0], follow=[0.0], thresholds=[0.0], softness=0.1,
    ...                 spacing=4.0, width=1.0, jitter=0.0, wobble=0.0, wobble_scale=8.0,
    ...                 pressure=0.0, pressure_scale=8.0, angle_jitter=0.0, seed=1)
    >>> c[:, 3].tolist()[:8]   # horizontal lines on every fourth row
    [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0]
    """
    x, y = np.asarray(x, f32), np.asarray(y, f32)
    lab = np.asarray(labels)
    cd, tone = np.asarray(contour_dist, f32), np.asarray(tone, f32)
    if wobble > 0:
        ws = f32(wobble_scale)
        wob = f32(wobble) * simplex2(x / ws, y / ws, seed + 5)
    else:
        wob = np.zeros(x.shape, f32)
    keep = np.ones(np.broadcast(x, tone).shape, f32)
    half = f32(0.5 * width + 0.5)
    ps = f32(pressure_scale)
    for k, (ang, fol, thr) in enumerate(zip(angles, follow, thresholds, strict=True)):
        gate = np.clip((tone - f32(thr)) / f32(softness), 0, 1).astype(f32)
        if not gate.any():
            continue
        if fol != 0:
            across = cd + wob
            along = None
        else:
            phi = f32(ang) + f32(angle_jitter) * (
                f32(2.0) * to_unit(hash2(lab, k, seed + 6)) - f32(1.0))
            c, s = np.cos(phi), np.sin(phi)
            across = (y * c - x * s) + wob
            along = x * c + y * s
        steps, k0 = _lines(across, spacing, width, jitter)
        best = np.zeros(keep.shape, f32)
        for n in steps:
            m = k0 + f32(n)
            d = np.abs(across - _line_centre(m, spacing, jitter, k, seed))
            cov = np.clip(half - d, 0, 1).astype(f32)
            if pressure > 0:
                if along is None:
                    nz = simplex2(x / ps + f32(5.3) * m, y / ps, seed + 3)
                else:
                    nz = simplex2(along / ps, f32(7.31) * m + f32(0.5 + 101.7 * k), seed + 3)
                cov = cov * remap(nz, -1, 1, 1 - pressure, 1)
            best = np.maximum(best, cov)
        keep = keep * (f32(1.0) - gate * best)
    return (f32(1.0) - keep).astype(f32)


def marker_layer(x: ArrayLike, y: ArrayLike, labels: ArrayLike, *, width: float,
                 overlap: float, angle: float, angle_jitter: float, jitter: float,
                 seed: int) -> tuple[F32, F32, F32]:
    """Marker passes: parallel bands ``width`` px wide, overlapping by ``overlap``.

    Each region is filled by straight passes at the angle θ (rotated per region by up
    to ``angle_jitter``), ``width·(1 − overlap)`` apart and each offset at random by up
    to ``jitter`` spacings, so some overlap more (darker bands where the ink goes down
    twice) and some leave gaps.

    Parameters
    ----------
    x, y : array_like of float32
        Pixel coordinates (column, row).
    labels : array_like of int
        Region id of each pixel (each region gets its own angle and passes).
    width, overlap, angle, angle_jitter, jitter : float
        As ``Style.marker_*``.
    seed : int
        ξ; ``seed + 6`` seeds the per-region angle.

    Returns
    -------
    count : ndarray of float32
        The number of passes covering each pixel (anti-aliased; 0, 1, 2, ...).
    across, along : ndarray of float32
        The coordinates across and along the passes, px (for the felt-tip streaks).

    Examples
    --------
    >>> yy, xx = np.mgrid[0:24, 0:24].astype(np.float32)
    >>> n, _, _ = marker_layer(xx, yy, np.ones((24, 24), np.int32), width=6.0, overlap=0.5,
    ...                     angle=0.0, angle_jitter=0.0, jitter=0.0, seed=0)
    >>> sorted(set(np.round(n[:, 5], 3).tolist()))    # every row under two passes
    [2.0]
    """
    x, y = np.asarray(x, f32), np.asarray(y, f32)
    lab = np.asarray(labels)
    phi = f32(angle) + f32(angle_jitter) * (f32(2.0) * to_unit(hash2(lab, 0, seed + 6))
                                            - f32(1.0))
    c, s = np.cos(phi), np.sin(phi)
    across = (y * c - x * s).astype(f32)
    along = (x * c + y * s).astype(f32)
    spacing = float(f32(width) * (f32(1.0) - f32(overlap)))
    steps, k0 = _lines(across, spacing, width, jitter)
    half = f32(0.5 * width + 0.5)
    count = np.zeros(across.shape, f32)
    for n in steps:
        m = k0 + f32(n)
        d = np.abs(across - _line_centre(m, spacing, jitter, lab, seed))
        count = count + np.clip(half - d, 0, 1).astype(f32)
    return count, across, along


def screen_dots(x: ArrayLike, y: ArrayLike, share: ArrayLike, *, spacing: float,
                angle: float) -> F32:
    """Coverage of an amplitude-modulated dot screen: a dot per cell covering ``share``.

    The screen is a square lattice of pitch ``spacing`` rotated by ``angle``; the dot of
    the pixel's nearest lattice point has the radius spacing·√(share/π), so the dot covers
    ``share`` of its cell (up to touching dots), anti-aliased over one pixel.

    Parameters
    ----------
    x, y : array_like of float32
        Pixel coordinates (column, row).
    share : array_like of float32
        Area share of the dot at each pixel, in [0, 1] (clipped); 0 = no dot.
    spacing, angle : float
        Pitch (px) and angle (rad) of the screen.

    Returns
    -------
    ndarray of float32
        Coverage in [0, 1].

    Examples
    --------
    >>> yy, xx = np.mgrid[0:8, 0:8].astype(np.float32)
    >>> d = screen_dots(xx, yy, 0.3, spacing=8.0, angle=0.0)
    >>> float(d[0, 0]), float(d[4, 4])      # a dot centred on (0, 0), none mid-cell
    (1.0, 0.0)
    """
    x, y = np.asarray(x, f32), np.asarray(y, f32)
    share = np.clip(np.asarray(share, f32), 0, 1)
    a = f32(angle)
    c, s = np.cos(a), np.sin(a)
    sp = f32(spacing)
    u = (x * c + y * s) / sp
    v = (y * c - x * s) / sp
    d = np.hypot(u - np.rint(u), v - np.rint(v)) * sp
    r = sp * np.sqrt(share / f32(math.pi))
    cov = np.clip(r + f32(0.5) - d, 0, 1)
    return np.where(share > 0, cov, f32(0.0)).astype(f32)


def limit_palette(hue: ArrayLike, sat: ArrayLike, light: ArrayLike, *, hues: int, sats: int,
                  lights: int) -> tuple[F32, F32, F32]:
    """Round a base colour to a limited palette: n hues, saturations and lightnesses.

    Parameters
    ----------
    hue, sat, light : array_like of float32
        The base colour (H in degrees, S and L in [0, 1]).
    hues, sats, lights : int
        Number of hues (H rounded to multiples of 360°/n), saturation and lightness levels
        (rounded to k/(n − 1)); 0 leaves that channel free.

    Returns
    -------
    hue, sat, light : ndarray of float32
        The palette colour.

    Examples
    --------
    >>> h, s, l = limit_palette(np.float32(50.0), np.float32(0.7), np.float32(0.45),
    ...                         hues=6, sats=2, lights=3)
    >>> float(h), float(s), float(l)
    (60.0, 1.0, 0.5)
    """
    h, s, lt = (np.asarray(v, f32) for v in (hue, sat, light))
    if hues > 0:
        step = f32(360.0 / hues)
        h = np.mod(np.rint(h / step) * step, f32(360.0)).astype(f32)
    if sats > 0:
        k = f32(sats - 1)
        s = (np.rint(s * k) / k).astype(f32)
    if lights > 0:
        k = f32(lights - 1)
        lt = (np.rint(lt * k) / k).astype(f32)
    return h, s, lt


def value_lightness(hue: ArrayLike, sat: ArrayLike, light: ArrayLike, mix: float,
                    value_range: tuple[float, float] = (0.0, 1.0)) -> F32:
    """The base lightness moved toward the colour's luma (Rec. 601) by ``mix``.

    HSL lightness calls pure yellow and pure blue equally light; a value study (ink
    wash) paints their luma, 0.299 R + 0.587 G + 0.114 B.

    Parameters
    ----------
    hue, sat, light : array_like of float32
        The base colour.
    mix : float
        0 = HSL lightness, 1 = luma.
    value_range : tuple of float
        The luma is remapped from [0, 1] to this range first.

    Returns
    -------
    ndarray of float32
        The lightness.

    Examples
    --------
    >>> v = value_lightness(np.float32([60.0, 240.0]), 1.0, 0.5, 1.0)  # yellow, blue
    >>> [round(float(x), 3) for x in v]
    [0.886, 0.114]
    """
    lt = np.asarray(light, f32)
    rgb = hsl_to_rgb(hue, sat, light)
    luma = (f32(0.299) * rgb[..., 0] + f32(0.587) * rgb[..., 1]
            + f32(0.114) * rgb[..., 2]).astype(f32)
    luma = remap(luma, 0, 1, *value_range)
    return (lt + f32(mix) * (luma - lt)).astype(f32)


def drybrush(grain: ArrayLike, contour_dist: ArrayLike, dist: ArrayLike = 0.0, *,
             strength: float, width: float, threshold: float, reach: float = 1.0) -> F32:
    """Dry-brush gaps: where the paint skips the paper near the region's edge.

    At the edge the paper shows where the grain 𝒢 exceeds ``threshold``; the threshold
    rises linearly to 1 at ``width`` px inside, or at ``reach`` of the region's depth
    (M_dist = ``reach``) if that comes first, so the gaps thin out into solid paint and a
    small region keeps its paint inside.
    With a direction-following Gabor component the gaps are streaks along the contour,
    as a dry brush drags them. The step is smoothed over 0.1 of 𝒢.

    Parameters
    ----------
    grain : array_like of float32
        𝒢 in [−1, 1] before its remap.
    contour_dist : array_like of float32
        Exact distance to the region's edge, px.
    dist : array_like of float32, optional
        M_dist in [0, 1] (§3.3.1), 0 at the edge and 1 at the region's medial axis.
    strength, width, threshold, reach : float
        As ``Style.drybrush_*``.

    Returns
    -------
    ndarray of float32
        t in [0, strength]: the share of the way to the paper.

    Examples
    --------
    >>> float(drybrush(0.5, 0.0, strength=1.0, width=4.0, threshold=0.0))
    1.0
    >>> float(drybrush(0.5, 4.0, strength=1.0, width=4.0, threshold=0.0))  # inside: paint
    0.0
    """
    g, cd = np.asarray(grain, f32), np.asarray(contour_dist, f32)
    depth = np.maximum(cd / f32(width), np.asarray(dist, f32) / f32(reach))
    thr = f32(threshold) + f32(1.0 - threshold) * depth
    t = np.clip((g - thr) / f32(0.1), 0, 1) * f32(strength)
    return t.astype(f32)


def granulation(grain: ArrayLike, *, strength: float, threshold: float) -> F32:
    """Granulation: pigment settling in the valleys of the paper (ink wash).

    Where the grain 𝒢 falls below ``threshold`` the wash is darker, in specks that follow
    the grain's Gabor texture (elongated, clustered), as diluted ink or granulating
    pigment collects in the paper's pits instead of lying evenly. The step is smoothed
    over 0.1 of 𝒢, like :func:`drybrush`.

    Parameters
    ----------
    grain : array_like of float32
        𝒢 in [−1, 1] before its remap.
    strength, threshold : float
        As ``Style.granulation_*``.

    Returns
    -------
    ndarray of float32
        t in [0, strength]: the share of lightness lost (L ← L·(1 − t)).

    Examples
    --------
    >>> [float(granulation(g, strength=0.5, threshold=-0.1)) for g in (-0.3, 0.0)]
    [0.5, 0.0]
    """
    g = np.asarray(grain, f32)
    t = np.clip((f32(threshold) - g) / f32(0.1), 0, 1) * f32(strength)
    return t.astype(f32)
