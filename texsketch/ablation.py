"""Ablations: remove one component at a time, re-run only the stages after it, measure.

:data:`ABLATIONS` names each variant and what it changes: a style parameter (§3.4
components: shadow, curvature, rim, Gabor grain, strokes, dots, quantisation), a §3.3
descriptor option (JFA instead of exact EDT; the paper-literal fields without span or
curvature smoothing; the shadow proxy |n·L| or signed), the ``paper`` preset (the paper's
equations and nothing else) or a §3.1/§3.2 back end. :func:`run_ablations` reuses every stage
the variant does not change (``colorize(regions=..., plan=..., fields=...)``), so only
the changed stage and the ones after it are recomputed, and returns each image with its
:func:`texsketch.metrics.evaluate` numbers.
"""

from __future__ import annotations

import time
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from . import samples
from .errors import InputError
from .geometry import describe
from .io import load_sketch
from .metrics import METRICS, compare_pairs, evaluate, summarize
from .pipeline import Result, colorize
from .segmentation import Regions
from .styles import Style, load_style

__all__ = ["ABLATIONS", "ABLATION_SAMPLES", "available_ablations", "run_ablations",
           "ablation_table", "ablation_study", "ablation_summary", "ablation_pairs",
           "compare_nearest"]

#: One variant: the first stage it changes and what it changes there.
Variant = tuple[str, Mapping[str, Any]]

#: name -> (stage, changes). ``stage`` is the first stage the variant changes:
#: ``style`` (shader parameters), ``describe`` (descriptor options, over the style's own),
#: ``preset`` (another style with its own field settings, e.g. ``paper``: the paper's
#: equations only), ``colors`` or ``segment`` (back ends). Of the two shadow variants one
#: equals ``full`` (the style's ``describe.shadow``); both are listed so any style is covered.
ABLATIONS: dict[str, Variant] = {
    "full": ("style", {}),
    "no shadow": ("style", {"shadow_range": (1.0, 1.0)}),
    "no curvature": ("style", {"curv_range": (1.0, 1.0)}),
    "no rim": ("style", {"rim_range": (1.0, 1.0)}),
    "no Gabor": ("style", {"gabor_weights": (0.0, 0.0, 0.0)}),
    "no strokes": ("style", {"stroke_tau": 0.0}),
    "no dots": ("style", {"dot_tau": 0.0}),
    "no quantisation": ("style", {"shadow_levels": 0, "curv_levels": 0, "dist_levels": 0}),
    "JFA (not EDT)": ("describe", {"nearest": "jfa"}),
    "paper-literal fields": ("describe", {"span_radius": 0.0, "curv_smooth": 0.0,
                                          "hole_fraction": 0.0}),
    "shadow |n·L| (Eq. 7)": ("describe", {"shadow": "abs"}),
    "shadow signed": ("describe", {"shadow": "signed"}),
    "preset: paper": ("preset", {"style": "paper"}),
    "colors: heuristic (no knowledge)": ("colors", {"method": "heuristic"}),
    "colors: palette": ("colors", {"method": "palette",
                                   "palette": ["#e63946", "#f1c453", "#2a9d8f", "#457b9d",
                                               "#8d6a9f", "#f4a261"]}),
}


def available_ablations(*, sam_models: Mapping[str, Any] | None = None,
                        vlm: Mapping[str, Any] | None = None) -> dict[str, Variant]:
    """:data:`ABLATIONS` plus the optional back ends the caller can run.

    Parameters
    ----------
    sam_models : mapping, optional
        ``{"encoder": ..., "decoder": ...}`` ONNX paths of a SAM model; adds
        ``segmenter: sam`` (§3.1).
    vlm : mapping, optional
        :func:`texsketch.plan_colors` options of a VLM server, e.g. ``base_url`` and
        ``model``; adds ``colors: vlm`` (§3.2).

    Returns
    -------
    dict
        ``{name: (stage, changes)}``, :data:`ABLATIONS` first.

    Examples
    --------
    >>> v = available_ablations(sam_models={"encoder": "enc.onnx", "decoder": "dec.onnx"})
    >>> len(v) - len(ABLATIONS), v["segmenter: sam"][0]
    (1, 'segment')
    """
    out = dict(ABLATIONS)
    if sam_models:
        out["segmenter: sam"] = ("segment", {"method": "sam", **sam_models})
    if vlm:
        out["colors: vlm"] = ("colors", {"method": "vlm", **vlm})
    return out


