import json
import socket
from functools import partial

import numpy as np
import pytest
from color_shapes import ciede, face, grid, voronoi

from texsketch.color import hex_to_rgb, rgb_to_hsl
from texsketch.color import plan_colors as _plan_colors
from texsketch.color._contrast import delta_e
from texsketch.color._heuristic import (
    DELTA_E_MIN,
    LIGHTNESS_RANGE,
    SATURATION_RANGE,
    SCHEMES,
    curated_palettes,
    make_palette,
    shape_iou,
)
from texsketch.errors import InputError
from texsketch.segmentation import Regions

#: This file tests the harmony planner (no longer the default: ``semantic`` is).
plan_colors = partial(_plan_colors, method="heuristic")


def largest_first(labels):
    """Region ids by decreasing pixel count, ties by the smaller id (counted here)."""
    counts = np.bincount(np.asarray(labels).ravel())
    ids = [i for i in range(1, len(counts)) if counts[i]]
    return sorted(ids, key=lambda i: (-counts[i], i))


def test_delta_e_matches_sharma_table():
    # Sharma, Wu & Dalal (2005), CIEDE2000 test data pairs 1, 7 and 17
    a = np.array([[50.0, 2.6772, -79.7751], [50.0, 0.0, 0.0], [50.0, 2.5, 0.0]])
    b = np.array([[50.0, 0.0, -82.7485], [50.0, -1.0, 2.0], [73.0, 25.0, -18.0]])
    np.testing.assert_allclose(delta_e(a, b), [2.0425, 2.3669, 27.1492], atol=1e-4)


def _check_contrast(regions, plan, bound):
    graph = regions.adjacency()
    worst = np.inf
    for i, ns in graph.items():
        for j in ns:
            worst = min(worst, ciede(plan[i], plan[j]))
    assert worst >= bound - 0.05, worst  # 0.05: 8-bit-free float round trip tolerance
    return worst


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("n", [6, 25, 60])
def test_adjacent_regions_meet_contrast_bound_on_voronoi_graphs(n, seed):
    regions = voronoi(n, seed=seed)
    plan = plan_colors(None, regions, seed=seed)
    assert {c.region_id for c in plan} == set(regions.ids)
    _check_contrast(regions, plan, DELTA_E_MIN)
    assert plan.params["contrast_violations"] == []


@pytest.mark.parametrize("contrast", [10.0, 30.0])
def test_contrast_bound_is_a_parameter(contrast):
    regions = voronoi(30, seed=11)
    plan = plan_colors(None, regions, seed=2, contrast=contrast)
    _check_contrast(regions, plan, contrast)


def test_grid_of_equal_cells_contrasts_with_8_neighbours():
    regions = grid(6, 6)
    plan = plan_colors(None, regions, seed=4)
    _check_contrast(regions, plan, DELTA_E_MIN)


@pytest.mark.parametrize("seed", range(10))
def test_illustration_ranges_and_never_paper_white(seed):
    plan = plan_colors(None, voronoi(30, seed=seed), seed=seed)
    lo_s, hi_s = SATURATION_RANGE
    lo_l, hi_l = LIGHTNESS_RANGE
    for c in plan:
        assert lo_s - 1e-9 <= c.s <= max(hi_s, 0.9) + 1e-9
        assert lo_l - 1e-9 <= c.l <= hi_l + 1e-9
        assert c.hex != "#ffffff"
        assert c.source == "heuristic" and c.rationale and c.palette_concept


def test_same_seed_same_plan_different_seeds_differ():
    regions = voronoi(20, seed=3)
    a = plan_colors(None, regions, seed=7).to_dict()
    b = plan_colors(None, regions, seed=7).to_dict()
    assert json.dumps(a) == json.dumps(b)
    hexes = {tuple(c["hex"] for c in plan_colors(None, regions, seed=s).to_dict()["colors"])
             for s in range(5)}
    assert len(hexes) == 5


def test_palette_is_harmonious_per_scheme():
    rng = np.random.default_rng(0)
    for name, offsets in SCHEMES.items():
        scheme, base, cols = make_palette(rng, scheme=name, tones=3)
        assert scheme == name and len(cols) == 3 * len(offsets)
        anchors = (base + np.array(offsets)) % 360
        for h, _, _ in cols:
            d = np.abs(anchors - h) % 360
            assert np.minimum(d, 360 - d).min() <= 6.0 + 1e-9


def test_seed_chooses_scheme():
    regions = voronoi(8, seed=0)
    schemes = {plan_colors(None, regions, seed=s).params["scheme"] for s in range(60)}
    assert set(SCHEMES) < schemes
    assert {s for s in schemes if s.startswith("curated:")}
    assert schemes <= set(SCHEMES) | {f"curated:{n}" for n in curated_palettes()}


