r"""Automatic metrics: offline proxies of the user study's five criteria (§4).

The study rates color consistency, aesthetics, semantic correctness, sketch fidelity and
artifact level. Without raters, ablations still need numbers; these are measurable
stand-ins, each computed from the input sketch, an output image and the sketch's regions
(segment the *input*, so other methods' outputs are measured on the same partition):

=====================  ===================================================  ============
metric                 what it measures                                     better
=====================  ===================================================  ============
``ink_kept``           fraction of input ink pixels still dark              higher
``edge_f``             edge F-measure, input lines vs output edges (±tol)   higher
``bleeding``           boundary-band pixels coloured like the neighbour     lower*
``holes``              region area in paper-white holes (≥ ``min_hole``)    lower
``coverage``           fraction of region area coloured (not paper)         higher
``colorfulness``       Hasler & Süsstrunk (2003) M3                         (style)
``contrast``           median CIEDE2000 between adjacent regions            higher
``texture_grain``      within-region luminance energy, fine scale           (style)
``texture_stroke``     within-region luminance energy, stroke scale         (style)
=====================  ===================================================  ============

``semantic_plausibility`` (semantic correctness) needs to know what the sketch shows:
the share of region area whose colour family (``COLOR_FAMILIES``, CIELCh ranges) is
acceptable — by hand labels (``labelled_set``: 48 drawings whose regions a person
labelled, independently of the planner's knowledge), or by the category knowledge base
for the part each region's geometry is matched to (``acceptable_families``).

\* watercolor bleeds on purpose: compare bleeding within a style, not across styles.
``style_diversity`` compares the style variants of one sketch (Gram matrices of Gabor
responses). ``summarize`` gives a mean and a 95 % bootstrap interval per group.

Images are ``(H, W, 3) uint8`` RGB (or float in [0, 1]); sketches ``(H, W)`` float in
[0, 1] with 1 = paper white; a pixel is ink where the sketch is below ``ink`` (0.5).

The metrics live in one module per criterion: ``_fidelity`` (ink kept, edge F),
``_artifacts`` (bleeding, holes, coverage), ``_color`` (colourfulness, contrast),
``_semantic`` (colour families, semantic plausibility),
``_texture`` (texture energy and statistics, style diversity); ``_evaluate`` runs them all
on one output and ``_summary`` aggregates many.
"""

from __future__ import annotations

from ._artifacts import bleeding, blotches, color_noise, coverage, white_holes
from ._color import adjacent_contrast, colorfulness
from ._degrade import DEGRADATIONS, LEVELS, Degradation, degrade
from ._evaluate import HIGHER_IS_BETTER, METRICS, evaluate, load_output
from ._fidelity import line_fidelity
from ._labelled import LABELLED_DIR, LabelledRegion, LabelledSketch, labelled_set
from ._semantic import COLOR_FAMILIES, acceptable_families, color_family, semantic_plausibility
from ._summary import (
    PAIR_COLUMNS,
    bootstrap_ci,
    compare_pairs,
    holm,
    summarize,
    summary_table,
    write_csv,
)
from ._texture import (
    GABOR_FREQUENCIES,
    GABOR_ORIENTATIONS,
    TEXTURE_SCALES,
    gram_distance,
    style_diversity,
    texture_energy,
    texture_statistics,
)
from ._validation import (
    COUPLINGS,
    SEMANTIC_METRIC,
    Validation,
    ValidationItem,
    semantic_validation_set,
    validate,
    validation_set,
)

__all__ = [
    "METRICS",
    "HIGHER_IS_BETTER",
    "line_fidelity",
    "bleeding",
    "blotches",
    "color_noise",
    "white_holes",
    "coverage",
    "colorfulness",
    "adjacent_contrast",
    "semantic_plausibility",
    "labelled_set",
    "LabelledSketch",
    "LabelledRegion",
    "LABELLED_DIR",
    "acceptable_families",
    "color_family",
    "COLOR_FAMILIES",
    "TEXTURE_SCALES",
    "texture_energy",
    "GABOR_FREQUENCIES",
    "GABOR_ORIENTATIONS",
    "texture_statistics",
    "gram_distance",
    "style_diversity",
    "evaluate",
    "summarize",
    "bootstrap_ci",
    "summary_table",
    "load_output",
    "write_csv",
    "compare_pairs",
    "holm",
    "PAIR_COLUMNS",
    "DEGRADATIONS",
    "LEVELS",
    "Degradation",
    "degrade",
    "COUPLINGS",
    "ValidationItem",
    "Validation",
    "validation_set",
    "semantic_validation_set",
    "SEMANTIC_METRIC",
    "validate",
]
