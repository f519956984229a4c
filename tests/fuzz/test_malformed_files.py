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


# item 13: structured files deep, huge or of the wrong shape ------------------------------------
@pytest.fixture
def sketch(tmp_path):
    from texsketch import samples
    from texsketch.io import save_image

    return save_image(tmp_path / "house.png", samples.load("house"))


def _one_line(err: str, prefix: str) -> str:
    lines = [ln for ln in err.splitlines() if ln.startswith(prefix)]
    assert len(lines) == 1, err
    assert "Traceback" not in err
    return lines[0]


DEEP = 100_000


@pytest.mark.parametrize("content, message", [
    (b"a = " + b"{b = " * DEEP + b"1" + b"}" * DEEP + b"\n", "nested too deeply"),
    (b"a = " + b"[" * DEEP + b"]" * DEEP + b"\n", "nested too deeply"),
    (b"dot_r0 = " + b"9" * 5000 + b"\n", "invalid TOML"),
])
def test_style_toml_deep_or_huge(sketch, tmp_path, capsys, content, message):
    from texsketch.cli import main

    f = tmp_path / "bad.toml"
    f.write_bytes(content)
    assert main(["colorize", str(sketch), "-o", str(tmp_path / "o"), "--style", str(f)]) == 2
    line = _one_line(capsys.readouterr().err, "texsketch colorize:")
    assert line.startswith(f"texsketch colorize: error: {f}: ") and message in line


@pytest.mark.parametrize("kind, content, message", [
    ("palette", "[" * DEEP + "]" * DEEP, "JSON nested deeper than 32 levels"),
    ("palette", "[" + "9" * 5000 + "]", "not usable JSON"),
    ("palette", '{"a": 1}', "expected a list of colors or a saved color plan"),
    ("palette", '[{"hex": "#ff0000"}, {"x": 1}]', "colors[1] has no 'hex'"),
    ("user", "[" * DEEP + "]" * DEEP, "JSON nested deeper than 32 levels"),
    ("user", '{"1": ' + "9" * 5000 + "}", "not usable JSON"),
    ("user", '{"colors": [{"region_id": 1, "s": 0.5, "l": 0.5}]}', "has no 'h'"),
    ("user", '{"colors": [{"h": 1, "s": 0.5, "l": 0.5}]}', "colors[0] is not an entry"),
    ("user", '{"colors": [5]}', "colors[0] is not an entry of a saved color plan"),
])
def test_colour_json_deep_huge_or_misshapen(sketch, tmp_path, capsys, kind, content, message):
    from texsketch.cli import main

    f = tmp_path / "c.json"
    f.write_text(content)
    assert main(["colors", str(sketch), "--colors", f"{kind}:{f}"]) == 2
    line = _one_line(capsys.readouterr().err, "texsketch colors: error:")
    assert message in line and str(f) in line


def test_a_deep_quickdraw_line_is_recorded_not_fatal():
    import json
    import tempfile
    from pathlib import Path

    from texsketch.dataset._inputs import Input, load_input

    with tempfile.TemporaryDirectory() as d:
        f = Path(d) / "cat.ndjson"
        f.write_text('{"word": "cat", "drawing": ' + "[" * DEEP + "]" * DEEP + "}\n"
                     + json.dumps({"word": "cat", "drawing": [[[0, 9], [0, 9]]]}) + "\n")
        inp = Input(key="cat/x", source=str(f), category="cat", offset=0)
        with pytest.raises(InputError, match="not a QuickDraw record"):
            load_input(inp, size=32)


@pytest.mark.parametrize("content, message", [
    (None, "a row has fewer fields than the header"),
    ("big", "not a readable CSV"),
    (b"participant,x\nd\xe9j\xe0,1\n", "not UTF-8 text"),
])
def test_study_export_include_malformed(tmp_path, content, message):
    from study.collect import export_responses
    from study.design import example_study

    study_dir, design = example_study(tmp_path / "s", attention_checks=0)
    head = ("participant,slot,study_id,prolific_pid,prolific_study_id,session_id,item,"
            "criterion,rating,rt_ms,position,trial,timestamp\n")
    f = tmp_path / "inc.csv"
    if content is None:
        f.write_text(head + f"p1,0,{design['study_id']},,,\n")
    elif content == "big":
        f.write_text(head + "p1," + "x" * 200_000 + "\n")
    else:
        f.write_bytes(content)
    with pytest.raises(InputError) as e:
        export_responses(study_dir, tmp_path / "out.csv", include=[f])
    assert str(e.value).startswith(f"--include {f}: ") and message in str(e.value)
