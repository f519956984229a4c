import inspect
import json
import math

import numpy as np
import pytest
from color_shapes import ciede, face
from PIL import Image

from texsketch.color import ColorPlan, parse_colors_option, plan_colors
from texsketch.color._heuristic import DELTA_E_MIN
from texsketch.color._settings import PaletteSettings
from texsketch.color._user import (
    parse_color,
    plan_palette,
    plan_user,
    read_palette,
    reference_palette,
)
from texsketch.errors import InputError
from texsketch.segmentation import Regions
from texsketch.settings import SETTINGS


def stripes(widths, height=10, line=1):
    """Vertical stripes of the given widths, ids 1.. left to right, unassigned lines between."""
    lab = np.zeros((height, sum(widths) + line * (len(widths) - 1)), np.int32)
    x = 0
    for i, w in enumerate(widths, start=1):
        lab[:, x : x + w] = i
        x += w + line
    return Regions.from_labels(lab)


def rgb8(code):
    return tuple(int(code[i : i + 2], 16) for i in (1, 3, 5))


# colors ------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("value", "hsl"),
    [
        ("#00ff00", (120.0, 1.0, 0.5)),
        ("#fff", (0.0, 0.0, 1.0)),
        ("hsl(210, 50%, 40%)", (210.0, 0.5, 0.4)),
        ("HSL(370deg 10% 20%)", (10.0, 0.1, 0.2)),
        ([30, 0.25, 0.75], (30.0, 0.25, 0.75)),
        ({"h": 360, "s": 1, "l": 0}, (0.0, 1.0, 0.0)),
    ],
)
def test_parse_color(value, hsl):
    np.testing.assert_allclose(parse_color(value), hsl, atol=1e-12)


@pytest.mark.parametrize("bad", ["#12345", "red", [10, 50, 40], {"h": 1}, None])
def test_parse_color_rejects(bad):
    with pytest.raises(InputError, match="color"):
        parse_color(bad)


def test_palette_files(tmp_path):
    want = [parse_color(c) for c in ("#e63946", "#457b9d", "#a8dadc")]
    (tmp_path / "p.json").write_text(json.dumps(["#e63946", "#457b9d", "#a8dadc"]))
    (tmp_path / "p.txt").write_text("# my palette\n#e63946\n\n#457b9d  blue\n// x\n#a8dadc\n")
    (tmp_path / "p.gpl").write_text(
        "GIMP Palette\nName: x\nColumns: 3\n#\n230  57  70 red\n69 123 157\n168 218 220 c\n"
    )
    for f in ("p.json", "p.txt", "p.gpl"):
        np.testing.assert_allclose(read_palette(tmp_path / f), want, atol=1e-12)
    np.testing.assert_allclose(read_palette("#e63946,#457b9d,#a8dadc"), want, atol=1e-12)
    with pytest.raises(InputError, match="no such file"):
        read_palette(tmp_path / "missing.txt")


def test_binary_files_are_one_line_errors(tmp_path):
    """An image given where a palette or colour map file is expected (a user mistake)."""
    png = tmp_path / "sketch.png"
    Image.new("RGB", (4, 4), (200, 10, 10)).save(png)
    regions = stripes([5, 30, 12])
    for options, name in (({"method": "palette", "palette": png}, "palette"),
                          ({"method": "user", "colors": png}, "colors")):
        with pytest.raises(InputError) as e:
            plan_colors(np.ones(regions.labels.shape, np.float32), regions, **options)
        msg = str(e.value)
        assert msg.startswith(f"{name}: ") and "is not UTF-8 text" in msg and "\n" not in msg


# palette -----------------------------------------------------------------------------------
def test_palette_assigned_by_area_order():
    regions = stripes([5, 30, 12, 20])  # area order: 2, 4, 3, 1
    plan = plan_colors(None, regions, method="palette",
                       palette=["#ff0000", "#00ff00", "#0000ff", "#ffff00"])
    assert {c.region_id: c.hex for c in plan} == {
        2: "#ff0000", 4: "#00ff00", 3: "#0000ff", 1: "#ffff00"
    }
    assert all(c.source == "palette" for c in plan)


def test_palette_lightness_order():
    regions = stripes([5, 30, 12])  # area order: 2, 3, 1
    plan = plan_colors(None, regions, method="palette", order="lightness",
                       palette=["#202020", "#e0e0e0", "#808080"])
    assert {c.region_id: c.hex for c in plan} == {2: "#e0e0e0", 3: "#808080", 1: "#202020"}


def test_more_regions_than_colors_maximises_contrast():
    regions = stripes([40, 30, 20, 10])  # a chain 1-2-3-4
    plan = plan_colors(None, regions, method="palette", palette=["#000080", "#ffd700"])
    # 1, 2 take the colors in order; 3 (neighbours 2, 4) must differ from 2; 4 from 3
    assert [plan[i].hex for i in (1, 2, 3, 4)] == ["#000080", "#ffd700", "#000080", "#ffd700"]
    assert ciede(plan[2], plan[3]) >= DELTA_E_MIN


