"""§5 styles: every shader parameter in one frozen, self-validating dataclass.

A style is data, not code: presets are TOML files next to this module
(``base``, ``cel``, ``watercolor``, ...). A user's own TOML file works wherever a
preset name does; it may start with ``extends = "base"`` and change only a few keys.
TOML sections flatten into parameter prefixes: ``[gabor] frequencies = [...]`` sets
``gabor_frequencies``. :func:`sample_style` draws new styles inside a preset's plausible
ranges (the ``spread`` of each sampled field).
"""

from __future__ import annotations

import dataclasses
import inspect
import math
import os
import tomllib
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any, Protocol, TypeAlias

from .._checks import parameters_section, setting
from .._text import read_text
from ..constants import (
    DIR_SAMPLE_OFFSET,
    TAU_P,
)
from ..errors import InputError
from ..geometry import DescribeSettings

__all__ = ["Style", "StyleLike", "load_style", "preset_names", "list_styles", "QUANTIZE_MODES",
           "RENAMED", "NESTED", "HATCH_MAX", "LAYER_TUPLES", "parameter_table", "parameter_source",
           "preset_notes",
           "sample_style", "plausible_range", "sampled_parameters", "sampler_table",
           "FAMILIES_ANY"]

#: How Q(v, L) maps v ∈ [0, 1] to L levels: ``"paper"`` is ⌊v/δ⌋·δ with δ = 1/(L − 1)
#: (§3.4.4; the top level only at v = 1 exactly), ``"all"`` is min(⌊v·L⌋, L − 1)·δ
#: (L equal-width bins, every level reachable).
QUANTIZE_MODES = ("paper", "all")

#: The §3.3 ``describe()`` settings a style fixes are its ``describe`` field, a
#: :class:`~texsketch.geometry.DescribeSettings` (TOML: a ``[describe]`` table, flat
#: ``describe_<name>``). The copies they replaced, by their old names, for the one-line
#: error a style file that still uses them gets.
RENAMED = {
    "shadow_mode": "describe_shadow",
    "fields_method": "describe_nearest",
    "fields_span_radius": "describe_span_radius",
    "fields_curv_smooth": "describe_curv_smooth",
    "fields_hole_fraction": "describe_hole_fraction",
}

#: Style fields that hold a stage's settings object, by the prefix of their flat names.
NESTED = {"describe": DescribeSettings}

#: Hatch layers the shader has parameters for (``hatch_angles`` and its companions).
HATCH_MAX = 3

#: List parameters with one entry per Gabor component or hatch layer (any length, the
#: members of one group alike); every other list parameter has its default's length.
LAYER_TUPLES = ("gabor_frequencies", "gabor_weights", "gabor_orientations", "gabor_follow",
                "hatch_angles", "hatch_follow", "hatch_thresholds")

#: Marks a parameter the paper gives no value for.
NO_PAPER = None


def _p(default: Any, lo: float | None = None, hi: float | None = None, doc: str = "", *,
       paper: Any = NO_PAPER, **meta: Any) -> Any:
    """A Style field: a :func:`texsketch._checks.setting` (range, doc, paper value, ...).

    ``off`` is a value outside ``[lo, hi]`` that is also valid and switches the term off
    (e.g. a noise scale of 0 = no noise, while scales below ``lo`` are meaningless).
    ``paper`` is the paper's value (``NO_PAPER`` when the paper gives none; the value
    that switches a term off when the term is not in the paper), ``ref`` where the paper
    says it, ``why`` the reason for the default when it is a choice, ``widget`` the
    notebook slider.
    """
    return setting(default, lo, hi, doc, paper=paper, **meta)


