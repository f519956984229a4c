"""Private image readers for the color planners (sketch, reference and scribble images).

Sketches go through :func:`texsketch.io.load_sketch`; color images (reference and
scribble) through :func:`texsketch.io.read_image`, with the same guards (EXIF
orientation applied, palette/LA/RGBA converted).
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import TypeAlias

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import InputError
from ..io import SketchSource, load_sketch, read_image

__all__ = ["SketchSource", "ImageSource", "as_sketch", "read_rgb"]

#: A color image: a file or an ``(H, W, 3|4)`` array.
ImageSource: TypeAlias = str | os.PathLike[str] | ArrayLike


def as_sketch(sketch: SketchSource) -> NDArray[np.float32]:
    """A ``(H, W) float32`` sketch in [0, 1] from an array or a path.

    Parameters
    ----------
    sketch : str, path-like or array_like
        Anything :func:`texsketch.io.load_sketch` reads.

    Returns
    -------
    (H, W) ndarray of float32
        The sketch, 1 = paper white.
    """
    return load_sketch(sketch)


def _read_file(path: Path, name: str) -> NDArray[np.uint8]:
    """A colour file as (H, W, 3|4) uint8, through :func:`texsketch.io.read_image`'s guards
    (pixel limit, decode ceiling, memory budget, one-line errors).
    """
    if not path.is_file():
        raise InputError(f"{name}: no such file {str(path)!r}")
    try:
        img = read_image(path)
    except InputError as e:
        raise InputError(f"{name}: {e}") from None
    # back to the file's 8 bits (exact: k / 255 in float32 rounds back to k)
    u8 = np.rint(img * 255.0).astype(np.uint8)
    if u8.ndim == 2:
        return np.repeat(u8[..., None], 3, axis=2)
    if u8.shape[2] == 2:  # gray + alpha
        return np.concatenate([np.repeat(u8[..., :1], 3, axis=2), u8[..., 1:]], axis=2)
    return u8


def read_rgb(
    source: ImageSource, *, name: str = "image"
) -> tuple[NDArray[np.float64], NDArray[np.float64] | None]:
    """Read a color image.

    Parameters
    ----------
    source : str, path-like or array_like
        A file, or an ``(H, W, 3|4)`` array (uint8, or float in [0, 1]).
    name : str
        The parameter name used in error messages.

    Returns
    -------
    rgb : (H, W, 3) ndarray of float64
        RGB in [0, 1].
    alpha : (H, W) ndarray of float64 or None
        Opacity in [0, 1]; None when the image has no alpha channel.
    """
    if isinstance(source, str | os.PathLike):
        arr = _read_file(Path(source), name)
    else:
        arr = np.asarray(source)
    if arr.ndim != 3 or arr.shape[2] not in (3, 4):
        raise InputError(f"{name}: expected an RGB or RGBA image, got shape {arr.shape}")
    if arr.dtype == np.uint8:
        f = arr.astype(np.float64) / 255.0
    elif np.issubdtype(arr.dtype, np.floating):
        f = arr.astype(np.float64)
        if not (np.isfinite(f).all() and f.min() >= 0.0 and f.max() <= 1.0):
            raise InputError(f"{name}: float values must be finite and in [0, 1]")
    else:
        raise InputError(f"{name}: expected uint8 or float in [0, 1], got dtype {arr.dtype}")
    alpha = f[..., 3] if f.shape[2] == 4 else None
    return np.ascontiguousarray(f[..., :3]), alpha
