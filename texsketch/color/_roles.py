"""Part roles from geometry (§3.2, ``semantic`` planner).

From a partition alone — containment, adjacency, relative size, position, elongation and
shape — each region gets geometric *tags* with a confidence in (0, 1]:

``main``
    the main body: the largest unit that no other region contains;
``inside`` / ``nested`` / ``outside``
    inside the main region / inside another region / inside none (the smallest region whose filled
    outline holds ≥ 90 % of it is its parent; or, for a shape drawn against its
    container's outline, the region ringing ≥ 60 % of its border whose box holds it);
``top`` / ``bottom`` / ``side``
    where it lies relative to its parent (the main region for a free region);
``pair``
    one of two similar, non-adjacent units mirrored about the parent's vertical axis
    (eyes, ears, wheels, windows);
``ring`` / ``ring_center``
    one of 4 to 64 similar units at a similar distance around a centre (petals, spokes),
    and the unit at that centre (more similar units of one parent are a texture);
``long``, ``round``, ``big``, ``small``, ``tiny``
    elongation ≥ 2.5 (principal axes), circularity, area relative to the main region;
``center`` / ``below_pair``
    on the parent's vertical axis / below a pair of the same parent (nose, mouth);
``ground``, ``sky``, ``base``, ``tip``
    a wide thin strip low down (≥ 10 : 1, or a rectangle ≥ 4 : 1 wider by a fifth than
    every other free unit: the sea under a boat); an isolated region high up (sun,
    moon); the lowest free unit, wider than tall (pot, stand); a small unit touching the
    end of a long one;
``piece``
    one of ≥ 2 similar adjacent regions of the same parent (the panes of a window, the
    stripes of a fish, a pie's lattice): they form one *unit*, tagged as a whole.

:func:`match_parts` then gives each unit the part of a category whose role (tags joined
by ``+``, or relations ``in:PART``, ``above:PART``, ``below:PART``, ``beside:PART``) it
fits best.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import cv2
import numpy as np

from ._knowledge import Category

if TYPE_CHECKING:  # annotations only: the color stage needs no segmenter at run time
    from ..segmentation import Regions

__all__ = ["Unit", "infer_units", "match_parts", "PartMatch"]


@dataclass
class Unit:
    """One region, or the pieces of one part taken together, with its geometric tags.

    Parameters
    ----------
    ids : tuple of int
        Region ids (several for pieces).
    area : int
        Pixels.
    bbox : (int, int, int, int)
        ``(y0, x0, y1, x1)`` of the union.
    centroid : (float, float)
        ``(y, x)``.
    parent : int or None
        Index of the containing unit, None for a free unit.
    depth : int
        Number of containing units.
    tags : dict
        ``{tag: confidence}``.
    elongation : float
        Ratio of the principal axes (≥ 1).
    roundness : float
        Circularity ``4πA/P²`` in [0, 1].
    neighbours : set of int
        Indices of the adjacent units.
    axes : (float, float)
        Major and minor principal axis lengths, px (0 for a unit of pieces).
    """

    ids: tuple[int, ...]
    area: int
    bbox: tuple[int, int, int, int]
    centroid: tuple[float, float]
    parent: int | None = None
    depth: int = 0
    tags: dict[str, float] = field(default_factory=dict)
    elongation: float = 1.0
    roundness: float = 0.0
    neighbours: set[int] = field(default_factory=set)
    axes: tuple[float, float] = (0.0, 0.0)

    @property
    def height(self) -> int:
        """Bounding-box height, px."""
        return self.bbox[2] - self.bbox[0]

    @property
    def width(self) -> int:
        """Bounding-box width, px."""
        return self.bbox[3] - self.bbox[1]


def _ratio(a: float, b: float) -> float:
    return min(a, b) / max(a, b) if max(a, b) > 0 else 1.0


def _similar(a: Unit, b: Unit, tol: float = 0.6) -> bool:
    """Similar size and shape: the principal axes (rotation-free) or else the boxes."""
    if _ratio(a.area, b.area) < tol:
        return False
    if min(a.axes + b.axes) > 0:
        return _ratio(a.axes[0], b.axes[0]) >= tol and _ratio(a.axes[1], b.axes[1]) >= tol
    return _ratio(a.height, b.height) >= tol and _ratio(a.width, b.width) >= tol


class _Geometry:
    """The units' sizes and positions as arrays, for the pairwise tests of many units."""

    def __init__(self, units: Sequence[Unit]) -> None:
        self.area = np.array([u.area for u in units], np.int64)
        self.ax0 = np.array([u.axes[0] for u in units], np.float64)
        self.ax1 = np.array([u.axes[1] for u in units], np.float64)
        self.height = np.array([u.height for u in units], np.int64)
        self.width = np.array([u.width for u in units], np.int64)
        self.cy = np.array([u.centroid[0] for u in units], np.float64)
        self.cx = np.array([u.centroid[1] for u in units], np.float64)

    def similar(self, a: np.ndarray, b: np.ndarray, tol: float) -> np.ndarray:
        """:func:`_similar` of the units ``a[i]`` and ``b[j]`` (broadcast), in float64 like it."""

        def ratio(u: np.ndarray, v: np.ndarray) -> np.ndarray:
            hi = np.maximum(u, v)
            out = np.ones(hi.shape)  # 1 where both are 0, as _ratio
            return np.divide(np.minimum(u, v), hi, out=out, where=hi > 0)

        ok = ratio(self.area[a], self.area[b]) >= tol
        by_axes = (np.minimum(np.minimum(self.ax0[a], self.ax1[a]),
                              np.minimum(self.ax0[b], self.ax1[b])) > 0)
        axes = (ratio(self.ax0[a], self.ax0[b]) >= tol) & (ratio(self.ax1[a], self.ax1[b]) >= tol)
        boxes = ((ratio(self.height[a], self.height[b]) >= tol)
                 & (ratio(self.width[a], self.width[b]) >= tol))
        ok &= np.where(by_axes, axes, boxes)
        return ok


