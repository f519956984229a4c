"""``describe()``: the dense descriptor fields of §3.3 for every region of a partition."""

from __future__ import annotations

import math
from typing import Any

import cv2
import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._checks import keyword_settings
from .._regions import Regions
from ..constants import ALPHA_RANGE, HOLE_FRACTION, SIGMA
from ..errors import InputError
from ..memory import check_memory
from ..seeds import check_seed
from ._boundary import _boundary_features, _is_real
from ._fields import Fields
from ._nearest import _nearest_planes, inner_boundary
from ._settings import DescribeSettings

_D = DescribeSettings

__all__ = ["describe", "falloff", "light_angle_from_seed", "fill_small_holes"]


def falloff(d: ArrayLike, *, sigma: float = SIGMA) -> NDArray[np.float64]:
    """The radial distance falloff w(d) = exp(−d/σ) (§3.3, Eq. 1).

    Parameters
    ----------
    d : array_like
        Distances d(p) to the nearest boundary pixel, px.
    sigma : float
        σ, the structural decay, px; the paper's 60 (§3.3.3).

    Returns
    -------
    ndarray of float64
        w(d) in (0, 1].

    Raises
    ------
    InputError
        ``sigma`` is not a positive finite number.

    References
    ----------
    .. [1] TexSketch, §3.3 "Geometric Feature Extraction", Eq. (1).

    Examples
    --------
    >>> [round(float(v), 4) for v in falloff(np.array([0.0, 60.0, 120.0]))]
    [1.0, 0.3679, 0.1353]
    """
    if not (_is_real(sigma) and sigma > 0):
        raise InputError(f"sigma: must be a positive number, got {sigma!r}")
    return np.exp(-np.asarray(d, dtype=np.float64) / sigma)


def light_angle_from_seed(seed: int | np.random.SeedSequence = 0) -> float:
    """The light orientation α ~ U(0, 2π) of §3.3.3, drawn from ``seed``.

    α = ``numpy.random.default_rng(numpy.random.SeedSequence(seed)).uniform(0, 2π)``, so
    the same seed always gives the same light.

    Parameters
    ----------
    seed : int or numpy.random.SeedSequence
        The seed (a non-negative integer) or a seed sequence.

    Returns
    -------
    float
        α in radians, [0, 2π).

    Raises
    ------
    InputError
        ``seed`` is not a non-negative integer.

    References
    ----------
    .. [1] TexSketch, §3.3.3 "Shadow Proxy" (α ~ U(0, 2π), L = (cos α, sin α)).

    Examples
    --------
    >>> light_angle_from_seed(3) == light_angle_from_seed(3)
    True
    >>> 0 <= light_angle_from_seed(0) < 2 * np.pi
    True
    """
    if isinstance(seed, np.random.SeedSequence):
        ss = seed
    else:
        ss = np.random.SeedSequence(check_seed(seed))
    lo, hi = ALPHA_RANGE
    return float(np.random.default_rng(ss).uniform(lo, hi))


def _box_sum(values: np.ndarray, size: int) -> np.ndarray:
    """Sum of ``values (h, w, c)`` over each size × size window (zero outside the array).

    With the values zero outside a region and a last channel equal to the region's mask,
    dividing by that channel gives the box blur restricted to the region: the mean over
    the region's own pixels of each window, so nothing leaks in from outside it.
    """
    return cv2.boxFilter(values, -1, (size, size), normalize=False, borderType=cv2.BORDER_CONSTANT)


def _pool_along_boundary(values: np.ndarray, coords: np.ndarray, shape: tuple[int, int],
                         radius: float) -> np.ndarray:
    """Max of ``values`` (one per boundary pixel) over the boundary pixels within ``radius``."""
    img = np.zeros(shape, np.float32)
    img[coords[:, 0], coords[:, 1]] = values
    r = int(math.floor(radius))
    k = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * r + 1, 2 * r + 1))
    pooled = cv2.dilate(img, k, borderType=cv2.BORDER_CONSTANT, borderValue=0)
    return np.maximum(pooled[coords[:, 0], coords[:, 1]].astype(np.float64), values)


