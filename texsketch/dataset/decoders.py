"""WebDataset decoders that keep a generated dataset's label maps exact.

Every built-in ``webdataset`` image decoder (``"rgb"``, ``"l"``, ``"torchrgb"``, ...)
converts ``mask.png`` to 8 bits, so labels 300 and 1000 both become 255. Put
:func:`mask_handler` first in ``.decode(...)``: it decodes ``mask.png`` (16-bit, or 8-bit
with ``mask_bits="auto"``) to an ``(H, W) uint16`` array of region ids and leaves every
other member to the decoders after it.

>>> import glob, webdataset as wds
>>> from texsketch.dataset import decoders
>>> shards = sorted(glob.glob("DATASET/shards/*.tar"))
>>> dataset = wds.WebDataset(shards, shardshuffle=False).decode(
...     decoders.mask_handler, "rgb")  # doctest: +SKIP
"""

from __future__ import annotations

import io
from typing import Any

import numpy as np
from numpy.typing import NDArray
from PIL import Image

from ..errors import InputError

__all__ = ["decode_mask", "mask_handler", "MASK_EXTENSION"]

#: The sample member holding the label map.
MASK_EXTENSION = "mask.png"


def decode_mask(data: bytes) -> NDArray[np.uint16]:
    """A label map PNG (8- or 16-bit gray) as region ids.

    Parameters
    ----------
    data : bytes
        The PNG file's bytes.

    Returns
    -------
    (H, W) ndarray of uint16
        The labels, exactly as written (0 = no region).

    Raises
    ------
    InputError
        The bytes are not a gray PNG label map.

    Examples
    --------
    >>> labels = np.array([[0, 300], [1000, 65535]], np.uint16)
    >>> buf = io.BytesIO(); Image.fromarray(labels).save(buf, format="PNG")
    >>> decode_mask(buf.getvalue()).tolist()
    [[0, 300], [1000, 65535]]
    """
    try:
        with Image.open(io.BytesIO(data)) as im:
            if im.format != "PNG" or im.mode not in ("L", "I;16", "I;16B", "I"):
                raise InputError(f"mask.png: expected a gray PNG label map, got "
                                 f"{im.format} {im.mode}")
            arr = np.asarray(im)
    except (OSError, SyntaxError) as e:
        raise InputError(f"mask.png: not a PNG image ({e})") from None
    if arr.dtype.kind == "i" and (arr.min() < 0 or arr.max() > 65535):
        raise InputError("mask.png: labels outside 0..65535")
    return arr.astype(np.uint16)


def mask_handler(key: str, data: bytes) -> Any:
    """A ``webdataset`` decoder handler: ``mask.png`` → :func:`decode_mask`, else None.

    Parameters
    ----------
    key : str
        The member's key (``"mask.png"`` or ``"KEY.mask.png"``).
    data : bytes
        Its bytes.

    Returns
    -------
    ndarray of uint16 or None
        The labels, or None for any other member (the next decoder handles it).

    Examples
    --------
    >>> buf = io.BytesIO(); Image.fromarray(np.full((2, 2), 700, np.uint16)).save(buf, "PNG")
    >>> int(mask_handler("mask.png", buf.getvalue()).max()), mask_handler("color.png", b"")
    (700, None)
    """
    if key.lower() == MASK_EXTENSION or key.lower().endswith("." + MASK_EXTENSION):
        return decode_mask(data)
    return None
