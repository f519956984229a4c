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

__all__ = ["ABLATIONS", "available_ablations", "run_ablations", "ablation_table",
           "compare_nearest"]

#: name -> (stage, changes). ``stage`` is the first stage the variant changes:
#: ``style`` (shader parameters), ``describe`` (descriptor options, over the style's own),
#: ``preset`` (another style with its own field settings, e.g. ``paper``: the paper's
#: equations only), ``colors`` or ``segment`` (back ends). Of the two shadow variants one
#: equals ``full`` (the style's ``shadow_mode``); both are listed so any style is covered.
ABLATIONS = {
    "full": ("style", {}),
    "no shadow": ("style", {"shadow_range": (1.0, 1.0)}),
    "no curvature": ("style", {"curv_range": (1.0, 1.0)}),
    "no rim": ("style", {"rim_range": (1.0, 1.0)}),
    "no Gabor": ("style", {"gabor_weights": (0.0, 0.0, 0.0)}),
    "no strokes": ("style", {"stroke_tau": 0.0}),
    "no dots": ("style", {"dot_tau": 0.0}),
    "no quantisation": ("style", {"shadow_levels": 0, "curv_levels": 0, "dist_levels": 0}),
    "JFA (not EDT)": ("describe", {"method": "jfa"}),
    "paper-literal fields": ("describe", {"span_radius": 0.0, "curv_smooth": 0.0,
                                          "hole_fraction": 0.0}),
    "shadow |n·L| (Eq. 7)": ("describe", {"shadow": "abs"}),
    "shadow signed": ("describe", {"shadow": "signed"}),
    "preset: paper": ("preset", {"style": "paper"}),
    "colors: palette": ("colors", {"method": "palette",
                                   "palette": ["#e63946", "#f1c453", "#2a9d8f", "#457b9d",
                                               "#8d6a9f", "#f4a261"]}),
}


def available_ablations(*, sam_models: dict | None = None, vlm: dict | None = None) -> dict:
    """:data:`ABLATIONS` plus the optional back ends the caller can run: ``sam_models``
    (``{"encoder": ..., "decoder": ...}`` ONNX paths) adds ``segmenter: sam``; ``vlm``
    (``plan_colors`` options, e.g. ``base_url`` and ``model``) adds ``colors: vlm``."""
    out = dict(ABLATIONS)
    if sam_models:
        out["segmenter: sam"] = ("segment", {"method": "sam", **sam_models})
    if vlm:
        out["colors: vlm"] = ("colors", {"method": "vlm", **vlm})
    return out


def run_ablations(sketch, *, style="base", seed: int = 0, variants=None, metrics: bool = True):
    """Colorize ``sketch`` once per variant; returns a list of dicts with ``name``,
    ``stage``, ``changes``, ``result`` (:class:`~texsketch.pipeline.Result`), ``seconds``
    and (with ``metrics``) the per-image metrics measured on the full run's regions."""
    from . import metrics as M
    from .errors import InputError
    from .pipeline import colorize
    from .styles import load_style

    variants = ABLATIONS if variants is None else variants
    st = load_style(style)
    t0 = time.perf_counter()
    full = colorize(sketch, style=st, seed=seed)
    t_full = time.perf_counter() - t0
    out = []
    for name, (stage, changes) in variants.items():
        t0 = time.perf_counter()
        if stage == "style":
            res = full if not changes else colorize(
                full.sketch, style=st.replace(**changes), seed=seed, regions=full.regions,
                plan=full.plan, fields=full.fields)
        elif stage == "describe":
            kw = {("describe_method" if k == "method" else k): v for k, v in changes.items()}
            res = colorize(full.sketch, style=st, seed=seed, regions=full.regions,
                           plan=full.plan, **kw)
        elif stage == "preset":
            res = colorize(full.sketch, style=changes["style"], seed=seed,
                           regions=full.regions, plan=full.plan)
        elif stage == "colors":
            res = colorize(full.sketch, style=st, seed=seed, regions=full.regions,
                           fields=full.fields, colors=dict(changes))
        elif stage == "segment":
            kw = dict(changes)
            res = colorize(full.sketch, style=st, seed=seed, segmenter=kw.pop("method"), **kw)
        else:
            raise InputError(f"variants[{name!r}]: unknown stage {stage!r}")
        secs = t_full if res is full else time.perf_counter() - t0
        row = {"name": name, "stage": stage, "changes": changes, "result": res,
               "seconds": secs}
        if metrics:
            row.update(M.evaluate(full.sketch, res.image, full.regions))
        out.append(row)
    return out


def ablation_table(rows, *, metrics=None) -> list[dict]:
    """The rows of :func:`run_ablations` without the images: name, stage, seconds and the
    metrics (default: :data:`texsketch.metrics.METRICS`), ready for a table or a CSV."""
    from .metrics import METRICS

    keys = list(METRICS if metrics is None else metrics)
    return [{"variant": r["name"], "stage": r["stage"], "seconds": round(r["seconds"], 3),
             **{k: r.get(k) for k in keys}} for r in rows]


def compare_nearest(regions, *, repeats: int = 3, seed: int = 0, **options) -> dict:
    """Jump flooding against the exact EDT for ``describe`` (§3.3): the fastest of
    ``repeats`` runs of each, and how far JFA's distances are from the exact ones.

    Returns ``edt`` and ``jfa`` (:class:`~texsketch.geometry.Fields`), ``seconds``
    (``{"edt": s, "jfa": s}``), ``error`` (``(H, W)`` float32, JFA distance − exact
    distance in px, 0 outside regions), ``exact_fraction`` (region pixels whose JFA
    distance is the exact one), ``max_error`` and ``mean_error`` (px), and
    ``shadow_max_diff`` (largest M_shadow difference).
    """
    import numpy as np

    from .geometry import describe

    out, secs = {}, {}
    for method in ("edt", "jfa"):
        best = float("inf")
        for _ in range(max(1, int(repeats))):
            t0 = time.perf_counter()
            out[method] = describe(regions, seed=seed, method=method, **options)
            best = min(best, time.perf_counter() - t0)
        secs[method] = best
    inside = np.asarray(regions.labels) > 0
    err = np.where(inside, out["jfa"].distance - out["edt"].distance, 0).astype(np.float32)
    e = np.abs(err[inside]) if inside.any() else np.zeros(1, np.float32)
    return {"edt": out["edt"], "jfa": out["jfa"], "seconds": secs, "error": err,
            "exact_fraction": float(np.mean(e < 1e-4)), "max_error": float(e.max()),
            "mean_error": float(e.mean()),
            "shadow_max_diff": float(np.abs(out["jfa"].shadow - out["edt"].shadow).max())}
