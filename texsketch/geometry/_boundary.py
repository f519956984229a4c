"""Per-boundary-pixel descriptors of §3.3.2: ring-intersection angle θ, curvature, PCA tangent."""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass
from functools import lru_cache

import cv2
import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..constants import CURV_FALLBACK, CURV_SMOOTH, KMEANS_K, RING_RADIUS
from ._nearest import _as_bool_image, _zero_pad, inner_boundary
from ._settings import KMEANS, DescribeSettings

__all__ = ["BoundaryFeatures", "boundary_features", "curvature_from_angle", "KMEANS"]

#: A circle sample meets the contour where the bilinear interpolation of E's indicator is at
#: least this: a band about one pixel wide, centred on the contour, with no pinch at diagonal
#: steps (at ½ the band pinches to zero width between diagonal neighbours).
HIT_LEVEL = 0.25



@dataclass(frozen=True)
class BoundaryFeatures:
    """Descriptors of the boundary pixels E of one region (§3.3.2–3.3.4).

    Returned by :func:`boundary_features`. Vectors are ``(x, y)`` = (column, row) pairs,
    the paper's ``t = (t_x, t_y)``; the y axis points down the image rows. The
    properties ``normal`` (n = (−t_y, t_x)) and ``phi`` (φ = atan2(t_y, t_x)) derive from
    the tangent.

    Parameters
    ----------
    coords : (n, 2) ndarray of int32
        ``(y, x)`` of each boundary pixel e ∈ E, in raster order.
    theta : (n,) ndarray of float32
        Ring-intersection angle θ = arccos(clamp(v_A·v_B, -1, 1)) in [0, π] (Eq. 6);
        0 where the ring meets the contour in fewer than two branches.
    curv : (n,) ndarray of float32
        Curvature value in [0, 1]: ``curv_raw`` averaged over the boundary pixels within
        ``curv_smooth`` of e (the value ``describe`` propagates).
    curv_raw : (n,) ndarray of float32
        :func:`curvature_from_angle` (θ) of each pixel; ``curv_fallback`` where the ring
        meets the contour in fewer than two branches.
    branches : (n,) ndarray of int32
        Number of separate arcs in which the ring of radius R meets E.
    tangent : (n, 2) ndarray of float32
        Unit PCA tangent t, oriented so that the normal n = (-t_y, t_x) (t turned by 90°)
        points into the region (toward the local centroid of the region's pixels).
    arms : (n, 2, 2) ndarray of float32
        The unit arms v_A, v_B (Eq. 5); 0 where there are fewer than two branches.
    """

    coords: np.ndarray
    theta: np.ndarray
    curv: np.ndarray
    curv_raw: np.ndarray
    branches: np.ndarray
    tangent: np.ndarray
    arms: np.ndarray

    @property
    def normal(self) -> NDArray[np.float32]:
        """Inward unit normal n = t rotated by 90°: ``(-t_y, t_x)``."""
        return np.stack([-self.tangent[:, 1], self.tangent[:, 0]], axis=1)

    @property
    def phi(self) -> NDArray[np.float32]:
        """φ = atan2(t_y, t_x) in (-π, π] (§3.3.4)."""
        return _angle(self.tangent[:, 0], self.tangent[:, 1])


def curvature_from_angle(theta: ArrayLike) -> np.ndarray:
    """Map the ring-intersection angle θ to a curvature value: ``1 - θ/π``.

    A straight boundary (θ = π) gives 0, a cusp (θ → 0) gives 1, a right-angle corner
    0.5. On a circle of radius ρ the ring of radius R meets the boundary at
    θ = π − 2·arcsin(R / 2ρ), so the value is 2·arcsin(R / 2ρ) / π ≈ R / (πρ).

    Parameters
    ----------
    theta : array_like
        θ in [0, π] (Eq. 6).

    Returns
    -------
    ndarray
        The curvature value in [0, 1] (float64 for Python floats).

    Notes
    -----
    The paper computes θ (Eq. (6)) and calls the propagated result the curvature mask
    but gives no map from θ to it; ``1 − θ/π`` is this module's choice (linear, 0 on a
    straight line, 1 at a cusp).

    References
    ----------
    .. [1] TexSketch, §3.3.2 "Boundary Curvature", Eq. (6).

    Examples
    --------
    >>> float(curvature_from_angle(np.pi)), float(curvature_from_angle(np.pi / 2))
    (0.0, 0.5)
    """
    return 1.0 - np.asarray(theta) / math.pi


