"""Shader components of §3.4.1–§3.4.3: direction sampling, warping, dots and strokes.

Each function mirrors one OSL function of ``osl/lib`` with the same parameter names.
Lattice formulas use (x, y) = (column, row) pixel coordinates; a pixel's centre is at
its integer index.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import cv2
import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..constants import DIR_SAMPLE_OFFSET
from ..memory import SPLAT_CHUNK_PIXELS, check_primitives
from ..styles import Style
from ._hash import hash2, to_unit
from ._noise import simplex2

__all__ = [
    "direction_angle",
    "direction_vectors",
    "sample_position",
    "warp_coords",
    "warp",
    "quantize",
    "smooth_quantize",
    "remap",
    "dot_layer",
    "stroke_layer",
]

F32 = NDArray[np.float32]


def direction_angle(a: ArrayLike) -> F32:
    """θ(p) = 2π·a(p) − π (§3.4.1), float32, from a = M_dir / 255 in [0, 1].

    Parameters
    ----------
    a : array_like
        a(p) = M_dir / 255 in [0, 1].

    Returns
    -------
    ndarray of float32
        θ(p) in radians, [−π, π].

    References
    ----------
    .. [1] TexSketch, §3.4.1 "Direction-Field Sampling", Eq. (10).

    Examples
    --------
    >>> [round(float(t), 4) for t in direction_angle([0.0, 0.5, 1.0])]
    [-3.1416, 0.0, 3.1416]
    """
    return np.float32(2 * math.pi) * np.asarray(a, np.float32) - np.float32(math.pi)


def direction_vectors(a: ArrayLike) -> tuple[F32, F32]:
    """Decode the direction field (§3.4.1): θ(p) = 2π·a(p) − π, u(p) = (cos θ, sin θ).

    Parameters
    ----------
    a : array_like
        M_dir / 255 in [0, 1].

    Returns
    -------
    ux, uy : ndarray of float32
        The unit tangent, x (column) and y (row) components.

    Notes
    -----
    The frame is the image's: x along columns, y down the rows (the frame of
    :func:`texsketch.geometry.describe`), so θ = π/2 points down the image.

    References
    ----------
    .. [1] TexSketch, §3.4.1 "Direction-Field Sampling", Eq. (10).

    Examples
    --------
    >>> ux, uy = direction_vectors(np.array([0.5, 0.75]))
    >>> np.round(ux, 6).tolist(), np.round(uy, 6).tolist()
    ([1.0, 0.0], [0.0, 1.0])
    """
    theta = direction_angle(a)
    return np.cos(theta), np.sin(theta)


def sample_position(x: np.ndarray, y: np.ndarray, ux: np.ndarray, uy: np.ndarray,
                    offset: float = DIR_SAMPLE_OFFSET) -> tuple[np.ndarray, np.ndarray]:
    """The direction-biased sample position p' = p − ½·u(p) (§3.4.1; ``offset`` = ½).

    Parameters
    ----------
    x, y : ndarray
        Pixel coordinates p (column, row).
    ux, uy : ndarray
        The unit tangent u(p) (:func:`direction_vectors`).
    offset : float
        The factor of u(p); the paper's ½.

    Returns
    -------
    px, py : ndarray
        p' = p − offset·u(p), float32 for float32 inputs.

    References
    ----------
    .. [1] TexSketch, §3.4.1 "Direction-Field Sampling" (p' = p − ½u(p)).

    Examples
    --------
    >>> px, py = sample_position(np.array([4.0]), np.array([4.0]), np.array([1.0]),
    ...                          np.array([0.0]))
    >>> px.tolist(), py.tolist()
    ([3.5], [4.0])
    """
    return x - np.float32(offset) * ux, y - np.float32(offset) * uy


def warp_coords(x: np.ndarray, y: np.ndarray, ux: np.ndarray, uy: np.ndarray, s: ArrayLike,
                alpha: float) -> tuple[np.ndarray, np.ndarray]:
    """Coordinates of the direction-guided warp p + u(p)·s·α (§3.4.2).

    Parameters
    ----------
    x, y : ndarray
        Pixel coordinates p (column, row).
    ux, uy : ndarray
        The unit tangent u(p).
    s : float or array_like
        A uniform scale or a per-pixel noise lookup.
    alpha : float
        α, the warp magnitude, px.

    Returns
    -------
    mx, my : ndarray
        Where :func:`warp` reads, float32 for float32 inputs.

    References
    ----------
    .. [1] TexSketch, §3.4.2 "Direction-Guided Warping", Eq. (11).

    Examples
    --------
    >>> one, zero = np.ones(1, np.float32), np.zeros(1, np.float32)
    >>> mx, my = warp_coords(one, one, zero, one, 1.0, 2.0)
    >>> mx.tolist(), my.tolist()
    ([1.0], [3.0])
    """
    k = np.asarray(s, np.float32) * np.float32(alpha)
    return x + ux * k, y + uy * k


def warp(image: ArrayLike, s: ArrayLike, ux: np.ndarray, uy: np.ndarray,
         alpha: float) -> np.ndarray:
    """warp(I, s, u, α) = I(p + u(p)·s·α) (§3.4.2), bilinear lookup, edges clamped.

    Parameters
    ----------
    image : (H, W) or (H, W, C) array_like
        The texture channel I.
    s : float or (H, W) array_like
        A scalar (uniform warp) or a noise lookup.
    ux, uy : (H, W) ndarray
        The unit tangent u(p).
    alpha : float
        α, the global warp magnitude, px.

    Returns
    -------
    ndarray of float32
        The warped texture, shape of ``image``.

    Notes
    -----
    ``cv2.remap`` interpolates with weights quantised to 1/32 px; the shader itself warps
    its sample position (:func:`warp_coords`) and reads the grain with
    :func:`~texsketch.stylization.bilinear_reflect`, the formula the OSL shader has.

    References
    ----------
    .. [1] TexSketch, §3.4.2 "Direction-Guided Warping", Eq. (11).

    Examples
    --------
    >>> img = np.tile(np.arange(8, dtype=np.float32), (8, 1))   # I = x
    >>> one, zero = np.ones((8, 8), np.float32), np.zeros((8, 8), np.float32)
    >>> warp(img, 1.0, one, zero, 2.0)[0].tolist()          # I(p + 2·(1, 0))
    [2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 7.0, 7.0]
    """
    img = np.asarray(image, np.float32)
    h, w = img.shape[:2]
    yy, xx = np.mgrid[0:h, 0:w].astype(np.float32)
    mx, my = warp_coords(xx, yy, ux, uy, s, alpha)
    return cv2.remap(img, mx.astype(np.float32), my.astype(np.float32), cv2.INTER_LINEAR,
                     borderMode=cv2.BORDER_REPLICATE)


def quantize(v: ArrayLike, levels: int, *, mode: str = "paper") -> F32:
    """Q(v, L) = ⌊v/δ⌋·δ with δ = 1/(L − 1) (§3.4.4); ``levels`` < 2 leaves v unchanged.

    Parameters
    ----------
    v : array_like
        Values in [0, 1].
    levels : int
        L, the number of tonal levels.
    mode : {"paper", "all"}
        ``"paper"``: Q of Eq. (14). ``"all"``: L equal bins of [0, 1],
        min(⌊v·L⌋, L − 1)·δ, so every level is reached by a fraction 1/L of the values
        (same output levels 0, δ, ..., 1).

    Returns
    -------
    ndarray of float32
        The quantised values.

    Notes
    -----
    The paper's Q reaches its top level 1 only at v = 1 exactly; ``mode="all"`` is the
    deviation that reaches every level (``Style.quantize_mode``). A tolerance of 1e-5 δ
    keeps exact multiples of δ on their own level despite float32 rounding of v/δ.

    References
    ----------
    .. [1] TexSketch, §3.4.4 "Quantization and Remapping", Eq. (14).

    Examples
    --------
    >>> [round(float(v), 4) for v in quantize(np.array([0.0, 0.32, 0.34, 0.99, 1.0]), 4)]
    [0.0, 0.0, 0.3333, 0.6667, 1.0]
    >>> [round(float(v), 4) for v in quantize(np.array([0.0, 0.3, 0.6, 0.9, 1.0]), 3, mode="all")]
    [0.0, 0.0, 0.5, 1.0, 1.0]
    """
    v = np.asarray(v, np.float32)
    if levels < 2:
        return v
    delta = np.float32(1.0 / (levels - 1))
    if mode == "all":
        k = np.minimum(np.floor(v * np.float32(levels)), np.float32(levels - 1))
        return np.maximum(k, np.float32(0)) * delta
    # a tiny epsilon keeps exact multiples of δ (such as 1.0) on their own level
    return np.floor(v / delta + np.float32(1e-5)) * delta


def smooth_quantize(v: ArrayLike, levels: int, width: float, *,
                    mode: str = "paper") -> F32:
    """Q(v, L) with each step between levels a smoothstep ``width`` pixels wide.

    The hard steps of Q alias into jagged band edges; here a pixel within ``width``/2 px
    of a level threshold (measured with the local gradient |∇v|, so the edge is equally
    sharp wherever the field is steep or flat) blends the two neighbouring levels by
    smoothstep. Far from a threshold the result equals :func:`quantize` exactly, so the
    levels and the band areas are those of Q. ``width`` < 0.001 px is :func:`quantize`.

    Parameters
    ----------
    v : (H, W) array_like
        A field in [0, 1] (2-D: its gradient sets the edge width).
    levels : int
        L, the number of tonal levels.
    width : float
        Width of each anti-aliased step, px.
    mode : {"paper", "all"}
        As for :func:`quantize`.

    Returns
    -------
    (H, W) ndarray of float32
        The quantised field.

    References
    ----------
    .. [1] TexSketch, §3.4.4 "Quantization and Remapping", Eq. (14).

    Examples
    --------
    >>> v = np.tile(np.linspace(0, 1, 11, dtype=np.float32), (3, 1))
    >>> bool(np.allclose(smooth_quantize(v, 3, 0.0), quantize(v, 3)))
    True
    """
    v = np.asarray(v, np.float32)
    if levels < 2 or width < 1e-3:  # narrower than 1/1000 px is the hard step (and a width
        return quantize(v, levels, mode=mode)  # that underflows float32 divided by zero)
    scale = np.float32(levels if mode == "all" else levels - 1)
    x = v * scale
    gy, gx = np.gradient(x)
    grad = np.maximum(np.hypot(gx, gy), np.float32(1e-4))  # threshold units per px
    n = np.rint(x)
    d = (x - n) / grad / np.float32(width) + np.float32(0.5)  # 0..1 across the edge
    t = np.clip(d, 0, 1)
    t = t * t * (3 - 2 * t)
    level = np.clip(n - 1 + t, 0, levels - 1)
    if mode != "all":
        # away from edges this equals ⌊x⌋ (with quantize's epsilon at exact multiples)
        level = np.where(np.abs(x - n) <= grad * np.float32(width / 2), level,
                         np.minimum(np.floor(x + np.float32(1e-5)), levels - 1))
    else:
        level = np.where(np.abs(x - n) <= grad * np.float32(width / 2), level,
                         np.minimum(np.floor(x), levels - 1))
    return (level / np.float32(levels - 1)).astype(np.float32)


def remap(v: ArrayLike, A: float, B: float, m: float, M: float) -> F32:
    """remap(v, A, B, m, M) = m + (M − m)·(v − A)/(B − A) (§3.4.4).

    Parameters
    ----------
    v : array_like
        Values in the source domain [A, B].
    A, B : float
        The source domain.
    m, M : float
        The target range.

    Returns
    -------
    ndarray of float32
        The remapped values (not clipped).

    References
    ----------
    .. [1] TexSketch, §3.4.4 "Quantization and Remapping", Eq. (15).

    Examples
    --------
    >>> remap(np.array([0.0, 0.5, 1.0]), 0, 1, 2, 4).tolist()
    [2.0, 3.0, 4.0]
    """
    v = np.asarray(v, np.float32)
    return np.float32(m) + np.float32(M - m) * (v - np.float32(A)) / np.float32(B - A)


# --- stochastic primitives (§3.4.3) ------------------------------------------------------
def _lattice(shape, dx: float, dy: float, margin: float):
    """Cell indices (i, j) of a lattice with steps (Δx, Δy) covering the image + margin."""
    h, w = shape
    i = np.arange(math.floor(-margin / dx), math.ceil((w + margin) / dx) + 1)
    j = np.arange(math.floor(-margin / dy), math.ceil((h + margin) / dy) + 1)
    return np.meshgrid(i, j)


def _label_at(labels, x, y):
    """Region label at (x, y) (nearest pixel), 0 outside the image."""
    h, w = labels.shape
    xi = np.rint(x).astype(np.int64)
    yi = np.rint(y).astype(np.int64)
    ok = (xi >= 0) & (xi < w) & (yi >= 0) & (yi < h)
    out = np.zeros(xi.shape, labels.dtype)
    out[ok] = labels[yi[ok], xi[ok]]
    return out, np.clip(xi, 0, w - 1), np.clip(yi, 0, h - 1)


#: Window pixels evaluated at once by :func:`_splat_max` (bounds its temporaries).
_SPLAT_CHUNK = SPLAT_CHUNK_PIXELS


def _splat_max(out: F32, labels: np.ndarray, owner: np.ndarray, cx: np.ndarray,
               cy: np.ndarray, radius: int,
               coverage: Callable[[F32, F32, np.ndarray], np.ndarray],
               bounds: tuple[np.ndarray, ...] | None = None) -> F32:
    """Max-composite primitive coverage into ``out``, each clipped to its owner region.

    Evaluates ``coverage(px, py, k)`` for every pixel (px, py) of a (2R+1)² window
    around each primitive — the same per-pixel function the OSL shader evaluates over
    neighbouring lattice cells — and keeps the per-pixel maximum. ``px``, ``py`` and
    ``k`` (the primitive of each pixel) are flat arrays of the window pixels that lie in
    the image, in the primitive's own region and, with ``bounds`` = (x_lo, x_hi, y_lo,
    y_hi) per primitive, inside that box (outside it the coverage must be 0): only the
    pixels of the window ∩ image ∩ box are enumerated. The primitives go in chunks of
    about ``_SPLAT_CHUNK`` pixels (the maximum does not depend on the order).
    """
    if not len(owner):
        return out
    h, w = labels.shape
    # each primitive's window ∩ image ∩ box, as integer pixel ranges (a box edge is a
    # whole number: x ≥ x_lo ⇔ x ≥ ⌈x_lo⌉, x ≤ x_hi ⇔ x ≤ ⌊x_hi⌋)
    xc, yc = np.rint(cx).astype(np.int64), np.rint(cy).astype(np.int64)
    x0, x1 = np.maximum(xc - radius, 0), np.minimum(xc + radius, w - 1)
    y0, y1 = np.maximum(yc - radius, 0), np.minimum(yc + radius, h - 1)
    if bounds is not None:
        xlo, xhi, ylo, yhi = bounds
        x0 = np.maximum(x0, np.clip(np.ceil(xlo), -1, w).astype(np.int64))
        x1 = np.minimum(x1, np.clip(np.floor(xhi), -1, w).astype(np.int64))
        y0 = np.maximum(y0, np.clip(np.ceil(ylo), -1, h).astype(np.int64))
        y1 = np.minimum(y1, np.clip(np.floor(yhi), -1, h).astype(np.int64))
    bw = np.maximum(x1 - x0 + 1, 0)
    n = bw * np.maximum(y1 - y0 + 1, 0)
    ends = np.cumsum(n)
    k0 = 0
    while k0 < len(owner):  # whole primitives, about _SPLAT_CHUNK pixels at a time
        done = int(ends[k0 - 1]) if k0 else 0
        k1 = max(k0 + 1, int(np.searchsorted(ends, done + _SPLAT_CHUNK, side="right")))
        k = np.repeat(np.arange(k0, k1), n[k0:k1])
        i = np.arange(len(k)) - np.repeat(ends[k0:k1] - n[k0:k1] - done, n[k0:k1])
        k0 = k1
        if not len(k):
            continue
        row = bw[k]
        py = y0[k] + i // row
        px = x0[k] + i % row
        own = labels[py, px] == owner[k]
        px, py, k = px[own], py[own], k[own]
        cov = coverage(px.astype(np.float32), py.astype(np.float32), k)
        pos = cov > 0
        np.maximum.at(out, (py[pos], px[pos]), cov[pos].astype(np.float32))
    return out


def dot_layer(
    labels: ArrayLike,
    *,
    spacing: float = Style.dot_spacing,
    tau_p: float = Style.dot_tau,
    eta: float = Style.dot_eta,
    r0: float = Style.dot_r0,
    noise_scale: float = Style.dot_noise_scale,
    r_min: float = Style.dot_r_min,
    seed: int = 0,
) -> F32:
    """Stochastic dot stippling (§3.4.3).

    A lattice cell x_ij = (Δ·(i + ½), Δ·(j + ½)) spawns a dot when h(x_ij) < τ_p; its
    centre is q = x_ij + η·N(x_ij, ξ) and its radius r = r_0·N(x_ij / s), where N is
    simplex noise — for the radius remapped from [−1, 1] to [r_min, 1] so radii stay
    positive. Coverage is anti-aliased over one pixel, clipped to the region of q.

    Parameters
    ----------
    labels : (H, W) array_like of int
        Region map (0 = no region); a dot is clipped to the region of its centre q.
    spacing : float
        Δ, the lattice step, px.
    tau_p : float
        τ_p, the spawning threshold (share of cells with a dot).
    eta : float
        η, the displacement of q, px.
    r0 : float
        r_0, the base radius, px.
    noise_scale : float
        s, the spatial scale of the radius noise, px.
    r_min : float
        The smallest radius factor (𝒩 is remapped from [−1, 1] to [r_min, 1]).
    seed : int
        ξ; ``seed + 1 .. seed + 3`` seed the three noise fields.

    Returns
    -------
    (H, W) ndarray of float32
        Coverage in [0, 1].

    Notes
    -----
    Deviations from Eq. (12): x_ij is the cell centre (the paper's "grid cell
    coordinate" leaves it open); 𝒩(x_ij, ξ) is evaluated at the lattice coordinates
    (i + ½, j + ½), with one seed per coordinate of q; and r_0·𝒩 is remapped to
    [r_min·r_0, r_0] (𝒩 ∈ [−1, 1] would give negative radii).

    References
    ----------
    .. [1] TexSketch, §3.4.3 "Stochastic Primitives", Eq. (12).

    Examples
    --------
    >>> from skimage.draw import disk
    >>> lab = np.zeros((32, 32), np.int32); lab[disk((16, 16), 12)] = 1
    >>> dots = dot_layer(lab, seed=1)
    >>> dots.dtype.name, bool(dots.max() <= 1), bool((dots[lab == 0] == 0).all())
    ('float32', True, True)
    >>> round(float(dots.mean()), 3)
    0.012
    """
    labels = np.asarray(labels)
    out = np.zeros(labels.shape, np.float32)
    if tau_p <= 0 or r0 <= 0:
        return out
    I, J = _lattice(labels.shape, spacing, spacing, eta + r0 + 1)
    cx = (I + 0.5) * spacing
    cy = (J + 0.5) * spacing
    spawn = to_unit(hash2(I, J, seed)) < tau_p
    # float32 like the OSL shader (cx is exact, so this is one float32 addition)
    qx = (cx + eta * simplex2(I + 0.5, J + 0.5, seed + 1)).astype(np.float32)
    qy = (cy + eta * simplex2(I + 0.5, J + 0.5, seed + 2)).astype(np.float32)
    r = r0 * remap(simplex2(cx / noise_scale, cy / noise_scale, seed + 3), -1, 1, r_min, 1)
    owner, _, _ = _label_at(labels, qx, qy)
    sel = spawn & (owner > 0)
    qx, qy, r = (v[sel].astype(np.float32) for v in (qx, qy, r))
    owner = owner[sel]
    check_primitives("dots", len(owner), int(math.ceil(r0 + 1)), labels.shape,
                     settings=f"dot_spacing={spacing:g}, dot_r0={r0:g}")

    def coverage(px, py, k):
        d = np.hypot(px - qx[k], py - qy[k])
        return np.clip(r[k] + 0.5 - d, 0.0, 1.0)

    return _splat_max(out, labels, owner, qx, qy, int(math.ceil(r0 + 1)), coverage)


def stroke_layer(
    labels: ArrayLike,
    dir_unit: ArrayLike,
    *,
    spacing: tuple[float, float] = Style.stroke_spacing,
    tau_p: float = Style.stroke_tau,
    length: float = Style.stroke_length,
    width: float = Style.stroke_width,
    eta: float = Style.stroke_eta,
    min_length: float = Style.stroke_min_length,
    taper: float = Style.stroke_taper,
    strength_min: float = Style.stroke_strength_min,
    seed: int = 0,
) -> F32:
    """Contour-aligned strokes (§3.4.3).

    On a coarser lattice, a cell spawns a stroke when h(x_ij) < τ_p. It starts at
    x_0 = (Δx·i, Δy·j) (jittered by η·N like the dots) and runs to
    x_1 = x_0 + ℓ·u(x_0)·N(x_0, ξ), with N remapped to [min_length, 1] (a length
    factor) and u the direction field: strokes follow the region contours. Each
    stroke bends once, at its midpoint, to the direction there, so it also follows
    curved contours; its pressure tapers toward both ends.

    Parameters
    ----------
    labels : (H, W) ndarray of int
        Region map; a stroke is clipped to the region of x_0.
    dir_unit : (H, W) ndarray of float
        a(p) = M_dir / 255 in [0, 1].
    spacing : tuple of float
        (Δx, Δy), the lattice steps, px.
    tau_p : float
        τ_p, the spawning threshold.
    length : float
        ℓ, the full stroke length, px.
    width : float
        Stroke width, px.
    eta : float
        Jitter of x_0, px.
    min_length : float
        𝒩(x_0, ξ) is remapped from [−1, 1] to [min_length, 1].
    taper : float
        Pressure falloff toward both ends (0 = none, 1 = zero at the ends).
    strength_min : float
        Each stroke's strength is drawn in [strength_min, 1] from the hash of its cell.
    seed : int
        ξ; ``seed + 1 .. seed + 4`` seed the jitter, length and strength.

    Returns
    -------
    (H, W) ndarray of float32
        Coverage in [0, 1].

    Notes
    -----
    Deviations from Eq. (13): x_0 is jittered like the dots, the length factor 𝒩 is
    remapped to [min_length, 1] (a negative 𝒩 would reverse the stroke), the stroke
    bends once at its midpoint to u there and its coverage tapers and varies in
    strength; the paper's straight x_0 → x_1 is ``taper=0`` with a straight contour.

    References
    ----------
    .. [1] TexSketch, §3.4.3 "Stochastic Primitives", Eq. (13).

    Examples
    --------
    >>> from skimage.draw import disk
    >>> lab = np.zeros((32, 32), np.int32); lab[disk((16, 16), 14)] = 1
    >>> a = np.full((32, 32), 0.5, np.float32)          # u = (1, 0) everywhere
    >>> s = stroke_layer(lab, a, seed=2)
    >>> s.dtype.name, bool(s.max() <= 1), bool((s[lab == 0] == 0).all())
    ('float32', True, True)
    """
    labels = np.asarray(labels)
    out = np.zeros(labels.shape, np.float32)
    if tau_p <= 0 or length <= 0 or width <= 0:
        return out
    dxs, dys = (float(spacing[0]), float(spacing[1]))
    I, J = _lattice(labels.shape, dxs, dys, eta + 1)
    spawn = to_unit(hash2(I, J, seed)) < tau_p
    x0 = (I * dxs + eta * simplex2(I + 0.5, J + 0.5, seed + 1)).astype(np.float32)
    y0 = (J * dys + eta * simplex2(I + 0.5, J + 0.5, seed + 2)).astype(np.float32)
    owner, xi, yi = _label_at(labels, x0, y0)
    sel = spawn & (owner > 0)
    x0, y0, owner, xi, yi = x0[sel], y0[sel], owner[sel], xi[sel], yi[sel]
    check_primitives("strokes", len(owner), int(math.ceil(0.5 * length + 0.5 * width + 1)),
                     labels.shape, settings=f"stroke_spacing={dxs:g},{dys:g}, "
                     f"stroke_length={length:g}, stroke_width={width:g}")
    ux, uy = direction_vectors(np.asarray(dir_unit)[yi, xi])
    n = remap(simplex2(x0 / dxs + 0.31, y0 / dys + 0.71, seed + 3), -1, 1, min_length, 1)
    half = 0.5 * length * n
    xm, ym = x0 + half * ux, y0 + half * uy
    _, xmi, ymi = _label_at(labels, xm, ym)
    am = np.asarray(dir_unit, np.float32)[ymi, xmi]
    vx, vy = direction_vectors(am)
    # tangents are ±: flip v where it turns by more than 90° from u, i.e. u·v < 0 — decided
    # on the encoded angles (a turn of Δa ∈ (¼, ¾)) so that perpendicular directions, a
    # tie that float rounding of cos/sin would break either way, never flip
    turn = am - np.asarray(dir_unit, np.float32)[yi, xi]
    turn = np.where(turn < 0, turn + np.float32(1.0), turn)
    flip = np.where((turn > 0.25) & (turn < 0.75), -1.0, 1.0).astype(np.float32)
    vx, vy = vx * flip, vy * flip
    x1, y1 = xm + half * vx, ym + half * vy
    f32 = np.float32
    x0, y0, xm, ym, x1, y1 = (v.astype(f32) for v in (x0, y0, xm, ym, x1, y1))
    strength = remap(to_unit(hash2(I[sel], J[sel], seed + 4)), 0, 1, strength_min, 1.0)

    def seg(px, py, ax, ay, bx, by):
        ex, ey = bx - ax, by - ay
        ll = np.maximum(ex * ex + ey * ey, np.float32(1e-6))
        t = np.clip(((px - ax) * ex + (py - ay) * ey) / ll, 0.0, 1.0)
        return np.hypot(px - ax - t * ex, py - ay - t * ey), t

    def coverage(px, py, k):
        d0, t0 = seg(px, py, x0[k], y0[k], xm[k], ym[k])
        d1, t1 = seg(px, py, xm[k], ym[k], x1[k], y1[k])
        first = d0 <= d1
        d = np.where(first, d0, d1)
        t = np.where(first, 0.5 * t0, 0.5 + 0.5 * t1)  # position along the whole stroke
        pressure = np.float32(1.0 - taper) + np.float32(taper) * np.sin(np.float32(np.pi) * t)
        core = np.clip(np.float32(0.5 * width + 0.5) - d, 0.0, 1.0)
        return core * pressure * strength[k]

    cx, cy = xm, ym  # windows centred on the bend cover both halves
    radius = int(math.ceil(0.5 * length + 0.5 * width + 1))
    # the coverage is 0 beyond half the width + ½ px from the polyline, so outside its
    # bounding box grown by that much (and a pixel for the rounding)
    grow = 0.5 * width + 1.5
    bounds = (np.floor(np.minimum(np.minimum(x0, xm), x1) - grow),
              np.ceil(np.maximum(np.maximum(x0, xm), x1) + grow),
              np.floor(np.minimum(np.minimum(y0, ym), y1) - grow),
              np.ceil(np.maximum(np.maximum(y0, ym), y1) + grow))
    return _splat_max(out, labels, owner, cx, cy, radius, coverage, bounds)
