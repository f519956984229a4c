"""Regenerate ``texsketch/data/categories.json``, the category knowledge base (§3.2).

The knowledge base of the ``semantic`` planner is package data; this script is its
reviewable source. It writes every category of the QuickDraw (345) and TU-Berlin (250)
class lists (``texsketch/data/classes/``) and of the bundled samples, by *families*
(mammal, bird, vehicle, building, fruit, ...): a family gives the typical parts, each
with its colour options and the geometric roles it is matched to; a category gives its
object colours (weighted options), its synonyms and any part of its own. Every colour is
a name of :data:`COLORS` (written into the file too) or ``"object"`` (the colour drawn
for the object). These are common-knowledge facts (a tree trunk is brown, its leaves
green; a cat is orange tabby, grey, black, white, brown or cream)::

    python -m texsketch.color._make_knowledge

The schema is documented in ``docs/color.md`` ("The category knowledge base").
"""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import Any

__all__ = ["COLORS", "PART_ROLES", "build", "dumps", "main", "plural_forms"]

DATA = Path(__file__).resolve().parents[1] / "data"
OUT = DATA / "categories.json"

#: The named colours every option refers to (sRGB hex).
COLORS: dict[str, str] = {
    # reds and pinks
    "red": "#d63a2f", "dark red": "#9b2226", "crimson": "#b8232f", "cherry red": "#b5172b",
    "brick red": "#a8442e", "tomato red": "#e0442c", "strawberry red": "#d7263d",
    "watermelon red": "#e8485a",
    "wine red": "#722f37", "pink": "#f0a0b4", "light pink": "#f5bfcb", "hot pink": "#e0559a",
    "rose": "#d9667a", "magenta": "#c2448f", "salmon": "#ee9a84", "coral": "#ef7f6a",
    "lip red": "#c0474f", "tongue pink": "#e07a86",
    # oranges
    "orange": "#ee8a2a", "dark orange": "#d56a1a", "orange tabby": "#dc8a3f",
    "ginger": "#c9702e", "peach": "#f5b990", "apricot": "#f3a75e", "terracotta": "#c4673f",
    "rust": "#b0522a", "pumpkin orange": "#e8782a", "carrot orange": "#ec7a22",
    "flame orange": "#f28c28", "amber": "#e0a030",
    # yellows and creams
    "yellow": "#f4cf3a", "lemon yellow": "#f3e04a", "golden yellow": "#efb72e",
    "gold": "#d4a82c", "mustard": "#c9a227", "butter": "#f3df8f", "cream": "#efe0bc",
    "sand": "#dcc38f", "straw": "#e4c66c", "banana yellow": "#f2d64b", "pale yellow": "#f6eaa0",
    "cheese yellow": "#f2c23a", "fries yellow": "#f2c84b",
    # greens
    "green": "#4c9a3f", "leaf green": "#5aa832", "dark green": "#2f6b2f",
    "forest green": "#2e5e2e", "olive green": "#7d8a3a", "lime green": "#9ccc3c",
    "light green": "#a8d58a", "mint": "#9fd8b8", "sage": "#9caf88", "grass green": "#58a83c",
    "teal": "#2a8c8c", "khaki": "#b5a86a", "moss green": "#6e8b3d", "pea green": "#8cbf3f",
    "cactus green": "#4f8f4a", "pine green": "#2f5d3a", "army green": "#5b6b3a",
    "apple green": "#8dc63f", "pear green": "#c2d44a",
    # blues
    "blue": "#3b6fc4", "sky blue": "#8cc3ea", "light blue": "#b4d8f0", "navy": "#2b3a67",
    "dark blue": "#23447a", "royal blue": "#3a56c5", "turquoise": "#3cb7b0",
    "denim": "#4a6e9b", "glass blue": "#a9cfe6", "steel blue": "#5a7fa3",
    "ocean blue": "#2f7fb5", "water blue": "#5aa0d0", "ice blue": "#cfe8f3",
    "baby blue": "#9ec9ef", "blueberry blue": "#3f4f8f",
    # purples
    "purple": "#7b4ea0", "violet": "#8e6cc4", "lavender": "#b9a3d9", "plum": "#7a3b69",
    "lilac": "#c4a0d0", "eggplant": "#5a2e5a", "grape purple": "#6b3f7a",
    # browns
    "brown": "#8b5a2b", "dark brown": "#5c3a1e", "light brown": "#b0814f",
    "chestnut": "#8a4b2a", "chocolate": "#5e3622", "tan": "#cfa878", "beige": "#dcc7a1",
    "wood": "#a87445", "oak": "#b48554", "walnut": "#6b4527", "caramel": "#c08040",
    "bark brown": "#6e4a2e", "bread crust": "#c88a4a", "toast": "#cf9a5a",
    "coffee": "#6f4e37", "leather": "#8a5a3a", "camel": "#c19a6b", "cookie brown": "#c68e4e",
    "pancake": "#e6b873", "peanut": "#c9a06a", "grey brown": "#8c7b6b",
    # neutrals
    "black": "#2a2a2a", "charcoal": "#3c3f44", "dark grey": "#5a5d63", "grey": "#8a8d93",
    "light grey": "#c2c5ca", "silver": "#b8bcc2", "white": "#f2f0ea", "off-white": "#ece6d8",
    "ivory": "#efe8d0", "bone": "#e3dac4", "snow white": "#eef3f6", "blue grey": "#7f8fa6",
    # skin and hair
    "skin light": "#f1c7a5", "skin medium": "#d9a27a", "skin tan": "#c08a5e",
    "skin brown": "#8d5a3b", "skin dark": "#5e3b26", "blond": "#e0c068",
    "hair brown": "#6b4226", "hair black": "#2b2320", "auburn": "#8c3b22",
    "hair ginger": "#c4622d", "hair grey": "#a7a7a7",
    # materials and things
    "steel": "#9aa2ab", "chrome": "#c9ced4", "brass": "#c9a33e", "copper": "#b8703d",
    "iron": "#5f6369", "bronze": "#a8773a", "glass": "#bcdcee", "screen": "#2f3b4c",
    "rubber": "#33353a", "asphalt": "#4a4a4f", "concrete": "#a9a9a4", "stone": "#9a948a",
    "slate": "#6a7280", "flame": "#f39a2b", "fire red": "#e2462a", "ice": "#d8eef5",
    "snow": "#eef3f6", "water": "#5aa0d0", "sky": "#8cc3ea", "night sky": "#2a3560",
    "cloud white": "#eef1f5", "storm grey": "#7d8694", "paper": "#f3eedf",
    "cardboard": "#c9a46e", "plastic red": "#d8403a", "plastic blue": "#3f7fd0",
    "plastic yellow": "#f0c53a", "plastic green": "#4aa564", "wax": "#f1e6c8",
    "marble": "#e6e2da", "soil": "#6b4a30", "mud": "#7a5c3e", "rock grey": "#8f8a82",
}

#: Geometric roles each part name is matched to, most specific first (see docs/color.md:
#: tags of :mod:`texsketch.color._roles` joined by ``+``; ``in:PART``, ``above:PART``,
#: ``below:PART`` and ``beside:PART`` relate to the regions of another part).
PART_ROLES: dict[str, list[str]] = {
    "body": ["main"],
    "head": ["main+round", "top+big", "main"],
    "face": ["in:head+big", "main+round", "main"],
    "hair": ["above:face", "above:head", "top"],
    "ear": ["pair+top+outside", "pair+beside:head", "pair+beside:face", "pair+side+outside"],
    "inner ear": ["in:ear"],
    "eye": ["pair+in:face", "pair+in:head", "pair+inside", "pair+nested"],
    "pupil": ["in:eye"],
    "nose": ["center+below_pair+small", "center+below_pair", "center+small+inside"],
    "mouth": ["center+below_pair", "center+inside", "bottom+inside"],
    "muzzle": ["center+below_pair+bottom+inside", "center+inside+big"],
    "neck": ["below:head", "below:face"],
    "shirt": ["main"],
    "collar": ["in:shirt+center", "below:neck"],
    "button": ["in:shirt+small", "in:body+tiny"],
    "leg": ["bottom+long", "pair+bottom"],
    "arm": ["pair+side", "side+long"],
    "foot": ["pair+bottom+small"],
    "tail": ["side+long", "side", "long"],
    "wing": ["pair+side", "side", "top"],
    "beak": ["side+small", "center+small"],
    "fin": ["top", "bottom", "side+small"],
    "stripe": ["piece"],
    "spot": ["nested+small", "inside+small+round", "inside+tiny"],
    "shell": ["main", "top+big"],
    "antenna": ["top+long"],
    "trunk": ["in:trunk", "bottom+long", "bottom+center", "bottom", "long"],
    "crown": ["main", "beside:crown", "below:crown+big", "above:crown", "piece", "top"],
    "fruit": ["in:crown+small", "small+round+beside:crown", "small+round+below:crown",
              "inside+small+round", "nested+round", "small+round"],
    "leaf": ["side+beside:stem", "beside:stem", "top+long", "side+long", "top+outside", "side"],
    "stem": ["bottom+long", "long", "top+small"],
    "petal": ["ring", "main", "pair+beside:petal", "piece"],
    "center": ["main+ring_center", "ring_center", "in:center", "in:petal", "center+round"],
    "pot": ["base+bottom", "base", "bottom+big"],
    "wall": ["main"],
    "roof": ["top"],
    "chimney": ["above:roof", "top+small"],
    "door": ["inside+bottom", "bottom+center"],
    "knob": ["in:door", "nested+tiny"],
    "window": ["piece", "pair+inside", "pair", "nested+round", "inside+small", "in:roof"],
    "wheel": ["pair+bottom", "bottom+round", "round+pair"],
    "hub": ["in:wheel"],
    "light": ["side+small", "small+inside"],
    "screen": ["inside+big", "inside"],
    "lid": ["top", "top+big"],
    "handle": ["side", "long", "top+small"],
    "spout": ["side"],
    "base": ["base", "bottom"],
    "blade": ["long", "top+long"],
    "frame": ["main"],
    "glass": ["inside+big", "inside"],
    "label": ["inside+big", "inside"],
    "cap": ["top+small", "top"],
    "liquid": ["inside+big", "inside"],
    "filling": ["inside+big", "inside", "piece"],
    "topping": ["top", "inside+small", "nested"],
    "sun": ["sky"],
    "cloud": ["sky"],
    "ground": ["ground"],
    "grass": ["ground"],
    "flame": ["top", "long"],
    "string": ["long"],
    "strap": ["long", "side"],
    "key": ["piece", "inside+small"],
    "seed": ["nested+small", "inside+small"],
    "belly": ["inside+big", "bottom+inside"],
    "tusk": ["side+small", "bottom+small"],
    "horn": ["top+small", "side+small"],
    "comb": ["top+small", "above:head"],
    "halo": ["above:head", "sky", "top"],
    "beard": ["below:face", "bottom+inside"],
    "hat": ["above:head", "above:face", "top"],
    "belt": ["inside+long", "long"],
    "buckle": ["in:belt", "nested+small"],
    "nail": ["nested+small", "tip"],
    "tongue": ["in:mouth"],
    "tooth": ["in:mouth", "piece"],
    "ray": ["ring", "piece"],
    "drop": ["piece", "small", "bottom"],
    "top": ["top", "nested+top"],
    "slice": ["nested", "inside"],
    "tip": ["tip", "top+small", "side+small"],
    "blush": ["inside+small"],
    "crust": ["piece+long", "top+long", "long"],
    "fat": ["inside+small", "long"],
    "cone": ["piece+bottom", "below:body", "bottom", "bottom+long"],
    "stick": ["bottom+long", "long", "bottom"],
    "candle": ["top+long", "top+small", "piece"],
    "sleeve": ["inside+big", "inside"],
    "straw": ["top+long", "long", "top"],
    "blanket": ["inside+big", "inside"],
    "pillow": ["top+small", "nested", "inside"],
    "cushion": ["inside", "piece"],
    "shade": ["top+big", "top"],
    "tap": ["top+small", "top"],
    "flag": ["top+small", "top"],
    "cross": ["top+small", "inside+small"],
    "bar": ["piece", "long"],
    "deck": ["top"],
    "sail": ["top+big", "top", "piece"],
    "paddle": ["long"],
    "seat": ["top+small"],
    "panel": ["pair+side", "side", "piece"],
    "ladder": ["top+long", "long"],
    "basket": ["bottom+small", "below:body"],
    "log": ["bottom", "long"],
    "plate": ["base", "bottom+big", "ground"],
    "box": ["base", "bottom+big", "bottom"],
    "fry": ["top", "piece", "above:box"],
    "sole": ["bottom+long", "bottom"],
    "lace": ["inside+small", "piece"],
    "band": ["piece+long", "inside+long", "long"],
    "pocket": ["inside"],
    "guard": ["side+small", "small"],
    "stock": ["side", "big"],
    "stitch": ["inside+long", "long"],
    "tape": ["bottom+small", "inside+small"],
    "skin": ["top", "inside+round"],
    "hole": ["inside+round", "nested+round", "inside+small"],
    "needle": ["in:glass", "long"],
    "clapper": ["bottom+small"],
    "pad": ["inside+big", "inside"],
    "lead": ["tip", "nested+small"],
    "eraser": ["top+small", "tip"],
    "flap": ["top", "inside"],
    "stamp": ["inside+small"],
    "ribbon": ["long", "piece"],
    "bow": ["top", "top+small"],
    "page": ["side+long", "inside+long", "piece"],
    "hand": ["in:glass", "long"],
    "bell": ["pair+top", "top"],
    "flower": ["top", "small+round"],
    "piece": ["piece"],
    "scarf": ["below:head", "long"],
    "tail light": ["side+small"],
    "detail": ["tiny", "small"],
}

