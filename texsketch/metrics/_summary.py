"""Many images: bootstrap intervals, per-group summaries, the summary table and CSV files."""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from scipy.stats import bootstrap, wilcoxon

from ..errors import InputError
from ..io import write_text
from ._evaluate import METRICS

__all__ = ["bootstrap_ci", "summarize", "summary_table", "write_csv", "holm",
           "compare_pairs", "PAIR_COLUMNS"]

#: The columns of :func:`compare_pairs` rows (``pairs.csv``), in order.
PAIR_COLUMNS = ("a", "b", "metric", "n", "mean_a", "mean_b", "diff", "lo", "hi",
                "statistic", "p", "p_holm")

def bootstrap_ci(values: Iterable[float | None], *, level: float = 0.95,
                 n_boot: int = 2000, seed: int = 0) -> tuple[float, float, float]:
    """Mean and percentile-bootstrap interval of the finite ``values``.

    ``None``, NaN and infinite values are dropped; the interval is
    ``scipy.stats.bootstrap``'s percentile interval [1]_ with a seeded generator, so a
    re-run gives the same bounds.

    Parameters
    ----------
    values : iterable of float or None
        The sample.
    level : float, optional
        The confidence level of the interval.
    n_boot : int, optional
        The number of bootstrap resamples.
    seed : int, optional
        Seed of the resampling generator.

    Returns
    -------
    tuple of float
        ``(mean, lo, hi)``; all NaN without finite values, ``lo`` and ``hi`` NaN with
        one value, all equal when every value is the same.

    References
    ----------
    .. [1] B. Efron and R. J. Tibshirani, "An Introduction to the Bootstrap", Chapman &
       Hall, 1993, ch. 13 (percentile intervals).

    Examples
    --------
    >>> bootstrap_ci([2.0, 2.0, None, float("nan")])
    (2.0, 2.0, 2.0)
    >>> mean, lo, hi = bootstrap_ci([1.0, 2.0, 3.0, 4.0])
    >>> mean, 1.0 <= lo < mean < hi <= 4.0
    (2.5, True)
    """
    v = np.asarray([x for x in values if x is not None and np.isfinite(x)], np.float64)
    if v.size == 0:
        return math.nan, math.nan, math.nan
    mean = float(v.mean())
    if v.size < 2 or np.all(v == v[0]):
        return (mean, mean, mean) if v.size >= 2 else (mean, math.nan, math.nan)
    res = bootstrap((v,), np.mean, confidence_level=level, n_resamples=n_boot,
                    method="percentile", random_state=np.random.default_rng(seed))
    return mean, float(res.confidence_interval.low), float(res.confidence_interval.high)


def summarize(rows: Iterable[Mapping[str, Any]], *, by: Sequence[str] = ("method",),
              metrics: Sequence[str] | None = None, level: float = 0.95,
              n_boot: int = 2000, seed: int = 0) -> list[dict[str, Any]]:
    """Mean and bootstrap CI over images of each metric, per group of ``by`` keys.

    Parameters
    ----------
    rows : iterable of mapping
        One mapping per image, e.g. :func:`evaluate` plus ``method``/``style`` keys.
        Missing, ``None`` and non-finite values of a metric are left out.
    by : sequence of str, optional
        The keys that form a group.
    metrics : sequence of str, optional
        The metrics to summarize; default :data:`METRICS`.
    level, n_boot, seed : optional
        The interval of :func:`bootstrap_ci`: confidence level (float), resamples (int)
        and seed (int).

    Returns
    -------
    list of dict
        One dict per group and metric, groups in order of appearance: the group keys,
        ``metric``, ``n`` (finite values), ``mean``, ``lo``, ``hi``.

    Examples
    --------
    >>> rows = [{"method": "a", "coverage": 0.5}, {"method": "a", "coverage": 0.7},
    ...         {"method": "b", "coverage": 0.9}]
    >>> for r in summarize(rows, metrics=["coverage"]):
    ...     print(r["method"], r["n"], round(r["mean"], 3))
    a 2 0.6
    b 1 0.9
    """
    names = list(METRICS if metrics is None else metrics)
    groups: dict[tuple[Any, ...], list[Mapping[str, Any]]] = {}
    for r in rows:
        groups.setdefault(tuple(r.get(k) for k in by), []).append(r)
    out = []
    for key, rs in groups.items():
        for m in names:
            vals = [float(v) for v in (r.get(m) for r in rs)
                    if v is not None and np.isfinite(float(v))]
            mean, lo, hi = bootstrap_ci(vals, level=level, n_boot=n_boot, seed=seed)
            out.append({**dict(zip(by, key, strict=True)), "metric": m, "n": len(vals),
                        "mean": mean, "lo": lo, "hi": hi})
    return out


