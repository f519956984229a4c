"""The category knowledge base (#21 item 1): coverage, valid colours, the user file."""

from __future__ import annotations

import json
from importlib import resources

import numpy as np
import pytest

from texsketch import samples
from texsketch.color._contrast import hsl_to_lab
from texsketch.color._convert import hex_to_rgb, rgb_to_hsl
from texsketch.color._knowledge import OBJECT, load_knowledge, normalize_name
from texsketch.color._make_knowledge import build, dumps
from texsketch.errors import InputError


def _classes(name: str) -> list[str]:
    text = resources.files("texsketch").joinpath(f"data/classes/{name}.txt").read_text()
    return [ln.strip() for ln in text.splitlines() if ln.strip() and not ln.startswith("#")]


def test_class_lists_are_the_published_ones():
    qd, tu = _classes("quickdraw"), _classes("tu_berlin")
    assert len(qd) == len(set(qd)) == 345 and len(tu) == len(set(tu)) == 250
    assert qd[:3] == ["aircraft carrier", "airplane", "alarm clock"] and qd[-1] == "zigzag"
    assert "The Mona Lisa" in qd and "bear (animal)" in tu and "sponge bob" in tu


@pytest.mark.parametrize("dataset", ["quickdraw", "tu_berlin"])
def test_every_class_has_an_entry_by_name_or_synonym(dataset):
    kb = load_knowledge()
    missing = []
    for c in _classes(dataset):
        found = kb.find(c)
        # a direct hit: the name or a listed synonym, never a guess from one word
        if found is None or found[1].startswith("word"):
            missing.append(c)
    assert not missing


def test_bundled_samples_and_clip_art_names_resolve():
    kb = load_knowledge()
    expect = {"house": "house", "cat_face": "cat", "flower": "flower", "teapot": "teapot",
              "fish": "fish", "car": "car", "tree": "tree", "person_bust": "person",
              "ice_cream_cone": "ice cream", "pop_can": "pop can", "fries": "fries",
              "olive_branch": "olive branch", "pancakes_berries": "pancakes"}
    for name in samples.names():
        assert kb.find(name) is not None, name
    for name, cat in expect.items():
        assert kb.find(name)[0].name == cat
    assert kb.find("house_freehand")[0].name == "house"  # compound head noun
    assert kb.find("kitties")[0].name == "cat" and kb.find("Teddy-Bear")[0].name == "teddy bear"


def test_every_colour_option_is_a_valid_colour_and_weight():
    kb = load_knowledge()
    for code in kb.colors.values():
        r, g, b = hex_to_rgb(code)
        assert 0 <= min(r, g, b) and max(r, g, b) <= 1
    n_parts = 0
    for cat in kb.categories.values():
        assert cat.colors and all(w > 0 for w in cat.colors.values())
        assert OBJECT not in cat.colors
        for c in cat.colors:
            kb.hex(c)  # KeyError if unknown
        for part in cat.parts.values():
            n_parts += 1
            assert part.roles and part.colors
            for c in part.colors:
                assert c == OBJECT or kb.hex(c)
    assert n_parts > 5 * len(kb.categories)



def test_common_knowledge_spot_checks():
    """A tree's trunk is brown and its crown green; a sun yellow/orange; a face skin."""
    kb = load_knowledge()

    def hues(cat, part=None):
        c = kb.find(cat)[0]
        opts = c.parts[part].colors if part else c.colors
        return [float(rgb_to_hsl(hex_to_rgb(kb.hex(o)))[0]) for o in opts if o != OBJECT]

    assert all(15 <= h <= 40 for h in hues("tree", "trunk"))       # browns
    assert all(85 <= h <= 140 for h in hues("tree"))               # greens
    assert all(25 <= h <= 55 for h in hues("sun"))                 # yellow / orange
    assert all(15 <= h <= 35 for h in hues("face"))                # skin tones
    cat = kb.find("cat")[0]
    assert set(cat.colors) == {"orange tabby", "grey", "black", "white", "brown", "cream"}
    assert not any("purple" in c or "green" in c or "blue" in c for c in cat.colors)
    assert kb.find("banana")[0].colors and all(
        40 <= h <= 60 for h in hues("banana"))
    # skin tones only for people and body parts
    skin = {n for n in kb.colors if n.startswith("skin")}
    for c in kb.categories.values():
        if set(c.colors) & skin:
            assert c.family == "person", c.name