#: Roles of a part name that differ in one family (a person's head is not the main region:
#: the clothes are).
FAMILY_ROLES: dict[str, dict[str, list[str]]] = {
    "person": {"head": ["top+big"], "face": ["top+big", "in:head+big"]},
    "fish": {"eye": ["pair+inside", "nested+small", "inside+small"]},
    # a tree's stem is a twig or a fruit's stalk, not the trunk
    "tree": {"stem": ["long", "bottom+long", "top+small"]},
    # a bird's single eye (side view) is a small round shape inside the head, its beak a
    # small shape outside it
    "bird": {"eye": ["pair+in:head", "pair+inside", "pair+nested", "nested+small+round",
                     "in:head+small", "inside+small+round"],
             "beak": ["side+small+outside", "side+small", "center+small"]},
}

# --- colour option helpers --------------------------------------------------------------


def W(spec: str) -> dict[str, float | int]:
    """``"orange tabby 3, grey 2, black"`` → ``{"orange tabby": 3, "grey": 2, "black": 1}``."""
    out: dict[str, float | int] = {}
    for item in spec.split(","):
        item = item.strip()
        if not item:
            continue
        name, _, w = item.rpartition(" ")
        if name and re.fullmatch(r"\d+(\.\d+)?", w):
            out[name] = int(w) if w.isdigit() else float(w)
        else:
            out[item] = 1
    return out


# skin tones are for recognised people and faces only
SKIN = "skin light 3, skin medium 3, skin tan 2, skin brown 2, skin dark 2"
HAIR = "hair brown 3, hair black 3, blond 2, auburn 1, hair ginger 1, hair grey 1"
FUR = "orange tabby 3, grey 2, black 2, white 1, brown 2, cream 1"
GLASS = "glass 3, light blue 2, sky blue 1"
METAL = "steel 3, silver 2, chrome 1, iron 1"
WOOD = "wood 3, oak 2, walnut 2, light brown 1"
CLOTH = ("red 2, blue 3, navy 2, green 2, yellow 1, grey 2, black 1, white 1, purple 1, "
         "pink 1, denim 1, orange 1")
BRIGHT = ("red 2, orange 2, yellow 2, green 2, blue 2, purple 1, pink 1, turquoise 1, "
          "lime green 1")
DARKEYE = "black 3, dark brown 2"
# golden foods whose many touching pieces need near tones, not deep shades, to contrast
FRIES = "fries yellow 4, golden yellow 2, pale yellow 2, butter 1, straw 1, amber 1"
PANCAKE = "pancake 4, butter 2, tan 2, cream 1, golden yellow 1, toast 1"


def mammal(fur: str = FUR, *, eye: str = "amber 3, green 3, golden yellow 1, brown 1",
           nose: str = "pink 2, black 2, dark brown 1", **extra: str) -> dict[str, str]:
    """Parts of a furry animal."""
    return {"body": "object", "head": "object", "ear": "object", "inner ear":
            "pink 3, light pink 2", "eye": eye, "pupil": "black", "nose": nose,
            "mouth": "dark red 2, tongue pink 1", "muzzle": "cream 2, white 1, object 1",
            "leg": "object", "tail": "object", "spot": "dark brown 1, white 1, black 1",
            **extra} | {"_fur": fur}


def person(**extra: str) -> dict[str, str]:
    """Parts of a person (skin tones for the face only)."""
    return {"shirt": CLOTH, "head": SKIN, "face": SKIN, "hair": HAIR, "ear": SKIN,
            "neck": SKIN, "eye": "brown 3, blue 2, green 1, dark brown 2", "pupil": "black",
            "nose": SKIN, "mouth": "lip red 2, rose 2", "collar": "white 2, object 1",
            "button": "white 1, dark grey 1, gold 1", "arm": SKIN, "leg": "denim 2, navy 1, "
            "black 1, khaki 1", "foot": "black 2, brown 2, white 1", **extra}


def bird(**extra: str) -> dict[str, str]:
    return {"body": "object", "head": "object", "wing": "object", "tail": "object",
            "beak": "orange 3, yellow 3, dark grey 1", "eye": "black 3", "pupil": "black",
            "leg": "orange 3, dark grey 1", "foot": "orange 3, dark grey 1", **extra}


def fish(**extra: str) -> dict[str, str]:
    return {"body": "object", "head": "object", "fin": "object", "tail": "object",
            "stripe": "white 2, black 1, object 1, yellow 1",
            "eye": "white 3, ivory 1", "pupil": "black", **extra}


def insect(**extra: str) -> dict[str, str]:
    return {"body": "object", "head": "black 2, object 2", "wing": "glass 2, light grey 1, "
            "ice blue 1", "leg": "black", "antenna": "black", "eye": "black 2, dark red 1",
            "pupil": "black", "stripe": "black 2, yellow 1", "spot": "black 2, white 1",
            **extra}


def reptile(**extra: str) -> dict[str, str]:
    return {"body": "object", "head": "object", "leg": "object", "tail": "object",
            "eye": "yellow 2, amber 2, black 1", "pupil": "black", "spot": "dark green 2, "
            "brown 1", "mouth": "tongue pink 1, dark red 1", "shell": "object", **extra}


def vehicle(**extra: str) -> dict[str, str]:
    return {"body": "object", "wheel": "rubber 3, black 2, charcoal 1",
            "hub": "silver 3, chrome 2, light grey 1", "light": "pale yellow 3, yellow 2, "
            "white 1", "window": GLASS, "door": "object", "stripe": "white 2, black 1, "
            "yellow 1", "detail": "dark grey 2, silver 1, black 1", **extra}


def building(**extra: str) -> dict[str, str]:
    return {"wall": "object", "roof": "brick red 3, terracotta 2, dark grey 2, brown 2, "
            "slate 1", "door": "brown 3, dark brown 2, red 1, dark green 1, blue 1",
            "window": GLASS, "chimney": "brick red 3, dark grey 1, stone 1",
            "knob": "gold 2, brass 2, black 1", "sun": "yellow 3, golden yellow 2, orange 1",
            "cloud": "cloud white 3, light grey 1", "ground": "grass green 3, green 1, "
            "sand 1", "grass": "grass green", "detail": "dark grey 1, white 1", **extra}


def plant(**extra: str) -> dict[str, str]:
    return {"body": "object", "leaf": "leaf green 3, green 3, dark green 2, moss green 1",
            "stem": "green 3, leaf green 2, dark green 1", "pot": "terracotta 4, brown 1, "
            "white 1, blue 1", "petal": "red 2, yellow 2, pink 2, purple 1, white 1",
            "ground": "grass green 2, soil 1", "seed": "dark brown 2, black 1", **extra}


def tree(**extra: str) -> dict[str, str]:
    return {"crown": "object", "trunk": "bark brown 3, brown 3, dark brown 2",
            "leaf": "object", "fruit": "red 3, orange 2, yellow 1", "ground":
            "grass green 2, soil 1", "stem": "bark brown 2, brown 1", **extra}


def flower(**extra: str) -> dict[str, str]:
    return {"petal": "object", "center": "yellow 3, golden yellow 2, brown 2, dark brown 1, "
            "orange 1", "pot": "terracotta 4, brown 1, white 1, blue 1", "stem": "green 3, "
            "leaf green 2, dark green 1", "leaf": "leaf green 3, green 3, dark green 2",
            "ground": "grass green 2, soil 1", **extra}


def food(**extra: str) -> dict[str, str]:
    """Parts of a food (fruits list their own stem and leaf)."""
    return {"body": "object", "filling": "object", "topping": "object", "seed":
            "dark brown 2, black 1, cream 1", "label": "white 2, red 1, cream 1", "plate":
            "white 2, off-white 1", **extra}


def thing(**extra: str) -> dict[str, str]:
    """Parts of a made object (handle, lid, cap, base, buttons, label)."""
    return {"body": "object", "handle": "object", "lid": "object", "cap": "object",
            "base": "object", "button": "dark grey 2, red 1, white 1, black 1",
            "label": "white 2, cream 1", "detail": "dark grey 2, silver 1, gold 1", **extra}


def scene(**extra: str) -> dict[str, str]:
    return {"body": "object", "sun": "yellow 3, golden yellow 2, orange 1", "cloud":
            "cloud white 3, light grey 1", "ground": "grass green 3, sand 1, soil 1",
            "grass": "grass green", **extra}


FAMILIES = {"mammal": mammal, "person": person, "bird": bird, "fish": fish,
            "insect": insect, "reptile": reptile, "vehicle": vehicle, "building": building,
            "plant": plant, "tree": tree, "flower": flower, "food": food, "thing": thing, "scene": scene}

