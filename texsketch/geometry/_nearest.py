"""Nearest boundary pixel e_p = nearest(p) and d(p) (§3.3): Jump Flooding and exact EDT."""

from __future__ import annotations

import cv2
import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy import ndimage as ndi

from ..errors import InputError
from ._settings import JFA_PASSES, NEAREST_METHODS

__all__ = ["inner_boundary", "jump_flood", "nearest_boundary", "JFA_PASSES", "NEAREST_METHODS"]

def _as_bool_image(a: ArrayLike, name: str) -> NDArray[np.bool_]:
    arr = np.asarray(a)
    if arr.ndim != 2:
        raise InputError(f"{name}: expected a 2-D array, got shape {arr.shape}")
    if arr.dtype != bool:
        if not (np.issubdtype(arr.dtype, np.integer) or np.issubdtype(arr.dtype, np.floating)):
            raise InputError(f"{name}: expected a boolean mask, got dtype {arr.dtype}")
        arr = arr != 0
    return arr


def _zero_pad(a: np.ndarray, pad: int) -> np.ndarray:
    """``np.pad(a, pad)`` with zeros, without np.pad's per-call overhead."""
    out = np.zeros((a.shape[0] + 2 * pad, a.shape[1] + 2 * pad), a.dtype)
    out[pad : pad + a.shape[0], pad : pad + a.shape[1]] = a
    return out


def inner_boundary(mask: ArrayLike) -> NDArray[np.bool_]:
    """The boundary set E of a region: its pixels with a 4-neighbour outside it.

    Pixels beyond the array edge count as outside, so a region touching the edge has
    boundary pixels there (the same set as ``Regions.boundaries(mode="inner")``).

    Parameters
    ----------
    mask : (H, W) array_like of bool
        The region.

    Returns
    -------
    (H, W) ndarray of bool
        E.

    Raises
    ------
    InputError
        ``mask`` is not a 2-D boolean or numeric array.

    References
    ----------
    .. [1] TexSketch, §3.3.1 "Distance to Edge" (E, the boundary contour of a region).

    Examples
    --------
    >>> m = np.zeros((5, 5), bool); m[1:4, 1:4] = True
    >>> inner_boundary(m).astype(int)
    array([[0, 0, 0, 0, 0],
           [0, 1, 1, 1, 0],
           [0, 1, 0, 1, 0],
           [0, 1, 1, 1, 0],
           [0, 0, 0, 0, 0]])
    """
    m = _as_bool_image(mask, "mask")
    p = _zero_pad(m, 1)
    interior = p[:-2, 1:-1] & p[2:, 1:-1] & p[1:-1, :-2] & p[1:-1, 2:]
    return m & ~interior