def test_shipped_file_is_the_generator_output():
    text = resources.files("texsketch").joinpath("data/categories.json").read_text("utf-8")
    assert text == dumps(build()), "run python -m texsketch.color._make_knowledge"


def test_user_file_merges_over_the_shipped_base(tmp_path):
    p = tmp_path / "mine.toml"
    p.write_text(
        '[colors]\n"my teal" = "#208080"\n'
        '[categories.cat]\ncolors = { "my teal" = 1 }\nsynonyms = ["moggy"]\n'
        '[categories.cat.parts.collar]\ncolors = { red = 1 }\nroles = ["in:body+small"]\n'
        '[categories.zorblax]\ncolors = { "#112233" = 2 }\nsynonyms = ["zorb"]\n')
    kb = load_knowledge(p)
    cat = kb.find("moggy")[0]
    assert cat.colors == {"my teal": 1.0} and kb.hex("my teal") == "#208080"
    assert "eye" in cat.parts and cat.parts["collar"].roles == ("in:body+small",)
    assert kb.find("kitty")[0] is cat  # shipped synonyms kept
    assert kb.find("zorbs")[0].name == "zorblax" and kb.find("Zorblaxes")[0].name == "zorblax"
    assert kb.hex("#112233") == "#112233"
    assert load_knowledge().find("cat")[0].colors != cat.colors  # the base is untouched


@pytest.mark.parametrize("data, key", [
    ({"categories": {"cat": {"colors": {"purpl": 1}}}}, "categories.cat.colors.purpl"),
    ({"categories": {"cat": {"colors": {"black": -1}}}}, "categories.cat.colors.black"),
    ({"categories": {"cat": {"colour": {"black": 1}}}}, "categories.cat.colour"),
    ({"categories": {"new": {"synonyms": ["x"]}}}, "categories.new.colors"),
    ({"categories": {"cat": {"parts": {"ear": {"colors": {"red": 1}, "roles": ["uper"]}}}}},
     "categories.cat.parts.ear.roles"),
    ({"categories": {"cat": {"parts": {"x": {"colors": {"red": 1}}}}}},
     "categories.cat.parts.x.roles"),
    ({"colors": {"mine": "blue"}}, "colors.mine"),
    ({"palettes": {}}, "palettes"),
])
def test_invalid_user_file_is_one_line_naming_file_and_key(tmp_path, data, key):
    p = tmp_path / "bad.json"
    p.write_text(json.dumps(data))
    with pytest.raises(InputError) as e:
        load_knowledge(p)
    msg = str(e.value)
    assert "\n" not in msg and str(p) in msg and key in msg


def test_unreadable_user_files(tmp_path):
    with pytest.raises(InputError, match="knowledge"):
        load_knowledge(tmp_path / "missing.json")
    p = tmp_path / "bad.json"
    p.write_text("{not json")
    with pytest.raises(InputError, match="not valid JSON"):
        load_knowledge(p)


def test_names_normalise():
    assert normalize_name("Hot_Dog") == "hot dog"
    lab = hsl_to_lab(np.array([0.0, 0.0, 0.5]))
    assert lab.shape == (3,)


def test_no_synonym_is_a_doubled_plural():
    """A plural is not pluralised again ('trees' gave 'treeses', 'bananas' 'bananases')."""
    kb = json.loads(resources.files("texsketch").joinpath("data/categories.json").read_text(
        encoding="utf-8"))
    every = set()
    for name, cat in kb["categories"].items():
        forms = {name, *cat["synonyms"]}
        every |= forms
        for s in cat["synonyms"]:
            for p in forms - {s}:
                # s = p + (e)s where p is itself a plural of a third form of the category
                if s in (p + "es", p + "s") and any(
                        p in (q + "s", q + "es", q[:-1] + "ies", q[:-1] + "ves")
                        for q in forms - {p, s}):
                    pytest.fail(f"{name}: {s!r} is the plural of the plural {p!r}")
    assert not every & {"treeses", "sunses", "bananases", "fisheses", "glasseses",
                        "busseses", "binocularses", "cherrieses", "leaveses"}
    assert {"trees", "buses", "bananas", "blueberries", "benches"} <= every  # plurals stay
