"""Sketch fidelity (§4): how much of the input's lines the output keeps, at the lines."""

from __future__ import annotations

import math

import cv2
import numpy as np
from numpy.typing import ArrayLike
from scipy import ndimage as ndi

from ..errors import InputError
from ._common import _gray01, _luma, _rgb01

__all__ = ["line_fidelity"]


def line_fidelity(sketch: ArrayLike, image: ArrayLike, *, ink: float = 0.5,
                  sigma: float = 2.0) -> float:
    r"""Share of the input's line contrast the output keeps at the input's line pixels.

    Only the input's ink pixels (sketch < ``ink``) are measured, so texture, shading and
    colour inside the regions cannot count against the lines. At an ink pixel p the input
    contrast is :math:`c_{in} = 1 - s(p)` (paper = 1) and the output contrast is the
    output luma's darkening relative to the line's surroundings,
    :math:`c_{out} = 1 - Y(p) / \bar Y(p)`, where :math:`\bar Y` is the mean luma of the
    non-ink pixels near p (a Gaussian-weighted mean, σ = ``sigma``, of the pixels 2 px
    from the ink and beyond 4 px). The score is :math:`\sum c_{out} / \sum c_{in}` clipped
    to [0, 1]: 1 when the lines are multiplied over any fill (§3.5), lower as lines are
    eroded, blurred or painted over, 0 when they are gone.

    Parameters
    ----------
    sketch : (H, W) array_like
        The input sketch, float in [0, 1] (1 = paper) or ``uint8``.
    image : (H, W, 3) array_like
        The output, ``uint8`` RGB or float in [0, 1].
    ink : float, optional
        The ink threshold, in (0, 1).
    sigma : float, optional
        The σ in px of the surroundings' mean luma (> 0).

    Returns
    -------
    float
        The kept share in [0, 1]; NaN for a sketch without ink.

    Raises
    ------
    InputError
        ``ink`` outside (0, 1), ``sigma`` ≤ 0, or images of different sizes.

    References
    ----------
    .. [1] TexSketch, §3.5 "Compositing and Post-Processing" (the lines multiplied over
       the composite) and §4 (the sketch-fidelity criterion of the user study).

    Examples
    --------
    A black line over a red fill is kept whole; at half its darkness, half of it:

    >>> sk = np.ones((24, 24)); sk[12, :] = 0
    >>> img = np.full((24, 24, 3), (200, 40, 40), np.uint8); img[12] = 0
    >>> line_fidelity(sk, img)
    1.0
    >>> img[12] = (100, 20, 20)
    >>> round(line_fidelity(sk, img), 3)
    0.5
    >>> img[12] = (200, 40, 40)  # painted over
    >>> line_fidelity(sk, img)
    0.0
    """
    if not 0 < ink < 1:
        raise InputError(f"ink: expected a number in (0, 1), got {ink!r}")
    if not (sigma > 0 and math.isfinite(sigma)):
        raise InputError(f"sigma: expected a finite number > 0, got {sigma!r}")
    rgb = _rgb01(image)
    s = _gray01(sketch, rgb.shape[:2])
    m = s < ink
    if not m.any():
        return math.nan
    y = _luma(rgb).astype(np.float32)
    near = ndi.binary_dilation(m, iterations=2)
    surround = (near & ~ndi.binary_dilation(m)) | ~ndi.binary_dilation(m, iterations=4)
    w = cv2.GaussianBlur(surround.astype(np.float32), (0, 0), sigma)
    v = cv2.GaussianBlur(np.where(surround, y, 0).astype(np.float32), (0, 0), sigma)
    bg = np.where(w > 1e-4, v / np.maximum(w, 1e-4), 1.0)
    c_out = 1.0 - y[m] / np.maximum(bg[m], 1e-3)
    c_in = 1.0 - s[m]
    return float(np.clip(c_out.sum(dtype=np.float64) / c_in.sum(), 0.0, 1.0))
