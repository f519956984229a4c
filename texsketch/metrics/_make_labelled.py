"""Regenerate ``texsketch/data/labelled/``: the hand-labelled semantic set (#21 item 6).

Thirty-six line drawings (animals, faces, vehicles, buildings, plants, food and made
objects; 512 × 512, black lines on white, closed outlines) are drawn here in code, and
every region of them — and of the twelve bundled samples — is labelled by hand with its
role and the colour families a person would accept for it (:data:`FAMILY_NAMES` of
:mod:`texsketch.metrics`). The families are written from common knowledge in this file
(a cat's fur is orange, grey, black, white, brown or cream; a carrot is orange; a
penguin's back is black, grey or a dark blue), **not** read from the semantic planner's
knowledge base (``texsketch/data/categories.json``), so scoring the planner on them
measures it rather than its consistency with itself.

Each label is keyed by a point inside its region: for a closed shape the generator
finds it (the pixel farthest from any line in each connected piece of the shape that
stays visible once the later shapes are drawn), for a region an open stroke closes it
is given by hand (``at``). At evaluation time a point names the region that holds it
(:meth:`texsketch.metrics.LabelledSketch.labels`), so the labels survive any
segmentation that keeps the regions apart. Run::

    python -m texsketch.metrics._make_labelled

It writes one PNG per drawing and ``labels.toml`` (documented in its header).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import cv2
import numpy as np
from scipy import ndimage as ndi

from .. import samples
from .._drawing import bezier
from ..io import load_sketch
from ..segmentation import segment

__all__ = ["DRAWINGS", "SAMPLE_LABELS", "FREEHAND_EXTRA", "main"]

OUT = Path(__file__).resolve().parents[1] / "data" / "labelled"
SIZE = 512
_SS = 4  # supersampling of the renderer
_MIN_PIECE = 40  # px: smaller visible pieces of a shape get no point

# --- colour families a person accepts (written here, independent of the knowledge base) --
FUR = "orange grey black white brown cream"
DOG = "brown black white cream grey orange"
SKIN = "cream pink brown orange"
HAIR = "brown black yellow orange red grey white"
EYE_PERSON = "brown blue green black grey"
GLASS = "blue white grey black"
WHEEL = "black grey"
HUB = "grey white black"
LIGHT = "yellow white orange cream"
GREEN = "green"
EVERY = "black white grey pink red purple cream orange yellow brown green blue"


@dataclass
class _Shape:
    points: np.ndarray
    role: str | None
    families: str
    closed: bool = True
    fill: bool = True
    width: float = 3.0
    at: tuple[tuple[int, int], ...] = ()


@dataclass
class _Drawing:
    name: str
    category: str
    about: str
    shapes: list[_Shape] = field(default_factory=list)
    #: Labels of regions no single shape makes (a pocket closed by several), by a point.
    extra: list[tuple[tuple[int, int], str, str]] = field(default_factory=list)

    def add(self, points: Sequence[Sequence[float]] | np.ndarray, role: str | None = None,
            families: str = "", *, closed: bool = True, fill: bool = True,
            width: float = 3.0, at: Sequence[tuple[int, int]] = ()) -> _Drawing:
        self.shapes.append(_Shape(np.asarray(points, np.float64), role, families, closed,
                                  fill, width, tuple(at)))
        return self

    def stroke(self, points: Sequence[Sequence[float]] | np.ndarray,
               width: float = 3.0) -> _Drawing:
        return self.add(points, closed=False, fill=False, width=width)


# --- geometry -------------------------------------------------------------------------------
def _ellipse(cx: float, cy: float, rx: float, ry: float, rot: float = 0.0) -> np.ndarray:
    t = np.linspace(0, 2 * np.pi, 180, endpoint=False)
    x, y = rx * np.cos(t), ry * np.sin(t)
    c, s = np.cos(rot), np.sin(rot)
    return np.stack([cx + c * x - s * y, cy + s * x + c * y], axis=1)


def _circle(cx: float, cy: float, r: float) -> np.ndarray:
    return _ellipse(cx, cy, r, r)


def _rect(x0: float, y0: float, x1: float, y1: float) -> np.ndarray:
    return np.array([(x0, y0), (x1, y0), (x1, y1), (x0, y1)], float)


def _arc(cx: float, cy: float, rx: float, ry: float, a0: float, a1: float,
         n: int = 90) -> np.ndarray:
    t = np.linspace(a0, a1, n)
    return np.stack([cx + rx * np.cos(t), cy + ry * np.sin(t)], axis=1)


def _bezier(*ctrl: tuple[float, float]) -> np.ndarray:
    return bezier(*ctrl, n=60)  # 60 points a curve here (64 in the samples)


def _join(*parts: np.ndarray | Sequence[tuple[float, float]]) -> np.ndarray:
    return np.vstack([np.asarray(p, np.float64) for p in parts])


def _mirror(points: np.ndarray, axis: float = 256.0) -> np.ndarray:
    p = np.array(points, float)
    p[:, 0] = 2 * axis - p[:, 0]
    return p


# --- the drawings ---------------------------------------------------------------------------
def _dog() -> _Drawing:
    d = _Drawing("dog", "dog", "a dog standing, side view: head, ear, muzzle, legs, tail")
    d.add([(372, 262), (438, 188), (456, 202), (392, 276)], "tail", DOG)
    for x in (170, 214, 318, 362):
        d.add(_rect(x - 15, 300, x + 15, 410), "leg", DOG)
    d.add(_ellipse(268, 280, 118, 56), "body", DOG)
    d.add(_circle(150, 200, 58), "head", DOG)
    d.add(_ellipse(178, 210, 20, 44, 0.2), "ear", DOG)
    d.add(_ellipse(100, 228, 38, 25), "muzzle", DOG)
    d.add(_circle(70, 220, 11), "nose", "black brown pink")
    d.add(_circle(134, 184, 10), "eye", "black brown")
    d.extra.append(((203, 205), "head", DOG))  # the head behind the ear
    return d


def _penguin() -> _Drawing:
    d = _Drawing("penguin", "penguin", "a penguin, front view: back, belly, wings, eyes, "
                 "beak, feet")
    for s in (-1, 1):
        d.add(_ellipse(256 + s * 44, 440, 36, 15), "foot", "orange yellow")
        d.add(_ellipse(256 + s * 104, 300, 26, 82, -s * 0.3), "wing", "black grey blue")
    d.add(_ellipse(256, 290, 100, 150), "back", "black grey blue")
    d.add(_ellipse(256, 325, 70, 108), "belly", "white cream grey")
    for s in (-1, 1):
        d.add(_circle(256 + s * 30, 190, 17), "eye", "white cream")
        d.add(_circle(256 + s * 30, 192, 9), "pupil", "black")
    d.add([(238, 222), (274, 222), (256, 252)], "beak", "orange yellow")
    d.extra.append(((255, 219), "back", "black grey blue"))  # between the eyes and beak
    return d


def _owl() -> _Drawing:
    owl = "brown grey cream white orange"
    d = _Drawing("owl", "owl", "an owl on a branch: ear tufts, face disc, eyes, beak, "
                 "wings, feet")
    d.add(_rect(50, 408, 462, 434), "branch", "brown")
    for s in (-1, 1):
        d.add(_mirror(np.array([(180, 150), (196, 84), (232, 140)]), 256) if s > 0 else
              [(180, 150), (196, 84), (232, 140)], "ear tuft", owl + " black")
    d.add(_ellipse(256, 290, 100, 122), "body", owl)
    for s in (-1, 1):
        d.add(_ellipse(256 + s * 80, 310, 30, 78, s * 0.15), "wing", owl)
    d.add(_ellipse(256, 222, 82, 62), "face disc", owl)
    for s in (-1, 1):
        d.add(_circle(256 + s * 34, 214, 26), "eye", "yellow orange")
        d.add(_circle(256 + s * 34, 214, 10), "pupil", "black")
        d.add(_ellipse(256 + s * 30, 414, 16, 10), "foot", "orange yellow grey brown")
    d.add([(245, 240), (267, 240), (256, 268)], "beak", "orange yellow grey brown black")
    return d


def _duck() -> _Drawing:
    duck = "yellow white brown cream"
    d = _Drawing("duck", "duck", "a duck swimming, side view: head, beak, eye, wing, tail, "
                 "water")
    d.add(_rect(30, 380, 482, 470), "water", "blue")
    d.add([(396, 318), (452, 266), (412, 350)], "tail", duck)
    d.add(_ellipse(282, 330, 132, 70), "body", duck)
    d.add(_circle(170, 220, 52), "head", duck + " green")
    d.add([(126, 208), (74, 226), (126, 244)], "beak", "orange yellow")
    d.add(_circle(164, 204, 9), "eye", "black")
    d.add(_ellipse(300, 318, 72, 34, -0.15), "wing", duck)
    return d


def _rabbit() -> _Drawing:
    fur = "white grey brown cream black"
    d = _Drawing("rabbit", "rabbit", "a rabbit sitting, front view: ears, inner ears, head, "
                 "eyes, nose, body, feet")
    for s in (-1, 1):
        d.add(_ellipse(256 + s * 46, 126, 28, 84), "ear", fur)
        d.add(_ellipse(256 + s * 46, 134, 12, 58), "inner ear", "pink white cream")
    d.add(_ellipse(256, 374, 110, 104), "body", fur)
    d.add(_circle(256, 244, 76), "head", fur)
    for s in (-1, 1):
        d.add(_circle(256 + s * 30, 228, 11), "eye", "black brown red")
        d.add(_ellipse(256 + s * 58, 468, 40, 18), "foot", fur)
    d.add([(240, 256), (272, 256), (256, 276)], "nose", "pink black brown")
    return d


def _pig() -> _Drawing:
    pig = "pink white cream brown black"
    d = _Drawing("pig", "pig", "a pig standing, side view: head, ear, snout, nostrils, eye, "
                 "legs")
    for x in (190, 232, 322, 364):
        d.add(_rect(x - 14, 320, x + 14, 410), "leg", pig)
    d.add([(400, 262), (440, 240), (446, 252), (406, 276)], "tail", pig)
    d.add(_ellipse(282, 290, 130, 80), "body", pig)
    d.add(_circle(152, 250, 62), "head", pig)
    d.add([(148, 198), (184, 160), (190, 214)], "ear", pig)
    d.add(_ellipse(92, 262, 26, 38), "snout", pig)
    for dy in (-14, 14):
        d.add(_ellipse(90, 262 + dy, 8, 10), "nostril", "black brown pink red")
    d.add(_circle(142, 232, 9), "eye", "black")
    return d


def _frog() -> _Drawing:
    frog = "green brown yellow"
    d = _Drawing("frog", "frog", "a frog sitting, front view: eye bumps, eyes, belly, legs, "
                 "feet")
    for s in (-1, 1):
        d.add(_ellipse(256 + s * 98, 400, 62, 32), "leg", frog)
    d.add(_ellipse(256, 330, 112, 100), "body", frog)
    d.add(_ellipse(256, 368, 62, 58), "belly", "cream yellow white green")
    for s in (-1, 1):
        d.add(_circle(256 + s * 52, 228, 40), "eye bump", frog)
        d.add(_circle(256 + s * 52, 226, 22), "eye", "white yellow orange cream")
        d.add(_circle(256 + s * 52, 226, 9), "pupil", "black")
        d.add(_ellipse(256 + s * 40, 434, 28, 13), "foot", frog)
    d.stroke(_bezier((212, 298), (256, 322), (300, 298)))
    return d


def _elephant() -> _Drawing:
    ele = "grey blue"
    d = _Drawing("elephant", "elephant", "an elephant, side view: head, ear, trunk, tusk, "
                 "legs")
    for x in (202, 244, 332, 374):
        d.add(_rect(x - 17, 320, x + 17, 432), "leg", ele)
    d.add(_ellipse(302, 278, 122, 86), "body", ele)
    d.add(_circle(172, 228, 66), "head", ele)
    d.add([(112, 246), (142, 252), (134, 330), (144, 392), (120, 398), (108, 330)],
          "trunk", ele)
    d.add(_ellipse(204, 236, 40, 56), "ear", ele)
    d.add([(134, 282), (100, 300), (96, 314), (138, 298)], "tusk", "white cream")
    d.add(_circle(152, 208, 8), "eye", "black")
    return d


def _snail() -> _Drawing:
    body = "grey cream brown yellow green"
    shell = "brown orange yellow cream"
    d = _Drawing("snail", "snail", "a snail: body, eye stalks, eyes, spiral shell")
    d.add([(60, 424), (62, 330), (86, 300), (116, 300), (132, 344), (152, 390), (440, 390),
           (462, 424)], "body", body)
    d.add([(70, 306), (84, 306), (80, 246), (66, 246)], "eye stalk", body)
    d.add([(100, 306), (114, 306), (120, 250), (106, 248)], "eye stalk", body)
    d.add(_circle(73, 238, 11), "eye", "black")
    d.add(_circle(113, 242, 11), "eye", "black")
    d.add(_circle(282, 288, 100), "shell", shell)
    d.add(_circle(288, 294, 58), "shell", shell)
    d.add(_circle(292, 298, 24), "shell", shell)
    return d


def _face_boy() -> _Drawing:
    d = _Drawing("face", "face", "a person's face: hair, ears, eyes, irises, mouth")
    for s in (-1, 1):
        d.add(_ellipse(256 + s * 96, 262, 18, 30), "ear", SKIN)
    d.add(_ellipse(256, 262, 95, 120), "face", SKIN)
    d.add(_join(_arc(256, 246, 102, 132, np.pi, 2 * np.pi),
                _bezier((358, 246), (330, 170), (220, 168), (154, 246))), "hair", HAIR)
    for s in (-1, 1):
        d.add(_ellipse(256 + s * 38, 268, 28, 15), "eye white", "white cream grey")
        d.add(_circle(256 + s * 38, 268, 9), "iris", EYE_PERSON)
    d.stroke([(256, 280), (246, 312), (262, 314)])
    d.add(_ellipse(256, 348, 30, 10), "mouth", "red pink brown")
    return d


def _face_girl() -> _Drawing:
    d = _Drawing("face_long_hair", "face", "a person's face with long hair and bangs: eyes, "
                 "cheeks, mouth, neck")
    d.add(_join(_arc(256, 240, 126, 150, np.pi, 2 * np.pi), [(382, 450), (130, 450)]),
          "hair", HAIR)
    d.add(_rect(234, 360, 278, 450), "neck", SKIN)
    d.add(_ellipse(256, 272, 88, 108), "face", SKIN)
    d.add([(168, 236), (178, 176), (256, 150), (334, 176), (344, 236), (300, 206),
           (256, 218), (212, 206)], "bangs", HAIR)
    for s in (-1, 1):
        d.add(_circle(256 + s * 34, 276, 12), "eye", EYE_PERSON)
        d.add(_circle(256 + s * 56, 318, 14), "cheek", "pink red")
    d.add(_join(_bezier((222, 334), (256, 380), (290, 334)), [(256, 344)]), "mouth",
          "red pink")
    return d


def _smiley() -> _Drawing:
    d = _Drawing("smiley_face", "smiley face", "a smiley face: face, eyes, open mouth")
    d.add(_circle(256, 256, 170), "face", "yellow orange")
    for s in (-1, 1):
        d.add(_ellipse(256 + s * 56, 200, 18, 32), "eye", "black brown")
    d.add(_join(_bezier((160, 300), (256, 356), (352, 300)),
                _bezier((352, 300), (256, 430), (160, 300))), "mouth", "black red brown pink")
    return d


def _bus() -> _Drawing:
    bus = "yellow red blue white green orange grey"
    d = _Drawing("bus", "bus", "a bus, side view: windows, door, headlight, wheels, hubs")
    d.add(_rect(50, 150, 462, 372), "body", bus)
    for x in (70, 160, 250):
        d.add(_rect(x, 180, x + 70, 250), "window", GLASS)
    d.add(_rect(350, 180, 410, 352), "door", GLASS + " " + bus)
    d.add(_rect(436, 316, 456, 340), "headlight", LIGHT)
    for cx in (130, 372):
        d.add(_circle(cx, 372, 40), "wheel", WHEEL)
        d.add(_circle(cx, 372, 16), "hub", HUB)
    return d


def _truck() -> _Drawing:
    d = _Drawing("truck", "truck", "a lorry, side view: cargo box, cab, window, headlight, "
                 "wheels, hubs")
    d.add(_rect(40, 140, 320, 350), "cargo box",
          "white grey red blue yellow green orange brown")
    d.add([(320, 200), (410, 200), (460, 270), (460, 350), (320, 350)], "cab",
          "red blue white yellow green orange grey black")
    d.add([(340, 216), (400, 216), (438, 268), (340, 268)], "window", GLASS)
    d.add(_rect(444, 294, 460, 316), "headlight", LIGHT)
    for cx in (110, 250, 400):
        d.add(_circle(cx, 360, 38), "wheel", WHEEL)
        d.add(_circle(cx, 360, 15), "hub", HUB)
    return d


def _sailboat() -> _Drawing:
    sail = "white cream red yellow blue orange"
    d = _Drawing("sailboat", "sailboat", "a sailing boat on the sea: hull, mast, two sails, "
                 "flag, sun")
    d.add(_circle(92, 100, 38), "sun", "yellow orange")
    d.add(_rect(20, 400, 492, 480), "water", "blue")
    d.add([(110, 360), (420, 360), (370, 432), (160, 432)], "hull",
          "white brown red blue black yellow")
    d.add(_rect(250, 80, 262, 360), "mast", "brown grey white black")
    d.add([(270, 92), (270, 342), (402, 342)], "sail", sail)
    d.add([(242, 112), (242, 342), (138, 342)], "sail", sail)
    d.add([(262, 80), (306, 93), (262, 106)], "flag", "red blue yellow white green orange")
    return d


def _airplane() -> _Drawing:
    plane = "white grey blue red yellow"
    d = _Drawing("airplane", "airplane", "an aeroplane, side view: fuselage, tail fin, wing, "
                 "windows, cockpit")
    d.add([(62, 262), (82, 150), (132, 150), (160, 262)], "tail fin", plane)
    d.add(_ellipse(256, 270, 205, 46), "fuselage", plane)
    d.add([(220, 280), (330, 280), (252, 384), (198, 384)], "wing", plane)
    for x in (170, 210, 250, 290, 330):
        d.add(_circle(x, 258, 9), "window", GLASS)
    d.add([(398, 246), (428, 246), (446, 262), (402, 262)], "cockpit window", GLASS)
    return d


def _rocket() -> _Drawing:
    d = _Drawing("rocket", "rocket", "a rocket: body, nose cone, fins, window, flame")
    for s in (-1, 1):
        d.add(_mirror(np.array([(206, 320), (146, 424), (212, 412)])) if s > 0 else
              [(206, 320), (146, 424), (212, 412)], "fin",
              "red orange blue grey black white yellow")
    d.add([(212, 420), (212, 200), (256, 90), (300, 200), (300, 420)], "body",
          "white grey red blue")
    d.add([(224, 168), (256, 90), (288, 168)], "nose cone", "red orange blue grey white black")
    d.add(_circle(256, 252, 28), "window", GLASS)
    d.add([(218, 424), (294, 424), (280, 468), (256, 500), (232, 468)], "flame",
          "orange yellow red")
    return d


def _barn() -> _Drawing:
    window = "white brown black blue grey yellow"
    d = _Drawing("barn", "barn", "a barn: roof, walls, big door, loft window, side windows, "
                 "ground")
    d.add(_rect(30, 440, 482, 472), "ground", "green brown yellow")
    d.add([(60, 202), (256, 70), (452, 202)], "roof", "grey black red brown")
    d.add(_rect(90, 202, 422, 440), "wall", "red brown white grey")
    d.add(_rect(196, 290, 316, 440), "door", "white red brown")
    d.add(_rect(231, 136, 281, 184), "loft window", window)
    for x in (120, 342):
        d.add(_rect(x, 256, x + 50, 306), "window", window)
    return d


def _lighthouse() -> _Drawing:
    stripe = "white red black cream"
    d = _Drawing("lighthouse", "lighthouse", "a striped lighthouse on rocks by the sea: "
                 "roof, lamp room, tower, stripes, door")
    d.add(_rect(20, 420, 492, 490), "water", "blue")
    d.add([(128, 432), (162, 378), (350, 378), (384, 432)], "rocks", "grey brown black")
    d.add([(200, 392), (222, 150), (290, 150), (312, 392)], "tower", stripe)

    def band(y0: float, y1: float) -> np.ndarray:
        def x(y: float, side: int) -> float:
            t = (y - 150) / 242
            return 256 + side * (34 + 22 * t)
        return np.array([(x(y0, -1), y0), (x(y0, 1), y0), (x(y1, 1), y1), (x(y1, -1), y1)])

    d.add(band(196, 244), "stripe", stripe)
    d.add(band(292, 340), "stripe", stripe)
    d.add(_rect(244, 340, 268, 392), "door", "brown black red blue green")
    d.add(_rect(226, 104, 286, 150), "lamp room", LIGHT)
    d.add([(214, 104), (256, 62), (298, 104)], "roof", "red black grey")
    return d


def _castle() -> _Drawing:
    stone = "grey brown cream white"
    window = "black blue grey yellow brown"
    d = _Drawing("castle", "castle", "a castle: wall, two towers, conical roofs, flags, door, "
                 "windows")
    d.add(_rect(110, 222, 402, 440), "wall", stone)
    for x0 in (60, 372):
        d.add(_rect(x0, 160, x0 + 80, 440), "tower", stone)
        d.add([(x0 - 10, 160), (x0 + 40, 72), (x0 + 90, 160)], "roof",
              "red blue grey purple black brown")
        d.stroke([(x0 + 40, 72), (x0 + 40, 34)])
        d.add([(x0 + 40, 34), (x0 + 76, 44), (x0 + 40, 56)], "flag",
              "red blue yellow green white orange purple")
        d.add(_rect(x0 + 28, 240, x0 + 52, 280), "window", window)
    d.add(_join(_arc(256, 362, 40, 40, np.pi, 2 * np.pi), [(296, 440), (216, 440)]), "door",
          "brown black")
    for x in (190, 292):
        d.add(_rect(x, 272, x + 30, 312), "window", window)
    return d


def _tulip() -> _Drawing:
    petal = "red yellow pink purple orange white"
    d = _Drawing("tulip", "tulip", "a tulip: three petals, stem, two leaves")
    d.add(_rect(248, 256, 264, 470), "stem", GREEN)
    d.add(_join(_bezier((250, 452), (168, 402), (166, 300)),
                _bezier((166, 300), (226, 356), (250, 418))), "leaf", GREEN)
    d.add(_join(_bezier((262, 452), (344, 402), (346, 320)),
                _bezier((346, 320), (286, 366), (262, 424))), "leaf", GREEN)
    for s in (-1, 1):
        d.add(_ellipse(256 + s * 40, 206, 38, 70, s * 0.3), "petal", petal)
    d.add(_ellipse(256, 192, 40, 76), "petal", petal)
    return d


def _sunflower() -> _Drawing:
    d = _Drawing("sunflower", "sunflower", "a sunflower: twelve petals, seed head, stem, "
                 "two leaves")
    d.add(_rect(248, 300, 264, 482), "stem", GREEN)
    d.add(_join(_bezier((250, 430), (190, 380), (150, 400)),
                _bezier((150, 400), (190, 450), (250, 446))), "leaf", GREEN)
    d.add(_join(_bezier((262, 392), (320, 340), (372, 356)),
                _bezier((372, 356), (330, 410), (262, 408))), "leaf", GREEN)
    for k in range(12):
        a = 2 * np.pi * k / 12
        d.add(_ellipse(256 + 96 * np.cos(a), 200 + 96 * np.sin(a), 46, 15, a), "petal",
              "yellow orange")
    d.add(_circle(256, 200, 62), "seed head", "brown black")
    return d


def _cactus() -> _Drawing:
    pot = "orange brown red white cream grey blue"
    d = _Drawing("cactus", "cactus", "a potted cactus: body, two arms, flower, pot, pot rim")
    d.add([(220, 302), (160, 302), (148, 290), (148, 202), (166, 190), (184, 202),
           (184, 268), (220, 268)], "arm", GREEN)
    d.add([(292, 262), (338, 262), (338, 170), (356, 158), (374, 170), (374, 282),
           (362, 296), (292, 296)], "arm", GREEN)
    d.add(_join(_arc(256, 150, 42, 40, np.pi, 2 * np.pi), [(298, 372), (214, 372)]), "body",
          GREEN)
    d.add(_circle(256, 110, 18), "flower", "pink red yellow white orange purple")
    d.add([(184, 384), (328, 384), (310, 482), (202, 482)], "pot", pot)
    d.add(_rect(172, 362, 340, 392), "pot rim", pot)
    return d


def _palm() -> _Drawing:
    d = _Drawing("palm_tree", "palm tree", "a palm tree on a sand island: trunk, leaves, "
                 "coconuts, sand")
    d.add(_ellipse(256, 462, 210, 36), "sand", "yellow cream brown orange")
    d.add([(236, 452), (272, 452), (288, 300), (304, 172), (280, 170), (262, 300)], "trunk",
          "brown cream orange")
    for a in (-2.8, -2.1, -1.4, -0.7, 0.0):
        d.add(_ellipse(292 + 84 * np.cos(a), 166 + 60 * np.sin(a), 90, 22, a), "leaf", GREEN)
    d.add(_circle(278, 190, 15), "coconut", "brown green")
    d.add(_circle(308, 192, 15), "coconut", "brown green")
    d.extra.append(((293, 179), "sky between leaves", "white grey cream blue"))
    return d


def _mushroom() -> _Drawing:
    d = _Drawing("mushroom", "mushroom", "a toadstool on grass: cap, spots, stem")
    d.add(_rect(40, 430, 472, 470), "grass", GREEN)
    d.add([(218, 432), (230, 262), (282, 262), (294, 432)], "stem", "white cream grey brown")
    d.add(_join(_arc(256, 272, 172, 142, np.pi, 2 * np.pi), [(84, 272)]), "cap",
          "red brown orange white cream yellow")
    for cx, cy, r in ((180, 212, 22), (270, 164, 26), (340, 226, 20), (236, 244, 14)):
        d.add(_circle(cx, cy, r), "spot", "white cream")
    return d


def _apple() -> _Drawing:
    d = _Drawing("apple", "apple", "an apple: fruit, stem, leaf")
    d.add(_ellipse(256, 292, 132, 122), "fruit", "red green yellow")
    d.add([(248, 178), (262, 178), (274, 118), (262, 116)], "stem", "brown green")
    d.add(_ellipse(312, 138, 42, 17, -0.4), "leaf", GREEN)
    return d


def _watermelon() -> _Drawing:
    d = _Drawing("watermelon", "watermelon", "a watermelon slice: rind, white inner rind, "
                 "flesh, seeds")
    d.add(_arc(256, 170, 206, 206, 0, np.pi), "rind", GREEN)
    d.add(_arc(256, 170, 186, 186, 0, np.pi), "inner rind", "white cream green")
    d.add(_arc(256, 170, 168, 168, 0, np.pi), "flesh", "red pink")
    for a in (0.45, 0.85, 1.25, 1.65, 2.05, 2.45):
        d.add(_ellipse(256 + 104 * np.cos(a), 170 + 104 * np.sin(a), 7, 12, a), "seed",
              "black brown")
    return d


def _hamburger() -> _Drawing:
    bun = "brown orange yellow cream"
    d = _Drawing("hamburger", "hamburger", "a hamburger: buns, patty, cheese, lettuce, "
                 "sesame seeds")
    d.add(_join(_arc(256, 380, 172, 62, 0, np.pi), [(84, 380)]), "bottom bun", bun)
    d.add(_rect(80, 330, 432, 384), "patty", "brown black")
    d.add([(80, 314), (432, 314), (432, 332), (392, 352), (362, 332), (302, 352),
           (272, 332), (212, 352), (182, 332), (122, 352), (80, 334)], "cheese",
          "yellow orange")
    wave = [(80 + 16 * k, 296 if k % 2 else 286) for k in range(23)]
    d.add(wave + [(432, 318), (80, 318)], "lettuce", GREEN)
    d.add(_join(_arc(256, 292, 176, 136, np.pi, 2 * np.pi), [(80, 292)]), "top bun", bun)
    for cx, cy, a in ((180, 228, 0.3), (236, 196, -0.2), (300, 212, 0.5), (340, 250, -0.4),
                      (210, 262, 0.1), (280, 256, -0.5)):
        d.add(_ellipse(cx, cy, 11, 6, a), "sesame seed", "white cream yellow")
    return d


def _carrot() -> _Drawing:
    d = _Drawing("carrot", "carrot", "a carrot: root, three leaves")
    for cx, cy, a in ((226, 112, -0.45), (256, 98, 0.0), (286, 112, 0.45)):
        d.add(_ellipse(cx, cy, 16, 58, a), "leaf", GREEN)
    d.add([(196, 158), (316, 158), (266, 462), (246, 462)], "root", "orange")
    return d


def _strawberry() -> _Drawing:
    d = _Drawing("strawberry", "strawberry", "a strawberry: fruit, seeds, leaves, stem")
    d.add(_join(_bezier((256, 150), (110, 140), (150, 360), (256, 462)),
                _bezier((256, 462), (362, 360), (402, 140), (256, 150))), "fruit", "red pink")
    pts = []
    for k in range(10):
        a = np.pi + np.pi * k / 9
        r = 86 if k % 2 == 0 else 36
        pts.append((256 + r * np.cos(a), 156 + 0.6 * r * np.sin(a) + 18))
    d.add(pts, "leaves", GREEN)
    d.add(_rect(250, 96, 262, 132), "stem", "green brown")
    for cx, cy in ((210, 230), (256, 214), (302, 230), (196, 296), (256, 288), (316, 296),
                   (226, 360), (286, 360), (256, 412)):
        d.add(_ellipse(cx, cy, 8, 12), "seed", "yellow cream white")
    d.extra += [((290, 156), "fruit", "red pink"), ((208, 163), "fruit", "red pink")]
    return d


def _pizza() -> _Drawing:
    d = _Drawing("pizza", "pizza", "a pizza slice: crust, cheese, pepperoni")
    d.add([(100, 150), (412, 150), (256, 470)], "cheese", "yellow orange cream")
    d.add([(84, 108), (428, 108), (416, 156), (96, 156)], "crust", "brown orange yellow cream")
    for cx, cy, r in ((214, 214, 28), (300, 230, 26), (256, 320, 24)):
        d.add(_circle(cx, cy, r), "pepperoni", "red brown")
    return d


def _mug() -> _Drawing:
    d = _Drawing("mug", "mug", "a mug of coffee: body, handle, the hole of the handle, coffee")
    d.add(_ellipse(340, 290, 62, 72), "handle", EVERY)
    d.add(_ellipse(340, 290, 34, 44), "hole of the handle", "white grey cream")
    d.add(_join([(150, 180), (340, 180)], _arc(245, 400, 95, 30, 0, np.pi)), "body", EVERY)
    d.add(_ellipse(245, 182, 92, 20), "coffee", "brown black")
    return d


def _pencil() -> _Drawing:
    d = _Drawing("pencil", "pencil", "a pencil: three facets of the body, sharpened wood, "
                 "lead, ferrule, eraser")
    d.add(_rect(120, 230, 380, 282), "body", "yellow orange red blue green",
          at=[(250, 238), (250, 256), (250, 274)])
    d.stroke([(120, 247), (380, 247)])
    d.stroke([(120, 265), (380, 265)])
    d.add([(380, 230), (380, 282), (452, 256)], "wood", "cream brown orange yellow")
    d.add([(418, 243), (418, 269), (452, 256)], "lead", "black grey")
    d.add(_rect(88, 228, 120, 284), "ferrule", "grey yellow")
    d.add(_rect(48, 232, 88, 280), "eraser", "pink red")
    return d


def _light_bulb() -> _Drawing:
    glass = "yellow white cream grey blue"
    d = _Drawing("light_bulb", "light bulb", "a light bulb: glass, screw base of three "
                 "bands, contact")
    d.add([(206, 280), (306, 280), (296, 332), (216, 332)], "glass", glass)
    d.add(_circle(256, 196, 112), "glass", glass)
    d.add(_rect(216, 332, 296, 404), "base", "grey yellow",
          at=[(256, 342), (256, 368), (256, 394)])
    d.stroke([(216, 356), (296, 356)])
    d.stroke([(216, 380), (296, 380)])
    d.add([(234, 404), (278, 404), (266, 428), (246, 428)], "contact", "black grey")
    return d


def _candle() -> _Drawing:
    d = _Drawing("candle", "candle", "a candle on a dish: wax, flame, inner flame, dish")
    d.add(_ellipse(256, 440, 142, 32), "dish", "grey yellow white brown cream")
    d.add(_rect(206, 200, 306, 442), "wax", "white cream red yellow pink blue green purple "
          "orange")
    d.add(_join(_bezier((256, 84), (304, 148), (256, 192)),
                _bezier((256, 192), (208, 148), (256, 84))), "flame", "yellow orange")
    d.add(_join(_bezier((256, 120), (282, 158), (256, 184)),
                _bezier((256, 184), (230, 158), (256, 120))), "inner flame",
          "yellow white orange blue cream")
    return d


def _alarm_clock() -> _Drawing:
    d = _Drawing("alarm_clock", "alarm clock", "an alarm clock: bells, legs, case, dial, "
                 "centre cap")
    for s in (-1, 1):
        d.add(_circle(256 + s * 90, 150, 42), "bell", "grey yellow red black blue white")
        d.add(_rect(256 + s * 66 - 11, 404, 256 + s * 66 + 11, 452), "leg",
              "black grey red blue yellow white")
    d.add(_circle(256, 282, 140), "case", EVERY)
    d.add(_circle(256, 282, 110), "dial", "white cream grey")
    d.stroke([(256, 282), (256, 200)])
    d.stroke([(256, 282), (310, 300)])
    d.add(_circle(256, 282, 9), "centre cap", "black grey red yellow")
    return d


DRAWINGS = (_dog, _penguin, _owl, _duck, _rabbit, _pig, _frog, _elephant, _snail,
            _face_boy, _face_girl, _smiley, _bus, _truck, _sailboat, _airplane, _rocket,
            _barn, _lighthouse, _castle, _tulip, _sunflower, _cactus, _palm, _mushroom,
            _apple, _watermelon, _hamburger, _carrot, _strawberry, _pizza, _mug, _pencil,
            _light_bulb, _candle, _alarm_clock)

#: The bundled samples' regions, by a point inside each (``texsketch.samples``), with
#: their role and acceptable families; the freehand variants share their clean drawing's.
#: Regions only a freehand variant has (a gap the clean drawing leaves closed).
FREEHAND_EXTRA: dict[str, list[tuple[tuple[int, int], str, str]]] = {
    "cat_face_freehand": [((259, 349), "mouth", "pink red white cream black brown")],
}
_HOUSE_WALL = "white cream yellow red brown grey blue pink"
_HOUSE_WINDOW = "blue white grey yellow black"
_FISH = "orange yellow blue red grey green white black brown purple"
_CAR = "red blue white black grey yellow green orange"
SAMPLE_LABELS: dict[str, tuple[str, list[tuple[tuple[int, int], str, str]]]] = {
    "house": ("house", [
        ((430, 82), "sun", "yellow orange"),
        ((332, 150), "chimney", "red brown grey black"),
        ((256, 150), "roof", "red brown grey black orange"),
        ((180, 400), "wall", _HOUSE_WALL),
        ((256, 360), "door", "brown red green blue black white grey yellow"),
        ((274, 388), "door knob", "yellow orange grey black brown"),
        *(((x + dx, y), "window pane", _HOUSE_WINDOW) for x in (158, 310)
          for dx in (12, 38) for y in (284, 310)),
        ((256, 196), "attic window", _HOUSE_WINDOW),
    ]),
    "cat_face": ("cat", [
        ((136, 114), "ear", FUR), ((375, 113), "ear", FUR),
        ((150, 160), "inner ear", "pink " + FUR), ((362, 160), "inner ear", "pink " + FUR),
        ((256, 200), "head", FUR),
        ((216, 262), "eye", "green yellow orange blue brown"),
        ((296, 262), "eye", "green yellow orange blue brown"),
        ((198, 262), "pupil", "black"), ((314, 262), "pupil", "black"),
        ((256, 318), "nose", "pink black brown"),
        ((256, 382), "muzzle", "white cream pink red " + FUR),
    ]),
    "flower": ("flower", [
        *(((int(256 + 82 * np.cos(2 * np.pi * k / 7 - np.pi / 2)),
            int(200 + 82 * np.sin(2 * np.pi * k / 7 - np.pi / 2))), "petal",
           "red yellow pink purple orange white blue") for k in range(7)),
        ((256, 168), "flower centre", "yellow orange brown black"),
        ((256, 200), "flower centre", "yellow orange brown black"),
        ((256, 455), "stem", GREEN), ((190, 410), "leaf", GREEN), ((330, 366), "leaf", GREEN),
        ((256, 486), "pot", "orange brown red white cream grey blue"),
        ((255, 291), "paper between two petals", "white grey cream blue"),
    ]),
    "teapot": ("teapot", [
        ((82, 290), "handle", EVERY), ((108, 290), "hole of the handle", "white grey cream"),
        ((436, 220), "spout", EVERY), ((256, 360), "body", EVERY),
        ((256, 406), "foot", EVERY), ((230, 206), "lid", EVERY), ((256, 178), "knob", EVERY),
        ((214, 270), "dot", EVERY), ((298, 270), "dot", EVERY),
    ]),
    "fish": ("fish", [
        ((440, 256), "tail", _FISH), ((260, 150), "dorsal fin", _FISH),
        ((242, 362), "belly fin", _FISH), ((105, 250), "head", _FISH),
        ((210, 256), "body", _FISH), ((275, 256), "stripe", _FISH),
        ((340, 256), "body", _FISH), ((132, 226), "eye", "white yellow black"),
        ((128, 236), "pupil", "black"),
    ]),
    "car": ("car", [
        ((180, 300), "body", _CAR), ((228, 240), "window", GLASS),
        ((300, 240), "window", GLASS), ((434, 292), "headlight", LIGHT),
        ((80, 308), "tail light", "red orange"),
        ((150, 306), "wheel", WHEEL), ((368, 306), "wheel", WHEEL),
        ((150, 338), "hub", HUB), ((368, 338), "hub", HUB),
    ]),
    "tree": ("tree", [
        ((256, 440), "trunk", "brown"), ((130, 262), "crown", "green"),
        ((384, 262), "crown", "green"), ((256, 130), "crown", "green"),
        ((256, 330), "crown", "green"),
        *(((cx, cy), "apple", "red yellow green orange") for cx, cy in
          ((210, 170), (300, 210), (240, 280), (180, 280), (330, 290))),
        ((262, 400), "knot hole", "brown black"),
    ]),
    "person_bust": ("person", [
        ((150, 450), "shirt", EVERY), ((256, 305), "neck", SKIN),
        ((256, 360), "collar", EVERY), ((256, 240), "face", SKIN),
        ((256, 110), "hair", HAIR),
        # the pupils' rings split each eye white in two; the pupils are too small to keep
        *(((x, 200), "eye white", "white cream grey") for x in (220, 236, 276, 292)),
        ((182, 206), "ear", SKIN), ((330, 206), "ear", SKIN),
        ((256, 420), "button", EVERY),
    ]),
}


# --- rendering and label points -------------------------------------------------------------
def _render(d: _Drawing) -> np.ndarray:
    """The drawing as uint8 (0 ink, 255 paper): painter's algorithm, anti-aliased lines."""
    s = SIZE * _SS
    canvas = np.full((s, s), 255, np.uint8)
    shift = 4
    k = _SS * (1 << shift)
    for sh in d.shapes:
        pts = np.rint(sh.points * k).astype(np.int32)
        if sh.fill and sh.closed:
            cv2.fillPoly(canvas, [pts], 255, cv2.LINE_AA, shift)
        cv2.polylines(canvas, [pts], sh.closed, 0, int(round(sh.width * _SS)), cv2.LINE_AA,
                      shift)
    return cv2.resize(canvas, (SIZE, SIZE), interpolation=cv2.INTER_AREA)


