"""The offline semantic planner (``method="semantic"``, the default).

1. **Category.** The ``category`` hint (``--category``, the file or folder name, a
   dataset's class) is looked up in the knowledge base (:func:`load_knowledge`: names,
   synonyms, plurals, compounds).
2. **Roles.** The regions' containment and adjacency tree and their shapes give each
   region geometric tags (:mod:`texsketch.color._roles`: the main body, pairs, what lies
   inside a pair member, rings of petals, long parts, an isolated shape high up, pieces
   of one part), which are matched to the category's parts (``roles`` of the knowledge
   base).
3. **Colours.** The seed draws the object's colour and each part's colour by weight
   (``object`` = the object's colour), so variants stay diverse and never implausible;
   every region of a part — the pieces of a window, the spokes of a wheel, a pair of
   eyes — takes the same colour.
4. **Contrast.** Parts are coloured largest first; a part whose drawn colour is within
   ``contrast`` (CIEDE2000) of an already coloured neighbour of another part takes a
   near shade of it (lightness ± 0.08, ± 0.16), else another of its options, else a
   deeper shade (± 0.24, down to − 0.48; a near-neutral colour keeps its chroma, so a
   shaded white is grey, and then tries greys), else the nearest
   colour of the heuristic planner's grid within 20° of its hue, so the heuristic's
   guarantees hold: adjacent ΔE00 ≥ ``contrast``, lightness ≤ ``lightness[1]``; the
   paper counts as every region's neighbour (ΔE00 ≥ ``contrast`` to white too: no
   paper-white regions, a white cat is drawn light grey).
5. **Fallback.** A region no part matches is a sun if it is an isolated round shape high
   up and the ground if it is a wide strip at the bottom (:data:`GENERIC_PRIORS`), else it
   takes the object's colour (a shade of it next to the same colour), or another of the
   category's own colours; with no known category, the sun and the ground are all
   that is coloured from knowledge, and everything else is coloured by the harmony planner
   (``heuristic``, with the choices above fixed), the rationale saying so and the
   object named by its geometric role (``"main body"``, ``"one of a pair"``).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from ..seeds import check_seed
from ._contrast import hsl_to_lab, min_delta_e
from ._convert import hex_to_rgb, rgb_to_hsl
from ._heuristic import _grid, _hue_distance, _id_list, plan_heuristic, processing_order
from ._knowledge import OBJECT, Category, KnowledgeBase, load_knowledge
from ._plan import ColorPlan, RegionColor
from ._roles import Unit, infer_units, match_parts
from ._settings import HeuristicSettings, SemanticSettings

if TYPE_CHECKING:  # annotations only: the color stage needs no segmenter at run time
    from ..segmentation import Regions

__all__ = ["plan_semantic", "GENERIC_PRIORS", "DARKEST", "PAPER_LAB"]

HSL = tuple[float, float, float]

#: Lightest-dark bound: a drawn colour's HSL lightness is kept ≥ this (black is not 0).
DARKEST = 0.08
#: CIE Lab of the paper (white), which every region must contrast with like a neighbour.
PAPER_LAB = hsl_to_lab(np.array([0.0, 0.0, 1.0]))
#: Scene roles an unknown category still colours: tag → (object name, colour options).
GENERIC_PRIORS: dict[str, tuple[str, dict[str, float]]] = {
    "sky": ("sun", {"yellow": 3.0, "golden yellow": 2.0, "orange": 1.0}),
    "ground": ("ground", {"grass green": 3.0, "sand": 1.0}),
}
#: HSL chroma below which a colour is near-neutral (white, greys, black): its shades keep
#: the chroma, and greys are tried before the harmony grid's colours.
NEUTRAL_CHROMA = 0.1
#: Greys (HSL lightness) tried for a near-neutral colour when no shade of it contrasts.
_GREYS = (0.82, 0.7, 0.58, 0.46, 0.34, 0.22)
#: Lightness offsets tried when a drawn colour is too close to a neighbour: near shades
#: of it, then the part's other options (and their near shades), then deeper shades.
_NEAR = (0.0, -0.08, 0.08, -0.16, 0.16)
_DEEP = (-0.24, 0.24, -0.32, -0.40, -0.48)


def _hsl(code: str) -> HSL:
    h, s, l = (float(v) for v in rgb_to_hsl(hex_to_rgb(code)))
    return h, s, l


def _prior_fits(tag: str, unit: Unit) -> bool:
    """A generic prior's role: ``ground`` as tagged; ``sky`` (a sun) only if round."""
    return tag in unit.tags and (tag != "sky" or "round" in unit.tags)


