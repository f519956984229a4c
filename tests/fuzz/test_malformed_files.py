"""Fuzz catalogue, round two (#26 items 11, 13): files whose header lies, and structured
files (TOML, JSON, ndjson, CSV) nested deep, huge or of the wrong shape: one line naming
the file and what is wrong, never a traceback."""

import struct
import zlib

import numpy as np
import pytest
from fuzz_files import _chunk

from texsketch.errors import InputError
from texsketch.io import load_sketch


def _png(w, h, raw: bytes, *, interlace=0) -> bytes:
    return (b"\x89PNG\r\n\x1a\n"
            + _chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 0, 0, 0, interlace))
            + _chunk(b"IDAT", zlib.compress(raw, 9)) + _chunk(b"IEND", b""))


def _adam7(img: np.ndarray) -> bytes:
    """The interlaced scanlines of a gray 8-bit image (filter 0)."""
    out = b""
    for x0, y0, dx, dy in ((0, 0, 8, 8), (4, 0, 8, 8), (0, 4, 4, 8), (2, 0, 4, 4),
                           (0, 2, 2, 4), (1, 0, 2, 2), (0, 1, 1, 2)):
        sub = img[y0::dy, x0::dx]
        if sub.size:
            out += b"".join(b"\x00" + row.tobytes() for row in sub)
    return out


# item 11: a header that lies ------------------------------------------------------------------
def test_a_png_whose_data_is_shorter_than_its_header_is_refused(tmp_path):
    side = 30000  # a 397-byte file: 30000² claimed, 10 rows held; cost 60 s of work
    p = tmp_path / "liar.png"
    row = b"\x00" + b"\xff" * side
    p.write_bytes(_png(side, side, row * 10))
    with pytest.raises(InputError) as e:
        load_sketch(p, max_side=512)
    assert str(e.value) == (f"{p}: truncated PNG: the header says {side}x{side} but the data "
                            "holds only about 10 of 30000 rows")


def test_complete_pngs_still_load_plain_and_interlaced(tmp_path):
    img = (np.arange(13 * 11).reshape(11, 13) % 256).astype(np.uint8)
    plain = tmp_path / "plain.png"
    plain.write_bytes(_png(13, 11, b"".join(b"\x00" + r.tobytes() for r in img)))
    inter = tmp_path / "inter.png"
    inter.write_bytes(_png(13, 11, _adam7(img), interlace=1))
    for p in (plain, inter):
        assert np.array_equal(np.rint(load_sketch(p) * 255).astype(np.uint8), img)
    short = tmp_path / "short.png"
    short.write_bytes(_png(13, 11, _adam7(img)[:-20], interlace=1))
    with pytest.raises(InputError, match="truncated PNG: the header says 13x11"):
        load_sketch(short)