#: City-block disc of radius 3: three binary dilations by the 4-neighbourhood cross.
_DIAMOND3 = (np.abs(np.arange(-3, 4))[:, None] + np.abs(np.arange(-3, 4))[None, :]
             <= 3).astype(np.uint8)


def _holes(m: np.ndarray) -> np.ndarray | None:
    """``binary_fill_holes(m) & ~m`` (4-connected background), or None when it is empty.

    The background pieces that reach the edge of ``m`` are outside; the others are holes.
    """
    n, labels = cv2.connectedComponents((~m).view(np.uint8), connectivity=4)
    comp = np.asarray(labels, np.int32)
    if n < 2:  # no background at all
        return None
    outside = np.zeros(n, bool)
    for edge in (comp[0], comp[-1], comp[:, 0], comp[:, -1]):
        outside[edge] = True
    outside[0] = True  # label 0 is m itself
    holes = ~outside[comp]
    return holes if holes.any() else None


def _parents(regions: Regions) -> dict[int, int | None]:
    """Each region's smallest container (≥ 90 % of it inside the container's holes)."""
    lab = regions.labels
    area = {r.id: r.area for r in regions}
    inside: dict[int, list[int]] = {r.id: [] for r in regions}
    for r in regions:
        m = lab[r.slices] == r.id
        holes = _holes(m)
        if holes is None:
            continue
        ids, counts = np.unique(lab[r.slices][holes], return_counts=True)
        for i, c in zip(ids.tolist(), counts.tolist(), strict=True):
            if i and i != r.id and c >= 0.9 * area[i]:
                inside[i].append(r.id)
    # a shape drawn against its container's outline (an inner ear touching the ear's
    # edge) is no hole of it: inside the container's box and ringed by it for the most part
    near = regions.adjacency(connectivity=2, gap=3)  # holds every region of the ring
    for r in regions:
        if inside[r.id] or not any(_may_hold(regions[j], r) for j in near[r.id]):
            continue
        y0, x0, y1, x1 = r.bbox
        win = lab[max(y0 - 4, 0):y1 + 4, max(x0 - 4, 0):x1 + 4]
        ring = cv2.dilate((win == r.id).view(np.uint8), _DIAMOND3).view(bool)
        ring &= (win != r.id) & (win > 0)
        ids, counts = np.unique(win[ring], return_counts=True)
        if not counts.size:
            continue
        j, c = int(ids[np.argmax(counts)]), int(counts.max())
        q = regions[j]
        if (c >= 0.6 * counts.sum() and q.area >= 1.3 * r.area and q.bbox[0] <= y0 + 2
                and q.bbox[1] <= x0 + 2 and q.bbox[2] >= y1 - 2 and q.bbox[3] >= x1 - 2):
            inside[r.id].append(j)
    return {i: (min(c, key=lambda k: area[k]) if c else None) for i, c in inside.items()}


def _may_hold(q: Any, r: Any) -> bool:
    """Region ``q`` is large enough and its box holds ``r``'s (the test of :func:`_parents`)."""
    y0, x0, y1, x1 = r.bbox
    return (q.area >= 1.3 * r.area and q.bbox[0] <= y0 + 2 and q.bbox[1] <= x0 + 2
            and q.bbox[2] >= y1 - 2 and q.bbox[3] >= x1 - 2)


#: skimage.measure.perimeter's weights of the 4-neighbourhood border codes (Benkrid, Crookes).
_PERIMETER_WEIGHTS = np.zeros(50, np.float64)
_PERIMETER_WEIGHTS[[5, 7, 15, 17, 25, 27]] = 1
_PERIMETER_WEIGHTS[[21, 33]] = np.sqrt(2)
_PERIMETER_WEIGHTS[[13, 23]] = (1 + np.sqrt(2)) / 2