def run_ablations(sketch: Any, *, style: str | Style = "base", seed: int = 0,
                  variants: Mapping[str, Variant] | None = None,
                  metrics: bool = True, category: str | None = None) -> list[dict[str, Any]]:
    """Colorize ``sketch`` once per variant, re-running only the stages a variant changes.

    The full run comes first; a variant reuses every stage before the one it changes
    (``colorize(regions=..., plan=..., fields=...)``), so its image differs from the
    full run's only by that change. A descriptor variant that sets the style's own
    values (e.g. ``shadow signed`` for ``base``) is the full run itself (its ``result``
    is the full run's, measured once).

    Parameters
    ----------
    sketch : str, path-like or array_like
        Anything :func:`texsketch.colorize` accepts.
    style : str or Style, optional
        The style of the full run.
    seed : int, optional
        The seed of every run.
    variants : mapping of str to (str, mapping), optional
        ``{name: (stage, changes)}``; default :data:`ABLATIONS` (see
        :func:`available_ablations` for the optional back ends).
    metrics : bool, optional
        Measure every image with :func:`texsketch.metrics.evaluate` on the full run's
        regions.
    category : str, optional
        What the sketch shows (the colour planner's ``category``), for the runs that plan
        colours with the default planner.

    Returns
    -------
    list of dict
        Per variant, in order: ``name``, ``stage``, ``changes``, ``result``
        (:class:`~texsketch.pipeline.Result`), ``seconds`` (of the stages re-run) and,
        with ``metrics``, every metric of :data:`texsketch.metrics.METRICS`.

    Raises
    ------
    InputError
        A variant with an unknown stage.

    References
    ----------
    .. [1] TexSketch, Algorithm 1 (the stages a variant re-runs), §3.3 (descriptor
       options) and §3.4 (the shader components removed one at a time).

    Examples
    --------
    >>> from texsketch import load_sketch, samples
    >>> sk = load_sketch(samples.load("fish"), max_side=96)
    >>> rows = run_ablations(sk, variants={k: ABLATIONS[k] for k in ("full", "no strokes")})
    >>> for r in rows:
    ...     print(r["name"], r["stage"], float(r["result"].layers.components["strokes"].max())
    ...           > 0, r["line_fidelity"])
    full style True 1.0
    no strokes style False 1.0
    >>> rows[1]["result"].regions is rows[0]["result"].regions
    True
    """
    variants = ABLATIONS if variants is None else variants
    st = load_style(style)
    t0 = time.perf_counter()
    full = colorize(sketch, style=st, seed=seed, category=category)
    t_full = time.perf_counter() - t0
    out = []
    measured: dict[int, dict[str, float]] = {}
    for name, (stage, changes) in variants.items():
        t0 = time.perf_counter()
        res: Result
        if stage == "style":
            res = full if not changes else colorize(
                full.sketch, style=st.replace(**changes), seed=seed, regions=full.regions,
                plan=full.plan, fields=full.fields)
        elif stage == "describe":
            own = all(getattr(st.describe, k, None) == v for k, v in changes.items())
            res = full if own else colorize(full.sketch, style=st, seed=seed,
                                            regions=full.regions, plan=full.plan, **changes)
        elif stage == "preset":
            res = colorize(full.sketch, style=changes["style"], seed=seed,
                           regions=full.regions, plan=full.plan)
        elif stage == "colors":
            res = colorize(full.sketch, style=st, seed=seed, regions=full.regions,
                           fields=full.fields, colors=dict(changes))
        elif stage == "segment":
            kw = dict(changes)
            res = colorize(full.sketch, style=st, seed=seed, segmenter=kw.pop("method"),
                           category=category, **kw)
        else:
            raise InputError(f"variants[{name!r}]: unknown stage {stage!r}")
        secs = t_full if res is full else time.perf_counter() - t0
        row = {"name": name, "stage": stage, "changes": changes, "result": res,
               "seconds": secs}
        if metrics:
            if id(res) not in measured:  # a variant that is the style's own is full
                measured[id(res)] = evaluate(full.sketch, res.image, full.regions)
            row.update(measured[id(res)])
        out.append(row)
    return out