def summary_table(summary: Sequence[Mapping[str, Any]], *,
                  metrics: Sequence[str] | None = None, intervals: bool = False) -> str:
    """A plain-text table of :func:`summarize` output: one row per group.

    Each cell is the mean of a metric, with ``intervals`` followed by its interval
    ``[lo, hi]``; ``-`` where it is missing or not finite.

    Parameters
    ----------
    summary : sequence of mapping
        The rows of :func:`summarize` (grouped by any keys, e.g. ``method`` and
        ``style``).
    metrics : sequence of str, optional
        The columns, in order; default every metric of ``summary``.
    intervals : bool, optional
        Show each mean's bootstrap interval after it.

    Returns
    -------
    str
        The table, columns aligned, no trailing newline.

    Examples
    --------
    >>> rows = [{"method": "a", "coverage": 0.5, "holes": 0.0},
    ...         {"method": "b", "coverage": 0.75, "holes": float("nan")}]
    >>> print(summary_table(summarize(rows, metrics=["coverage", "holes"])))
    method  coverage  holes
    a       0.500     0.000
    b       0.750     -
    >>> rows = [{"variant": "full", "coverage": v} for v in (0.5, 0.6, 0.7)]
    >>> print(summary_table(summarize(rows, by=("variant",), metrics=["coverage"]),
    ...                     intervals=True))
    variant  coverage
    full     0.600 [0.500, 0.700]
    """
    stats = {"metric", "n", "mean", "lo", "hi"}
    keys = [k for k in summary[0] if k not in stats] if summary else []
    groups: dict[tuple[Any, ...], dict[str, Mapping[str, Any]]] = {}
    for r in summary:
        groups.setdefault(tuple(r.get(k) for k in keys), {})[r["metric"]] = r
    cols = list(metrics) if metrics else list(dict.fromkeys(r["metric"] for r in summary))
    head = [*keys, *cols]

    def cell(r: Mapping[str, Any] | None) -> str:
        if r is None or not np.isfinite(r["mean"]):
            return "-"
        if not intervals:
            return f"{r['mean']:.3f}"
        lo, hi = (f"{r[k]:.3f}" if np.isfinite(r[k]) else "-" for k in ("lo", "hi"))
        return f"{r['mean']:.3f} [{lo}, {hi}]"

    body = [[*map(str, g), *(cell(v.get(c)) for c in cols)] for g, v in groups.items()]
    width = [max(len(str(x)) for x in col) for col in zip(head, *body, strict=True)]
    lines = ["  ".join(str(x).ljust(w) for x, w in zip(row, width, strict=True)).rstrip()
             for row in [head, *body]]
    return "\n".join(lines)


def write_csv(path: str | Path, rows: Iterable[Mapping[str, Any]],
              columns: Sequence[str]) -> Path:
    """Write metric rows as a CSV file (atomically, UTF-8); floats with 6 significant digits.

    Parameters
    ----------
    path : str or path-like
        The CSV file; parent folders are created.
    rows : iterable of mapping
        One mapping per row, e.g. :func:`evaluate` results or :func:`summarize` rows;
        keys outside ``columns`` are ignored.
    columns : sequence of str
        The header, in order.

    Returns
    -------
    Path
        The written path.

    Examples
    --------
    >>> import tempfile
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     p = write_csv(f"{tmp}/m.csv", [{"method": "a", "coverage": 2 / 3, "x": 1}],
    ...                   ["method", "coverage"])
    ...     print(p.read_text(), end="")
    method,coverage
    a,0.666667
    """
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=list(columns), extrasaction="ignore", lineterminator="\n")
    w.writeheader()
    for r in rows:
        w.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in r.items()})
    return write_text(path, buf.getvalue())


def holm(p_values: Sequence[float]) -> list[float]:
    """Holm's step-down adjusted p-values (family-wise error control); NaN stays NaN.

    With the m finite p-values sorted, p_(i) becomes max_{j ≤ i} min(1, (m − j + 1)·p_(j))
    [1]_ — the same values as ``statsmodels``' ``multipletests(method="holm")``.

    Parameters
    ----------
    p_values : sequence of float
        The raw p-values of one family of tests.

    Returns
    -------
    list of float
        The adjusted p-values, in the input's order.

    References
    ----------
    .. [1] S. Holm, "A simple sequentially rejective multiple test procedure",
       Scandinavian Journal of Statistics 6(2), 65–70, 1979.

    Examples
    --------
    >>> holm([0.01, 0.04, 0.03, float("nan")])
    [0.03, 0.06, 0.06, nan]
    """
    p = np.asarray(p_values, np.float64)
    out = np.full(p.shape, math.nan)
    ok = np.flatnonzero(np.isfinite(p))
    order = ok[np.argsort(p[ok], kind="stable")]
    m = order.size
    running = 0.0
    for i, k in enumerate(order):
        running = max(running, min(1.0, (m - i) * float(p[k])))
        out[k] = running
    return [float(round(v, 12)) if np.isfinite(v) else math.nan for v in out]


