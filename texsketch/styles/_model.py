"""The style model: every shader parameter in one frozen, self-validating dataclass.

Each parameter is declared once, with :func:`texsketch._checks.setting` (default, valid
range, doc, paper value and reference, slider, sampler spread); the checks, the generated
docs, the CLI options, the notebook sliders and the OSL parameter block all read that
declaration.
"""

from __future__ import annotations

import dataclasses
import math
import os
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, TypeAlias

from .._checks import Settings, nested, setting
from ..constants import DIR_SAMPLE_OFFSET, TAU_P
from ..errors import InputError
from ..geometry import DescribeSettings
from ._toml import toml_string, toml_value

__all__ = ["Style", "StyleLike", "QUANTIZE_MODES", "RENAMED", "NESTED", "HATCH_MAX",
           "LAYER_TUPLES", "COMPONENTS", "component"]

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

#: The shader's components, in order: (prefix of their parameters' names, label). The
#: Blender node's socket labels and the notebook's slider groups show these labels.
COMPONENTS = (
    ("dir_", "Direction"), ("warp_", "Warp"), ("gabor_", "Grain"), ("grain_", "Grain"),
    ("tooth_", "Tooth"), ("shadow_", "Shading"), ("curv_", "Shading"), ("rim_", "Shading"),
    ("dist_", "Shading"), ("dither", "Shading"), ("quantize_", "Shading"),
    ("band_", "Shading"), ("field_", "Shading"), ("dot_", "Dots"), ("stroke_", "Strokes"),
    ("sat_", "Colour"), ("lightness_", "Colour"), ("palette_", "Palette"),
    ("value_", "Value"), ("mask_", "Watercolor"), ("wash_", "Wash"),
    ("edge_", "Edge pooling"), ("hatch_", "Hatching"), ("marker_", "Marker"),
    ("halftone_", "Halftone"), ("benday_", "Ben-Day"), ("drybrush_", "Dry brush"),
    ("granulation_", "Granulation"),
)



