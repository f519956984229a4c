"""semantic_plausibility and the colour families (#21 item 6), on hand-made cases."""

from __future__ import annotations

import numpy as np
import pytest

from texsketch import load_sketch, samples
from texsketch.color import ColorPlan, RegionColor, load_knowledge, plan_colors
from texsketch.errors import InputError
from texsketch.metrics import (
    COLOR_FAMILIES,
    acceptable_families,
    color_family,
    semantic_plausibility,
)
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