def _angle(x: np.ndarray, y: np.ndarray) -> NDArray[np.float32]:
    """atan2(y, x) mapped into (-π, π]."""
    a = np.arctan2(y, x).astype(np.float32)
    a[a <= -math.pi] = math.pi
    return a


@lru_cache(maxsize=32)
def _ring_samples(radius: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Samples of the circle of radius R and their hit tables.

    ``ceil(4πR)`` equally spaced angles (two samples per pixel of arc), counter-clockwise in
    (x, y) from angle 0. Returns the points ``(M, 2)`` as (x, y) floats, the offsets
    (dy, dx) of the top-left pixel of the 2×2 cell around each point and a table
    ``(M, 16)``: whether the bilinear interpolation at the point reaches :data:`HIT_LEVEL`,
    for each of the 16 patterns of E on the cell (bit j = corner j in raster order).
    """
    m = int(math.ceil(4 * math.pi * radius))
    beta = np.arange(m) * (2 * math.pi / m)
    px, py = radius * np.cos(beta), radius * np.sin(beta)
    x0, y0 = np.floor(px), np.floor(py)
    fx, fy = px - x0, py - y0
    w = np.stack([(1 - fy) * (1 - fx), (1 - fy) * fx, fy * (1 - fx), fy * fx], axis=1)
    bits = (np.arange(16)[:, None] >> np.arange(4)[None, :]) & 1  # (16, 4): pattern -> corners
    lut = (w @ bits.T) >= HIT_LEVEL - 1e-9  # (M, 16): does the sample hit, given the pattern
    return np.stack([px, py], axis=1), y0.astype(np.int64), x0.astype(np.int64), lut


@lru_cache(maxsize=32)
def _disk_offsets(radius: float) -> tuple[np.ndarray, np.ndarray]:
    """Offsets (dy, dx) of the pixels of the disk of ``radius`` around 0."""
    r = int(math.floor(radius))
    dy, dx = np.mgrid[-r : r + 1, -r : r + 1]
    sel = dy * dy + dx * dx <= radius * radius
    return dy[sel].astype(np.int64), dx[sel].astype(np.int64)


def _initial_partition(pts: np.ndarray, hits: np.ndarray, starts: np.ndarray) -> np.ndarray:
    """Deterministic initial first cluster of each row for :func:`_two_means_batched`.

    The optimal 2-means split of points on a circle is cut by a straight line, so each
    cluster is a run of consecutive samples around the ring. Two arcs (the common case):
    the arc that starts first in angle order. Three or more: every split of the arcs into
    two circular runs of whole arcs is scored by the k-means objective
    (SSE = Σ|p|² − |S_A|²/n_A − |S_B|²/n_B, S the cluster sums) and the best one is kept
    (ties → the first in enumeration order); Lloyd iterations then refine it.
    """
    col = np.arange(hits.shape[1])
    s0 = np.argmax(starts, axis=1)  # where the first arc starts ...
    e0 = np.argmax(~hits & (col >= s0[:, None]), axis=1)  # ... and the first miss after it
    e0 = np.where(hits[np.arange(len(s0)), e0], hits.shape[1], e0)  # no miss: to the end
    first = hits & (col >= s0[:, None]) & (col < e0[:, None])
    r = np.count_nonzero(starts, axis=1)
    many = r > 2
    if many.any():
        arc = np.cumsum(starts[many], axis=1, dtype=np.int16)
        h, a_, rm = hits[many], arc, r[many]
        a_ = np.where(a_ == 0, rm[:, None], a_)  # samples before the first start wrap
        px, py = pts[:, 0], pts[:, 1]
        hf = h.astype(np.float64)
        cnt, sx, sy = hf.sum(1), hf @ px, hf @ py
        best = np.full(len(rm), -np.inf)
        choice = a_ == 1
        top = int(rm.max())
        for i in range(1, top + 1):
            for j in range(i + 1, top + 1):
                ok = j <= rm
                if not ok.any():
                    continue
                sel = h & (a_ >= i) & (a_ < j)
                sf = sel.astype(np.float64)
                na = sf.sum(1)
                ax, ay = sf @ px, sf @ py
                nb = cnt - na
                score = (ax * ax + ay * ay) / np.maximum(na, 1) + (
                    (sx - ax) ** 2 + (sy - ay) ** 2
                ) / np.maximum(nb, 1)
                better = ok & (na > 0) & (nb > 0) & (score > best + 1e-9)
                best = np.where(better, score, best)
                choice[better] = sel[better]
        first[many] = choice
    return first


def _two_means_batched(pts: np.ndarray, hits: np.ndarray, first: np.ndarray, *,
                       max_iter: int = 100) -> np.ndarray:
    """Lloyd 2-means of the hit points of many rings at once (one row per boundary pixel).

    pts : (M, 2) float64, the circle samples (x, y); hits : (n, M) bool, which samples of
    each row are points of its set; first : (n, M) bool, the initial first cluster (a
    non-empty proper subset of each row's hits, from :func:`_initial_partition`). Then
    Lloyd iterations until no assignment changes; a point equidistant
    from both centres goes to the first. Dense NumPy throughout (matrix–vector products,
    no per-row Python loop). Returns the centres ``(n, 2, 2)``.
    """
    px, py = pts[:, 0].astype(np.float32), pts[:, 1].astype(np.float32)
    hf = hits.astype(np.float32)
    cnt = np.count_nonzero(hits, axis=1).astype(np.float64)
    sx, sy = (hf @ px).astype(np.float64), (hf @ py).astype(np.float64)
    n = hits.shape[0]
    centres = np.zeros((n, 2, 2))
    rows = np.arange(n)
    a, h = first & hits, hits
    for _ in range(max_iter):
        af = a.astype(np.float32)
        na = np.count_nonzero(a, axis=1).astype(np.float64)
        nb = cnt[rows] - na
        ax, ay = (af @ px).astype(np.float64), (af @ py).astype(np.float64)
        bx, by = sx[rows] - ax, sy[rows] - ay
        ha, hb = na > 0, nb > 0
        prev = centres[rows]
        cax = np.where(ha, ax / np.maximum(na, 1), prev[:, 0, 0])
        cay = np.where(ha, ay / np.maximum(na, 1), prev[:, 0, 1])
        cbx = np.where(hb, bx / np.maximum(nb, 1), prev[:, 1, 0])
        cby = np.where(hb, by / np.maximum(nb, 1), prev[:, 1, 1])
        centres[rows] = np.stack([np.stack([cax, cay], 1), np.stack([cbx, cby], 1)], 1)
        # |p − ca|² ≤ |p − cb|²  ⇔  2·p·(ca − cb) ≥ |ca|² − |cb|²
        proj = np.multiply.outer((2 * (cax - cbx)).astype(np.float32), px)
        proj += np.multiply.outer((2 * (cay - cby)).astype(np.float32), py)
        thr = (cax * cax + cay * cay - cbx * cbx - cby * cby).astype(np.float32)
        new = proj >= thr[:, None]
        new &= h
        moved = (new != a).any(1)
        if not moved.any():
            break
        rows, a, h = rows[moved], new[moved], h[moved]
    return centres


def _two_means_opencv(pts: np.ndarray, hits: np.ndarray, *, seed: int) -> np.ndarray:
    """Reference: one ``cv2.kmeans(k=2)`` per row (slow; for checking the batched one)."""
    n = hits.shape[0]
    centres = np.zeros((n, 2, 2))
    criteria = (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_MAX_ITER, 100, 1e-6)
    cv2.setRNGSeed(int(seed))
    for i in range(n):
        p = pts[hits[i]].astype(np.float32)
        if len(p) < KMEANS_K:
            continue
        _, _, c = cv2.kmeans(p, KMEANS_K, None, criteria, 5, cv2.KMEANS_PP_CENTERS)
        centres[i] = c
    return centres


def boundary_features(
    mask: ArrayLike,
    *,
    ring_radius: float = RING_RADIUS,
    pca_radius: float | None = None,
    curv_fallback: float = CURV_FALLBACK,
    curv_smooth: float = CURV_SMOOTH,
    kmeans: str = "batched",
    seed: int = 0,
) -> BoundaryFeatures:
    """Curvature and tangent of every boundary pixel of a region (§3.3.2, Eqs. 5–6).

    For each e ∈ E the circle of radius R around e is sampled (four points per pixel of
    arc); a sample is an intersection point with the contour when the bilinear interpolation
    of E's indicator there is ≥ :data:`HIT_LEVEL` (a band about one pixel wide centred on the
    contour, with no gaps at its diagonal steps, unlike a nearest-pixel test).
    They are split into two branches by k-means (k = 2), giving centroids a, b and unit arms
    v_A = (a − e)/‖a − e‖, v_B = (b − e)/‖b − e‖, θ = arccos(clamp(v_A·v_B, −1, 1)) and the
    curvature value :func:`curvature_from_angle` (θ). A local PCA of the boundary pixels
    within ``pca_radius`` of e gives the smoothed tangent t (principal axis); it is oriented
    so that n = (−t_y, t_x) points toward the local centroid of the region's pixels.

    Parameters
    ----------
    mask : (H, W) array_like of bool
        The region.
    ring_radius : float
        R in pixels (the paper gives no value; default :data:`texsketch.constants.RING_RADIUS`).
    pca_radius : float, optional
        Radius of the PCA neighbourhood; default ``ring_radius``.
    curv_fallback : float
        Curvature given to boundary pixels whose ring meets E in fewer than two separate
        arcs (line ends, regions smaller than the ring): 1, as for a cusp (θ = 0), since
        there the contour turns back within R.
    curv_smooth : float
        Radius (px) of the mean of the curvature over neighbouring boundary pixels; 0 keeps
        the per-pixel values. The ring-intersection angle is quantised by the pixel grid
        (about ±0.05 per pixel on a circle); averaging within 2 px halves that noise, which
        the propagation would otherwise draw as radial streaks, and lowers a right-angle
        corner from 0.5 to about 0.44.
    kmeans : {"batched", "opencv"}
        ``"batched"``: all boundary pixels at once in NumPy, deterministically seeded
        (initial partition from the ring's arcs or farthest-point seeding; see
        ``_initial_partition``). ``"opencv"``: one ``cv2.kmeans`` call per pixel with
        k-means++ seeded from ``seed`` (slow; the reference the tests compare against).
    seed : int
        RNG seed of the ``"opencv"`` back end.

    Returns
    -------
    BoundaryFeatures
        θ, curvature, arms and the oriented tangent of every pixel of E.

    Raises
    ------
    InputError
        A mask that is not 2-D, or a setting out of its range (the ranges of
        :class:`~texsketch.geometry.DescribeSettings`).

    Notes
    -----
    Where the paper leaves a choice: R (default :data:`~texsketch.constants.RING_RADIUS`),
    what counts as an intersection (the bilinear band above), the size of the PCA
    neighbourhood, and what a ring meeting the contour in fewer than two arcs gives
    (``curv_fallback``). Deviation: the per-pixel curvature is averaged along the
    contour within ``curv_smooth`` (0 = the paper). The normal n of Eq. (7) is the
    tangent turned by +90° in the image frame (x right, y down; clockwise on screen,
    where §3.3.3 says counter-clockwise), and the tangent's sign is chosen so that n
    points toward the local centroid of the region, as §3.3.2 says: n is the inward
    normal whichever the sense of the turn, which only decides the sign of t (φ or
    φ + π). Eq. (7) itself, s_e = |n·L|, is taken in
    :func:`~texsketch.geometry.describe`.

    References
    ----------
    .. [1] TexSketch, §3.3.2 "Boundary Curvature", Eq. (5), Eq. (6); §3.3.3 "Shadow Proxy",
       the normal n of Eq. (7).

    Examples
    --------
    >>> from skimage.draw import disk
    >>> m = np.zeros((61, 61), bool); m[disk((30, 30), 25)] = True
    >>> f = boundary_features(m, ring_radius=6)
    >>> bool(np.all(f.branches == 2)), round(float(f.curv.mean()), 2)
    (True, 0.08)
    >>> round(float(curvature_from_angle(np.pi - 2 * np.arcsin(6 / (2 * 25)))), 2)  # analytic
    0.08
    """
    m = _as_bool_image(mask, "mask")
    _check_feature_params(ring_radius, pca_radius, curv_fallback, kmeans, curv_smooth)
    return _boundary_features(
        m,
        inner_boundary(m),
        ring_radius=float(ring_radius),
        pca_radius=float(ring_radius if pca_radius is None else pca_radius),
        curv_fallback=float(curv_fallback),
        curv_smooth=float(curv_smooth),
        kmeans=kmeans,
        seed=seed,
    )


def _is_real(x: object) -> bool:
    return isinstance(x, numbers.Real) and not isinstance(x, bool) and math.isfinite(x)


def _check_feature_params(ring_radius: float, pca_radius: float | None, curv_fallback: float,
                          kmeans: str, curv_smooth: float = 0.0) -> None:
    DescribeSettings(ring_radius=ring_radius, pca_radius=pca_radius,
                     curv_fallback=curv_fallback, kmeans=kmeans, curv_smooth=curv_smooth)


def _boundary_features(
    m: np.ndarray, e: np.ndarray, *, ring_radius: float, pca_radius: float,
    curv_fallback: float, kmeans: str, seed: int, curv_smooth: float = 0.0
) -> BoundaryFeatures:
    """:func:`boundary_features` on a validated mask ``m`` with its boundary ``e``."""
    pts, ry, rx, rw = _ring_samples(float(ring_radius))
    qy, qx = _disk_offsets(float(pca_radius))
    pad = int(max(np.abs(ry).max(), np.abs(qy).max(), math.ceil(curv_smooth))) + 2
    mp = _zero_pad(m, pad)
    ep = _zero_pad(e, pad)
    wp = mp.shape[1]
    flat = np.flatnonzero(ep)
    n = flat.size
    coords = np.stack([flat // wp - pad, flat % wp - pad], axis=1).astype(np.int32)

    # ring intersection: the 2x2 pattern of E at each sample, looked up in the hit table ----
    e8 = ep.view(np.uint8)
    cell = np.zeros_like(e8)
    cell[:-1, :-1] = e8[:-1, :-1] | (e8[:-1, 1:] << 1) | (e8[1:, :-1] << 2) | (e8[1:, 1:] << 3)
    pattern = cell.ravel()[flat[:, None] + (ry * wp + rx)[None, :]]
    hits = rw.ravel()[pattern + (16 * np.arange(rw.shape[0]))[None, :]]
    starts = hits & ~np.roll(hits, 1, axis=1)  # an arc starts where the previous sample missed
    branches = np.count_nonzero(starts, axis=1).astype(np.int32)
    branches[hits.all(1)] = 1  # the whole ring lies on E: one branch
    ok = branches >= 2
    centres = np.zeros((n, 2, 2))
    if ok.any():
        h_ok = hits[ok]
        if kmeans == "batched":
            centres[ok] = _two_means_batched(pts, h_ok, _initial_partition(pts, h_ok, starts[ok]))
        else:
            centres[ok] = _two_means_opencv(pts, h_ok, seed=seed)
    norms = np.linalg.norm(centres, axis=2, keepdims=True)
    ok &= np.all(norms[:, :, 0] > 1e-9, axis=1)
    arms = np.where(ok[:, None, None], centres / np.maximum(norms, 1e-12), 0.0)
    theta = np.where(ok, np.arccos(np.clip((arms[:, 0] * arms[:, 1]).sum(1), -1.0, 1.0)), 0.0)
    curv_raw = np.where(ok, curvature_from_angle(theta), curv_fallback)
    curv = curv_raw
    if curv_smooth > 0 and n:
        sy_, sx_ = _disk_offsets(float(curv_smooth))
        kimg = np.zeros(ep.size)
        kimg[flat] = curv_raw
        nbr = flat[:, None] + (sy_ * wp + sx_)[None, :]
        curv = kimg[nbr].sum(1) / np.count_nonzero(ep.ravel()[nbr], axis=1)

    # local PCA tangent, oriented toward the region ---------------------------------------
    code = (e8 | (mp.view(np.uint8) << 1)).ravel()  # bit 0: in E, bit 1: in the region
    near = code[flat[:, None] + (qy * wp + qx)[None, :]]
    # moments by matrix–vector products (small gemm calls spin up BLAS threads for nothing)
    basis = [np.ones_like(qx), qx, qy, qx * qx, qx * qy, qy * qy]
    on_e = (near & 1).astype(np.float32)
    mom = np.stack([on_e @ b.astype(np.float32) for b in basis], axis=1).astype(np.float64)
    cnt = mom[:, 0]
    mx, my = mom[:, 1] / cnt, mom[:, 2] / cnt
    cxx = mom[:, 3] / cnt - mx * mx
    cxy = mom[:, 4] / cnt - mx * my
    cyy = mom[:, 5] / cnt - my * my
    psi = 0.5 * np.arctan2(2.0 * cxy, cxx - cyy)
    tx, ty = np.cos(psi), np.sin(psi)
    in_r = (near >> 1).astype(np.float32)
    inside = np.stack([in_r @ qx.astype(np.float32), in_r @ qy.astype(np.float32)], axis=1)
    inside = inside.astype(np.float64)  # Σ offsets of the region's pixels in the disk
    side = -ty * inside[:, 0] + tx * inside[:, 1]  # n·(local centroid - e), times the count
    tie = np.abs(side) <= 1e-6 * (1.0 + np.abs(inside).sum(1))
    flip = np.where(tie, (tx < 0) | ((tx == 0) & (ty < 0)), side < 0)
    tx = np.where(flip, -tx, tx)
    ty = np.where(flip, -ty, ty)
    tangent = np.stack([tx, ty], axis=1)

    return BoundaryFeatures(
        coords=coords,
        theta=theta.astype(np.float32),
        curv=curv.astype(np.float32),
        curv_raw=curv_raw.astype(np.float32),
        branches=branches,
        tangent=tangent.astype(np.float32),
        arms=arms.astype(np.float32),
    )