def jump_flood(seeds: ArrayLike, *,
               passes: str = "jfa+2") -> tuple[NDArray[np.int32], NDArray[np.float32]]:
    """Nearest seed pixel of every pixel by the Jump Flooding Algorithm (Rong & Tan 2006).

    Vectorised NumPy JFA: for each step length k of N/2, N/4, ..., 1 (N the smallest power
    of two ≥ max(H, W)), every pixel p compares its current seed with the seeds of its eight
    neighbours p + (i·k, j·k), i, j ∈ {-1, 0, 1}, and keeps the nearest. In the halving
    sequence the 3×3 pattern is visited as two 1-D passes (along x, then along y), which
    sees the same nine candidates with four comparisons instead of eight; the extra
    error-correcting passes use the full eight-neighbour step. Updates are in place in a
    fixed order, so results are deterministic; on ties the seed held first is kept.

    Parameters
    ----------
    seeds : (H, W) array_like of bool
        Seed pixels (for §3.3: the boundary set E).
    passes : {"jfa+2", "jfa", "1+jfa", "jfa+1", "1+jfa+2"}
        Pass schedule: plain JFA, or with the extra step-1 pass before ("1+JFA") and/or the
        extra steps 2, 1 after ("JFA+2") that remove most of JFA's residual errors.

    Returns
    -------
    nearest : (H, W, 2) ndarray of int32
        ``(y, x)`` of the nearest seed found; ``-1`` everywhere if there is no seed.
    distance : (H, W) ndarray of float32
        Euclidean distance to it (``inf`` if there is no seed).

    Raises
    ------
    InputError
        A mask that is not 2-D, an unknown schedule, or more than 8192 px a side.

    See Also
    --------
    nearest_boundary : E and the exact (EDT) or JFA nearest boundary of a region.

    Notes
    -----
    JFA is approximate: a pixel may keep a seed slightly farther than the nearest one
    (Eq. (2) takes the true minimum). The separable 1-D passes are this module's
    variant of the paper's JFA, with the same candidates per step.

    References
    ----------
    .. [1] TexSketch, §3.3 "Geometric Feature Extraction" (nearest(p) by JFA), Eq. (2).
    .. [2] G. Rong, T.-S. Tan, "Jump flooding in GPU with applications to Voronoi
       diagram and distance transform", I3D 2006.

    Examples
    --------
    >>> s = np.zeros((4, 6), bool); s[1, 1] = s[2, 5] = True
    >>> nearest, d = jump_flood(s)
    >>> nearest[0, 0].tolist(), nearest[3, 4].tolist(), float(d[3, 0])
    ([1, 1], [2, 5], 2.2360680103302)
    """
    s = _as_bool_image(seeds, "seeds")
    if passes not in JFA_PASSES:
        raise InputError(f"passes: expected one of {', '.join(JFA_PASSES)}, got {passes!r}")
    h, w = s.shape
    if max(h, w) > 8192:
        raise InputError(f"seeds: images up to 8192 px a side are supported, got {(h, w)}")
    if not s.any():
        return np.full((h, w, 2), -1, np.int32), np.full((h, w), np.inf, np.float32)
    sy, sx, best = _jfa_planes(s, passes)
    return np.stack([sy, sx], axis=-1), np.sqrt(best.astype(np.float32))