def _system(row: Mapping[str, Any], by: Sequence[str]) -> str:
    return "/".join(str(row.get(k)) for k in by if row.get(k) not in (None, "-"))


def compare_pairs(rows: Iterable[Mapping[str, Any]], *, by: Sequence[str] = ("method",),
                  on: str = "image", metrics: Sequence[str] | None = None,
                  reference: str | None = None, level: float = 0.95, n_boot: int = 2000,
                  seed: int = 0) -> list[dict[str, Any]]:
    """Paired comparison of every two methods on every metric, over the same images.

    For each pair A, B and metric, the images both have a finite value for give the
    differences d = A − B: their mean with a percentile-bootstrap interval
    (:func:`bootstrap_ci` of d, i.e. resampling images with their pair) and a Wilcoxon
    signed-rank test [1]_ of d (two-sided; ``scipy.stats.wilcoxon``, zero differences
    dropped), its p-values Holm-corrected [2]_ across the metrics of the pair.

    Parameters
    ----------
    rows : iterable of mapping
        One row per method × image, e.g. ``texsketch evaluate``'s ``per_image.csv``.
    by : sequence of str, optional
        The keys naming a method (joined with ``/``; ``-`` and missing are left out),
        e.g. ``("method", "style")``.
    on : str, optional
        The key that pairs rows (the image).
    metrics : sequence of str, optional
        The metrics; default :data:`METRICS`.
    reference : str, optional
        Compare every method with this one only (A = ``reference``), e.g. ``"full"``
        for ablations; default every pair, in order of appearance.
    level, n_boot, seed : optional
        The interval of :func:`bootstrap_ci`.

    Returns
    -------
    list of dict
        One row per pair × metric with the keys of :data:`PAIR_COLUMNS`: ``n`` images,
        ``mean_a``, ``mean_b``, ``diff`` (mean of A − B), ``lo``/``hi``, the Wilcoxon
        ``statistic`` and ``p`` (NaN with fewer than 2 non-zero differences; 1 when all
        are 0), ``p_holm``.

    Raises
    ------
    InputError
        A ``reference`` that is not one of the methods.

    References
    ----------
    .. [1] F. Wilcoxon, "Individual comparisons by ranking methods", Biometrics
       Bulletin 1(6), 80–83, 1945.
    .. [2] S. Holm, "A simple sequentially rejective multiple test procedure",
       Scandinavian Journal of Statistics 6(2), 65–70, 1979.

    Examples
    --------
    >>> rows = [{"method": m, "image": i, "coverage": v + (0.1 if m == "a" else 0.0)}
    ...         for m in ("a", "b") for i, v in enumerate([0.5, 0.6, 0.7, 0.8, 0.9, 0.4])]
    >>> r = compare_pairs(rows, metrics=["coverage"])[0]
    >>> r["a"], r["b"], r["n"], round(r["diff"], 3), round(r["lo"], 3), round(r["p"], 4)
    ('a', 'b', 6, 0.1, 0.1, 0.0312)
    """
    names = list(METRICS if metrics is None else metrics)
    table: dict[str, dict[Any, Mapping[str, Any]]] = {}
    for r in rows:
        table.setdefault(_system(r, by), {})[r.get(on)] = r
    systems = list(table)
    if reference is not None and reference not in table:
        raise InputError(f"reference: {reference!r} is not one of the methods "
                         f"({', '.join(systems)})")
    pairs = ([(reference, b) for b in systems if b != reference] if reference is not None
             else [(a, b) for i, a in enumerate(systems) for b in systems[i + 1:]])
    out: list[dict[str, Any]] = []
    for a, b in pairs:
        group: list[dict[str, Any]] = []
        for m in names:
            va, vb = [], []
            for key in table[a].keys() & table[b].keys():
                x, y = table[a][key].get(m), table[b][key].get(m)
                if x is None or y is None:
                    continue
                x, y = float(x), float(y)
                if np.isfinite(x) and np.isfinite(y):
                    va.append(x)
                    vb.append(y)
            d = np.asarray(va) - np.asarray(vb)
            mean, lo, hi = bootstrap_ci(d.tolist(), level=level, n_boot=n_boot, seed=seed)
            stat, p = math.nan, math.nan
            if d.size and np.all(d == 0):
                stat, p = 0.0, 1.0
            elif np.count_nonzero(d) >= 2:
                res = wilcoxon(d, zero_method="wilcox", alternative="two-sided")
                stat, p = float(res.statistic), float(res.pvalue)
            group.append({"a": a, "b": b, "metric": m, "n": int(d.size),
                          "mean_a": float(np.mean(va)) if va else math.nan,
                          "mean_b": float(np.mean(vb)) if vb else math.nan,
                          "diff": mean, "lo": lo, "hi": hi, "statistic": stat, "p": p})
        for row, ph in zip(group, holm([g["p"] for g in group]), strict=True):
            row["p_holm"] = ph
        out.extend(group)
    return out
