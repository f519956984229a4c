"""Sketch input and image output.

A sketch is a ``(H, W) float32`` array in [0, 1] with 1 = paper white and 0 = ink.
"""

from __future__ import annotations

import contextlib
import contextvars
import errno
import json
import os
import shutil
import stat
import tempfile
import warnings
import zlib
from collections.abc import Iterable, Iterator
from pathlib import Path
from typing import Any, TypeAlias, cast

import cv2
import numpy as np
from numpy.typing import ArrayLike, NDArray
from PIL import Image, ImageOps, UnidentifiedImageError
from scipy import sparse

from ._text import printable, read_text
from .errors import InputError
from .memory import check_memory

__all__ = ["load_sketch", "SketchSource", "save_image", "save_labels", "atomic_path", "output_set",
           "protect", "prepare_folder", "read_image", "read_rgb", "read_labels", "ImageSource",
           "read_text", "write_text", "parse_json", "MAX_PIXELS", "MAX_DECODE_BYTES", "IMAGE_EXTS"]

#: What :func:`load_sketch` (and every stage that takes a sketch) accepts: an image
#: file's path or the image as an array.
SketchSource: TypeAlias = str | os.PathLike[str] | ArrayLike
#: A colour image (:func:`read_rgb`): a file or an ``(H, W, 3|4)`` array.
ImageSource: TypeAlias = str | os.PathLike[str] | ArrayLike

#: Largest image (in pixels) :func:`load_sketch` decodes without ``max_side``:
#: 64 megapixels (8192 × 8192). Larger files are refused as possible decompression
#: bombs unless the caller asks for a downsampled load with ``max_side``.
MAX_PIXELS = 8192 * 8192
#: Hard ceiling on the memory of a file's decoded pixels, with or without ``max_side``:
#: width × height × bytes per pixel as Pillow stores the file's mode (1 for 1-bit, gray
#: and palette, 2 for 16-bit, 4 otherwise): 1 GiB = 32768² gray or 16384² RGB.
MAX_DECODE_BYTES = 1 << 30
_STRIP_BYTES = 32 << 20

_FORMATS = ("PNG", "JPEG", "TIFF", "BMP", "WEBP", "MPO")
#: File extensions of the images the package reads and writes (PNG, JPEG, TIFF, BMP,
#: WebP), lower case: what a folder of inputs is searched for.
IMAGE_EXTS = (".png", ".jpg", ".jpeg", ".tif", ".tiff", ".bmp", ".webp")


def _check_array(arr: np.ndarray, name: str) -> np.ndarray:
    if arr.dtype == bool:
        arr = arr.astype(np.float32)
    if not (np.issubdtype(arr.dtype, np.floating) or np.issubdtype(arr.dtype, np.integer)):
        raise InputError(f"{name}: unsupported dtype {arr.dtype}; expected a numeric image")
    if arr.ndim == 3 and arr.shape[2] in (1, 2, 3, 4):
        pass
    elif arr.ndim != 2:
        raise InputError(
            f"{name}: expected an (H, W) grayscale or (H, W, C) image array, got shape {arr.shape}"
        )
    if arr.shape[0] == 0 or arr.shape[1] == 0:
        raise InputError(f"{name}: the image has zero size {arr.shape}")
    if np.issubdtype(arr.dtype, np.floating) and not np.isfinite(arr).all():
        raise InputError(f"{name}: the array contains NaN or infinite values")
    return arr


def _to_unit_float(arr: np.ndarray, name: str) -> np.ndarray:
    """Scale integer images by their dtype's range; floats must already be in [0, 1]."""
    if np.issubdtype(arr.dtype, np.integer):
        if arr.dtype == np.uint8:
            return arr.astype(np.float32) / 255.0
        if arr.dtype == np.uint16:
            return arr.astype(np.float32) / 65535.0
        info = np.iinfo(arr.dtype)
        if arr.min() < 0:
            raise InputError(f"{name}: negative integer pixel values")
        return arr.astype(np.float32) / float(min(info.max, max(int(arr.max()), 1)))
    out = arr.astype(np.float32)
    lo, hi = float(out.min()), float(out.max())
    if lo < 0.0 or hi > 1.0:
        raise InputError(
            f"{name}: float pixel values must lie in [0, 1], got range [{lo:.3g}, {hi:.3g}]"
        )
    return out


def _flatten_channels(img: np.ndarray) -> np.ndarray:
    """(H, W, C) in [0, 1] → gray (H, W), compositing any alpha channel on white."""
    if img.ndim == 2:
        return img
    c = img.shape[2]
    if c == 1:
        return img[..., 0]
    alpha: np.ndarray | None
    if c == 2:  # LA
        gray, alpha = img[..., 0], img[..., 1]
    else:
        rgb = img[..., :3]
        gray = rgb @ np.array([0.2126, 0.7152, 0.0722], np.float32)  # Rec. 709 luma
        alpha = img[..., 3] if c == 4 else None
    if alpha is not None:
        gray = gray * alpha + (1.0 - alpha)
    return gray


def _resize_area(gray: np.ndarray, max_side: int) -> np.ndarray:
    h, w = gray.shape
    scale = max_side / max(h, w)
    if scale >= 1.0:
        return gray
    size = (max(1, round(w * scale)), max(1, round(h * scale)))
    return cv2.resize(gray, size, interpolation=cv2.INTER_AREA)


def _pil_bytes_per_pixel(mode: str) -> int:
    """Bytes per pixel of Pillow's in-memory storage of ``mode``."""
    if mode in ("1", "L", "P"):
        return 1
    if mode.startswith("I;16"):
        return 2
    return 4