def _jfa_planes(s: np.ndarray, passes: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """JFA on a validated, non-empty seed mask: seed rows, seed columns, squared distances."""
    h, w = s.shape
    n = max(h, w)
    before, after = JFA_PASSES[passes]
    halving = []
    k = (1 << max(0, (n - 1).bit_length())) // 2
    while k >= 1:
        halving.append(k)
        k //= 2

    # State per pixel p: the best seed so far (sy, sx) and its squared distance d2, exact in
    # int32. A pixel with no seed yet holds d2 = NONE and itself as "seed", so the candidates
    # it offers are ≥ NONE and never accepted.
    none = np.int32(1 << 30)
    best = np.full((h, w), none, np.int32)
    best[s] = 0
    yy = np.arange(h, dtype=np.int32)[:, None]
    xx = np.arange(w, dtype=np.int32)[None, :]
    sy = np.repeat(yy, w, axis=1)
    sx = np.repeat(xx, h, axis=0)
    state = (best, sy, sx, yy, xx)
    for k in before:
        for dy, dx in _EIGHT:
            _relax(state, dy * k, dx * k)
    for k in halving:
        # The 3×3 neighbourhood {p + (i·k, j·k)} of a JFA step is the product of two 1-D
        # ones: a pass along x (p, p ± (0, k)) then along y (p, p ± (k, 0)) sees the best of
        # all nine candidates with half the comparisons.
        for dy, dx in ((0, 1), (0, -1), (1, 0), (-1, 0)):
            _relax(state, dy * k, dx * k)
    for k in after:  # the error-correcting passes use the full eight-neighbour step
        for dy, dx in _EIGHT:
            _relax(state, dy * k, dx * k)
    return sy, sx, best


_EIGHT = tuple((dy, dx) for dy in (-1, 0, 1) for dx in (-1, 0, 1) if dy or dx)


def _relax(state: tuple[np.ndarray, ...], dy: int, dx: int) -> None:
    """One JFA candidate offset, in place: p takes the seed of q = p − (dy, dx) if nearer.

    q's seed is at squared distance d2_q − 2·dy·(sy_q − y_q) − 2·dx·(sx_q − x_q) + dy² + dx²
    from p, a few integer array operations with no coordinate arithmetic per seed.
    """
    best, sy, sx, yy, xx = state
    h, w = best.shape
    if abs(dy) >= h or abs(dx) >= w:
        return
    ty = slice(max(0, dy), h + min(0, dy))
    tx = slice(max(0, dx), w + min(0, dx))
    fy = slice(ty.start - dy, ty.stop - dy)
    fx = slice(tx.start - dx, tx.stop - dx)
    if dy:
        cand = sy[fy, fx] - yy[fy]
        cand *= np.int32(-2 * dy)
        if dx:
            t = sx[fy, fx] - xx[:, fx]
            t *= np.int32(-2 * dx)
            cand += t
    else:
        cand = sx[fy, fx] - xx[:, fx]
        cand *= np.int32(-2 * dx)
    cand += best[fy, fx]
    cand += np.int32(dy * dy + dx * dx)
    bt = best[ty, tx]
    better = (cand < bt).view(np.uint8)
    # masked copies through OpenCV (branch-free, several times faster than
    # np.copyto(where=) on the dense masks of the first passes); the sources are
    # copied first because they overlap the targets
    cv2.copyTo(cand, better, bt)
    cv2.copyTo(sy[fy, fx].copy(), better, sy[ty, tx])
    cv2.copyTo(sx[fy, fx].copy(), better, sx[ty, tx])


def nearest_boundary(
    mask: ArrayLike, *, method: str = "edt", passes: str = "jfa+2"
) -> tuple[NDArray[np.bool_], NDArray[np.int32], NDArray[np.float32]]:
    """Boundary set E of a region, and nearest(p), d(p) for every pixel (§3.3, Eq. 2).

    Parameters
    ----------
    mask : (H, W) array_like of bool
        The region (compute it in the region's bounding box, padded, for speed).
    method : {"edt", "jfa"}
        ``"edt"``: exact, ``scipy.ndimage.distance_transform_edt(return_indices=True)``.
        ``"jfa"``: :func:`jump_flood` (the paper's choice; approximate).
    passes : str
        JFA pass schedule (see :func:`jump_flood`); ignored by ``"edt"``.

    Returns
    -------
    boundary : (H, W) ndarray of bool
        E, from :func:`inner_boundary`.
    nearest : (H, W, 2) ndarray of int32
        ``(y, x)`` of e_p for every pixel (inside and outside the region); -1 if E is empty.
    distance : (H, W) ndarray of float32
        d(p) = ‖p − e_p‖₂ (``inf`` if E is empty).

    Raises
    ------
    InputError
        A mask that is not 2-D, an unknown method or schedule.

    Notes
    -----
    The default ``"edt"`` deviates from the paper's JFA on purpose: it gives exactly
    Eq. (2)'s minimum, and on a CPU it is 2–3× faster than vectorised jump flooding;
    ``nearest="jfa"`` is the paper's algorithm.

    References
    ----------
    .. [1] TexSketch, §3.3 "Geometric Feature Extraction", Eq. (1), Eq. (2).

    Examples
    --------
    >>> m = np.zeros((5, 7), bool); m[:, 1:6] = True
    >>> E, nearest, d = nearest_boundary(m)
    >>> d[2].tolist(), nearest[2, 2].tolist()
    ([1.0, 0.0, 1.0, 2.0, 1.0, 0.0, 1.0], [2, 1])
    """
    if method not in NEAREST_METHODS:
        raise InputError(f"method: expected 'edt' or 'jfa', got {method!r}")
    if passes not in JFA_PASSES:
        raise InputError(f"passes: expected one of {', '.join(JFA_PASSES)}, got {passes!r}")
    m = _as_bool_image(mask, "mask")
    if method == "jfa" and max(m.shape) > 8192:
        raise InputError(f"mask: JFA supports images up to 8192 px a side, got {m.shape}")
    e = inner_boundary(m)
    h, w = e.shape
    if not e.any():
        return e, np.full((h, w, 2), -1, np.int32), np.full((h, w), np.inf, np.float32)
    iy, ix, d = _nearest_planes(e, method, passes)
    return e, np.stack([iy, ix], axis=-1).astype(np.int32), d.astype(np.float32)


def _nearest_planes(e: np.ndarray, method: str,
                    passes: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Nearest seed rows, columns and distances for a validated, non-empty seed mask."""
    if method == "jfa":
        sy, sx, d2 = _jfa_planes(e, passes)
        return sy, sx, np.sqrt(d2.astype(np.float64))
    d, ind = ndi.distance_transform_edt(~e, return_indices=True)
    return ind[0], ind[1], d