@pytest.mark.parametrize("name", ["earth", "pastel", "dusk"])
def test_curated_palette_colors_and_contrast(name):
    regions = voronoi(25, seed=3)
    plan = plan_colors(None, regions, seed=1, scheme=f"curated:{name}")
    _check_contrast(regions, plan, DELTA_E_MIN)
    first = plan.colors[0]  # the largest region takes the palette's first color
    h, s, l = (float(v) for v in rgb_to_hsl(hex_to_rgb(curated_palettes()[name][0])))
    assert first.h == pytest.approx(h, abs=0.01)
    assert first.s == pytest.approx(np.clip(s, *SATURATION_RANGE), abs=0.01)
    assert first.l == pytest.approx(np.clip(l, *LIGHTNESS_RANGE), abs=0.01)
    assert first.palette_concept == f"curated palette {name!r}"


def test_category_never_draws_a_curated_palette():
    regions = voronoi(8, seed=0)
    for seed in range(30):
        plan = plan_colors(None, regions, seed=seed, category="banana")
        assert not plan.params["scheme"].startswith("curated")


def test_similar_regions_share_a_color():
    regions = face()
    plan = plan_colors(None, regions, seed=0)
    assert plan[2].hsl == plan[3].hsl  # the eyes
    assert "shared by similar regions [2, 3]" in plan[2].rationale
    assert plan[1].hsl != plan[4].hsl
    off = plan_colors(None, regions, seed=0, share_similar=False)
    assert off[2].hsl != off[3].hsl


def test_mirror_shapes_share_and_adjacent_twins_do_not():
    lab = np.zeros((40, 80), np.int32)
    tri = np.tril(np.ones((12, 12), bool))
    lab[5:17, 5:17][tri] = 1
    lab[5:17, 60:72][tri[:, ::-1]] = 2  # mirror image of 1
    lab[25:35, 20:30] = 3
    lab[25:35, 31:41] = 4  # twin of 3, one pixel away: adjacent
    lab[38:40, :] = 5
    regions = Regions.from_labels(lab)
    assert shape_iou(regions, 1, 2) == 1.0
    plan = plan_colors(None, regions, seed=1)
    assert plan[1].hsl == plan[2].hsl
    assert plan[3].hsl != plan[4].hsl
    assert ciede(plan[3], plan[4]) >= DELTA_E_MIN - 0.05


def test_order_is_largest_first():
    regions = voronoi(15, seed=5)
    plan = plan_colors(None, regions, seed=0)
    areas = [regions[c.region_id].area for c in plan]
    assert areas == sorted(areas, reverse=True)
    assert [c.region_id for c in plan] == largest_first(regions.labels)


@pytest.mark.parametrize(
    ("category", "lo", "hi"), [("banana", 50, 70), ("Bananas", 50, 70), ("grass", 85, 115),
                               ("sky", 180, 225), ("tomato", 0, 20), ("cherry", 340, 355)]
)
def test_category_lexicon_colors_the_dominant_region(category, lo, hi):
    regions = face()
    for seed in range(3):
        plan = plan_colors(None, regions, seed=seed, category=category)
        dom = plan.colors[0]
        assert dom.region_id == 1  # the face is the largest region
        assert lo <= dom.h <= hi, (category, dom.h)
        assert "lexicon" in dom.rationale and dom.palette_concept.startswith("lexicon: ")
        _check_contrast(regions, plan, DELTA_E_MIN)


def test_unknown_category_is_recorded_not_fatal():
    plan = plan_colors(None, face(), seed=0, category="zebra")
    assert plan.params["category_color"] is None
    assert "not in the color lexicon" in plan.colors[0].rationale


def test_lexicon_is_matplotlib_xkcd_and_css4():
    mpl = pytest.importorskip("matplotlib._color_data")
    from texsketch.color._lexicon import lexicon, lookup_category

    lex = lexicon()
    for name, code in mpl.XKCD_COLORS.items():
        assert lex[name.removeprefix("xkcd:")] == code.lower()
    for name in mpl.CSS4_COLORS:
        assert name in lex
    assert lookup_category("leaves")[0][0] == "leaf"
    assert lookup_category("hot_dog") == []