def _perimeters(lab: np.ndarray, n: int) -> np.ndarray:
    """``skimage.measure.perimeter(lab == i, 4)`` for every label i < n, in one pass.

    A region's border pixels (those with a 4-neighbour of another label) are coded by the
    border pixels of the same region around them, 1 + 2·(edge neighbours) + 10·(corner
    neighbours), and the per-region histogram of the codes is weighted as skimage does
    (the same dot product of the same histogram: the same float).
    """
    pad = np.pad(lab, 1)
    c = pad[1:-1, 1:-1]
    h, w = lab.shape

    def at(dy: int, dx: int) -> np.ndarray:
        return pad[1 + dy : 1 + dy + h, 1 + dx : 1 + dx + w]

    border = c > 0
    border &= ~((at(-1, 0) == c) & (at(1, 0) == c) & (at(0, -1) == c) & (at(0, 1) == c))
    # the codes of the border pixels only, from their neighbours in the padded maps
    ys, xs = np.nonzero(border)
    row = w + 2
    flat = (ys + 1) * row + (xs + 1)
    bflat = np.pad(border, 1).ravel()
    lflat = pad.ravel()
    here = lflat[flat]
    code = np.ones(flat.size, np.int64)
    for off, wt in ((-row, 2), (row, 2), (-1, 2), (1, 2),
                    (-row - 1, 10), (-row + 1, 10), (row - 1, 10), (row + 1, 10)):
        code += wt * (bflat[flat + off] & (lflat[flat + off] == here))
    hist = np.bincount(here.astype(np.int64) * 50 + code, minlength=n * 50).reshape(n, 50)
    return np.array([row @ _PERIMETER_WEIGHTS for row in hist])


def _shape(regions: Regions) -> dict[int, tuple[float, float, float, float]]:
    """``{id: (elongation, roundness, major, minor)}``: principal axes and perimeter.

    The axes and perimeter of ``skimage.measure.regionprops`` (``axis_major_length``,
    ``axis_minor_length``, ``perimeter``), for all regions at once: the central moments
    are sums over each region's pixels in its box's coordinates (skimage's values up to
    float rounding), the perimeters exactly skimage's.
    """
    lab = regions.labels
    if not len(regions):
        return {}
    n = int(lab.max()) + 1
    perim = _perimeters(lab, n)
    m0, mu20, mu02, mu11 = (np.zeros(n) for _ in range(4))
    if sum((r.bbox[2] - r.bbox[0]) * (r.bbox[3] - r.bbox[1]) for r in regions) <= 4 * lab.size:
        # each region's box once (OpenCV's moments of the binary mask): the usual case
        for r in regions:
            mo = cv2.moments((lab[r.slices] == r.id).view(np.uint8), binaryImage=True)
            m0[r.id] = mo["m00"]
            # OpenCV's x is the column: mu20 = Σ dx², mu02 = Σ dy²
            mu20[r.id], mu02[r.id], mu11[r.id] = mo["mu02"], mo["mu20"], mo["mu11"]
        safe = np.maximum(m0, 1.0)
    else:  # boxes that overlap many times (nested rings): one pass over the pixels
        ys, xs = np.nonzero(lab)
        ids = lab[ys, xs].astype(np.int64)
        y0, x0 = np.zeros(n, np.int64), np.zeros(n, np.int64)
        for r in regions:
            y0[r.id], x0[r.id] = r.bbox[0], r.bbox[1]
        yl = (ys - y0[ids]).astype(np.float64)
        xl = (xs - x0[ids]).astype(np.float64)
        m0 = np.bincount(ids, minlength=n).astype(np.float64)
        safe = np.maximum(m0, 1.0)
        yl -= (np.bincount(ids, yl, n) / safe)[ids]
        xl -= (np.bincount(ids, xl, n) / safe)[ids]
        mu20 = np.asarray(np.bincount(ids, yl * yl, n), np.float64)
        mu02 = np.asarray(np.bincount(ids, xl * xl, n), np.float64)
        mu11 = np.asarray(np.bincount(ids, yl * xl, n), np.float64)
    mu20, mu02, mu11 = mu20 / safe, mu02 / safe, mu11 / safe
    tensor = np.stack([np.stack([mu02, -mu11], -1), np.stack([-mu11, mu20], -1)], -2)
    ev = np.clip(np.linalg.eigvalsh(tensor), 0, None)  # ascending
    out = {}
    for r in regions:
        i = r.id
        major = 4 * float(np.sqrt(ev[i, 1]))
        minor = max(4 * float(np.sqrt(ev[i, 0])), 1.0)
        p = max(float(perim[i]), 1.0)
        out[int(i)] = (major / minor, min(1.0, 4.0 * np.pi * float(m0[i]) / p ** 2),
                       major, minor)
    return out


