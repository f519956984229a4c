"""texsketch.metrics: milliseconds per metric at 256² and 512² (what ``texsketch evaluate`` costs).

For each bundled sample (scaled to the size, colorized once in the base style and segmented
once, as ``texsketch evaluate`` segments each input once) every metric is timed on the
output; ``evaluate`` is the whole per-image set (the CIELAB conversion is shared there,
cached between metrics, so it costs less than the sum of the rows). The per-metric rows
clear that cache first, so each one pays for its own conversion. ``style_diversity``
compares the base, cel and watercolor outputs (three Gram matrices).

Times are medians over samples of the median over ``--repeats`` runs, CPU time
(``time.process_time``, robust to other load on a shared machine) and wall-clock.

Run: ``.venv/bin/python benchmarks/bench_metrics.py [--repeats N] [--sizes 256 512]``
"""

import argparse
import statistics
import time

from texsketch import colorize, metrics, samples
from texsketch.bench import scaled_sample
from texsketch.metrics import _common
from texsketch.segmentation import segment


def timed(fn, repeats):
    """(median CPU seconds, median wall seconds) over ``repeats`` calls after a warm-up."""
    fn()
    cpu, wall = [], []
    for _ in range(repeats):
        _common._LAB_CACHE.clear()
        c, w = time.process_time(), time.perf_counter()
        fn()
        cpu.append(time.process_time() - c)
        wall.append(time.perf_counter() - w)
    return statistics.median(cpu), statistics.median(wall)


def cases(sk, img, regions, variants):
    return {
        "line_fidelity": lambda: metrics.line_fidelity(sk, img),
        "bleeding": lambda: metrics.bleeding(sk, img, regions),
        "blotches": lambda: metrics.blotches(sk, img, regions),
        "color_noise": lambda: metrics.color_noise(sk, img, regions),
        "white_holes": lambda: metrics.white_holes(sk, img, regions),
        "coverage": lambda: metrics.coverage(sk, img, regions),
        "colorfulness": lambda: metrics.colorfulness(img),
        "adjacent_contrast": lambda: metrics.adjacent_contrast(sk, img, regions),
        "texture_energy": lambda: metrics.texture_energy(sk, img, regions),
        "texture_statistics": lambda: metrics.texture_statistics(img, sketch=sk,
                                                                 regions=regions),
        "style_diversity (3)": lambda: metrics.style_diversity(variants, sketch=sk,
                                                               regions=regions),
        "evaluate": lambda: metrics.evaluate(sk, img, regions),
        "segment (input, once)": lambda: segment(sk),
    }


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--sizes", type=int, nargs="+", default=[256, 512])
    ap.add_argument("--samples", nargs="+", default=None, help="default: every bundled sample")
    args = ap.parse_args()
    names = args.samples or samples.names()
    table = {}
    for size in args.sizes:
        per = {}
        for name in names:
            sk = scaled_sample(name, size)
            res = {st: colorize(sk, style=st, seed=0) for st in ("base", "cel", "watercolor")}
            img, regions = res["base"].image, res["base"].regions
            variants = [r.image for r in res.values()]
            for k, fn in cases(sk, img, regions, variants).items():
                per.setdefault(k, []).append(timed(fn, args.repeats))
        table[size] = {k: (statistics.median(c for c, _ in v), statistics.median(w for _, w in v))
                       for k, v in per.items()}
    print(f"{len(names)} sample(s), {args.repeats} repeat(s); ms, median over samples "
          "(cpu / wall)")
    print(f"{'metric':24s}" + "".join(f"{f'{s}²':>22s}" for s in args.sizes))
    for k in table[args.sizes[0]]:
        print(f"{k:24s}" + "".join(f"{table[s][k][0] * 1e3:10.1f} /{table[s][k][1] * 1e3:8.1f} ms"
                                   for s in args.sizes))


if __name__ == "__main__":
    main()