#: EXIF orientation → the transpose that undoes it (as ``ImageOps.exif_transpose``).
_ORIENT = {2: "FLIP_LEFT_RIGHT", 3: "ROTATE_180", 4: "FLIP_TOP_BOTTOM", 5: "TRANSPOSE",
           6: "ROTATE_270", 7: "TRANSVERSE", 8: "ROTATE_90"}


@contextlib.contextmanager
def _open_checked(path: Path, max_side: int | None, *,
                  downsample_hint: bool = True) -> Iterator[Image.Image]:
    """Open an image file with every check of the loaders; decoding errors become one line.

    Refuses a missing, empty or non-image file, a format outside PNG/JPEG/TIFF/BMP/WebP,
    a zero size, more than :data:`MAX_PIXELS` pixels unless ``max_side`` is given (then
    big JPEGs are drafted at reduced size) and more than :data:`MAX_DECODE_BYTES` to
    decode. Errors raised while the caller decodes inside the ``with`` are mapped too.
    ``downsample_hint`` says, for too many pixels, that ``max_side`` would load the file.
    """
    name = str(path)
    if not path.exists():
        raise InputError(f"{name}: no such file")
    if path.is_dir():
        raise InputError(f"{name}: is a directory, not an image")
    if path.stat().st_size == 0:
        raise InputError(f"{name}: the file is empty")
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error", Image.DecompressionBombWarning)
            saved = Image.MAX_IMAGE_PIXELS
            Image.MAX_IMAGE_PIXELS = None  # we apply our own, documented limits below
            try:
                im = Image.open(path)
            finally:
                Image.MAX_IMAGE_PIXELS = saved
            with im:
                if im.format not in _FORMATS:
                    raise InputError(
                        f"{name}: unsupported image format {im.format}; "
                        "expected PNG, JPEG, TIFF, BMP or WebP"
                    )
                w, h = im.size
                if w == 0 or h == 0:
                    raise InputError(f"{name}: the image has zero size {w}x{h}")
                if w * h > MAX_PIXELS and max_side is None:
                    raise InputError(
                        f"{name}: {w}x{h} = {w * h} pixels exceeds the limit of {MAX_PIXELS} "
                        "(possible decompression bomb)"
                        + ("; pass max_side to load it downsampled" if downsample_hint else "")
                    )
                if max_side is not None and im.format == "JPEG":
                    im.draft("L", (max_side, max_side))  # decode big JPEGs at reduced size
                dw, dh = im.size
                need = dw * dh * _pil_bytes_per_pixel(im.mode)
                if need > MAX_DECODE_BYTES:
                    raise InputError(
                        f"{name}: {w}x{h} {im.mode} pixels take {need / 2**30:.1f} GiB to "
                        f"decode, above the ceiling of {MAX_DECODE_BYTES / 2**30:.1f} GiB "
                        "that holds even with max_side (possible decompression bomb)"
                    )
                if im.format == "PNG":
                    _check_png_data(path)
                yield im
    except InputError:
        raise
    except UnidentifiedImageError:
        raise InputError(f"{name}: not an image (or an unsupported format)") from None
    except (OSError, SyntaxError, ValueError) as e:
        msg = str(e).splitlines()[0] if str(e) else type(e).__name__
        raise InputError(f"{name}: cannot decode the image (truncated or corrupt: {msg})") from None


_PNG_CHANNELS = {0: 1, 2: 3, 3: 1, 4: 2, 6: 4}
_ADAM7 = ((0, 0, 8, 8), (4, 0, 8, 8), (0, 4, 4, 8), (2, 0, 4, 4), (0, 2, 2, 4), (1, 0, 2, 2),
          (0, 1, 1, 2))