def _union(units: Sequence[Unit], ids: Sequence[int]) -> Unit:
    us = [units[i] for i in ids]
    area = sum(u.area for u in us)
    cy = sum(u.centroid[0] * u.area for u in us) / area
    cx = sum(u.centroid[1] * u.area for u in us) / area
    bbox = (min(u.bbox[0] for u in us), min(u.bbox[1] for u in us),
            max(u.bbox[2] for u in us), max(u.bbox[3] for u in us))
    ids_all = tuple(sorted(i for u in us for i in u.ids))
    elong = max(bbox[2] - bbox[0], bbox[3] - bbox[1]) / max(
        min(bbox[2] - bbox[0], bbox[3] - bbox[1]), 1)
    return Unit(ids_all, area, bbox, (cy, cx), elongation=float(elong),
                roundness=float(np.mean([u.roundness for u in us])))


def infer_units(regions: Regions, graph: Mapping[int, set[int]]) -> list[Unit]:
    """Group pieces into units and tag every unit (see the module docstring).

    Parameters
    ----------
    regions : Regions
        The partition.
    graph : dict
        ``{id: neighbour ids}`` (:meth:`Regions.adjacency`).

    Returns
    -------
    list of Unit
        Units largest first; each region is in exactly one.

    Examples
    --------
    >>> import numpy as np
    >>> from texsketch.segmentation import Regions
    >>> lab = np.zeros((40, 40), np.int32); lab[4:36, 4:36] = 1
    >>> lab[10:16, 10:16] = 2; lab[10:16, 24:30] = 3
    >>> units = infer_units(Regions.from_labels(lab), Regions.from_labels(lab).adjacency())
    >>> [(u.ids, sorted(u.tags)) for u in units][:2]  # doctest: +NORMALIZE_WHITESPACE
    [((1,), ['main']), ((2,), ['inside', 'pair', 'round', 'small', 'top'])]
    """
    parent_of = _parents(regions)
    shape = _shape(regions)
    singles = []
    for r in regions:
        el, rd, major, minor = shape.get(r.id, (1.0, 0.0, 0.0, 0.0))
        singles.append(Unit((r.id,), r.area, r.bbox, r.centroid, elongation=el,
                            roundness=rd, axes=(major, minor)))
    idx = {u.ids[0]: k for k, u in enumerate(singles)}
    # rings first, on single regions (petals are pieces too, merged below)
    by_par: dict[int | None, list[int]] = {}
    for k, u in enumerate(singles):
        by_par.setdefault(parent_of[u.ids[0]], []).append(k)
    everyone = _Geometry(singles)
    for ks in by_par.values():
        _rings(singles, ks, everyone)

    # pieces: similar adjacent regions with the same parent, clearly smaller than it
    comp = list(range(len(singles)))

    def root(k: int) -> int:
        while comp[k] != k:
            comp[k] = comp[comp[k]]
            k = comp[k]
        return k

    for u in singles:
        a = u.ids[0]
        for b in graph.get(a, ()):
            if b <= a or b not in idx:
                continue
            v = singles[idx[b]]
            if parent_of[a] == parent_of[b] and _similar(u, v, 0.8):
                par = parent_of[a]
                if par is None or u.area < 0.5 * regions[par].area:
                    comp[root(idx[a])] = root(idx[b])
    groups: dict[int, list[int]] = {}
    for k in range(len(singles)):
        groups.setdefault(root(k), []).append(k)
    for members in list(groups.values()):  # a hub touching every piece is no piece
        if len(members) >= 5:
            ids = {singles[k].ids[0] for k in members}
            for k in list(members):
                deg = len(graph.get(singles[k].ids[0], set()) & ids)
                if deg >= max(4, 0.8 * (len(members) - 1)):
                    members.remove(k)
                    groups[-1 - k] = [k]
    units: list[Unit] = []
    region_unit: dict[int, int] = {}
    for members in groups.values():
        un = _union(singles, members) if len(members) > 1 else singles[members[0]]
        if len(members) > 1:
            un.tags["piece"] = 1.0
            if all("ring" in singles[k].tags for k in members):
                un.tags["ring"] = 0.9
        units.append(un)
    units.sort(key=lambda u: (-u.area, u.ids))
    for k, un in enumerate(units):
        for i in un.ids:
            region_unit[i] = k
    # containment between units
    for un in units:
        pars = {q for i in un.ids if (q := parent_of[i]) is not None}
        if pars:
            p = min(pars, key=lambda i: regions[i].area)
            if region_unit[p] != region_unit[un.ids[0]]:
                un.parent = region_unit[p]
    for un in units:
        d, up, seen = 0, un.parent, set()
        while up is not None and up not in seen:
            seen.add(up)
            d += 1
            up = units[up].parent
        un.depth = d
    neigh: list[set[int]] = [set() for _ in units]
    for k, un in enumerate(units):
        for i in un.ids:
            for j in graph.get(i, ()):
                if j in region_unit and region_unit[j] != k:
                    neigh[k].add(region_unit[j])
    for k, un in enumerate(units):
        un.neighbours = neigh[k]
    _tag(units, neigh)
    return units