def _draw(options: Mapping[str, float], rng: np.random.Generator) -> str:
    names = list(options)
    w = np.array([options[n] for n in names], float)
    return names[int(rng.choice(len(names), p=w / w.sum()))]


def _clamp(hsl: HSL, lightness: tuple[float, float]) -> HSL:
    h, s, l = hsl
    return (h % 360.0, float(np.clip(s, 0.0, 1.0)),
            float(np.clip(l, min(DARKEST, lightness[0]), lightness[1])))


def _shade(hsl: HSL, d: float, lightness: tuple[float, float] = (0.0, 1.0)) -> HSL:
    """``hsl`` with lightness ``+ d`` (inside ``lightness``); a darkened yellow turns
    golden, not olive.

    The HSL chroma ``s·(1 − |2l − 1|)`` never grows: at a fixed S, darkening a light
    colour makes it vivid (a shaded cream turned gold, a shaded peach orange). A
    near-neutral colour (chroma below :data:`NEUTRAL_CHROMA`) keeps its chroma, so a
    shaded white is a grey, not a beige. The chroma is held at the lightness the colour
    gets after clamping (a white clamped to 0.8 at the S of 0.99 was a saturated yellow).
    """
    h, s, l = hsl
    if d < 0 and 38.0 <= h <= 70.0:
        h -= 60.0 * abs(d)
    chroma = s * (1.0 - abs(2.0 * l - 1.0))
    nl = float(np.clip(l + d, min(DARKEST, lightness[0]), lightness[1]))
    held = chroma / max(1.0 - abs(2.0 * nl - 1.0), 1e-6)
    s = min(1.0, held) if chroma < NEUTRAL_CHROMA else min(s, held)
    return h, s, nl


def _candidates(base: HSL, others: list[HSL], lightness: tuple[float, float],
                extra: list[HSL] | None = None) -> tuple[list[HSL], list[str]]:
    """Colours to try in order, and what each is (``""`` = the drawn colour)."""
    out: list[HSL] = []
    what: list[str] = []

    def add(hsl: HSL, d: float, label: str) -> None:
        c = _clamp(_shade(hsl, d, lightness), lightness)
        if c not in out:
            out.append(c)
            what.append(label)

    for d in _NEAR:
        add(base, d, "" if d == 0 else "a shade of it")
    for o in others:
        for d in _NEAR[:3]:
            add(o, d, "another of its options")
    for d in _DEEP:
        add(base, d, "a shade of it")
    for o in others:
        for d in _DEEP:
            add(o, d, "a shade of another of its options")
    for o in extra or []:
        for d in _NEAR[:3]:
            add(o, d, "another colour of the category")
    if base[1] * (1.0 - abs(2.0 * base[2] - 1.0)) < NEUTRAL_CHROMA:
        for g in _GREYS:  # a black eye beside a black pupil: a grey, not the grid's red
            add((base[0], 0.0, g), 0.0, "a grey (no shade of the neutral colour contrasts)")
    return out, what


@dataclasses.dataclass
class _Group:
    """Regions that take one colour: a part (or one unmatched unit)."""

    ids: list[int]
    name: str          # identified object
    options: dict[str, float]
    why: str           # role and confidence
    source: str = "semantic"
    drawn: str = ""
    stripe: dict[str, float] | None = None
    extra: dict[str, float] = dataclasses.field(default_factory=dict)  # tried after options
    alternate: list[int] = dataclasses.field(default_factory=list)


