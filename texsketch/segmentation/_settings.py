"""Frozen, validated settings of §3.1 (preprocessing, line-art candidates, post-processing).

Every field carries its valid range (``min``/``max`` in the field metadata, checked in
:class:`texsketch._checks.Settings`); the stage functions take their keyword defaults
from these classes, so each default has one home.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from .._checks import Settings, check_number, setting
from ..errors import InputError
from ..masks import MAX_SMOOTH_SIGMA

__all__ = ["PreprocessSettings", "LineartSettings", "SegmentSettings", "MAX_AREA",
           "MAX_SMOOTH_SIGMA"]

#: Largest pixel count accepted for an area threshold (any image is smaller).
MAX_AREA = 2**31 - 1



@dataclass(frozen=True)
class PreprocessSettings(Settings):
    """Contrast normalisation and bilateral filter of §3.1 (see :func:`preprocess`)."""

    where = "preprocess"

    low_percentile: float = setting(0.5, 0.0, 100.0, "gray percentile mapped to ink black",
                                    ref="§3.1 (contrast normalization)")
    high_percentile: float = setting(99.5, 0.0, 100.0, "gray percentile mapped to paper white",
                                     ref="§3.1 (contrast normalization)")
    bilateral_diameter: int = setting(5, 0, 31, "bilateral neighbourhood; 0 = off", units="px",
                                      ref="§3.1 (bilateral filtering)")
    sigma_color: float = setting(0.15, 0.0, 10.0, "range σ in gray levels of [0, 1]",
                                 lo_open=True)
    sigma_space: float = setting(2.0, 0.0, 64.0, "spatial σ, px", lo_open=True)

    def __post_init__(self) -> None:
        super().__post_init__()
        if not self.low_percentile < self.high_percentile:
            raise InputError(
                f"low_percentile, high_percentile: need low < high, "
                f"got {self.low_percentile}, {self.high_percentile}"
            )


@dataclass(frozen=True)
class LineartSettings(Settings):
    """The offline line-art back end (trapped-ball filling + flood fill)."""

    where = "the 'lineart' segmenter"

    ink_threshold: float = setting(0.6, 0.0, 1.0, "gray level below which a pixel is ink",
                                   lo_open=True)
    radii: Sequence[int] = setting((6, 4, 3, 2), 1, 64,
                           "trapped-ball radii, px (1 to 16 of them, each in [1, 64])",
                           any_length=True)
    merge_area: int = setting(24, 0, MAX_AREA, "pieces smaller than this (px) merge")
    contact_ratio: float = setting(0.6, 0.0, 100.0, "interface / inscribed diameter to merge")
    open_width: float = setting(7.0, 0.0, 65536.0, "openings this wide (px) always merge")
    assign_lines: bool = setting(True, doc="give line pixels to the nearest region")

    def __post_init__(self) -> None:
        super().__post_init__()
        r = self.radii
        if isinstance(r, str) or not hasattr(r, "__iter__"):
            raise InputError(f"radii: expected a list of integers, got {r!r}")
        r = tuple(int(check_number(x, "radii", lo=1, hi=64, integer=True)) for x in r)
        if not 1 <= len(r) <= 16:
            raise InputError(f"radii: expected 1 to 16 radii, got {len(r)}")
        object.__setattr__(self, "radii", r)


@dataclass(frozen=True)
class SegmentSettings(Settings):
    """The paper's area and border filters, smoothing, and the paper margin (§3.1)."""

    where = "segment"

    min_area: int = setting(64, 0, MAX_AREA, "regions with fewer pixels are removed",
                            ref="§3.1 (area filter)")
    drop_border: bool = setting(True, doc="remove regions touching the image border",
                                ref="§3.1 (border filter)")
    smooth_sigma: float = setting(1.0, 0.0, MAX_SMOOTH_SIGMA,
                                  "σ (px) of the soft-majority smoothing; 0 = off",
                                  ref="§3.1 (smoothing)")
    margin: int = setting(8, 0, 256, "white paper added around the sketch, px")