def _polygon_mask(points: np.ndarray) -> np.ndarray:
    m = np.zeros((SIZE, SIZE), np.uint8)
    cv2.fillPoly(m, [np.rint(points * 16).astype(np.int32)], 1, cv2.LINE_8, 4)
    return m.astype(bool)


def _points(d: _Drawing, img: np.ndarray) -> list[tuple[tuple[int, int], str, str]]:
    """``(point, role, families)`` for every labelled piece of a drawing."""
    ink = ndi.binary_dilation(img < 200, iterations=2)
    out = []
    for i, sh in enumerate(d.shapes):
        if sh.role is None:
            continue
        if sh.at:
            out += [(p, sh.role, sh.families) for p in sh.at]
            continue
        vis = _polygon_mask(sh.points)
        for later in d.shapes[i + 1:]:
            if later.fill and later.closed:
                vis &= ~_polygon_mask(later.points)
        vis &= ~ink
        lab, n = ndi.label(vis)
        got = 0
        for j in range(1, n + 1):
            piece = lab == j
            if piece.sum() < _MIN_PIECE:
                continue
            dist = ndi.distance_transform_edt(piece)
            y, x = np.unravel_index(int(np.argmax(dist)), dist.shape)
            out.append(((int(x), int(y)), sh.role, sh.families))
            got += 1
        if not got:
            raise ValueError(f"{d.name}: the {sh.role} (shape {i}) is hidden by later shapes")
    return out + d.extra