def _stripes(unit: Unit, regions: Regions) -> list[int]:
    """Every other piece of a unit of ≥ 3 pieces in a row, left to right or top down.

    In a row: the principal variances of the pieces' centroids are at least 4 : 1.
    """
    if len(unit.ids) < 3:
        return []
    cs = {i: regions[i].centroid for i in unit.ids}
    pts = np.array(list(cs.values()))
    ev = np.sort(np.linalg.eigvalsh(np.cov(pts.T)))
    if ev[1] < 4.0 * max(ev[0], 1e-9):  # not in a row: a ring of spokes, a grid of panes
        return []
    axis = 1 if unit.width >= unit.height else 0
    ordered = sorted(unit.ids, key=lambda i: cs[i][axis])
    return ordered[1::2]


#: Names of the geometric roles for regions no category part names, most telling first.
_ROLE_NAMES = (("main", "main body"), ("sky", "isolated shape high up"),
               ("ground", "ground strip"), ("ring", "one of a ring"),
               ("ring_center", "centre of a ring"), ("pair", "one of a pair"),
               ("piece", "piece of a part"), ("base", "base"), ("long", "long part"),
               ("nested", "inside a part"), ("inside", "inside the body"),
               ("top", "top part"), ("bottom", "bottom part"), ("side", "side part"))


def _generic_role(unit: Unit | None) -> str:
    """A region's geometric role in words (the colour table's object column)."""
    for tag, name in _ROLE_NAMES:
        if unit is not None and tag in unit.tags:
            return name
    return "region"