def _tag(units: list[Unit], neigh: list[set[int]]) -> None:
    free = [k for k, u in enumerate(units) if u.parent is None]
    if not free:
        return
    fy0 = min(u.bbox[0] for u in units)
    fy1 = max(u.bbox[2] for u in units)
    fh = max(fy1 - fy0, 1)
    widest = sorted(free, key=lambda k: -units[k].width)[:2]
    strips = {k for k in free if units[k].centroid[0] > fy0 + 0.65 * fh and (
        units[k].width >= 10 * max(units[k].height, 1) or _band(units, k, widest))}
    candidates = [k for k in free if k not in strips] or free
    main = max(candidates, key=lambda k: (units[k].area, -k))
    m = units[main]
    second = max((units[k].area for k in candidates if k != main), default=0)
    m.tags["main"] = 1.0 if m.area >= 1.5 * second else 0.75
    for k in strips:
        units[k].tags["ground"] = 0.9
    lowest = max(u.bbox[2] for u in units)
    for k, u in enumerate(units):
        ref = units[u.parent] if u.parent is not None else m
        if k != main:
            if u.parent == main:
                u.tags["inside"] = 1.0
            elif u.parent is not None:
                u.tags["nested"] = 1.0
            else:
                u.tags["outside"] = 1.0
            ry0, rx0, ry1, rx1 = ref.bbox
            rh, rw = max(ry1 - ry0, 1), max(rx1 - rx0, 1)
            cy, cx = u.centroid
            if cy < ry0 + 0.3 * rh:
                u.tags["top"] = 0.9 if cy < ry0 else 0.7
            if cy > ry1 - 0.3 * rh:
                u.tags["bottom"] = 0.9 if cy > ry1 else 0.7
            if cx < rx0 + 0.2 * rw or cx > rx1 - 0.2 * rw:
                u.tags["side"] = 0.9 if (cx < rx0 or cx > rx1) else 0.7
            if abs(cx - ref.centroid[1]) <= 0.1 * rw:
                u.tags["center"] = 0.8
            rel = u.area / max(m.area, 1)
            if rel >= 0.2:
                u.tags["big"] = 0.9
            if rel < 0.06:
                u.tags["small"] = 0.9
            if rel < 0.01:
                u.tags["tiny"] = 0.9
            if u.parent is None and not neigh[k] and cy < fy0 + 0.45 * fh and rel < 0.35:
                u.tags["sky"] = 0.9  # isolated: not a part of the main body
                for t in ("top", "bottom", "side", "center"):
                    u.tags.pop(t, None)
            if (u.parent is None and k not in strips and u.bbox[2] >= lowest - 0.03 * fh
                    and u.width >= 1.3 * u.height and neigh[k]):
                u.tags["base"] = 0.9
        if "ring" in u.tags:
            u.tags.pop("pair", None)
        if u.elongation >= 2.5:
            u.tags["long"] = min(0.85, 0.6 + (u.elongation - 2.5) / 10)
        if u.roundness >= 0.75 and u.elongation < 1.5:
            u.tags["round"] = u.roundness
    # pairs: similar, non-adjacent, mirrored about the parent's axis
    by_parent: dict[int | None, list[int]] = {}
    for k, u in enumerate(units):
        if k != main:
            by_parent.setdefault(u.parent, []).append(k)
    geo = _Geometry(units)
    for par, ks in by_parent.items():
        ref = units[par] if par is not None else m
        _pairs(units, geo, np.array(ks, np.intp), neigh, par, ref.centroid[1],
               max(ref.width, 1))
    for k, u in enumerate(units):
        if "small" in u.tags:
            if any("long" in units[j].tags for j in neigh[k]):
                u.tags["tip"] = 0.6


def _band(units: list[Unit], k: int, widest: list[int]) -> bool:
    """A rectangle ≥ 4 : 1 wider than all else free: the sea or ground under a drawing.

    ``widest`` holds the indices of the two widest free units.
    """
    u = units[k]
    others = [units[j].width for j in widest if j != k][:1]
    return (u.width >= 4 * max(u.height, 1) and u.area >= 0.8 * u.width * u.height
            and bool(others) and u.width >= 1.2 * others[0])


class _Band:
    """The units whose centroid rows may lie within ``max(r, reach_j)`` of a row ``y``.

    ``reach_j`` is each unit's own reach; the units are kept sorted by row, all together
    (for the query's reach ``r``) and in classes of similar reach (each class searched
    with its largest reach): a superset of the answer, found by bisection, so a pairwise
    test looks at the units near a unit, not at all of them.
    """

    _EPS = 1e-6  # px of margin: the exact test follows

    def __init__(self, cy: np.ndarray, reach: np.ndarray) -> None:
        self.order = np.argsort(cy, kind="stable")
        self.rows = cy[self.order]
        cls = np.ceil(np.log2(np.maximum(reach, 1.0))).astype(np.int64)
        self.classes = []
        for c in np.unique(cls).tolist():
            idx = np.flatnonzero(cls == c)
            o = idx[np.argsort(cy[idx], kind="stable")]
            self.classes.append((float(reach[idx].max()), o, cy[o]))

    def near(self, y: float, r: float) -> np.ndarray:
        """Ascending indices: every unit j with ``|cy_j - y| <= max(r, reach_j)`` (and others)."""
        e = self._EPS
        lo, hi = np.searchsorted(self.rows, [y - r - e, y + r + e])
        parts = [self.order[lo:hi]]
        for reach, o, rows in self.classes:
            if reach > r:  # a class within r is found above already
                lo, hi = np.searchsorted(rows, [y - reach - e, y + reach + e])
                parts.append(o[lo:hi])
        return np.unique(np.concatenate(parts))