def fill_small_holes(mask: ArrayLike, fraction: float = HOLE_FRACTION) -> NDArray[np.bool_]:
    """The region with its enclosed holes smaller than ``fraction`` of its area filled in.

    A hole is a 4-connected component of the complement of ``mask`` that does not reach
    the array's edge (a seed on a strawberry, an eye in a face: another region, or a line,
    inside this one). Holes with ``area < fraction · mask.sum()`` become part of the
    returned mask, so their outlines are no longer boundary pixels E of the region;
    ``fraction=0`` returns ``mask`` unchanged (the paper: every outline is a boundary).

    Parameters
    ----------
    mask : (H, W) array_like of bool
        The region.
    fraction : float
        Holes with an area below this fraction of the region's are filled.

    Returns
    -------
    (H, W) ndarray of bool
        The region with its small holes filled.

    Notes
    -----
    A deviation from the paper, where every outline of a region is part of its boundary
    E (see ``docs/geometry.md``); ``describe(..., hole_fraction=0)`` is the paper.

    Examples
    --------
    >>> m = np.ones((9, 9), bool); m[4, 4] = False      # one-pixel hole
    >>> bool(fill_small_holes(m, 0.05)[4, 4]), bool(fill_small_holes(m, 0.0)[4, 4])
    (True, False)
    """
    m = np.asarray(mask, bool)
    if fraction <= 0 or m.size == 0:
        return m
    h, w = m.shape
    comp = np.ones((h + 2, w + 2), np.uint8)
    comp[1:-1, 1:-1] = ~m
    n, lab, stats, _ = cv2.connectedComponentsWithStats(comp, connectivity=4)
    lab = np.asarray(lab, np.int32)
    outside = lab[0, 0]
    small = stats[:, cv2.CC_STAT_AREA] < fraction * np.count_nonzero(m)
    small[0] = False  # the region itself (label 0 of the complement)
    small[outside] = False
    if not small[1:].any():
        return m
    return m | small[lab[1:-1, 1:-1]]


def _to_regions(regions: Regions | np.ndarray) -> Regions:
    if isinstance(regions, Regions):
        return regions
    if isinstance(regions, np.ndarray):
        return Regions.from_labels(regions)
    raise InputError(
        f"regions: expected a Regions partition or a label array, got {type(regions).__name__}"
    )