def _snap(name: str, img: np.ndarray, labels: list[tuple[tuple[int, int], str, str]]
          ) -> list[tuple[tuple[int, int], str, str]]:
    """Move each hand-given point to its region's pixel farthest from the region's edge.

    The regions are the default segmentation's; every region must get exactly one point.
    """
    regions = segment(load_sketch(img))
    lab = regions.labels
    out: list[tuple[tuple[int, int], str, str]] = []
    seen: dict[int, str] = {}
    for (x, y), role, fams in labels:
        j = int(lab[y, x])
        if j == 0:
            raise ValueError(f"{name}: the {role} point {(x, y)} lies on a line")
        if j in seen:
            raise ValueError(f"{name}: the {role} point {(x, y)} is in the region of the "
                             f"{seen[j]}")
        seen[j] = role
        dist = ndi.distance_transform_edt(lab == j)
        yy, xx = np.unravel_index(int(np.argmax(dist)), dist.shape)
        out.append(((int(xx), int(yy)), role, fams))
    missing = []
    for r in regions:
        if r.id not in seen:
            dist = ndi.distance_transform_edt(lab == r.id)
            yy, xx = np.unravel_index(int(np.argmax(dist)), dist.shape)
            missing.append(f"{r.id} ({r.area} px, inside at {int(xx)}, {int(yy)})")
    if missing:
        raise ValueError(f"{name}: regions {', '.join(missing)} have no label")
    return out