def _pairs(units: list[Unit], geo: _Geometry, ks: np.ndarray, neigh: list[set[int]],
           par: int | None, axis: float, rw: int) -> None:
    """Tag ``pair``: each unit of ``ks`` in turn with the first later similar, non-adjacent
    unit not yet paired that mirrors it about the parent's axis; and ``below_pair``.

    A pair's rows are within a quarter of the taller one's height + 3 px, so only the
    units of :class:`_Band` are tested for each unit (as arrays, in the float64
    arithmetic of the scalar form); the greedy choice runs in ``ks`` order.
    """
    n = len(ks)
    paired = np.zeros(n, bool)
    cy, cx = geo.cy[ks], geo.cx[ks]
    height, width = geo.height[ks], geo.width[ks]
    reach = 0.25 * height + 3  # exact: heights are integers
    band = _Band(cy, reach)
    for i in range(n):
        if paired[i]:
            continue
        j = band.near(float(cy[i]), float(reach[i]))
        j = j[(j > i) & ~paired[j]]
        if not j.size:
            continue
        ok = geo.similar(ks[i], ks[j], 0.6)
        ok &= np.abs(cy[i] - cy[j]) <= 0.25 * np.maximum(height[i], height[j]) + 3
        ok &= np.abs((cx[i] + cx[j]) / 2 - axis) <= 0.12 * rw
        ok &= np.abs(cx[i] - cx[j]) > 0.5 * np.minimum(width[i], width[j])
        ka = int(ks[i])
        for jj in j[ok].tolist():
            kb = int(ks[jj])
            if kb in neigh[ka]:
                continue
            ua, ub = units[ka], units[kb]
            conf = 0.6 + 0.4 * _ratio(ua.area, ub.area)
            ua.tags["pair"] = ub.tags["pair"] = conf
            paired[i] = paired[jj] = True
            if par is not None:  # below a pair of eyes on the axis: nose, mouth
                mid = (ua.centroid[1] + ub.centroid[1]) / 2
                lower = cy > max(ua.centroid[0], ub.centroid[0])
                lower &= np.abs(cx - mid) <= 0.12 * rw
                for k in np.flatnonzero(lower).tolist():
                    if k not in (i, jj):
                        units[int(ks[k])].tags["below_pair"] = 0.8
            break


#: Most units a ring holds (the sunflower of the labelled set has 13 petals): a larger
#: set of similar units of one parent is a texture (the cells of a mesh, a noise of
#: blobs), not a ring, and is not tested (it was tested in O(n) each, O(n²) in all).
MAX_RING = 64
#: Units of similar area tested for similarity at a time while counting a selection.
_RING_CHUNK = 4 * MAX_RING


def _rings(units: list[Unit], ks: list[int], everyone: _Geometry) -> None:
    """Tag 4 to :data:`MAX_RING` similar units spread round a common centre as ``ring``.

    ``everyone`` holds the geometry of all of ``units`` (the search for the centre). The
    units of similar area to a unit are a run of the units sorted by area (the ratio is
    monotone in the area), found by bisection and tested a chunk at a time until more
    than :data:`MAX_RING` are similar: the work per unit is bounded by the chunks tried.
    """
    if len(ks) < 4:
        return
    kk = np.array(ks, np.intp)
    geo = _Geometry([units[k] for k in ks])
    by_area = np.argsort(geo.area, kind="stable")
    sorted_area = geo.area[by_area]
    tried: set[bytes] = set()  # the groups already rejected (the test depends on it alone)
    seen: set[tuple[float, ...]] = set()  # and the sizes they were selected by
    for i0, k0 in enumerate(ks):
        a0 = units[k0].area
        sig = (a0, *units[k0].axes, units[k0].height, units[k0].width)
        if sig in seen:  # the same selection as a unit already tried, which failed
            continue
        seen.add(sig)
        sel = _ring_selection(geo, by_area, sorted_area, i0, a0)
        if sel is None or sel.size < 4:
            continue
        key = sel.tobytes()
        if key in tried:
            continue
        tried.add(key)
        pts = np.stack([geo.cy[sel], geo.cx[sel]], axis=1)
        c = pts.mean(axis=0)
        r = np.hypot(*(pts - c).T)
        keep = (r >= 0.5 * np.median(r)) & (r <= 1.6 * np.median(r))  # drop hub, strays
        if np.count_nonzero(keep) < 4:
            continue
        grp = kk[sel[keep]].tolist()
        pts = pts[keep]
        c = pts.mean(axis=0)
        r = np.hypot(*(pts - c).T)
        if r.mean() <= 0 or r.std() / r.mean() > 0.25:
            continue
        ang = np.sort(np.arctan2(pts[:, 0] - c[0], pts[:, 1] - c[1]))
        gaps = np.diff(np.concatenate([ang, ang[:1] + 2 * np.pi]))
        if gaps.max() > 2 * np.pi / 3:
            continue
        for k in grp:
            units[k].tags["ring"] = 0.9
        _ring_center(units, everyone, set(grp), c, 0.5 * r.mean())
        return


