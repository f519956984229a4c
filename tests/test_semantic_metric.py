"""semantic_plausibility and the colour families (#21 item 6), on hand-made cases."""

from __future__ import annotations

import numpy as np
import pytest
from skimage.color import deltaE_ciede2000, rgb2lab

from texsketch import load_sketch, samples
from texsketch.color import ColorPlan, RegionColor, load_knowledge, plan_colors
from texsketch.errors import InputError
from texsketch.metrics import (
    COLOR_FAMILIES,
    acceptable_families,
    color_family,
    labelled_set,
    semantic_plausibility,
)
from texsketch.metrics._semantic import FAMILY_NAMES
from texsketch.segmentation import Regions, segment

#: Named colours (CSS/X11 and the knowledge base's own) and the family a person calls them.
NAMED = {
    "#ff0000": "red", "#8b0000": "red", "#dc143c": "red", "#ffc0cb": "pink",
    "#ff69b4": "pink", "#ffa500": "orange", "#ff8c00": "orange", "#ffff00": "yellow",
    "#ffd700": "yellow", "#008000": "green", "#808000": "green", "#00ff7f": "green",
    "#0000ff": "blue", "#000080": "blue", "#87ceeb": "blue", "#008080": "blue",
    "#800080": "purple", "#ee82ee": "purple", "#4b0082": "purple", "#654321": "brown",
    "#8b4513": "brown", "#d2b48c": "brown", "#f5f5dc": "cream", "#fffdd0": "cream",
    "#000000": "black", "#2f2f2f": "black", "#808080": "grey", "#c0c0c0": "grey",
    "#ffffff": "white", "#f8f8ff": "white",
}


@pytest.mark.parametrize("code, family", NAMED.items())
def test_families_of_named_colours(code, family):
    assert color_family(code) == family


def test_every_hue_and_lightness_has_a_family():
    names = {f[0] for f in COLOR_FAMILIES}
    rng = np.random.default_rng(0)
    for rgb in rng.random((2000, 3)):
        assert color_family(rgb) in names
    with pytest.raises(InputError, match="color"):
        color_family([1.0, 2.0])


def _two(body_hsl):
    lab = np.zeros((20, 20), np.int32)
    lab[:, :15], lab[:, 15:] = 1, 2
    plan = ColorPlan((RegionColor(1, *body_hsl), RegionColor(2, 0.0, 0.0, 0.12)))
    return lab, plan


def test_purple_cat_low_orange_cat_high():
    fur = {1: {"orange", "grey", "black", "white", "brown", "cream"}, 2: {"black"}}
    lab, orange = _two((28.0, 0.7, 0.55))
    _, purple = _two((280.0, 0.55, 0.5))
    _, green = _two((120.0, 0.6, 0.45))
    assert semantic_plausibility(orange, lab, fur) == 1.0
    assert semantic_plausibility(purple, lab, fur) == pytest.approx(0.25)  # the pupil only
    assert semantic_plausibility(green, lab, fur) == pytest.approx(0.25)
    score, rows = semantic_plausibility(purple, lab, fur, details=True)
    assert rows[0]["family"] == "purple" and not rows[0]["ok"] and rows[1]["ok"]
    # an image gives the same answer as its plan (median of each region's interior)
    img = (purple.flat_image(lab) * 255).round().astype(np.uint8)
    assert semantic_plausibility(img, lab, fur) == score


def test_the_knowledge_base_labels_real_sketches():
    regions = segment(load_sketch(samples.load("cat_face")))
    fams = acceptable_families(regions, "cat")
    assert fams[5] == {"orange", "grey", "black", "white", "brown", "cream"}
    purple = ColorPlan(tuple(RegionColor(r.id, 280.0, 0.5, 0.5) for r in regions))
    assert semantic_plausibility(purple, regions, category="cat") < 0.1
    good = plan_colors(None, regions, category="cat", seed=0)
    assert semantic_plausibility(good, regions, category="cat") == 1.0
    with pytest.raises(InputError, match="not in the knowledge base"):
        semantic_plausibility(good, regions, category="zorblax")
    with pytest.raises(InputError, match="labels or a category"):
        semantic_plausibility(good, regions)
    with pytest.raises(InputError, match="unknown colour family 'mauve'"):
        semantic_plausibility(good, regions, {5: {"mauve"}})
    with pytest.raises(InputError, match="needs a texsketch Regions"):
        semantic_plausibility(good, regions.labels, category="cat")


def test_kb_colours_fall_in_the_families_their_names_say():
    kb = load_knowledge()
    for name, fam in [("orange tabby", "orange"), ("leaf green", "green"), ("navy", "blue"),
                      ("bark brown", "brown"), ("lemon yellow", "yellow"), ("black", "black"),
                      ("light pink", "pink"), ("lavender", "purple"), ("cream", "cream")]:
        assert color_family(kb.hex(name)) == fam, name
    assert Regions  # imported for the type the metric needs


