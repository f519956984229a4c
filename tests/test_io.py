"""Sketch I/O: round trips per format and depth, and one test per bad input."""

import io as pyio
import os
import struct
import zlib

import numpy as np
import pytest
from PIL import Image

import texsketch.io as tio
from texsketch.errors import InputError
from texsketch.io import MAX_PIXELS, load_sketch, save_image


@pytest.fixture
def gray():
    rng = np.random.default_rng(0)
    return rng.integers(0, 256, (17, 23), dtype=np.uint8)


@pytest.mark.parametrize("ext", ["png", "tif", "bmp", "webp"])
def test_lossless_round_trip_8bit(tmp_path, gray, ext):
    path = tmp_path / f"s.{ext}"
    Image.fromarray(gray).save(path, **({"lossless": True} if ext == "webp" else {}))
    out = load_sketch(path)
    assert out.dtype == np.float32 and out.shape == gray.shape
    np.testing.assert_allclose(out, gray / 255.0, atol=1e-6)


def test_jpeg_is_close(tmp_path):
    img = np.full((32, 32), 255, np.uint8)
    img[8:24, 8:24] = 0
    Image.fromarray(img).save(tmp_path / "s.jpg", quality=95)
    out = load_sketch(tmp_path / "s.jpg")
    assert np.abs(out - img / 255.0).mean() < 0.03


@pytest.mark.parametrize("ext", ["png", "tif"])
def test_16bit_round_trip(tmp_path, ext):
    a = (np.arange(12, dtype=np.uint16).reshape(3, 4) * 5000).astype(np.uint16)
    path = save_image(tmp_path / f"l.{ext}", a)
    with Image.open(path) as im:
        back = np.asarray(im)
    assert back.dtype == np.uint16 and np.array_equal(back, a)
    np.testing.assert_allclose(load_sketch(path), a / 65535.0, atol=1e-6)


def test_rgb_uses_luma(tmp_path):
    rgb = np.zeros((2, 2, 3), np.uint8)
    rgb[0, 0] = (255, 0, 0)
    rgb[1, 1] = (255, 255, 255)
    Image.fromarray(rgb).save(tmp_path / "c.png")
    out = load_sketch(tmp_path / "c.png")
    assert out[0, 0] == pytest.approx(0.2126, abs=1e-3)
    assert out[1, 1] == pytest.approx(1.0)


def test_rgba_and_la_composite_on_white(tmp_path):
    rgba = np.zeros((2, 2, 4), np.uint8)  # black ink ...
    rgba[0, 0, 3] = 255  # ... opaque only at (0, 0)
    rgba[0, 1, 3] = 128
    Image.fromarray(rgba, "RGBA").save(tmp_path / "a.png")
    out = load_sketch(tmp_path / "a.png")
    assert out[0, 0] == 0.0 and out[1, 1] == 1.0
    assert out[0, 1] == pytest.approx(1 - 128 / 255, abs=1e-3)
    la = Image.fromarray(rgba[..., [0, 3]], "LA")
    la.save(tmp_path / "la.png")
    np.testing.assert_allclose(load_sketch(tmp_path / "la.png"), out, atol=1e-6)


def test_palette_image(tmp_path):
    im = Image.new("P", (3, 1))
    im.putpalette([0, 0, 0, 255, 255, 255] + [0] * 762)
    im.putdata([0, 1, 0])
    im.save(tmp_path / "p.png")
    assert load_sketch(tmp_path / "p.png").tolist() == [[0.0, 1.0, 0.0]]


def test_exif_orientation_applied(tmp_path):
    img = np.full((2, 4), 255, np.uint8)
    img[0, 0] = 0  # ink at top-left of the stored pixels
    im = Image.fromarray(img)
    exif = Image.Exif()
    exif[0x0112] = 6  # rotate 90° clockwise to display
    im.save(tmp_path / "r.jpg", exif=exif, quality=100)
    out = load_sketch(tmp_path / "r.jpg")
    assert out.shape == (4, 2)
    assert out[0, 1] < 0.5  # top-left moved to top-right


def test_png_exif_orientation_is_read_after_the_memory_check(tmp_path, monkeypatch):
    # a PNG's eXIf chunk may follow the pixel data, so Pillow decodes the whole image to
    # find it: reading the orientation first decoded a bomb before the memory check
    img = np.full((2, 4), 255, np.uint8)
    img[0, 0] = 0
    exif = Image.Exif()
    exif[0x0112] = 6
    buf = pyio.BytesIO()
    Image.fromarray(img).save(buf, "PNG")
    data = exif.tobytes()  # an eXIf chunk after the pixel data, just before IEND
    chunk = struct.pack(">I", len(data)) + b"eXIf" + data
    chunk += struct.pack(">I", zlib.crc32(b"eXIf" + data))
    raw = buf.getvalue()
    (tmp_path / "r.png").write_bytes(raw[:-12] + chunk + raw[-12:])
    with Image.open(tmp_path / "r.png") as im:
        assert "exif" not in im.info  # Pillow must decode to find it
    assert load_sketch(tmp_path / "r.png")[0, 1] < 0.5  # still applied

    def refuse(*args, **kwargs):
        raise InputError("refused")

    def no_decode(self):
        raise AssertionError("decoded before the memory check")

    monkeypatch.setattr(tio, "check_memory", refuse)
    monkeypatch.setattr(Image.Image, "load", no_decode)
    monkeypatch.setattr("PIL.ImageFile.ImageFile.load", no_decode)
    with pytest.raises(InputError, match="refused"):
        load_sketch(tmp_path / "r.png")