# --- the categories: name | family | object colours | synonyms | own parts ------------
# A line: ``name; family; colours; synonyms (comma-separated); part=colours; ...``.
# Families' parts use "object" (the object's colour); own parts override them. A part may
# give its own roles after "@", separated by "|" (``flame=orange 3 @ bottom+outside|long``).
CATEGORIES = r"""
# --- mammals
cat; mammal; orange tabby 3, grey 2, black 2, white 1, brown 2, cream 1; kitty, kitten, cat face, cat head, tabby, kitty cat
dog; mammal; brown 3, light brown 2, tan 2, black 2, white 1, cream 1, chestnut 1; puppy, doggy, hound, dog face; eye=brown 3, dark brown 2, amber 1; nose=black 3, dark brown 1
lion; mammal; golden yellow 2, tan 3, camel 2, ochre 0; lioness; hair=brown 2, caramel 2, chestnut 1; eye=amber 3, brown 1; nose=dark brown 2, pink 1
tiger; mammal; orange 3, dark orange 2, white 1; tigress; stripe=black 3; eye=amber 3, green 1; nose=pink 2
zebra; mammal; white 3, off-white 1; zebras; stripe=black 3; nose=black 3; eye=dark brown; hair=black
horse; mammal; brown 3, chestnut 3, black 2, white 1, grey 1, tan 1; pony, stallion, mare, foal; hair=black 2, dark brown 2, blond 1; eye=dark brown; nose=dark grey 2, pink 1
cow; mammal; white 3, black 1, brown 2, tan 1; cattle, calf, bull, ox; spot=black 3, brown 2; nose=pink 3; eye=dark brown
sheep; mammal; off-white 3, cream 3, white 2, light grey 1; lamb, ram; head=black 2, grey 1, cream 1; leg=black 2, grey 1; eye=dark brown
pig; mammal; pink 3, light pink 3, salmon 1; piggy, hog, piglet, swine; nose=rose 2, hot pink 1; eye=black; tail=pink
rabbit; mammal; grey 2, white 2, brown 2, cream 1, light brown 1; bunny, hare, bunnies; inner ear=pink 3; nose=pink 3; eye=black 2, dark brown 1
mouse; mammal; grey 3, light grey 2, white 1, light brown 1; mice, mouse (animal), rat; inner ear=pink 3; nose=pink 3; tail=pink 2, grey 1; eye=black
bear; mammal; brown 3, dark brown 2, black 2, light brown 1, white 1; bear (animal), grizzly, polar bear; nose=black 3; eye=black 2, dark brown 1
teddy bear; mammal; light brown 3, caramel 2, tan 2, brown 1, cream 1; teddy-bear, teddy, teddy bears; nose=dark brown 2, black 1; muzzle=cream 3, tan 1; eye=black; button=black 2, red 1
panda; mammal; white 3, off-white 1; pandas, panda bear; ear=black; eye=black; pupil=white; leg=black; nose=black; spot=black 3
monkey; mammal; brown 3, dark brown 2, light brown 1, chestnut 1; ape, chimp, chimpanzee, gorilla, monkeys; face=tan 3, peach 2, skin tan 1; muzzle=tan 2, peach 1; ear=tan 2, object 1; eye=dark brown 2, black 1
elephant; mammal; grey 4, light grey 2, blue grey 1; elephants; inner ear=pink 2, light pink 1; trunk=object; eye=dark brown 2, black 1; tusk=ivory 2
giraffe; mammal; golden yellow 3, tan 2, caramel 2; giraffes; spot=brown 3, chestnut 2; hair=brown 2; eye=dark brown
camel; mammal; camel 3, tan 3, sand 2, light brown 1; dromedary, camels; eye=dark brown
kangaroo; mammal; tan 3, light brown 2, caramel 2, grey brown 1; kangaroos, wallaby; eye=dark brown
rhinoceros; mammal; grey 4, dark grey 2, blue grey 1; rhino, rhinos; horn=bone 2, ivory 1; eye=dark brown
hedgehog; mammal; brown 3, dark brown 2, grey brown 2; hedgehogs, porcupine; face=cream 2, tan 2; nose=black 3; eye=black
raccoon; mammal; grey 3, dark grey 1, grey brown 1; raccoons; face=white 2, light grey 1; spot=black 3; stripe=black 2, dark grey 1; nose=black; eye=black
squirrel; mammal; chestnut 3, orange tabby 2, grey 2, brown 1; squirrels, chipmunk; eye=black; nose=dark brown 2, black 1
bat; mammal; dark grey 2, black 2, dark brown 2, charcoal 1; bats; wing=charcoal 2, dark grey 2, dark brown 1; eye=black 2, red 1
dolphin; mammal; blue grey 3, grey 3, steel blue 2, light grey 1; dolphins, porpoise; fin=object; eye=black; mouth=light grey
whale; mammal; blue grey 3, dark blue 2, steel blue 2, grey 2, navy 1; whales; fin=object; eye=black; mouth=light grey 2, white 1; stripe=light grey 2, white 1
mermaid; person; ; mermaids; tail=teal 3, turquoise 2, green 2, purple 1; hair=hair ginger 2, blond 2, auburn 2, hair brown 1; shirt=lavender 2, purple 1, pink 1, turquoise 1
# --- birds
bird; bird; blue 2, red 2, yellow 2, brown 2, grey 1, green 1, black 1; birds, flying bird, standing bird, songbird, sparrow, robin; beak=orange 3, yellow 2
duck; bird; yellow 3, white 2, brown 2; ducks, duckling, mallard; head=object 3, green 1; beak=orange 4; leg=orange 3; ground=water blue 3, ocean blue 1
swan; bird; white 4, off-white 2, black 1; swans; beak=orange 3, black 1; leg=black; ground=water blue 3, ocean blue 1
owl; bird; brown 3, light brown 2, grey brown 2, grey 1, white 1; owls; eye=yellow 3, amber 2, orange 1; pupil=black; beak=dark grey 2, golden yellow 1
parrot; bird; red 3, green 3, blue 2, yellow 1; parrots, macaw, parakeet; wing=blue 2, green 2, yellow 1, red 1; beak=dark grey 2, bone 1, black 1
penguin; bird; black 3, charcoal 2, navy 1; penguins; face=white 3; body=black 3, white 1; belly=white 3; beak=orange 3, yellow 1; foot=orange 3
flamingo; bird; pink 4, light pink 2, coral 1; flamingos, flamingoes; beak=black 2, pink 1; leg=pink 3
pigeon; bird; grey 3, blue grey 2, light grey 1; pigeons, dove; beak=dark grey 2, pink 1; leg=pink 2, coral 1
seagull; bird; white 3, light grey 2, off-white 1; seagulls, gull; wing=grey 3, light grey 1; beak=yellow 3, orange 1; leg=pink 2, yellow 1
rooster; bird; red 2, chestnut 2, white 1, golden yellow 1, dark brown 1; roosters, chicken, hen, cock; comb=red 4; beak=yellow 3; tail=dark green 2, black 2, chestnut 1; leg=yellow 3
feather; thing; white 2, brown 2, grey 1, blue 1, red 1, yellow 1; feathers, quill; stem=off-white 2, bone 1
# --- fish and sea life
fish; fish; orange 3, yellow 2, blue 2, red 1, green 1, turquoise 1, silver 1; fishes, goldfish, clownfish
shark; fish; grey 3, blue grey 3, steel blue 2; sharks; belly=white 3; eye=black; mouth=light grey 1, white 1
octopus; reptile; red 2, orange 2, purple 2, pink 2, coral 1; octopuses, octopi, squid; eye=yellow 1, white 1; spot=object
crab; reptile; red 3, orange 3, coral 1; crabs; eye=black 3
lobster; reptile; red 4, dark red 1, orange 1; lobsters, crayfish; eye=black
sea turtle; reptile; green 3, olive green 2, teal 1, brown 1; turtle, sea turtles, tortoise, turtles; shell=brown 3, olive green 2, dark green 2, chestnut 1; eye=black; spot=dark green 1, cream 1
snail; reptile; grey brown 2, tan 2, khaki 1; snails, slug; shell=brown 3, caramel 2, tan 2, chestnut 1 @ main|top+big|nested|in:shell; body=object @ base|bottom+long|outside+long; antenna=object @ top+long|side+long|long; eye=black @ tip|small+round; tail=-; leg=-
frog; reptile; green 4, leaf green 2, lime green 2, olive green 1; frogs, toad; eye=golden yellow 2, amber 1, black 1; pupil=black; mouth=dark red 1, pink 1; belly=pale yellow 2, light green 1
crocodile; reptile; dark green 3, olive green 3, green 1, army green 1; alligator, crocodiles, croc; eye=yellow 2, amber 2; mouth=pink 1, white 1; spot=dark green 1
snake; reptile; green 3, yellow 1, brown 2, red 1, black 1, olive green 2; snakes, serpent, cobra; stripe=black 2, yellow 1, red 1; mouth=tongue pink 1, red 1
dragon; reptile; red 3, green 3, purple 1, dark green 1, gold 1; dragons; wing=object; flame=flame orange 3, yellow 2, red 1; eye=yellow 3, amber 1
scorpion; insect; black 2, dark brown 2, amber 1, golden yellow 1; scorpions; head=object
# --- insects
ant; insect; black 3, dark red 2, brown 2; ants; head=object
bee; insect; golden yellow 4, yellow 2, amber 1; bees, honeybee, bumblebee, wasp; stripe=black 4; wing=glass 3, ice blue 1
butterfly; insect; orange 2, blue 2, yellow 2, purple 1, pink 1, turquoise 1, red 1; butterflies, moth; wing=object; body=black 2, dark brown 1; spot=black 2, white 1, yellow 1
mosquito; insect; grey 2, dark grey 2, black 1, brown 1; mosquitos, mosquitoes, fly, gnat; wing=glass 3, light grey 1
spider; insect; black 3, dark brown 2, charcoal 1; spiders, tarantula; eye=red 2, black 1
# --- people and body parts
person; person; ; person bust, people, man, woman, boy, girl, human, portrait, bust, person sitting, person walking, persons, kid, child, yoga, student
face; person; SKIN; faces, head, portrait face, human face; face=SKIN @ main|top+big; body=-; shirt=-; head=-; button=-; collar=-
smiley face; thing; yellow 5, golden yellow 2; smiley faces, smiley, emoji, happy face; eye=black 3; mouth=black 2, dark red 1; face=object
angel; person; ; angels; shirt=white 3, ivory 2, pale yellow 1; wing=white 3, ivory 2, light grey 1; halo=gold 3, golden yellow 2
santa claus; person; ; santa, father christmas, saint nick; shirt=red 4; hat=red 4; beard=white 3, off-white 1; button=black 2, gold 1; collar=white 3; belt=black 3
sponge bob; thing; yellow 4, lemon yellow 2; spongebob, sponge; shirt=white 2; leg=brown 2; eye=white 3; pupil=blue 2, black 1; mouth=dark red 2; spot=olive green 2, mustard 1
skull; thing; bone 3, ivory 3, off-white 2, light grey 1; skulls, skeleton head; eye=black 3, charcoal 1; nose=black 3; mouth=black 2, bone 1
human skeleton; thing; bone 3, ivory 3, off-white 2; human-skeleton, skeleton, skeletons; eye=black 3
arm; person; ; arms, forearm; body=skin light 3, skin medium 3, skin tan 2, skin brown 2, skin dark 2
hand; person; ; hands, fist; body=skin light 3, skin medium 3, skin tan 2, skin brown 2, skin dark 2; nail=light pink 2, pink 1
finger; person; ; fingers, thumb; body=skin light 3, skin medium 3, skin tan 2, skin brown 2, skin dark 2; nail=light pink 2, pink 1
foot; person; ; feet; body=skin light 3, skin medium 3, skin tan 2, skin brown 2, skin dark 2; nail=light pink 2, pink 1
toe; person; ; toes; body=skin light 3, skin medium 3, skin tan 2, skin brown 2, skin dark 2; nail=light pink 2, pink 1
leg; person; ; legs; body=skin light 3, skin medium 3, skin tan 2, skin brown 2, skin dark 2
knee; person; ; knees; body=skin light 3, skin medium 3, skin tan 2, skin brown 2, skin dark 2
elbow; person; ; elbows; body=skin light 3, skin medium 3, skin tan 2, skin brown 2, skin dark 2
ear; person; ; ears; body=skin light 3, skin medium 3, skin tan 2, skin brown 2, skin dark 2; inner ear=skin tan 2, rose 1
eye; person; ; eyes, eyeball; body=white 3, off-white 2; eye=brown 3, blue 3, green 2, hazel 0; pupil=black; lid=skin light 2, skin medium 2, skin tan 1
nose; person; ; noses, nostril; body=skin light 3, skin medium 3, skin tan 2, skin brown 2, skin dark 2
mouth; person; ; mouths, lips, lip; body=lip red 3, rose 3, pink 1; tooth=white 3, ivory 1; tongue=tongue pink 3
tooth; thing; white 3, ivory 3, off-white 2; teeth, molar; detail=pink 1
brain; thing; pink 4, light pink 2, salmon 1; brains; detail=rose 2
beard; person; ; beards, goatee, moustache, mustache, stubble; body=hair brown 3, hair black 3, blond 1, auburn 1, hair grey 2, hair ginger 1
# --- vehicles
car; vehicle; red 3, blue 3, white 2, silver 2, black 2, yellow 1, green 1, grey 1; cars, car (sedan), sedan, automobile, auto, suv, taxi, race car, racecar, jeep
police car; vehicle; white 3, black 2, dark blue 2; police cars, cop car, patrol car; light=red 2, blue 2; stripe=dark blue 2, black 1
ambulance; vehicle; white 4, off-white 1; ambulances; stripe=red 4, orange 1; light=red 2, blue 2
firetruck; vehicle; red 5, fire red 2; fire truck, fire engine, firetrucks; ladder=silver 2, white 1
school bus; vehicle; golden yellow 4, yellow 3; school buses; stripe=black 3
bus; vehicle; red 3, yellow 2, blue 2, white 1, green 1; buses, coach, busses
truck; vehicle; red 2, blue 2, white 2, yellow 1, grey 1, green 1, orange 1; trucks, lorry, semi
pickup truck; vehicle; red 3, blue 2, white 2, black 1, silver 1, green 1; pickup, pickup trucks, pick-up truck
van; vehicle; white 3, silver 2, blue 2, red 1, yellow 1; vans, minivan
tractor; vehicle; green 3, red 3, yellow 1, orange 1; tractors; wheel=rubber 3; hub=golden yellow 2, yellow 1, red 1
bulldozer; vehicle; golden yellow 4, yellow 2, orange 2; bulldozers, dozer, excavator, digger; blade=dark grey 2, steel 1
crane machine; vehicle; golden yellow 3, yellow 2, orange 2, red 1; crane (machine), crane truck; arm=object
train; vehicle; red 2, blue 2, green 2, black 1, silver 1, yellow 1; trains, locomotive, railway, tram; detail=black 2
motorbike; vehicle; red 3, black 3, blue 2, silver 1, orange 1; motorcycle, motorbikes, scooter, moped; seat=black 3
bicycle; vehicle; red 3, blue 3, black 2, green 1, yellow 1, silver 1; bike, bicycles, bikes, cycle; seat=black 3, brown 1
airplane; vehicle; white 3, silver 3, light grey 2, blue 1; airplanes, aeroplane, plane, planes, jet, aircraft, airliner; wing=object; tail=red 2, blue 2, object 1; window=glass 3, dark blue 1
aircraft carrier; vehicle; grey 4, dark grey 2, blue grey 1; carrier, aircraft carriers; deck=dark grey 2, asphalt 1; ground=water blue 3, ocean blue 1
helicopter; vehicle; red 2, yellow 2, blue 2, dark green 1, white 1, black 1; helicopters, chopper; blade=dark grey 2, black 1
hot air balloon; vehicle; red 2, yellow 2, blue 2, orange 1, green 1, purple 1; hot air balloons, balloon; stripe=yellow 2, white 1, red 1, blue 1; basket=wood 3, light brown 2
blimp; vehicle; silver 3, light grey 2, white 1, blue 1; blimps, airship, zeppelin
flying saucer; vehicle; silver 3, light grey 2, chrome 1, lime green 1; ufo, flying saucers, spaceship; glass=glass 3, lime green 1; light=yellow 2, lime green 1
rocket; vehicle; white 3, light grey 2, silver 1, red 1; spaceship, space rocket, rocket ship; flame=flame orange 3, yellow 2, red 1 @ bottom+outside|bottom; nose=red 3, object 1 @ top+small|top; fin=red 3, object 1 @ pair+side|side; window=glass 3, light blue 1 @ inside+round|inside
space shuttle; vehicle; white 4, off-white 1; shuttle, space shuttles; flame=flame orange 3, yellow 2; wing=black 2, object 1
satellite; thing; silver 3, gold 2, light grey 1; satellites; panel=dark blue 3, navy 1
submarine; vehicle; golden yellow 3, yellow 2, dark grey 2, black 1, grey 1; submarines, sub; window=glass 2, light blue 1; ground=ocean blue 3
sailboat; vehicle; white 3, wood 2, blue 1, red 1; sailboats, sailing boat, yacht, boat; sail=white 3, off-white 2, red 1 @ pair+big|pair|top+big; mast=wood 3, white 1 @ center+long|long; flag=red 2, blue 1, yellow 1 @ top+small; ground=water blue 3, ocean blue 2
speedboat; vehicle; white 4, red 1, blue 1; speed-boat, speedboats, motorboat; stripe=red 2, blue 2, navy 1; ground=water blue 3
canoe; vehicle; red 2, wood 3, orange 2, green 1, yellow 1; canoes, kayak; paddle=wood 3
cruise ship; vehicle; white 4, off-white 1; cruise ships, liner, ocean liner, ship, ships; stripe=navy 2, blue 1, red 1; ground=water blue 3, ocean blue 1; window=dark blue 2, glass 2
skateboard; vehicle; red 2, blue 2, black 2, green 1, orange 1, yellow 1, wood 1; skateboards; wheel=white 2, off-white 1, yellow 1
snowboard; thing; red 2, blue 2, black 2, orange 1, green 1, white 1; snowboards
rollerskates; thing; white 2, pink 2, red 1, black 1, blue 1; rollerskate, roller skates, rollerblades, rollerblade, inline skates; wheel=white 2, yellow 1, pink 1
wheel; vehicle; rubber 4, black 2; wheels; body=rubber 4, black 2; hub=silver 3, chrome 1
tire; vehicle; rubber 4, black 2, charcoal 1; tyre, tires, tyres; body=rubber 4, black 2; hub=silver 3, chrome 1
wheelbarrow; thing; red 2, green 2, dark grey 1, blue 1; wheelbarrows; handle=wood 3; wheel=rubber 3
# --- buildings and places
house; building; cream 3, white 2, pale yellow 2, light blue 1, brick red 2, beige 2, sage 1; houses, home, cottage, cabin, hut
barn; building; red 4, brick red 2, dark red 1; barns, stable, farmhouse; roof=dark grey 2, slate 1, brick red 1; door=white 1, object 1
church; building; white 3, stone 2, cream 2, light grey 1; churches, chapel, cathedral; roof=slate 2, dark grey 2, brick red 1; window=glass 1, blue 1, yellow 1; cross=gold 2, dark grey 1
castle; building; stone 3, light grey 3, grey 2, sand 1; castles, fortress, palace, fort; tower=object @ pair+big|pair+side; roof=slate 2, dark blue 1, brick red 1; door=wood 3, dark brown 1; flag=red 2, blue 1, yellow 1
hospital; building; white 3, off-white 2, light grey 1, cream 1; hospitals, clinic; cross=red 4; roof=grey 2, slate 1
jail; building; grey 3, concrete 2, dark grey 1; prison, jails; bar=iron 3, dark grey 2
lighthouse; building; white 3, red 1; lighthouses; stripe=red 4, white 2; light=yellow 3, pale yellow 1 @ above:wall|top+small; roof=red 2, black 1; ground=water blue 3, ocean blue 1
skyscraper; building; steel blue 2, grey 2, light grey 2, glass 2, blue grey 1; skyscrapers, tower, office building, building, high-rise; window=glass 2, sky blue 1, dark blue 1
the eiffel tower; building; bronze 2, brown 2, grey brown 2, dark grey 1; eiffel tower, The Eiffel Tower, tour eiffel
the great wall of china; building; stone 3, rock grey 2, sand 1; great wall, the great wall, The Great Wall of China, great wall of china; ground=grass green 2, green 1
windmill; building; white 2, wood 2, brick red 1, stone 1, cream 1; windmills, wind turbine; blade=white 2, wood 2, light grey 1
bridge; building; stone 2, grey 2, red 1, brown 1, steel 1; bridges; ground=water blue 3, ocean blue 1
tent; building; green 2, orange 2, red 1, blue 2, yellow 1, khaki 1; tents, camping tent, teepee; door=dark grey 1, object 1
fence; building; wood 3, white 2, light brown 1, brown 1; fences, picket fence, railing; piece=object
stairs; building; wood 2, stone 2, grey 2, brown 1; staircase, steps, stairway
garden; scene; grass green 3, green 2; gardens, yard, backyard; flower=red 2, yellow 2, pink 2, purple 1; petal=red 2, yellow 2, pink 2, purple 1
roller coaster; building; red 2, blue 2, white 1, yellow 1; rollercoaster, roller coasters; ground=grass green 2, sky 1
waterslide; building; blue 2, turquoise 2, red 1, yellow 1, orange 1; water slide, waterslides; liquid=water blue 3
diving board; thing; white 2, blue 2, light grey 1; diving boards, springboard; ground=water blue 3
swing set; thing; red 2, blue 2, yellow 1, green 1, steel 1; swings, swing, playground; seat=red 1, yellow 1, blue 1
see saw; thing; red 2, blue 2, yellow 2, green 1; seesaw, see-saw, teeter-totter
hot tub; thing; white 2, wood 2, light grey 1; hot tubs, jacuzzi, spa; liquid=water blue 3, turquoise 1
pool; scene; turquoise 3, water blue 3, sky blue 1; swimming pool, pools; body=turquoise 3, water blue 3; ground=light grey 2, sand 1
# --- nature and sky
sun; scene; yellow 4, golden yellow 3, orange 2; suns, sunshine, sunny; body=yellow 4, golden yellow 3, orange 2; ray=yellow 2, orange 2, golden yellow 1
moon; scene; pale yellow 3, butter 2, light grey 2, ivory 1; moons, crescent, crescent moon, full moon; body=pale yellow 3, butter 2, light grey 2; spot=light grey 2, sand 1
star; scene; yellow 4, golden yellow 3, gold 1; stars, shooting star; body=yellow 4, golden yellow 3
cloud; scene; cloud white 3, light grey 2, ice blue 1, white 1; clouds, cloudy; body=cloud white 3, light grey 2
rain; scene; water blue 3, sky blue 2, light blue 1; raindrops, rainy, raindrop, drop; body=storm grey 2, light grey 2; drop=water blue 3
lightning; scene; yellow 4, golden yellow 2, pale yellow 1; lightning bolt, thunder, bolt; body=yellow 4, golden yellow 2; cloud=storm grey 3, dark grey 1
rainbow; scene; red 1, orange 1, yellow 1, green 1, blue 1, purple 1; rainbows; stripe=red 1, orange 1, yellow 1, green 1, blue 1, violet 1; cloud=cloud white 3
snowflake; scene; ice blue 3, light blue 2, sky blue 1, white 1; snowflakes, snow; body=ice blue 3, light blue 2
tornado; scene; storm grey 3, grey 2, dark grey 1; tornadoes, twister, whirlwind; body=storm grey 3, grey 2
hurricane; scene; storm grey 3, grey 2, blue grey 2; hurricanes, cyclone, storm, typhoon; body=storm grey 3, blue grey 2
mountain; scene; rock grey 3, grey brown 2, slate 2, stone 1; mountains, hill, hills, peak, volcano; body=rock grey 3, grey brown 2, slate 2, moss green 1; top=snow 3
ocean; scene; ocean blue 3, water blue 3, blue 2, teal 1; sea, oceans, waves, wave; body=ocean blue 3, water blue 3, blue 2; ground=sand 2
river; scene; water blue 3, ocean blue 2, blue 1; rivers, stream, creek; body=water blue 3, ocean blue 2; ground=grass green 2, sand 1
pond; scene; water blue 3, teal 2, ocean blue 1; ponds, lake, puddle; body=water blue 3, teal 2; ground=grass green 2; leaf=leaf green 2
beach; scene; sand 4, tan 1; beaches, seaside, shore, coast; body=sand 4; ground=sand 3; liquid=water blue 3, turquoise 1; sun=yellow 3
grass; plant; grass green 4, green 2, leaf green 2; lawn, grasses, meadow; body=grass green 4, green 2, leaf green 2
campfire; scene; flame orange 3, orange 2, yellow 1; campfires, bonfire, fire, fireplace fire; body=flame orange 3, orange 2, yellow 1; flame=flame orange 3, yellow 2, fire red 1; log=bark brown 3, brown 2
animal migration; bird; dark grey 2, black 2, brown 1; migration, flock, flock of birds; ground=sky 1
camouflage; scene; army green 3, olive green 2, khaki 2, dark brown 1; camo, camouflage pattern; body=army green 3, olive green 2, khaki 2; piece=army green 1, khaki 1, dark brown 1, moss green 1
# --- plants
tree; tree; leaf green 3, green 3, dark green 2, forest green 1; trees, oak, fruit tree, apple tree; crown=leaf green 3, green 3, dark green 2
palm tree; tree; green 3, leaf green 2, dark green 1; palm trees, palm, coconut tree; trunk=tan 3, light brown 2, bark brown 1; leaf=green 3, leaf green 2; fruit=brown 2, dark brown 1
bush; tree; green 3, leaf green 2, dark green 2, moss green 1; bushes, shrub, hedge; crown=green 3, leaf green 2, dark green 2; fruit=red 2, blueberry blue 1
flower; flower; red 2, yellow 2, pink 2, purple 1, orange 1, white 1, violet 1; flowers, flower with stem, rose, tulip, daisy, blossom, bloom
sunflower; flower; yellow 4, golden yellow 3, orange 1; sunflowers; center=dark brown 3, brown 2, black 1
leaf; plant; leaf green 4, green 3, dark green 1, orange 1, golden yellow 1, red 1; leaves, leafs; body=leaf green 4, green 3, dark green 1, orange 1; stem=object
house plant; plant; green 3, leaf green 2, dark green 1; houseplant, house plants, potted plant, plant, plants, pot plant; leaf=green 3, leaf green 2, dark green 1
cactus; plant; cactus green 4, green 2, dark green 1; cacti, cactuses, succulent; body=cactus green 4, green 2; petal=pink 2, red 1, yellow 1
mushroom; plant; red 3, brown 3, tan 2, cream 1; mushrooms, toadstool, fungus; cap=red 3, brown 3, tan 2; stem=cream 3, off-white 2, beige 1; spot=white 3
olive branch; plant; olive green 3, sage 2, moss green 1; olive branches, olive twig; leaf=olive green 3, sage 3, moss green 1; fruit=olive green 2, dark green 1, eggplant 1; stem=bark brown 2, olive green 1
# --- fruit and vegetables
apple; food; red 4, apple green 2, golden yellow 1; apples; stem=brown 3; leaf=leaf green 3
banana; food; banana yellow 4, yellow 2, golden yellow 1; bananas; stem=brown 2, olive green 1; tip=dark brown 2
pear; food; pear green 3, apple green 2, golden yellow 2; pears; stem=brown 3; leaf=leaf green 2
orange; food; orange 4, dark orange 2, apricot 1; oranges, mandarin, tangerine, clementine; stem=brown 1, olive green 1; leaf=leaf green 3; slice=apricot 2, orange 2
lemon; food; lemon yellow 4, yellow 2, banana yellow 1; lemons, lime; leaf=leaf green 3; slice=pale yellow 2, lemon yellow 1
peach; food; peach 4, apricot 2, salmon 1; peaches, nectarine, apricot fruit; leaf=leaf green 3; stem=brown 2; blush=coral 2, salmon 1
strawberry; food; strawberry red 4, red 2; strawberries; leaf=leaf green 3, green 2; seed=yellow 2, pale yellow 1; stem=green 2
blackberry; food; eggplant 3, black 2, dark red 1; blackberries, mulberry; leaf=leaf green 3; piece=object
blueberry; food; blueberry blue 4, navy 1, purple 1; blueberries; leaf=leaf green 3
grapes; food; grape purple 3, green 2, eggplant 1, apple green 1; grape, bunch of grapes, vine; piece=object; leaf=leaf green 3; stem=brown 2
pineapple; food; golden yellow 3, amber 2, yellow 1; pineapples, ananas; leaf=green 3, dark green 2; piece=object
watermelon; food; green 3, dark green 2; watermelons, melon, watermelon slice; filling=red 3, coral 2, pink 1; seed=black 3; stripe=dark green 2; body=watermelon red 3, coral 1 @ main; rind=green 3, dark green 1, light green 1 @ outside+long|outside|long
tomato; food; tomato red 4, red 2, orange 1; tomatoes, cherry tomato; leaf=green 3; stem=green 2
pumpkin; food; pumpkin orange 4, orange 2, dark orange 1; pumpkins, jack-o-lantern, squash, gourd; stem=brown 2, olive green 2; eye=black 2, golden yellow 1; mouth=black 2, golden yellow 1
carrot; food; carrot orange 4, orange 2; carrots; leaf=leaf green 3, green 2
potato; food; tan 3, light brown 3, caramel 1; potatoes, spud; spot=brown 2
onion; food; tan 2, caramel 2, plum 2, off-white 1, cream 1; onions, shallot; stem=green 2, tan 1
broccoli; food; green 3, dark green 2, leaf green 1; broccolis, cauliflower; stem=light green 3, pea green 1; piece=object
asparagus; food; green 3, pea green 2, olive green 1; asparaguses; tip=olive green 2, purple 1
peas; food; pea green 4, green 2; pea, pea pod, peas in a pod, peapod; piece=pea green 3, green 1
string bean; food; green 3, pea green 2, leaf green 1; string beans, green bean, green beans, bean, beans
peanut; food; peanut 4, tan 2; peanuts, nut, nuts
# --- food and drink
bread; food; bread crust 3, toast 2, caramel 1; breads, loaf, baguette, toast; filling=cream 3, ivory 1
sandwich; food; bread crust 3, toast 2; sandwiches, sub sandwich; filling=leaf green 2, tomato red 2, cheese yellow 2, pink 1; leaf=leaf green 3
hamburger; food; bread crust 3, caramel 2; burger, burgers, hamburgers, cheeseburger; filling=chocolate 2, brown 2, leaf green 1, cheese yellow 1, tomato red 1; seed=cream 3; leaf=leaf green 3; plate=-
hot dog; food; bread crust 3, caramel 2; hot-dog, hotdog, hot dogs, sausage, frankfurter; filling=rust 3, brick red 2, tomato red 1; topping=mustard 3, tomato red 2
pizza; food; cheese yellow 3, golden yellow 2, amber 1; pizzas, pizza slice, slice of pizza; crust=bread crust 3, toast 1; topping=tomato red 3, red 2, dark green 1, black 1; piece=object
fries; food; fries yellow 4, golden yellow 2; french fries, chips, frites, box of fries, fries box; plate=-; box=red 4, tomato red 2, brown 1; fry=FRIES; piece=FRIES; body=FRIES; topping=FRIES; filling=FRIES; label=golden yellow 2, white 1
steak; food; brown 3, chestnut 2, dark red 1; steaks, meat, beef; fat=cream 2, off-white 1
cookie; food; cookie brown 4, caramel 2, tan 1; cookies, biscuit, biscuits; spot=chocolate 4; piece=chocolate 3
donut; food; bread crust 3, caramel 2; doughnut, donuts, doughnuts; topping=pink 3, chocolate 3, white 1, lavender 1; spot=red 1, blue 1, yellow 1, green 1, white 1; piece=red 1, blue 1, yellow 1, white 1
cake; food; cream 3, pink 2, chocolate 2, white 1, light pink 1; cakes, cupcake, muffin, pie, tart; topping=white 2, pink 2, chocolate 1, cherry red 1; candle=light blue 2, pink 2, yellow 1; flame=flame orange 3, yellow 2; filling=strawberry red 1, chocolate 1, cream 1; piece=object
pancakes; food; pancake 4, tan 2, golden yellow 1; pancake, pancakes berries, stack of pancakes, waffles, waffle, crepes; body=PANCAKE; filling=PANCAKE; piece=PANCAKE; plate=-; topping=butter 2, golden yellow 2, amber 2; fruit=blueberry blue 3, strawberry red 3, eggplant 1
ice cream; food; pink 3, cream 3, chocolate 2, mint 2, strawberry red 1, lemon yellow 1; ice-cream, icecream, ice cream cone, ice-cream-cone, ice creams, gelato, sundae, cone; plate=-; cone=caramel 3, tan 2, bread crust 2; topping=cherry red 2, chocolate 2; piece=object
popsicle; food; red 2, orange 2, pink 2, purple 1, lemon yellow 1, lime green 1; popsicles, ice lolly, ice pop; stick=wood 3, tan 2
lollipop; food; red 2, pink 2, orange 1, purple 1, yellow 1, turquoise 1; lollipops, lolly, candy, sucker; stick=white 3, off-white 1; stripe=white 2, object 1
pretzel; food; bread crust 3, caramel 2, chestnut 1; pretzels; seed=white 3
birthday cake; food; white 2, pink 2, cream 2, chocolate 1; topping=pink 2, white 2; candle=light blue 2, pink 2, yellow 1; flame=flame orange 3, yellow 2
coffee cup; thing; white 3, brown 1, red 1, blue 1; coffee cups, coffee, cup of coffee; liquid=coffee 4, chocolate 1; handle=object; lid=white 2, brown 1, black 1; sleeve=cardboard 3, tan 1
cup; thing; white 3, red 1, blue 1, yellow 1, green 1; cups, tumbler, teacup, teacups, tea cup; liquid=coffee 2, water blue 2, orange 1; handle=object; plate=white 2
mug; thing; white 2, red 2, blue 2, yellow 1, green 1, black 1; mugs, beer mug, beer-mug, stein, tankard; liquid=coffee 2, golden yellow 2; topping=white 2, cream 1; handle=object
wine glass; thing; glass 4, ice blue 1; wineglass, wine glasses, goblet; liquid=wine red 4, pale yellow 1, dark red 1
wine bottle; thing; dark green 3, wine red 2, forest green 1, brown 1; wine-bottle, wine bottles, bottle, bottles; label=cream 3, white 2; cap=wine red 2, gold 1, black 1; liquid=wine red 2
bottled drink; thing; glass 2, light green 1, light blue 1, brown 1; bottled drinks, drink bottle, water bottle, soda bottle, juice bottle; label=red 2, white 2, yellow 1, blue 1; cap=red 2, blue 2, white 1, green 1; liquid=orange 2, water blue 1, brown 1, light green 1
soft drink; thing; red 3, white 1, blue 1; soft drinks, soda, soda cup, drink, fountain drink, milkshake; lid=white 3, off-white 1; straw=red 2, white 2, yellow 1; label=white 2, yellow 1; liquid=brown 2, orange 1
pop can; thing; red 3, blue 2, silver 2, green 1, orange 1; pop cans, soda can, can, cans, tin can, beer can, drink can; label=white 2, silver 1, yellow 1; cap=silver 3, steel 1; lid=silver 3, steel 1
teapot; thing; white 2, blue 2, brown 2, red 1, green 1, cream 1, terracotta 1; teapots, kettle, tea pot, coffee pot; lid=object; knob=object; spout=object; handle=object; spot=white 2, blue 1, object 1; base=object
# --- household and furniture
bed; thing; wood 2, white 1, blue 2, pink 1, grey 1; beds, bunk bed; blanket=blue 2, red 1, green 1, pink 1, yellow 1, purple 1; pillow=white 3, off-white 1; frame=wood 3, walnut 1
chair; thing; wood 3, oak 2, red 1, blue 1, black 1, white 1; chairs, armchair, armchairs, stool, seat; cushion=red 2, blue 2, green 1, grey 1
couch; thing; grey 2, blue 2, red 2, brown 2, green 1, beige 1; sofa, couches, sofas, settee; cushion=object; leg=wood 3, walnut 1
table; thing; wood 3, oak 2, walnut 2, white 1; tables, desk, desks; leg=object
dresser; thing; wood 3, oak 2, walnut 2, white 1; dressers, drawers, chest of drawers, cabinet, cupboard, file cabinet, wardrobe, cabinets; knob=gold 2, brass 2, black 1
bookshelf; thing; wood 3, oak 2, walnut 2, white 1; bookshelves, bookcase, shelf, shelves; piece=red 1, blue 1, green 1, yellow 1, brown 1, navy 1
bathtub; thing; white 4, off-white 1, light blue 1; bathtubs, tub, bath; liquid=water blue 3, light blue 1; base=gold 1, silver 1
toilet; thing; white 4, off-white 1; toilets, loo, lavatory; liquid=water blue 2, light blue 1; lid=white 3
sink; thing; white 3, steel 2, silver 1; sinks, basin, washbasin; tap=chrome 3, silver 2; liquid=water blue 2
pillow; thing; white 3, light blue 1, pink 1, yellow 1, cream 1; pillows, cushion, cushions
sleeping bag; thing; blue 2, green 2, red 1, orange 1, navy 1; sleeping bags
door; building; brown 3, wood 3, red 1, white 1, dark green 1, blue 1; doors, doorway, gate; body=brown 3, wood 3, red 1, white 1, dark green 1, blue 1; knob=gold 2, brass 2, black 1; window=glass 3
door handle; thing; brass 3, gold 2, silver 2, chrome 1; door handles, doorknob, door knob, handle; body=brass 3, gold 2, silver 2; base=object
fireplace; building; brick red 3, stone 2, rock grey 1; fireplaces, hearth, chimney; flame=flame orange 3, yellow 2, fire red 1; log=bark brown 3
ceiling fan; thing; white 2, wood 2, brown 1, silver 1; ceiling fans; blade=wood 2, white 2; light=pale yellow 3
fan; thing; white 2, blue 1, light grey 1, black 1; fans, electric fan, desk fan; blade=light blue 2, white 2, light grey 1
chandelier; thing; gold 3, brass 2, silver 1, crystal 0; chandeliers; light=pale yellow 3, yellow 1; flame=flame orange 2, yellow 2
floor lamp; thing; black 2, brass 2, silver 1, white 1; floor lamps, standing lamp, lamp, lamps, table lamp, tablelamp, desk lamp; shade=cream 3, white 2, beige 2, pale yellow 1; light=pale yellow 3
lantern; thing; black 2, brass 2, red 1, dark green 1; lanterns, lamp lantern, oil lamp; light=golden yellow 3, yellow 2, flame 1; glass=pale yellow 2, glass 1
candle; thing; white 2, ivory 2, red 2, wax 1, pink 1, light blue 1; candles, candlestick; flame=flame orange 3, yellow 3; base=brass 2, gold 1, silver 1
light bulb; thing; pale yellow 3, glass 2, butter 1; lightbulb, light bulbs, lightbulbs, bulb; base=silver 3, steel 1; light=yellow 2
streetlight; thing; dark grey 3, black 2, dark green 1; street light, streetlights, streetlamp, street lamp, lamppost, lamp post; light=pale yellow 3, yellow 2
vase; thing; blue 2, white 2, terracotta 2, turquoise 1, cream 1, green 1; vases, urn; flower=red 2, yellow 2, pink 2; stem=green 3; leaf=leaf green 3
picture frame; thing; wood 3, gold 2, black 1, white 1; frame, picture frames, painting, photo, picture; glass=sky blue 2, light green 1, cream 1; frame=object
the mona lisa; person; ; mona lisa, The Mona Lisa, la gioconda; shirt=dark brown 3, chocolate 2; hair=hair brown 3, dark brown 1; frame=gold 3, bronze 1; ground=moss green 2, khaki 2, grey brown 1
mailbox; thing; blue 2, red 2, black 2, dark green 1, silver 1; mailboxes, postbox, letterbox; flag=red 4; base=wood 2, dark grey 1
envelope; thing; white 3, cream 2, kraft 0, off-white 2, tan 1; envelopes, letter, mail, letters; flap=object; stamp=red 2, blue 1, green 1
postcard; thing; cream 2, white 2, light blue 1, sky blue 1; postcards, card, greeting card; stamp=red 2, blue 1; ground=sky 2, sand 1
present; thing; red 3, blue 2, green 2, purple 1, pink 1, gold 1; presents, gift, gifts, gift box, box, parcel, package; ribbon=gold 3, red 2, white 1, silver 1; bow=gold 3, red 2, white 1
passport; thing; navy 3, dark red 2, dark green 1, black 1; passports; label=gold 3
map; thing; pale yellow 2, cream 2, light green 1, sky blue 1; maps, atlas; piece=light green 2, sky blue 1, sand 1, pale yellow 1
calendar; thing; white 3, off-white 1; calendars, planner; top=red 3, blue 1; piece=white 2, off-white 1
book; thing; red 2, blue 2, green 2, brown 1, navy 1, purple 1; books, novel, notebook, diary; page=white 3, cream 2, ivory 1
spreadsheet; thing; white 3, off-white 1; spreadsheets, table chart, grid; piece=white 2, light green 1, light blue 1
# --- clothing and accessories
t-shirt; thing; red 2, blue 2, white 2, grey 1, black 1, green 1, yellow 1; t shirt, tshirt, t-shirts, shirt, shirts, tee, top
sweater; thing; red 2, navy 2, green 2, grey 2, cream 1, blue 1; sweaters, jumper, pullover, cardigan, hoodie
jacket; thing; denim 2, black 2, brown 2, navy 1, red 1, khaki 1; jackets, coat, coats, blazer; button=dark grey 2, gold 1
pants; thing; denim 3, navy 2, black 2, khaki 2, grey 1, brown 1; trousers, jeans, slacks; belt=black 2, brown 2
shorts; thing; denim 2, khaki 2, navy 1, red 1, blue 1, green 1; short pants
underwear; thing; white 3, grey 1, blue 1, pink 1; briefs, boxers, panties
sock; thing; white 3, grey 1, red 1, blue 1, black 1, green 1; socks, stocking; stripe=red 2, blue 1, object 1
shoe; thing; black 2, brown 2, white 2, red 1, blue 1; shoes, sneaker, sneakers, boot, boots, trainer; sole=white 3, rubber 2; lace=white 2, object 1
flip flops; thing; blue 2, pink 2, red 1, yellow 1, black 1, green 1; flip flop, flipflops, sandals, sandal; strap=object
hat; thing; black 2, brown 2, red 1, blue 1, straw 1, grey 1; hats, cap, beanie, top hat, sun hat; band=red 2, black 2, object 1
helmet; thing; red 2, blue 2, white 2, yellow 1, black 1, silver 1; helmets, hard hat; glass=dark grey 2, glass 1, charcoal 1
crown; thing; gold 5, golden yellow 2, silver 1; crowns, tiara, diadem; spot=red 2, blue 2, green 1, purple 1
belt; thing; brown 3, black 3, leather 1; belts; buckle=gold 2, silver 2, brass 1
bowtie; thing; red 3, black 2, navy 1, purple 1, green 1; bow tie, bowties, bow ties
bracelet; thing; gold 3, silver 3, red 1, blue 1, turquoise 1; bracelets, bangle; spot=red 1, blue 1, green 1, white 1
necklace; thing; gold 3, silver 2, white 1, red 1; necklaces, pearls, pendant, chain; spot=red 1, blue 1, white 2
eyeglasses; thing; black 3, dark brown 2, red 1, gold 1, silver 1; glasses, spectacles, sunglasses, eyeglass; glass=glass 3, light blue 1, charcoal 1
lipstick; thing; gold 2, black 2, silver 1; lipsticks; tip=lip red 3, crimson 2, hot pink 1, rose 1
purse; thing; red 2, brown 2, black 2, pink 1, beige 1, blue 1; purses, handbag, bag, wallet; strap=object; buckle=gold 2, silver 1
backpack; thing; red 2, blue 2, black 2, green 1, orange 1, purple 1, grey 1; backpacks, rucksack, schoolbag, knapsack; strap=object; pocket=object
suitcase; thing; brown 2, black 2, navy 1, red 1, grey 1, silver 1; suitcases, luggage, briefcase; handle=black 2, object 1
wristwatch; thing; silver 2, gold 2, black 1, brown 1; wrist-watch, watch, watches, wristwatches, pocket watch; strap=brown 3, black 3, silver 1; glass=white 3, ivory 1, glass 1
umbrella; thing; red 2, blue 2, black 2, yellow 1, green 1, purple 1, pink 1; umbrellas, parasol; piece=object; handle=black 2, wood 2, silver 1; stripe=white 2, object 1
# --- tools and weapons
axe; thing; steel 3, silver 2, red 1; axes, ax, hatchet; handle=wood 3, oak 2, red 1; blade=steel 3, silver 2
hammer; thing; steel 3, iron 2, silver 1; hammers, mallet; handle=wood 3, oak 2, red 1, black 1
saw; thing; steel 3, silver 2; saws, handsaw; handle=wood 2, red 2, orange 1, black 1
screwdriver; thing; steel 3, silver 2; screwdrivers, screw; handle=red 2, yellow 2, blue 1, orange 1, black 1
pliers; thing; steel 3, silver 2, iron 1; plier, pliers tool, wrench, spanner; handle=red 3, blue 2, orange 1, yellow 1
drill; thing; golden yellow 2, orange 2, red 1, blue 1, green 1, black 1; drills, power drill; blade=steel 3; handle=black 2, object 1
shovel; thing; steel 2, silver 2, red 1, dark grey 1; shovels, spade; handle=wood 3, oak 2
rake; thing; steel 2, green 1, red 1; rakes; handle=wood 3, oak 2
broom; thing; straw 3, tan 2; brooms, sweeper, brush; handle=wood 3, red 1, blue 1
paintbrush; thing; wood 3, red 1, blue 1, black 1; paintbrushes, paint brush; tip=black 1, brown 1, red 1, blue 1; band=silver 3, steel 1
paint can; thing; silver 2, steel 2, white 1; paint cans, paint bucket, paint tin; liquid=red 2, blue 2, yellow 1, green 1; label=white 2, red 1, blue 1
bucket; thing; red 2, blue 2, yellow 1, green 1, steel 1, orange 1; buckets, pail; handle=steel 2, silver 1; liquid=water blue 2
ladder; thing; wood 3, silver 2, aluminium 0, steel 1; ladders, step ladder
nail; thing; steel 3, silver 2, iron 1; nails, pin, tack
anvil; thing; iron 3, dark grey 2, charcoal 1; anvils; base=wood 2, iron 1
key; thing; gold 3, brass 2, silver 2; keys, door key
knife; thing; steel 3, silver 2; knives, kitchen knife, dagger; handle=black 2, wood 2, brown 1
fork; thing; silver 3, steel 2; forks; handle=object
spoon; thing; silver 3, steel 2, wood 1; spoons, ladle, teaspoon; handle=object
frying pan; thing; black 3, charcoal 2, iron 1; frying-pan, frying pans, pan, skillet, wok, pot; handle=black 2, wood 2; filling=cheese yellow 1, golden yellow 1
sword; thing; steel 3, silver 2; swords, sabre, saber, katana; handle=brown 2, gold 1, black 1; guard=gold 2, brass 1, silver 1
rifle; thing; dark grey 2, black 2, iron 1; rifles, gun, shotgun, musket; stock=wood 3, walnut 2
revolver; thing; dark grey 2, black 2, steel 1, silver 1; revolvers, pistol, handgun; handle=wood 2, brown 1, black 1
cannon; thing; iron 3, dark grey 2, black 1, bronze 1; cannons; wheel=wood 3, walnut 1; base=wood 3
grenade; thing; army green 3, olive green 2, dark grey 1; grenades, hand grenade; cap=steel 2, dark grey 1
boomerang; thing; wood 3, red 1, orange 1, light brown 1; boomerangs
bow and arrow; thing; wood 3, light brown 1; bow, arrow, arrows; string=white 2, off-white 1
# --- sports and games
baseball; thing; white 4, off-white 2; baseballs; stitch=red 4
baseball bat; thing; wood 3, oak 2, light brown 1, silver 1; baseball bats, cricket bat; handle=black 2, object 1
basketball; thing; orange 4, dark orange 2; basketballs; stripe=black 3
soccer ball; thing; white 4, off-white 1; soccer balls, football, ball, balls; piece=black 3, white 2
golf club; thing; silver 3, steel 2; golf clubs, golf; handle=black 3, rubber 1
hockey stick; thing; wood 2, black 2, red 1, white 1; hockey sticks; tape=white 2, black 2
hockey puck; thing; black 4, rubber 2; hockey pucks, puck
tennis racquet; thing; red 2, blue 2, black 2, white 1, yellow 1, green 1; tennis racket, tennis-racket, racket, racquet, racquets, rackets; string=white 3, off-white 1; handle=black 2, white 1
dumbbell; thing; iron 3, dark grey 2, black 1, red 1, blue 1; dumbbells, barbell, weights
drums; thing; red 2, blue 2, white 1, black 1, wood 1; drum, drum kit, drumset; skin=off-white 3, white 2; stick=wood 3
snorkel; thing; blue 2, yellow 2, orange 1, black 1; snorkels, diving mask, mask; glass=glass 3, light blue 1
# --- instruments
guitar; thing; wood 3, oak 2, red 1, black 1, caramel 1; guitars, electric guitar, acoustic guitar, ukulele; hole=dark brown 3, black 2; neck=walnut 2, wood 1; string=silver 2, off-white 1
violin; thing; chestnut 3, wood 2, caramel 2, walnut 1; violins, fiddle, viola; neck=black 2, walnut 1; string=silver 2, off-white 1
cello; thing; chestnut 3, wood 2, walnut 2; cellos, double bass, bass; neck=black 2, walnut 1; string=silver 2
harp; thing; gold 3, wood 2, brass 1; harps, lyre; string=off-white 2, silver 1
piano; thing; black 3, white 1, walnut 1, wood 1; pianos, grand piano, keyboard instrument; key=white 3, off-white 1, black 2
keyboard; thing; black 2, dark grey 2, white 1, silver 1; keyboards, computer keyboard; key=white 2, light grey 2, dark grey 1, black 1; piece=object
saxophone; thing; brass 3, gold 3; saxophones, sax; key=gold 2, silver 1
trumpet; thing; brass 3, gold 3, silver 1; trumpets, horn, cornet, bugle; key=silver 2, gold 1
trombone; thing; brass 3, gold 3; trombones, tuba
clarinet; thing; black 4, charcoal 1; clarinets, flute, oboe, recorder; key=silver 3
megaphone; thing; red 2, white 2, yellow 1, orange 1; megaphones, bullhorn, loudhailer; handle=black 2, dark grey 1
microphone; thing; silver 2, black 3, dark grey 1; microphones, mic, mike; handle=black 3, dark grey 1; head=silver 2, dark grey 1
headphones; thing; black 3, white 2, red 1, blue 1, silver 1; head-phones, headphone, headset, earphones, earbuds; strap=object
loudspeaker; thing; black 3, dark grey 2, wood 1; loudspeakers, speaker, speakers, subwoofer; spot=dark grey 2, charcoal 1
stereo; thing; black 3, dark grey 2, silver 1; stereos, boombox, hifi, radio cassette; spot=dark grey 2, charcoal 1
radio; thing; brown 2, red 1, black 2, silver 1, cream 1; radios, transistor radio, walkie talkie, walkie-talkie; spot=dark grey 2, charcoal 1
# --- electronics and gadgets
computer; thing; light grey 2, silver 2, black 2, white 1; computers, pc, computer monitor, monitor, desktop, screen, display; screen=screen 3, dark blue 1, sky blue 1
laptop; thing; silver 3, dark grey 2, black 1, white 1; laptops, notebook computer, macbook; screen=screen 3, dark blue 1, sky blue 1; key=dark grey 2, black 1
television; thing; black 3, dark grey 2, brown 1, silver 1; tv, televisions, tvs, telly, tv set; screen=screen 3, dark blue 1, sky blue 1
cell phone; thing; black 3, silver 2, white 1, blue 1, red 1; cellphone, cell phones, phone, mobile, mobile phone, smartphone, ipod, mp3 player; screen=screen 3, dark blue 1, sky blue 1
telephone; thing; black 2, red 2, white 1, cream 1, blue 1; telephones, landline, rotary phone; button=white 2, black 1
remote control; thing; black 3, dark grey 2, silver 1; remote, remotes, remote controls, controller; button=red 2, dark grey 2, white 1, green 1
calculator; thing; dark grey 2, black 2, silver 1, white 1; calculators; screen=pale yellow 2, light green 1, light grey 1; button=light grey 2, dark grey 1, orange 1
camera; thing; black 3, silver 2, dark grey 1; cameras, photo camera; glass=screen 3, glass 1, charcoal 1; light=white 1, silver 1
binoculars; thing; black 3, dark grey 2, army green 1; binocular, field glasses; glass=glass 3, screen 1
flashlight; thing; black 2, red 1, yellow 1, silver 2, blue 1; flashlights, torch, torches; light=pale yellow 3, yellow 2
microwave; thing; white 2, silver 2, black 2; microwaves, microwave oven; glass=screen 2, dark grey 1, glass 1; button=dark grey 2, green 1
oven; thing; white 2, silver 2, black 2; ovens, cooker, range; glass=screen 3, charcoal 1; knob=black 2, silver 1
stove; thing; white 2, silver 2, black 2; stoves, hob, cooktop; flame=blue 2, flame orange 1; knob=black 2, silver 1
toaster; thing; silver 3, chrome 2, red 1, white 1; toasters; filling=toast 3, bread crust 2; knob=black 2
washing machine; thing; white 4, off-white 1, light grey 1; washing machines, washer, dryer; glass=glass 2, screen 1, light blue 1; button=dark grey 2, light grey 1
dishwasher; thing; white 3, silver 2, steel 1; dishwashers; button=dark grey 2; handle=silver 2
cooler; thing; blue 2, red 2, white 1, green 1; coolers, cool box, ice chest, icebox, fridge, refrigerator; lid=white 3, object 1; handle=white 2, dark grey 1
power outlet; thing; white 3, off-white 2, ivory 1; outlet, power outlets, socket, plug, electrical outlet; hole=charcoal 3, black 2
light switch; thing; white 3, off-white 2; switch, switches
hourglass; thing; wood 2, gold 2, brass 1; hourglasses, sand timer, egg timer; glass=glass 3, ice blue 1; filling=sand 4, golden yellow 1
clock; thing; white 2, wood 2, red 1, black 1, silver 1; clocks, wall clock; glass=white 3, ivory 2, cream 1; hand=black 3
alarm clock; thing; red 2, blue 1, black 1, silver 1, white 1, yellow 1; alarm clocks, alarm; glass=white 3, ivory 1; bell=silver 2, gold 1, object 1; hand=black 3
compass; thing; gold 2, brass 2, silver 2; compasses; glass=white 3, ivory 1; needle=red 3, dark grey 1
bell; thing; gold 3, brass 2, bronze 1, silver 1; bells, jingle bell, school bell; clapper=dark grey 2, bronze 1
stethoscope; thing; black 2, dark grey 1, blue 1; stethoscopes; blade=silver 3, steel 1
syringe; thing; glass 3, white 1; syringes, injection, needle; liquid=light blue 1, pink 1, light green 1; blade=silver 3; handle=white 2, light blue 1
bandage; thing; tan 3, beige 2, off-white 1, white 1; bandages, band aid, plaster, band-aid; pad=white 3, off-white 1
microscope; thing; white 2, black 2, silver 1, dark grey 1; microscopes; glass=glass 2, charcoal 1
satellite dish; thing; white 3, light grey 2, silver 1; satellite dishes, dish, antenna
parking meter; thing; dark grey 2, silver 2, black 1, blue 1; parking meters, meter; glass=glass 2, pale yellow 1
traffic light; thing; dark grey 2, black 2, golden yellow 1, dark green 1; traffic lights, stoplight, traffic signal, signal; light=red 1, golden yellow 1, green 1
stop sign; thing; red 5, crimson 1; stop signs, road sign, sign, sign post; label=white 4; stem=silver 2, dark grey 1
fire hydrant; thing; red 4, golden yellow 2, fire red 1; fire hydrants, hydrant; cap=silver 2, object 1
bench; thing; wood 3, oak 2, dark green 1, iron 1; benches, park bench; leg=iron 2, object 1
bowl; thing; white 2, blue 2, red 1, wood 1, cream 1; bowls, dish bowl, soup bowl; filling=golden yellow 1, tomato red 1, cream 1; liquid=cream 1, tomato red 1
parachute; vehicle; red 2, orange 2, blue 2, yellow 1, green 1; parachutes, paraglider; stripe=white 2, yellow 1, object 1; piece=object; string=dark grey 2, light grey 1
snowman; thing; snow white 4, white 2; snowmen, snow man; hat=black 3, red 1; nose=carrot orange 4; eye=black 3; button=black 3; scarf=red 3, blue 1, green 1; arm=bark brown 3
computer mouse; thing; white 2, black 2, light grey 1, silver 1; computer-mouse, computer mice, mouse (computer); button=object
# --- stationery and small objects
pencil; thing; golden yellow 4, yellow 2, red 1, blue 1; pencils, colored pencil; tip=tan 3, wood 1; lead=charcoal 3, black 1; eraser=pink 3, light pink 1; band=silver 3, gold 1
pen; thing; blue 3, black 3, red 2, silver 1; pens, ballpoint, ballpoint pen, biro, fountain pen; cap=object; tip=silver 2, gold 1
crayon; thing; red 2, blue 2, green 2, yellow 2, orange 1, purple 1, pink 1; crayons, wax crayon; label=object
marker; thing; black 2, red 2, blue 2, green 1, yellow 1, orange 1; markers, felt tip, highlighter, sharpie; cap=object; label=white 2
eraser; thing; pink 4, light pink 2, white 1, blue 1; erasers, rubber, rubber eraser; label=blue 2, white 1
paper clip; thing; silver 4, steel 2, red 1, blue 1; paperclip, paper clips, paperclips, clip
stapler; thing; black 2, red 2, dark grey 1, silver 1; staplers; base=object
scissors; thing; silver 3, steel 2; scissor, shears; handle=red 2, blue 2, black 1, orange 1, yellow 1
comb; thing; black 2, brown 2, tortoiseshell 0, pink 1, blue 1; combs, hairbrush, hair comb
toothbrush; thing; blue 2, red 1, green 1, pink 1, white 1, purple 1; toothbrushes, tooth brush; tip=white 3, light blue 1
toothpaste; thing; white 3, off-white 1; toothpastes, tube, toothpaste tube; cap=blue 2, red 2, white 1; stripe=red 2, blue 2, mint 1; filling=white 2, mint 1
matches; thing; wood 3, tan 2; match, matchstick, matchsticks, matchbox; tip=red 3, dark red 1; flame=flame orange 3, yellow 2
lighter; thing; red 2, blue 2, black 1, silver 1, yellow 1, green 1; lighters, zippo; flame=flame orange 3, yellow 2; cap=silver 2, chrome 1
cigarette; thing; white 3, off-white 2; cigarettes, cigar; tip=amber 2, caramel 2; flame=flame orange 2, fire red 1
pipe for smoking; thing; walnut 3, chestnut 2, dark brown 2, black 1; pipe (for smoking), pipe, smoking pipe, tobacco pipe; stem=black 2, object 1
ashtray; thing; glass 2, dark grey 1, silver 1, black 1, terracotta 1; ashtrays
bottlecap; thing; silver 2, red 2, gold 1, blue 1, green 1; bottle cap, bottlecaps, bottle caps, lid
bottle opener; thing; silver 3, steel 2; bottle openers, opener, can opener; handle=black 2, wood 1, red 1
basket; thing; wood 2, straw 3, tan 2, light brown 1; baskets, hamper, picnic basket; handle=object; filling=red 2, golden yellow 1, green 1
stitches; thing; black 3, dark grey 1; stitch, sutures, seam; body=skin light 1, skin medium 1, off-white 1
hexagon; thing; BRIGHT; hexagons, hexagonal
octagon; thing; BRIGHT; octagons, octagonal
circle; thing; BRIGHT; circles, round, ring, disc, dot
square; thing; BRIGHT; squares, rectangle, box shape, block
triangle; thing; BRIGHT; triangles, pyramid
line; thing; black 2, dark grey 1, blue 1, red 1; lines, stroke, straight line
squiggle; thing; BRIGHT; squiggles, scribble, doodle, wiggle
zigzag; thing; BRIGHT; zigzags, zig zag, zig-zag
diamond; thing; ice blue 3, light blue 2, glass 1, white 1; diamonds, gem, jewel, crystal, gemstone; piece=object
garden hose; thing; green 4, yellow 1, blue 1, black 1; garden hoses, hose, hosepipe; cap=golden yellow 2, brass 2, object 1
"""