def _ring_selection(geo: _Geometry, by_area: np.ndarray, sorted_area: np.ndarray, i0: int,
                    a0: int) -> np.ndarray | None:
    """The units (ascending) within 0.6 of unit ``i0`` in area and similar to it, or None
    when there are more than :data:`MAX_RING`.
    """
    lo, hi = np.searchsorted(sorted_area, [0.6 * a0 * (1 - 1e-9), a0 / 0.6 * (1 + 1e-9)])
    found, count = [], 0
    for c0 in range(int(lo), int(hi), _RING_CHUNK):  # a margin around the run: exact test
        part = by_area[c0:min(c0 + _RING_CHUNK, int(hi))]
        q = geo.area[part].astype(np.float64) / a0
        part = part[(0.6 <= q) & (q <= 1.0 / 0.6)]
        part = part[geo.similar(part, np.array(i0, np.intp), 0.6)]
        count += part.size
        if count > MAX_RING:
            return None
        found.append(part)
    return np.sort(np.concatenate(found)) if found else None


def _ring_center(units: list[Unit], everyone: _Geometry, grp: set[int], c: np.ndarray,
                 radius: float) -> None:
    """Tag ``ring_center`` on the largest unit (the first of equals) outside ``grp``
    within ``radius`` of ``c``, any depth: the flower's heart.

    Only the units whose box offsets are within ``radius`` are measured (a necessary
    condition of the distance, with a margin).
    """
    lim = radius * (1 + 1e-9) + 1e-9
    near = np.flatnonzero((np.abs(everyone.cy - c[0]) <= lim)
                          & (np.abs(everyone.cx - c[1]) <= lim))
    best = None
    for k in near.tolist():
        if k in grp:
            continue
        u = units[k]
        d = float(np.hypot(u.centroid[0] - c[0], u.centroid[1] - c[1]))
        if d <= radius and (best is None or u.area > units[best].area):
            best = k
    if best is not None:
        units[best].tags["ring_center"] = 0.9


# --- matching units to a category's parts ------------------------------------------------
@dataclass(frozen=True)
class PartMatch:
    """The part a unit was matched to.

    Parameters
    ----------
    part : str
        The category's part name.
    role : str
        The role alternative that matched (``"pair+top"``).
    confidence : float
        The smallest confidence of the alternative's terms.
    """

    part: str
    role: str
    confidence: float


def _relation(units: list[Unit], k: int, rel: str, target: set[int]) -> float:
    """How unit ``k`` stands to the units ``target`` (itself not counted among them)."""
    u = units[k]
    if rel == "in":
        return 1.0 if u.parent in target and u.parent != k else 0.0
    near = u.neighbours & target
    near.discard(k)
    for j in near:
        v = units[j]
        dy = u.centroid[0] - v.centroid[0]
        dx = abs(u.centroid[1] - v.centroid[1])
        if rel == "above" and dy < -0.25 * v.height:
            return 0.9
        if rel == "below" and dy > 0.25 * v.height:
            return 0.9
        if rel == "beside" and dx > 0.3 * v.width and abs(dy) <= 0.6 * v.height:
            return 0.9
    return 0.0


#: How much a tag says about which part a unit is (relations count 3, other tags 1): a
#: ring of similar units is as telling as a pair (petals, not leaves), a ground strip or
#: an isolated shape high up as a relation (the sea under a boat is no door).
_WEIGHT = {"main": 2.0, "pair": 2.0, "ring": 2.0, "ground": 3.0, "sky": 3.0, "round": 0.5,
           "big": 0.5, "small": 0.5, "tiny": 0.5}


def _score(units: list[Unit], k: int, alt: str,
           assigned: Mapping[str, set[int]]) -> tuple[float, float]:
    """``(specificity, confidence)`` of a role alternative for unit ``k`` (0, 0 = no)."""
    conf, spec = 1.0, 0.0
    for term in alt.split("+"):
        rel, sep, part = term.partition(":")
        if sep:
            c = _relation(units, k, rel, assigned.get(part, set()))
            spec += 3.0
        else:
            c = units[k].tags.get(term, 0.0)
            spec += _WEIGHT.get(term, 1.0)
        if c <= 0:
            return 0.0, 0.0
        conf = min(conf, c)
    return spec, conf


