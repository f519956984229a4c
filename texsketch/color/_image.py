"""Private image readers for the color planners (sketch, reference and scribble images).

Sketches go through :func:`texsketch.io.load_sketch`; color images (reference and
scribble) are read with Pillow (EXIF orientation applied, palette/LA/RGBA converted).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import InputError

__all__ = ["as_sketch", "read_rgb"]


def as_sketch(sketch) -> np.ndarray:
    """A ``(H, W) float32`` sketch in [0, 1] from an array or a path
    (:func:`texsketch.io.load_sketch`).
    """
    from ..io import load_sketch

    return load_sketch(sketch)


def read_rgb(source, *, name: str = "image") -> tuple[np.ndarray, np.ndarray | None]:
    """Read a color image.

    Parameters
    ----------
    source : str, path-like or array_like
        A file, or an ``(H, W, 3|4)`` array (uint8, or float in [0, 1]).
    name : str
        The parameter name used in error messages.

    Returns
    -------
    rgb : (H, W, 3) ndarray of float64 in [0, 1]
    alpha : (H, W) ndarray of float64 in [0, 1], or None when the image has no alpha
    """
    if isinstance(source, (str, Path)):
        from PIL import Image, ImageOps, UnidentifiedImageError

        path = Path(source)
        if not path.is_file():
            raise InputError(f"{name}: no such file {str(path)!r}")
        try:
            with Image.open(path) as im:
                im = ImageOps.exif_transpose(im)
                has_alpha = im.mode in ("RGBA", "LA", "PA") or (
                    im.mode == "P" and "transparency" in im.info
                )
                arr = np.asarray(im.convert("RGBA" if has_alpha else "RGB"))
        except (UnidentifiedImageError, OSError) as e:
            raise InputError(f"{name}: cannot read {str(path)!r} as an image ({e})") from None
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