# sample names (texsketch/samples.py and the clip art users bring) that are not plain
# class names resolve by synonyms above; these must exist
SAMPLE_NAMES = ("house", "cat_face", "flower", "teapot", "fish", "car", "tree", "person_bust",
                "bottled_drink", "envelope", "fries", "ice_cream_cone", "lemon",
                "olive_branch", "orange", "pancakes_berries", "peach", "pop_can",
                "soft_drink")


def plural_forms(name: str) -> list[str]:
    """English plural(s) of a class name's last word (``"hot dog"`` → ``["hot dogs"]``).

    >>> plural_forms("cherry"), plural_forms("box"), plural_forms("leaf")
    (['cherries'], ['boxes'], ['leaves', 'leafs'])
    """
    head, sep, last = name.rpartition(" ")
    pre = head + sep
    if not last or not last[-1].isalpha():
        return []
    if last.endswith("y") and len(last) > 1 and last[-2] not in "aeiou":
        forms = [last[:-1] + "ies"]
    elif last.endswith(("s", "x", "z", "ch", "sh")):
        forms = [last + "es"]
    elif last.endswith("f"):
        forms = [last[:-1] + "ves", last + "s"]
    elif last.endswith("fe"):
        forms = [last[:-2] + "ves", last + "s"]
    else:
        forms = [last + "s"]
    return [pre + f for f in forms]


