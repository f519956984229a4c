"""``texsketch bench``: per-stage timings of the default path on the bundled samples."""

from __future__ import annotations

import statistics
import time
from collections.abc import Iterable, Mapping, Sequence

import cv2
import numpy as np
from numpy.typing import NDArray

from . import samples
from ._checks import check_number
from .errors import InputError
from .memory import check_memory
from .pipeline import STAGES, colorize
from .styles import Style

__all__ = ["bench_colorize", "format_table", "scaled_sample"]


def scaled_sample(name: str, size: int) -> NDArray[np.float32]:
    """A bundled sample at ``size``² (bilinear resize; lines scale with the drawing).

    Parameters
    ----------
    name : str
        A bundled sample (:func:`texsketch.samples.names`).
    size : int
        The side in px.

    Returns
    -------
    (size, size) ndarray of float32
        The sketch, 1 = paper.

    Examples
    --------
    >>> s = scaled_sample("house", 64)
    >>> s.shape, s.dtype, float(s.max()), float(s.min()) < 0.5
    ((64, 64), dtype('float32'), 1.0, True)
    """
    s = samples.load(name)
    if size == s.shape[0]:
        return s
    return np.asarray(cv2.resize(s, (size, size), interpolation=cv2.INTER_LINEAR), np.float32)


def bench_colorize(*, sizes: Iterable[int] = (512, 1024), repeats: int = 5,
                   names: Sequence[str] | None = None, style: str | Style = "base",
                   seed: int = 0) -> dict[int, dict[str, float]]:
    """Median wall-clock seconds per stage of :func:`texsketch.colorize`, per size.

    Every sample is run ``repeats`` times after one warm-up run; the median over all
    runs of all samples is reported per stage, with the CPU time of the whole loop
    (robust to other load on the machine).

    Parameters
    ----------
    sizes : iterable of int, optional
        The square sizes in px (:func:`scaled_sample`).
    repeats : int, optional
        Runs per sample and size.
    names : sequence of str, optional
        The bundled samples; default all of them.
    style : str or Style, optional
        The style.
    seed : int, optional
        The seed.

    Returns
    -------
    dict of int to dict
        Per size: the median seconds of every stage of :data:`STAGES`, ``cpu_per_run``
        and ``wall_per_run`` (seconds of the whole loop per run) and ``runs``.

    Examples
    --------
    >>> res = bench_colorize(sizes=(128,), repeats=1, names=["house"])
    >>> list(res), res[128]["runs"], sorted(res[128]) == sorted(
    ...     [*STAGES, "cpu_per_run", "wall_per_run", "runs"])
    ([128], 1, True)
    """
    sizes = [int(check_number(v, "sizes", lo=16, hi=8192, integer=True)) for v in sizes]
    if not sizes:
        raise InputError("sizes: expected at least one size")
    repeats = int(check_number(repeats, "repeats", lo=1, hi=1000, integer=True))
    for size in sizes:  # every size before any work, against the most demanding stage
        check_memory("stylize", (size, size), name=f"sizes: {size}")
    names = list(names or samples.names())
    out: dict[int, dict[str, float]] = {}
    for size in sizes:
        sketches = [scaled_sample(n, size) for n in names]
        colorize(sketches[0], style=style, seed=seed)  # warm-up (imports, caches)
        per: dict[str, list[float]] = {k: [] for k in STAGES}
        cpu0, wall0 = time.process_time(), time.perf_counter()
        for s in sketches:
            for _ in range(repeats):
                r = colorize(s, style=style, seed=seed)
                for k in STAGES:
                    per[k].append(r.timings[k])
        runs = len(sketches) * repeats
        out[size] = {
            **{k: statistics.median(v) for k, v in per.items()},
            "cpu_per_run": (time.process_time() - cpu0) / runs,
            "wall_per_run": (time.perf_counter() - wall0) / runs,
            "runs": runs,
        }
    return out


def format_table(res: Mapping[int, Mapping[str, float]]) -> str:
    """The per-stage timings of :func:`bench_colorize` as a text table, one column per size.

    Parameters
    ----------
    res : mapping of int to mapping
        The output of :func:`bench_colorize`.

    Returns
    -------
    str
        One line per stage and ``cpu_per_run`` in ms, and with two or more sizes the
        ratio of the total medians of the largest and the smallest.

    Examples
    --------
    >>> t = {k: 0.01 for k in (*STAGES, "cpu_per_run")}
    >>> print(format_table({256: t, 512: {**t, "total": 0.04}}))
    stage                256²        512²
    segment           10.0 ms     10.0 ms
    colors            10.0 ms     10.0 ms
    describe          10.0 ms     10.0 ms
    stylize           10.0 ms     10.0 ms
    composite         10.0 ms     10.0 ms
    total             10.0 ms     40.0 ms
    cpu_per_run       10.0 ms     10.0 ms
    ratio 512²/256² (total median): 4.00
    """
    sizes = list(res)
    lines = ["stage        " + "".join(f"{s}²".rjust(12) for s in sizes)]
    for k in (*STAGES, "cpu_per_run"):
        lines.append(f"{k:12s} " + "".join(f"{res[s][k] * 1000:9.1f} ms" for s in sizes))
    if len(sizes) >= 2:
        a, b = sizes[0], sizes[-1]
        lines.append(f"ratio {b}²/{a}² (total median): {res[b]['total'] / res[a]['total']:.2f}")
    return "\n".join(lines)
