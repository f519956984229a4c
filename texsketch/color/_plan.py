"""The `ColorPlan` type: one explainable base color per region (§3.2)."""

from __future__ import annotations

import json
from collections.abc import Iterator, Mapping
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import InputError
from ._convert import hsl_to_rgb, rgb_to_hex

__all__ = ["RegionColor", "ColorPlan", "SOURCES"]

#: Which back end made a choice.
SOURCES = ("vlm", "semantic", "heuristic", "palette", "user", "fallback")


@dataclass(frozen=True)
class RegionColor:
    """The base albedo color of one region, with the reasons for it.

    The fields are those of the paper's JSON answer (Appendix A), with S and L on the
    [0, 1] scale of §3.2 (the VLM's 0–100 divided by 100).

    Parameters
    ----------
    region_id : int
        Label in :attr:`Regions.labels`.
    h : float
        Hue in degrees, [0, 360].
    s : float
        Saturation in [0, 1].
    l : float
        Lightness in [0, 1].
    identified_object : str
        What was identified in the region.
    palette_concept : str
        The palette concept the color belongs to.
    rationale : str
        Why this color.
    source : str
        The back end that chose it, one of :data:`SOURCES`.
    error : str or None
        Why the preferred back end failed, when ``source == "fallback"``.

    Raises
    ------
    InputError
        When H, S or L is out of range or ``source`` is unknown.

    Examples
    --------
    >>> c = RegionColor(3, 210.0, 0.5, 0.4, "sky", "calm", "blue sky")
    >>> c.hex, c.source
    ('#336699', 'heuristic')
    """

    region_id: int
    h: float
    s: float
    l: float
    identified_object: str = ""
    palette_concept: str = ""
    rationale: str = ""
    source: str = "heuristic"
    error: str | None = None

    def __post_init__(self) -> None:
        if not (0.0 <= self.h <= 360.0):
            raise InputError(f"H of region {self.region_id}: {self.h} is outside [0, 360]")
        for name in ("s", "l"):
            v = getattr(self, name)
            if not (0.0 <= v <= 1.0):
                raise InputError(
                    f"{name.upper()} of region {self.region_id}: {v} is outside [0, 1]"
                )
        if self.source not in SOURCES:
            raise InputError(f"source: {self.source!r} is not one of {', '.join(SOURCES)}")

    @property
    def hsl(self) -> tuple[float, float, float]:
        """``(h, s, l)``: hue in degrees, saturation and lightness in [0, 1]."""
        return (self.h, self.s, self.l)

    @property
    def rgb(self) -> tuple[float, float, float]:
        """``(r, g, b)`` in [0, 1] (:func:`~texsketch.color.hsl_to_rgb`)."""
        r, g, b = (float(v) for v in hsl_to_rgb(self.h, self.s, self.l))
        return r, g, b

    @property
    def hex(self) -> str:
        """The color as ``"#rrggbb"``."""
        return rgb_to_hex(self.rgb)