def _flat_image(tmp_path, counts_colors):
    rows = []
    for n, code in counts_colors:
        rows += [rgb8(code)] * n
    arr = np.array(rows, np.uint8).reshape(10, -1, 3)
    p = tmp_path / "ref.png"
    Image.fromarray(arr).save(p)
    return p


def test_reference_dominant_colors_exact(tmp_path):
    ref = _flat_image(tmp_path, [(500, "#3a86ff"), (300, "#ff006e"), (200, "#ffbe0b")])
    found = reference_palette(ref, 3)
    assert [round(s, 3) for _, s in found] == [0.5, 0.3, 0.2]
    regions = stripes([5, 30, 12])  # area order: 2, 3, 1
    plan = plan_colors(None, regions, method="palette", reference=ref)
    assert {c.region_id: c.hex for c in plan} == {2: "#3a86ff", 3: "#ff006e", 1: "#ffbe0b"}
    assert plan.params["k"] == 3


def test_reference_kmeans_recovers_noisy_clusters():
    rng = np.random.default_rng(0)
    centers = np.array([[200, 40, 40], [40, 160, 60], [30, 60, 200]], float)
    n = [3000, 2000, 1000]
    px = np.concatenate([c + rng.normal(0, 4, (k, 3)) for c, k in zip(centers, n, strict=True)])
    img = np.clip(np.rint(px), 0, 255).astype(np.uint8).reshape(60, 100, 3)
    found = reference_palette(img, 3, seed=1)
    got = np.array([np.array(plan_rgb(c)) * 255 for c, _ in found])
    np.testing.assert_allclose(got, centers, atol=4)
    np.testing.assert_allclose([s for _, s in found], [0.5, 1 / 3, 1 / 6], atol=1e-3)
    again = reference_palette(img, 3, seed=1)
    assert found == again


def plan_rgb(hsl):
    from texsketch.color import hsl_to_rgb

    return hsl_to_rgb(*hsl)


def test_palette_needs_one_source():
    with pytest.raises(InputError, match="exactly one of palette= and reference="):
        plan_colors(None, face(), method="palette")


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"k": 0}, r"^k: must be in \[1, 256\], got 0$"),
        ({"k": 257}, r"^k: must be in \[1, 256\], got 257$"),
        ({"k": math.nan}, r"^k: expected a finite number, got nan$"),
        ({"k": 2.5}, r"^k: expected an integer, got 2.5$"),
        ({"k": "3"}, r"^k: expected an integer, got '3'$"),
        ({"order": "bogus"}, r"^order: unknown 'bogus'; valid: area, lightness$"),
        ({"contrast": -1}, r"^contrast: must be in \[0, 100\], got -1$"),
        ({"contrast": math.inf}, r"^contrast: expected a finite number, got inf$"),
        ({"gap": 0}, r"^gap: must be in \[1, 64\], got 0$"),
        ({"seed": -1}, r"^seed: expected a non-negative integer, got -1$"),
    ],
)
@pytest.mark.parametrize("source", ["palette", "reference"])
def test_palette_settings_are_refused_by_name_in_one_line(kwargs, match, source):
    given = {"palette": ["#123456"]} if source == "palette" else {
        "reference": np.full((4, 4, 3), 200, np.uint8)}
    with pytest.raises(InputError, match=match) as e:
        plan_colors(None, face(), method="palette", **given, **kwargs)
    assert "\n" not in str(e.value)


def test_palette_settings_are_the_planners_defaults_and_registered():
    sig = inspect.signature(plan_palette).parameters
    for name in PaletteSettings.names():
        assert sig[name].default == getattr(PaletteSettings(), name), name
    assert SETTINGS["plan_colors (palette)"] is PaletteSettings
    s = PaletteSettings(k=4.0)
    assert s.k == 4 and type(s.k) is int


def test_reference_k_limits_the_colors(tmp_path):
    ref = _flat_image(tmp_path, [(500, "#3a86ff"), (300, "#ff006e"), (200, "#ffbe0b")])
    regions = stripes([5, 30, 12])  # area order: 2, 3, 1
    plan = plan_colors(None, regions, method="palette", reference=ref, k=2)
    assert plan.params["k"] == 2 and len(plan.params["palette"]) == 2
    assert plan[2].hex == "#3a86ff"  # the most frequent color on the largest region
    assert {c.hex for c in plan} <= {"#3a86ff", "#ff006e", "#ffbe0b"}


def test_user_refuses_bad_fill_options_before_reading_anything(tmp_path):
    missing = tmp_path / "nowhere.png"  # never read: the option is refused first
    with pytest.raises(InputError, match=r"^gap: must be in \[1, 64\], got 0$"):
        plan_colors(None, face(), method="user", scribble=missing, gap=0)
    with pytest.raises(InputError, match=r"^bogus: not an option of the 'heuristic' planner"):
        plan_user(face(), colors={1: "#ffffff"}, bogus=1)


