"""The semantic planner (#21): roles from geometry, plausible colours, kept guarantees."""

from __future__ import annotations

import json

import numpy as np
import pytest
from color_shapes import voronoi

from texsketch import colorize, load_sketch, samples
from texsketch.color import (
    DEFAULT_METHOD,
    ColorSettings,
    plan_colors,
    plan_semantic,
    resolve_category,
)
from texsketch.color._contrast import delta_e, hsl_to_lab
from texsketch.color._semantic import PAPER_LAB
from texsketch.errors import InputError
from texsketch.metrics import color_family, semantic_plausibility
from texsketch.segmentation import Regions, segment

SEEDS = range(5)


@pytest.fixture(scope="module")
def sample_regions():
    return {n: segment(load_sketch(samples.load(n))) for n in samples.names()}


def _family(c):
    return color_family(np.asarray(c.rgb))


def _parts(plan):
    return {c.region_id: c.identified_object for c in plan}


def test_semantic_is_the_one_default():
    assert DEFAULT_METHOD == ColorSettings.method == "semantic"
    lab = np.zeros((8, 8), np.int32)
    lab[:, :4], lab[:, 4:] = 1, 2
    assert plan_colors(None, Regions.from_labels(lab)).method == "semantic"


@pytest.mark.parametrize("seed", SEEDS)
def test_guarantees_hold_on_every_sample(sample_regions, seed):
    """Adjacent regions of different parts ΔE00 ≥ 20, none near paper white, L ≤ 0.8."""
    for name, regions in sample_regions.items():
        plan = plan_colors(None, regions, category=name, seed=seed)
        assert plan.params["contrast_violations"] == [], name
        graph = regions.adjacency(gap=3)
        for c in plan:
            lab = hsl_to_lab(np.array(c.hsl))
            assert c.l <= 0.8 + 1e-9 and float(delta_e(lab, PAPER_LAB)) >= 20 - 1e-6, name
            for n in graph[c.region_id]:
                other = plan[n]
                if other.identified_object == c.identified_object and other.hex == c.hex:
                    continue  # pieces of one part share a colour on purpose
                d = float(delta_e(lab, hsl_to_lab(np.array(other.hsl))))
                assert d >= 20 - 1e-6, (name, c.region_id, n, d)


def test_same_seed_same_plan_and_seeds_vary(sample_regions):
    regions = sample_regions["cat_face"]
    a = plan_colors(None, regions, category="cat", seed=3).to_dict()
    assert a == plan_colors(None, regions, category="cat", seed=3).to_dict()
    bodies = {plan_colors(None, regions, category="cat", seed=s)[5].hex for s in range(12)}
    assert len(bodies) >= 4  # diverse, never implausible (next test)


def test_cat_face_parts_and_colours(sample_regions):
    regions = sample_regions["cat_face"]
    for seed in range(12):
        plan = plan_colors(None, regions, category="cat_face", seed=seed)
        parts = _parts(plan)
        assert parts[5] == "cat body" and parts[1] == parts[2] == "cat ear"
        assert parts[3] == parts[4] == "cat inner ear"
        assert parts[6] == parts[7] == "cat eye" and parts[8] == parts[9] == "cat pupil"
        assert parts[10] == "cat nose" and parts[11] == "cat muzzle"
        assert _family(plan[5]) in {"orange", "grey", "black", "white", "brown", "cream"}
        assert plan[6].hex == plan[7].hex and plan[8].hex == plan[9].hex
        assert _family(plan[8]) in {"black", "grey"}
        assert _family(plan[3]) in {"pink", "red"}
        assert "role pair+top" in plan[1].rationale and "weight" in plan[1].rationale


def test_tree_house_person_flower(sample_regions):
    for seed in SEEDS:
        tree = plan_colors(None, sample_regions["tree"], category="tree", seed=seed)
        assert tree[10].identified_object == "tree trunk" and _family(tree[10]) == "brown"
        crown = [c for c in tree if c.identified_object == "tree crown"]
        assert len(crown) == 4 and {_family(c) for c in crown} == {"green"}
        house = plan_colors(None, sample_regions["house"], category="house", seed=seed)
        assert house[1].identified_object == "house sun"
        assert _family(house[1]) in {"yellow", "orange"}
        panes = [house[i] for i in range(6, 14)]
        assert {c.identified_object for c in panes} == {"house window"}
        assert len({c.hex for c in panes}) == 1  # the pieces of one part share
        person = plan_colors(None, sample_regions["person_bust"], category="person",
                             seed=seed)
        assert person[2].identified_object == "person head"
        assert person[1].identified_object == "person hair"
        assert _family(person[2]) in {"cream", "brown", "orange"}  # skin tones
        flower = plan_colors(None, sample_regions["flower"], category="flower", seed=seed)
        petals = [c for c in flower if c.identified_object == "flower petal"]
        assert len(petals) == 7 and len({c.hex for c in petals}) == 1
        assert flower[14].identified_object == "flower pot"


