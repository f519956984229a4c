"""Many images: bootstrap intervals, per-group summaries, the summary table and CSV files."""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from scipy.stats import bootstrap

from ..io import write_text
from ._evaluate import METRICS

__all__ = ["bootstrap_ci", "summarize", "summary_table", "write_csv"]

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
                  metrics: Sequence[str] | None = None) -> str:
    """A plain-text table of :func:`summarize` output: one row per group.

    Each cell is the mean of a metric (``[lo, hi]`` omitted; they are in the CSV), ``-``
    where it is missing or not finite.

    Parameters
    ----------
    summary : sequence of mapping
        The rows of :func:`summarize` (grouped by ``method`` and/or ``style``).
    metrics : sequence of str, optional
        The columns, in order; default every metric of ``summary``.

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
    """
    keys = [k for k in ("method", "style") if summary and k in summary[0]]
    groups: dict[tuple[Any, ...], dict[str, float]] = {}
    for r in summary:
        groups.setdefault(tuple(r.get(k) for k in keys), {})[r["metric"]] = r["mean"]
    cols = list(metrics) if metrics else list(dict.fromkeys(r["metric"] for r in summary))
    head = [*keys, *cols]
    body = [[*map(str, g), *(f"{v[c]:.3f}" if c in v and np.isfinite(v[c]) else "-"
                             for c in cols)] for g, v in groups.items()]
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
