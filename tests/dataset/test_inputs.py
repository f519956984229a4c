"""Input discovery and loaders on small trees in the layouts users have."""

from __future__ import annotations

import json

import numpy as np
import pytest

from texsketch.dataset import discover, load_input, rasterize_strokes, read_class_map
from texsketch.errors import InputError
from texsketch.io import save_image


def _png(path, h=40, w=40):
    img = np.full((h, w), 255, np.uint8)
    img[5:-5, 5] = 0
    save_image(path, img)
    return path


def test_tu_berlin_layout_gives_folder_categories(tmp_path):
    for cat, n in (("airplane", 1), ("airplane", 2), ("alarm clock", 1)):
        _png(tmp_path / "png" / cat / f"{n}.png")
    (tmp_path / "png" / "filelist.txt").write_text("ignored\n")
    found = discover([tmp_path])
    assert [(i.key, i.category) for i in found] == [
        ("airplane/1", "airplane"), ("airplane/2", "airplane"), ("alarm clock/1", "alarm clock")]
    assert found[2].id == "alarm_clock/1"
    assert discover([tmp_path], layout="tu-berlin") == found


def test_imagenet_sketch_layout_maps_wnids(tmp_path):
    for wnid, stem in (("n01440764", "n01440764_10026"), ("n01443537", "n01443537_2")):
        _png(tmp_path / "sketch" / wnid / f"{stem}.JPEG")
    (tmp_path / "LOC_synset_mapping.txt").write_text(
        "n01440764 tench, Tinca tinca\nn01443537 goldfish, Carassius auratus\n")
    found = discover([tmp_path], class_map=tmp_path / "LOC_synset_mapping.txt")
    assert [i.category for i in found] == ["tench", "goldfish"]
    assert found[0].key == "n01440764/n01440764_10026"
    assert [i.category for i in discover([tmp_path])] == ["n01440764", "n01443537"]


def test_class_map_json_forms(tmp_path):
    a = tmp_path / "a.json"
    a.write_text(json.dumps({"n01440764": "tench"}))
    b = tmp_path / "b.json"
    b.write_text(json.dumps({"0": ["n01440764", "great_white_shark"]}))
    assert read_class_map(a) == {"n01440764": "tench"}
    assert read_class_map(b) == {"n01440764": "great white shark"}
    bad = tmp_path / "c.json"
    bad.write_text("[1, 2]")
    with pytest.raises(InputError, match="c.json"):
        read_class_map(bad)


def test_class_folders_and_duplicate_keys(tmp_path):
    _png(tmp_path / "cats" / "x" / "1.png")
    _png(tmp_path / "dogs" / "x" / "1.png")
    found = discover([tmp_path], layout="class-folders")
    assert [i.category for i in found] == ["cats", "dogs"]
    assert len({i.key for i in found}) == 2 and len({i.id for i in found}) == 2
    # the same file reached twice is one input
    assert len(discover([tmp_path / "cats", tmp_path / "cats" / "x" / "1.png"])) == 1


def test_files_globs_and_list_files(tmp_path):
    for n in ("a", "b", "c"):
        _png(tmp_path / "d" / f"{n}.png")
    (tmp_path / "list.txt").write_text("# two of them\nd/a.png\n\nd/c.png\nd/missing.png\n")
    assert [i.key for i in discover([tmp_path / "list.txt"])] == ["d/a", "d/c", "d/missing"]
    assert [i.key for i in discover([str(tmp_path / "d" / "*.png")])] == ["d/a", "d/b", "d/c"]
    assert [i.category for i in discover([tmp_path / "d"])] == [None] * 3
    with pytest.raises(InputError, match="no such file"):
        discover([tmp_path / "nowhere"])
    with pytest.raises(InputError, match="matches nothing"):
        discover([str(tmp_path / "*.jpg")])


def test_limit_and_shuffle_are_seeded(tmp_path):
    for n in range(12):
        _png(tmp_path / f"{n:02d}.png")
    plain = discover([tmp_path], limit=5)
    assert [i.key for i in plain] == ["00", "01", "02", "03", "04"]
    a = discover([tmp_path], shuffle=True, seed=1, limit=5)
    assert a == discover([tmp_path], shuffle=True, seed=1, limit=5)
    assert a != discover([tmp_path], shuffle=True, seed=2, limit=5) and a != plain


def test_plain_folders_are_keyed_below_the_folder_given(tmp_path):
    for rel in ("sketches/house.png", "sketches/a/house.png", "sketches/a/b/cat.png"):
        _png(tmp_path / rel)
    keys = [i.key for i in discover([tmp_path / "sketches"])]
    assert keys == ["a/b/cat", "a/house", "house"]
    (tmp_path / "sketches").rename(tmp_path / "renamed")  # was: every key changed
    assert [i.key for i in discover([tmp_path / "renamed"])] == keys
    # a file given by itself keeps its folder in the key, as before
    assert [i.key for i in discover([tmp_path / "renamed" / "a" / "house.png"])] == ["a/house"]