def test_offline_planners_make_no_network_call(monkeypatch):
    def refuse(*a, **k):
        raise AssertionError("network access attempted")

    monkeypatch.setattr(socket.socket, "connect", refuse)
    monkeypatch.setattr(socket, "create_connection", refuse)
    monkeypatch.setattr(socket, "getaddrinfo", refuse)
    regions = face()
    plan_colors(None, regions, seed=0, category="banana")
    plan_colors(None, regions, method="palette", palette=["#e63946", "#457b9d"])
    plan_colors(None, regions, method="user", colors={1: "#ffcc99"})


def test_caller_arrays_untouched():
    regions = voronoi(10, seed=1)
    before = regions.labels.copy()
    sketch = np.ones(regions.shape, np.float32)
    plan_colors(sketch, regions, seed=0)
    np.testing.assert_array_equal(regions.labels, before)
    assert (sketch == 1).all()


def test_empty_partition_gives_empty_plan():
    plan = plan_colors(None, Regions.from_labels(np.zeros((5, 5), np.int32)))
    assert len(plan) == 0


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"method": "crayon"},
         r"method: unknown color planner 'crayon'; valid: semantic, heuristic, vlm"),
        ({"palete": ["#fff"]}, r"palete: not an option of the 'heuristic' planner"),
        ({"seed": -1}, r"seed: expected a non-negative integer, got -1"),
        ({"seed": "x"}, r"seed: expected a non-negative integer, got 'x'"),
        ({"seed": 3.7}, r"seed: expected a non-negative integer, got 3.7"),
        ({"seed": True}, r"seed: expected a non-negative integer, got True"),
        ({"seed": "3"}, r"seed: expected a non-negative integer, got '3'"),
        ({"scheme": "rainbow"}, r"scheme: unknown harmony 'rainbow'"),
        ({"scheme": "curated:mauve"}, r"scheme: unknown curated palette 'curated:mauve'"),
        ({"lightness": (0.9, 0.2)}, r"lightness: expected 0.0 <= min <= max <= 1.0"),
        ({"contrast": -3}, r"contrast: must be in \[0, 100\], got -3"),
        ({"contrast": float("nan")}, r"contrast: expected a finite number, got nan"),
        ({"tones": 0}, r"tones: must be in \[1, 16\], got 0"),
        ({"gap": 2.5}, r"gap: expected an integer, got 2.5"),
        ({"saturation": (0.2, float("inf"))}, r"saturation: expected a finite number, got inf"),
    ],
)
def test_bad_input(kwargs, match):
    with pytest.raises(InputError, match=match):
        plan_colors(None, face(), **kwargs)


def test_none_options_of_other_planners_are_ignored():
    regions = face()
    plan = plan_colors(None, regions, method="palette", palette=["#123456"], category=None,
                       base_url=None)
    assert plan[1].hex == "#123456"
    with pytest.raises(InputError, match="category: not an option of the 'palette' planner"):
        plan_colors(None, regions, method="palette", palette=["#123456"], category="sky")
    with pytest.raises(InputError, match="colour: not an option"):
        plan_colors(None, regions, colour=None)


def test_bad_sketch_and_regions():
    regions = face()
    with pytest.raises(InputError, match="sketch: shape"):
        plan_colors(np.ones((3, 3), np.float32), regions)
    with pytest.raises(InputError, match="regions: expected a texsketch Regions"):
        plan_colors(None, np.zeros((3, 3), np.int32))
    with pytest.raises(InputError, match="needs the sketch image"):
        plan_colors(None, regions, method="vlm")


def _random_partition(data):
    """Rectangles painted over each other on a canvas: arbitrary planar region graphs."""
    from hypothesis import strategies as st

    h = data.draw(st.integers(24, 64))
    w = data.draw(st.integers(24, 64))
    lab = np.zeros((h, w), np.int32)
    n = data.draw(st.integers(1, 14))
    for k in range(1, n + 1):
        y0 = data.draw(st.integers(0, h - 4))
        x0 = data.draw(st.integers(0, w - 4))
        y1 = data.draw(st.integers(y0 + 3, h))
        x1 = data.draw(st.integers(x0 + 3, w))
        lab[y0:y1, x0:x1] = k
    return Regions.from_labels(lab)


@pytest.mark.slow
def test_contrast_bound_property():
    from hypothesis import given, settings
    from hypothesis import strategies as st

    @settings(max_examples=25, deadline=None, derandomize=True, database=None)
    @given(data=st.data(), seed=st.integers(0, 2**32 - 1))
    def check(data, seed):
        regions = _random_partition(data)
        plan = plan_colors(None, regions, seed=seed)
        assert [c.region_id for c in plan] == largest_first(regions.labels)
        _check_contrast(regions, plan, DELTA_E_MIN)
        assert plan.params["contrast_violations"] == []

    check()
