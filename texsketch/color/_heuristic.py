"""The offline color planner (``method="heuristic"``, the default).

1. **Palette.** From the seed: a harmony scheme (analogous, complementary,
   split-complementary, triadic, tetradic) and a base hue — the category color's hue when a
   ``category`` hint matches the lexicon — give 2–4 anchor hues; each anchor gets ``tones``
   saturation/lightness variants inside the illustration ranges. Or one of the curated
   palettes of ``texsketch/data/palettes.json`` (not drawn when a category sets the hue),
   each color with ``tones`` lightness variants.
2. **Order.** Regions are processed largest first (ties: smaller id first).
3. **Similar regions share.** Regions of similar size and shape (area ratio, eccentricity,
   solidity, extent) that are not adjacent to each other form a group with one color
   (a pair of eyes, the wheels of a car, a row of windows).
4. **Contrast on the adjacency graph.** Each group takes the least-used palette color whose
   CIEDE2000 difference to every already-colored neighbour is at least ``contrast``; when no
   palette color qualifies, the nearest qualifying color on a fine grid of the illustration
   ranges (hues near the palette's anchors first, then any hue).
5. **Paper.** Lightness never leaves ``lightness`` (default at most 0.80), so no region is
   paper white.
"""

from __future__ import annotations

import bisect
import json
from collections import deque
from collections.abc import Iterable, Mapping, Sequence
from functools import cached_property, lru_cache
from importlib import resources
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import InputError
from ..seeds import check_seed
from ._contrast import MinDeltaE, hsl_to_lab, min_delta_e
from ._convert import hex_to_rgb, rgb_to_hsl
from ._lexicon import lookup_category
from ._plan import ColorPlan, RegionColor
from ._settings import DELTA_E_MIN, LIGHTNESS_RANGE, SATURATION_RANGE, HeuristicSettings

if TYPE_CHECKING:  # annotations only: the color stage needs no segmenter at run time
    from ..segmentation import Region, Regions

_D = HeuristicSettings

#: ``(h, s, l)``: hue in degrees, saturation and lightness in [0, 1].
HSL = tuple[float, float, float]

__all__ = [
    "SCHEMES",
    "DELTA_E_MIN",
    "SATURATION_RANGE",
    "LIGHTNESS_RANGE",
    "plan_heuristic",
    "make_palette",
    "processing_order",
    "similar_groups",
    "shape_iou",
    "curated_palettes",
]

#: Harmony schemes: hue offsets (degrees) of the anchors from the base hue.
SCHEMES = {
    "analogous": (0.0, 30.0, -30.0),
    "complementary": (0.0, 180.0),
    "split-complementary": (0.0, 150.0, 210.0),
    "triadic": (0.0, 120.0, 240.0),
    "tetradic": (0.0, 90.0, 180.0, 270.0),
}


def processing_order(regions: Regions) -> list[int]:
    """Region ids largest first; ties broken by the smaller id.

    >>> import numpy as np
    >>> from texsketch.segmentation import Regions
    >>> lab = np.array([[1, 2, 2], [3, 3, 3]], np.int32)
    >>> processing_order(Regions.from_labels(lab))
    [3, 2, 1]
    """
    return [r.id for r in sorted(regions, key=lambda r: (-r.area, r.id))]


@lru_cache(maxsize=1)
def curated_palettes() -> dict[str, tuple[str, ...]]:
    """The curated palettes of ``texsketch/data/palettes.json``: ``{name: hex colors}``.

    >>> sorted(curated_palettes())[:3]
    ['autumn', 'candy', 'desert']
    """
    text = resources.files("texsketch").joinpath("data/palettes.json").read_text("utf-8")
    return {k: tuple(v) for k, v in json.loads(text)["palettes"].items()}


def _check_scheme(scheme: object) -> None:
    if scheme is None or scheme in SCHEMES or scheme == "curated":
        return
    if isinstance(scheme, str) and scheme.startswith("curated:"):
        if scheme[len("curated:"):] in curated_palettes():
            return
        raise InputError(
            f"scheme: unknown curated palette {scheme!r}; valid: "
            + ", ".join(f"curated:{n}" for n in curated_palettes())
        )
    raise InputError(
        f"scheme: unknown harmony {scheme!r}; valid: {', '.join(SCHEMES)}, curated, "
        "curated:NAME"
    )


