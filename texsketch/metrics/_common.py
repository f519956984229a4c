"""What every metric shares: input checks, CIELAB (cached per image), ink masks, region colours."""

from __future__ import annotations

import hashlib

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy import ndimage as ndi
from skimage.color import deltaE_ciede2000, rgb2lab

from ..errors import InputError
from ..segmentation import Regions

__all__ = ["RegionsLike", "FloatArray"]

#: CIELAB of paper white, the reference of uncoloured pixels.
_WHITE_LAB = np.array([100.0, 0.0, 0.0])

#: An input partition: a :class:`~texsketch.segmentation.Regions` or an integer label map.
RegionsLike = Regions | ArrayLike
FloatArray = NDArray[np.float64]


def _rgb01(image: ArrayLike, name: str = "image") -> FloatArray:
    a = np.asarray(image)
    if a.ndim != 3 or a.shape[2] not in (3, 4):
        raise InputError(f"{name}: expected an (H, W, 3) RGB image, got shape {a.shape}")
    a = a[..., :3]
    if a.dtype == np.uint8:
        return a.astype(np.float64) / 255.0
    if a.dtype == np.uint16:
        return a.astype(np.float64) / 65535.0
    a = np.asarray(a, np.float64)
    if not np.isfinite(a).all():
        raise InputError(f"{name}: contains NaN or infinite values")
    return np.clip(a, 0.0, 1.0)


def _gray01(sketch: ArrayLike, shape: tuple[int, ...], name: str = "sketch") -> FloatArray:
    s = np.asarray(sketch, np.float64)
    if s.ndim == 3:  # an RGB sketch: its luminance
        s = s[..., :3] @ np.array([0.299, 0.587, 0.114])
    if s.shape != tuple(shape):
        raise InputError(f"{name}: shape {s.shape} does not match the image {tuple(shape)}")
    if np.asarray(sketch).dtype == np.uint8:
        s = s / 255.0
    return s


def _labels(regions: RegionsLike, shape: tuple[int, ...]) -> NDArray[np.int32]:
    lab = np.asarray(getattr(regions, "labels", regions))
    if lab.shape != tuple(shape):
        raise InputError(f"regions: shape {lab.shape} does not match the image {tuple(shape)}")
    if not np.issubdtype(lab.dtype, np.integer):
        raise InputError(f"regions: expected an integer label map, got dtype {lab.dtype}")
    return lab.astype(np.int32)


_LAB_CACHE: dict[tuple[tuple[int, ...], bytes], FloatArray] = {}


def _lab(rgb01: FloatArray) -> FloatArray:
    """CIELAB of an RGB image; the last image's result is kept.

    :func:`evaluate` asks for the same image's Lab in several metrics.
    """
    key = (rgb01.shape, hashlib.blake2b(np.ascontiguousarray(rgb01).tobytes(),
                                        digest_size=16).digest())
    if key not in _LAB_CACHE:
        _LAB_CACHE.clear()
        _LAB_CACHE[key] = rgb2lab(rgb01)
        _LAB_CACHE[key].setflags(write=False)
    return _LAB_CACHE[key]


def _ink(sketch: FloatArray, ink: float, grow: int = 0) -> NDArray[np.bool_]:
    m = sketch < ink
    if grow:
        m = ndi.binary_dilation(m, iterations=grow)
    return m


def _luma(rgb01: FloatArray) -> FloatArray:
    """Rec. 601 luma in [0, 1]."""
    return rgb01 @ np.array([0.299, 0.587, 0.114])


def _region_refs(lab: FloatArray, labels: NDArray[np.int32],
                 keep: NDArray[np.bool_]) -> dict[int, FloatArray]:
    """Median CIELAB colour of each region over its ``keep`` pixels (all pixels if none)."""
    refs = {}
    for i, sl in enumerate(ndi.find_objects(labels), start=1):
        if sl is None:
            continue
        own = labels[sl] == i
        sel = own & keep[sl]
        if not sel.any():
            sel = own
        refs[i] = np.median(lab[sl][sel], axis=0)
    return refs


def _de(a: ArrayLike, b: ArrayLike) -> FloatArray:
    return np.asarray(deltaE_ciede2000(a, b), np.float64)
