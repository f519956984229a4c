"""Semantic plausibility (§4): are these the colours a person would pick for the parts.

The study's *semantic correctness* criterion, measured offline: every region's colour is
named by a **colour family** (:data:`COLOR_FAMILIES`, defined once by CIELCh ranges) and
compared with the families acceptable for it — hand labels, or the category knowledge
base's options for the part its geometry is matched to (the ``semantic`` planner's own
knowledge, :func:`texsketch.color.load_knowledge`). The score is the share of region area
whose family is acceptable: a purple cat scores low, an orange tabby high.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from typing import Any

import numpy as np
from numpy.typing import ArrayLike
from scipy import ndimage as ndi
from skimage.color import rgb2lab

from ..color import (
    OBJECT,
    ColorPlan,
    hex_to_rgb,
    hsl_to_rgb,
    infer_units,
    load_knowledge,
    match_parts,
    rgb_to_hsl,
)
from ..errors import InputError
from ..segmentation import Regions
from ._common import RegionsLike, _labels, _rgb01

__all__ = ["COLOR_FAMILIES", "color_family", "acceptable_families", "semantic_plausibility"]

#: The colour families and their CIELCh (D65) ranges, checked in this order: the first
#: whose ``L*``, ``C*`` and hue ``h°`` ranges (half-open, hue sectors may wrap) all hold.
COLOR_FAMILIES: tuple[tuple[str, tuple[float, float], tuple[float, float],
                            tuple[float, float]], ...] = (
    # name      L*             C*             h°
    ("black",  (0.0, 28.0),   (0.0, 15.0),   (0.0, 360.0)),
    ("white",  (88.0, 101.0), (0.0, 12.0),   (0.0, 360.0)),
    ("grey",   (0.0, 101.0),  (0.0, 12.0),   (0.0, 360.0)),
    ("blue",   (0.0, 101.0),  (75.0, 200.0), (300.0, 312.0)),  # sRGB blue sits at 306°
    ("pink",   (50.0, 101.0), (0.0, 200.0),  (330.0, 15.0)),
    ("red",    (0.0, 50.0),   (0.0, 200.0),  (350.0, 15.0)),
    ("purple", (0.0, 50.0),   (0.0, 200.0),  (300.0, 350.0)),
    ("purple", (0.0, 101.0),  (0.0, 200.0),  (300.0, 330.0)),
    ("pink",   (65.0, 101.0), (0.0, 50.0),   (15.0, 45.0)),
    ("red",    (0.0, 101.0),  (0.0, 200.0),  (15.0, 45.0)),
    ("cream",  (75.0, 101.0), (0.0, 40.0),   (45.0, 110.0)),
    ("orange", (55.0, 101.0), (40.0, 200.0), (45.0, 76.0)),
    ("yellow", (75.0, 101.0), (40.0, 200.0), (76.0, 106.0)),  # sRGB yellow: 103°
    ("yellow", (55.0, 75.0),  (55.0, 200.0), (76.0, 100.0)),
    ("brown",  (0.0, 101.0),  (0.0, 200.0),  (45.0, 100.0)),
    ("green",  (0.0, 101.0),  (0.0, 200.0),  (100.0, 190.0)),
    ("blue",   (0.0, 101.0),  (0.0, 200.0),  (190.0, 300.0)),
)
#: The family names, in a fixed order.
FAMILY_NAMES = tuple(dict.fromkeys(f[0] for f in COLOR_FAMILIES))


def _in_hue(h: float, lo: float, hi: float) -> bool:
    return lo <= h < hi if lo <= hi else (h >= lo or h < hi)


def _family_of_lab(lab: np.ndarray) -> str:
    L, a, b = (float(v) for v in lab)
    c = float(np.hypot(a, b))
    h = float(np.degrees(np.arctan2(b, a)) % 360.0)
    for name, (l0, l1), (c0, c1), (h0, h1) in COLOR_FAMILIES:
        if l0 <= L < l1 and c0 <= c < c1 and _in_hue(h, h0, h1):
            return name
    return "grey"  # not reached: the last sectors cover every hue


def color_family(color: str | ArrayLike) -> str:
    """The colour family of a colour (:data:`COLOR_FAMILIES`).

    Parameters
    ----------
    color : str or array_like
        ``"#rrggbb"`` or RGB in [0, 1].

    Returns
    -------
    str
        One of ``black``, ``white``, ``grey``, ``pink``, ``red``, ``purple``, ``cream``,
        ``orange``, ``yellow``, ``brown``, ``green``, ``blue``.

    Examples
    --------
    >>> [color_family(c) for c in ("#ee8a2a", "#7b4ea0", "#2a2a2a", "#efe0bc", "#8b5a2b")]
    ['orange', 'purple', 'black', 'cream', 'brown']
    """
    rgb = np.asarray(hex_to_rgb(color) if isinstance(color, str) else color, float)
    if rgb.shape != (3,) or not np.isfinite(rgb).all():
        raise InputError(f"color: expected '#rrggbb' or 3 RGB values, got {color!r}")
    lab = rgb2lab(np.clip(rgb, 0.0, 1.0).reshape(1, 1, 3))[0, 0]
    return _family_of_lab(lab)


def _option_families(code: str, spread: float) -> set[str]:
    """The families of an option's colour and of its shades (HSL lightness ± spread)."""
    h, s, l = (float(v) for v in rgb_to_hsl(hex_to_rgb(code)))
    out = set()
    for d in (0.0, -spread, spread) if spread else (0.0,):
        rgb = hsl_to_rgb(h, s, float(np.clip(l + d, 0.0, 1.0)))
        out.add(color_family(np.asarray(rgb, float)))
    return out