@dataclass(frozen=True)
class ColorPlan:
    """Base colors for every region of a partition, in processing order (§3.2).

    Iterating gives the :class:`RegionColor` records; ``plan[region_id]`` looks one up
    by region id and ``region_id in plan`` tests for one.

    Parameters
    ----------
    colors : tuple of RegionColor
        One per region, in processing order (largest region first).
    method : str
        The planner that made the plan (``"heuristic"``, ``"vlm"``, ``"palette"``,
        ``"user"``).
    params : dict
        The planner's settings and statistics, for provenance (not compared by ``==``).

    Examples
    --------
    >>> plan = ColorPlan((RegionColor(2, 0.0, 1.0, 0.5), RegionColor(1, 120.0, 1.0, 0.25)))
    >>> len(plan), plan[1].hex, 3 in plan
    (2, '#008000', False)
    """

    colors: tuple[RegionColor, ...]
    method: str = "heuristic"
    params: dict[str, Any] = field(default_factory=dict, compare=False)

    def __len__(self) -> int:
        return len(self.colors)

    def __iter__(self) -> Iterator[RegionColor]:
        return iter(self.colors)

    def __getitem__(self, region_id: int) -> RegionColor:
        for c in self.colors:
            if c.region_id == region_id:
                return c
        raise KeyError(region_id)

    def __contains__(self, region_id: object) -> bool:
        return any(c.region_id == region_id for c in self.colors)

    def hsl_maps(
        self, labels: ArrayLike
    ) -> tuple[NDArray[np.float32], NDArray[np.float32], NDArray[np.float32]]:
        """Per-pixel base H, S and L maps of a label map.

        Parameters
        ----------
        labels : (H, W) array_like of int
            The region label map (0 = no region), e.g. :attr:`Regions.labels`.

        Returns
        -------
        h : (H, W) ndarray of float32
            Hue in degrees; 0 where there is no region.
        s : (H, W) ndarray of float32
            Saturation in [0, 1]; 0 where there is no region.
        l : (H, W) ndarray of float32
            Lightness in [0, 1]; 0 where there is no region.

        Raises
        ------
        InputError
            If a region of ``labels`` has no color in the plan.
        """
        labels = np.asarray(labels)
        lut = self.hsl_lut(labels)
        h, s, l = (np.ascontiguousarray(lut[:, c])[labels] for c in range(3))
        return h, s, l

    def hsl_lut(self, labels: ArrayLike) -> NDArray[np.float32]:
        """The H, S, L of every label of a label map, as a lookup table.

        Parameters
        ----------
        labels : (H, W) array_like of int
            The region label map (0 = no region).

        Returns
        -------
        (max label + 1, 3) ndarray of float32
            Row i is the H (degrees), S, L of region i; 0 for label 0 and for ids that
            do not occur. ``lut[:, c][labels]`` is :meth:`hsl_maps`' map c.

        Raises
        ------
        InputError
            If a region of ``labels`` has no color in the plan.
        """
        labels = np.asarray(labels)
        n = int(labels.max()) + 1 if labels.size else 1
        lut = np.zeros((n, 3), np.float32)
        have = np.zeros(n, bool)
        have[0] = True
        for c in self.colors:
            if c.region_id < n:
                lut[c.region_id] = c.hsl
                have[c.region_id] = True
        present = np.flatnonzero(np.bincount(labels.ravel(), minlength=n))
        missing = [int(i) for i in present if not have[i]]
        if missing:
            raise InputError(f"color plan: no color for region(s) {missing}")
        return lut

    def flat_image(
        self, labels: ArrayLike, *, paper: tuple[float, float, float] = (1.0, 1.0, 1.0)
    ) -> NDArray[np.float32]:
        """The flat-colored image: each region in its base color.

        Parameters
        ----------
        labels : (H, W) array_like of int
            The region label map (0 = no region).
        paper : tuple of 3 floats
            RGB in [0, 1] of the pixels of no region.

        Returns
        -------
        (H, W, 3) ndarray of float32
            RGB in [0, 1].
        """
        labels = np.asarray(labels)
        lut = self.hsl_lut(labels)
        # hsl_to_rgb is per pixel, so once per label gives every pixel's bytes; each
        # label's entry is repeated so that the table takes the 2-D path an image of
        # this size takes (OpenCV), with a column of each entry's own value
        rep = max(64, -(-4097 // len(lut))) if labels.ndim == 2 and labels.size > 4096 else 1
        if rep == 1:
            rgb = hsl_to_rgb(*(lut[:, c][labels] for c in range(3)))
        else:
            cols = (np.repeat(lut[:, c : c + 1], rep, axis=1) for c in range(3))
            rgb_lut = np.ascontiguousarray(hsl_to_rgb(*cols)[:, rep // 2])
            rgb_lut[0] = paper
            return rgb_lut[labels]
        rgb[labels == 0] = paper
        return rgb

    # serialisation ------------------------------------------------------------------------
    def to_dict(self) -> dict[str, Any]:
        """The plan as JSON-ready data (:meth:`from_dict` reads it back).

        Returns
        -------
        dict
            ``method``, ``params`` and ``colors`` (one dict of the :class:`RegionColor`
            fields per region, plus its ``hex``).
        """
        return {
            "method": self.method,
            "params": self.params,
            "colors": [asdict(c) | {"hex": c.hex} for c in self.colors],
        }

    def to_json(self, **kw: Any) -> str:
        """The plan as JSON text (:meth:`to_dict`).

        Parameters
        ----------
        **kw
            Options of :func:`json.dumps`; ``indent`` defaults to 2.

        Returns
        -------
        str
            The JSON document.
        """
        kw.setdefault("indent", 2)
        return json.dumps(self.to_dict(), **kw)

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> ColorPlan:
        """A plan from :meth:`to_dict`'s data (extra keys such as ``hex`` are ignored).

        Parameters
        ----------
        d : mapping
            ``colors`` (a list of dicts of :class:`RegionColor` fields), optionally
            ``method`` (default ``"user"``) and ``params``.

        Returns
        -------
        ColorPlan
            The plan; every color is validated as on construction.
        """
        fields = set(RegionColor.__dataclass_fields__)
        colors = tuple(
            RegionColor(**{k: v for k, v in c.items() if k in fields}) for c in d["colors"]
        )
        return cls(colors=colors, method=d.get("method", "user"), params=d.get("params", {}))