def _toml_entry(name: str, category: str, about: str, source: str,
                labels: list[tuple[tuple[int, int], str, str]]) -> str:
    lines = ["[[sketch]]", f'name = "{name}"', f'category = "{category}"',
             f'about = "{about}"', source, "regions = ["]
    for (x, y), role, fams in labels:
        fl = ", ".join(f'"{f}"' for f in fams.split())
        lines.append(f'  {{ at = [{x}, {y}], role = "{role}", families = [{fl}] }},')
    lines.append("]")
    return "\n".join(lines) + "\n"


HEADER = '''\
# The labelled semantic set of texsketch (#21 item 6): what colours a person accepts.
#
# Generated by `python -m texsketch.metrics._make_labelled` from hand-written labels in
# texsketch/metrics/_make_labelled.py (common knowledge, written independently of the
# semantic planner's knowledge base texsketch/data/categories.json). Read it with
# texsketch.metrics.labelled_set().
#
# One [[sketch]] table per drawing:
#   name      the drawing's name; image = "<file>.png" in this folder, or sample = "<name>"
#             for a bundled sample (texsketch.samples.load)
#   category  what it shows, as a user would say it (the planner's category hint)
#   about     a one-line description
#   regions   one entry per region: `at` = [x, y], a pixel inside the region (0-based,
#             x to the right, y down, on the 512 x 512 drawing); `role` = what the region is;
#             `families` = the colour families acceptable for it, names of
#             texsketch.metrics.COLOR_FAMILIES (black, white, grey, pink, red, purple,
#             cream, orange, yellow, brown, green, blue)
# A point names the region of the segmentation that holds it (LabelledSketch.labels).
'''


