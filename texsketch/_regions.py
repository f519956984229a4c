"""The `Regions` partition every stage after §3.1 works on.

It lives below the stages (exported as :class:`texsketch.segmentation.Regions`): the
§3.3 fields and the §3.4 shader take a partition without importing the segmenter.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, field
from functools import cached_property
from typing import Any

import numpy as np
from numpy.typing import ArrayLike
from scipy import ndimage as ndi

from .errors import InputError
from .masks import label_edges

__all__ = ["Region", "Regions"]


@dataclass(frozen=True)
class Region:
    """Metadata of one region of a :class:`Regions` partition.

    Built by :meth:`Regions.from_labels`; iterate a :class:`Regions` to get them.

    Parameters
    ----------
    id : int
        Label value in :attr:`Regions.labels` (≥ 1).
    area : int
        Number of pixels.
    bbox : tuple of int
        ``(y0, x0, y1, x1)``, half-open: ``labels[y0:y1, x0:x1]`` holds the region.
    touches_border : bool
        Whether any pixel lies on the image border.
    centroid : tuple of float
        ``(y, x)`` mean pixel position.

    Examples
    --------
    >>> lab = np.zeros((4, 6), np.int32); lab[1:3, 2:5] = 7
    >>> r = Regions.from_labels(lab)[7]
    >>> r.area, r.bbox, r.touches_border, r.centroid
    (6, (1, 2, 3, 5), False, (1.5, 3.0))
    >>> lab[r.slices].tolist()
    [[7, 7, 7], [7, 7, 7]]
    """

    id: int
    area: int
    bbox: tuple[int, int, int, int]
    touches_border: bool
    centroid: tuple[float, float]

    @property
    def slices(self) -> tuple[slice, slice]:
        """Slices of the bounding box, for ``array[region.slices]``."""
        y0, x0, y1, x1 = self.bbox
        return slice(y0, y1), slice(x0, x1)


@dataclass(frozen=True)
class Regions:
    """A partition of the sketch into regions (§3.1).

    Use :meth:`from_labels` to build one; the metadata is derived from the labels. A
    ``Regions`` is a read-only sequence of :class:`Region` records (``len``, iteration in
    label order, ``regions[region_id]``).

    Parameters
    ----------
    labels : (H, W) ndarray of int32
        0 = no region (background, or line pixels not assigned to a region);
        ``k ≥ 1`` = region ``k``. Labels need not be consecutive. Read-only.
    regions : tuple of Region
        The metadata of every label present, in ascending id order.
    method : str
        The segmentation back end that produced it.
    params : dict
        The settings it was produced with (for provenance; not compared by ``==``).

    See Also
    --------
    texsketch.segment : Builds one from a sketch.

    References
    ----------
    .. [1] TexSketch, §3.1 "Sketch Segmentation": the closed region proposals R_1 … R_N.

    Examples
    --------
    >>> lab = np.array([[1, 1, 0], [0, 2, 2]], np.int32)
    >>> regions = Regions.from_labels(lab, method="lineart")
    >>> len(regions), regions.ids, regions.shape, regions.method
    (2, [1, 2], (2, 3), 'lineart')
    >>> regions.foreground.astype(int).tolist()
    [[1, 1, 0], [0, 1, 1]]
    """

    labels: np.ndarray
    regions: tuple[Region, ...]
    method: str = "unknown"
    params: dict[str, Any] = field(default_factory=dict, compare=False, repr=False)

    # construction ---------------------------------------------------------------------
    @classmethod
    def from_labels(cls, labels: ArrayLike, *, method: str = "unknown",
                    params: dict[str, Any] | None = None) -> Regions:
        """Build a partition from a label map, computing every region's metadata.

        Parameters
        ----------
        labels : (H, W) array_like of int
            Non-negative labels, 0 = no region; copied (as int32, read-only).
        method : str
            The back end that produced them, for provenance.
        params : dict, optional
            The settings they were produced with, for provenance (copied).

        Returns
        -------
        Regions
            One :class:`Region` per label present.

        Raises
        ------
        InputError
            Not a 2-D integer map, or negative labels.

        Examples
        --------
        >>> lab = np.zeros((4, 5), np.int32); lab[1:3, 1:3] = 1; lab[:, 4] = 2
        >>> r = Regions.from_labels(lab)
        >>> [(x.id, x.area, x.bbox, x.touches_border) for x in r]
        [(1, 4, (1, 1, 3, 3), False), (2, 4, (0, 4, 4, 5), True)]
        """
        labels = np.asarray(labels)
        if labels.ndim != 2:
            raise InputError(f"labels: expected a 2-D label map, got shape {labels.shape}")
        if not np.issubdtype(labels.dtype, np.integer):
            raise InputError(f"labels: expected an integer label map, got dtype {labels.dtype}")
        if labels.size and labels.min() < 0:
            raise InputError("labels: negative labels are not allowed (0 = no region)")
        labels = np.ascontiguousarray(labels, dtype=np.int32).copy()
        labels.setflags(write=False)
        regions = []
        h, w = labels.shape
        objs = ndi.find_objects(labels) if labels.size else []
        for i, sl in enumerate(objs, start=1):
            if sl is None:
                continue
            ys, xs = np.nonzero(labels[sl] == i)
            y0, x0, y1, x1 = sl[0].start, sl[1].start, sl[0].stop, sl[1].stop
            regions.append(
                Region(
                    id=i,
                    area=int(ys.size),
                    bbox=(y0, x0, y1, x1),
                    # the bounding box is tight, so it reaches an edge only if a pixel does
                    touches_border=bool(y0 == 0 or x0 == 0 or y1 == h or x1 == w),
                    centroid=(float(ys.mean() + y0), float(xs.mean() + x0)),
                )
            )
        return cls(labels=labels, regions=tuple(regions), method=method, params=dict(params or {}))

    # container protocol -----------------------------------------------------------------
    def __len__(self) -> int:
        return len(self.regions)

    def __iter__(self) -> Iterator[Region]:
        return iter(self.regions)

    def __getitem__(self, region_id: int) -> Region:
        try:
            return self._by_id[region_id]
        except (KeyError, TypeError):
            raise KeyError(region_id) from None

    @cached_property
    def _by_id(self) -> dict[int, Region]:
        """``{id: Region}``, built on the first lookup (a lookup is O(1), not O(n))."""
        return {r.id: r for r in self.regions}

    @property
    def shape(self) -> tuple[int, int]:
        """``(H, W)`` of the label map."""
        h, w = self.labels.shape
        return h, w

    @property
    def ids(self) -> list[int]:
        """Region ids in ascending order."""
        return [r.id for r in self.regions]

    def mask(self, region_id: int) -> np.ndarray:
        """Boolean ``(H, W)`` mask of one region.

        Parameters
        ----------
        region_id : int
            One of :attr:`ids`.

        Returns
        -------
        (H, W) ndarray of bool
            ``labels == region_id``.

        Raises
        ------
        KeyError
            ``region_id`` is not a region of the partition.
        """
        self[region_id]
        return self.labels == region_id

    @property
    def foreground(self) -> np.ndarray:
        """Boolean mask of all regions (the drawing's colored area)."""
        return self.labels > 0

    # topology ----------------------------------------------------------------------------
    def adjacency(self, *, connectivity: int = 2, gap: int = 3) -> dict[int, set[int]]:
        """Region adjacency graph.

        Two regions are adjacent when some pixels of each lie within ``gap`` pixels
        of each other (Chebyshev distance for ``connectivity=2``, city-block for 1),
        so regions separated by an unassigned line of width < ``gap`` count as
        neighbours.

        Parameters
        ----------
        connectivity : {1, 2}
            2: Chebyshev distance (8-neighbourhood), 1: city-block (4-neighbourhood).
        gap : int
            Largest distance, in pixels (≥ 1), between pixels of adjacent regions.

        Returns
        -------
        dict of int to set of int
            ``{region_id: set of neighbouring ids}`` for every region.

        Raises
        ------
        InputError
            ``gap < 1`` or ``connectivity`` not 1 or 2.

        Examples
        --------
        >>> lab = np.array([[1, 1, 0, 2], [1, 1, 0, 2], [3, 3, 3, 3]], np.int32)
        >>> g = Regions.from_labels(lab).adjacency(gap=2)
        >>> sorted(g[1]), sorted(g[2]), sorted(g[3])
        ([2, 3], [1, 3], [1, 2])
        """
        if gap < 1:
            raise InputError(f"gap: must be ≥ 1, got {gap}")
        if connectivity not in (1, 2):
            raise InputError(f"connectivity: must be 1 or 2, got {connectivity}")
        key = (connectivity, gap)
        if key not in self._graphs:  # the partition is immutable: computed once per key
            self._graphs[key] = self._adjacency(*key)
        return {i: set(nb) for i, nb in self._graphs[key].items()}  # the caller's own sets

    @cached_property
    def _graphs(self) -> dict[tuple[int, int], dict[int, set[int]]]:
        """The adjacency graphs computed so far, by ``(connectivity, gap)``."""
        return {}

    def _adjacency(self, connectivity: int, gap: int) -> dict[int, set[int]]:
        """:meth:`adjacency`, computed."""
        graph: dict[int, set[int]] = {r.id: set() for r in self.regions}
        lab = self.labels
        h, w = lab.shape
        padded = np.pad(lab, gap)
        offsets = [
            (dy, dx)
            for dy in range(0, gap + 1)
            for dx in range(-gap, gap + 1)
            if (dy > 0 or dx > 0)
            and (max(abs(dy), abs(dx)) if connectivity == 2 else abs(dy) + abs(dx)) <= gap
        ]
        n = int(lab.max()) + 1
        # only pixels next to another label can have a neighbour within `gap`
        edge = self.boundaries(mode="inner")
        ys, xs = np.nonzero(edge)
        pw = w + 2 * gap
        here = lab[ys, xs].astype(np.int64)
        flat = padded.ravel()
        base = (ys + gap) * pw + (xs + gap)
        codes = []
        for dy, dx in offsets:
            for sy, sx in ((dy, dx), (-dy, -dx)):
                b = flat[base + sy * pw + sx].astype(np.int64)
                sel = (b > 0) & (b != here)
                if sel.any():
                    lo = np.minimum(here[sel], b[sel])
                    codes.append(lo * n + np.maximum(here[sel], b[sel]))
        if codes:
            for code in np.unique(np.concatenate(codes)):
                i, j = divmod(int(code), n)
                graph[i].add(j)
                graph[j].add(i)
        return graph

    def boundaries(self, *, mode: str = "inner") -> np.ndarray:
        """Boolean map of region boundary pixels.

        Parameters
        ----------
        mode : {"inner", "outer", "thick"}
            ``"inner"``: region pixels with a 4-neighbour outside the region (the set E
            of §3.3 for each region). ``"outer"``: pixels outside a region next to it.
            ``"thick"``: both.

        Returns
        -------
        (H, W) ndarray of bool
            The boundary pixels.

        Raises
        ------
        InputError
            An unknown ``mode``.

        Examples
        --------
        >>> lab = np.zeros((3, 4), np.int32); lab[:, 2:] = 1
        >>> Regions.from_labels(lab).boundaries().astype(int).tolist()
        [[0, 0, 1, 1], [0, 0, 1, 1], [0, 0, 1, 1]]
        >>> Regions.from_labels(lab).boundaries(mode="outer").astype(int).tolist()
        [[0, 1, 0, 0], [0, 1, 0, 0], [0, 1, 0, 0]]
        """
        if mode not in ("inner", "outer", "thick"):
            raise InputError(f"mode: expected 'inner', 'outer' or 'thick', got {mode!r}")
        c = self.labels
        if mode != "outer":
            inner = (c > 0) & label_edges(c)
            if mode == "inner":
                return inner
        lab = np.pad(c, 1, mode="constant")
        nbrs = (lab[:-2, 1:-1], lab[2:, 1:-1], lab[1:-1, :-2], lab[1:-1, 2:])
        outer = np.logical_or.reduce([(n > 0) & (n != c) for n in nbrs])
        return outer if mode == "outer" else inner | outer