def acceptable_families(regions: Regions, category: str, *, knowledge: str | None = None,
                        spread: float = 0.16, gap: int = 3) -> dict[int, set[str]]:
    """Colour families acceptable for each region, from the category knowledge base.

    Each region's geometric role is matched to a part of the category as the ``semantic``
    planner does (:func:`texsketch.color.match_parts`); its acceptable families are those
    of the part's colour options (``object``: the object's options) and of their shades (HSL
    lightness ± ``spread``: a darker orange ear is still an orange cat's ear). A region
    no part matches accepts any family of the category's options.

    Parameters
    ----------
    regions : Regions
        The partition (of the input sketch).
    category : str
        What the sketch shows, any name the knowledge base resolves (``"cats"``).
    knowledge : str, optional
        A user knowledge file merged over the shipped one.
    spread : float
        HSL lightness offset of the shades also accepted; 0 = the options only.
    gap : int
        Adjacency gap of :meth:`Regions.adjacency`, px.

    Returns
    -------
    dict
        ``{region_id: set of family names}``.

    Raises
    ------
    InputError
        A category the knowledge base does not know.

    Examples
    --------
    >>> import numpy as np
    >>> from texsketch.segmentation import Regions
    >>> lab = np.zeros((40, 40), np.int32); lab[4:36, 4:36] = 1
    >>> fams = acceptable_families(Regions.from_labels(lab), "cat")
    >>> sorted(fams[1])  # doctest: +NORMALIZE_WHITESPACE
    ['black', 'brown', 'cream', 'grey', 'orange', 'white']
    """
    kb = load_knowledge(knowledge)
    found = kb.find(category)
    if found is None:
        raise InputError(f"category: {category!r} is not in the knowledge base")
    cat = found[0]
    units = infer_units(regions, regions.adjacency(gap=gap))
    matches = match_parts(units, cat)

    def fams(options: Iterable[str]) -> set[str]:
        out: set[str] = set()
        for o in options:
            for c in (cat.colors if o == OBJECT else [o]):
                out |= _option_families(kb.hex(c), spread)
        return out

    everything = fams(list(cat.colors) + [o for p in cat.parts.values() for o in p.colors])
    out: dict[int, set[str]] = {}
    for k, u in enumerate(units):
        acc = fams(cat.parts[matches[k].part].colors) if k in matches else everything
        for i in u.ids:
            out[i] = acc
    return out