@keyword_settings(DescribeSettings)
def describe(
    regions: Regions | np.ndarray,
    settings: DescribeSettings | None = None,
    *,
    seed: int | np.random.SeedSequence = 0,
    **options: Any,
) -> Fields:
    """Geometric descriptor fields of every region (§3.3), computed per region independently.

    For each region R with boundary pixels E (its pixels with a 4-neighbour outside it),
    every p ∈ R gets its nearest boundary pixel e_p = nearest(p) and
    d(p) = min_{e∈E} ‖p − e‖₂ (Eq. 2), computed in the region's bounding box only. Then

    - distance to edge (§3.3.1): M_global = (d / d_max)^γ (Eq. 3) and
      M_interior = (d / L_nearest(p))^γ with L_e = max{d(p) : nearest(p) = e} (Eq. 4),
      pooled (max) over the boundary pixels within ``span_radius`` of e;
      M_dist = M_interior on interior pixels (d > 0) and M_global elsewhere, i.e. on E,
      where both are 0;
    - curvature (§3.3.2): the ring-intersection value κ_e of
      :func:`~texsketch.geometry.boundary_features` (θ of Eq. 6 mapped by 1 − θ/π,
      averaged along the contour within ``curv_smooth``),
      M_curv(p) = κ_nearest(p) · w(d(p)) with w(d) = exp(−d/σ) (Eq. 1);
    - shadow proxy (§3.3.3): L = (cos α, sin α), n = t turned by 90° (the inward normal),
      s_e = |n·L| (Eq. 7; ``shadow="abs"``) or the half-Lambert s_e = (1 + n·L)/2
      (``shadow="signed"``: 0 on the side facing the light, 1 on the far side),
      M_shadow(p) = s_nearest(p) · w(d(p)) (Eq. 8);
    - direction field (§3.3.4): φ = atan2(t_y, t_x) of the PCA tangent t, propagated with
      the same falloff as the vector t_nearest(p) · w(d(p));

    then the "small box blur" of §3.3 smooths the propagated fields (M_interior, M_curv,
    M_shadow and the direction vectors), as a mean over the region's own pixels, so no value
    leaks across region borders. The direction field is blurred as vectors and converted
    back with atan2, so there is no seam at ±π; the PCA tangent's sign is fixed by orienting
    every t so that n points into the region, so neighbouring boundary pixels agree.

    Enclosed holes smaller than ``hole_fraction`` of the region (seeds, eyes, buttons) are
    filled in before E is taken (:func:`fill_small_holes`), so their outlines do not ring
    the region around them with shading; they stay regions of their own with their own
    fields, and their lines stay drawn. ``hole_fraction=0`` is the paper.

    Vectors are (x, y) = (column, row), y pointing down the image: t = (t_x, t_y),
    n = (−t_y, t_x) (t turned by +90° in this frame), L = (cos α, sin α), and the shader's
    u(p) = (cos φ, sin φ) (§3.4.1) is in the same frame.

    Parameters
    ----------
    regions : Regions or (H, W) ndarray of int
        The partition (a label array is converted with ``Regions.from_labels``).
    settings : DescribeSettings, optional
        Every setting at once (default: the defaults); the keywords below change single
        ones (``describe(regions, settings, sigma=30)``).
    seed : int or numpy.random.SeedSequence
        Draws α ~ U(0, 2π) when ``light_angle`` is not given (:func:`light_angle_from_seed`).

    Returns
    -------
    Fields
        ``(H, W) float32`` maps; 0 outside every region (``nearest`` -1 there); the
        8-bit encodings of §3.3.1 and Eq. (9) are :meth:`Fields.to_uint8`.

    Raises
    ------
    InputError
        Not a partition, a bad seed, a setting out of its range (all checked by
        :class:`~texsketch.geometry.DescribeSettings`), or an image too large for memory.

    Notes
    -----
    Where this deviates from the paper, and the setting that restores it:

    - d(p) by the exact EDT rather than JFA (``nearest="jfa"``): SciPy's exact
      Euclidean distance transform with indices gives exactly the paper's
      d(p) = min ‖p − e‖ (Eq. 2) and on a CPU is 2–3× faster than vectorised jump
      flooding; the paper's Jump Flooding Algorithm (:func:`~texsketch.geometry.jump_flood`)
      is its GPU-friendly approximation (≥ 99.97 % of region pixels exact on the bundled
      samples);
    - L_e pooled over ``span_radius`` px (0), curvature averaged along the contour over
      ``curv_smooth`` px (0), small holes not part of E (``hole_fraction=0``);
    - the direction field is propagated as the vector t·w(d) and blurred as vectors,
      then turned back into φ (the paper propagates the quantised M_dir of Eq. (9)
      "with the same falloff", which is not defined for an angle and would blur across
      the ±π seam); :meth:`Fields.to_uint8` gives M_dir;
    - the shadow proxy may be the signed half-Lambert (``shadow="abs"`` is Eq. (7)).

    The curvature value is 1 − θ/π of Eq. (6) (:func:`curvature_from_angle`).

    References
    ----------
    .. [1] TexSketch, §3.3 "Geometric Feature Extraction", Eq. (1), Eq. (2);
       §3.3.1 Eq. (3), Eq. (4) and M_dist; §3.3.2 Eq. (5), Eq. (6); §3.3.3 Eq. (7),
       Eq. (8); §3.3.4 Eq. (9).
    .. [2] G. Rong, T.-S. Tan, "Jump flooding in GPU with applications to Voronoi
       diagram and distance transform", I3D 2006.

    Examples
    --------
    >>> from skimage.draw import disk
    >>> lab = np.zeros((64, 64), np.int32); lab[disk((32, 32), 20)] = 1
    >>> f = describe(lab, light_angle=0.0)
    >>> float(f.distance[32, 32]), round(float(f.dist_global[32, 32]), 3), f.nearest[0, 0].tolist()
    (19.0, 0.462, [-1, -1])
    >>> bool(f.curv.max() <= 1 and f.shadow.min() >= 0 and np.abs(f.dir).max() <= np.pi)
    True
    """
    regions = _to_regions(regions)
    check_memory("describe", regions.shape)
    cfg = DescribeSettings.from_options(settings, **options)
    if not isinstance(seed, np.random.SeedSequence):
        seed = check_seed(seed)
    pca_radius = cfg.ring_radius if cfg.pca_radius is None else cfg.pca_radius
    alpha = light_angle_from_seed(seed) if cfg.light_angle is None else cfg.light_angle
    labels = regions.labels
    h, w = labels.shape
    if cfg.nearest == "jfa" and max(h, w) > 8192:
        raise InputError(f"regions: JFA supports images up to 8192 px a side, got {(h, w)}")
    d_max = max(1.0, math.hypot(h - 1, w - 1)) if cfg.d_max is None else cfg.d_max
    out = {k: np.zeros((h, w), np.float32) for k in _FIELD_NAMES}
    nearest = np.full((h, w, 2), -1, np.int32)
    for reg in regions:
        _describe_region(reg, labels, out, nearest, cfg, pca_radius=pca_radius, d_max=d_max,
                         light=(math.cos(alpha), math.sin(alpha)),
                         seed=0 if isinstance(seed, np.random.SeedSequence) else seed)
    params = {
        "nearest": cfg.nearest,
        "passes": cfg.passes if cfg.nearest == "jfa" else None,
        "sigma": float(cfg.sigma),
        "gamma": float(cfg.gamma),
        "ring_radius": float(cfg.ring_radius),
        "pca_radius": float(pca_radius),
        "blur": int(cfg.blur),
        "span_radius": float(cfg.span_radius),
        "d_max": float(d_max),
        "curv_fallback": float(cfg.curv_fallback),
        "curv_smooth": float(cfg.curv_smooth),
        "kmeans": cfg.kmeans,
        "shadow": cfg.shadow,
        "hole_fraction": float(cfg.hole_fraction),
        "seed": seed if not isinstance(seed, np.random.SeedSequence) else repr(seed),
        "light_angle": alpha,
    }
    return Fields(**out, nearest=nearest, light_angle=alpha, params=params)