def plan_semantic(
    regions: Regions,
    *,
    seed: int = 0,
    knowledge: str | None = SemanticSettings.knowledge,
    exclude: Mapping[int, RegionColor] | None = None,
    **heuristic_options: Any,
) -> ColorPlan:
    """Plan colours from the category's knowledge; see the module docstring.

    Parameters
    ----------
    regions : Regions
        The partition to colour.
    seed : int
        Seeds every draw (``numpy.random.SeedSequence``); the same seed gives the same
        plan.
    knowledge : str or path-like, optional
        A user knowledge file merged over the shipped one (:func:`load_knowledge`).
    exclude : dict, optional
        ``{region_id: RegionColor}`` already fixed (kept; they constrain neighbours).
    **heuristic_options
        Settings of :class:`HeuristicSettings` (``category``, ``contrast``,
        ``lightness``, ``gap``, ...): the category hint, the guarantees kept and the
        harmony fallback's palette.

    Returns
    -------
    ColorPlan
        ``method="semantic"``; each colour's ``identified_object`` names the category's
        part (``"cat ear"``) and its ``rationale`` the role, its confidence and the
        option drawn; ``params`` records the category and how it was found, the matched
        parts and any contrast bound not met. Regions coloured by the harmony fallback
        have ``source="heuristic"``.

    Examples
    --------
    >>> import numpy as np
    >>> from texsketch.segmentation import Regions
    >>> lab = np.zeros((40, 40), np.int32); lab[4:36, 4:36] = 1
    >>> lab[10:16, 10:16] = 2; lab[10:16, 24:30] = 3
    >>> plan = plan_semantic(Regions.from_labels(lab), category="cat", seed=0)
    >>> [(c.region_id, c.identified_object) for c in plan]
    [(1, 'cat body'), (2, 'cat eye'), (3, 'cat eye')]
    >>> plan[2].hex == plan[3].hex  # one part, one colour
    True
    """
    cfg = SemanticSettings(knowledge=knowledge)
    h = HeuristicSettings.from_options(**heuristic_options)
    seed = check_seed(seed)
    kb = load_knowledge(cfg.knowledge)
    found = kb.find(h.category) if h.category else None
    graph = regions.adjacency(gap=h.gap)
    order = processing_order(regions)
    rank = {r: k for k, r in enumerate(order)}
    units = infer_units(regions, graph)
    fixed = dict(exclude or {})
    ss = np.random.SeedSequence(seed)
    obj_rng, part_rng, jitter_rng = (np.random.default_rng(s) for s in ss.spawn(3))
    obj_name = ""
    if found is not None:
        obj_name = _draw(found[0].colors, obj_rng)
        groups = _part_groups(found[0], units, regions, rank)
    else:
        groups = _generic_groups(units, rank)
    groups = [g for g in groups if not set(g.ids) & set(fixed)]
    groups.sort(key=lambda g: rank[g.ids[0]])
    paint = _Painter(kb, h, graph, obj_name, part_rng, jitter_rng,
                     assigned={r: (c.hsl, hsl_to_lab(np.array(c.hsl))) for r, c in fixed.items()},
                     grid=_grid(h.saturation, h.lightness))
    for g in groups:
        paint.group(g)
    out, violations = paint.out, paint.violations
    rest = [r for r in order if r not in {**fixed, **out}]
    fallback = ""
    if rest:
        fallback = ("category not in the knowledge base" if h.category and found is None
                    else "no category given" if not h.category else "")
        hp = _harmony_rest(regions, units, rest, exclude={**fixed, **out}, seed=seed, h=h,
                           known=found is not None, fallback=fallback, out=out)
        violations += hp.params.get("contrast_violations", [])
    out.update(fixed)
    colors = tuple(out[r] for r in order if r in out)
    params: dict[str, Any] = {
        "seed": int(seed),
        "category": h.category,
        "category_match": found[1] if found else None,
        "category_known": found[0].name if found else None,
        "object_color": obj_name or None,
        "knowledge": list(kb.sources[-1:]) if cfg.knowledge else None,
        "parts": {g.name: {"regions": sorted(g.ids), "color": paint.drawn_parts.get(g.name)}
                  for g in groups},
        "fallback": fallback or None,
        "fallback_regions": rest,
        "contrast": h.contrast,
        "lightness": list(h.lightness),
        "gap": h.gap,
        "contrast_violations": violations,
    }
    return ColorPlan(colors=colors, method="semantic", params=params)


def _part_groups(cat: Category, units: list[Unit], regions: Regions,
                 rank: Mapping[int, int]) -> list[_Group]:
    """The groups of a known category: one per matched part (its stripes apart), the
    scene's generic priors, and a group per unmatched unit (a colour of the category).
    """
    matches = match_parts(units, cat)
    groups: list[_Group] = []
    by_part: dict[str, list[int]] = {}
    for k, pm in matches.items():
        by_part.setdefault(pm.part, []).append(k)
    for pname, ks in by_part.items():
        part = cat.parts[pname]
        ids = sorted({i for k in ks for i in units[k].ids}, key=rank.__getitem__)
        # distinct roles in unit order, the surest first (a set's order of strings
        # changed with the hash seed from run to run)
        roles = sorted(dict.fromkeys((matches[k].role, matches[k].confidence) for k in ks),
                       key=lambda rc: -rc[1])
        why = ", ".join(f"role {r} ({c:.2f})" for r, c in roles[:2])
        g = _Group(ids, f"{cat.name} {pname}", dict(part.colors), why)
        if "stripe" in cat.parts and pname != "stripe":
            alt = [i for k in ks for i in _stripes(units[k], regions)]
            if alt:
                g.alternate, g.stripe = alt, dict(cat.parts["stripe"].colors)
        groups.append(g)
    palette = dict(cat.colors)
    for p in cat.parts.values():
        for c, w in p.colors.items():
            if c != OBJECT:
                palette[c] = palette.get(c, 0.0) + 0.5 * w
    for k, u in enumerate(units):
        prior = next((t for t in GENERIC_PRIORS if _prior_fits(t, u)), None)
        if k not in matches and prior is not None:  # the scene around the object
            name, opts = GENERIC_PRIORS[prior]
            groups.append(_Group(sorted(u.ids, key=rank.__getitem__), name, dict(opts),
                                 f"no part's role fits; generic prior: role {prior} "
                                 f"({u.tags[prior]:.2f})"))
        elif k not in matches:  # a shade of the object, else a colour of the category
            groups.append(_Group(sorted(u.ids, key=rank.__getitem__),
                                 f"{cat.name} (unmatched region)", {OBJECT: 1.0},
                                 "no part's role fits; the object's colour or another "
                                 "of the category's", extra=palette))
    return groups