def _is_plural(form: str, forms: list[str]) -> bool:
    """Whether a form's last word is already plural (``trees``, ``fries``, ``glasses``).

    It is when it is the plural of another form of the line, or ends in ``s`` but not in
    ``ss``, ``us`` or ``is`` (``bus``, ``glass``, ``iris`` are singular).
    """
    last = form.rpartition(" ")[2]
    if any(form in plural_forms(_normal(g)) for g in forms if _normal(g) != form):
        return True
    return last.endswith("s") and not last.endswith(("ss", "us", "is"))


def _normal(name: str) -> str:
    return " ".join(re.sub(r"[_\-]+", " ", name.lower()).split())


#: Option lists a line may name instead of spelling them out.
MACROS = {"FRIES": FRIES, "PANCAKE": PANCAKE, "BRIGHT": BRIGHT, "SKIN": SKIN, "HAIR": HAIR, "CLOTH": CLOTH, "GLASS": GLASS,
          "METAL": METAL, "WOOD": WOOD}


def _options(spec: str, where: str) -> dict[str, float | int]:
    spec = MACROS.get(spec.strip(), spec)
    out = W(spec)
    for name, w in list(out.items()):
        if w == 0:  # a weight 0 documents a colour left out on purpose
            del out[name]
        elif name != "object" and name not in COLORS:
            raise ValueError(f"{where}: unknown colour {name!r}")
    return out


