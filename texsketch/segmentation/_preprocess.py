"""Preprocessing of §3.1: contrast normalisation and bilateral filtering.

"We begin by preprocessing the input sketch I with contrast normalization and bilateral
filtering [...] This preprocessing stage suppresses high-frequency noise and scanning
artifacts without degrading anti-aliased contours."
"""

from __future__ import annotations

import cv2
import numpy as np
from numpy.typing import ArrayLike

from ._settings import PreprocessSettings

_D = PreprocessSettings

__all__ = ["preprocess", "normalize_contrast"]


def normalize_contrast(
    sketch: ArrayLike,
    *,
    low_percentile: float = _D.low_percentile,
    high_percentile: float = _D.high_percentile,
) -> np.ndarray:
    """Linear contrast stretch: the ``low_percentile`` gray maps to 0, ``high_percentile`` to 1.

    Parameters
    ----------
    sketch : (H, W) array_like
        Grayscale sketch in [0, 1], 1 = paper white.
    low_percentile, high_percentile : float
        The percentiles (of every other pixel in each direction, for sketches of 4096
        pixels or more) mapped to 0 and 1.

    Returns
    -------
    (H, W) ndarray of float32
        The stretched sketch, clipped to [0, 1]; a sketch whose percentiles coincide (a
        blank page) is returned unchanged (as a copy).

    References
    ----------
    .. [1] TexSketch, §3.1 "Sketch Segmentation": contrast normalization.

    Examples
    --------
    >>> s = np.array([[0.2, 0.2, 0.8, 0.8]], np.float32)
    >>> normalize_contrast(s, low_percentile=0, high_percentile=100).tolist()
    [[0.0, 0.0, 1.0, 1.0]]
    """
    img = np.asarray(sketch, np.float32)
    PreprocessSettings(low_percentile=low_percentile, high_percentile=high_percentile)
    # percentiles of every other pixel in each direction: the same to within a gray
    # level on any real sketch, 4× less to sort
    sample = img[::2, ::2] if img.size >= 4096 else img
    lo, hi = np.percentile(sample, [low_percentile, high_percentile])
    if hi - lo < 1e-6:
        return img.copy()
    return np.clip((img - lo) / (hi - lo), 0.0, 1.0).astype(np.float32)


def preprocess(
    sketch: ArrayLike,
    *,
    low_percentile: float = _D.low_percentile,
    high_percentile: float = _D.high_percentile,
    bilateral_diameter: int = _D.bilateral_diameter,
    sigma_color: float = _D.sigma_color,
    sigma_space: float = _D.sigma_space,
) -> np.ndarray:
    """Contrast normalisation followed by an edge-preserving bilateral filter (§3.1).

    Parameters
    ----------
    sketch : (H, W) array_like
        Grayscale sketch in [0, 1], 1 = paper white.
    low_percentile, high_percentile : float
        Percentiles of the gray levels mapped to ink black (0) and paper white (1) by
        :func:`normalize_contrast`; clipping at 0.5 % / 99.5 % ignores isolated specks.
    bilateral_diameter : int
        Pixel neighbourhood diameter of :func:`cv2.bilateralFilter`; 0 disables the filter.
    sigma_color : float
        Range σ in gray levels of [0, 1]: differences much larger than this (ink against
        paper) are not smoothed, so anti-aliased contours survive.
    sigma_space : float
        Spatial σ in pixels.

    Returns
    -------
    (H, W) ndarray of float32
        In [0, 1]; a new array.

    Raises
    ------
    InputError
        A setting out of range, or ``low_percentile >= high_percentile``.

    References
    ----------
    .. [1] TexSketch, §3.1 "Sketch Segmentation": "contrast normalization and bilateral
       filtering [...] suppresses high-frequency noise and scanning artifacts without
       degrading anti-aliased contours".

    Examples
    --------
    A faint, gray sketch gets black ink and white paper:

    >>> faint = np.full((32, 32), 0.8, np.float32); faint[10:22, 15:17] = 0.5
    >>> out = preprocess(faint)
    >>> out.dtype, round(float(out[16, 15]), 3), float(out[0, 0])
    (dtype('float32'), 0.0, 1.0)
    """
    cfg = PreprocessSettings(low_percentile=low_percentile, high_percentile=high_percentile,
                             bilateral_diameter=bilateral_diameter, sigma_color=sigma_color,
                             sigma_space=sigma_space)
    img = normalize_contrast(sketch, low_percentile=cfg.low_percentile,
                             high_percentile=cfg.high_percentile)
    if cfg.bilateral_diameter == 0:
        return img
    out = cv2.bilateralFilter(img, cfg.bilateral_diameter, cfg.sigma_color, cfg.sigma_space)
    return np.clip(out, 0.0, 1.0).astype(np.float32)