def ablation_table(rows: list[dict[str, Any]], *,
                   metrics: list[str] | tuple[str, ...] | None = None) -> list[dict[str, Any]]:
    """The rows of :func:`run_ablations` without the images, ready for a table or a CSV.

    Parameters
    ----------
    rows : list of dict
        The output of :func:`run_ablations`, or the rows of one sketch of
        :func:`ablation_study`.
    metrics : sequence of str, optional
        The metric columns; default :data:`texsketch.metrics.METRICS` (None where a row
        has no such metric, e.g. run with ``metrics=False``).

    Returns
    -------
    list of dict
        Per row: ``variant``, ``stage``, ``seconds`` (rounded to ms) and the metrics.

    Examples
    --------
    >>> from texsketch import load_sketch, samples
    >>> sk = load_sketch(samples.load("fish"), max_side=96)
    >>> rows = run_ablations(sk, variants={"no dots": ABLATIONS["no dots"]}, metrics=False)
    >>> t = ablation_table(rows, metrics=["coverage"])
    >>> t[0]["variant"], t[0]["stage"], t[0]["coverage"]
    ('no dots', 'style', None)
    """
    keys = list(METRICS if metrics is None else metrics)
    return [{"variant": r.get("name", r.get("variant")), "stage": r["stage"],
             "seconds": round(r["seconds"], 3), **{k: r.get(k) for k in keys}} for r in rows]


#: The sketches of :func:`ablation_study` by default: clean and freehand, few to many regions.
ABLATION_SAMPLES = ("teapot", "house", "fish", "cat_face", "car", "flower_freehand")


def ablation_study(sketches: Mapping[str, Any] | Sequence[str] | None = None, *,
                   style: str | Style = "base", seed: int = 0,
                   variants: Mapping[str, Variant] | None = None,
                   max_side: int | None = 128) -> list[dict[str, Any]]:
    """:func:`run_ablations` on several sketches: the rows for intervals and paired tests.

    Parameters
    ----------
    sketches : mapping of str to sketch, or sequence of sample names, optional
        ``{name: anything load_sketch accepts}`` or bundled sample names; default
        :data:`ABLATION_SAMPLES` (six).
    style : str or Style, optional
        The style of every full run.
    seed : int, optional
        The seed of every run.
    variants : mapping of str to (str, mapping), optional
        Default :data:`ABLATIONS`.
    max_side : int, optional
        Longest side the sketches are scaled to (None: as given); by default 128 px, the
        size the metrics are validated at (:func:`texsketch.metrics.validate`).

    Returns
    -------
    list of dict
        Per sketch and variant: ``image`` (the sketch's name), ``variant``, ``stage``,
        ``result``, ``seconds`` and every metric of :data:`texsketch.metrics.METRICS`.

    Examples
    --------
    >>> rows = ablation_study(["fish", "tree"], max_side=64,
    ...                       variants={k: ABLATIONS[k] for k in ("full", "no strokes")})
    >>> [(r["image"], r["variant"]) for r in rows]
    [('fish', 'full'), ('fish', 'no strokes'), ('tree', 'full'), ('tree', 'no strokes')]
    """
    if sketches is None:
        sketches = ABLATION_SAMPLES
    named = (dict(sketches) if isinstance(sketches, Mapping)
             else {n: samples.load(n) for n in sketches})
    out = []
    for name, sk in named.items():
        for r in run_ablations(load_sketch(sk, max_side=max_side), style=style, seed=seed,
                               variants=variants):
            row = {k: v for k, v in r.items() if k not in ("name", "changes")}
            out.append({"image": name, "variant": r["name"], **row})
    return out


def ablation_summary(rows: Sequence[Mapping[str, Any]], *,
                     metrics: Sequence[str] | None = None, seed: int = 0
                     ) -> list[dict[str, Any]]:
    """Mean and 95 % bootstrap interval over the sketches of every metric, per variant.

    Parameters
    ----------
    rows : sequence of mapping
        :func:`ablation_study`'s rows.
    metrics : sequence of str, optional
        Default :data:`texsketch.metrics.METRICS`.
    seed : int, optional
        The bootstrap's seed.

    Returns
    -------
    list of dict
        :func:`texsketch.metrics.summarize` rows grouped by ``variant``.

    Examples
    --------
    >>> rows = [{"variant": "full", "image": i, "coverage": v} for i, v in enumerate([1, .9])]
    >>> [(r["variant"], r["n"], r["mean"]) for r in ablation_summary(rows, metrics=["coverage"])]
    [('full', 2, 0.95)]
    """
    return summarize(rows, by=("variant",), metrics=metrics, seed=seed)


