"""Frozen, validated settings of the §3.2 planners (heuristic, VLM client, palette).

Each numeric field carries a finite valid range in its metadata, checked in one place
(:class:`texsketch._checks.Settings`); NaN and ±inf are refused by name.

>>> PaletteSettings(order="bogus")
Traceback (most recent call last):
...
texsketch.errors.InputError: order: unknown 'bogus'; valid: area, lightness
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from .._checks import Settings, check_number, setting
from ..errors import InputError

__all__ = ["ColorSettings", "SemanticSettings", "HeuristicSettings", "VlmSettings",
           "PaletteSettings", "PLANNER_NAMES", "DELTA_E_MIN",
           "SATURATION_RANGE", "LIGHTNESS_RANGE", "RESPONSE_FORMATS", "PALETTE_ORDERS",
           "REFERENCE_COLORS"]

#: Default minimum CIEDE2000 difference between the colors of adjacent regions.
DELTA_E_MIN = 20.0
#: HSL saturation and lightness ranges typical of flat illustration colors.
SATURATION_RANGE = (0.30, 0.68)
LIGHTNESS_RANGE = (0.40, 0.80)
#: Structured-output modes of the VLM request, tried in this order by ``"auto"``.
RESPONSE_FORMATS = ("json_schema", "json_object", "none")
#: How the palette planner orders a palette before matching it to the regions' areas.
PALETTE_ORDERS = ("area", "lightness")
#: Colors taken from a reference image when ``k`` is not given (fewer for fewer regions).
REFERENCE_COLORS = 8


def _pair(name: str, rng: Sequence[float], lo: float = 0.0,
          hi: float = 1.0) -> tuple[float, float]:
    if isinstance(rng, str) or not hasattr(rng, "__len__") or len(rng) != 2:
        raise InputError(f"{name}: expected a (min, max) pair, got {rng!r}")
    a, b = (check_number(v, name, lo=lo, hi=hi) for v in rng)
    if not a <= b:
        raise InputError(f"{name}: expected {lo} <= min <= max <= {hi}, got {rng!r}")
    return a, b


#: The §3.2 planners' names, the default first.
PLANNER_NAMES = ("semantic", "heuristic", "vlm", "palette", "user")


@dataclass(frozen=True)
class ColorSettings(Settings):
    """Stage settings of §3.2 (:func:`texsketch.color.plan_colors`): which planner.

    The one home of the colour-method default, read by ``plan_colors``, ``colorize``,
    ``generate`` and the command line.
    """

    where = "plan_colors"

    method: str = setting(PLANNER_NAMES[0], choices=PLANNER_NAMES,
                          doc="colour planner: 'semantic' (category knowledge, offline), "
                          "'heuristic' (harmony), 'vlm' (the paper's model), 'palette', "
                          "'user'", ref="§3.2")


@dataclass(frozen=True)
class SemanticSettings(Settings):
    """Settings of the semantic planner (:func:`texsketch.color.plan_semantic`).

    It also takes :class:`HeuristicSettings` (the category hint, the contrast and
    lightness guarantees, the harmony fallback's palette).
    """

    where = "the 'semantic' planner"

    knowledge: str | None = setting(None, doc="a JSON/TOML category file merged over the "
                                    "shipped knowledge base (docs/color.md)", optional=True,
                                    flag="--knowledge")

    def __post_init__(self) -> None:
        super().__post_init__()
        v = self.knowledge
        if v is not None and not isinstance(v, str):
            if hasattr(v, "__fspath__"):
                object.__setattr__(self, "knowledge", str(v))
            else:
                raise InputError(f"knowledge: expected a file path, got {v!r}")


@dataclass(frozen=True)
class HeuristicSettings(Settings):
    """Settings of the offline planner (:func:`texsketch.color.plan_heuristic`)."""

    where = "the 'heuristic' planner"

    scheme: str | None = setting(None, doc="harmony scheme, 'curated' or 'curated:NAME'",
                                 optional=True)
    category: str | None = setting(None, doc="class name hint (knowledge base; the "
                                   "heuristic planner's lexicon)", optional=True)
    contrast: float = setting(DELTA_E_MIN, 0.0, 100.0,
                              "minimum CIEDE2000 between adjacent regions", units="ΔE00")
    saturation: tuple[float, float] = setting(SATURATION_RANGE, 0.0, 1.0,
                                              "allowed HSL saturation range")
    lightness: tuple[float, float] = setting(LIGHTNESS_RANGE, 0.0, 1.0,
                                             "allowed HSL lightness range")
    tones: int = setting(4, 1, 16, "variants per anchor hue")
    share_similar: bool = setting(True, doc="similar non-adjacent regions share a color")
    gap: int = setting(3, 1, 64, "adjacency gap of Regions.adjacency, px")

    def __post_init__(self) -> None:
        super().__post_init__()
        object.__setattr__(self, "saturation", _pair("saturation", self.saturation))
        object.__setattr__(self, "lightness", _pair("lightness", self.lightness))
        for name in ("scheme", "category"):
            v = getattr(self, name)
            if v is not None and not isinstance(v, str):
                raise InputError(f"{name}: expected a string, got {v!r}")


@dataclass(frozen=True)
class VlmSettings(Settings):
    """Numeric and mode settings of the VLM client (:func:`texsketch.color.vlm.plan_vlm`)."""

    where = "the 'vlm' planner"

    timeout: float = setting(60.0, 0.0, 3600.0, "time per VLM request", units="s",
                             flag="--vlm-timeout", lo_open=True)
    max_side: int = setting(768, 32, 4096, "longer side of the picture sent, px")
    max_retries: int = setting(3, 0, 20, "retries per region")
    max_tokens: int = setting(512, 1, 65536, "completion token limit")
    temperature: float | None = setting(None, 0.0, 2.0, "sampling temperature; None = "
                                        "the server's default", optional=True)
    response_format: str = setting("auto", choices=("auto", *RESPONSE_FORMATS),
                                   doc="structured-output mode")
    backoff: float = setting(1.0, 0.0, 600.0, "seconds before the first retry")
    run_timeout: float = setting(1800.0, 0.0, 86400.0, "time for the VLM calls of one "
                                 "sketch; the regions left then take offline colors",
                                 units="s", flag="--vlm-run-timeout", lo_open=True)


@dataclass(frozen=True)
class PaletteSettings(Settings):
    """Settings of the palette planner (:func:`texsketch.color.plan_palette`).

    The palette itself (``palette=`` or ``reference=``) is the planner's input, not a
    setting.
    """

    where = "the 'palette' planner"

    k: int | None = setting(None, 1, 256, "dominant colors taken from a reference image; "
                            f"None = the number of regions, at most {REFERENCE_COLORS}",
                            integer=True, optional=True)
    order: str = setting("area", choices=PALETTE_ORDERS,
                         doc="palette order matched to the regions' area order: as given "
                         "(a reference's most frequent color first) or lightest first")
    contrast: float = setting(DELTA_E_MIN, 0.0, 100.0, "CIEDE2000 to the neighbours that "
                              "each rationale reports as met or not (the palette's colors "
                              "are never altered)")
    gap: int = setting(3, 1, 64, "adjacency gap of Regions.adjacency, px")