@dataclass(frozen=True)
class Style:
    """Every parameter of the procedural shader (§3.4) and of compositing (§3.5).

    A frozen dataclass that validates every value on construction; build one with
    :func:`load_style` (a preset, a TOML file or a dict) or change one with
    :meth:`replace`. Ranges ``[a, b]`` are the targets of ``remap(field, 0, 1, a, b)``
    (a lightness multiplier at field value 0 and at 1). ``*_levels`` are the L of
    Q(v, L); below 2 means no quantisation. Tuples are checked element by element
    against the valid range. Why each default is what it is: :func:`parameter_table`
    (``docs/styles.md``).
    """

    name: str = _p("custom", doc="name of the style (a preset's file name)")
    description: str = _p("", doc="one line describing the look")

    # §3.3 descriptor fields the style is shaded from (passed to describe())
    describe: DescribeSettings = _p(DescribeSettings(), doc="the §3.3 describe() settings "
                                    "the style is shaded from (TOML: a [describe] table)")

    # §3.4.1 direction-field sampling and §3.4.2 warping
    dir_offset: float = _p(DIR_SAMPLE_OFFSET, 0.0, 4.0, "p' = p − offset·u(p)",
                           paper=DIR_SAMPLE_OFFSET, ref="§3.4.1")
    warp_alpha: float = _p(2.0, 0.0, 32.0, "α of warp(I, s, u, α)",
        why=("§3.4.2 gives the warp but no α; 2 px bends the grain along the contours without "
             "smearing it"),
                           widget=(0, 8, 0.25), spread=1.0)
    warp_noise_scale: float = _p(24.0, 0.5, 1024.0, "scale of the noise s, px; 0 = uniform "
                                 "s = 1 (finer than half a pixel the float32 noise overflows)",
                                 off=0.0)

    # §3.4.5 multi-frequency Gabor noise (paper grain / charcoal tooth)
    gabor_frequencies: tuple = _p((0.32, 0.16, 0.06), 0.01, 0.5, "F_k = 1/λ_k of Eq. 16, cycles/px",
        why="§3.4.5 gives no λ_k; 3–16 px periods read as paper tooth at 512²")
    gabor_weights: tuple = _p((0.5, 0.3, 0.2), -10.0, 10.0, "w_k of Eq. 16")
    gabor_orientations: tuple = _p((0.0, 1.1, 2.3), -2 * math.pi, 2 * math.pi, "θ_k of Eq. 16, rad",
                            spread=0.5)
    gabor_bandwidth: float = _p(0.7, 0.05, 4.0, "Gaussian width a relative to F", spread=0.15)
    gabor_impulses: int = _p(6, 1, 64, "Gabor impulses per lattice cell")
    gabor_follow: tuple = _p((1.0, 0.0, 0.0), 0.0, 1.0,
                             "per component: 1 = θ_k relative to the direction field")
    gabor_orientation_bins: int = _p(6, 2, 32, "orientations interpolated when following")
    grain_range: tuple = _p((0.86, 1.12), 0.0, 2.0, "remap of 𝒢 from [−1, 1]",
        why=("§3.4.6 remaps the fields 'to the desired intensity range' without giving it; ±12 % "
             "reads as grain, not noise"), spread=0.03)
    tooth_strength: float = _p(0.0, 0.0, 1.0, "paper showing through where 𝒢 is high",
                           paper=0.0, ref="§3.4.6 (no such term)",
        why="crayon: wax skips the paper's valleys (the look §5 calls crayon); not a term of Eq. L",
                           widget=(0, 1, 0.05), spread=0.15)
    tooth_threshold: float = _p(0.25, -1.0, 0.95, "𝒢 above which the paper shows", spread=0.1)
    tooth_edge_pressure: float = _p(0.6, 0.0, 1.0, "less paper near edges (more pressure)")

    # shading from the descriptor fields (§3.4.6), quantised (§3.4.4)
    shadow_range: tuple = _p((1.0, 0.62), 0.0, 2.0, "multiplier at M_shadow = 0 and 1",
        why="§3.4.6 gives no range; the lit side slightly brighter, the dark side ~⅓ darker",
                            spread=0.06)
    shadow_levels: int = _p(4, 0, 64, "L of Q(v, L) for M_shadow; < 2 = not quantised",
        why="§3.4.4 quantises with no L given; 3–4 levels read as hand-inked tones",
                           widget=(0, 8, 1))
    curv_range: tuple = _p((1.0, 0.78), 0.0, 2.0, "multiplier at M_curv = 0 and 1",
        why="§3.4.6 gives no range; crevices up to ~20 % darker (ink accumulates there, §3.3.2)",
                            spread=0.04)
    curv_levels: int = _p(4, 0, 64, "L of Q(v, L) for M_curv; < 2 = not quantised",
        why="as shadow_levels",
                           widget=(0, 8, 1))
    rim_range: tuple = _p((0.82, 1.0), 0.0, 2.0, "multiplier at M_dist = 0 (edge) and 1",
                           paper=(1.0, 1.0), ref="§3.4.6 (no M_dist term in L)",
        why=("contour emphasis from M_dist (Algorithm 1 passes M_dist to Color); not a factor of "
             "Eq. L"), spread=0.03)
    dist_levels: int = _p(5, 0, 64, "L of Q(v, L) for M_dist; < 2 = not quantised",
        why="as shadow_levels")
    dither: float = _p(0.6, 0.0, 4.0, "dither amplitude before Q, in quantisation steps",
        why=("the paper's 'quantized dithered shading' gives no amplitude; 0.6 steps breaks the "
             "band edges into grain"),
                           widget=(0, 2, 0.1), spread=0.2)
    quantize_mode: str = _p("paper", doc="Q(v, L): 'paper' ⌊v/δ⌋·δ or 'all' (every level "
                            "reachable)", paper="paper", ref="§3.4.4", choices=QUANTIZE_MODES,
                            why="the paper's Q reaches its top level only at v = 1")
    field_blur: float = _p(0.0, 0.0, 32.0, "Gaussian σ (px) on shadow/curv before Q",
                           paper=0.0, ref="§3.3 (only the small box blur)",
                           why="smooth band edges for cel",
                           widget=(0, 12, 0.5), spread=1.5)
    band_edge: float = _p(0.0, 0.0, 4.0, "width (px) of the anti-aliased step between tone "
                          "bands; 0 = hard Q", paper=0.0, ref="§3.4.4",
                          why="hard steps of Q alias into jagged band edges", spread=0.5)

    # §3.4.3 stochastic dots
    dot_tau: float = _p(TAU_P, 0.0, 1.0, "τ_p of the dot lattice", paper=TAU_P, ref="§3.4.3",
                           widget=(0, 1, 0.05))
    dot_spacing: float = _p(8.0, 2.0, 256.0, "Δ, the dot lattice step, px",
        why="§3.4.3 gives no lattice step; 8 px stipples are visible but do not fill the region",
                           widget=(3, 32, 1), spread=2.0)
    dot_eta: float = _p(3.0, 0.0, 64.0, "η, the displacement of the dot centre q (Eq. 12), px")
    dot_r0: float = _p(1.2, 0.0, 32.0, "r_0, the base dot radius (Eq. 12), px",
                           widget=(0.2, 4, 0.1), spread=0.3)
    dot_noise_scale: float = _p(40.0, 0.1, 4096.0, "s, the scale of the radius noise (Eq. 12), px")
    dot_strength: float = _p(0.22, 0.0, 1.0, "lightness lost under a dot at full coverage",
                           widget=(0, 1, 0.05), spread=0.08)
    dot_r_min: float = _p(0.35, 0.0, 1.0, "smallest radius factor: 𝒩 of r = r_0·𝒩 remapped "
                          "from [−1, 1] to [this, 1] (Eq. 12 would give negative radii)")

    # §3.4.3 contour-aligned strokes
    stroke_tau: float = _p(TAU_P, 0.0, 1.0, "τ_p of the stroke lattice", paper=TAU_P,
                           ref="§3.4.3",
                           widget=(0, 1, 0.05))
    stroke_spacing: tuple = _p((11.0, 11.0), 2.0, 512.0,
                               "(Δx, Δy), the stroke lattice steps (Eq. 13), px", spread=2.5)
    stroke_length: float = _p(18.0, 0.0, 512.0, "ℓ, the stroke length (Eq. 13), px",
        why="§3.4.3 gives no ℓ; short strokes of ~1.5 lattice steps",
                           widget=(2, 60, 1), spread=5.0)
    stroke_width: float = _p(1.6, 0.0, 32.0, "stroke width, px",
                           widget=(0.5, 4, 0.1), spread=0.4)
    stroke_eta: float = _p(4.0, 0.0, 64.0, "jitter of x_0, px")
    stroke_min_length: float = _p(0.45, 0.0, 1.0, "N(x_0, ξ) remapped to [this, 1]")
    stroke_taper: float = _p(0.6, 0.0, 1.0, "pressure falloff toward the ends")
    stroke_strength: float = _p(0.3, 0.0, 1.0, "lightness lost under a stroke at full coverage",
                           widget=(0, 1, 0.05), spread=0.08)
    stroke_edge_bias: float = _p(0.5, 0.0, 1.0, "strokes fade toward the interior (M_dist)")
    stroke_strength_min: float = _p(0.6, 0.0, 1.0, "each stroke's pressure is drawn in "
                                    "[this, 1] (hash of its lattice cell)")

    # saturation and lightness
    sat_range: tuple = _p((1.0, 1.25), 0.0, 4.0, "S multiplier at primitive density 0, 1")
    sat_scale: float = _p(1.0, 0.0, 4.0, "multiplier of the base saturation S", spread=0.12)
    lightness_scale: float = _p(1.0, 0.0, 4.0, "multiplier of the final lightness",
                           paper=1.0, ref="§3.4.6", spread=0.04)
    lightness_clip: tuple = _p((0.04, 0.97), 0.0, 1.0, "(min, max) of the final lightness")

    # watercolor: warped masks, washes, pigment pooling at edges
    mask_warp: float = _p(0.0, 0.0, 64.0, "amplitude of the region-mask warp, px",
                           paper=0.0, ref="§3.5 (masks unwarped)",
        why="§5 watercolor warps the masks; Algorithm 1 itself does not",
                           widget=(0, 12, 0.5), spread=1.5)
    mask_warp_scale: float = _p(36.0, 1.0, 4096.0, "feature size of the warp noise, px")
    wash_octaves: int = _p(0, 0, 8, "fBm octaves of the low-frequency wash; 0 = off",
                           paper=0, ref="§3.4.6 (no such term)",
        why="watercolor pooling (§5 'low-frequency, multi-scale noise'); not a term of Eq. L")
    wash_scale: float = _p(90.0, 1.0, 4096.0, "feature size of the wash noise, px", spread=25.0)
    wash_range: tuple = _p((0.85, 1.12), 0.0, 2.0, "remap of the wash from [−1, 1]")
    wash_gain: float = _p(1.6, 0.1, 8.0, "gain of the wash fBm before its clip to [−1, 1] "
                          "(fBm rarely leaves ±0.6)")
    edge_darkening: float = _p(0.0, 0.0, 1.0, "pigment pooling along the warped edge",
                           paper=0.0, ref="§3.4.6 (no such term)",
        why="watercolor pigment pooling at the bled edge; not a term of Eq. L",
                           widget=(0, 1, 0.05), spread=0.08)
    edge_width: float = _p(3.0, 0.1, 64.0, "width of the pigment pooling at the edge, px",
                            spread=0.8)

    # §5 future work, more media (issue #22): hatching (pencil, ink), marker passes,
    # halftone and Ben-Day screens, a limited palette, value (ink wash), dry brush.
    # Every term is off at its default, so the presets above are unchanged.
    hatch_strength: float = _p(0.0, 0.0, 1.0, "share of the way to the hatch medium's "
                               "lightness under a line at full coverage; 0 = no hatching",
                               paper=0.0, ref="§6 future work (pencil rendering)",
                               why="pencil and ink hatching; not a term of Eq. L",
                               widget=(0, 1, 0.05),
                           spread=0.1)
    hatch_angles: tuple = _p((0.785,), -2 * math.pi, 2 * math.pi,
                             "angle of each hatch layer (up to 3), rad", spread=0.35)
    hatch_follow: tuple = _p((0.0,), 0.0, 1.0, "per layer: 1 = lines parallel to the region's "
                             "contour (iso-lines of the distance to its edge), 0 = at the angle")
    hatch_thresholds: tuple = _p((0.0,), 0.0, 1.0, "per layer: the tone above which it is drawn",
                            spread=0.06)
    hatch_softness: float = _p(0.15, 0.01, 1.0, "tone range over which a layer fades in")
    hatch_tone: tuple = _p((0.2, 1.0), -1.0, 2.0, "hatch tone at M_shadow = 0 and 1")
    hatch_dark: float = _p(0.0, 0.0, 2.0, "tone added by a dark base colour: + dark·(1 − L_0)")
    hatch_spacing: float = _p(5.0, 1.5, 64.0, "distance between hatch lines, px",
    widget=(2, 16, 0.5),
                           spread=1.0)
    hatch_width: float = _p(1.0, 0.1, 16.0, "hatch line width, px", spread=0.25)
    hatch_jitter: float = _p(0.3, 0.0, 1.0, "random offset of each line, in spacings")
    hatch_wobble: float = _p(0.8, 0.0, 32.0, "amplitude of the lines' waviness, px", spread=0.3)
    hatch_wobble_scale: float = _p(30.0, 1.0, 4096.0, "feature size of the waviness, px")
    hatch_pressure: float = _p(0.5, 0.0, 1.0, "pressure variation along a line (1 = gaps)",
                            spread=0.15)
    hatch_pressure_scale: float = _p(14.0, 1.0, 4096.0, "length of the pressure variation, px")
    hatch_angle_jitter: float = _p(0.0, 0.0, math.pi, "random rotation of the angles per "
                                   "region, rad")
    hatch_ink: float = _p(0.0, 0.0, 1.0, "lightness of the medium: 0 black ink, ~0.3 graphite "
                          "(lighter than dark paint: graphite's sheen)", spread=0.06)
    hatch_sat: float = _p(0.0, 0.0, 4.0, "S multiplier under a line at full coverage")
    hatch_paper: float = _p(0.0, 0.0, 1.0, "share of the way to the paper between the lines "
                            "(where the tone draws no line, the region stays as shaded)",
                            spread=0.1)

    marker_strength: float = _p(0.0, 0.0, 1.0, "lightness lost per extra marker pass where "
                                "passes overlap; 0 = no marker passes", paper=0.0,
                                ref="§6 future work (more styles)",
                                why="marker: not a term of Eq. L", widget=(0, 1, 0.05),
                           spread=0.06)
    marker_width: float = _p(14.0, 2.0, 256.0, "width of one marker pass, px", spread=4.0)
    marker_overlap: float = _p(0.25, 0.0, 0.9, "share of a pass the next one overlaps")
    marker_angle: float = _p(0.6, -2 * math.pi, 2 * math.pi, "direction of the passes, rad",
                            spread=0.5)
    marker_angle_jitter: float = _p(0.4, 0.0, math.pi, "random rotation per region, rad")
    marker_jitter: float = _p(0.3, 0.0, 1.0, "random offset of each pass, in pass spacings",
                            spread=0.15)
    marker_gap: float = _p(0.6, 0.0, 1.0, "paper showing where no pass reaches", spread=0.1)
    marker_streak: float = _p(0.06, 0.0, 0.5, "lightness variation of the felt-tip streaks "
                              "along a pass")

    halftone_strength: float = _p(0.0, 0.0, 1.0, "lightness lost under a shadow screen dot; "
                                  "0 = no screen", paper=0.0, ref="§6 future work (more styles)",
                                  why="halftone/comic: not a term of Eq. L", widget=(0, 1, 0.05),
                           spread=0.1)
    halftone_spacing: float = _p(6.0, 2.0, 64.0, "pitch of the shadow dot screen, px", spread=1.0)
    halftone_angle: float = _p(0.785, -2 * math.pi, 2 * math.pi, "angle of the shadow screen, "
                               "rad", spread=0.3)
    halftone_tone: tuple = _p((0.0, 0.5), 0.0, 0.9, "dot area share at M_shadow = 0 and 1")
    benday_strength: float = _p(0.0, 0.0, 1.0, "paper showing between the colour dots "
                                "(Ben-Day); 0 = flat colour", paper=0.0,
                                ref="§6 future work (more styles)",
                                why="comic Ben-Day dots: not a term of Eq. L", widget=(0, 1, 0.05),
                           spread=0.1)
    benday_spacing: float = _p(4.0, 2.0, 64.0, "pitch of the Ben-Day screen, px", spread=0.8)
    benday_angle: float = _p(0.262, -2 * math.pi, 2 * math.pi, "angle of the Ben-Day screen, "
                             "rad")
    benday_fill: float = _p(0.55, 0.05, 0.9, "area share of the Ben-Day colour dots", spread=0.1)

    palette_hues: int = _p(0, 2, 360, "hues of a limited palette (base hue rounded to "
                           "360°/n steps); 0 = any hue", paper=0, ref="§3.2 (any colour)",
                           off=0, why="a limited palette (comic, poster)")
    palette_sats: int = _p(0, 2, 16, "saturation levels of the base colour; 0 = any", off=0)
    palette_lights: int = _p(0, 2, 16, "lightness levels of the base colour; 0 = any", off=0)
    value_mix: float = _p(0.0, 0.0, 1.0, "base lightness replaced by the colour's luma "
                          "(Rec. 601): a value study; 0 = HSL lightness", paper=0.0,
                          ref="§3.4.6 (L_0)", why="ink wash paints values, not HSL lightness")
    value_range: tuple = _p((0.0, 1.0), 0.0, 1.0, "the value (with value_mix) remapped from "
                            "[0, 1] to this range: diluted ink never reaches black", spread=0.05)
    drybrush_strength: float = _p(0.0, 0.0, 1.0, "paper showing through dry-brush gaps near "
                                  "the region's edge; 0 = none", paper=0.0,
                                  ref="§6 future work (more styles)",
                                  why="gouache dry-brush border: not a term of Eq. L",
                                  widget=(0, 1, 0.05),
                           spread=0.1)
    drybrush_width: float = _p(6.0, 0.5, 64.0, "width of the dry-brush border, px", spread=3.0)
    drybrush_threshold: float = _p(0.1, -1.0, 0.95, "𝒢 above which the paper shows at the "
                                   "very edge (rising to 1 at the border's inner side)", spread=0.1)

    # §3.5 compositing
    mask_sigma: float = _p(0.7, 0.0, 8.0, "anti-aliasing σ of the region masks, px",
        why="§3.5 'anti-aliased boundary transitions' with no width; 0.7 px removes stair steps")
    boundary_strength: float = _p(0.25, 0.0, 1.0, "MergedBoundary subtracted",
        why="Algorithm 1 subtracts MergedBoundary with no weight given")
    line_blend: float = _p(1.0, 0.0, 1.0, "original line art multiplied back", paper=1.0,
                           ref="Algorithm 1 (Composite with ForegroundMask ⊙ I)",
        why="Algorithm 1 composites the original lines back in full")

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            v = getattr(self, f.name)
            if f.name in ("name", "description"):
                if not isinstance(v, str):
                    raise InputError(f"style parameter {f.name!r}: expected a string, got {v!r}")
                continue
            if f.name in NESTED:
                if not isinstance(v, NESTED[f.name]):
                    raise InputError(f"style parameter {f.name!r}: expected a "
                                     f"{NESTED[f.name].__name__}, got {v!r}")
                continue
            _check(f, v)
        gabor = [k for k in LAYER_TUPLES if k.startswith("gabor_")]
        lengths = {k: len(getattr(self, k)) for k in gabor}
        if len(set(lengths.values())) > 1:  # one entry per Gabor component in each list
            raise InputError("style parameter 'gabor_weights'/'gabor_orientations'/"
                             "'gabor_follow': one entry per gabor_frequencies component "
                             f"({lengths['gabor_frequencies']}), got "
                             + ", ".join(f"{k}={v}" for k, v in lengths.items()))
        n = len(self.hatch_angles)
        if n > HATCH_MAX:
            raise InputError(f"style parameter 'hatch_angles': at most {HATCH_MAX} hatch "
                             f"layers, got {n}")
        for k in ("hatch_follow", "hatch_thresholds"):
            if len(getattr(self, k)) != n:
                raise InputError(f"style parameter {k!r}: expected {n} numbers (one per "
                                 f"hatch_angles layer), got {len(getattr(self, k))}")

    @property
    def params(self) -> dict[str, Any]:
        """All parameters as a plain dict (for provenance and TOML)."""
        return dataclasses.asdict(self)

    def replace(self, **changes: Any) -> Style:
        """A copy with some parameters changed (validated); unknown names raise.

        Parameters
        ----------
        **changes
            Parameter name → new value (a list for a tuple parameter, an int for a
            float one are converted).

        Returns
        -------
        Style
            The new, validated style.

        Raises
        ------
        InputError
            An unknown parameter or an invalid value, naming it.
        """
        changes = dict(changes)
        for prefix, cls in NESTED.items():
            inner = {k.removeprefix(f"{prefix}_"): changes.pop(k) for k in list(changes)
                     if k.startswith(f"{prefix}_")}
            given = changes.pop(prefix, None)
            if given is None and not inner:
                continue
            if isinstance(given, Mapping):
                inner = dict(given) | inner
                given = None
            elif given is not None and not isinstance(given, cls):
                raise InputError(f"style parameter {prefix!r}: expected a {cls.__name__} or a "
                                 f"table of its settings, got {given!r}")
            base = given or getattr(self, prefix)
            try:
                changes[prefix] = base.replace(**inner) if inner else base
            except InputError as e:
                raise InputError(f"style parameter [{prefix}] {e}") from None
        old = sorted(set(changes) & set(RENAMED))
        if old:
            table, _, key = RENAMED[old[0]].partition("_")
            raise InputError(f"style parameter {old[0]!r}: now {key!r} in the [{table}] table "
                             f"({RENAMED[old[0]]})")
        unknown = sorted(set(changes) - {f.name for f in dataclasses.fields(self)})
        if unknown:
            raise InputError(f"style parameter {unknown[0]!r}: unknown; see `texsketch styles`")
        return dataclasses.replace(self, **{k: _coerce(self, k, v) for k, v in changes.items()})

    @classmethod
    def flat_fields(cls) -> dict[str, dataclasses.Field[Any]]:
        """Every parameter's declaration by its flat name (``describe_nearest`` for the
        ``nearest`` of the ``[describe]`` table), in declaration order.

        Returns
        -------
        dict of str to dataclasses.Field
            Flat name -> field (of this class, or of the nested settings class).
        """
        out: dict[str, dataclasses.Field[Any]] = {}
        for f in dataclasses.fields(cls):
            if f.name in NESTED:
                out.update({f"{f.name}_{g.name}": g for g in dataclasses.fields(NESTED[f.name])})
            else:
                out[f.name] = f
        return out

    def flat_params(self) -> dict[str, Any]:
        """Every parameter's value by its flat name (see :meth:`flat_fields`).

        Returns
        -------
        dict of str to object
            Flat name -> value (for tables, manifests and the TOML keys).
        """
        out: dict[str, Any] = {}
        for f in dataclasses.fields(self):
            v = getattr(self, f.name)
            if f.name in NESTED:
                out.update({f"{f.name}_{k}": x for k, x in dataclasses.asdict(v).items()})
            else:
                out[f.name] = v
        return out

    def to_toml(self) -> str:
        """The style as a TOML document that :func:`load_style` reads back.

        Returns
        -------
        str
            One ``key = value`` line per parameter.
        """
        lines, tables = [], []
        for k, v in self.params.items():
            if isinstance(v, dict):  # a stage's settings: a [table] after the flat keys
                tables.append(f"\n[{k}]\n" + Style(name=self.name).replace(
                    **{f"{k}_{a}": b for a, b in v.items()})._table(k))
            elif isinstance(v, str):
                lines.append(f"{k} = {_toml_string(v)}")
            elif isinstance(v, bool):
                lines.append(f"{k} = {'true' if v else 'false'}")
            elif isinstance(v, tuple):
                lines.append(f"{k} = [{', '.join(repr(float(x)) for x in v)}]")
            else:
                lines.append(f"{k} = {v!r}")
        return "\n".join(lines) + "\n" + "".join(tables)

    def _table(self, prefix: str) -> str:
        """The ``key = value`` lines of a nested settings field (``None`` values left out)."""
        out = []
        for k, v in dataclasses.asdict(getattr(self, prefix)).items():
            if v is None:
                continue
            out.append(f"{k} = {_toml_string(v) if isinstance(v, str) else _toml_value(v)}")
        return "\n".join(out) + "\n"