def main() -> None:  # pragma: no cover - a maintenance script
    """Write the drawings and ``labels.toml`` into :data:`OUT`."""
    OUT.mkdir(parents=True, exist_ok=True)
    parts = [HEADER]
    for name in samples.names():
        category, labels = SAMPLE_LABELS[name.removesuffix("_freehand")]
        labels = labels + FREEHAND_EXTRA.get(name, [])
        img = (samples.load(name) * 255).round().astype(np.uint8)
        parts.append(_toml_entry(name, category, f"the bundled sample {name!r}",
                                 f'sample = "{name}"', _snap(name, img, labels)))
    errors = []
    for make in DRAWINGS:
        d = make()
        img = _render(d)
        cv2.imwrite(str(OUT / f"{d.name}.png"), img, [cv2.IMWRITE_PNG_COMPRESSION, 9])
        try:
            labels = _snap(d.name, img, _points(d, img))
        except ValueError as e:
            errors.append(str(e))
            continue
        parts.append(_toml_entry(d.name, d.category, d.about, f'image = "{d.name}.png"',
                                 labels))
    if errors:
        raise SystemExit("\n".join(errors))
    (OUT / "labels.toml").write_text("\n".join(parts), encoding="utf-8")
    print(f"wrote {OUT} ({len(DRAWINGS)} drawings, {len(samples.names())} samples)")


if __name__ == "__main__":  # pragma: no cover
    main()