def ablation_pairs(rows: Sequence[Mapping[str, Any]], *, reference: str = "full",
                   metrics: Sequence[str] | None = None, seed: int = 0
                   ) -> list[dict[str, Any]]:
    """Every variant against ``reference`` over the same sketches, per metric.

    :func:`texsketch.metrics.compare_pairs` with A = ``reference``: the mean paired
    difference full − variant, its bootstrap interval, the Wilcoxon signed-rank p-value and
    its Holm correction across the metrics of the pair.

    Parameters
    ----------
    rows : sequence of mapping
        :func:`ablation_study`'s rows.
    reference : str, optional
        The variant every other one is compared with.
    metrics : sequence of str, optional
        Default :data:`texsketch.metrics.METRICS`.
    seed : int, optional
        The bootstrap's seed.

    Returns
    -------
    list of dict
        Rows with the keys of :data:`texsketch.metrics.PAIR_COLUMNS`.

    Examples
    --------
    >>> rows = [{"variant": v, "image": i, "coverage": c - (v == "x") * 0.1}
    ...         for v in ("full", "x") for i, c in enumerate([1.0, 0.9, 0.8])]
    >>> p = ablation_pairs(rows, metrics=["coverage"])[0]
    >>> p["a"], p["b"], p["n"], round(p["diff"], 3)
    ('full', 'x', 3, 0.1)
    """
    return compare_pairs(rows, by=("variant",), on="image", metrics=metrics,
                         reference=reference, seed=seed)


def compare_nearest(regions: Regions, *, repeats: int = 3, seed: int = 0,
                    **options: Any) -> dict[str, Any]:
    """Jump flooding against the exact EDT for :func:`texsketch.describe` (§3.3).

    Both methods run ``repeats`` times; the fastest run of each is reported, with how
    far JFA's distances d(p) are from the exact ones.

    Parameters
    ----------
    regions : Regions
        The §3.1 partition to describe.
    repeats : int, optional
        Runs per method (at least 1).
    seed : int, optional
        The seed of :func:`texsketch.describe`.
    **options
        More :func:`texsketch.describe` keywords (``method`` excepted), for both runs.

    Returns
    -------
    dict
        ``edt`` and ``jfa`` (:class:`~texsketch.geometry.Fields`), ``seconds``
        (``{"edt": s, "jfa": s}``), ``error`` (``(H, W)`` float32, JFA distance − exact
        distance in px, 0 outside regions), ``exact_fraction`` (region pixels whose JFA
        distance is the exact one), ``max_error`` and ``mean_error`` (px), and
        ``shadow_max_diff`` (largest M_shadow difference).

    References
    ----------
    .. [1] TexSketch, §3.3.1 "Distance Field", Eq. (2) (d(p), the distance to the
       nearest boundary pixel).
    .. [2] G. Rong and T.-S. Tan, "Jump flooding in GPU with applications to Voronoi
       diagram and distance transform", Proc. I3D 2006, 109–116.

    Examples
    --------
    On a disk JFA finds every exact distance:

    >>> yy, xx = np.mgrid[:48, :48]
    >>> disk = Regions.from_labels((((yy - 24) ** 2 + (xx - 24) ** 2) < 18**2).astype(np.int32))
    >>> r = compare_nearest(disk, repeats=1)
    >>> r["exact_fraction"], r["max_error"], sorted(r["seconds"])
    (1.0, 0.0, ['edt', 'jfa'])
    """
    out, secs = {}, {}
    for method in ("edt", "jfa"):
        best = float("inf")
        for _ in range(max(1, int(repeats))):
            t0 = time.perf_counter()
            out[method] = describe(regions, seed=seed, nearest=method, **options)
            best = min(best, time.perf_counter() - t0)
        secs[method] = best
    inside = np.asarray(regions.labels) > 0
    err = np.where(inside, out["jfa"].distance - out["edt"].distance, 0).astype(np.float32)
    e = np.abs(err[inside]) if inside.any() else np.zeros(1, np.float32)
    return {"edt": out["edt"], "jfa": out["jfa"], "seconds": secs, "error": err,
            "exact_fraction": float(np.mean(e < 1e-4)), "max_error": float(e.max()),
            "mean_error": float(e.mean()),
            "shadow_max_diff": float(np.abs(out["jfa"].shadow - out["edt"].shadow).max())}
