"""Offline line-art segmentation: trapped-ball filling + flood fill (§3.1, ``method="lineart"``).

The trapped-ball method (Zhang et al., "An effective coloring method for cartoon
images", 2009) rolls a ball of radius r through the white space: a ball centre must be
more than r pixels from any ink or already-filled pixel, so a fill cannot escape
through a gap narrower than about 2r. Radii decrease so that narrow areas are still
reached once the wide ones are filled. What no ball reaches is flood-filled; small
fragments merge into the neighbour they share most border with; finally the line
pixels are given to the nearest region so that masks reach the middle of the lines.
"""

from __future__ import annotations

from collections.abc import Sequence

import cv2
import numpy as np
from numpy.typing import ArrayLike
from scipy import ndimage as ndi

from ..errors import InputError
from ._settings import LineartSettings

_D = LineartSettings

__all__ = ["segment_lineart", "ink_mask", "trapped_ball_fill"]


def ink_mask(sketch: ArrayLike, *, ink_threshold: float = _D.ink_threshold) -> np.ndarray:
    """The ink of a sketch: pixels darker than ``ink_threshold``.

    Parameters
    ----------
    sketch : (H, W) array_like
        Grayscale sketch in [0, 1], 1 = paper white.
    ink_threshold : float
        Gray level in (0, 1) below which a pixel is ink.

    Returns
    -------
    (H, W) ndarray of bool
        True on ink.

    Raises
    ------
    InputError
        ``ink_threshold`` outside (0, 1).

    Examples
    --------
    >>> ink_mask(np.array([[0.0, 0.59, 0.61, 1.0]])).tolist()
    [[True, True, False, False]]
    """
    if not 0.0 < ink_threshold < 1.0:
        raise InputError(f"ink_threshold: must lie in (0, 1), got {ink_threshold}")
    return np.asarray(sketch) < ink_threshold


def _components(mask: np.ndarray) -> tuple[np.ndarray, int]:
    """4-connected components of a boolean mask (OpenCV; same partition as ndi.label)."""
    n, lab = cv2.connectedComponents(mask.astype(np.uint8), connectivity=4, ltype=cv2.CV_32S)
    return lab, n - 1


def _disk(r: int) -> np.ndarray:
    y, x = np.mgrid[-r : r + 1, -r : r + 1]
    return (x * x + y * y <= r * r).astype(np.uint8)


def trapped_ball_fill(free: np.ndarray, radii: Sequence[int] = _D.radii) -> np.ndarray:
    """Label the free (non-ink) space with trapped balls of decreasing radius.

    Parameters
    ----------
    free : (H, W) ndarray of bool
        True where there is no ink.
    radii : sequence of int
        Ball radii, tried in decreasing order. The largest blocks gaps up to about
        twice its size; each later radius fills what the earlier ones could not reach.

    Returns
    -------
    (H, W) ndarray of int32
        Labels 1..N of the filled areas; 0 where no ball reached (ink, thin slivers).

    Raises
    ------
    InputError
        No radius, or one below 1.

    Examples
    --------
    A line with a 3-pixel gap: a ball of radius 4 cannot pass it and fills each side
    apart; one of radius 1 leaks through and fills both as one.

    >>> s = np.ones((24, 40), np.float32); s[:, 19:21] = 0; s[10:13, 19:21] = 1
    >>> free = ~ink_mask(s)
    >>> [int(n) for n in np.bincount(trapped_ball_fill(free, (4,)).ravel())]
    [42, 459, 459]
    >>> [int(n) for n in np.bincount(trapped_ball_fill(free, (1,)).ravel())]
    [42, 918]
    """
    radii = sorted({int(r) for r in radii}, reverse=True)
    if not radii or radii[-1] < 1:
        raise InputError(f"radii: need positive integer ball radii, got {radii}")
    labels = np.zeros(free.shape, np.int32)
    unfilled = free.astype(np.uint8)  # 1 where no ink and not filled yet
    n_total = 0
    for r in radii:
        if not unfilled.any():
            break
        # distance to the nearest ink or already-filled pixel (5×5 chamfer, < 2 % error)
        dt = cv2.distanceTransform(unfilled, cv2.DIST_L2, cv2.DIST_MASK_5)
        centres = dt > r
        comp, n = _components(centres)
        if n == 0:
            continue
        # every ball centred on `centres` lies entirely in unfilled space, so growing a
        # component by r cannot cross a line; overlaps of two balls go to the larger label
        dtype = np.uint16 if n < 65535 else np.float32  # types cv2.dilate supports
        grown = cv2.dilate(comp.astype(dtype), _disk(r)).astype(np.int32)
        new = (grown > 0) & (unfilled > 0)
        labels[new] = grown[new] + n_total
        unfilled[new] = 0
        n_total += n
    return labels