def test_plausibility_on_the_samples_beats_the_harmony_planner(sample_regions):
    sem, heu = [], []
    for name, regions in sample_regions.items():
        for seed in SEEDS:
            p = plan_colors(None, regions, category=name, seed=seed)
            h = plan_colors(None, regions, method="heuristic", seed=seed)
            sem.append(semantic_plausibility(p, regions, category=name))
            heu.append(semantic_plausibility(h, regions, category=name))
    assert np.mean(sem) >= 0.95 and np.mean(heu) < 0.6, (np.mean(sem), np.mean(heu))


def test_hue_variety_across_the_bundled_samples(sample_regions):
    """The batch is not monochrome: ≥ 6 of 12 hue bins over the samples' colours."""
    hues = [c.h for name, r in sample_regions.items() for c in plan_colors(
        None, r, category=name, seed=0) if c.s > 0.15]
    assert len(set((np.asarray(hues) // 30).astype(int))) >= 6


def test_unknown_category_falls_back_to_harmony_and_says_so():
    regions = voronoi(10, seed=1)
    plan = plan_colors(None, regions, category="zorblax", seed=0)
    assert plan.method == "semantic" and plan.params["category_known"] is None
    assert plan.params["fallback"] == "category not in the knowledge base"
    assert all(c.source == "heuristic" for c in plan)
    assert all("harmony fallback" in c.rationale for c in plan)
    none = plan_colors(None, regions, seed=0)
    assert none.params["fallback"] == "no category given"


def test_unknown_category_still_paints_a_sun_yellow():
    lab = np.zeros((100, 100), np.int32)
    lab[60:95, 10:90] = 1  # a body low down
    yy, xx = np.mgrid[:100, :100]
    lab[(yy - 15) ** 2 + (xx - 80) ** 2 < 64] = 2  # an isolated disc high up
    plan = plan_colors(None, Regions.from_labels(lab), category="zorblax", seed=0)
    assert plan[2].identified_object == "sun" and plan[2].source == "semantic"
    assert _family(plan[2]) in {"yellow", "orange"} and plan[1].source == "heuristic"


def test_pieces_of_a_wheel_share_one_colour():
    """Spokes cut a wheel into similar adjacent pieces: one colour, not a rainbow."""
    h = w = 121
    yy, xx = np.mgrid[:h, :w]
    r = np.hypot(yy - 60, xx - 60)
    ang = (np.degrees(np.arctan2(yy - 60, xx - 60)) % 360) // 45
    lab = np.zeros((h, w), np.int32)
    ring = (r > 12) & (r < 50)
    lab[ring] = 1 + ang[ring].astype(np.int32)
    lab[r <= 10] = 9  # hub
    spoke = np.abs(np.degrees(np.arctan2(yy - 60, xx - 60)) % 45) < 2.5
    edges = spoke | (np.abs(r - 11) < 1.2)
    lab[edges] = 0
    regions = Regions.from_labels(lab)
    plan = plan_colors(None, regions, category="wheel", seed=0)
    spokes = {plan[i].hex for i in range(1, 9)}
    assert len(spokes) == 1
    heuristic = plan_colors(None, regions, method="heuristic", seed=0)
    assert len({heuristic[i].hex for i in range(1, 9)}) > 1  # the old rainbow wheel


def test_user_knowledge_file_changes_the_colours(tmp_path, sample_regions):
    p = tmp_path / "cats.json"
    p.write_text(json.dumps({"categories": {"cat": {"colors": {"#ff00ff": 1}}}}))
    plan = plan_colors(None, sample_regions["cat_face"], category="cat", knowledge=str(p))
    assert plan[5].palette_concept == "knowledge: #ff00ff"
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"categories": {"cat": {"colors": {"purpl": 1}}}}))
    with pytest.raises(InputError, match="bad.json: categories.cat.colors.purpl"):
        plan_colors(None, sample_regions["cat_face"], category="cat", knowledge=str(bad))
    with pytest.raises(InputError, match="knowledge"):
        plan_semantic(sample_regions["cat_face"], knowledge=3)


def test_category_from_names_and_colorize(tmp_path):
    assert resolve_category({"category": "auto"}, "png/airplane/12")[0]["category"] == "airplane"
    assert resolve_category({"category": "auto"}, "out/kitties")[0]["category"] == "cat"
    # a folder names a class as a whole, not by one of its words
    assert "category" not in resolve_category({"category": "auto"}, "test_table_runs/s")[0]
    from texsketch.io import save_image
    save_image(tmp_path / "tree.png", samples.load("tree"))
    res = colorize(load_sketch(tmp_path / "tree.png", max_side=128),
                   input_id="sketches/tree", seed=0)
    assert res.plan.params["category_known"] == "tree"
    assert res.plan.params["category_from"] == "file name 'tree'"