def build() -> dict[str, Any]:
    """The knowledge base as a dict (see docs/color.md for the schema).

    Returns
    -------
    dict
        ``schema``, ``sources``, ``colors`` (name → hex), ``roles`` (part → roles) and
        ``categories`` (name → ``family``, ``colors``, ``synonyms``, ``parts``).

    Raises
    ------
    ValueError
        An unknown colour name or family, a duplicated category.
    """
    cats: dict[str, Any] = {}
    for line in CATEGORIES.strip().splitlines():
        line = line.strip()
        if not line or line.startswith("#"):
            continue
        fields = [f.strip() for f in line.split(";")]
        name, family, colors, syn = fields[:4]
        own = fields[4:]
        if name in cats:
            raise ValueError(f"duplicate category {name!r}")
        if family not in FAMILIES:
            raise ValueError(f"{name}: unknown family {family!r}")
        parts_spec = FAMILIES[family]()
        fur = parts_spec.pop("_fur", "")
        mine = {}
        for item in own:
            pname, _, pspec = item.partition("=")
            mine[pname.strip()] = pspec.strip()
        parts_spec.update(mine)
        for pname in [p for p, v in mine.items() if v == "-"]:  # "part=-": not this one's
            del parts_spec[pname]
            del mine[pname]
        if not colors:  # a person's colours are the clothes, a body part's its skin
            colors = mine.get("body") or mine.get("shirt") or parts_spec.get("shirt") or fur
        obj = _options(colors or BRIGHT, f"{name}: colours")
        parts: dict[str, Any] = {}
        for pname, pspec in parts_spec.items():
            pspec, _, own_roles = pspec.partition("@")
            opts = _options(pspec, f"{name}: part {pname!r}")
            if not opts:
                continue
            parts[pname] = {"colors": opts}
            roles = ([r.strip() for r in own_roles.split("|") if r.strip()]
                     or FAMILY_ROLES.get(family, {}).get(pname))
            if roles or pname not in PART_ROLES:
                parts[pname]["roles"] = roles or ["small"]
        synonyms = [s.strip() for s in syn.split(",") if s.strip()]
        forms = [name, *synonyms]
        for f in list(forms):
            if "(" not in f and not _is_plural(_normal(f), forms):
                forms += plural_forms(_normal(f))
        seen = {_normal(name)}
        out_syn = []
        for f in forms:
            n = _normal(f)
            if n not in seen:
                seen.add(n)
                out_syn.append(n)
        cats[_normal(name)] = {"family": family, "colors": obj, "synonyms": out_syn,
                               "parts": parts}
    return {
        "schema": 1,
        "about": "texsketch category knowledge base (semantic colour planner, §3.2); "
                 "generated by python -m texsketch.color._make_knowledge; schema in "
                 "docs/color.md",
        "sources": [
            "QuickDraw categories (345): https://github.com/googlecreativelab/"
            "quickdraw-dataset categories.txt, Google Inc., CC BY 4.0",
            "TU-Berlin sketch categories (250): Eitz, Hays, Alexa, 'How Do Humans Sketch "
            "Objects?', ACM TOG 31(4), SIGGRAPH 2012, "
            "http://cybertron.cg.tu-berlin.de/eitz/projects/classifysketch/",
            "object and part colours: common knowledge, written by family in "
            "texsketch/color/_make_knowledge.py",
        ],
        "colors": dict(sorted(COLORS.items())),
        "roles": PART_ROLES,
        "categories": dict(sorted(cats.items())),
    }


def dumps(kb: dict[str, Any]) -> str:
    """The knowledge base as JSON text, one category per line (reviewable diffs)."""
    head = {k: v for k, v in kb.items() if k != "categories"}
    text = json.dumps(head, indent=1, ensure_ascii=False)[:-2]
    lines = [json.dumps(k, ensure_ascii=False) + ": " + json.dumps(v, ensure_ascii=False)
             for k, v in kb["categories"].items()]
    return text + ',\n "categories": {\n  ' + ",\n  ".join(lines) + "\n }\n}\n"


def main() -> None:  # pragma: no cover - a maintenance script
    """Write :data:`OUT` and say how many categories it holds."""
    kb = build()
    OUT.write_text(dumps(kb), encoding="utf-8")
    print(f"wrote {OUT} ({len(kb['categories'])} categories)")


if __name__ == "__main__":  # pragma: no cover
    main()