def match_parts(units: list[Unit], category: Category) -> dict[int, PartMatch]:
    """Match units to a category's parts.

    Units are taken by containment depth, then largest first, so a relation
    (``in:eye``) names a part already matched. Each unit takes the part whose role
    alternative scores highest: its specificity (a tag counts 1, ``main``, ``pair`` and
    ``ring`` 2, ``ground`` and ``sky`` 3, the size and shape tags ``round``, ``big``,
    ``small``, ``tiny`` 0.5, a relation 3), less 0.01 per earlier alternative of the
    same part, plus a
    twentieth of its confidence (the smallest of its terms'); ties go to the part listed
    first. Then every
    unit is revisited with all the others' matches known (a collar ``below:neck`` where
    the neck comes later in the order), until nothing changes (at most three rounds).
    Last, a unit still unmatched that is similar in size and shape to a matched unit of
    the same parent next to it (or sharing a neighbour with it) takes that part, its
    role ``like ROLE`` at 0.8 of the confidence: one more petal, one more fry.

    Parameters
    ----------
    units : list of Unit
        From :func:`infer_units`.
    category : Category
        The category whose parts to match.

    Returns
    -------
    dict
        ``{unit index: PartMatch}`` for the units that matched a part.

    Examples
    --------
    >>> import numpy as np
    >>> from texsketch.segmentation import Regions
    >>> from texsketch.color import load_knowledge
    >>> lab = np.zeros((40, 40), np.int32); lab[4:36, 4:36] = 1
    >>> lab[10:16, 10:16] = 2; lab[10:16, 24:30] = 3
    >>> regions = Regions.from_labels(lab)
    >>> units = infer_units(regions, regions.adjacency())
    >>> m = match_parts(units, load_knowledge().find("cat")[0])
    >>> [(units[k].ids, p.part) for k, p in sorted(m.items())]
    [((1,), 'body'), ((2,), 'eye'), ((3,), 'eye')]
    """
    order = sorted(range(len(units)), key=lambda k: (units[k].depth, -units[k].area, k))
    parts = list(category.parts.values())
    out: dict[int, PartMatch] = {}

    has_main = any("main" in alt.split("+") for p in parts for alt in p.roles)

    def best(k: int, assigned: Mapping[str, set[int]]) -> PartMatch | None:
        top, pick = None, None
        only_main = has_main and "main" in units[k].tags  # the main body is the main part
        for part in parts:
            for ai, alt in enumerate(part.roles):
                if only_main and "main" not in alt.split("+"):
                    continue
                spec, conf = _score(units, k, alt, assigned)
                if spec <= 0:
                    continue
                s = spec + 0.05 * conf - 0.01 * ai
                if top is None or s > top + 1e-9:
                    top, pick = s, PartMatch(part.name, alt, round(float(conf), 2))
                break  # the first alternative of a part that fits is its best
        return pick

    # each part's units matched so far, kept as ``out`` changes: a relation looks at
    # the others (a unit is neither its own parent nor its own neighbour)
    index: dict[str, set[int]] = {}

    def put(k: int, pm: PartMatch | None) -> None:
        old = out.get(k)
        if old is not None:
            index[old.part].discard(k)
        if pm is None:
            out.pop(k, None)
        else:
            out[k] = pm
            index.setdefault(pm.part, set()).add(k)

    for k in order:  # first pass: in order, relations to what is matched so far
        pm = best(k, index)
        if pm is not None:
            put(k, pm)
    for _ in range(3):  # then revisit with every match known, until nothing changes
        changed = False
        for k in order:
            pm = best(k, index)
            if pm != out.get(k):
                changed = True
                put(k, pm)
        if not changed:
            break
    _like_matched(units, order, out)
    return out


def _like_matched(units: list[Unit], order: Sequence[int], out: dict[int, PartMatch]) -> None:
    """A unit still unmatched that is like a matched unit of its parent next to it (or
    sharing a neighbour with it) takes that part (:func:`match_parts`' last step).

    Only the matched units of the same parent are candidates; when there are many, only
    those among the unit's neighbours and the units that list one of its neighbours as
    theirs (every unit that can pass the test).
    """
    by_parent: dict[int | None, set[int]] = {}
    for j in out:
        by_parent.setdefault(units[j].parent, set()).add(j)
    listed: dict[int, set[int]] = {}  # unit -> the units whose neighbours hold it
    for j, v in enumerate(units):
        for n in v.neighbours:
            listed.setdefault(n, set()).add(j)
    for k in order:
        if k in out:
            continue
        u = units[k]
        cands = by_parent.get(u.parent, set())
        if len(cands) > 64:
            near = set(u.neighbours).union(*(listed.get(v, ()) for v in u.neighbours))
            cands = cands & near
        like = [j for j in cands if _similar(units[j], u, 0.5)
                and (j in u.neighbours or u.neighbours & units[j].neighbours)]
        if like:
            j = max(like, key=lambda j: (out[j].confidence, -j))
            out[k] = PartMatch(out[j].part, f"like {out[j].role}",
                               round(0.8 * out[j].confidence, 2))
            by_parent.setdefault(u.parent, set()).add(k)
