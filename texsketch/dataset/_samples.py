"""A sample's shape and split: :func:`fit_sketch` (``--size N --fit``) and :func:`split_of`.

Both act before colorization or without it: the sketch is fitted first, so every output
of a sample is computed at the same size (nothing is resampled afterwards), and a split
is a pure function of the input key, so adding inputs never moves existing ones.
"""

from __future__ import annotations

import hashlib
from collections.abc import Sequence

import cv2
import numpy as np

from ..errors import InputError
from ._settings import FITS

__all__ = ["fit_sketch", "split_of", "resample"]


def resample(img: np.ndarray, width: int, height: int) -> np.ndarray:
    """A sketch resampled to ``width`` × ``height``: area-averaged where it shrinks,
    bicubic (clipped to [0, 1]) where it grows.

    Parameters
    ----------
    img : (H, W) ndarray of float32
        The sketch, 1 = paper.
    width, height : int
        The new size, px.

    Returns
    -------
    (height, width) ndarray of float32
        The resampled sketch (``img`` itself when the size is unchanged).
    """
    h, w = img.shape
    if (h, w) == (height, width):
        return img
    shrink = width <= w and height <= h
    out = cv2.resize(img, (width, height),
                     interpolation=cv2.INTER_AREA if shrink else cv2.INTER_CUBIC)
    return np.clip(out, 0.0, 1.0).astype(np.float32)


def fit_sketch(img: np.ndarray, size: int, fit: str) -> np.ndarray:
    """Fit a sketch to ``size``, as ``texsketch generate --size N --fit`` does.

    Parameters
    ----------
    img : (H, W) ndarray of float32
        The sketch in [0, 1], 1 = paper white.
    size : int
        N, px.
    fit : {"long", "pad", "crop", "resize"}
        ``long``: the long side becomes N, the aspect is kept. ``pad``: the same, then
        centred on an N × N canvas of paper white. ``crop``: the short side becomes N,
        then the centre N × N is kept. ``resize``: stretched to N × N.

    Returns
    -------
    ndarray of float32
        The fitted sketch: N × N, or with long side N for ``long``.

    Raises
    ------
    InputError
        An unknown ``fit`` or a size below 1.

    Examples
    --------
    >>> wide = np.ones((30, 60), np.float32)
    >>> wide[10:20, 5:55] = 0.0                       # a dark bar across the middle
    >>> [fit_sketch(wide, 40, f).shape for f in FITS]
    [(20, 40), (40, 40), (40, 40), (40, 40)]
    >>> padded = fit_sketch(wide, 40, "pad")
    >>> float(padded[:10].min()), float(padded[10:30].min())   # paper above, bar inside
    (1.0, 0.0)
    """
    if fit not in FITS:
        raise InputError(f"fit: unknown {fit!r}; valid: {', '.join(FITS)}")
    if isinstance(size, bool) or not isinstance(size, int) or size < 1:
        raise InputError(f"size: expected a positive integer, got {size!r}")
    h, w = img.shape
    if fit == "resize":
        return resample(img, size, size)
    if fit == "crop":
        scale = size / min(h, w)
        nw, nh = max(size, round(w * scale)), max(size, round(h * scale))
        img = resample(img, nw, nh)
        y0, x0 = (nh - size) // 2, (nw - size) // 2
        return np.ascontiguousarray(img[y0:y0 + size, x0:x0 + size])
    scale = size / max(h, w)
    img = resample(img, max(1, round(w * scale)), max(1, round(h * scale)))
    if fit == "long":
        return img
    h, w = img.shape
    out = np.ones((size, size), np.float32)
    y0, x0 = (size - h) // 2, (size - w) // 2
    out[y0:y0 + h, x0:x0 + w] = img
    return out


def split_of(key: str, splits: Sequence[tuple[str, float]]) -> str | None:
    """The split of an input key: a stable hash of the key against the cumulative fractions.

    The hash (the first 8 bytes of ``sha256(key)`` as a fraction of 2⁶⁴) depends on
    nothing but the key, so adding inputs, the run's order, its seed or the worker count
    never move an input; every style and variant of the input falls in its split.
    Changing the fractions moves only the keys near the changed boundaries.

    Parameters
    ----------
    key : str
        The input key (:func:`texsketch.seeds.input_key`).
    splits : sequence of (str, float)
        ``(name, fraction)`` in order, fractions summing to 1
        (:func:`~texsketch.dataset.parse_splits`).

    Returns
    -------
    str or None
        The split name, or None without splits.

    Examples
    --------
    >>> table = (("train", 0.9), ("val", 0.05), ("test", 0.05))
    >>> split_of("airplane/12", table), split_of("airplane/12", ())
    ('train', None)
    >>> from collections import Counter
    >>> counts = Counter(split_of(f"cat/{i}", table) for i in range(10000))
    >>> [round(counts[s] / 10000, 2) for s, _ in table]
    [0.9, 0.05, 0.05]
    """
    if not splits:
        return None
    u = int.from_bytes(hashlib.sha256(key.encode("utf-8")).digest()[:8], "big") / 2.0 ** 64
    edge = 0.0
    for name, frac in splits:
        edge += frac
        if u < edge:
            return name
    return splits[-1][0]  # u within rounding of 1
