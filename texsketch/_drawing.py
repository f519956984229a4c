"""Curve helpers of the sketches drawn in code: the bundled samples
(:mod:`texsketch.samples`) and the hand-labelled set (``texsketch.metrics``).
"""

from __future__ import annotations

import numpy as np

__all__ = ["bezier"]


def bezier(*ctrl: tuple[float, float], n: int = 64) -> np.ndarray:
    """A Bézier curve of any degree through its control points (de Casteljau).

    Parameters
    ----------
    *ctrl : tuple of float
        The control points ``(x, y)``, at least one; the curve starts at the first and
        ends at the last.
    n : int
        Points sampled, at ``t = 0, 1/(n-1), ..., 1``.

    Returns
    -------
    (n, 2) ndarray of float64
        The points of the curve.

    Examples
    --------
    >>> bezier((0, 0), (1, 2), (2, 0), n=3).tolist()  # a parabola's ends and apex
    [[0.0, 0.0], [1.0, 1.0], [2.0, 0.0]]
    """
    p = np.asarray(ctrl, np.float64)
    t = np.linspace(0, 1, n)[:, None, None]
    pts = np.broadcast_to(p, (n, *p.shape)).copy()
    while pts.shape[1] > 1:
        pts = (1 - t) * pts[:, :-1] + t * pts[:, 1:]
    return pts[:, 0]