def test_max_side_downsamples_with_area(tmp_path):
    img = np.zeros((100, 50), np.uint8)
    img[:, 25:] = 255
    out = load_sketch(img, max_side=10)
    assert out.shape == (10, 5)
    assert out.mean() == pytest.approx(0.5, abs=0.11)


def test_array_input_not_mutated_and_copied():
    a = np.full((4, 4), 0.5, np.float32)
    out = load_sketch(a)
    out[:] = 0
    assert (a == 0.5).all()


def _err(source, match, **kw):
    with pytest.raises(InputError, match=match) as e:
        load_sketch(source, **kw)
    assert "\n" not in str(e.value)


def test_missing_file(tmp_path):
    _err(tmp_path / "nope.png", "nope.png: no such file")


def test_not_an_image(tmp_path):
    (tmp_path / "t.png").write_text("hello")
    _err(tmp_path / "t.png", "t.png: not an image")


def test_empty_file(tmp_path):
    (tmp_path / "e.png").write_bytes(b"")
    _err(tmp_path / "e.png", "e.png: the file is empty")


def test_truncated_file(tmp_path, gray):
    buf = pyio.BytesIO()
    Image.fromarray(gray).save(buf, "PNG")
    (tmp_path / "t.png").write_bytes(buf.getvalue()[:80])
    _err(tmp_path / "t.png", "t.png: cannot decode the image \\(truncated")


def test_directory(tmp_path):
    _err(tmp_path, "is a directory")


def test_zero_size_array():
    _err(np.zeros((0, 5)), "zero size")


def test_decompression_bomb_refused_unless_max_side(tmp_path, monkeypatch):
    import texsketch.io as tio

    Image.new("L", (64, 64), 255).save(tmp_path / "big.png")
    monkeypatch.setattr(tio, "MAX_PIXELS", 1000)
    _err(tmp_path / "big.png", "exceeds the limit of 1000")
    assert load_sketch(tmp_path / "big.png", max_side=16).shape == (16, 16)
    assert MAX_PIXELS == 8192 * 8192


@pytest.mark.parametrize("bad", [np.nan, np.inf])
def test_nan_inf(bad):
    a = np.ones((3, 3))
    a[1, 1] = bad
    _err(a, "NaN or infinite")


@pytest.mark.parametrize("shape", [(5,), (2, 2, 2, 2), (4, 4, 5)])
def test_wrong_dimensions(shape):
    _err(np.zeros(shape), "expected an \\(H, W\\)")


def test_float_out_of_range():
    _err(np.full((2, 2), 2.0), "must lie in \\[0, 1\\]")


def test_bad_max_side():
    _err(np.zeros((2, 2)), "max_side", max_side=0)


def test_save_image_float_gray_rgb_and_atomic(tmp_path):
    p = save_image(tmp_path / "sub" / "f.png", np.full((3, 3), 0.5))
    with Image.open(p) as im:
        assert np.asarray(im).tolist()[0][0] == 128
    rgb = save_image(tmp_path / "rgb.png", np.zeros((3, 3, 3), np.uint8))
    with Image.open(rgb) as im:
        assert im.mode == "RGB"
    assert sorted(x.name for x in (tmp_path / "sub").iterdir()) == ["f.png"]  # no temp left
    mask = os.umask(0)
    os.umask(mask)
    assert (p.stat().st_mode & 0o777) == 0o666 & ~mask  # not mkstemp's private 0600


def test_save_image_rejects(tmp_path):
    with pytest.raises(InputError, match="unsupported image extension"):
        save_image(tmp_path / "x.gif", np.zeros((2, 2)))
    with pytest.raises(InputError, match="do not fit a 16-bit"):
        save_image(tmp_path / "x.png", np.full((2, 2), 70000, np.int64))
    with pytest.raises(InputError, match="NaN"):
        save_image(tmp_path / "x.png", np.full((2, 2), np.nan))
    assert not (tmp_path / "x.png").exists()


def test_atomic_path_leaves_nothing_on_failure(tmp_path):
    from texsketch.io import atomic_path, write_text

    target = tmp_path / "a" / "t.csv"
    write_text(target, "old\n")
    with pytest.raises(RuntimeError), atomic_path(target) as tmp:
        tmp.write_text("half")
        raise RuntimeError("crash mid-write")
    assert target.read_text() == "old\n"  # the previous file is intact
    assert [p.name for p in target.parent.iterdir()] == ["t.csv"]  # no temp left


def test_read_image_colour_with_the_loader_checks(tmp_path, monkeypatch):
    """read_image decodes in colour with load_sketch's checks, each a one-line error."""
    from texsketch import io as tio

    p = tio.save_image(tmp_path / "rgba.png", np.full((3, 5, 4), (255, 0, 0, 128), np.uint8))
    img = tio.read_image(p)
    assert img.shape == (3, 5, 4) and img.dtype == np.float32
    assert np.allclose(img[0, 0], (1, 0, 0, 128 / 255))
    (tmp_path / "empty.png").write_bytes(b"")
    for bad, message in ((tmp_path / "empty.png", "the file is empty"),
                         (tmp_path, "is a directory"),
                         (tmp_path / "missing.png", "no such file")):
        with pytest.raises(InputError, match=message):
            tio.read_image(bad)
    monkeypatch.setattr(tio, "MAX_PIXELS", 10)
    with pytest.raises(InputError, match=r"15 pixels exceeds the limit of 10") as e:
        tio.read_image(p)
    assert "max_side" not in str(e.value)  # read_image has no max_side to suggest