def make_palette(
    rng: np.random.Generator,
    *,
    scheme: str | None = None,
    base_hue: float | None = None,
    tones: int = _D.tones,
    saturation: tuple[float, float] = SATURATION_RANGE,
    lightness: tuple[float, float] = LIGHTNESS_RANGE,
) -> tuple[str, float, list[HSL]]:
    """A harmonious palette.

    Parameters
    ----------
    rng : numpy.random.Generator
        Draws the scheme, base hue, jitter and curated palette.
    scheme : str, optional
        One of :data:`SCHEMES`, ``"curated"`` (a curated palette drawn from ``rng``) or
        ``"curated:NAME"`` (see :func:`curated_palettes`). Drawn from ``rng`` among all
        of them when None — the curated palettes only when ``base_hue`` is None.
    base_hue : float, optional
        Degrees; drawn uniformly from ``rng`` when None (unused by curated palettes).
    tones : int
        Saturation/lightness variants per anchor hue (per color of a curated palette).
    saturation, lightness : (float, float)
        Ranges in [0, 1]; curated colors are clipped into them.

    Returns
    -------
    scheme : str
        The harmony, or ``"curated:NAME"``.
    base_hue : float
        Degrees (a curated palette's first hue).
    colors : list of (h, s, l)
        Mid tones of every anchor first, then the other tones, so that taking colors in
        order walks round the anchors.

    >>> import numpy as np
    >>> _, _, cols = make_palette(np.random.default_rng(0), scheme="triadic", base_hue=0.0)
    >>> len(cols), all(0.40 <= l <= 0.80 for _, _, l in cols)
    (12, True)
    >>> make_palette(np.random.default_rng(0), scheme="curated:earth", tones=1)[2][0]
    (22.5, 0.4, 0.4)
    """
    _check_scheme(scheme)
    if scheme is None:
        choices = sorted(SCHEMES) + (["curated"] if base_hue is None else [])
        scheme = str(choices[int(rng.integers(len(choices)))])
    tones = int(tones)
    if tones < 1:
        raise InputError(f"tones: must be >= 1, got {tones}")
    s0, s1 = saturation
    l0, l1 = lightness
    if scheme.startswith("curated"):
        names = sorted(curated_palettes())
        name = scheme[len("curated:"):] if ":" in scheme else names[int(rng.integers(len(names)))]
        base = []
        for code in curated_palettes()[name]:
            h, s, l = (float(v) for v in rgb_to_hsl(hex_to_rgb(code)))
            base.append((round(h, 2), round(float(np.clip(s, s0, s1)), 2),
                         round(float(np.clip(l, l0, l1)), 2)))
        step = (l1 - l0) / 4.0
        deltas = [0.0] + [d for k in range(1, tones) for d in (k * step, -k * step)]
        colors = []
        for d in deltas[:tones]:
            for h, s, l in base:
                colors.append((h, s, float(np.clip(l + d, l0, l1))))
        return f"curated:{name}", float(base[0][0]), colors
    if base_hue is None:
        base_hue = float(rng.uniform(0.0, 360.0))
    levels = np.linspace(l0, l1, tones + 2)[1:-1] if tones > 1 else np.array([(l0 + l1) / 2])
    # mid tones first, then alternating darker / lighter
    mid = (tones - 1) // 2
    tone_order = [mid] + [t for k in range(1, tones) for t in (mid + k, mid - k) if 0 <= t < tones]
    jitter = (l1 - l0) / (4.0 * (tones + 1))
    colors = []
    for t in tone_order[:tones]:
        for off in SCHEMES[scheme]:
            h = float((base_hue + off + rng.uniform(-6.0, 6.0)) % 360.0)
            s = float(rng.uniform(s0, s1))
            l = float(np.clip(levels[t] + rng.uniform(-jitter, jitter), l0, l1))
            colors.append((h, s, l))
    return scheme, float(base_hue), colors