# user colors -------------------------------------------------------------------------------
def test_user_colors_kept_and_rest_filled_with_contrast(tmp_path):
    regions = face()
    f = tmp_path / "c.json"
    f.write_text(json.dumps({"1": "#f2c9a0", "4": "hsl(10, 60%, 50%)"}))
    plan = plan_colors(None, regions, method="user", colors=f, seed=2)
    assert plan[1].hex == "#f2c9a0" and plan[1].source == "user"
    assert plan[4].hsl == (10.0, 0.6, 0.5)
    for rid in (2, 3, 5):
        assert plan[rid].source == "heuristic"
        assert ciede(plan[rid], plan[1]) >= DELTA_E_MIN - 0.05
    assert [c.region_id for c in plan] == [1, 5, 2, 3, 4]  # largest first


def test_user_colors_from_saved_plan_round_trip(tmp_path):
    regions = face()
    plan = plan_colors(None, regions, seed=5)
    f = tmp_path / "plan.json"
    f.write_text(plan.to_json())
    again = plan_colors(None, regions, method="user", colors=f)
    for c in plan:
        assert again[c.region_id].hsl == c.hsl
        assert again[c.region_id].rationale == c.rationale
    assert ColorPlan.from_dict(json.loads(f.read_text())).colors == plan.colors


def test_user_colors_bad_ids():
    with pytest.raises(InputError, match="colors: 9 is not a region id"):
        plan_colors(None, face(), method="user", colors={9: "#ffffff"})
    with pytest.raises(InputError, match="region id 'x' is not an integer"):
        plan_colors(None, face(), method="user", colors={"x": "#ffffff"})


# scribbles ---------------------------------------------------------------------------------
def test_scribble_colors_and_graph_inheritance(tmp_path):
    regions = stripes([10, 10, 10, 10, 10], height=12)  # chain 1-2-3-4-5
    img = np.full((12, regions.shape[1], 3), 255, np.uint8)
    img[:, 10] = 40  # a gray line: not a scribble
    img[3:6, 2:6] = rgb8("#d62828")  # region 1
    img[3:5, 45:48] = rgb8("#003049")  # region 5 (majority)
    img[7, 45] = rgb8("#fcbf49")  # region 5 (minority)
    p = tmp_path / "s.png"
    Image.fromarray(img).save(p)
    plan = plan_colors(None, regions, method="user", scribble=p)
    assert plan[1].hex == "#d62828" and plan[5].hex == "#003049"
    assert plan[2].hex == "#d62828"  # 1 hop from 1
    assert plan[4].hex == "#003049"  # 1 hop from 5
    # 3 is 2 hops from both: the nearer centroid wins; equal here, so the smaller id
    assert plan[3].hex == "#d62828"
    assert "region 1 (2 hops" in plan[3].rationale
    assert all(c.source == "user" for c in plan)


def test_scribble_rgba_any_color_and_unreachable_regions(tmp_path):
    lab = np.zeros((10, 30), np.int32)
    lab[:, :8] = 1
    lab[:, 9:17] = 2
    lab[:, 25:] = 3  # far from the others: its own component
    regions = Regions.from_labels(lab)
    img = np.zeros((10, 30, 4), np.uint8)
    img[2:4, 2:4] = (0, 0, 0, 255)  # black is fine when alpha marks scribbles
    plan = plan_colors(None, regions, method="user", scribble=img)
    assert plan[1].hex == "#000000" and plan[2].hex == "#000000"
    assert plan[3].source == "heuristic"
    assert plan.params["scribble_pixels"] == "opaque pixels"


def test_scribble_size_must_match():
    with pytest.raises(InputError, match="scribble: image size 4x4 does not match"):
        plan_colors(None, face(), method="user", scribble=np.zeros((4, 4, 3), np.uint8))


# CLI spec ----------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("spec", "want"),
    [
        ("heuristic", {"method": "heuristic"}),
        ("VLM", {"method": "vlm"}),
        ("palette:pal.txt", {"method": "palette", "palette": "pal.txt"}),
        ("palette:#ff0000,#00ff00", {"method": "palette", "palette": "#ff0000,#00ff00"}),
        ("reference:a/b.jpg", {"method": "palette", "reference": "a/b.jpg"}),
        ("user:c.json", {"method": "user", "colors": "c.json"}),
        ("scribble:s.png", {"method": "user", "scribble": "s.png"}),
    ],
)
def test_parse_colors_option(spec, want):
    assert parse_colors_option(spec) == want


@pytest.mark.parametrize(
    ("spec", "match"),
    [
        ("", "expected semantic, heuristic, vlm, palette:FILE"),
        ("rainbow", "unknown planner 'rainbow'"),
        ("heuristic:x", "'heuristic' takes no argument"),
        ("palette:", "'palette' needs an argument, e.g. 'palette:FILE'"),
        ("scribble", "'scribble' needs an argument"),
    ],
)
def test_parse_colors_option_rejects(spec, match):
    with pytest.raises(InputError, match=match):
        parse_colors_option(spec)
