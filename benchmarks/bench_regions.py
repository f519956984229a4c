"""Stage times against the number of regions (target: O(n log n) or better in n).

Two families of synthetic line art with a chosen number of irregular regions:

- ``voronoi``: the cells of n random seeds, outlined with 2-px lines, at about 400 px
  per cell (irregular polygons of similar size: the hard case for the search of similar
  regions that share a colour);
- ``noise``: thresholded random noise at the size that gives about n regions (ragged
  blobs, like a colouring-book page full of detail).

For n = 100, 500, 2,000 and 5,000 this prints the regions segmented and the seconds of
every stage of :func:`texsketch.colorize` (segment, colors, describe, stylize,
composite; the median of ``--repeats`` runs, in CPU seconds of the process: the
pipeline's own stage timings, its clock set to ``time.process_time``, since wall time
on a loaded machine says little), and per stage the exponent k of time ∝ n^k between each
count and the next and between the smallest and the largest (1 is linear; a rising
k between the larger counts shows a quadratic term the overall k hides).
``--colors`` picks the planner (``semantic``, the default, or ``heuristic``) and
``--category`` gives the semantic planner a category to match parts of (``cat``,
``flower``: role matching runs; without one the harmony planner colours what the
generic priors do not).

Run: ``PYTHONPATH=. python benchmarks/bench_regions.py [--counts 100 500 2000 5000]
[--category flower]``
"""

from __future__ import annotations

import argparse
import math
import statistics
import time
from types import SimpleNamespace

import numpy as np

STAGES = ("segment", "colors", "describe", "stylize", "composite")


def voronoi_sketch(n: int, seed: int = 0) -> np.ndarray:
    """Line art of the Voronoi cells of ``n`` random seeds, ~400 px per cell."""
    from scipy.spatial import cKDTree

    side = int(math.sqrt(n * 400))
    rng = np.random.default_rng(seed)
    pts = rng.uniform(0, side, (n, 2))
    yy, xx = np.mgrid[0:side, 0:side]
    _, lab = cKDTree(pts).query(np.stack([yy.ravel(), xx.ravel()], 1))
    lab = lab.reshape(side, side)
    line = np.zeros((side, side), bool)
    line[:, 1:] |= lab[:, 1:] != lab[:, :-1]
    line[1:, :] |= lab[1:, :] != lab[:-1, :]
    line[:, :-1] |= line[:, 1:].copy()  # 2 px wide
    out = np.ones((side, side), np.float32)
    out[line] = 0.0
    return out


def noise_sketch(n: int, seed: int = 0) -> np.ndarray:
    """Thresholded uniform noise; ~820 regions per 500² (measured), scaled to ``n``."""
    side = max(64, int(500 * math.sqrt(n / 820)))
    rng = np.random.default_rng(seed)
    return (rng.random((side, side)) > 0.5).astype(np.float32)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--counts", type=int, nargs="+", default=[100, 500, 2000, 5000])
    ap.add_argument("--kinds", nargs="+", default=["voronoi", "noise"])
    ap.add_argument("--repeats", type=int, default=1)
    ap.add_argument("--style", default="base")
    ap.add_argument("--colors", default="semantic", choices=["semantic", "heuristic"])
    ap.add_argument("--category", default=None)
    args = ap.parse_args()
    colors = {"method": args.colors, "category": args.category}
    import texsketch.pipeline as pipeline
    from texsketch import colorize

    # the pipeline times its stages with time.perf_counter: count CPU time instead
    pipeline.time = SimpleNamespace(perf_counter=time.process_time)  # type: ignore[assignment]

    make = {"voronoi": voronoi_sketch, "noise": noise_sketch}
    for kind in args.kinds:
        print(f"{kind}: " + "".join(f"{s:>11s}" for s in ("regions", "side", *STAGES)))
        rows = []
        for n in args.counts:
            sketch = make[kind](n)
            runs = [colorize(sketch, style=args.style, seed=0, colors=colors)
                    for _ in range(args.repeats)]
            t = {k: statistics.median(r.timings[k] for r in runs) for k in STAGES}
            m = len(runs[0].regions)
            rows.append((m, t))
            print(f"  n={n:<5d}" + f"{m:11d}{sketch.shape[0]:11d}"
                  + "".join(f"{t[k]:10.2f}s" for k in STAGES), flush=True)
        spans = list(zip(rows, rows[1:], strict=False))
        if len(rows) > 2:
            spans.append((rows[0], rows[-1]))
        for (m0, t0), (m1, t1) in spans:
            if m1 <= m0:
                continue
            ks = {k: math.log(max(t1[k], 1e-4) / max(t0[k], 1e-4)) / math.log(m1 / m0)
                  for k in STAGES}
            print(f"  k of time ~ regions^k, {m0} -> {m1}: "
                  + ", ".join(f"{k} {v:.2f}" for k, v in ks.items()), flush=True)


if __name__ == "__main__":
    main()
