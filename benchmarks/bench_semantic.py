"""Semantic plausibility per colour planner on the bundled samples (#21).

For every bundled sample (its name is its category) and ``--seeds`` seeds, the plan of
each offline planner is scored with ``texsketch.metrics.semantic_plausibility`` against
the acceptable colour families the knowledge base gives each region's matched part
(area-weighted share of acceptable colour). Also printed: the hue bins (of 12) the
planner's colours cover over the whole batch (variety), the largest contrast-bound
violation count and the planning time (CPU, median per plan).

The labels come from the same knowledge base the semantic planner uses, so this checks
that the planner realises its knowledge through the geometry, and how far the harmony
planner is from it; the hand labels of the tests (a purple cat, an orange cat) check the
measure itself.

Run: ``.venv/bin/python benchmarks/bench_semantic.py [--seeds 5]``
"""

import argparse
import statistics
import time

import numpy as np

from texsketch import load_sketch, samples
from texsketch.color import plan_colors
from texsketch.metrics import semantic_plausibility
from texsketch.segmentation import segment


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=5)
    args = ap.parse_args()
    regions = {n: segment(load_sketch(samples.load(n))) for n in samples.names()}
    print(f"{'planner':10s} {'plausibility':>12s} {'min':>6s} {'hue bins':>9s} "
          f"{'violations':>10s} {'ms/plan':>8s}")
    for method in ("semantic", "heuristic"):
        scores, hues, secs, viol = [], set(), [], 0
        for name, reg in regions.items():
            for seed in range(args.seeds):
                t0 = time.process_time()
                kw = {"category": name} if method == "semantic" else {}
                plan = plan_colors(None, reg, method=method, seed=seed, **kw)
                secs.append(time.process_time() - t0)
                scores.append(semantic_plausibility(plan, reg, category=name))
                hues |= {int(c.h // 30) for c in plan if c.s > 0.15}
                viol += len(plan.params.get("contrast_violations", []))
        print(f"{method:10s} {np.mean(scores):12.3f} {min(scores):6.3f} {len(hues):6d}/12 "
              f"{viol:10d} {1000 * statistics.median(secs):8.1f}")


if __name__ == "__main__":
    main()
