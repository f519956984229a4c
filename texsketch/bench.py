"""``texsketch bench``: per-stage timings of the default path on the bundled samples."""

from __future__ import annotations

import statistics
import time

import numpy as np

__all__ = ["bench_colorize", "format_table", "scaled_sample"]

STAGES = ("segment", "colors", "describe", "stylize", "composite", "total")


def scaled_sample(name: str, size: int) -> np.ndarray:
    """A bundled sample at ``size``² (bilinear resize; lines scale with the drawing)."""
    import cv2

    from . import samples

    s = samples.load(name)
    if size == s.shape[0]:
        return s
    return cv2.resize(s, (size, size), interpolation=cv2.INTER_LINEAR)


def bench_colorize(*, sizes=(512, 1024), repeats: int = 5, names=None, style: str = "base",
                   seed: int = 0) -> dict:
    """Median wall-clock seconds per stage of :func:`texsketch.colorize`, per size.

    Every sample is run ``repeats`` times after one warm-up run; the median over all
    runs of all samples is reported per stage, with the CPU time of the whole loop
    (robust to other load on the machine).
    """
    from . import samples
    from .pipeline import colorize

    names = list(names or samples.names())
    out = {}
    for size in sizes:
        sketches = [scaled_sample(n, size) for n in names]
        colorize(sketches[0], style=style, seed=seed)  # warm-up (imports, caches)
        per = {k: [] for k in STAGES}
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


def format_table(res: dict) -> str:
    """The per-stage timings of :func:`bench_colorize` as a text table, one column per size."""
    sizes = list(res)
    lines = ["stage        " + "".join(f"{s}²".rjust(12) for s in sizes)]
    for k in (*STAGES, "cpu_per_run"):
        lines.append(f"{k:12s} " + "".join(f"{res[s][k] * 1000:9.1f} ms" for s in sizes))
    if len(sizes) >= 2:
        a, b = sizes[0], sizes[-1]
        lines.append(f"ratio {b}²/{a}² (total median): {res[b]['total'] / res[a]['total']:.2f}")
    return "\n".join(lines)
