"""HSL ↔ RGB conversion (vectorised; the formulas the OSL shader mirrors).

Hue in degrees [0, 360), saturation and lightness in [0, 1], RGB in [0, 1].
"""

from __future__ import annotations

from collections.abc import Iterable

import cv2
import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import InputError

__all__ = ["hsl_to_rgb", "rgb_to_hsl", "hex_to_rgb", "rgb_to_hex"]


def hsl_to_rgb(h: ArrayLike, s: ArrayLike, l: ArrayLike) -> NDArray[np.float32]:
    """Convert HSL to RGB.

    The formula is the one the shader's HSL composition mirrors (CSS Color 4); large
    ``(H, W)`` maps go through OpenCV's equivalent sector formula.

    Parameters
    ----------
    h : array_like
        Hue in degrees (any real value; taken modulo 360).
    s : array_like
        Saturation in [0, 1] (clipped), broadcastable with ``h``.
    l : array_like
        Lightness in [0, 1] (clipped), broadcastable with ``h``.

    Returns
    -------
    (..., 3) ndarray of float32
        RGB in [0, 1], the broadcast shape of the inputs plus a channel axis.

    References
    ----------
    .. [1] TexSketch, §3.4.6 "HSL Composition".

    Examples
    --------
    >>> hsl_to_rgb(0.0, 1.0, 0.5).tolist()
    [1.0, 0.0, 0.0]
    >>> hsl_to_rgb(120.0, 1.0, 0.25).tolist()
    [0.0, 0.5, 0.0]
    """
    f32 = np.float32
    hh: NDArray[np.float32] = np.asarray(h, f32)
    ss: NDArray[np.float32] = np.asarray(s, f32)
    ll: NDArray[np.float32] = np.asarray(l, f32)
    if hh.ndim == 2 and hh.shape == ss.shape == ll.shape and hh.size > 4096:
        # the same sector formula in OpenCV (H in degrees, L and S in [0, 1]), ~15× faster
        if hh.min() < 0 or hh.max() >= 360:
            hh = np.mod(hh, f32(360.0))
        if ll.min() < 0 or ll.max() > 1:
            ll = np.clip(ll, f32(0), f32(1))
        if ss.min() < 0 or ss.max() > 1:
            ss = np.clip(ss, f32(0), f32(1))
        return np.asarray(cv2.cvtColor(cv2.merge([hh, ll, ss]), cv2.COLOR_HLS2RGB))
    hue = np.mod(hh, f32(360.0)) / f32(360.0)
    ss = np.clip(ss, f32(0.0), f32(1.0))
    ll = np.clip(ll, f32(0.0), f32(1.0))
    # CSS Color 4 formulation: f(n) = l - a·max(-1, min(k-3, 9-k, 1)), k = (n + 12h) mod 12
    a = ss * np.minimum(ll, f32(1.0) - ll)
    out = np.empty((*np.broadcast(hue, ss, ll).shape, 3), f32)
    h12 = f32(12.0) * hue  # in [0, 12)
    for c, n in enumerate((0.0, 8.0, 4.0)):
        k = h12 + f32(n)
        k = np.where(k >= f32(12.0), k - f32(12.0), k)  # (n + 12h) mod 12
        t = np.minimum(np.minimum(k - f32(3.0), f32(9.0) - k), f32(1.0))
        out[..., c] = ll - a * np.maximum(f32(-1.0), t)
    return out


def rgb_to_hsl(
    rgb: ArrayLike,
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Convert RGB to HSL (the inverse of :func:`hsl_to_rgb`).

    Parameters
    ----------
    rgb : (..., 3) array_like
        RGB in [0, 1] (clipped).

    Returns
    -------
    h : (...) ndarray of float64
        Hue in degrees, [0, 360); 0 for grays.
    s : (...) ndarray of float64
        Saturation in [0, 1]; 0 for grays.
    l : (...) ndarray of float64
        Lightness in [0, 1].

    References
    ----------
    .. [1] TexSketch, §3.4.6 "HSL Composition".

    Examples
    --------
    >>> [round(float(v), 3) for v in rgb_to_hsl([0.0, 0.5, 0.0])]
    [120.0, 1.0, 0.25]
    """
    rgb = np.clip(np.asarray(rgb, np.float64), 0.0, 1.0)
    r, g, b = rgb[..., 0], rgb[..., 1], rgb[..., 2]
    mx = rgb.max(axis=-1)
    mn = rgb.min(axis=-1)
    l = (mx + mn) / 2.0
    d = mx - mn
    with np.errstate(invalid="ignore", divide="ignore"):
        s = np.where(d > 0, d / (1.0 - np.abs(2.0 * l - 1.0)), 0.0)
        hr = np.mod((g - b) / d, 6.0)
        hg = (b - r) / d + 2.0
        hb = (r - g) / d + 4.0
    h = np.where(mx == r, hr, np.where(mx == g, hg, hb))
    h = np.where(d > 0, h * 60.0, 0.0)
    return np.mod(h, 360.0), np.clip(np.nan_to_num(s), 0.0, 1.0), l


def hex_to_rgb(code: str) -> tuple[float, float, float]:
    """Convert a hex color code to RGB.

    Parameters
    ----------
    code : str
        ``"#rrggbb"`` or ``"#rgb"``, the ``#`` optional, either case.

    Returns
    -------
    tuple of float
        ``(r, g, b)`` in [0, 1].

    Raises
    ------
    InputError
        When ``code`` is not a hex color.

    Examples
    --------
    >>> hex_to_rgb("#ff8000")
    (1.0, 0.5019607843137255, 0.0)
    >>> hex_to_rgb("fff")
    (1.0, 1.0, 1.0)
    """
    c = code.strip().lstrip("#")
    if len(c) == 3:
        c = "".join(ch * 2 for ch in c)
    if len(c) != 6 or any(ch not in "0123456789abcdefABCDEF" for ch in c):
        raise InputError(f"color {code!r}: expected a hex color like '#ff8000'")
    r, g, b = (int(c[i : i + 2], 16) / 255.0 for i in (0, 2, 4))
    return r, g, b


def rgb_to_hex(rgb: Iterable[float]) -> str:
    """Convert RGB to a hex color code.

    Parameters
    ----------
    rgb : sequence of 3 floats
        ``(r, g, b)`` in [0, 1]; each channel is rounded to 8 bits and clipped.

    Returns
    -------
    str
        ``"#rrggbb"``, lower case.

    Examples
    --------
    >>> rgb_to_hex((1.0, 0.5, 0.0))
    '#ff8000'
    """
    r, g, b = (int(np.clip(round(float(v) * 255), 0, 255)) for v in rgb)
    return f"#{r:02x}{g:02x}{b:02x}"