def _merge_fragments(labels: np.ndarray, free: np.ndarray, merge_area: int) -> np.ndarray:
    """Flood-fill unreached free space, then merge small pieces into a touching region.

    A small piece (fewer than ``merge_area`` pixels: a sliver in a corner, the pixels of
    a gap) merges into the 4-neighbouring region it shares the longest border with,
    preferring regions that are not small themselves; repeated so chains of slivers
    resolve. Only the pixels of pieces that start small are ever looked at.
    """
    rest = free & (labels == 0)
    frag, n = _components(rest)
    out = labels.copy()
    if n:
        out[rest] = frag[rest] + labels.max()
    w = out.shape[1]
    padded = np.pad(out, 1).ravel()  # 0 frame: no bounds checks for neighbours
    areas = np.bincount(padded).astype(np.float64)
    areas[0] = np.inf
    small0 = areas < merge_area
    idx = np.flatnonzero(small0[padded])
    if not idx.size:
        return out
    here = padded[idx]
    nbrs = [padded[idx + d] for d in (1, -1, w + 2, -(w + 2))]
    lut = np.arange(areas.size, dtype=np.int64)  # label -> the label it merged into
    for _ in range(4):
        grouped = np.bincount(lut, weights=areas, minlength=areas.size)
        small = grouped < merge_area
        small[0] = False
        p = np.tile(lut[here], 4)
        q = lut[np.concatenate(nbrs)]
        # into a large neighbour, or a small one with a smaller id: merges among small
        # pieces then always run downhill, so they cannot swap or cycle
        sel = small[p] & (q > 0) & (p != q) & ~(small[q] & (q > p))
        if not sel.any():
            break
        code = p[sel] * areas.size + q[sel]
        ucode, counts = np.unique(code, return_counts=True)
        src, dst = ucode // areas.size, ucode % areas.size
        # prefer merging into a large neighbour; among those, the longest shared border
        score = counts + np.where(small[dst], 0, 1_000_000)
        order = np.lexsort((-score, src))
        src, dst = src[order], dst[order]
        first = np.ones(src.size, bool)
        first[1:] = src[1:] != src[:-1]
        step = np.arange(areas.size, dtype=np.int64)
        step[src[first]] = dst[first]
        for _ in range(areas.size):  # follow chains of small pieces to their end
            nxt = step[step]
            if np.array_equal(nxt, step):
                break
            step = nxt
        lut = step[lut]
    lut = lut.astype(np.int32)
    return lut[out]


