"""Validation of the metrics: graded degradations of good outputs, Spearman ρ, cross-table.

A metric is valid when it tracks the damage it is about and ignores the rest. The suite
takes good outputs (the bundled samples colorized in several styles), damages each with
every degradation of :data:`DEGRADATIONS` at the strengths 0 … 5 and measures every
metric at every strength:

- **tracking**: per output, the Spearman ρ between strength and score; its mean over the
  outputs, signed by the expected direction, must reach ``rho_min`` (0.9) for each
  metric on each degradation it targets;
- **specificity**: an off-target degradation's median score change at strength 5, as a
  share of the largest on-target change (the *shift*), must stay within ``shift_max``
  (0.25) unless the coupling is listed in :data:`COUPLINGS` with its reason.

``docs/metrics.md`` shows the table; ``tests/test_metric_validation.py`` runs the suite.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import cv2
import numpy as np
from numpy.typing import NDArray
from scipy.stats import spearmanr

from .. import samples
from ..errors import InputError
from ..io import load_sketch
from ..pipeline import colorize
from ..seeds import derive_seed
from ._degrade import DEGRADATIONS, LEVELS, degrade
from ._evaluate import METRICS, evaluate
from ._labelled import labelled_set
from ._semantic import semantic_plausibility

__all__ = ["ValidationItem", "Validation", "COUPLINGS", "validation_set",
           "semantic_validation_set", "SEMANTIC_METRIC", "validate"]

#: The metric that needs hand labels (an item's ``families``) rather than the image alone.
SEMANTIC_METRIC = "semantic_plausibility"

#: Off-target couplings that are allowed, with the reason (metric, degradation) -> why.
COUPLINGS: dict[tuple[str, str], str] = {
    ("texture_grain", "colour noise"):
        "per-pixel noise is luminance variation at the grain scale (periods of 2-8 px); "
        "color_noise tells the two apart (noise is chromatic, grain is not)",
    ("contrast", "hue shift"):
        "rotating every hue pushes colours out of the sRGB gamut; clipping them lowers "
        "their chroma and so the CIEDE2000 contrast between neighbours",
    ("semantic_plausibility", "desaturation"):
        "a colour's family is what the metric reads, and desaturation changes it (a grey "
        "apple, a grey sun): it is a semantic damage too",
    ("semantic_plausibility", "hue shift"):
        "rotating every hue moves colours into other families, a semantic damage too; "
        "families wrap around the hue circle, so plausibility does not fall monotonically "
        "with the angle and the graded damage is 'implausible hues'",
}

#: A metric function: (sketch, image, labels) -> {metric: value}.
MetricFn = Callable[[NDArray[np.float32], NDArray[np.uint8], NDArray[np.int32]],
                    Mapping[str, float]]


def _evaluate(sketch: NDArray[np.float32], image: NDArray[np.uint8],
              labels: NDArray[np.int32]) -> Mapping[str, float]:
    return evaluate(sketch, image, labels)


@dataclass(frozen=True)
class ValidationItem:
    """One good output of the validation set.

    Parameters
    ----------
    name : str
        The sample sketch's name.
    style : str
        The style it was colorized in.
    sketch : (H, W) ndarray of float32
        The input sketch.
    image : (H, W, 3) ndarray of uint8
        The output.
    labels : (H, W) ndarray of int32
        The input's segmentation.
    families : mapping of int to set of str, optional
        Hand labels: the acceptable colour families per region id of ``labels``
        (:func:`semantic_validation_set`); what :data:`SEMANTIC_METRIC` is scored on.
    """

    name: str
    style: str
    sketch: NDArray[np.float32] = field(repr=False)
    image: NDArray[np.uint8] = field(repr=False)
    labels: NDArray[np.int32] = field(repr=False)
    families: Mapping[int, set[str]] | None = field(default=None, repr=False)


def validation_set(*, side: int = 128, styles: Sequence[str] = ("base", "cel"),
                   names: Sequence[str] | None = None, seed: int = 0) -> list[ValidationItem]:
    """Good outputs to validate the metrics on: the bundled samples in several styles.

    Parameters
    ----------
    side : int, optional
        The sketches' longest side in px (small keeps the suite fast).
    styles : sequence of str, optional
        The styles to colorize each sketch in.
    names : sequence of str, optional
        The samples; default all of :func:`texsketch.samples.names`.
    seed : int, optional
        The user seed; each output's seed is derived from it, the sample and the style.

    Returns
    -------
    list of ValidationItem
        ``len(names) × len(styles)`` outputs, sample-major.

    Examples
    --------
    >>> items = validation_set(side=64, styles=("cel",), names=("fish",))
    >>> items[0].name, items[0].style, items[0].image.shape
    ('fish', 'cel', (64, 64, 3))
    """
    if side < 32:
        raise InputError(f"side: expected at least 32 px, got {side!r}")
    out = []
    for name in samples.names() if names is None else names:
        sk = load_sketch(samples.load(name), max_side=side)
        for st in styles:
            r = colorize(sk, style=st, seed=derive_seed(seed, name, st))
            out.append(ValidationItem(name, st, sk, r.image, np.asarray(r.regions.labels)))
    return out


def semantic_validation_set(*, side: int = 128, styles: Sequence[str] = ("base",),
                            names: Sequence[str] | None = None, seed: int = 0,
                            min_plausibility: float = 0.75,
                            max_families: float = 10.0) -> list[ValidationItem]:
    """Good outputs with hand labels, to validate :data:`SEMANTIC_METRIC`.

    The drawings of :func:`texsketch.metrics.labelled_set` (the bundled samples and 36
    drawings whose regions a person labelled with the colour families they accept,
    independently of the planner's knowledge), colorized with the semantic planner and
    their category. *Good* means plausible to begin with: an output whose hand-labelled
    plausibility is below ``min_plausibility`` is left out (making an implausible output
    implausible has no direction to measure), and so is a drawing whose labels accept
    ``max_families`` or more of the colour families on average over its area (a fish, a
    teapot or a mug may be any colour: no hue is implausible for them).

    Parameters
    ----------
    side : int, optional
        The sketches' longest side in px.
    styles : sequence of str, optional
        The styles to colorize each drawing in.
    names : sequence of str, optional
        Drawings of the labelled set; default all 48.
    seed : int, optional
        The user seed; each output's seed is derived from it, the drawing and the style.
    min_plausibility : float, optional
        The least plausibility of an output kept.
    max_families : float, optional
        The area-weighted mean number of accepted families from which a drawing is left
        out.

    Returns
    -------
    list of ValidationItem
        With ``families`` set, drawing-major.

    Examples
    --------
    >>> items = semantic_validation_set(side=64, names=("tree", "carrot"))
    >>> [(it.name, it.style) for it in items], bool(items[0].families)
    ([('tree', 'base'), ('carrot', 'base')], True)
    """
    if side < 32:
        raise InputError(f"side: expected at least 32 px, got {side!r}")
    drawings = labelled_set()
    if names is not None:
        known = {d.name: d for d in drawings}
        unknown = sorted(set(names) - set(known))
        if unknown:
            raise InputError(f"names: not in the labelled set: {', '.join(unknown)}")
        drawings = [known[n] for n in names]
    out = []
    for d in drawings:
        full = d.image()
        sk = load_sketch(full, max_side=side)
        for st in styles:
            r = colorize(sk, style=st, seed=derive_seed(seed, d.name, st), category=d.category)
            labels = np.asarray(r.regions.labels, np.int32)
            # the hand labels' points are in the drawing's own pixels
            big = cv2.resize(labels, (full.shape[1], full.shape[0]),
                             interpolation=cv2.INTER_NEAREST)
            families = d.labels(big)
            area = {i: int((labels == i).sum()) for i in families}
            accepted = sum(len(families[i]) * a for i, a in area.items()) / max(
                sum(area.values()), 1)
            if accepted >= max_families:
                continue  # any colour will do (a fish, a mug): no hue is implausible
            if semantic_plausibility(r.image, labels, families) >= min_plausibility:
                out.append(ValidationItem(d.name, st, sk, r.image, labels, families))
    return out


def _rho(values: Sequence[float]) -> float:
    """Spearman ρ of strength (0 … 5) and score; 0 for a score that does not move."""
    v = np.asarray(values, np.float64)
    ok = np.isfinite(v)
    if ok.sum() < 3:
        return math.nan
    if np.ptp(v[ok]) == 0:
        return 0.0
    return float(spearmanr(np.arange(v.size)[ok], v[ok])[0])


@dataclass(frozen=True)
class Validation:
    """The outcome of :func:`validate`.

    Parameters
    ----------
    scores : list of dict
        One row per output × degradation × strength: ``item``, ``style``,
        ``degradation``, ``level`` and every metric.
    rho : dict
        ``{(metric, degradation): mean Spearman ρ over the outputs}``.
    rho_min_over_items : dict
        ``{(metric, degradation): the lowest per-output ρ}``.
    shift : dict
        ``{(metric, degradation): median change at strength 5 / largest on-target one}``.
    metrics, degradations : tuple of str
        The rows and columns.
    n_items : int
        The number of good outputs.
    """

    scores: list[dict[str, Any]]
    rho: dict[tuple[str, str], float]
    rho_min_over_items: dict[tuple[str, str], float]
    shift: dict[tuple[str, str], float]
    metrics: tuple[str, ...]
    degradations: tuple[str, ...]
    n_items: int

    def targets(self, metric: str) -> dict[str, int]:
        """The degradations ``metric`` must track, with the expected direction.

        Parameters
        ----------
        metric : str
            A metric name.

        Returns
        -------
        dict of str to int
            ``{degradation: -1 (falls) or +1 (rises)}``.
        """
        return {d: DEGRADATIONS[d].targets[metric] for d in self.degradations
                if metric in DEGRADATIONS[d].targets}

    def failures(self, *, rho_min: float = 0.9, shift_max: float = 0.25) -> list[str]:
        """What fails: a one-line reason per metric × degradation, empty when all pass.

        Parameters
        ----------
        rho_min : float, optional
            The least mean ρ (signed by the expected direction) on a target.
        shift_max : float, optional
            The largest off-target shift outside :data:`COUPLINGS`.

        Returns
        -------
        list of str
            The failures.
        """
        out = []
        for m in self.metrics:
            tg = self.targets(m)
            if not tg:
                out.append(f"{m}: no degradation targets it")
            for d in self.degradations:
                if d in tg:
                    r = self.rho[(m, d)]
                    if not r * tg[d] >= rho_min:
                        want = "falling" if tg[d] < 0 else "rising"
                        out.append(f"{m} on {d}: mean rho {r:+.2f}, expected {want} "
                                   f"(|rho| >= {rho_min})")
                elif (m, d) not in COUPLINGS and abs(self.shift[(m, d)]) > shift_max:
                    out.append(f"{m} on {d}: moves by {self.shift[(m, d)]:+.2f} of its own "
                               f"degradation's change (> {shift_max})")
        return out

    def table(self) -> list[dict[str, Any]]:
        """One row per metric × degradation for a table or a CSV.

        Returns
        -------
        list of dict
            ``metric``, ``degradation``, ``target`` (expected direction, 0 off-target),
            ``rho`` (mean), ``rho_min`` (lowest per output) and ``shift``.
        """
        return [{"metric": m, "degradation": d, "target": self.targets(m).get(d, 0),
                 "rho": self.rho[(m, d)], "rho_min": self.rho_min_over_items[(m, d)],
                 "shift": self.shift[(m, d)]}
                for m in self.metrics for d in self.degradations]

    def curves(self, metric: str, degradation: str) -> NDArray[np.float64]:
        """The scores of ``metric`` at strengths 0 … 5 of ``degradation``, per output.

        Parameters
        ----------
        metric : str
            A validated metric.
        degradation : str
            A degradation of the run.

        Returns
        -------
        (n_items, 6) ndarray of float64
            One row per output.
        """
        rows = [r for r in self.scores if r["degradation"] == degradation]
        keys = list(dict.fromkeys((r["item"], r["style"]) for r in rows))
        out = np.full((len(keys), LEVELS[-1] + 1), np.nan)
        for r in rows:
            out[keys.index((r["item"], r["style"])), r["level"]] = r[metric]
        return out


def validate(items: Sequence[ValidationItem] | None = None, *,
             degradations: Sequence[str] | None = None,
             metrics: Sequence[str] | None = None, metric_fn: MetricFn | None = None,
             seed: int = 0) -> Validation:
    """Run the validation suite: every metric × degradation × strength on every output.

    Parameters
    ----------
    items : sequence of ValidationItem, optional
        The good outputs; default :func:`validation_set` (24 outputs at 128 px).
    degradations : sequence of str, optional
        Names of :data:`DEGRADATIONS`; default all.
    metrics : sequence of str, optional
        The metrics to validate; default :data:`METRICS`. :data:`SEMANTIC_METRIC` is
        scored on the items' hand labels (:func:`semantic_validation_set`).
    metric_fn : callable, optional
        ``(sketch, image, labels) -> {metric: value}``; default
        :func:`texsketch.metrics.evaluate`.
    seed : int, optional
        The seed of the random degradations.

    Returns
    -------
    Validation
        The scores, the ρ and shift tables; ``.failures()`` says what fails.

    Examples
    --------
    >>> items = validation_set(side=64, styles=("cel",), names=("fish", "house"))
    >>> v = validate(items, degradations=["holes", "line erosion"],
    ...              metrics=["coverage", "line_fidelity"])
    >>> v.rho[("coverage", "holes")], v.rho[("line_fidelity", "line erosion")] < -0.9
    (-1.0, True)
    >>> v.failures()[:1]  # line erosion is not a target of coverage, nor holes of fidelity
    []
    """
    items = validation_set() if items is None else list(items)
    degs = tuple(DEGRADATIONS if degradations is None else degradations)
    for d in degs:
        if d not in DEGRADATIONS:
            raise InputError(f"degradations: unknown {d!r}; choose from "
                             f"{', '.join(DEGRADATIONS)}")
    names = tuple(METRICS if metrics is None else metrics)
    fn: MetricFn = metric_fn or _evaluate
    image_only = any(m != SEMANTIC_METRIC for m in names)

    def measure(it: ValidationItem, img: NDArray[np.uint8]) -> dict[str, float]:
        got = dict(fn(it.sketch, img, it.labels)) if image_only else {}
        if SEMANTIC_METRIC in names and it.families is not None:
            got[SEMANTIC_METRIC] = semantic_plausibility(img, it.labels, it.families)
        return got

    scores: list[dict[str, Any]] = []
    for it in items:
        base = measure(it, it.image)
        for d in degs:
            key = {"item": it.name, "style": it.style, "degradation": d}
            scores.append({**key, "level": 0, **{m: base.get(m, math.nan) for m in names}})
            for k in LEVELS:
                img = degrade(it.image, d, k, sketch=it.sketch, regions=it.labels, seed=seed)
                got = measure(it, img)
                scores.append({**key, "level": k,
                               **{m: got.get(m, math.nan) for m in names}})
    rho, rho_lo, delta = {}, {}, {}
    by: dict[tuple[str, str, str], list[dict[str, Any]]] = {}
    for r in scores:
        by.setdefault((r["item"], r["style"], r["degradation"]), []).append(r)
    for m in names:
        for d in degs:
            rs, ds = [], []
            for (_, _, dd), rows in by.items():
                if dd != d:
                    continue
                v = [x[m] for x in sorted(rows, key=lambda x: x["level"])]
                rs.append(_rho(v))
                ds.append(v[-1] - v[0])
            rho[(m, d)] = float(np.nanmean(rs)) if np.isfinite(rs).any() else math.nan
            rho_lo[(m, d)] = float(np.nanmin(rs)) if np.isfinite(rs).any() else math.nan
            delta[(m, d)] = float(np.nanmedian(ds)) if np.isfinite(ds).any() else math.nan
    shift = {}
    for m in names:
        own = [abs(delta[(m, d)]) for d in degs if m in DEGRADATIONS[d].targets]
        ref = max(own, default=0.0)
        for d in degs:
            shift[(m, d)] = delta[(m, d)] / ref if ref > 0 else math.nan
    return Validation(scores, rho, rho_lo, shift, names, degs, len(items))
