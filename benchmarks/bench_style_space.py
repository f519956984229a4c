"""Coverage of the style sampler (issue #22): pairwise texture distances of sampled styles.

    python benchmarks/bench_style_space.py [--n 200] [--size 160] [--families pencil,cel]

Renders ``n`` styles of :func:`texsketch.figures.sampled_styles` on one sketch and prints
the distribution of their pairwise texture-statistics distances and the share of
near-duplicate pairs (distance below the threshold) — the figures in docs/style_sampler.md.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from texsketch.figures import style_coverage


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=200)
    ap.add_argument("--size", type=int, default=160)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--threshold", type=float, default=0.05)
    ap.add_argument("--families", default="", help="comma-separated; default any")
    args = ap.parse_args()
    fams = [f for f in args.families.split(",") if f] or None
    t0 = time.perf_counter()
    c = style_coverage(args.n, seed=args.seed, size=args.size, families=fams,
                       threshold=args.threshold)
    dt = time.perf_counter() - t0
    d = c["distances"]
    print(f"{c['n']} sampled styles ({'any family' if fams is None else ','.join(fams)}), "
          f"{c['pairs']} pairs, {args.size}² teapot, {dt:.0f} s")
    print("distance percentiles 1/5/25/50/75: "
          + " ".join(f"{np.percentile(d, q):.3f}" for q in (1, 5, 25, 50, 75)))
    print(f"near-duplicates (distance < {c['threshold']}): {100 * c['near_duplicates']:.2f} %"
          f" of pairs; closest pair {c['min']:.4f}")


if __name__ == "__main__":
    main()