def _merge_constrictions(
    labels: np.ndarray, free: np.ndarray, contact_ratio: float, open_width: float,
    rounds: int = 3,
) -> np.ndarray:
    """Merge fills that one area was split into at a constriction.

    Different areas of a line drawing are separated by ink, so two fills that touch
    directly do so either through a gap in a line or because no ball could pass a
    narrow part of one area. A gap is narrow compared with the areas on both sides;
    a constriction is about as wide as the narrower area itself. A fill merges into
    a touching, wider fill when the longest connected stretch of their interface is
    at least ``contact_ratio`` times its own inscribed diameter (twice its largest
    distance to ink), or at least ``open_width`` pixels: an opening that wide is never
    a gap in a line. Each fill merges into at most one neighbour per round, so a
    sliver in a gap can never bridge the two areas on either side of it.
    """
    dt = cv2.distanceTransform(free.astype(np.uint8), cv2.DIST_L2, cv2.DIST_MASK_5)
    h, w = labels.shape
    np.minimum(dt, np.float32(h + w), out=dt)  # no ink at all gives "infinite" distances
    n = int(labels.max()) + 1
    width = np.zeros(n, np.float32)  # inscribed diameter per label; a merge keeps the max
    np.maximum.at(width, labels.ravel(), dt.ravel())
    width *= 2.0
    for _ in range(rounds):
        pair_parts, where_parts = [], []
        for a, b in ((labels[:, :-1], labels[:, 1:]), (labels[:-1, :], labels[1:, :])):
            sel = (a > 0) & (b > 0) & (a != b)
            pair_parts.append(
                np.stack([np.minimum(a[sel], b[sel]), np.maximum(a[sel], b[sel])], 1))
            ys, xs = np.nonzero(sel)
            where_parts.append(ys * w + xs)
        pairs, where = np.concatenate(pair_parts), np.concatenate(where_parts)
        if not len(pairs):
            break
        codes = pairs[:, 0].astype(np.int64) * n + pairs[:, 1]
        ucodes, inverse, counts = np.unique(codes, return_inverse=True, return_counts=True)
        uniq = np.stack([ucodes // n, ucodes % n], 1)
        # the narrower fill of each pair is the one that may merge into the other
        narrow = np.where(width[uniq[:, 0]] <= width[uniq[:, 1]], uniq[:, 0], uniq[:, 1])
        wide = np.where(narrow == uniq[:, 0], uniq[:, 1], uniq[:, 0])
        need = np.minimum(contact_ratio * width[narrow], open_width)
        best: dict[int, tuple[int, int]] = {}  # narrow label -> (contact, wide label)
        cand = np.nonzero(counts >= need)[0]
        if cand.size:
            # the longest connected stretch of each candidate interface (several gaps do
            # not add up): one 8-connected labelling of all candidate interface pixels
            sel = np.isin(inverse, cand)
            k_sel, pos = inverse[sel].astype(np.int64), where[sel].astype(np.int64)
            code = np.unique(k_sel * (h * w) + pos)  # distinct (pair, pixel)
            k_u, pos_u = code // (h * w), code % (h * w)
            ys, xs = pos_u // w, pos_u % w
            y0, x0 = ys.min(), xs.min()  # label inside the candidates' bounding box only
            mask = np.zeros((ys.max() - y0 + 1, xs.max() - x0 + 1), bool)
            mask[ys - y0, xs - x0] = True
            seg, _ = ndi.label(mask, structure=np.ones((3, 3)))
            comp = seg[ys - y0, xs - x0].astype(np.int64)
            kc, size = np.unique(k_u * (seg.max() + 1) + comp, return_counts=True)
            longest = np.zeros(len(uniq), np.int64)
            np.maximum.at(longest, kc // (seg.max() + 1), size)
            for k in cand.tolist():
                contact = int(longest[k])
                if contact >= need[k] and contact > best.get(int(narrow[k]), (0, 0))[0]:
                    best[int(narrow[k])] = (contact, int(wide[k]))
        if not best:
            break
        parent = np.arange(n, dtype=np.int32)
        for child, (_, p) in best.items():
            parent[child] = p
        for _ in range(n):  # follow chains child -> parent -> ... to the root
            nxt = parent[parent]
            if np.array_equal(nxt, parent):
                break
            parent = nxt
        np.maximum.at(width, parent, width.copy())
        labels = parent[labels]
    return labels


def _assign_lines(labels: np.ndarray, ink: np.ndarray) -> np.ndarray:
    """Give every ink pixel the label of the nearest labelled pixel (masks meet mid-line)."""
    unlabeled = (labels == 0).astype(np.uint8)
    if not unlabeled.any() or not (labels > 0).any():
        return labels
    _, nearest = cv2.distanceTransformWithLabels(
        unlabeled, cv2.DIST_L2, 5, labelType=cv2.DIST_LABEL_PIXEL
    )
    # DIST_LABEL_PIXEL numbers the zero pixels (our labelled pixels) 1.. in raster order
    seeds = np.concatenate([[0], labels[labels > 0]])
    out = labels.copy()
    fill = ink & (labels == 0)
    out[fill] = seeds[nearest[fill]]
    return out


def segment_lineart(
    sketch: ArrayLike,
    *,
    ink_threshold: float = _D.ink_threshold,
    radii: Sequence[int] = _D.radii,
    merge_area: int = _D.merge_area,
    contact_ratio: float = _D.contact_ratio,
    open_width: float = _D.open_width,
    assign_lines: bool = _D.assign_lines,
) -> np.ndarray:
    """Candidate regions of a (preprocessed) line drawing, background included.

    The ``"lineart"`` back end of :func:`~texsketch.segmentation.segment` (offline, the
    default): ``segment(sketch, method="lineart", **options)`` preprocesses the sketch,
    calls this function with ``options`` and filters and smooths its candidates. Call it
    directly to see the back end's raw output.

    Parameters
    ----------
    sketch : (H, W) ndarray of float
        Preprocessed sketch in [0, 1], 1 = paper white.
    ink_threshold : float
        Gray level below which a pixel is ink (see :func:`ink_mask`).
    radii : sequence of int
        Trapped-ball radii (see :func:`trapped_ball_fill`). Gaps up to about
        ``2 * max(radii)`` pixels in a closed outline do not leak.
    merge_area : int
        Pieces smaller than this many pixels — slivers in corners, the pixels of a
        gap — merge into the touching region they share the longest border with.
    contact_ratio : float
        Two touching fills are one area split at a constriction, and merge, when their
        interface is at least this fraction of the narrower fill's inscribed diameter;
        otherwise the opening is a gap in a line and keeps them apart (see
        ``_merge_constrictions``).
    open_width : float
        Touching fills always merge through an opening at least this wide (in
        4-adjacent pixel pairs): gaps in lines are narrower (1–4 px in freehand sketches).
    assign_lines : bool
        Give line pixels to the nearest region (on by default), so masks reach the
        middle of the lines.

    Returns
    -------
    (H, W) ndarray of int32
        0 = unassigned ink (only when ``assign_lines`` is False).

    Raises
    ------
    InputError
        A setting out of range (:class:`LineartSettings`).

    Examples
    --------
    The two sides of a line with a 3-pixel gap stay apart, and the line is shared out
    between them:

    >>> s = np.ones((24, 40), np.float32); s[:, 19:21] = 0; s[10:13, 19:21] = 1
    >>> [int(n) for n in np.bincount(segment_lineart(s).ravel())]
    [0, 480, 480]
    >>> [int(n) for n in np.bincount(segment_lineart(s, assign_lines=False).ravel())]
    [42, 459, 459]
    """
    cfg = LineartSettings(ink_threshold=ink_threshold, radii=radii, merge_area=merge_area,
                          contact_ratio=contact_ratio, open_width=open_width,
                          assign_lines=assign_lines)
    ink = ink_mask(sketch, ink_threshold=cfg.ink_threshold)
    free = ~ink
    labels = trapped_ball_fill(free, cfg.radii)
    labels = _merge_fragments(labels, free, cfg.merge_area)
    labels = _merge_constrictions(labels, free, cfg.contact_ratio, cfg.open_width)
    if cfg.assign_lines:
        labels = _assign_lines(labels, ink)
    return labels
