"""Generated hostile inputs for the fuzz catalogue (nothing binary is committed)."""

from __future__ import annotations

import struct
import zlib

import numpy as np


def _chunk(kind: bytes, data: bytes) -> bytes:
    return (struct.pack(">I", len(data)) + kind + data
            + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF))


def write_grid_png(path, side: int, *, bits: int = 1, pitch: int = 1000, width: int = 20,
                   idat: bool = True) -> int:
    """A ``side``² gray PNG of black grid lines on white, streamed row by row.

    The file is tiny (the rows compress to almost nothing) while the decoded image is
    ``side``² pixels: a decompression bomb that is still a real drawing. ``bits`` is 1
    or 8. With ``idat=False`` only the header is written (for refusals that must
    happen before decoding). Returns the file size.
    """
    if bits not in (1, 8):
        raise ValueError("bits: 1 or 8")
    row_bytes = (side + 7) // 8 if bits == 1 else side
    white = np.full(row_bytes, 0xFF, np.uint8)
    x = np.arange(side)
    ink = (x % pitch) < width
    if bits == 1:
        lined = np.packbits(~ink)
    else:
        lined = np.where(ink, 0, 255).astype(np.uint8)
    plain_row = b"\x00" + white.tobytes()
    grid_row = b"\x00" + lined.tobytes()
    full_row = b"\x00" + np.zeros(row_bytes, np.uint8).tobytes()
    z = zlib.compressobj(9)
    parts = [b"\x89PNG\r\n\x1a\n",
             _chunk(b"IHDR", struct.pack(">IIBBBBB", side, side, bits, 0, 0, 0, 0))]
    if idat:
        data = []
        for y in range(side):
            row = full_row if (y % pitch) < width else grid_row
            data.append(z.compress(row))
        data.append(z.flush())
        parts.append(_chunk(b"IDAT", b"".join(data)))
    else:
        parts.append(_chunk(b"IDAT", zlib.compress(plain_row)))
    parts.append(_chunk(b"IEND", b""))
    blob = b"".join(parts)
    with open(path, "wb") as f:
        f.write(blob)
    return len(blob)