def _generic_groups(units: list[Unit], rank: Mapping[int, int]) -> list[_Group]:
    """Without a known category: a group for each unit a generic prior fits."""
    groups = []
    for u in units:
        for tag, (name, opts) in GENERIC_PRIORS.items():
            if _prior_fits(tag, u):
                groups.append(_Group(sorted(u.ids, key=rank.__getitem__), name,
                                     dict(opts), f"generic prior: role {tag} "
                                     f"({u.tags[tag]:.2f})"))
                break
    return groups


@dataclasses.dataclass
class _Painter:
    """Colours the groups in order: each drawn from its options, kept off the paper and
    its coloured neighbours by the contrast bound (else the nearest grid colour that
    is), with its rationale.
    """

    kb: KnowledgeBase
    h: HeuristicSettings
    graph: Mapping[int, Any]
    obj_name: str
    part_rng: np.random.Generator
    jitter_rng: np.random.Generator
    assigned: dict[int, tuple[HSL, NDArray[np.float64]]]
    grid: tuple[NDArray[np.float64], NDArray[np.float64]]
    out: dict[int, RegionColor] = dataclasses.field(default_factory=dict)
    violations: list[list[int]] = dataclasses.field(default_factory=list)
    drawn_parts: dict[str, str] = dataclasses.field(default_factory=dict)

    def resolve(self, name: str) -> str:
        return self.obj_name if name == OBJECT else name

    def group(self, g: _Group) -> None:
        """Colour a group: its main pieces, then its stripes (their own draw)."""
        g.drawn = _draw(g.options, self.part_rng)
        main_ids = [i for i in g.ids if i not in g.alternate]
        for ids, opts, drawn in ((main_ids, g.options, g.drawn),
                                 (g.alternate, g.stripe or {}, "")):
            if not ids:
                continue
            if not drawn:  # the stripes of a two-tone part
                drawn = _draw(opts, self.part_rng)
            self.piece(g, ids, opts, drawn, stripes=ids is g.alternate, main_ids=main_ids)

    def piece(self, g: _Group, ids: list[int], opts: dict[str, float], drawn: str, *,
              stripes: bool, main_ids: list[int]) -> None:
        kb, h = self.kb, self.h
        pick = self.resolve(drawn)
        base = _hsl(kb.hex(pick))
        jit = (base[0], base[1] * float(self.jitter_rng.uniform(0.92, 1.08)),
               base[2] + float(self.jitter_rng.uniform(-0.03, 0.03)))
        others = [_hsl(kb.hex(self.resolve(o))) for o in sorted(
            opts, key=lambda o: -opts[o]) if self.resolve(o) != pick]
        extra = [_hsl(kb.hex(o)) for o in sorted(g.extra, key=lambda o: -g.extra[o])
                 if o != pick] if not stripes else []
        cands, what = _candidates(_clamp(jit, h.lightness), others, h.lightness, extra)
        # the stripes of a two-tone part contrast with its other pieces too
        own = set(g.ids) - (set(main_ids) if stripes else set())
        neigh = sorted({n for m in ids for n in self.graph[m]} - own)
        colored = [n for n in neigh if n in self.assigned]
        # the paper counts as a neighbour: a white cat is drawn off-white, not blank
        nlab = np.array([PAPER_LAB, *(self.assigned[n][1] for n in colored)]).reshape(-1, 3)
        hsl, lab, dmin, note = self.choose(cands, what, nlab, ids)
        total = sum(opts.values())
        parts = [g.why, f"{drawn!r}" + (f" = the object's {self.obj_name!r}"
                                        if drawn == OBJECT else "")
                 + f" ({kb.hex(pick)}, weight {opts[drawn]:g} of {total:g})"]
        if note:
            parts.append(note)
        if stripes:
            parts.append("stripes: every other piece")
        parts.append(f"ΔE00 ≥ {dmin:.1f} to the paper and neighbour(s) {colored}"
                     if colored else f"ΔE00 {dmin:.1f} to the paper")
        if len(ids) > 1:
            parts.append(f"one part: regions {_id_list(ids)}")
        self.drawn_parts.setdefault(g.name, pick)
        for m in ids:
            self.assigned[m] = (hsl, lab)
            self.out[m] = RegionColor(region_id=m, h=float(hsl[0]) % 360.0, s=float(hsl[1]),
                                      l=float(hsl[2]), identified_object=g.name,
                                      palette_concept=f"knowledge: {pick}",
                                      rationale="; ".join(parts), source=g.source)

    def choose(self, cands: list[HSL], what: list[str], nlab: NDArray[np.float64],
               ids: list[int]) -> tuple[HSL, NDArray[np.float64], float, str]:
        """The first candidate meeting the contrast bound against ``nlab``, else the grid
        colour nearest the first candidate's lightness (near its hue when one is) that
        does, else the grid's best (a violation); with a note when not the drawn one.
        """
        h = self.h
        d = min_delta_e(hsl_to_lab(np.array(cands)), nlab)
        ok = np.flatnonzero(d >= h.contrast)
        if ok.size:
            k = int(ok[0])
            note = (f"{what[k]} (the drawn colour was too close to the paper or a "
                    "neighbour)") if what[k] else ""
            return cands[k], hsl_to_lab(np.array(cands[k])), float(d[k]), note
        grid_hsl, grid_lab = self.grid
        dgrid = min_delta_e(grid_lab, nlab)
        near = (dgrid >= h.contrast) & (_hue_distance(grid_hsl[:, 0], cands[0][0]) <= 20.0)
        pool = np.flatnonzero(near) if near.any() else np.flatnonzero(dgrid >= h.contrast)
        if pool.size:
            k = int(pool[np.argmin(np.abs(grid_hsl[pool, 2] - cands[0][2]))])
            note = "the nearest grid colour meeting the contrast bound"
        else:
            k = int(np.argmax(dgrid))
            note = "the best available grid colour (contrast bound not met)"
            self.violations.append(sorted(ids))
        gh, gs, gl = (float(v) for v in grid_hsl[k])
        return (gh, gs, gl), grid_lab[k], float(dgrid[k]), note


def _harmony_rest(regions: Regions, units: list[Unit], rest: list[int], *,
                  exclude: dict[int, RegionColor], seed: int, h: HeuristicSettings,
                  known: bool, fallback: str, out: dict[int, RegionColor]) -> ColorPlan:
    """Colour the regions ``rest`` no group took with the harmony planner, into ``out``
    (named by their geometric role); returns its plan.
    """
    # an unknown category may still be a colour word of the heuristic's lexicon
    hp = plan_heuristic(regions, seed=seed, exclude=exclude,
                        **{**h.params, "category": None if known else h.category})
    unit_of = {i: u for u in units for i in u.ids}
    for rc in hp:
        if rc.region_id in rest:
            why = f"semantic: {fallback or 'no part matched'}; harmony fallback"
            obj = rc.identified_object  # a lexicon hint's name is kept
            if obj.startswith("region "):
                obj = _generic_role(unit_of.get(rc.region_id))
            out[rc.region_id] = dataclasses.replace(
                rc, identified_object=obj, rationale=f"{why}; {rc.rationale}")
    return hp