def _centered(mask: NDArray[np.bool_], cy: float, cx: float,
              size: tuple[int, int]) -> NDArray[np.bool_]:
    """``mask`` pasted into a ``size`` canvas with its centroid at the canvas centre."""
    out = np.zeros(size, bool)
    h, w = mask.shape
    oy = size[0] // 2 - int(round(cy))
    ox = size[1] // 2 - int(round(cx))
    ys, xs = np.nonzero(mask)
    ys, xs = ys + oy, xs + ox
    keep = (ys >= 0) & (ys < size[0]) & (xs >= 0) & (xs < size[1])
    out[ys[keep], xs[keep]] = True
    return out


def shape_iou(regions: Regions, a: int, b: int) -> float:
    """IoU of regions ``a`` and ``b`` overlaid at their centroids, ``b`` also mirrored
    left–right (a pair of eyes is a mirror pair); the larger of the two IoUs.

    >>> import numpy as np
    >>> from texsketch.segmentation import Regions
    >>> lab = np.zeros((6, 12), np.int32); lab[1:4, 1:3] = 1; lab[1:4, 7:9] = 2
    >>> shape_iou(Regions.from_labels(lab), 1, 2)
    1.0
    """
    return _Shape(*_shape(regions, regions[a])).iou(_Shape(*_shape(regions, regions[b])))


def _shape(regions: Regions, r: Region) -> tuple[NDArray[np.bool_], float, float]:
    """Region ``r``'s mask in its bounding box and its centroid in the box."""
    return (regions.labels[r.slices] == r.id, r.centroid[0] - r.bbox[0],
            r.centroid[1] - r.bbox[1])


def _rows(mask: NDArray[np.bool_]) -> list[int]:
    """Each row of ``mask`` as an integer whose bit x is pixel x."""
    packed = np.packbits(mask, axis=1, bitorder="little")
    buf, n = packed.tobytes(), packed.shape[1]  # one copy, sliced per row
    return [int.from_bytes(buf[i : i + n], "little") for i in range(0, len(buf), n)]


def _overlap(ra: Sequence[int], rb: Sequence[int], sy: int, sx: int) -> int:
    """Pixels set in both bit-row masks, pixel (y, x) of ``ra`` on (y + sy, x + sx) of ``rb``."""
    n = 0
    for y in range(max(0, -sy), min(len(ra), len(rb) - sy)):
        b = rb[y + sy]
        n += (ra[y] & (b >> sx if sx >= 0 else b << -sx)).bit_count()
    return n


#: Bins per side of :meth:`_Shape.hist`.
_HIST = 12