def _check_png_data(path: Path) -> None:
    """Refuse a PNG whose compressed data holds fewer rows than its header says.

    Pillow decodes such a file without complaint when the zlib stream is complete but
    short (a 397-byte file claiming 30000² pixels with 10 rows), and every stage then
    works on the padding. The stream is inflated once, in pieces, counting bytes only.
    """
    ihdr, z, got = None, zlib.decompressobj(), 0
    with open(path, "rb") as f:
        f.seek(8)
        while len(head := f.read(8)) == 8:
            length, kind = int.from_bytes(head[:4], "big"), head[4:]
            if kind == b"IEND":
                break
            if kind not in (b"IHDR", b"IDAT"):
                f.seek(length + 4, os.SEEK_CUR)
                continue
            body = f.read(length)
            f.seek(4, os.SEEK_CUR)  # the CRC (Pillow checks it)
            if kind == b"IHDR" and len(body) >= 13:
                ihdr = body
            elif kind == b"IDAT" and ihdr is not None:
                try:
                    chunk = z.decompress(body, 1 << 24)
                    while chunk:
                        got += len(chunk)
                        chunk = z.decompress(z.unconsumed_tail, 1 << 24)
                except zlib.error:
                    return  # corrupt data: Pillow's decoder gives the message
    if ihdr is None or not z.eof:
        return  # a file cut short: Pillow's decoder says "truncated"
    w, h = int.from_bytes(ihdr[0:4], "big"), int.from_bytes(ihdr[4:8], "big")
    depth, ctype, interlace = ihdr[8], ihdr[9], ihdr[12]
    bpp = depth * _PNG_CHANNELS.get(ctype, 1)
    passes = _ADAM7 if interlace == 1 else ((0, 0, 1, 1),)
    need = 0
    for x0, y0, dx, dy in passes:
        pw, ph = -(-(w - x0) // dx) if w > x0 else 0, -(-(h - y0) // dy) if h > y0 else 0
        if pw and ph:
            need += ph * (1 + -(-pw * bpp // 8))
    if got < need:
        row = 1 + -(-w * bpp // 8)
        rows = f"about {got // row} of {h} rows" if interlace != 1 else f"{got} of {need} bytes"
        raise InputError(f"{path}: truncated PNG: the header says {w}x{h} but the data holds "
                         f"only {rows}")


def _read_file(path: Path, max_side: int | None) -> np.ndarray:
    """Decode a file to a gray float32 (H, W), downsampled while it is decoded.

    Pillow keeps the decoded image in its own mode (1 byte per pixel for 1-bit, gray
    and palette files); it is turned into float gray in row strips that are
    block-averaged at once, so no full-size float array exists when ``max_side``
    shrinks the image.
    """
    name = str(path)
    with _open_checked(path, max_side) as im:
        dw, dh = im.size
        size = None
        if max_side is not None and max(dw, dh) > max_side:
            scale = max_side / max(dw, dh)
            size = (max(1, round(dh * scale)), max(1, round(dw * scale)))
        check_memory("load", size or (dh, dw), name=name,
                     extra_bytes=dw * dh * _pil_bytes_per_pixel(im.mode))
        im.load()
        # after load: a PNG's getexif() decodes the whole image to find an eXIf chunk
        # after the pixel data, which would come before the memory check above
        orientation = im.getexif().get(0x0112, 1)
        gray = _decoded_to_gray(im, size)
    if orientation in _ORIENT:
        gray = np.array(Image.fromarray(gray, "F").transpose(
            getattr(Image.Transpose, _ORIENT[orientation])), np.float32)
    return gray


def read_image(path: str | os.PathLike[str]) -> np.ndarray:
    """Read an image file in colour, with the checks of :func:`load_sketch`.

    Parameters
    ----------
    path : str or path-like
        A PNG, JPEG, TIFF, BMP or WebP file (gray, gray + alpha, palette, RGB or RGBA;
        8 or 16 bit). EXIF orientation is applied.

    Returns
    -------
    (H, W) or (H, W, C) ndarray of float32
        Values in [0, 1]: ``C`` is 2 (gray + alpha), 3 (RGB) or 4 (RGBA); palette
        images come as RGBA.

    Raises
    ------
    InputError
        The file is missing, empty, not an image, corrupt, or larger than
        :data:`MAX_PIXELS` / :data:`MAX_DECODE_BYTES` (one line naming the file).

    Examples
    --------
    >>> import tempfile
    >>> with tempfile.TemporaryDirectory() as d:
    ...     p = save_image(Path(d) / "red.png", np.array([[[255, 0, 0]]], np.uint8))
    ...     read_image(p).tolist()
    [[[1.0, 0.0, 0.0]]]
    """
    p = Path(path)
    with _open_checked(p, None, downsample_hint=False) as im:
        w, h = im.size
        check_memory("load", (h, w), name=str(p), extra_bytes=w * h * _pil_bytes_per_pixel(im.mode))
        return np.asarray(_pil_to_unit(ImageOps.exif_transpose(im)), np.float32)


def _rgb8(path: Path, name: str) -> NDArray[np.uint8]:
    """A colour file as (H, W, 3|4) uint8 through :func:`read_image` (its limits and
    one-line errors, prefixed with ``name``); 16-bit files are rounded to 8 bits.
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


def read_rgb(source: ImageSource, *, name: str = "image"
             ) -> tuple[NDArray[np.float64], NDArray[np.float64] | None]:
    """A colour image (a reference palette image, a scribble) as RGB and alpha in [0, 1].

    Parameters
    ----------
    source : str, path-like or array_like
        An image file (the formats and limits of :func:`read_image`; palette, gray and
        CMYK files are converted, EXIF orientation applied), or an ``(H, W, 3|4)`` array
        (``uint8``, or float in [0, 1]).
    name : str, optional
        The parameter name used in error messages.

    Returns
    -------
    rgb : (H, W, 3) ndarray of float64
        RGB in [0, 1].
    alpha : (H, W) ndarray of float64 or None
        Opacity in [0, 1]; None when the image has no alpha channel.

    Raises
    ------
    InputError
        A missing, unreadable or too large file, or an array that is not RGB(A) uint8 or
        float in [0, 1] (one line starting with ``name``).

    Examples
    --------
    >>> rgb, alpha = read_rgb(np.array([[[255, 0, 0, 128]]], np.uint8))
    >>> rgb.tolist(), alpha.round(3).tolist()
    ([[[1.0, 0.0, 0.0]]], [[0.502]])
    >>> read_rgb("/no/such.png", name="scribble")
    Traceback (most recent call last):
    ...
    texsketch.errors.InputError: scribble: no such file '/no/such.png'
    """
    if isinstance(source, str | os.PathLike):
        arr = _rgb8(Path(source), name)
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


def read_labels(path: str | os.PathLike[str], *, name: str = "labels") -> NDArray[np.int32]:
    """A label map written by :func:`save_labels` (PNG or TIFF) or saved with ``np.save``.

    Parameters
    ----------
    path : str or path-like
        A 16-bit PNG or 32-bit TIFF label image, or a ``.npy`` file (no pickles).
    name : str, optional
        The parameter name used in error messages.

    Returns
    -------
    (H, W) ndarray of int32
        The labels, 0 = no region.

    Raises
    ------
    InputError
        A missing, unreadable or too large file, or not a 2-D integer map.

    Examples
    --------
    >>> import tempfile
    >>> with tempfile.TemporaryDirectory() as d:
    ...     p = save_labels(Path(d) / "labels.png", np.array([[0, 1], [2, 300]]))
    ...     read_labels(p).tolist()
    [[0, 1], [2, 300]]
    """
    p = Path(path)
    if not p.is_file():
        raise InputError(f"{name}: no such file {str(p)!r}")
    if p.suffix.lower() == ".npy":
        try:
            arr = np.load(p, allow_pickle=False)
        except (OSError, ValueError) as e:
            raise InputError(f"{name}: cannot read {str(p)!r} ({e})") from None
    else:
        try:
            with _open_checked(p, None, downsample_hint=False) as im:
                w, h = im.size
                check_memory("load", (h, w), name=str(p),
                             extra_bytes=w * h * _pil_bytes_per_pixel(im.mode))
                arr = np.asarray(im)
        except InputError as e:
            raise InputError(f"{name}: {e}") from None
    if arr.ndim != 2 or not np.issubdtype(arr.dtype, np.integer):
        raise InputError(f"{name}: expected a 2-D integer label map, got {arr.dtype} {arr.shape}")
    return arr.astype(np.int32)


def _decoded_to_gray(im: Image.Image, size: tuple[int, int] | None) -> np.ndarray:
    """A loaded PIL image → float32 gray in [0, 1], area-resampled to ``size`` (H, W).

    Works in row strips of at most about :data:`_STRIP_BYTES` of float data: each
    strip is resampled along x and added into the output rows it overlaps, with the
    exact area weights of ``cv2.INTER_AREA`` (:func:`_area_weights`), so the result
    is the area-downsampled image without a full-size float copy.
    """
    w, h = im.size
    top = None
    if im.mode in ("I", "F"):
        hi = float(cast("tuple[float, float]", im.getextrema())[1])  # one band: (min, max)
        top = (65535.0 if hi > 255 else 255.0) if im.mode == "I" else max(hi, 1.0)
    rows = max(1, _STRIP_BYTES // max(1, w * 48))
    if size is None or size == (h, w):
        out = np.empty((h, w), np.float32)
        for y0 in range(0, h, rows):
            strip = im.crop((0, y0, w, min(h, y0 + rows)))
            out[y0: y0 + strip.size[1]] = _flatten_channels(_pil_to_unit(strip, top))
        return out
    # rows first: each strip, C-contiguous as decoded, is added into the output rows it
    # overlaps ((H', r) @ (r, W)); the columns are resampled once at the end. No
    # transposed copy of a full-width strip is ever made (that cost more than the decode).
    wy, wx = _area_weights(h, size[0]).tocsc(), _area_weights(w, size[1])
    acc = np.zeros((size[0], w), np.float64)
    for y0 in range(0, h, rows):
        y1 = min(h, y0 + rows)
        g = _flatten_channels(_pil_to_unit(im.crop((0, y0, w, y1)), top))
        weights = wy[:, y0:y1]  # nonzero only in the few output rows the strip overlaps
        lo, hi = int(weights.indices.min()), int(weights.indices.max()) + 1
        # einsum, not BLAS: a (2, r) @ (r, W) product is too small to gain from threads,
        # and OpenBLAS's spinning threads made it 15x slower on a busy machine
        acc[lo:hi] += np.einsum("ij,jk->ik", weights[lo:hi].toarray(), g, dtype=np.float64)
    return np.asarray((wx @ acc.T).T, np.float32)  # (W', W) @ (W, H')


def _area_weights(n_in: int, n_out: int) -> sparse.csr_matrix:
    """(n_out, n_in) sparse matrix of area-resampling weights (rows sum to 1).

    Output pixel i covers source [i·s, (i+1)·s), s = n_in / n_out; its weight on
    source pixel j is the overlap of [j, j + 1) with that span, divided by s.
    """
    s = n_in / n_out
    lo = np.arange(n_out) * s
    hi = lo + s
    m = int(np.ceil(s)) + 1
    j = np.floor(lo).astype(np.int64)[:, None] + np.arange(m)
    overlap = np.minimum(j + 1, hi[:, None]) - np.maximum(j, lo[:, None])
    keep = (overlap > 1e-12) & (j < n_in)
    i = np.broadcast_to(np.arange(n_out)[:, None], j.shape)
    return sparse.csr_matrix((overlap[keep] / s, (i[keep], j[keep])), shape=(n_out, n_in))


def _pil_to_unit(im: Image.Image, top: float | None = None) -> np.ndarray:
    """A PIL image of any mode → float32 (H, W) or (H, W, C) in [0, 1].

    ``top`` is the value that maps to 1 for the ``I`` and ``F`` modes (default: from
    this image's own maximum).
    """
    mode = im.mode
    if mode == "P" or mode == "PA":
        im = im.convert("RGBA")
        mode = "RGBA"
    if mode in ("1", "L", "LA", "RGB", "RGBA"):
        arr = np.asarray(im.convert("L") if mode == "1" else im)
        return arr.astype(np.float32) / 255.0
    if mode in ("I;16", "I;16B", "I;16L", "I;16N"):
        return np.asarray(im, dtype=np.uint16).astype(np.float32) / 65535.0
    if mode == "I":
        arr = np.asarray(im).astype(np.float64)
        if top is None:
            top = 65535.0 if arr.max() > 255 else 255.0
        return np.clip(arr / top, 0, 1).astype(np.float32)
    if mode == "F":
        arr = np.asarray(im, np.float32)
        if top is None:
            top = max(float(arr.max()), 1.0)
        return np.clip(arr / top, 0, 1)
    if mode in ("CMYK", "YCbCr", "LAB", "HSV", "RGBX", "RGBa", "La"):
        return np.asarray(im.convert("RGBA" if "a" in mode else "RGB"), np.float32) / 255.0
    return np.asarray(im.convert("RGBA"), np.float32) / 255.0


def load_sketch(source: SketchSource, *, max_side: int | None = None) -> np.ndarray:
    """Load a sketch as a ``(H, W) float32`` array in [0, 1], 1 = paper white.

    Parameters
    ----------
    source : str, path-like or array_like
        An image file (PNG, JPEG, TIFF, BMP, WebP; 8 or 16 bit; gray, LA, RGB,
        RGBA or palette; EXIF orientation applied) or an array: ``(H, W)`` or
        ``(H, W, C)`` with C in 1–4, integer (scaled by its dtype range) or float
        in [0, 1]. Transparent pixels are composited on white — clip art usually has
        a transparent background.
    max_side : int, optional
        Downsample (area interpolation) so that the longer side is at most this.
        Without it, files larger than :data:`MAX_PIXELS` are refused. Files are
        downsampled while they are decoded (JPEG at a reduced DCT scale; the others
        stay in Pillow's 8-bit storage and are area-resampled in row strips), so no
        full-size float copy exists;
        files whose decoded pixels would exceed :data:`MAX_DECODE_BYTES` are refused
        even with ``max_side``, and the load is checked against the memory budget
        (:mod:`texsketch.memory`).

    Returns
    -------
    (H, W) ndarray of float32
        A new array; the caller's array is never modified.

    Raises
    ------
    InputError
        One line naming the input: missing file, not an image, truncated file,
        zero size, too many pixels, NaN/inf or wrong dimensions.

    Examples
    --------
    >>> load_sketch(np.zeros((2, 3), np.uint8)).tolist()
    [[0.0, 0.0, 0.0], [0.0, 0.0, 0.0]]
    >>> load_sketch(np.array([[[0, 0, 0, 0]]], np.uint8)).tolist()  # transparent → white
    [[1.0]]
    >>> from texsketch import samples
    >>> load_sketch(samples.load("house"), max_side=96).shape
    (96, 96)
    >>> load_sketch("no/such/sketch.png")
    Traceback (most recent call last):
    ...
    texsketch.errors.InputError: no/such/sketch.png: no such file
    """
    if max_side is not None and (not isinstance(max_side, (int, np.integer)) or max_side < 1):
        raise InputError(f"max_side: expected a positive integer, got {max_side!r}")
    if isinstance(source, (str, os.PathLike)):
        gray = _read_file(Path(source), max_side)
        name = str(source)
    else:
        name = "sketch array"
        try:
            arr = np.asarray(source)
        except (TypeError, ValueError) as e:
            raise InputError(f"{name}: cannot convert to an array ({e})") from None
        if arr.dtype == object:
            raise InputError(f"{name}: cannot convert {type(source).__name__} to an image array")
        arr = _check_array(arr, name)
        gray = _flatten_channels(_to_unit_float(arr, name))
        if max_side is not None:
            gray = _resize_area(gray, int(max_side))
    # gray is always a new float32 array here (never the caller's), so clip in place
    out = np.clip(gray, 0.0, 1.0, out=gray)
    if out.shape[0] == 0 or out.shape[1] == 0:
        raise InputError(f"{name}: the image has zero size {out.shape}")
    return out


def _as_uint(array: ArrayLike, name: str) -> tuple[np.ndarray, str]:
    """Array → (uint8 or uint16 array, PIL mode)."""
    arr = np.asarray(array)
    if arr.ndim == 3 and arr.shape[2] == 1:
        arr = arr[..., 0]
    if not (arr.ndim == 2 or (arr.ndim == 3 and arr.shape[2] in (3, 4))):
        raise InputError(f"{name}: expected (H, W), (H, W, 3) or (H, W, 4), got {arr.shape}")
    if arr.shape[0] == 0 or arr.shape[1] == 0:
        raise InputError(f"{name}: cannot save an image of zero size {arr.shape}")
    if arr.dtype == bool:
        arr = arr.astype(np.uint8) * 255
    elif np.issubdtype(arr.dtype, np.floating):
        if not np.isfinite(arr).all():
            raise InputError(f"{name}: the array contains NaN or infinite values")
        arr = np.clip(np.rint(arr * 255.0), 0, 255).astype(np.uint8)
    elif np.issubdtype(arr.dtype, np.integer):
        if arr.size and arr.min() < 0:
            raise InputError(f"{name}: negative values cannot be saved")
        if arr.dtype != np.uint8:
            if arr.size and arr.max() > 65535:
                raise InputError(f"{name}: values above 65535 do not fit a 16-bit image")
            if arr.ndim != 2:
                if arr.max() > 255:
                    raise InputError(f"{name}: 16-bit images must be single-channel")
                arr = np.clip(arr, 0, 255).astype(np.uint8)
            else:
                arr = arr.astype(np.uint16)
    else:
        raise InputError(f"{name}: unsupported dtype {arr.dtype}")
    if arr.dtype == np.uint16:
        return arr, "I;16"
    return arr, "L" if arr.ndim == 2 else "RGB" if arr.shape[2] == 3 else "RGBA"


def _read_umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


#: The process umask, read once at import (os.umask can only be read by setting it,
#: which is not thread-safe to do per call).
_UMASK = _read_umask()


#: Output groups of :func:`output_set` (temporary → final paths awaiting their rename)
#: and the paths no write may replace (:func:`protect`), per thread / task.
_PENDING: contextvars.ContextVar = contextvars.ContextVar("texsketch_pending", default=None)
_PROTECTED: contextvars.ContextVar = contextvars.ContextVar("texsketch_protected",
                                                            default=frozenset())


def _resolved(path: str | os.PathLike[str]) -> Path:
    try:
        return Path(path).resolve()
    except (OSError, RuntimeError, ValueError):
        return Path(os.path.abspath(path))


def _identity(path: str | os.PathLike[str]) -> tuple[int, int] | None:
    """``(device, inode)`` of the file ``path`` names (links followed), or None."""
    try:
        st = os.stat(path)
    except (OSError, ValueError):
        return None
    return st.st_dev, st.st_ino


def _is_protected(path: Path) -> bool:
    """Whether ``path`` (by resolved name, or as the same file via a hard link) is an input."""
    protected = _PROTECTED.get()
    if not protected:
        return False
    ident = _identity(path)
    return _resolved(path) in protected or (ident is not None and ident in protected)


def _write_target(path: Path) -> tuple[Path, bool]:
    """Where a write to ``path`` lands, and whether it goes through rather than by rename.

    A symlink is followed (a dangling one to the file it names), so the file it points
    at is replaced and the link stays. Anything that exists and is not a regular file
    (a device such as ``/dev/null``, a FIFO, a terminal) is written through: it is the
    user's choice, and renaming over it would replace the device with a file.
    """
    if "\0" in str(path):
        raise InputError(f"{printable(str(path))}: the file name contains a NUL byte")
    try:
        st = os.stat(path)
    except FileNotFoundError:
        st = None
    except OSError as e:
        if e.errno == errno.ELOOP:
            raise InputError(f"{path}: symlink loop; cannot resolve the output") from None
        if e.errno == errno.ENAMETOOLONG:
            raise InputError(f"{path}: cannot write the output (file name too long)") from None
        st = None
    if st is not None and stat.S_ISDIR(st.st_mode):
        raise InputError(f"{path}: is a folder; expected a file name")
    if st is not None and not stat.S_ISREG(st.st_mode):
        return path, True
    if path.is_symlink():
        try:
            return path.resolve(strict=False), False
        except (OSError, RuntimeError):
            raise InputError(f"{path}: symlink loop; cannot resolve the output") from None
    return path, False


def _commit(tmp: Path, final: Path) -> None:
    """Put the finished temporary file in place: a rename, or a copy into a non-file."""
    try:
        st = os.stat(final)
    except OSError:
        st = None
    if st is None or stat.S_ISREG(st.st_mode):
        os.replace(tmp, final)
        return
    try:
        with open(tmp, "rb") as src, open(final, "wb") as dst:
            shutil.copyfileobj(src, dst)
    finally:
        tmp.unlink(missing_ok=True)


def _output_error(path: Path, e: OSError) -> InputError:
    """An OSError while writing ``path`` → one line naming the path (or the folder)."""
    why = e.strerror or type(e).__name__
    if isinstance(e, FileExistsError | NotADirectoryError) and e.filename:
        return InputError(f"{e.filename}: cannot create the folder, a file is in the way")
    where = e.filename if e.filename and Path(e.filename).name != "" else path
    if isinstance(e, PermissionError):
        return InputError(f"{where}: cannot write here ({why})")
    return InputError(f"{path}: cannot write the output ({why})")


def prepare_folder(folder: str | os.PathLike[str]) -> Path:
    """Create an output folder (and parents) or raise one line naming the obstacle.

    Parameters
    ----------
    folder : str or path-like
        The folder; it may exist already.

    Returns
    -------
    Path
        ``folder``, existing and writable.

    Raises
    ------
    InputError
        A file is in the way, the folder cannot be created, or it is not writable.

    Examples
    --------
    >>> import tempfile
    >>> with tempfile.TemporaryDirectory() as d:
    ...     out = prepare_folder(Path(d) / "out" / "png")
    ...     out.is_dir(), out.name
    (True, 'png')
    >>> with tempfile.NamedTemporaryFile() as f:
    ...     prepare_folder(f.name)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    texsketch.errors.InputError: ...: exists and is not a folder
    """
    folder = Path(folder)
    if folder.exists() and not folder.is_dir():
        raise InputError(f"{folder}: exists and is not a folder")
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise _output_error(folder, e) from None
    if not os.access(folder, os.W_OK | os.X_OK):
        raise InputError(f"{folder}: the folder is not writable")
    return folder


@contextlib.contextmanager
def protect(paths: Iterable[str | os.PathLike[str]]) -> Iterator[None]:
    """No :func:`atomic_path` write in the block may replace any of ``paths`` (inputs).

    Parameters
    ----------
    paths : iterable of str or path-like
        The files to protect (compared after resolving links); blocks nest.

    Yields
    ------
    None
        Inside the block, writes to ``paths`` raise :class:`InputError`.

    Examples
    --------
    >>> import tempfile
    >>> with tempfile.TemporaryDirectory() as d:
    ...     sketch = write_text(Path(d) / "in.txt", "ink")
    ...     with protect([sketch]):
    ...         write_text(sketch, "overwritten")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    texsketch.errors.InputError: .../in.txt: refusing to overwrite an input
    """
    paths = list(paths)
    found = {i for i in map(_identity, paths) if i is not None}
    token = _PROTECTED.set(_PROTECTED.get() | {_resolved(p) for p in paths} | found)
    try:
        yield
    finally:
        _PROTECTED.reset(token)


@contextlib.contextmanager
def output_set() -> Iterator[None]:
    """Write a set of outputs all or nothing.

    Every :func:`atomic_path` (so every :func:`save_image` / :func:`write_text`) inside
    the block writes its temporary file as usual, but the renames onto the final names
    wait until the block ends without an error; a failure anywhere (a full disk, a bad
    array, an interrupt) removes all of them, so a reader never finds half a set.

    Yields
    ------
    None
        The renames wait for the end of the block.

    Raises
    ------
    InputError
        A rename fails (the renames not yet done are undone).

    Examples
    --------
    >>> import tempfile
    >>> with tempfile.TemporaryDirectory() as d:
    ...     try:
    ...         with output_set():
    ...             _ = write_text(Path(d) / "a.txt", "first")
    ...             save_image(Path(d) / "b.png", np.full((2, 2), np.nan))
    ...     except InputError as e:
    ...         print(Path(str(e)).name)
    ...     sorted(p.name for p in Path(d).iterdir())
    b.png: the array contains NaN or infinite values
    []
    """
    pending: list[tuple[Path, Path]] = []
    token = _PENDING.set(pending)
    try:
        yield
    except BaseException:
        for tmp, _ in pending:
            tmp.unlink(missing_ok=True)
        raise
    finally:
        _PENDING.reset(token)
    done = 0
    try:
        for tmp, final in pending:
            _commit(tmp, final)
            done += 1
    except OSError as e:
        for tmp, _ in pending[done:]:
            tmp.unlink(missing_ok=True)
        raise _output_error(pending[done][1], e) from None


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike[str]) -> Iterator[Path]:
    """A temporary path beside ``path`` that replaces it only if the block succeeds.

    Readers never see a half-written file, and a failure leaves no file behind. Parent
    folders are created; the file gets the usual mode (``0o666`` less the umask). A
    symlink is followed: the regular file it points at is replaced, the link stays.
    A target that exists and is not a regular file (``/dev/null``, a FIFO, a terminal)
    is written through once the block succeeds, never replaced by a file.

    Parameters
    ----------
    path : str or path-like
        The final file. Inside :func:`output_set` the rename waits for the set.

    Yields
    ------
    Path
        The temporary file (created empty) to write to.

    Raises
    ------
    InputError
        OS errors (a read-only folder, a file where a folder should be, a full disk),
        naming the path; an existing folder at ``path``, a symlink loop, a NUL byte in
        the name and a path protected by :func:`protect` (an input, also through a
        link) are refused before anything is written.

    Examples
    --------
    >>> import tempfile
    >>> with tempfile.TemporaryDirectory() as d:
    ...     with atomic_path(Path(d) / "table.csv") as tmp:
    ...         _ = tmp.write_text("a,b")
    ...     try:
    ...         with atomic_path(Path(d) / "table.csv") as tmp:
    ...             _ = tmp.write_text("half a ta")
    ...             raise KeyboardInterrupt
    ...     except KeyboardInterrupt:
    ...         pass
    ...     [(p.name, p.read_text()) for p in Path(d).iterdir()]
    [('table.csv', 'a,b')]
    """
    path = Path(path)
    target, through = _write_target(path)
    if _is_protected(path):
        raise InputError(f"{path}: refusing to overwrite an input")
    if len(os.fsencode(target.name)) > 255:
        raise InputError(f"{path}: cannot write the output (file name too long)")
    folder = None if through else target.parent
    try:
        if folder is not None:
            folder.mkdir(parents=True, exist_ok=True)
        # a short prefix, so a long (valid) final name still leaves room for the suffix
        fd, tmp_name = tempfile.mkstemp(dir=folder, prefix=f".{target.stem[:64]}.",
                                        suffix=target.suffix[:16])
    except OSError as e:
        if target.parent.exists() and not target.parent.is_dir():
            raise InputError(f"{target.parent}: exists and is not a folder") from None
        raise _output_error(path, e) from None
    os.close(fd)
    tmp = Path(tmp_name)
    pending = _PENDING.get()
    try:
        yield tmp
        os.chmod(tmp, 0o666 & ~_UMASK)  # mkstemp makes 0600; files get the usual mode
        if pending is not None:
            pending.append((tmp, target))
        else:
            _commit(tmp, target)
    except OSError as e:
        tmp.unlink(missing_ok=True)
        raise _output_error(path, e) from None
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


#: Deepest nesting :func:`parse_json` accepts (palettes and colour maps are 2-3 deep).
MAX_JSON_DEPTH = 32


def _depth(value: Any, limit: int) -> int:
    """Nesting depth of a decoded JSON value, counted without recursion (up to ``limit + 1``)."""
    deepest, stack = 0, [(value, 1)]
    while stack:
        v, d = stack.pop()
        if isinstance(v, dict | list):
            deepest = max(deepest, d)
            if d > limit:
                break
            stack.extend((x, d + 1) for x in (v.values() if isinstance(v, dict) else v))
    return deepest


def parse_json(text: str, *, name: str, max_depth: int = MAX_JSON_DEPTH) -> Any:
    """Decode a user's JSON (a palette, a colour map), or fail in one line naming it.

    Parameters
    ----------
    text : str
        The JSON text.
    name : str
        The input's name for the message (an option and file, e.g. ``"colors 'c.json'"``).
    max_depth : int, optional
        Deepest nesting of arrays and objects accepted.

    Returns
    -------
    object
        The decoded value.

    Raises
    ------
    InputError
        Not JSON, nested deeper than ``max_depth`` (Python's decoder would hit its
        recursion limit), or a number too long to convert (over 4300 digits).

    Examples
    --------
    >>> parse_json('{"1": "#ff0000"}', name="colors")
    {'1': '#ff0000'}
    >>> parse_json("[" * 100 + "]" * 100, name="palette")
    Traceback (most recent call last):
    ...
    texsketch.errors.InputError: palette: JSON nested deeper than 32 levels
    """
    try:
        data = json.loads(text)
    except json.JSONDecodeError as e:
        raise InputError(f"{name}: not valid JSON ({e.msg}, line {e.lineno})") from None
    except RecursionError:
        raise InputError(f"{name}: JSON nested deeper than {max_depth} levels") from None
    except ValueError as e:  # e.g. an integer of more than sys.get_int_max_str_digits()
        raise InputError(f"{name}: not usable JSON ({str(e).splitlines()[0][:120]})") from None
    if _depth(data, max_depth) > max_depth:
        raise InputError(f"{name}: JSON nested deeper than {max_depth} levels")
    return data


def write_text(path: str | os.PathLike[str], text: str) -> Path:
    """Write a text file atomically (UTF-8), creating parent folders.

    Parameters
    ----------
    path : str or path-like
        The file (see :func:`atomic_path`).
    text : str
        Its content.

    Returns
    -------
    Path
        The written path.

    Examples
    --------
    >>> import tempfile
    >>> with tempfile.TemporaryDirectory() as d:
    ...     p = write_text(Path(d) / "notes" / "seed.txt", "seed 3")
    ...     p.name, p.read_text(encoding="utf-8")
    ('seed.txt', 'seed 3')
    """
    with atomic_path(path) as tmp:
        tmp.write_text(text, encoding="utf-8")
    return Path(path)


def save_image(path: str | os.PathLike[str], array: ArrayLike, **save_options: Any) -> Path:
    """Write an image atomically (temporary file + rename), creating parent folders.

    Parameters
    ----------
    path : str or path-like
        Destination; the format follows the extension (``.png`` recommended).
    array : ndarray
        Float in [0, 1] (scaled to 8 bit), ``uint8``, or gray integer data up to
        65535 — e.g. a label map — which is written as a 16-bit grayscale PNG.
        ``(H, W)`` gray, ``(H, W, 3)`` RGB or ``(H, W, 4)`` RGBA.
    **save_options
        Passed to Pillow's ``Image.save`` (e.g. ``quality=90`` for JPEG).

    Returns
    -------
    Path
        The written path.

    Raises
    ------
    InputError
        An unsupported extension, shape or dtype, NaN/inf, negative or too large values,
        or a write that fails (see :func:`atomic_path`).

    Examples
    --------
    >>> import tempfile
    >>> from PIL import Image
    >>> with tempfile.TemporaryDirectory() as d:
    ...     with Image.open(save_image(Path(d) / "gray.png", np.array([[0.0, 0.5, 1.0]]))) as im:
    ...         im.mode, np.asarray(im).tolist()
    ('L', [[0, 128, 255]])
    >>> with tempfile.TemporaryDirectory() as d:
    ...     with Image.open(save_image(Path(d) / "labels.png", np.array([[0, 300]]))) as im:
    ...         im.mode
    'I;16'
    """
    path = Path(path)
    arr, mode = _as_uint(array, str(path))
    ext = path.suffix.lower()
    if ext not in IMAGE_EXTS:
        raise InputError(f"{path}: unsupported image extension {path.suffix!r}")
    if mode == "I;16" and ext not in (".png", ".tif", ".tiff"):
        raise InputError(f"{path}: 16-bit images need a .png or .tif file")
    im = Image.fromarray(arr)
    with atomic_path(path) as tmp:
        im.save(tmp, format=Image.registered_extensions()[ext], **save_options)
    return path


def save_labels(path: str | os.PathLike[str], labels: ArrayLike) -> Path:
    """Write a label map losslessly.

    Parameters
    ----------
    path : str or path-like
        The ``.png`` file to write.
    labels : (H, W) array_like of int
        Non-negative labels, 0 = no region.

    Returns
    -------
    Path
        The path written: ``path`` (a 16-bit grayscale PNG) for labels up to 65535. More
        regions do not fit 16 bits, so the map is written as a 32-bit integer TIFF beside
        it instead (``path`` with the suffix ``.tif``), never wrapped around.

    Raises
    ------
    InputError
        Not a 2-D integer map, negative labels, labels above 2^31 - 1, or a failed write.

    Examples
    --------
    >>> import tempfile
    >>> from PIL import Image
    >>> with tempfile.TemporaryDirectory() as d:
    ...     small = save_labels(Path(d) / "labels.png", np.array([[0, 1], [2, 2]]))
    ...     big = save_labels(Path(d) / "many.png", np.array([[0, 70000]]))
    ...     with Image.open(small) as im:
    ...         small.name, np.asarray(im).tolist(), big.name
    ('labels.png', [[0, 1], [2, 2]], 'many.tif')
    """
    path = Path(path)
    lab = np.asarray(labels)
    if lab.ndim != 2 or not np.issubdtype(lab.dtype, np.integer):
        raise InputError(f"{path}: expected a 2-D integer label map, got {lab.dtype} {lab.shape}")
    if lab.size and lab.min() < 0:
        raise InputError(f"{path}: negative labels cannot be saved")
    if not lab.size or lab.max() <= 65535:
        return save_image(path, lab.astype(np.uint16))
    if lab.max() > np.iinfo(np.int32).max:
        raise InputError(f"{path}: labels above 2^31 - 1 cannot be saved")
    path = path.with_suffix(".tif")
    im = Image.fromarray(lab.astype(np.int32), "I")
    with atomic_path(path) as tmp:
        im.save(tmp, format="TIFF", compression="tiff_adobe_deflate")
    return path