# --- the hand-labelled set (#21 item 6) -------------------------------------------------------
def test_the_labelled_set_is_large_varied_and_valid():
    items = labelled_set()
    drawn = [s for s in items if not s.source.startswith("sample:")]
    assert len(drawn) >= 30 and len(items) == len(drawn) + len(samples.names())
    assert {s.name for s in items if s.source.startswith("sample:")} == set(samples.names())
    assert len({s.category for s in items}) >= 15
    for s in items:
        assert s.regions and all(r.families <= set(FAMILY_NAMES) for r in s.regions), s.name
    img = drawn[0].image()
    assert img.shape == (512, 512) and img.dtype == np.float32 and img.min() < 0.1


def test_labels_are_keyed_by_points_and_survive_a_renumbering():
    cat = next(s for s in labelled_set() if s.name == "cat_face")
    regions = segment(cat.image())
    labels = cat.labels(regions)
    assert len(labels) == len(regions) == len(cat.regions)
    # the same partition numbered differently: the labels follow the regions
    perm = np.zeros(regions.labels.max() + 1, np.int32)
    perm[1:] = np.arange(regions.labels.max(), 0, -1)
    moved = cat.labels(perm[regions.labels])
    assert {int(perm[k]): v for k, v in labels.items()} == moved
    # the largest region (the head) is fur; a pupil is black only
    head = max(regions, key=lambda r: r.area).id
    assert labels[head] == {"orange", "grey", "black", "white", "brown", "cream"}
    assert {"black"} in labels.values()
    with pytest.raises(InputError, match="2-D label map"):
        cat.labels(np.zeros(5, np.int32))


def test_a_labels_file_of_ones_own_and_its_errors(tmp_path):
    good = tmp_path / "labels.toml"
    good.write_text('[[sketch]]\nname = "sq"\ncategory = "box"\nabout = "a square"\n'
                    'image = "sq.png"\nregions = [{ at = [5, 5], role = "side", '
                    'families = ["brown"] }]\n', encoding="utf-8")
    (item,) = labelled_set(good)
    assert item.source == str(tmp_path / "sq.png") and item.regions[0].at == (5, 5)
    lab = np.zeros((10, 10), np.int32)
    lab[2:8, 2:8] = 3
    assert item.labels(lab) == {3: {"brown"}}
    bad = tmp_path / "bad.toml"
    bad.write_text(good.read_text().replace('"brown"', '"mauve"'), encoding="utf-8")
    with pytest.raises(InputError, match="unknown colour family 'mauve'"):
        labelled_set(bad)
    bad.write_text(good.read_text().replace('category = "box"\n', ""), encoding="utf-8")
    with pytest.raises(InputError, match="missing or bad field"):
        labelled_set(bad)
    with pytest.raises(InputError, match="cannot read"):
        labelled_set(tmp_path / "none.toml")


def _delta_e_violations(plan, regions, bound):
    lab = {c.region_id: rgb2lab(np.asarray(c.rgb, float).reshape(1, 1, 3))[0, 0] for c in plan}
    graph = regions.adjacency(gap=plan.params["gap"])
    hexes = {c.region_id: c.hex for c in plan}
    return [(a, b) for a in graph for b in graph[a] if a < b and hexes[a] != hexes[b]
            and float(deltaE_ciede2000(lab[a], lab[b])) < bound - 1e-6]


@pytest.mark.slow
def test_semantic_planner_on_the_labelled_set():
    """The targets of #21 item 7 on the independent labels: semantic ≥ 0.85 area-weighted
    over 5 seeds (the harmony planner far below), ≥ 6 of 12 hue bins over the bundled
    samples, no adjacent pair of different colours closer than ΔE00 20 (pieces of one
    part share one colour on purpose); every region has one label."""
    scores = {"semantic": [], "heuristic": []}
    hues, violations = set(), []
    for item in labelled_set():
        regions = segment(item.image())
        labels = item.labels(regions)
        assert len(labels) == len(regions) == len(item.regions), item.name
        for seed in range(5):
            for method in scores if seed == 0 else ["semantic"]:
                kw = {"category": item.category} if method == "semantic" else {}
                plan = plan_colors(None, regions, method=method, seed=seed, **kw)
                scores[method].append(semantic_plausibility(plan, regions, labels))
                if method == "semantic":
                    violations += _delta_e_violations(plan, regions, 20.0)
                    if item.source.startswith("sample:"):
                        hues |= {int(c.h // 30) for c in plan if c.s > 0.15}
    semantic, heuristic = np.mean(scores["semantic"]), np.mean(scores["heuristic"])
    assert semantic >= 0.85, (semantic, heuristic)
    assert heuristic < semantic - 0.3
    assert len(hues) >= 6
    assert violations == []