#: The float32 fields :func:`describe` fills region by region (:class:`Fields`' names).
_FIELD_NAMES = ("dist", "dist_global", "dist_interior", "distance", "curv", "shadow", "dir")


def _describe_region(reg: Any, labels: np.ndarray, out: dict[str, np.ndarray],
                     nearest: np.ndarray, cfg: DescribeSettings, *, pca_radius: float,
                     d_max: float, light: tuple[float, float], seed: int) -> None:
    """One region's §3.3 fields (Eq. 1-7), written into ``out`` and ``nearest`` in place."""
    sl = reg.slices
    own = labels[sl] == reg.id
    # the fields are computed on the region with its small holes filled, and kept
    # on the region's own pixels
    m = fill_small_holes(own, cfg.hole_fraction)
    keep = own[m]
    bh, bw = m.shape
    e = inner_boundary(m)
    iy, ix, d = _nearest_planes(e, cfg.nearest, cfg.passes)
    feats = _boundary_features(
        m,
        e,
        ring_radius=float(cfg.ring_radius),
        pca_radius=float(pca_radius),
        curv_fallback=float(cfg.curv_fallback),
        curv_smooth=float(cfg.curv_smooth),
        kmeans=cfg.kmeans,
        seed=seed,
    )
    nb = len(feats.coords)
    # index of nearest(p) among the boundary pixels, for every region pixel p
    slot = np.zeros(bh * bw, np.int64)
    slot[feats.coords[:, 0].astype(np.int64) * bw + feats.coords[:, 1]] = np.arange(nb)
    sel = np.flatnonzero(m)
    ny, nx = iy.ravel()[sel], ix.ravel()[sel]
    j = slot[ny.astype(np.int64) * bw + nx]
    dp = d.ravel()[sel]
    span = np.zeros(nb)  # L_e (Eq. 4)
    np.maximum.at(span, j, dp)
    if cfg.span_radius > 0:
        span = _pool_along_boundary(span, feats.coords, (bh, bw), cfg.span_radius)
    le = span[j]
    m_int = np.where(le > 0, dp / np.where(le > 0, le, 1.0), 0.0) ** cfg.gamma
    wd = np.exp(-dp / cfg.sigma).astype(np.float32)  # w(d) (Eq. 1)
    tx, ty = feats.tangent[:, 0], feats.tangent[:, 1]
    n_dot_l = -ty * np.float32(light[0]) + tx * np.float32(light[1])
    if cfg.shadow == "abs":
        s_e = np.abs(n_dot_l)  # |n·L| (Eq. 7)
    else:  # half-Lambert on the inward normal: 0 facing the light, 1 away from it
        s_e = np.float32(0.5) * (np.float32(1.0) + n_dot_l)
    table = np.stack([feats.curv, s_e, tx, ty], axis=1).astype(np.float32)
    # propagated values f(e_p)·w(d), then the region-restricted box blur
    vals = np.empty((len(sel), 6), np.float32)
    vals[:, 0] = m_int
    np.multiply(table[j], wd[:, None], out=vals[:, 1:5])
    vals[:, 5] = 1.0
    stack = np.zeros((bh * bw, 6), np.float32)
    stack[sel] = vals
    if cfg.blur > 1:
        box = _box_sum(stack.reshape(bh, bw, 6), cfg.blur).reshape(bh * bw, 6)[sel]
        blurred = box[:, :5] / box[:, 5:]
    else:
        blurred = stack[sel, :5]
    vx, vy = blurred[:, 3], blurred[:, 4]
    flat = (vx == 0) & (vy == 0)
    vx = np.where(flat, tx[j], vx)
    vy = np.where(flat, ty[j], vy)
    phi = np.arctan2(vy, vx)
    phi[phi <= -math.pi] = math.pi
    g = np.clip((dp / d_max) ** cfg.gamma, 0.0, 1.0)  # M_global (Eq. 3)
    mi = np.clip(blurred[:, 0], 0.0, 1.0)  # M_interior (Eq. 4)
    out["dist_global"][sl][own] = g[keep]
    out["dist_interior"][sl][own] = mi[keep]
    out["dist"][sl][own] = np.where(dp > 0, mi, g)[keep]
    out["distance"][sl][own] = dp[keep]
    out["curv"][sl][own] = np.clip(blurred[keep, 1], 0.0, 1.0)
    out["shadow"][sl][own] = np.clip(blurred[keep, 2], 0.0, 1.0)
    out["dir"][sl][own] = phi[keep]
    nearest[..., 0][sl][own] = ny[keep] + sl[0].start
    nearest[..., 1][sl][own] = nx[keep] + sl[1].start