def _region_colors(colors: ColorPlan | ArrayLike, labels: np.ndarray) -> dict[int, np.ndarray]:
    """Each region's colour as CIE Lab: the plan's, or the median of an image's interior."""
    if isinstance(colors, ColorPlan):
        return {c.region_id: rgb2lab(np.asarray(c.rgb, float).reshape(1, 1, 3))[0, 0]
                for c in colors}
    img = _rgb01(colors, "image")
    if img.shape[:2] != labels.shape:
        raise InputError(f"image: shape {img.shape[:2]} does not match the regions "
                         f"{labels.shape}")
    lab = rgb2lab(img)
    out = {}
    for i in np.unique(labels[labels > 0]).tolist():
        m = labels == i
        core = ndi.binary_erosion(m, iterations=2)
        px = lab[core if core.sum() >= 10 else m]
        out[int(i)] = np.median(px, axis=0)
    return out


def semantic_plausibility(colors: ColorPlan | ArrayLike, regions: RegionsLike,
                          labels: Mapping[int, Iterable[str]] | None = None, *,
                          category: str | None = None, knowledge: str | None = None,
                          spread: float = 0.16, details: bool = False) -> Any:
    """The share of region area whose colour family is acceptable for the region.

    Parameters
    ----------
    colors : ColorPlan or (H, W, 3) array_like
        A colour plan, or an output image (each region's colour is the median CIE Lab of
        its interior, 2 px in from its outline, so lines and texture weigh little).
    regions : Regions or (H, W) array_like of int
        The partition (0 = no region).
    labels : mapping, optional
        Hand labels ``{region_id: acceptable families}`` (names of
        :data:`COLOR_FAMILIES`); regions not listed are not scored.
    category : str, optional
        Without ``labels``: the category whose knowledge gives the acceptable families
        (:func:`acceptable_families`; needs a :class:`Regions`).
    knowledge : str, optional
        A user knowledge file merged over the shipped one.
    spread : float
        With ``category``: HSL lightness offset of the option shades also accepted.
    details : bool
        Also return the per-region table.

    Returns
    -------
    float or (float, list of dict)
        The area-weighted share in [0, 1] (NaN when no region is scored); with
        ``details``, also ``{region, area, family, acceptable, ok}`` per scored region.

    Raises
    ------
    InputError
        Neither ``labels`` nor ``category``, an unknown family or category, an image
        whose shape differs from the label map.

    Examples
    --------
    >>> import numpy as np
    >>> from texsketch.color import ColorPlan, RegionColor
    >>> lab = np.zeros((10, 10), np.int32); lab[:, :6] = 1; lab[:, 6:] = 2
    >>> orange_cat = ColorPlan((RegionColor(1, 28.0, 0.7, 0.55), RegionColor(2, 0, 0, .15)))
    >>> purple_cat = ColorPlan((RegionColor(1, 280.0, 0.5, 0.5), RegionColor(2, 0, 0, .15)))
    >>> fur = {1: {"orange", "grey", "black", "white", "brown", "cream"}, 2: {"black"}}
    >>> semantic_plausibility(orange_cat, lab, fur), semantic_plausibility(purple_cat, lab, fur)
    (1.0, 0.4)
    """
    lab_map = np.asarray(getattr(regions, "labels", regions))
    lab_map = _labels(regions, lab_map.shape)
    if labels is None:
        if category is None:
            raise InputError("semantic_plausibility: give labels or a category")
        if not isinstance(regions, Regions):
            raise InputError("regions: a category needs a texsketch Regions, not a label map")
        accept = acceptable_families(regions, category, knowledge=knowledge, spread=spread)
    else:
        accept = {}
        for rid, fam in labels.items():
            fam = {fam} if isinstance(fam, str) else set(fam)
            bad = fam - set(FAMILY_NAMES)
            if bad:
                raise InputError(f"labels[{rid}]: unknown colour family {sorted(bad)[0]!r}; "
                                 f"valid: {', '.join(FAMILY_NAMES)}")
            accept[int(rid)] = fam
    cols = _region_colors(colors, lab_map)
    areas = np.bincount(lab_map.ravel(), minlength=int(lab_map.max()) + 1)
    rows: list[dict[str, Any]] = []
    for rid, fam in sorted(accept.items()):
        if rid not in cols or rid >= len(areas) or areas[rid] == 0:
            continue
        got = _family_of_lab(cols[rid])
        rows.append({"region": rid, "area": int(areas[rid]), "family": got,
                     "acceptable": sorted(fam), "ok": got in fam})
    total = sum(r["area"] for r in rows)
    score = float(sum(r["area"] for r in rows if r["ok"]) / total) if total else float("nan")
    return (score, rows) if details else score