def _style_doc() -> str:
    """Style's docstring with a Parameters section generated from the field metadata."""
    fields = [(f.name, str(f.type).replace("tuple", "tuple of float"), f)
              for f in dataclasses.fields(Style)]
    return inspect.cleandoc(Style.__doc__ or "") + "\n\n" + parameters_section(fields)


Style.__doc__ = _style_doc()

#: Anything :func:`load_style` accepts: a preset name, a ``.toml`` path, a Style or a dict.
StyleLike: TypeAlias = Style | str | os.PathLike[str] | Mapping[str, Any]


def _toml_value(v: Any) -> str:
    """A TOML number, boolean or array."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, tuple | list):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    return repr(v)


def _toml_string(v: str) -> str:
    """A TOML basic string: quotes, backslashes and unprintable characters escaped."""
    def esc(c: str) -> str:
        if c in '"\\':
            return "\\" + c
        return c if c.isprintable() else f"\\u{ord(c):04x}" if ord(c) < 0x10000 \
            else f"\\U{ord(c):08x}"
    return '"' + "".join(map(esc, v)) + '"'


def _check(f: dataclasses.Field[Any], v: Any) -> None:
    lo, hi = f.metadata.get("min"), f.metadata.get("max")
    kind = type(f.default)
    name = f.name
    if kind is str:
        choices = f.metadata.get("choices") or ()
        if not isinstance(v, str) or v not in choices:
            raise InputError(f"style parameter {name!r}: expected one of "
                             f"{', '.join(map(repr, choices))}, got {v!r}")
        return
    if kind is bool:
        if not isinstance(v, bool):
            raise InputError(f"style parameter {name!r}: expected true or false, got {v!r}")
        return
    values = v if kind is tuple else (v,)
    if kind is tuple:
        if not isinstance(v, tuple) or not v:
            raise InputError(f"style parameter {name!r}: expected a list of numbers, got {v!r}")
        fixed = (len(f.default) if isinstance(f.default, tuple)
                 and name not in LAYER_TUPLES else None)
        if fixed and len(v) != fixed:
            raise InputError(f"style parameter {name!r}: expected {fixed} numbers, got {len(v)}")
    for x in values:
        if isinstance(x, bool) or not isinstance(x, int | float):
            raise InputError(f"style parameter {name!r}: expected a number, got {x!r}")
        if kind is int and not isinstance(x, int):
            raise InputError(f"style parameter {name!r}: expected an integer, got {x!r}")
        if f.metadata.get("off") is not None and x == f.metadata["off"]:
            continue
        if not math.isfinite(x) or (lo is not None and x < lo) or (hi is not None and x > hi):
            off = f.metadata.get("off")
            alt = f" (or {off!r}, off)" if off is not None else ""
            raise InputError(f"style parameter {name!r}: {x!r} is outside [{lo}, {hi}]{alt}")


def _coerce(style: Style, name: str, v: Any) -> Any:
    f = {x.name: x for x in dataclasses.fields(style)}[name]
    if isinstance(f.default, tuple) and isinstance(v, list):
        return tuple(v)
    if isinstance(f.default, float) and isinstance(v, int) and not isinstance(v, bool):
        return float(v)
    return v


def _flatten(d: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    out = {}
    for k, v in d.items():
        key = f"{prefix}{k}"
        if isinstance(v, dict):
            out.update(_flatten(v, f"{key}_"))
        else:
            out[key] = v
    return out


def preset_names() -> list[str]:
    """Names of the bundled presets.

    Returns
    -------
    list of str
        The ``*.toml`` files next to this module, sorted, without the suffix.

    Examples
    --------
    >>> print(*preset_names())
    base cel crosshatch gouache halftone inkwash marker paper pencil watercolor
    """
    root = resources.files(__name__)
    return sorted(p.name[:-5] for p in root.iterdir() if p.name.endswith(".toml"))


def _read_toml(text: str, origin: str) -> dict[str, Any]:
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise InputError(f"{origin}: invalid TOML ({e})") from None
    except RecursionError:  # tomllib recurses into nested inline tables and arrays
        raise InputError(f"{origin}: invalid TOML (nested too deeply)") from None
    except ValueError as e:  # e.g. an integer of more than 4300 digits
        raise InputError(f"{origin}: invalid TOML ({str(e).splitlines()[0][:120]})") from None


def load_style(style: StyleLike = "base", **overrides: Any) -> Style:
    """A :class:`Style` from a preset name, a TOML path, a ``Style`` or a dict.

    Parameters
    ----------
    style : str, path-like, Style or dict
        A preset name (see :func:`preset_names`), a path to a ``.toml`` file, an
        existing ``Style``, or a mapping of parameters.
    **overrides
        Parameters to change (validated like the file's).

    Returns
    -------
    Style
        The validated style; a preset's or a file's ``name`` defaults to its stem.

    Raises
    ------
    InputError
        Unknown preset or parameter, or an out-of-range value, naming it.

    Examples
    --------
    >>> load_style("cel").name
    'cel'
    >>> load_style("base", stroke_length=30.0).stroke_length
    30.0
    """
    return _load(style, overrides, depth=0)


def _load(style: StyleLike, overrides: dict[str, Any], depth: int,
          folder: Path | None = None) -> Style:
    """``folder``: where a relative ``extends`` path of the including file is resolved."""
    if depth > 8:
        raise InputError("style: 'extends' chain is too deep (a cycle?)")
    if isinstance(style, Style):
        return style.replace(**overrides) if overrides else style
    here = None
    if isinstance(style, dict):
        data, origin = dict(style), "style"
    elif isinstance(style, str | os.PathLike):  # PathLike: anything with __fspath__
        text_path = Path(style)
        if folder is not None and not text_path.is_absolute():
            text_path = folder / text_path
        if isinstance(style, str) and style in preset_names():
            origin = f"preset {style!r}"
            text = resources.files(__name__).joinpath(f"{style}.toml").read_text("utf-8")
        elif text_path.suffix == ".toml" or text_path.exists():
            origin = str(text_path)
            text = read_text(text_path, name="style")
            here = text_path.parent
        else:
            raise InputError(
                f"style {style!r}: unknown; presets: {', '.join(preset_names())} "
                "(or give a .toml file)"
            )
        data = _read_toml(text, origin)
    else:
        raise InputError(
            f"style: expected a preset name, a .toml path, a Style or a dict, got {style!r}"
        )
    data = _flatten(data)
    for k in [k for k in data if k.startswith("why_")]:
        del data[k]  # the reasons, read by parameter_table()
    parent = data.pop("extends", None)
    if parent is not None and not (isinstance(parent, str) and parent):
        raise InputError(
            f"{origin}: 'extends' must be a preset name or a .toml path, got {parent!r}"
        )
    try:
        base = _load(parent, {}, depth + 1, here) if parent else Style()
    except InputError as e:
        msg = str(e)
        raise InputError(msg if msg.startswith(origin) else f"{origin}: {msg}") from None
    fields = set(Style.flat_fields()) | set(RENAMED)
    for k in data:
        if k not in fields:
            raise InputError(f"{origin}: unknown style parameter {k!r}")
    if "name" not in data and not isinstance(style, Style | dict):
        data["name"] = Path(str(style)).stem
    try:
        return base.replace(**(data | overrides))
    except InputError as e:
        if origin == "style" or str(e).startswith(origin):
            raise
        raise InputError(f"{origin}: {e}") from None


def _preset_data(name: str) -> dict[str, Any]:
    text = resources.files(__name__).joinpath(f"{name}.toml").read_text("utf-8")
    return _read_toml(text, f"preset {name!r}")


def preset_notes(name: str) -> dict[str, str]:
    """The reasons a preset gives for its values (its TOML's ``[why]`` table).

    A reason is inherited through ``extends`` only while the child keeps the value; a
    reason starting with ``"paper:"`` marks a value the paper prescribes.

    Parameters
    ----------
    name : str
        A preset name (:func:`preset_names`).

    Returns
    -------
    dict of str to str
        Parameter name → reason.

    Raises
    ------
    InputError
        A ``[why]`` entry names a parameter that does not exist.

    Examples
    --------
    >>> preset_notes("cel")["dot_tau"]
    "§5 keeps 'sparse ... stochastic drawing primitives': 4 % of the cells"
    """
    chain: list[dict[str, Any]] = []
    cur: str | None = name
    while cur:
        data = _preset_data(cur)
        chain.append(data)
        cur = data.get("extends")
    fields = set(Style.flat_fields())
    notes: dict[str, str] = {}
    for data in reversed(chain):
        own = _flatten(dict(data.get("why", {})))
        flat = _flatten({k: v for k, v in data.items() if k != "why"})
        for k in flat:
            notes.pop(k, None)
        for k, v in own.items():
            if k not in fields:
                raise InputError(f"preset {name!r}: [why] names unknown parameter {k!r}")
            notes[k] = str(v)
    return notes


def _fmt(v: Any) -> str:
    if isinstance(v, tuple):
        return "[" + ", ".join(f"{x:g}" for x in v) + "]"
    if isinstance(v, float):
        return f"{v:g}"
    return str(v)


def parameter_source(style: Style, name: str,
                     notes: Mapping[str, str] | None = None) -> tuple[str, str]:
    """``("paper" | "chosen", why)`` for one parameter of a style, from the field metadata.

    "paper" when the value is the one the paper gives (or switches off a term the paper's
    equations do not have), or the preset's reason says ``paper: ...``; otherwise
    "chosen", with the preset's reason or the parameter's own.

    Parameters
    ----------
    style : Style
        The style.
    name : str
        One of its parameters.
    notes : dict of str to str, optional
        The preset's reasons (:func:`preset_notes`).

    Returns
    -------
    source : {"paper", "chosen"}
        Whether the value is the paper's.
    why : str
        Where the paper says it, or the reason for the choice.

    Examples
    --------
    >>> parameter_source(load_style("base"), "dot_tau")
    ('paper', '§3.4.3')
    >>> parameter_source(load_style("base"), "describe_nearest")[0]
    'chosen'
    """
    f = Style.flat_fields()[name]
    md, v = f.metadata, style.flat_params()[name]
    note = (notes or {}).get(name, "")
    if note.startswith("paper:"):
        return "paper", note.removeprefix("paper:").strip()
    paper = md.get("paper")
    if paper is not None and v == paper:
        return "paper", md.get("ref") or "the paper's value"
    why = (note or str(md.get("why") or "")
           or "the paper gives no value; set by eye on the bundled samples")
    if paper is not None:
        why += f" (paper: {_fmt(paper)}, {md.get('ref')})"
    return "chosen", why


def parameter_table(names: Iterable[str] | None = None) -> str:
    """Markdown: every parameter of every preset, its value, the paper's or chosen, and why.

    Generated from the ``Style`` metadata and the presets' ``[why]`` tables;
    ``docs/styles.md`` is this output.

    Parameters
    ----------
    names : iterable of str, optional
        The presets to list; all of them by default.

    Returns
    -------
    str
        A Markdown document, one table per preset.

    Examples
    --------
    >>> for line in parameter_table(["paper"]).splitlines()[21:22] + [
    ...         line for line in parameter_table(["paper"]).splitlines()[16:]
    ...         if line.startswith("| `describe_shadow`")]:
    ...     print(line)
    | `describe_nearest` | jfa | paper | §3.3 (JFA) |
    | `describe_shadow` | abs | paper | §3.3.3 Eq. 7 |
    """
    names = list(names or preset_names())
    out = [
        "# Style parameters: the paper's value or a choice",
        "",
        "Generated by `texsketch styles --table` from the `Style` field metadata",
        "(`texsketch/styles/__init__.py`: the paper's value and where it says it, the reason",
        "for a default) and the presets' `[why]` tables; a test keeps this file current.",
        "*paper*: the value the paper gives, or the value that leaves out a term the paper's",
        "equations do not have. *chosen*: the paper gives no value, or we deviate (the",
        "paper's value is then given in brackets). The `paper` preset is the paper's",
        "equations and nothing else; where it says *chosen*, the paper gives no number.",
        "",
    ]
    for n in names:
        st, notes = load_style(n), preset_notes(n)
        out += [f"### `{n}`", "", st.description, "",
                "| parameter | value | source | why |", "|---|---|---|---|"]
        values = st.flat_params()
        for name in Style.flat_fields():
            if name in ("name", "description"):
                continue
            src, why = parameter_source(st, name, notes)
            why = why.replace("|", "\\|")
            out.append(f"| `{name}` | {_fmt(values[name])} | {src} | {why} |")
        out.append("")
    return "\n".join(out)


def list_styles() -> list[tuple[str, str]]:
    """``(name, one-line description)`` of every preset.

    Returns
    -------
    list of tuple of str
        In :func:`preset_names` order.

    Examples
    --------
    >>> print(*[name for name, _ in list_styles()])
    base cel crosshatch gouache halftone inkwash marker paper pencil watercolor
    """
    return [(n, load_style(n).description) for n in preset_names()]


# the style sampler (issue #22): new styles inside each family's plausible ranges --------
#: The ``family`` that draws the family itself uniformly among the presets.
FAMILIES_ANY = "any"


class _Rng(Protocol):
    def uniform(self, low: float, high: float) -> Any: ...

    def integers(self, low: int, high: int) -> Any: ...


def sampled_parameters() -> list[str]:
    """The Style fields the sampler draws (those that declare a ``spread``).

    Returns
    -------
    list of str
        In field order.

    Examples
    --------
    >>> sampled_parameters()[:3]
    ['warp_alpha', 'gabor_orientations', 'gabor_bandwidth']
    """
    return [f.name for f in dataclasses.fields(Style) if f.metadata.get("spread") is not None]


def _bounds(f: dataclasses.Field[Any]) -> tuple[float, float]:
    lo, hi = f.metadata.get("min"), f.metadata.get("max")
    return (-float("inf") if lo is None else float(lo), float("inf") if hi is None else float(hi))


def _kept(value: float, f: dataclasses.Field[Any]) -> bool:
    """A value that switches its term off: 0 at a lower bound of 0."""
    return value == 0 and f.metadata.get("min") == 0


def plausible_range(name: str, family: str) -> list[tuple[float, float]]:
    """The range(s) the sampler draws ``name`` from for ``family``, one per element.

    Parameters
    ----------
    name : str
        A sampled parameter (:func:`sampled_parameters`).
    family : str
        A preset name.

    Returns
    -------
    list of tuple of float
        ``(lo, hi)`` per element (one for a scalar); ``lo == hi`` where the family
        switches the term off.

    Raises
    ------
    InputError
        An unknown family or a parameter that is not sampled.

    Examples
    --------
    >>> plausible_range("hatch_spacing", "pencil"), plausible_range("mask_warp", "base")
    ([(3.0, 5.0)], [(0.0, 0.0)])
    """
    if family not in preset_names():
        raise InputError(f"family {family!r}: unknown; presets: {', '.join(preset_names())}")
    fields = {f.name: f for f in dataclasses.fields(Style)}
    f = fields.get(name)
    if f is None or f.metadata.get("spread") is None:
        raise InputError(f"style parameter {name!r}: not sampled; see sampled_parameters()")
    value = getattr(load_style(family), name)
    values = value if isinstance(value, tuple) else (value,)
    lo, hi = _bounds(f)
    s = float(f.metadata["spread"])
    return [(x, x) if _kept(x, f) else (max(lo, x - s), min(hi, x + s)) for x in values]


def sample_style(rng: _Rng, family: str | None = None) -> Any:
    """A complete :class:`~texsketch.styles.Style` drawn inside a family's plausible ranges.

    Parameters
    ----------
    rng : numpy.random.Generator
        The source of randomness (``numpy.random.default_rng(seed)``); the same state
        gives the same style.
    family : str, optional
        A preset name, or ``None`` / ``"any"``: the family is drawn uniformly from the
        presets first.

    Returns
    -------
    Style
        Every parameter of the family's preset, the sampled ones (:func:`sampled_parameters`)
        drawn uniformly from :func:`plausible_range`; named ``"<family>~sampled"``.

    Raises
    ------
    InputError
        An unknown family.

    Examples
    --------
    >>> import numpy as np
    >>> a = sample_style(np.random.default_rng(7), "pencil")
    >>> b = sample_style(np.random.default_rng(7), "pencil")
    >>> a == b, a.name, a.hatch_strength != 0.8, 3.0 <= a.hatch_spacing <= 5.0
    (True, 'pencil~sampled', True, True)
    >>> sample_style(np.random.default_rng(7), "base").mask_warp   # off in base: stays off
    0.0
    """
    names = preset_names()
    if family is None or family == FAMILIES_ANY:
        family = names[int(rng.integers(0, len(names)))]
    if family not in names:
        raise InputError(f"family {family!r}: unknown; presets: {', '.join(names)} or "
                         f"{FAMILIES_ANY!r}")
    base = load_style(family)
    changes: dict[str, Any] = {}
    for f in dataclasses.fields(Style):
        spread = f.metadata.get("spread")
        if spread is None:
            continue
        value = getattr(base, f.name)
        values = value if isinstance(value, tuple) else (value,)
        together = len(set(values)) == 1  # equal elements move as one (a flat range)
        u = [float(rng.uniform(-1.0, 1.0)) for _ in values]  # always drawn: stable streams
        if together:
            u = [u[0]] * len(values)
        lo, hi = _bounds(f)
        new = [x if _kept(x, f) else min(hi, max(lo, x + float(spread) * d))
               for x, d in zip(values, u, strict=True)]
        changes[f.name] = tuple(new) if isinstance(value, tuple) else new[0]
    return base.replace(name=f"{family}~sampled", description=f"sampled from {family}",
                        **changes)


def sampler_table() -> str:
    """Markdown: every sampled parameter, its spread and each family's plausible range.

    ``docs/style_sampler.md`` holds this table; a test keeps it current.

    Returns
    -------
    str
        One row per sampled parameter, one column per family.

    Examples
    --------
    >>> print(sampler_table().splitlines()[0])
    | parameter | valid | spread | base | cel | crosshatch | gouache | halftone | inkwash | marker | paper | pencil | watercolor |
    """  # noqa: E501
    fams = preset_names()
    fields = {f.name: f for f in dataclasses.fields(Style)}
    out = ["| parameter | valid | spread | " + " | ".join(fams) + " |",
           "|---|---|---|" + "---|" * len(fams)]

    def fmt(r: list[tuple[float, float]]) -> str:
        parts = [f"{a:g}" if a == b else f"{a:g}–{b:g}" for a, b in r]
        return parts[0] if len(parts) == 1 else "(" + ", ".join(parts) + ")"

    for name in sampled_parameters():
        lo, hi = _bounds(fields[name])
        out.append(f"| `{name}` | [{lo:g}, {hi:g}] | ±{fields[name].metadata['spread']:g} | "
                   + " | ".join(fmt(plausible_range(name, fam)) for fam in fams) + " |")
    return "\n".join(out)
