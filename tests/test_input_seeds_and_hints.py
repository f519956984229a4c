"""Per-input seeds (#11 item 1) and category hints from file names (item 5)."""

import json

import numpy as np
import pytest

import texsketch
from texsketch import samples
from texsketch.cli import main
from texsketch.io import save_image
from texsketch.seeds import derive_seed, input_key


@pytest.fixture(scope="module")
def fish_files(tmp_path_factory):
    root = tmp_path_factory.mktemp("in")
    fish = samples.load("fish")
    paths = {}
    for rel in ("a/fish.png", "a/other.png", "fruit/strawberry_simple.png", "lemon/12.png",
                "a/zzq_12.png"):
        p = root / rel
        p.parent.mkdir(exist_ok=True)
        save_image(p, fish)
        paths[rel] = p
    return paths


def test_each_input_gets_its_own_seed_recorded_in_provenance(fish_files):
    a = texsketch.colorize(fish_files["a/fish.png"], seed=5)
    b = texsketch.colorize(fish_files["a/other.png"], seed=5)  # same pixels, other name
    assert a.provenance["input_id"] == "a/fish" and b.provenance["input_id"] == "a/other"
    assert a.provenance["input_seed"] == derive_seed(5, "a/fish")
    assert a.provenance["seed"] == b.provenance["seed"] == 5
    assert [c.hsl for c in a.plan] != [c.hsl for c in b.plan]
    assert a.fields.light_angle != b.fields.light_angle
    again = texsketch.colorize(fish_files["a/fish.png"], seed=5)
    assert np.array_equal(again.image, a.image)
    # a loaded array: a content hash, or the id the caller gives
    arr = samples.load("fish")
    c = texsketch.colorize(arr, seed=5)
    assert c.provenance["input_id"] == input_key(arr)
    d = texsketch.colorize(arr, seed=5, input_id="a/fish")
    assert np.array_equal(d.image, a.image)
    e = texsketch.colorize(arr, seed=5, per_input_seed=False)
    assert e.provenance["input_seed"] == 5


def test_cli_batch_gives_different_palettes_and_same_bytes(fish_files, tmp_path):
    folder = fish_files["a/fish.png"].parent
    out1, out2 = tmp_path / "o1", tmp_path / "o2"
    for out in (out1, out2):
        assert main(["colorize", str(folder), "-o", str(out), "--seed", "3",
                     "--save-intermediates"]) == 0
    for name in ("fish", "other"):
        assert (out1 / f"{name}.png").read_bytes() == (out2 / f"{name}.png").read_bytes()
    rec = {n: json.loads((out1 / f"{n}.json").read_text()) for n in ("fish", "other")}
    assert rec["fish"]["provenance"]["input_seed"] == derive_seed(3, "a/fish")
    assert rec["fish"]["plan"] != rec["other"]["plan"]


def test_category_from_file_name_and_folder(fish_files):
    # the default (semantic) planner: a category of the knowledge base
    r = texsketch.colorize(fish_files["fruit/strawberry_simple.png"])
    assert r.plan.method == "semantic" and r.plan.params["category"] == "strawberry"
    assert r.plan.params["category_from"] == "file name 'strawberry_simple'"
    assert r.plan.colors[0].identified_object.startswith("strawberry ")
    assert "category from the file name" in r.plan.colors[0].rationale
    assert texsketch.colorize(fish_files["lemon/12.png"]).plan.params["category"] == "lemon"
    assert texsketch.colorize(fish_files["a/fish.png"]).plan.params["category"] == "fish"
    # the heuristic planner: a colour word of the lexicon
    r = texsketch.colorize(fish_files["fruit/strawberry_simple.png"], colors="heuristic")
    assert r.plan.params["category"] == "strawberry"
    assert r.plan.params["category_from"] == "file name 'strawberry_simple'"
    top = [c for c in r.plan if "category hint" in c.identified_object]
    assert len(top) == 1 and "hint from the file name" in top[0].rationale
    # an explicit category wins; no match changes nothing
    r = texsketch.colorize(fish_files["fruit/strawberry_simple.png"], category="banana")
    assert r.plan.params["category"] == "banana" and "category_from" not in r.plan.params
    p = fish_files["a/zzq_12.png"]
    plain = texsketch.colorize(p)
    none = texsketch.colorize(p, category=None)
    assert plain.plan.params["category"] is None
    assert [c.hsl for c in plain.plan] == [c.hsl for c in none.plan]
    # arrays carry no name: no hint
    arr = texsketch.colorize(samples.load("fish"), category="auto")
    assert arr.plan.params["category"] is None


def test_colors_command_shows_where_the_hint_came_from(fish_files, capsys):
    assert main(["colors", str(fish_files["fruit/strawberry_simple.png"])]) == 0
    out = capsys.readouterr().out
    assert "strawberry" in out and "category from the file name 'strawberry_simple'" in out


@pytest.mark.parametrize("plural,singular", [("leaves", "leaf"), ("cherries", "cherry"),
                                             ("lemons", "lemon"), ("peaches", "peach")])
def test_a_plural_file_name_and_a_plural_category_find_the_same_colour(plural, singular):
    """One set of plural rules: --category leaves and a file leaves.png agree."""
    from texsketch.color import category_hint
    from texsketch.color._lexicon import lookup_category

    assert lookup_category(plural)[0][0] == singular
    assert category_hint(f"sketches/{plural}") == (singular, f"file name {plural!r}")
    assert category_hint(f"{plural}/01") == (singular, f"folder {plural!r}")