@dataclass(frozen=True)
class Style(Settings):
    """Every parameter of the procedural shader (§3.4) and of compositing (§3.5).

    A frozen dataclass that validates every value on construction; build one with
    :func:`load_style` (a preset, a TOML file or a dict) or change one with
    :meth:`replace`. Ranges ``[a, b]`` are the targets of ``remap(field, 0, 1, a, b)``
    (a lightness multiplier at field value 0 and at 1). ``*_levels`` are the L of
    Q(v, L); below 2 means no quantisation. Tuples are checked element by element
    against the valid range. Why each default is what it is: :func:`parameter_table`
    (``docs/styles.md``).
    """

    where = "style"
    label = "style parameter {!r}"

    name: str = setting("custom", doc="name of the style (a preset's file name)")
    description: str = setting("", doc="one line describing the look")

    # §3.3 descriptor fields the style is shaded from (passed to describe())
    describe: DescribeSettings = nested(DescribeSettings, "the §3.3 describe() settings the "
                                        "style is shaded from (TOML: a [describe] table)")

    # §3.4.1 direction-field sampling and §3.4.2 warping
    dir_offset: float = setting(DIR_SAMPLE_OFFSET, 0.0, 4.0, "p' = p − offset·u(p)",
                           paper=DIR_SAMPLE_OFFSET, ref="§3.4.1")
    warp_alpha: float = setting(2.0, 0.0, 32.0, "α of warp(I, s, u, α)",
        why=("§3.4.2 gives the warp but no α; 2 px bends the grain along the contours without "
             "smearing it"),
                           widget=(0, 8, 0.25), spread=1.0)
    warp_noise_scale: float = setting(24.0, 0.5, 1024.0, "scale of the noise s, px; 0 = uniform "
                                 "s = 1 (finer than half a pixel the float32 noise overflows)",
                                 off=0.0)

    # §3.4.5 multi-frequency Gabor noise (paper grain / charcoal tooth)
    gabor_frequencies: tuple = setting((0.32, 0.16, 0.06), 0.01, 0.5,
        "F_k = 1/λ_k of Eq. 16, cycles/px",
        why="§3.4.5 gives no λ_k; 3–16 px periods read as paper tooth at 512²", any_length=True)
    gabor_weights: tuple = setting((0.5, 0.3, 0.2), -10.0, 10.0, "w_k of Eq. 16", any_length=True)
    gabor_orientations: tuple = setting((0.0, 1.1, 2.3), -2 * math.pi, 2 * math.pi,
        "θ_k of Eq. 16, rad",
                            spread=0.5, any_length=True)
    gabor_bandwidth: float = setting(0.7, 0.05, 4.0, "Gaussian width a relative to F", spread=0.15)
    gabor_impulses: int = setting(6, 1, 64, "Gabor impulses per lattice cell")
    gabor_follow: tuple = setting((1.0, 0.0, 0.0), 0.0, 1.0,
                             "per component: 1 = θ_k relative to the direction field",
        any_length=True)
    gabor_orientation_bins: int = setting(6, 2, 32, "orientations interpolated when following")
    grain_range: tuple = setting((0.86, 1.12), 0.0, 2.0, "remap of 𝒢 from [−1, 1]",
        why=("§3.4.6 remaps the fields 'to the desired intensity range' without giving it; ±12 % "
             "reads as grain, not noise"), spread=0.03)
    tooth_strength: float = setting(0.0, 0.0, 1.0, "paper showing through where 𝒢 is high",
                           paper=0.0, ref="§3.4.6 (no such term)",
        why="crayon: wax skips the paper's valleys (the look §5 calls crayon); not a term of Eq. L",
                           widget=(0, 1, 0.05), spread=0.15)
    tooth_threshold: float = setting(0.25, -1.0, 0.95, "𝒢 above which the paper shows", spread=0.1)
    tooth_edge_pressure: float = setting(0.6, 0.0, 1.0, "less paper near edges (more pressure)")

    # shading from the descriptor fields (§3.4.6), quantised (§3.4.4)
    shadow_range: tuple = setting((1.0, 0.62), 0.0, 2.0, "multiplier at M_shadow = 0 and 1",
        why="§3.4.6 gives no range; the lit side slightly brighter, the dark side ~⅓ darker",
                            spread=0.06)
    shadow_levels: int = setting(4, 0, 64, "L of Q(v, L) for M_shadow; < 2 = not quantised",
        why="§3.4.4 quantises with no L given; 3–4 levels read as hand-inked tones",
                           widget=(0, 8, 1))
    curv_range: tuple = setting((1.0, 0.78), 0.0, 2.0, "multiplier at M_curv = 0 and 1",
        why="§3.4.6 gives no range; crevices up to ~20 % darker (ink accumulates there, §3.3.2)",
                            spread=0.04)
    curv_levels: int = setting(4, 0, 64, "L of Q(v, L) for M_curv; < 2 = not quantised",
        why="as shadow_levels",
                           widget=(0, 8, 1))
    rim_range: tuple = setting((0.82, 1.0), 0.0, 2.0, "multiplier at M_dist = 0 (edge) and 1",
                           paper=(1.0, 1.0), ref="§3.4.6 (no M_dist term in L)",
        why=("contour emphasis from M_dist (Algorithm 1 passes M_dist to Color); not a factor of "
             "Eq. L"), spread=0.03)
    dist_levels: int = setting(5, 0, 64, "L of Q(v, L) for M_dist; < 2 = not quantised",
        why="as shadow_levels")
    dither: float = setting(0.6, 0.0, 4.0, "dither amplitude before Q, in quantisation steps",
        why=("the paper's 'quantized dithered shading' gives no amplitude; 0.6 steps breaks the "
             "band edges into grain"),
                           widget=(0, 2, 0.1), spread=0.2)
    quantize_mode: str = setting("paper", doc="Q(v, L): 'paper' ⌊v/δ⌋·δ or 'all' (every level "
                            "reachable)", paper="paper", ref="§3.4.4", choices=QUANTIZE_MODES,
                            why="the paper's Q reaches its top level only at v = 1")
    field_blur: float = setting(0.0, 0.0, 32.0, "Gaussian σ (px) on shadow/curv before Q",
                           paper=0.0, ref="§3.3 (only the small box blur)",
                           why="smooth band edges for cel",
                           widget=(0, 12, 0.5), spread=1.5)
    band_edge: float = setting(0.0, 0.0, 4.0, "width (px) of the anti-aliased step between tone "
                          "bands; 0 = hard Q", paper=0.0, ref="§3.4.4",
                          why="hard steps of Q alias into jagged band edges", spread=0.5)

    # §3.4.3 stochastic dots
    dot_tau: float = setting(TAU_P, 0.0, 1.0, "τ_p of the dot lattice", paper=TAU_P, ref="§3.4.3",
                           widget=(0, 1, 0.05))
    dot_spacing: float = setting(8.0, 2.0, 256.0, "Δ, the dot lattice step, px",
        why="§3.4.3 gives no lattice step; 8 px stipples are visible but do not fill the region",
                           widget=(3, 32, 1), spread=2.0)
    dot_eta: float = setting(3.0, 0.0, 64.0, "η, the displacement of the dot centre q (Eq. 12), px")
    dot_r0: float = setting(1.2, 0.0, 32.0, "r_0, the base dot radius (Eq. 12), px",
                           widget=(0.2, 4, 0.1), spread=0.3)
    dot_noise_scale: float = setting(40.0, 0.1, 4096.0,
        "s, the scale of the radius noise (Eq. 12), px")
    dot_strength: float = setting(0.22, 0.0, 1.0, "lightness lost under a dot at full coverage",
                           widget=(0, 1, 0.05), spread=0.08)
    dot_r_min: float = setting(0.35, 0.0, 1.0, "smallest radius factor: 𝒩 of r = r_0·𝒩 remapped "
                          "from [−1, 1] to [this, 1] (Eq. 12 would give negative radii)",
                          widget=(0, 1, 0.05))

    # §3.4.3 contour-aligned strokes
    stroke_tau: float = setting(TAU_P, 0.0, 1.0, "τ_p of the stroke lattice", paper=TAU_P,
                           ref="§3.4.3",
                           widget=(0, 1, 0.05))
    stroke_spacing: tuple = setting((11.0, 11.0), 2.0, 512.0,
                               "(Δx, Δy), the stroke lattice steps (Eq. 13), px", spread=2.5)
    stroke_length: float = setting(18.0, 0.0, 512.0, "ℓ, the stroke length (Eq. 13), px",
        why="§3.4.3 gives no ℓ; short strokes of ~1.5 lattice steps",
                           widget=(2, 60, 1), spread=5.0)
    stroke_width: float = setting(1.6, 0.0, 32.0, "stroke width, px",
                           widget=(0.5, 4, 0.1), spread=0.4)
    stroke_eta: float = setting(4.0, 0.0, 64.0, "jitter of x_0, px")
    stroke_min_length: float = setting(0.45, 0.0, 1.0, "N(x_0, ξ) remapped to [this, 1]")
    stroke_taper: float = setting(0.6, 0.0, 1.0, "pressure falloff toward the ends")
    stroke_strength: float = setting(0.3, 0.0, 1.0,
        "lightness lost under a stroke at full coverage",
                           widget=(0, 1, 0.05), spread=0.08)
    stroke_edge_bias: float = setting(0.5, 0.0, 1.0, "strokes fade toward the interior (M_dist)")
    stroke_strength_min: float = setting(0.6, 0.0, 1.0, "each stroke's pressure is drawn in "
                                    "[this, 1] (hash of its lattice cell)",
                                    widget=(0, 1, 0.05))

    # saturation and lightness
    sat_range: tuple = setting((1.0, 1.25), 0.0, 4.0, "S multiplier at primitive density 0, 1")
    sat_scale: float = setting(1.0, 0.0, 4.0, "multiplier of the base saturation S", spread=0.12)
    shade_chroma: float = setting(0.0, 0.0, 1.0, "share of the HSL chroma (1 - |2L - 1|)·S "
                                  "that darkening a light colour at a fixed S adds, taken "
                                  "away: 0 is §3.4.6 as written (peach skin shaded goes "
                                  "orange), 1 never more vivid than the base colour",
                                  widget=(0, 1, 0.05))
    lightness_scale: float = setting(1.0, 0.0, 4.0, "multiplier of the final lightness",
                           paper=1.0, ref="§3.4.6", spread=0.04)
    lightness_clip: tuple = setting((0.04, 0.97), 0.0, 1.0, "(min, max) of the final lightness")

    # watercolor: warped masks, washes, pigment pooling at edges
    mask_warp: float = setting(0.0, 0.0, 64.0, "amplitude of the region-mask warp, px",
                           paper=0.0, ref="§3.5 (masks unwarped)",
        why="§5 watercolor warps the masks; Algorithm 1 itself does not",
                           widget=(0, 12, 0.5), spread=1.5)
    mask_warp_scale: float = setting(36.0, 1.0, 4096.0, "feature size of the warp noise, px")
    wash_octaves: int = setting(0, 0, 8, "fBm octaves of the low-frequency wash; 0 = off",
                           paper=0, ref="§3.4.6 (no such term)",
        why="watercolor pooling (§5 'low-frequency, multi-scale noise'); not a term of Eq. L")
    wash_scale: float = setting(90.0, 1.0, 4096.0, "feature size of the wash noise, px",
        spread=25.0)
    wash_range: tuple = setting((0.85, 1.12), 0.0, 2.0, "remap of the wash from [−1, 1]")
    wash_gain: float = setting(1.6, 0.1, 8.0, "gain of the wash fBm before its clip to [−1, 1] "
                          "(fBm rarely leaves ±0.6)", widget=(0.2, 4, 0.1))
    edge_darkening: float = setting(0.0, 0.0, 1.0, "pigment pooling along the warped edge",
                           paper=0.0, ref="§3.4.6 (no such term)",
        why="watercolor pigment pooling at the bled edge; not a term of Eq. L",
                           widget=(0, 1, 0.05), spread=0.08)
    edge_width: float = setting(3.0, 0.1, 64.0, "width of the pigment pooling at the edge, px",
                            spread=0.8)

    # §5 future work, more media (issue #22): hatching (pencil, ink), marker passes,
    # halftone and Ben-Day screens, a limited palette, value (ink wash), dry brush.
    # Every term is off at its default, so the presets above are unchanged.
    hatch_strength: float = setting(0.0, 0.0, 1.0, "share of the way to the hatch medium's "
                               "lightness under a line at full coverage; 0 = no hatching",
                               paper=0.0, ref="§6 future work (pencil rendering)",
                               why="pencil and ink hatching; not a term of Eq. L",
                               widget=(0, 1, 0.05),
                           spread=0.1)
    hatch_angles: tuple = setting((0.785,), -2 * math.pi, 2 * math.pi,
                             "angle of each hatch layer (up to 3), rad", spread=0.35,
        any_length=True)
    hatch_follow: tuple = setting((0.0,), 0.0, 1.0, "per layer: 1 = lines parallel to the region's "
                             "contour (iso-lines of the distance to its edge), 0 = at the angle",
        any_length=True)
    hatch_thresholds: tuple = setting((0.0,), 0.0, 1.0,
        "per layer: the tone above which it is drawn",
                            spread=0.06, any_length=True)
    hatch_softness: float = setting(0.15, 0.01, 1.0, "tone range over which a layer fades in")
    hatch_tone: tuple = setting((0.2, 1.0), -1.0, 2.0, "hatch tone at M_shadow = 0 and 1")
    hatch_dark: float = setting(0.0, 0.0, 2.0, "tone added by a dark base colour: + dark·(1 − L_0)")
    hatch_spacing: float = setting(5.0, 1.5, 64.0, "distance between hatch lines, px",
    widget=(2, 16, 0.5),
                           spread=1.0)
    hatch_width: float = setting(1.0, 0.1, 16.0, "hatch line width, px", spread=0.25)
    hatch_jitter: float = setting(0.3, 0.0, 1.0, "random offset of each line, in spacings")
    hatch_wobble: float = setting(0.8, 0.0, 32.0, "amplitude of the lines' waviness, px",
        spread=0.3)
    hatch_wobble_scale: float = setting(30.0, 1.0, 4096.0, "feature size of the waviness, px")
    hatch_pressure: float = setting(0.5, 0.0, 1.0, "pressure variation along a line (1 = gaps)",
                            spread=0.15)
    hatch_pressure_scale: float = setting(14.0, 1.0, 4096.0, "length of the pressure variation, px")
    hatch_angle_jitter: float = setting(0.0, 0.0, math.pi, "random rotation of the angles per "
                                   "region, rad")
    hatch_ink: float = setting(0.0, 0.0, 1.0, "lightness of the medium: 0 black ink, ~0.3 graphite "
                          "(lighter than dark paint: graphite's sheen)", spread=0.06)
    hatch_sat: float = setting(0.0, 0.0, 4.0, "S multiplier under a line at full coverage")
    hatch_paper: float = setting(0.0, 0.0, 1.0, "share of the way to the paper between the lines "
                            "(where the tone draws no line, the region stays as shaded)",
                            spread=0.1)

    marker_strength: float = setting(0.0, 0.0, 1.0, "lightness lost per extra marker pass where "
                                "passes overlap; 0 = no marker passes", paper=0.0,
                                ref="§6 future work (more styles)",
                                why="marker: not a term of Eq. L", widget=(0, 1, 0.05),
                           spread=0.06)
    marker_width: float = setting(14.0, 2.0, 256.0, "width of one marker pass, px", spread=4.0)
    marker_overlap: float = setting(0.25, 0.0, 0.9, "share of a pass the next one overlaps")
    marker_angle: float = setting(0.6, -2 * math.pi, 2 * math.pi, "direction of the passes, rad",
                            spread=0.5)
    marker_angle_jitter: float = setting(0.4, 0.0, math.pi, "random rotation per region, rad")
    marker_jitter: float = setting(0.3, 0.0, 1.0, "random offset of each pass, in pass spacings",
                            spread=0.15)
    marker_gap: float = setting(0.6, 0.0, 1.0, "paper showing where no pass reaches", spread=0.1)
    marker_streak: float = setting(0.06, 0.0, 0.5, "lightness variation of the felt-tip streaks "
                              "along a pass")
    marker_streak_width: float = setting(1.7, 0.1, 64.0, "feature size of the felt-tip streaks "
                                         "across a pass, px", widget=(0.5, 8, 0.1))
    marker_streak_length: float = setting(80.0, 1.0, 4096.0, "feature size of the felt-tip "
                                          "streaks along a pass, px", widget=(10, 240, 5))

    halftone_strength: float = setting(0.0, 0.0, 1.0, "lightness lost under a shadow screen dot; "
                                  "0 = no screen", paper=0.0, ref="§6 future work (more styles)",
                                  why="halftone/comic: not a term of Eq. L", widget=(0, 1, 0.05),
                           spread=0.1)
    halftone_spacing: float = setting(6.0, 2.0, 64.0, "pitch of the shadow dot screen, px",
        spread=1.0)
    halftone_angle: float = setting(0.785, -2 * math.pi, 2 * math.pi, "angle of the shadow screen, "
                               "rad", spread=0.3)
    halftone_tone: tuple = setting((0.0, 0.5), 0.0, 0.9, "dot area share at M_shadow = 0 and 1")
    benday_strength: float = setting(0.0, 0.0, 1.0, "paper showing between the colour dots "
                                "(Ben-Day); 0 = flat colour", paper=0.0,
                                ref="§6 future work (more styles)",
                                why="comic Ben-Day dots: not a term of Eq. L", widget=(0, 1, 0.05),
                           spread=0.1)
    benday_spacing: float = setting(4.0, 2.0, 64.0, "pitch of the Ben-Day screen, px", spread=0.8)
    benday_angle: float = setting(0.262, -2 * math.pi, 2 * math.pi, "angle of the Ben-Day screen, "
                             "rad")
    benday_fill: float = setting(0.55, 0.05, 0.9, "area share of the Ben-Day colour dots",
        spread=0.1)

    palette_hues: int = setting(0, 2, 360, "hues of a limited palette (base hue rounded to "
                           "360°/n steps); 0 = any hue", paper=0, ref="§3.2 (any colour)",
                           off=0, why="a limited palette (comic, poster)")
    palette_sats: int = setting(0, 2, 16, "saturation levels of the base colour; 0 = any", off=0)
    palette_lights: int = setting(0, 2, 16, "lightness levels of the base colour; 0 = any", off=0)
    value_mix: float = setting(0.0, 0.0, 1.0, "base lightness replaced by the colour's luma "
                          "(Rec. 601): a value study; 0 = HSL lightness", paper=0.0,
                          ref="§3.4.6 (L_0)", why="ink wash paints values, not HSL lightness")
    value_range: tuple = setting((0.0, 1.0), 0.0, 1.0, "the value (with value_mix) remapped from "
                            "[0, 1] to this range: diluted ink never reaches black", spread=0.05)
    drybrush_strength: float = setting(0.0, 0.0, 1.0, "paper showing through dry-brush gaps near "
                                  "the region's edge; 0 = none", paper=0.0,
                                  ref="§6 future work (more styles)",
                                  why="gouache dry-brush border: not a term of Eq. L",
                                  widget=(0, 1, 0.05),
                           spread=0.1)
    drybrush_width: float = setting(6.0, 0.5, 64.0, "width of the dry-brush border, px", spread=3.0)
    drybrush_threshold: float = setting(0.1, -1.0, 0.95, "𝒢 above which the paper shows at the "
                                   "very edge (rising to 1 at the border's inner side)", spread=0.1)
    drybrush_reach: float = setting(1.0, 0.05, 1.0, "largest share of the region's depth "
                                    "(M_dist) the border covers, so a small region keeps its "
                                    "paint inside", spread=0.1)
    granulation_strength: float = setting(0.0, 0.0, 1.0, "lightness lost where pigment settles "
                                          "in the valleys of the grain 𝒢 (ink wash); 0 = none",
                                          paper=0.0, ref="§6 future work (more styles)",
                                          why="ink-wash granulation: not a term of Eq. L",
                                          widget=(0, 1, 0.05), spread=0.1)
    granulation_threshold: float = setting(-0.1, -1.0, 0.95, "𝒢 below which pigment settles",
                                           spread=0.05)

    # §3.5 compositing
    mask_sigma: float = setting(0.7, 0.0, 8.0, "anti-aliasing σ of the region masks, px",
        why="§3.5 'anti-aliased boundary transitions' with no width; 0.7 px removes stair steps")
    boundary_strength: float = setting(0.25, 0.0, 1.0, "MergedBoundary subtracted",
        why="Algorithm 1 subtracts MergedBoundary with no weight given")
    line_blend: float = setting(1.0, 0.0, 1.0, "original line art multiplied back", paper=1.0,
                           ref="Algorithm 1 (Composite with ForegroundMask ⊙ I)",
        why="Algorithm 1 composites the original lines back in full")

    def __post_init__(self) -> None:
        super().__post_init__()  # every field against its declaration (Settings)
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
        return dataclasses.replace(self, **changes)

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
                lines.append(f"{k} = {toml_string(v)}")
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
            out.append(f"{k} = {toml_string(v) if isinstance(v, str) else toml_value(v)}")
        return "\n".join(out) + "\n"


#: List parameters with one entry per Gabor component or hatch layer (any length, the
#: members of one group alike; declared ``any_length``); every other list parameter has
#: its default's length.
LAYER_TUPLES = tuple(f.name for f in dataclasses.fields(Style) if f.metadata.get("any_length"))

def component(name: str) -> str:
    """The shader component a style parameter belongs to (:data:`COMPONENTS`).

    Parameters
    ----------
    name : str
        A parameter's name.

    Returns
    -------
    str
        Its component's label, or ``""`` (compositing, the style's name).

    Examples
    --------
    >>> component("stroke_length"), component("mask_sigma"), component("line_blend")
    ('Strokes', 'Watercolor', '')
    """
    return next((label for prefix, label in COMPONENTS if name.startswith(prefix)), "")


#: Anything :func:`~texsketch.styles.load_style` accepts: a preset name, a ``.toml`` path,
#: a Style or a dict.
StyleLike: TypeAlias = Style | str | os.PathLike[str] | Mapping[str, Any]