class _Shape:
    """A region's mask as bit rows (and mirrored), its pixel count and box centroid."""

    def __init__(self, mask: NDArray[np.bool_], cy: float, cx: float) -> None:
        self.h, self.w = mask.shape
        self.area = int(np.count_nonzero(mask))
        self.cy, self.cx = cy, cx
        self._mask = mask
        self._pixels: tuple[np.ndarray, ...] | None = None  # np.nonzero(mask), once
        self._hists: dict[int, NDArray[np.int32]] = {}

    @cached_property
    def rows(self) -> list[int]:
        """The mask's bit rows (made when an IoU is counted; pruning needs none)."""
        return _rows(self._mask)

    @cached_property
    def mirrored(self) -> list[int]:
        """The bit rows of the mask mirrored left-right."""
        return _rows(self._mask[:, ::-1])

    def hist(self, cell: int) -> NDArray[np.int32]:
        """Pixel counts in ``cell``-px bins around the rounded centroid, and mirrored.

        Two masks overlaid at their rounded centroids share these bins (the outer ones
        are open-ended), so Σ min(count_a, count_b) bounds their overlap: a cheap bound
        on the IoU for pruning (``(2, _HIST**2)``: plain, mirrored).
        """
        if cell not in self._hists:
            if self._pixels is None:
                self._pixels = np.nonzero(self._mask)
            ys, xs = self._pixels
            out = np.empty((2, _HIST * _HIST), np.int32)
            # np.minimum/np.maximum: np.clip's values without its per-call overhead
            top = _HIST - 1
            by = np.minimum(np.maximum((ys - int(round(self.cy))) // cell + _HIST // 2, 0), top)
            for k, (x, c) in enumerate(((xs, self.cx), (self.w - 1 - xs, self.w - 1 - self.cx))):
                bx = np.minimum(np.maximum((x - int(round(c))) // cell + _HIST // 2, 0), top)
                out[k] = np.bincount(by * _HIST + bx, minlength=_HIST * _HIST)
            self._hists[cell] = out
        return self._hists[cell]

    def iou(self, other: _Shape) -> float:
        """:func:`shape_iou` of this shape and ``other``.

        Pasting both masks into one canvas with each centroid, rounded, at the canvas
        centre (the canvas holds them whole) overlays pixel (y, x) of this mask on pixel
        (y + sy, x + sx) of the other: the overlap is counted on the bit rows directly,
        and the union is |a| + |b| − overlap.
        """
        best = 0.0
        for rows, cx in ((other.rows, other.cx), (other.mirrored, other.w - 1 - other.cx)):
            sy = int(round(other.cy)) - int(round(self.cy))
            sx = int(round(cx)) - int(round(self.cx))
            inter = _overlap(self.rows, rows, sy, sx)
            best = max(best, float(inter / max(self.area + other.area - inter, 1)))
        return best


#: Region ids a reason names at most (a group of thousands would put every id in every
#: member's reason: text, and JSON, quadratic in the region count).
_MAX_LISTED = 12


def _id_list(ids: Iterable[int]) -> str:
    """``[3, 5, 9]``, or ``[3, 5, ..., 97] (40 regions)`` when there are more than
    :data:`_MAX_LISTED`.
    """
    ids = sorted(ids)
    if len(ids) <= _MAX_LISTED:
        return str(ids)
    head = ", ".join(map(str, ids[: _MAX_LISTED - 1]))
    return f"[{head}, ..., {ids[-1]}] ({len(ids)} regions)"


def similar_groups(regions: Regions, graph: Mapping[int, set[int]], order: Iterable[int], *,
                   area_ratio: float = 0.85, min_iou: float = 0.9) -> list[list[int]]:
    """Group regions of similar size and shape that are pairwise non-adjacent.

    Each region, in ``order``, joins the first group whose first member (the group's
    representative) is similar to it — area ratio ≥ ``area_ratio``, bounding boxes
    within 0.8 in height and width, and :func:`shape_iou` ≥ ``min_iou`` — and none of
    whose members is its neighbour in ``graph``; otherwise it starts a group.

    Notes
    -----
    An IoU cannot exceed the ratio of the two areas, so only the groups whose
    representative's area is within ``max(area_ratio, min_iou)`` of the region's are
    looked at (bisection on the sorted areas), their box ratios are tested at once, and
    the IoU is counted on bit rows: the groups of trying every group in turn.
    """
    meta = {r.id: r for r in regions}
    shapes: dict[int, _Shape] = {}
    hists: dict[int, tuple[NDArray[np.int32], NDArray[np.bool_]]] = {}
    bound = max(area_ratio, min_iou)

    def shape(rid: int) -> _Shape:
        if rid not in shapes:
            shapes[rid] = _Shape(*_shape(regions, meta[rid]))
        return shapes[rid]

    def ratio(u: NDArray[np.int64], v: int) -> NDArray[np.float64]:
        return np.minimum(u, v) / np.maximum(u, v)

    groups: list[list[int]] = []
    members: list[set[int]] = []
    areas: list[int] = []  # the representatives' areas, sorted, and their groups
    index: list[int] = []
    rep = np.zeros((0, 3), np.int64)  # area, box height, box width of each group's first
    for rid in order:
        r = meta[rid]
        area, hr, wr = r.area, r.bbox[2] - r.bbox[0], r.bbox[3] - r.bbox[1]
        lo = bisect.bisect_left(areas, area * bound * (1 - 1e-9))
        hi = bisect.bisect_right(areas, area / bound * (1 + 1e-9)) if bound > 0 else len(areas)
        near = np.sort(np.asarray(index[lo:hi], np.int64))
        if near.size:
            a, hh, ww = rep[near].T
            ra = ratio(a, area)
            near = near[(ra >= bound) & (ra >= area_ratio) & (ratio(hh, hr) >= 0.8)
                        & (ratio(ww, wr) >= 0.8)]
        if near.size > 1:
            # prune by an upper bound of the IoU from coarse bin counts (exact pruning:
            # IoU = I / (|a| + |b| - I) grows with the overlap I)
            sa = shape(rid)
            cell = max(1, 2 ** int(np.log2(max(hr, wr, 1) / (_HIST // 2) + 1)))
            ha = sa.hist(cell)[0]
            if cell not in hists:
                hists[cell] = (np.zeros((len(rep), 2, _HIST * _HIST), np.int32),
                               np.zeros(len(rep), bool))
            table, have = hists[cell]
            if len(table) < len(rep):
                table = np.concatenate([table, np.zeros((len(rep) - len(table), *table.shape[1:]),
                                                        np.int32)])
                have = np.concatenate([have, np.zeros(len(rep) - len(have), bool)])
                hists[cell] = table, have
            for g in near[~have[near]].tolist():
                table[g] = shape(groups[g][0]).hist(cell)
                have[g] = True
            ub = np.minimum(table[near], ha).sum(axis=2).max(axis=1)
            nb = rep[near, 0]
            near = near[ub / np.maximum(sa.area + nb - ub, 1) >= min_iou]
        for g in near.tolist():
            if not (graph[rid] & members[g]) and shape(rid).iou(shape(groups[g][0])) >= min_iou:
                groups[g].append(rid)
                members[g].add(rid)
                break
        else:
            k = bisect.bisect_right(areas, area)
            areas.insert(k, area)
            index.insert(k, len(groups))
            if len(groups) == len(rep):
                rep = np.concatenate([rep, np.zeros((max(16, len(rep)), 3), np.int64)])
            rep[len(groups)] = (area, hr, wr)
            groups.append([rid])
            members.append({rid})
    return groups


_GRID_CACHE: dict[tuple[tuple[float, ...], tuple[float, ...]],
                  tuple[NDArray[np.float64], NDArray[np.float64]]] = {}


def _grid(saturation: Sequence[float],
          lightness: Sequence[float]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    key = (tuple(saturation), tuple(lightness))
    if key not in _GRID_CACHE:
        hs = np.arange(0.0, 360.0, 7.5)
        ss = np.linspace(saturation[0], saturation[1], 4)
        ls = np.linspace(lightness[0], lightness[1], 9)
        hsl = np.stack(np.meshgrid(hs, ss, ls, indexing="ij"), axis=-1).reshape(-1, 3)
        _GRID_CACHE[key] = (hsl, hsl_to_lab(hsl))
    return _GRID_CACHE[key]


def _hue_distance(a: ArrayLike, b: ArrayLike) -> NDArray[np.float64]:
    d = np.abs(np.asarray(a) - np.asarray(b)) % 360.0
    return np.minimum(d, 360.0 - d)


def _category_color(category: str, rng: np.random.Generator, saturation: tuple[float, float],
                    lightness: tuple[float, float]) -> tuple[str, str, HSL] | None:
    found = lookup_category(category)
    if not found:
        return None
    name, code = found[int(rng.integers(len(found)))]
    h, s, l = (float(v) for v in rgb_to_hsl(hex_to_rgb(code)))
    s_c = float(np.clip(s, saturation[0], max(saturation[1], 0.9)))
    l_c = float(np.clip(l, *lightness))
    return name, code, (h, s_c, l_c)


def _settings_record(cfg: HeuristicSettings) -> dict[str, object]:
    """The settings a plan's ``params`` record, as JSON values."""
    return {"contrast": cfg.contrast, "saturation": list(cfg.saturation),
            "lightness": list(cfg.lightness), "tones": int(cfg.tones),
            "share_similar": bool(cfg.share_similar), "gap": int(cfg.gap)}


def _draw_palette(rng: np.random.Generator, scheme: str | None, base_hue: float | None,
                  tones: int, saturation: tuple[float, float], lightness: tuple[float, float]
                  ) -> tuple[str, float, list[HSL], str, NDArray[np.bool_]]:
    """Step 1: the palette drawn from ``rng`` (:func:`make_palette`), its description and
    which colours of the fallback grid (:func:`_grid`) lie within 30° of its anchor hues.
    """
    scheme, base_hue, palette = make_palette(
        rng, scheme=scheme, base_hue=base_hue, tones=tones,
        saturation=saturation, lightness=lightness,
    )
    if scheme.startswith("curated:"):
        concept = f"curated palette {scheme[len('curated:'):]!r}"
        anchors = np.unique([h for h, _, _ in palette])
    else:
        concept = f"{scheme} palette around {base_hue:.0f}°"
        anchors = np.array([(base_hue + o) % 360.0 for o in SCHEMES[scheme]])
    grid_hsl, _ = _grid(saturation, lightness)
    near_anchor = _hue_distance(grid_hsl[:, 0:1], anchors[None, :]).min(axis=1) <= 30.0
    return scheme, base_hue, palette, concept, near_anchor


def _off_palette(grid_hsl: NDArray[np.float64], grid_lab: NDArray[np.float64],
                 dgrid: NDArray[np.float64], near_anchor: NDArray[np.bool_], contrast: float,
                 *, to_target: NDArray[np.float64]
                 ) -> tuple[HSL, NDArray[np.float64], float, str, bool]:
    """The grid colour for a group no palette colour fits (step 4's fallback).

    Among the grid colours at least ``contrast`` from the neighbours (``dgrid``), those
    near the palette's anchor hues first, the one nearest the target (the least-used
    palette colour; ``to_target``: every grid colour's ΔE00 to it); when none qualifies,
    the grid colour farthest from the neighbours.
    Returns ``(hsl, lab, ΔE to the neighbours, how it was chosen, contrast met)``.
    """
    feasible = dgrid >= contrast
    pool = np.flatnonzero(feasible & near_anchor)
    tag = "grid color near the palette's hues"
    if not pool.size:
        pool = np.flatnonzero(feasible)
        tag = "grid color outside the palette's hues"
    met = bool(pool.size)
    if met:
        k = int(pool[np.argmin(to_target[pool])])
    else:
        k = int(np.argmax(dgrid))
        tag = "best available grid color"
    gh, gs, gl = (float(v) for v in grid_hsl[k])
    return ((gh, gs, gl), grid_lab[k], float(dgrid[k]),
            f"{tag} (no palette color met the contrast bound)", met)


def _rationale(how: str, d: float, colored_neigh: Sequence[int], group: Sequence[int],
               category: str | None, *, unknown: bool) -> str:
    """The rationale of a group's colour: how it was chosen, the contrast reached, sharing."""
    parts = [how]
    if colored_neigh:
        parts.append(f"ΔE00 ≥ {d:.1f} to neighbour(s) {_id_list(colored_neigh)}")
    else:
        parts.append("no colored neighbour yet")
    if len(group) > 1:
        parts.append(f"shared by similar regions {_id_list(group)}")
    if unknown:
        parts.append(f"category {category!r} is not in the color lexicon")
    return "; ".join(parts)


def plan_heuristic(
    regions: Regions,
    *,
    seed: int = 0,
    scheme: str | None = _D.scheme,
    category: str | None = _D.category,
    contrast: float = _D.contrast,
    saturation: tuple[float, float] = _D.saturation,
    lightness: tuple[float, float] = _D.lightness,
    tones: int = _D.tones,
    share_similar: bool = _D.share_similar,
    gap: int = _D.gap,
    exclude: Mapping[int, RegionColor] | None = None,
) -> ColorPlan:
    """The offline planner, ``plan_colors(method="heuristic")`` (the default).

    From the seed, a harmony scheme and a base hue (the ``category``'s lexicon hue when
    it matches) give a palette of anchor hues with ``tones`` variants each, or a curated
    palette is drawn. Regions are coloured largest first; similar, non-adjacent regions
    share a colour; each takes the least-used palette colour at least ``contrast``
    CIEDE2000 from its coloured neighbours (else the nearest colour of a fine grid of the
    ranges that is); lightness stays in ``lightness``, so no region is paper white.

    Parameters
    ----------
    regions : Regions
        The partition to color.
    seed : int
        Seeds palette and category choice (``numpy.random.SeedSequence``).
    scheme : str, optional
        Force one of :data:`SCHEMES`.
    category : str, optional
        A class name (``"banana"``); when it matches the lexicon, the largest region takes
        that color and the palette is built around its hue.
    contrast : float
        Minimum CIEDE2000 between adjacent regions' colors.
    saturation, lightness : (float, float)
        Allowed HSL ranges; the default lightness range keeps regions off paper white.
    tones : int
        Variants per anchor hue.
    share_similar : bool
        Give similar, non-adjacent regions one color.
    gap : int
        Adjacency gap passed to :meth:`Regions.adjacency`.
    exclude : dict, optional
        ``{region_id: RegionColor}`` already fixed (they are kept, and constrain their
        neighbours); used by the other back ends to fill in the rest.

    Returns
    -------
    ColorPlan
        ``method="heuristic"``; ``params`` records the palette drawn and any group that
        could not meet the contrast bound (``contrast_violations``).

    Raises
    ------
    InputError
        A setting out of its range (:class:`HeuristicSettings`) or an unknown scheme.

    References
    ----------
    .. [1] TexSketch, §3.2 "Semantic Color Assignment" (the offline stand-in for the
       vision-language planner).

    Examples
    --------
    Three strips; the outer two are alike and not adjacent, so they share a colour:

    >>> from texsketch.segmentation import Regions
    >>> lab = np.zeros((8, 12), np.int32); lab[:, :4] = 1; lab[:, 4:8] = 2; lab[:, 8:] = 3
    >>> plan = plan_heuristic(Regions.from_labels(lab), seed=1)
    >>> [c.hex for c in plan], plan.params["scheme"]
    (['#b4bc5a', '#be915c', '#b4bc5a'], 'analogous')
    >>> plan_heuristic(Regions.from_labels(lab), seed=1, category="banana")[1].rationale[:40]
    "category 'banana' → lexicon color 'banan"
    """
    cfg = HeuristicSettings(scheme=scheme, category=category, contrast=contrast,
                            saturation=saturation, lightness=lightness, tones=tones,
                            share_similar=share_similar, gap=gap)
    scheme, category, contrast, saturation, lightness = (
        cfg.scheme, cfg.category, cfg.contrast, cfg.saturation, cfg.lightness)
    ss = np.random.SeedSequence(check_seed(seed))
    pal_rng, cat_rng = (np.random.default_rng(s) for s in ss.spawn(2))

    cat = None
    if category:
        cat = _category_color(category, cat_rng, saturation, lightness)
    base_hue = cat[2][0] if cat else None
    scheme, base_hue, palette, concept, near_anchor = _draw_palette(
        pal_rng, scheme, base_hue, cfg.tones, saturation, lightness)
    pal_lab = hsl_to_lab(np.array(palette))
    grid_hsl, grid_lab = _grid(saturation, lightness)

    graph = regions.adjacency(gap=cfg.gap)
    order = processing_order(regions)
    fixed = dict(exclude or {})
    todo = [r for r in order if r not in fixed]
    pal_min, grid_min = MinDeltaE(pal_lab), MinDeltaE(grid_lab)  # the same values, memoised
    groups = similar_groups(regions, graph, todo) if cfg.share_similar else [[r] for r in todo]

    assigned: dict[int, tuple] = {}  # id -> (hsl, lab)
    for rid, c in fixed.items():
        assigned[rid] = (c.hsl, hsl_to_lab(np.array(c.hsl)))
    usage = np.zeros(len(palette), int)
    out: dict[int, RegionColor] = {}
    violations = []
    dominant = order[0] if order else None
    queue = deque(groups)
    while queue:
        group = queue.popleft()
        neigh = sorted({n for m in group for n in graph[m]} - set(group))
        nlab = np.array([assigned[n][1] for n in neigh if n in assigned]).reshape(-1, 3)
        colored_neigh = [n for n in neigh if n in assigned]
        how = ""
        if cat is not None and dominant in group:
            hsl = cat[2]
            lab = hsl_to_lab(np.array(hsl))
            how = f"category {category!r} → lexicon color {cat[0]!r} ({cat[1]})"
            d = float(min_delta_e(lab[None], nlab)[0])
        else:
            pick = _palette_or_grid(nlab, palette, pal_lab, usage, (grid_hsl, grid_lab),
                                    near_anchor, contrast, splittable=len(group) > 1,
                                    dmin=(pal_min, grid_min))
            if pick is None:
                queue.extendleft([m] for m in reversed(group))  # too constrained: split
                continue
            hsl, lab, d, how, met = pick
            if not met:
                violations.append(group)
        why = _rationale(how, d, colored_neigh, group, category,
                         unknown=bool(category and cat is None and dominant in group))
        for m in group:
            assigned[m] = (hsl, lab)
            hint = cat[0] if (cat is not None and m == dominant) else None
            out[m] = _region_color(m, hsl, why, largest=m == dominant, hint=hint,
                                   category=category, concept=concept)
    out.update(fixed)
    colors = tuple(out[r] for r in order if r in out)
    params = {
        "seed": int(seed), "scheme": scheme, "base_hue": round(base_hue, 3),
        "category": category, "category_color": cat[0] if cat else None,
        **_settings_record(cfg), "order": "largest first",
        "contrast_violations": [sorted(g) for g in violations],
    }
    return ColorPlan(colors=colors, method="heuristic", params=params)


def _palette_or_grid(nlab: NDArray[np.float64], palette: list[HSL],
                     pal_lab: NDArray[np.float64], usage: NDArray[np.int_],
                     grid: tuple[NDArray[np.float64], NDArray[np.float64]],
                     near_anchor: NDArray[np.bool_], contrast: float, *, splittable: bool,
                     dmin: tuple[MinDeltaE, MinDeltaE],
                     ) -> tuple[HSL, NDArray[np.float64], float, str, bool] | None:
    """One group's colour, ``(hsl, lab, ΔE, how, contrast met)``.

    The least used palette colour that contrasts with the group's coloured neighbours
    (``usage`` counted), else the closest grid colour that does; None when no colour
    does and the group can be split. ``dmin``: the memoised ΔE of the palette and of the
    grid to the neighbours.
    """
    dpal = dmin[0](nlab)
    ok = np.flatnonzero(dpal >= contrast)
    if ok.size:
        k = int(ok[np.argmin(usage[ok] * len(palette) + ok)])
        usage[k] += 1
        how = f"palette color {k + 1} of {len(palette)}"
        return palette[k], pal_lab[k], float(dpal[k]), how, True
    grid_hsl, grid_lab = grid
    dgrid = dmin[1](nlab)
    if not (dgrid >= contrast).any() and splittable:
        return None
    return _off_palette(grid_hsl, grid_lab, dgrid, near_anchor, contrast,
                        to_target=dmin[1].to(pal_lab[int(np.argmin(usage))]))


def _region_color(m: int, hsl: HSL, why: str, *, largest: bool, hint: str | None,
                  category: str | None, concept: str) -> RegionColor:
    """The plan entry of region ``m`` (the category hint's on the largest region)."""
    obj = f"region {m}" + (" (largest)" if largest else "")
    return RegionColor(
        region_id=m, h=float(hsl[0]) % 360.0, s=float(hsl[1]), l=float(hsl[2]),
        identified_object=obj if hint is None else f"{category} (category hint; largest region)",
        palette_concept=concept if hint is None else f"lexicon: {hint}",
        rationale=why, source="heuristic",
    )