def _bin_drawing(key_id, strokes, country=b"DE", recognized=1, timestamp=1490000000):
    """One drawing in QuickDraw's binary format (quickdraw-dataset's docs: key_id uint64,
    countrycode 2 bytes, recognized uint8, timestamp uint32, n_strokes uint16, then per
    stroke n_points uint16, x uint8[n], y uint8[n]; little-endian).
    """
    import struct

    out = struct.pack("<Q2sBIH", key_id, country, recognized, timestamp, len(strokes))
    for xs, ys in strokes:
        out += struct.pack("<H", len(xs)) + bytes(xs) + bytes(ys)
    return out


SQUARE = [([10, 240, 240, 10, 10], [10, 10, 240, 240, 10])]
CROSS = [([10, 240], [10, 240]), ([240, 10], [10, 240])]


def test_quickdraw_binary_files_become_inputs(tmp_path):
    from texsketch.dataset import rasterize_strokes

    (tmp_path / "qd").mkdir()
    path = tmp_path / "qd" / "cat.bin"
    path.write_bytes(_bin_drawing(5152802093400064, SQUARE) + _bin_drawing(7, CROSS))
    found = discover([path])
    assert [(i.key, i.category) for i in found] == [("cat/5152802093400064", "cat"),
                                                    ("cat/7", "cat")]
    assert discover([tmp_path / "qd"]) == found  # a folder of .bin files: the quickdraw layout
    sketch = load_input(found[1], size=64)
    assert np.array_equal(sketch, rasterize_strokes([[list(x), list(y)] for x, y in CROSS],
                                                    size=64))
    assert np.array_equal(load_input(found[0], size=64),
                          rasterize_strokes([[list(x), list(y)] for x, y in SQUARE], size=64))
    # a file cut inside its second drawing: the first is read, the second fails in one line
    path.write_bytes(_bin_drawing(1, SQUARE) + _bin_drawing(2, CROSS)[:-3])
    found = discover([path])
    assert [i.key for i in found] == ["cat/1", "cat/record2"]
    with pytest.raises(InputError, match=r"cat.bin:\d+: not a QuickDraw binary drawing"):
        load_input(found[1], size=64)


def _ndjson(path, records):
    path.write_text("".join(r if isinstance(r, str) else json.dumps(r) + "\n" for r in records))
    return path


def test_quickdraw_ndjson_lines_become_inputs(tmp_path):
    rec = {"word": "cat", "key_id": "123", "recognized": True,
           "drawing": [[[0, 255], [0, 255]], [[0, 255], [255, 0]]]}
    f = _ndjson(tmp_path / "cat.ndjson", [rec, dict(rec, key_id="124"), "{broken\n"])
    found = discover([f])
    assert [(i.key, i.category) for i in found] == [
        ("cat/123", "cat"), ("cat/124", "cat"), ("cat/line3", None)]
    img = load_input(found[0], size=64)
    assert img.shape == (64, 64) and img.dtype == np.float32
    # an X: both diagonals inked, the middle of the top edge paper
    assert img[32, 32] < 0.2 and img[8, 8] < 0.3 and img[8, 55] < 0.3
    assert img[2, 32] == 1.0
    with pytest.raises(InputError, match=r"cat.ndjson:\d+: not a QuickDraw record"):
        load_input(found[2])
    assert discover([tmp_path]) == found  # a folder of .ndjson files


def test_rasterized_strokes_are_antialiased_and_scale_with_width():
    stroke = [[[0, 100], [10, 60]]]  # a sloped line: anti-aliasing gives grey levels
    thin = rasterize_strokes(stroke, size=64, width=1.0)
    thick = rasterize_strokes(stroke, size=64, width=4.0)
    grey = (thin > 0.05) & (thin < 0.95)
    assert grey.sum() > 20
    assert (thick < 0.5).sum() > 2.5 * (thin < 0.5).sum()
    # the raw format's third (time) row is ignored
    raw = rasterize_strokes([[[0, 100], [10, 60], [0, 5]]], size=64, width=1.0)
    np.testing.assert_array_equal(raw, thin)
    with pytest.raises(InputError, match="drawing"):
        rasterize_strokes([], size=64)


def test_size_is_the_long_side(tmp_path):
    from texsketch.dataset import Input

    big = Input("x/big", str(_png(tmp_path / "big.png", 100, 50)))
    small = Input("x/small", str(_png(tmp_path / "small.png", 20, 40)))
    assert load_input(big, size=64).shape == (64, 32)
    assert load_input(small, size=64).shape == (32, 64)
    assert load_input(small).shape == (20, 40)


def test_more_regions_than_a_16_bit_mask_holds_is_one_line():
    # #26 minor: labels were written with astype(np.uint16), so region 65536 became 0
    import numpy as np

    from texsketch.dataset._task import MAX_MASK_LABEL, mask_bits
    from texsketch.errors import InputError

    labels = np.zeros((2, 2), np.int32)
    labels[0, 0] = MAX_MASK_LABEL
    assert mask_bits(labels, "16") == 16
    labels[0, 0] = MAX_MASK_LABEL + 1
    with pytest.raises(InputError, match=r"^grid\.png: 65536 regions, more than the 65535 a "
                                         r"16-bit mask holds; raise --min-area$"):
        mask_bits(labels, "auto", name="grid.png")
