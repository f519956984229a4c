"""The study's fixed vocabulary and the paper's reported numbers (§4).

The five criteria, their paper definitions and the short labels of the paper's
bar chart live here, as does the loader of the paper's reference data
(``study/data/paper_reference.json``): Table 1's means and the bar chart's means
and asymmetric 95 % CI bounds, both kept. The two cells on which they disagree
(the proposed method's sketch fidelity, 3.70 vs 3.69, and artifact level,
3.66 vs 3.61) are flagged; Table 1 is the reference.

References
----------
.. [1] TexSketch, §4 "Results and Comparison", Table 1 (tab:comparison) and
   Fig. 4 (fig:mean-rating-bars).
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from functools import lru_cache
from importlib import resources
from typing import Any

from texsketch.constants import STUDY_SCALE

__all__ = [
    "CRITERIA",
    "Criterion",
    "SCALE",
    "SCALE_LABELS",
    "PAPER_METHODS",
    "criterion_keys",
    "load_reference",
    "reference_means",
]


@dataclass(frozen=True)
class Criterion:
    """One rating criterion of the paper's user study (§4).

    Parameters
    ----------
    key : str
        Identifier used in data files, e.g. ``"sketch_fidelity"``.
    label : str
        The column heading of Table 1.
    short : str
        The x tick label of the bar chart (Fig. 4).
    question : str
        The question shown to participants.
    definition : str
        The paper's definition, verbatim.

    References
    ----------
    .. [1] TexSketch, §4 "Results and Comparison", Table 1 (tab:comparison) and
       Fig. 4 (fig:mean-rating-bars).

    Examples
    --------
    >>> CRITERIA[3].label, CRITERIA[3].short
    ('Sketch fidelity', 'Sketch fid.')
    """

    key: str
    label: str
    short: str
    question: str
    definition: str


CRITERIA = (
    Criterion(
        "color_consistency",
        "Color consistency",
        "Color cons.",
        "How coherent and consistent are the colors?",
        "color coherence and consistency, assessing whether semantically related regions "
        "receive balanced and consistent colors",
    ),
    Criterion(
        "overall_aesthetics",
        "Overall aesthetics",
        "Aesthetics",
        "How visually attractive is the result overall?",
        "overall aesthetic appeal, measuring the visual attractiveness of the final rendering",
    ),
    Criterion(
        "semantic_correctness",
        "Semantic correctness",
        "Semantic corr.",
        "How plausible are the colors for the objects shown?",
        "semantic correctness, evaluating how convincingly the image objects receive "
        "semantically plausible colors",
    ),
    Criterion(
        "sketch_fidelity",
        "Sketch fidelity",
        "Sketch fid.",
        "How well does the result preserve the sketch's structure and fine lines?",
        "sketch fidelity, measuring how well the generated result preserves the original "
        "sketch structure and fine line details",
    ),
    Criterion(
        "artifact_level",
        "Artifact level",
        "Artifacts",
        "How free is the result of artifacts (color bleeding, texture breaks, noise)? "
        "Higher = fewer artifacts.",
        "artifact level, assessing the presence of undesirable visual artifacts such as color "
        "bleeding, texture discontinuities, or rendering noise",
    ),
)

#: The rating scale and the paper's anchor words (§4).
SCALE = (1, 5)
SCALE_LABELS = STUDY_SCALE
#: The methods in the order of Table 1's rows.
PAPER_METHODS = ("ColorizeDiffusionXL", "SketchDeco", "Ours")


def criterion_keys() -> tuple[str, ...]:
    """The criterion keys in the paper's column order.

    Returns
    -------
    tuple of str
        The :attr:`Criterion.key` of every entry of :data:`CRITERIA`, in Table 1's
        column order.

    References
    ----------
    .. [1] TexSketch, §4 "Results and Comparison", Table 1 (tab:comparison).

    Examples
    --------
    >>> criterion_keys()[0], len(criterion_keys())
    ('color_consistency', 5)
    """
    return tuple(c.key for c in CRITERIA)


@lru_cache(maxsize=1)
def _load() -> str:
    return resources.files("study").joinpath("data/paper_reference.json").read_text("utf-8")


def load_reference() -> dict[str, Any]:
    """The paper's reported user-study numbers with their citation.

    Returns
    -------
    ref : dict
        Keys ``citation``, ``design``, ``table1`` (``means[method][criterion]``),
        ``bar_chart`` (``means``, ``plus``, ``minus``: the CI bounds are
        ``mean + plus`` and ``mean - minus``), ``disagreements`` (cells where
        Table 1 and the bar chart differ, each with ``use="table1"``) and
        ``reference_source`` (``"table1"``).

    References
    ----------
    .. [1] TexSketch, §4 "Results and Comparison", Table 1 (tab:comparison) and
       Fig. 4 (fig:mean-rating-bars).

    Examples
    --------
    >>> ref = load_reference()
    >>> [(d["criterion"], d["table1"], d["bar_chart"]) for d in ref["disagreements"]]
    [('sketch_fidelity', 3.7, 3.69), ('artifact_level', 3.66, 3.61)]
    """
    return json.loads(_load())


def reference_means() -> dict[str, dict[str, float]]:
    """Table 1's means, ``{method: {criterion: mean}}`` (the reference).

    Returns
    -------
    dict of str -> dict of str -> float
        Mean opinion score per method (Table 1's rows, :data:`PAPER_METHODS`) and
        criterion (:func:`criterion_keys`).

    References
    ----------
    .. [1] TexSketch, §4 "Results and Comparison", Table 1 (tab:comparison).

    Examples
    --------
    >>> reference_means()["Ours"]["sketch_fidelity"]
    3.7
    """
    ref = load_reference()
    means: dict[str, dict[str, float]] = ref[ref["reference_source"]]["means"]
    return means
