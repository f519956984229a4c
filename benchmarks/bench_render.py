"""§3.4 renderers: the OSL shader in Blender (warm worker) next to the NumPy mirror.

For each bundled sample and preset, on the same baked inputs, this prints the
per-image stylization time of

- ``numpy``: :func:`texsketch.stylization.stylize` (baking + per-pixel shader),
- ``blender``: :func:`texsketch.render.render_layers` with a warm worker (baking, the
  ``.npy`` → EXR exchange and the Cycles render; the shader is compiled once),

at 256² and 512², the largest per-pixel difference between the two (in 1/255), and the
worker's start-up time (process start, ``import bpy``, scene set-up). Wall-clock
seconds, median over ``--repeats`` runs after one warm-up; Blender uses every core
(``--threads``), NumPy one.

Run: ``PYTHONPATH=. python benchmarks/bench_render.py [--sizes 256 512] [--repeats 3]``
(needs ``make blender`` or ``TEXSKETCH_BLENDER``).
"""

import argparse
import statistics
import time

from texsketch import colorize
from texsketch.bench import scaled_sample
from texsketch.render import BlenderWorker, compare_images, render_layers
from texsketch.styles import preset_names
from texsketch.stylization import stylize


def median_time(fn, repeats):
    out = fn()  # warm-up (for Blender: the first render of a preset JIT-compiles its shader)
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t)
    return statistics.median(times), out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[256, 512])
    ap.add_argument("--samples", nargs="+", default=["house", "cat_face", "flower"])
    ap.add_argument("--styles", nargs="+", default=None, help="default: every preset")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--threads", type=int, default=0, help="Cycles threads (0 = all cores)")
    args = ap.parse_args(argv)
    styles = args.styles or preset_names()
    t0 = time.perf_counter()
    with BlenderWorker(threads=args.threads) as worker:
        worker.start()
        print(f"Blender {worker.version}: worker start-up {worker.startup:.2f} s "
              f"(measured {time.perf_counter() - t0:.2f} s)")
        print(f"{'sample':10s} {'size':>5s} {'style':11s} {'numpy s':>8s} {'blender s':>9s} "
              f"{'ratio':>6s} {'max diff/255':>12s}")
        rows = []
        for size in args.sizes:
            for name in args.samples:
                r = colorize(scaled_sample(name, size), seed=3)
                for style in styles:
                    tn, ref = median_time(
                        lambda st=style, r=r: stylize(r.regions, r.plan, r.fields, st, seed=5),
                        args.repeats)
                    tb, got = median_time(
                        lambda st=style, r=r: render_layers(r.regions, r.plan, r.fields, st,
                                                            seed=5, worker=worker),
                        args.repeats)
                    d = compare_images(got.rgb, ref.rgb)["max"] * 255
                    rows.append((size, style, tn, tb))
                    print(f"{name:10s} {size:5d} {style:11s} {tn:8.3f} {tb:9.3f} "
                          f"{tb / tn:6.1f} {d:12.4f}", flush=True)
        print("median per image:")
        for size in args.sizes:
            for style in styles:
                sel = [(tn, tb) for s, st, tn, tb in rows if s == size and st == style]
                tn = statistics.median(x[0] for x in sel)
                tb = statistics.median(x[1] for x in sel)
                print(f"  {size}² {style:11s} numpy {tn:.3f} s   blender {tb:.3f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
