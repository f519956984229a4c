"""Bundled sample sketches, drawn by code (no image files from elsewhere).

Twelve 512 × 512 sketches: eight clean coloring-book drawings and four freehand
variants with the defects real sketches have — wobbly strokes, varying width,
small gaps of 1–4 px in closed outlines and overshooting stroke ends — so the
segmenter is exercised on what users bring. Drawing is deterministic.

>>> names()[:3]
['house', 'cat_face', 'flower']
>>> load("house").shape, load("house").dtype
((512, 512), dtype('float32'))
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache

import cv2
import numpy as np
from numpy.typing import ArrayLike

from ._drawing import bezier
from .errors import InputError

__all__ = ["names", "load", "describe_sample", "SIZE"]

SIZE = 512
_SS = 4  # supersampling factor of the renderer


# --- geometry helpers (points are (x, y) in canvas pixels) ---------------------------------
def _ellipse(cx: float, cy: float, rx: float, ry: float, rot: float = 0.0,
             n: int | None = None) -> np.ndarray:
    n = n or max(48, int(2 * np.pi * max(rx, ry) / 2))
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    x, y = rx * np.cos(t), ry * np.sin(t)
    c, s = np.cos(rot), np.sin(rot)
    return np.stack([cx + c * x - s * y, cy + s * x + c * y], axis=1)


def _circle(cx: float, cy: float, r: float) -> np.ndarray:
    return _ellipse(cx, cy, r, r)


def _poly(*pts: tuple[float, float]) -> np.ndarray:
    return np.asarray(pts, np.float64)


def _resample(points: np.ndarray, closed: bool, step: float = 1.5) -> np.ndarray:
    """Resample a polyline at (about) constant arc-length step."""
    p = np.asarray(points, np.float64)
    if closed:
        p = np.vstack([p, p[:1]])
    seg = np.hypot(*np.diff(p, axis=0).T)
    s = np.concatenate([[0], np.cumsum(seg)])
    if s[-1] == 0:
        return p[:1]
    n = max(int(s[-1] / step), 2)
    t = np.linspace(0, s[-1], n + 1)
    if closed:
        t = t[:-1]
    return np.stack([np.interp(t, s, p[:, 0]), np.interp(t, s, p[:, 1])], axis=1)


@dataclass
class _Shape:
    points: np.ndarray
    closed: bool = True
    fill: bool = True  # painter's algorithm: erase what lies beneath before stroking
    width: float = 3.0


@dataclass
class _Drawing:
    shapes: list[_Shape] = field(default_factory=list)

    def add(self, points: ArrayLike, closed: bool = True, fill: bool = True,
            width: float = 3.0) -> _Drawing:
        self.shapes.append(_Shape(np.asarray(points, np.float64), closed, fill, width))
        return self


# --- the drawings ----------------------------------------------------------------------------
def _house() -> _Drawing:
    d = _Drawing()
    d.add(_circle(430, 82, 34))  # sun
    d.add(_poly((316, 168), (316, 128), (348, 128), (348, 198)), closed=False, fill=False)
    d.add(_poly((112, 244), (256, 108), (400, 244)))  # roof
    d.add(_poly((136, 244), (376, 244), (376, 440), (136, 440)))  # walls
    d.add(_poly((226, 330), (286, 330), (286, 440), (226, 440)))  # door
    d.add(_circle(274, 388, 5), fill=False, width=2)  # door knob
    for x0 in (158, 310):
        d.add(_poly((x0, 272), (x0 + 50, 272), (x0 + 50, 322), (x0, 322)))
        d.add(_poly((x0 + 25, 272), (x0 + 25, 322)), closed=False, fill=False)
        d.add(_poly((x0, 297), (x0 + 50, 297)), closed=False, fill=False)
    d.add(_circle(256, 196, 20))  # attic window
    d.add(_poly((60, 440), (452, 440)), closed=False, fill=False)
    return d


def _cat_face() -> _Drawing:
    d = _Drawing()
    for s in (-1, 1):  # ears, behind the head
        d.add(_poly((256 + s * 140, 220), (256 + s * 128, 92), (256 + s * 40, 168)))
        d.add(_poly((256 + s * 122, 196), (256 + s * 118, 122), (256 + s * 70, 166)))
    d.add(_ellipse(256, 288, 156, 132))  # head
    for s in (-1, 1):
        d.add(_ellipse(256 + s * 58, 262, 32, 22))  # eyes
        d.add(_ellipse(256 + s * 58, 262, 6, 10))  # pupils
    d.add(_poly((240, 312), (272, 312), (256, 330)))  # nose
    d.add(bezier((256, 330), (256, 350), (232, 360), (214, 346)), closed=False, fill=False)
    d.add(bezier((256, 330), (256, 350), (280, 360), (298, 346)), closed=False, fill=False)
    d.add(_ellipse(256, 378, 46, 22))  # muzzle patch / mouth
    for s in (-1, 1):
        for dy in (-10, 6):
            d.add(_poly((256 + s * 80, 330 + dy), (256 + s * 190, 316 + 2 * dy)),
                  closed=False, fill=False, width=2)
    return d


def _flower() -> _Drawing:
    d = _Drawing()
    d.add(_poly((246, 300), (266, 300), (270, 470), (242, 470)))  # stem
    d.add(bezier((250, 420), (190, 380), (150, 400), (150, 400), n=40).tolist()
          + bezier((150, 400), (190, 440), (240, 440), (250, 430), n=40).tolist())
    d.add(bezier((262, 380), (320, 330), (370, 350), (372, 352), n=40).tolist()
          + bezier((372, 352), (330, 400), (280, 400), (262, 392), n=40).tolist())
    for k in range(7):
        a = 2 * np.pi * k / 7 - np.pi / 2
        d.add(_ellipse(256 + 82 * np.cos(a), 200 + 82 * np.sin(a), 58, 30, rot=a))
    d.add(_circle(256, 200, 46))  # centre
    d.add(_circle(256, 200, 20))
    d.add(_poly((150, 470), (362, 470), (340, 500), (172, 500)))  # pot rim
    return d


def _teapot() -> _Drawing:
    d = _Drawing()
    d.add(_ellipse(128, 290, 58, 68))  # handle (outer), behind the body
    d.add(_ellipse(128, 290, 32, 42))  # handle hole
    d.add(_poly((372, 300), (432, 196), (458, 190), (462, 206), (396, 332)))  # spout
    d.add(_ellipse(256, 300, 134, 102))  # body
    d.add(_poly((186, 392), (326, 392), (340, 420), (172, 420)))  # foot
    d.add(_ellipse(256, 206, 72, 20))  # lid
    d.add(_circle(256, 178, 14))  # knob
    d.add(bezier((140, 300), (200, 330), (312, 330), (372, 300)), closed=False, fill=False)
    d.add(_circle(214, 270, 16))  # decoration dots
    d.add(_circle(298, 270, 16))
    return d


def _fish() -> _Drawing:
    d = _Drawing()
    d.add(_poly((360, 256), (466, 170), (480, 256), (466, 342)))  # tail
    d.add(_poly((170, 190), (230, 120), (320, 140), (330, 200)))  # dorsal fin
    d.add(_poly((200, 330), (240, 390), (290, 330)))  # belly fin
    d.add(_ellipse(244, 256, 150, 86))  # body
    d.add(bezier((150, 186), (176, 230), (176, 290), (150, 330)), closed=False, fill=False)
    for x in (240, 300):  # stripes, slightly overshooting the outline as drawn by hand
        y = 86 * np.sqrt(max(0.0, 1 - ((x - 244) / 150) ** 2))
        d.add(bezier((x, 256 - y - 2), (x + 18, 256), (x, 256 + y + 2)), closed=False,
              fill=False)
    d.add(_circle(132, 236, 15))  # eye
    d.add(_circle(128, 236, 6))
    d.add(bezier((96, 272), (110, 282), (124, 280)), closed=False, fill=False)  # mouth
    return d


def _car() -> _Drawing:
    d = _Drawing()
    d.add(_poly((64, 336), (64, 276), (150, 262), (204, 198), (336, 198), (388, 262),
                (452, 276), (452, 336)))  # body
    d.add(_poly((214, 212), (250, 212), (250, 262), (170, 262)))  # windows
    d.add(_poly((266, 212), (328, 212), (368, 262), (266, 262)))
    d.add(_poly((258, 276), (258, 330)), closed=False, fill=False)  # door line
    d.add(_ellipse(434, 292, 12, 9))  # head light
    d.add(_poly((64, 300), (96, 300), (96, 316), (64, 316)))  # tail light
    for cx in (150, 368):
        d.add(_circle(cx, 338, 44))
        d.add(_circle(cx, 338, 18))
    d.add(_poly((30, 402), (482, 402)), closed=False, fill=False)  # road
    return d


def _tree() -> _Drawing:
    d = _Drawing()
    d.add(_poly((232, 472), (240, 316), (272, 316), (282, 472)))  # trunk
    d.add(_circle(176, 262, 66))
    d.add(_circle(338, 262, 66))
    d.add(_circle(256, 200, 100))  # crown
    d.add(_circle(256, 300, 60))
    for cx, cy in ((210, 170), (300, 210), (240, 280), (180, 280), (330, 290)):
        d.add(_circle(cx, cy, 11))  # apples
    d.add(_circle(262, 400, 12))  # knot hole
    d.add(_poly((120, 472), (392, 472)), closed=False, fill=False)
    return d


def _person_bust() -> _Drawing:
    d = _Drawing()
    d.add(bezier((112, 480), (116, 380), (160, 340), (230, 330), n=60).tolist()
          + bezier((282, 330), (352, 340), (396, 380), (400, 480), n=60).tolist())  # torso
    d.add(_poly((232, 268), (280, 268), (282, 340), (230, 340)))  # neck
    d.add(_poly((208, 330), (256, 392), (304, 330)))  # collar V
    d.add(_ellipse(256, 196, 72, 88))  # face
    d.add(bezier((178, 222), (138, 40), (374, 40), (334, 222), n=90).tolist()
          + bezier((334, 222), (326, 150), (280, 126), (262, 140), n=40).tolist()
          + bezier((262, 140), (236, 120), (196, 146), (178, 222), n=40).tolist())  # hair
    for s in (-1, 1):
        d.add(_ellipse(256 + s * 28, 200, 13, 8))  # eyes
        d.add(_ellipse(256 + s * 28, 200, 4, 4))
        d.add(_ellipse(256 + s * 74, 206, 9, 18))  # ears
    d.add(bezier((236, 246), (250, 258), (262, 258), (276, 246)), closed=False, fill=False)
    d.add(_poly((256, 208), (250, 230), (260, 232)), closed=False, fill=False)
    d.add(_circle(256, 420, 10))  # button
    return d


_CLEAN = {
    "house": (_house, "a house with roof, door, windows, chimney and sun"),
    "cat_face": (_cat_face, "a cat's face with ears, eyes, nose, muzzle and whiskers"),
    "flower": (_flower, "a flower with seven petals, stem, leaves and pot"),
    "teapot": (_teapot, "a teapot with lid, knob, spout, handle and dots"),
    "fish": (_fish, "a striped fish with fins and tail"),
    "car": (_car, "a car with windows, wheels and lights"),
    "tree": (_tree, "a fruit tree with a scalloped crown and trunk"),
    "person_bust": (_person_bust, "a person's head and shoulders with hair and collar"),
}

#: Freehand variants: (clean drawing, seed).
_FREEHAND = {
    "house_freehand": ("house", 11),
    "cat_face_freehand": ("cat_face", 12),
    "flower_freehand": ("flower", 13),
    "car_freehand": ("car", 14),
}


# --- rendering ------------------------------------------------------------------------------
def _smooth_noise(rng: np.random.Generator, n: int, n_waves: int = 4, amplitude: float = 1.0,
                  min_period: float = 40.0, max_period: float = 260.0,
                  step: float = 1.5) -> np.ndarray:
    """A smooth random 1-D signal along a stroke (sum of sinusoids of arc length)."""
    s = np.arange(n) * step
    out = np.zeros(n)
    for _ in range(n_waves):
        period = rng.uniform(min_period, max_period)
        out += rng.uniform(0.4, 1.0) * np.sin(2 * np.pi * s / period + rng.uniform(0, 2 * np.pi))
    return amplitude * out / np.sqrt(n_waves / 2)


def _freehand(shape: _Shape, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray, list]:
    """Perturb one shape: wobble, width profile, gaps (closed) and overshoots (open)."""
    pts = _resample(shape.points, shape.closed)
    n = len(pts)
    tangent = np.gradient(pts, axis=0)
    tangent /= np.maximum(np.hypot(*tangent.T), 1e-9)[:, None]
    normal = np.stack([-tangent[:, 1], tangent[:, 0]], axis=1)
    wob = _smooth_noise(rng, n, amplitude=1.8)
    if shape.closed:  # keep the wobble periodic so the outline still closes
        ramp = np.minimum(np.arange(n), n - np.arange(n)) / max(n / 6, 1)
        wob = wob * np.minimum(ramp, 1.0) + wob[0] * (1 - np.minimum(ramp, 1.0))
    pts = pts + normal * wob[:, None]
    width = np.clip(shape.width * (1.0 + 0.45 * _smooth_noise(rng, n, amplitude=1.0)), 1.6, 5.5)
    gaps = []
    if shape.closed and n > 80 and rng.random() < 0.6:
        for _ in range(rng.integers(1, 3)):
            g = rng.uniform(1.0, 4.0)  # gap length in pixels
            start = int(rng.integers(0, n))
            gaps.append((start, max(1, int(round(g / 1.5)))))
    if not shape.closed:
        over = rng.uniform(2.0, 7.0, size=2)
        head = pts[0] - tangent[0] * np.linspace(over[0], 0, 4)[:, None]
        tail = pts[-1] + tangent[-1] * np.linspace(0, over[1], 4)[1:, None]
        pts = np.vstack([head[:-1], pts, tail])
        width = np.concatenate([np.full(3, width[0]), width, np.full(3, width[-1])])
    return pts, width, gaps


def _render(drawing: _Drawing, *, seed: int | None) -> np.ndarray:
    S = SIZE * _SS
    canvas = np.full((S, S), 255, np.uint8)
    rng = np.random.default_rng(seed) if seed is not None else None
    shift = 4  # cv2 fixed-point sub-pixel bits
    k = _SS * (1 << shift)
    for shape in drawing.shapes:
        if rng is None:
            pts = _resample(shape.points, shape.closed, step=1.0)
            width = np.full(len(pts), shape.width)
            gaps: list[tuple[int, int]] = []
        else:
            pts, width, gaps = _freehand(shape, rng)
        ipts = np.rint(pts * k).astype(np.int32)
        if shape.fill and shape.closed:
            cv2.fillPoly(canvas, [ipts], 255, cv2.LINE_AA, shift)
        keep = np.ones(len(pts), bool)
        for start, length in gaps:
            idx = (start + np.arange(length + 1)) % len(pts)
            keep[idx] = False
        n = len(pts)
        seg_count = n if shape.closed else n - 1
        for i in range(seg_count):
            j = (i + 1) % n
            if not (keep[i] and keep[j]):
                continue
            t = max(1, int(round(0.5 * (width[i] + width[j]) * _SS)))
            cv2.line(canvas, tuple(ipts[i]), tuple(ipts[j]), 0, t, cv2.LINE_AA, shift)
    small = cv2.resize(canvas, (SIZE, SIZE), interpolation=cv2.INTER_AREA)
    return small.astype(np.float32) / 255.0


# --- public API ---------------------------------------------------------------------------
def names() -> list[str]:
    """Names of the bundled sketches: clean drawings first, then freehand variants.

    Returns
    -------
    list of str
        The eight clean drawings, then the four ``*_freehand`` variants.

    Examples
    --------
    >>> len(names()), names()[-1]
    (12, 'car_freehand')
    """
    return list(_CLEAN) + list(_FREEHAND)


def describe_sample(name: str) -> str:
    """A one-line description of a bundled sketch.

    Parameters
    ----------
    name : str
        One of :func:`names`.

    Returns
    -------
    str
        What the drawing shows (and, for a freehand variant, its defects).

    Raises
    ------
    InputError
        An unknown name; the message lists the available ones.

    Examples
    --------
    >>> describe_sample("teapot")
    'a teapot with lid, knob, spout, handle and dots'
    >>> describe_sample("car_freehand")
    'freehand a car with windows, wheels and lights (wobble, width, gaps, overshoots)'
    """
    if name in _CLEAN:
        return _CLEAN[name][1]
    if name in _FREEHAND:
        return "freehand " + _CLEAN[_FREEHAND[name][0]][1] + " (wobble, width, gaps, overshoots)"
    raise InputError(f"sample {name!r}: unknown; available: {', '.join(names())}")


@lru_cache(maxsize=32)
def _load_cached(name: str) -> np.ndarray:
    if name in _CLEAN:
        img = _render(_CLEAN[name][0](), seed=None)
    elif name in _FREEHAND:
        base, seed = _FREEHAND[name]
        img = _render(_CLEAN[base][0](), seed=seed)
    else:
        raise InputError(f"sample {name!r}: unknown; available: {', '.join(names())}")
    img.setflags(write=False)
    return img


def load(name: str) -> np.ndarray:
    """A bundled sketch as a ``(512, 512) float32`` array in [0, 1], 1 = paper white.

    Drawn on first use and cached; every call returns a new, writable copy.

    Parameters
    ----------
    name : str
        One of :func:`names`.

    Returns
    -------
    (512, 512) ndarray of float32
        The sketch, anti-aliased black ink on white.

    Raises
    ------
    InputError
        An unknown name; the message lists the available ones.

    Examples
    --------
    >>> img = load("house")
    >>> img.shape, float(img.min()), float(img.max())
    ((512, 512), 0.0, 1.0)
    >>> load("boat")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    texsketch.errors.InputError: sample 'boat': unknown; available: house, cat_face, ...
    """
    return _load_cached(name).copy()
