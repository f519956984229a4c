"""Perceptual color difference (CIEDE2000) for HSL colors.

All functions take HSL with hue in degrees and S, L in [0, 1] and work in CIE Lab
(D65, sRGB) through :mod:`skimage.color`.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray
from skimage.color import deltaE_ciede2000, rgb2lab

from ._convert import hsl_to_rgb

__all__ = ["hsl_to_lab", "delta_e", "min_delta_e", "MinDeltaE"]


def hsl_to_lab(hsl: ArrayLike) -> NDArray[np.float64]:
    """Convert ``(..., 3)`` HSL triplets to ``(..., 3)`` float64 CIE Lab.

    >>> [round(float(v), 1) + 0.0 for v in hsl_to_lab([0.0, 0.0, 1.0])]
    [100.0, 0.0, 0.0]
    """
    hsl = np.asarray(hsl, np.float64)
    rgb = hsl_to_rgb(hsl[..., 0], hsl[..., 1], hsl[..., 2]).astype(np.float64)
    flat = rgb.reshape(-1, 1, 3)
    return rgb2lab(flat).reshape(hsl.shape)


def delta_e(lab1: ArrayLike, lab2: ArrayLike) -> NDArray[np.float64]:
    """CIEDE2000 color difference between broadcastable ``(..., 3)`` Lab arrays.

    >>> lab = hsl_to_lab([[0.0, 1.0, 0.5], [120.0, 1.0, 0.5]])
    >>> round(float(delta_e(lab[0], lab[1])), 1)
    86.6
    """
    a, b = np.broadcast_arrays(np.asarray(lab1, np.float64), np.asarray(lab2, np.float64))
    return deltaE_ciede2000(a, b, channel_axis=-1)


def min_delta_e(candidates_lab: ArrayLike, others_lab: ArrayLike) -> NDArray[np.float64]:
    """For each of ``(N, 3)`` candidates, the smallest ΔE00 to any of ``(M, 3)`` others.

    Returns ``inf`` for every candidate when ``others_lab`` is empty.
    """
    c = np.asarray(candidates_lab, np.float64).reshape(-1, 3)
    o = np.asarray(others_lab, np.float64).reshape(-1, 3)
    if o.shape[0] == 0:
        return np.full(c.shape[0], np.inf)
    return delta_e(c[:, None, :], o[None, :, :]).min(axis=1)


class MinDeltaE:
    """:func:`min_delta_e` of fixed candidates against many sets of others, memoised.

    A planner asks for the distances of its palette (or colour grid) to the colours of
    each region's neighbours, which are mostly the same few colours: each distinct other
    colour is compared with the candidates once. CIEDE2000 is evaluated element by
    element, so the values are those of :func:`min_delta_e`, bit for bit.

    Parameters
    ----------
    candidates_lab : (N, 3) array_like
        The candidates in CIE Lab.

    Examples
    --------
    >>> lab = hsl_to_lab([[0.0, 1.0, 0.5], [120.0, 1.0, 0.5], [240.0, 1.0, 0.5]])
    >>> md = MinDeltaE(lab[:2])
    >>> bool((md(lab[1:]) == min_delta_e(lab[:2], lab[1:])).all()), md(lab[:0]).tolist()
    (True, [inf, inf])
    """

    def __init__(self, candidates_lab: ArrayLike) -> None:
        self.candidates = np.asarray(candidates_lab, np.float64).reshape(-1, 3)
        self._memo: dict[bytes, NDArray[np.float64]] = {}
        self._to: dict[bytes, NDArray[np.float64]] = {}

    def __call__(self, others_lab: ArrayLike) -> NDArray[np.float64]:
        """For each candidate, the smallest ΔE00 to any of ``(M, 3)`` others (inf if none)."""
        o = np.ascontiguousarray(others_lab, np.float64).reshape(-1, 3)
        if o.shape[0] == 0:
            return np.full(self.candidates.shape[0], np.inf)
        keys = [row.tobytes() for row in o]
        new = [k for k in dict.fromkeys(keys) if k not in self._memo]
        if new:
            fresh = np.frombuffer(b"".join(new), np.float64).reshape(-1, 3)
            d = delta_e(self.candidates[:, None, :], fresh[None, :, :])
            for k, col in zip(new, d.T, strict=True):
                self._memo[k] = np.ascontiguousarray(col)
        return np.stack([self._memo[k] for k in keys], axis=1).min(axis=1)

    def to(self, other_lab: NDArray[np.float64]) -> NDArray[np.float64]:
        """``delta_e(candidates, other)`` of one ``(3,)`` other colour, memoised per colour.

        Indexing it gives ``delta_e(candidates[i], other)`` bit for bit (the same
        element-wise evaluation): a planner choosing, among some candidates, the one
        nearest a target colour asks for the same target many times.
        """
        key = np.ascontiguousarray(other_lab, np.float64).tobytes()
        if key not in self._to:
            self._to[key] = delta_e(self.candidates, np.frombuffer(key, np.float64)[None])
        return self._to[key]
