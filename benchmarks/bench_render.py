"""§3.4 renderers: the OSL shader in Blender (warm worker) next to the NumPy mirror.

For each bundled sample and preset, on the same baked inputs, this prints the
per-image stylization time of

- ``numpy``: :func:`texsketch.stylization.stylize` (baking + per-pixel shader),
- ``blender``: :func:`texsketch.render.render_layers` with a warm worker (baking, the
  ``.npy`` → EXR exchange and the Cycles render; the shader is compiled once),

at 256² and 512², the largest per-pixel difference between the two (in 1/255), and the
worker's start-up time (process start, ``import bpy``, scene set-up). Median over
``--repeats`` runs after one warm-up, of the CPU time (user + sys: of this process for
NumPy, of the worker process, all its threads, read from ``/proc``, for Blender) and of
the wall-clock time; Blender uses every core (``--threads``), NumPy one.

Where the Blender time goes (profiled in the worker, house, base, 256² / 512², CPU s):
shading 0.45 / 2.0 (Gabor grain ≈ 45 %, contour strokes ≈ 50 %, the rest ≈ 10 %), and
≈ 0.2–0.35 s each time any Script-node socket is written, even with its old value: Cycles
optimises and JIT-compiles the shader again. The per-image texture paths change on every
image (OIIO caches textures by file name, so a reused name would render the previous
image), so that compile is paid per image; the EXR and ``.npy`` exchange is ≈ 0.1 s at
512². ``PYTHONPATH=<checkout>`` runs the same script against another checkout (the
before/after figures of issue #22 ran it on 18b1a42 and on the change).

Run: ``PYTHONPATH=. python benchmarks/bench_render.py [--sizes 256 512] [--repeats 3]``
(needs ``make blender`` or ``TEXSKETCH_BLENDER``).
"""

import argparse
import os
import statistics
import time

from texsketch import colorize
from texsketch.bench import scaled_sample
from texsketch.render import BlenderWorker, compare_images, render_layers
from texsketch.styles import preset_names
from texsketch.stylization import stylize


def proc_cpu(pid):
    """CPU seconds (user + sys, all threads) of process ``pid``, from /proc."""
    with open(f"/proc/{pid}/stat") as f:
        fields = f.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def median_time(fn, repeats, pid=None):
    """Median (CPU s, wall s) of ``fn`` after one warm-up; CPU of ``pid`` if given."""
    out = fn()  # warm-up (for Blender: the first render of a preset JIT-compiles its shader)
    cpu, wall = [], []
    for _ in range(repeats):
        c = proc_cpu(pid) if pid else time.process_time()
        t = time.perf_counter()
        out = fn()
        wall.append(time.perf_counter() - t)
        cpu.append((proc_cpu(pid) if pid else time.process_time()) - c)
    return statistics.median(cpu), statistics.median(wall), out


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
        print(f"{'sample':10s} {'size':>5s} {'style':11s} {'numpy cpu':>9s} {'blender cpu':>11s} "
              f"{'blender wall':>12s} {'max diff/255':>12s}")
        rows = []
        for size in args.sizes:
            for name in args.samples:
                r = colorize(scaled_sample(name, size), seed=3)
                for style in styles:
                    tn, _, ref = median_time(
                        lambda st=style, r=r: stylize(r.regions, r.plan, r.fields, st, seed=5),
                        args.repeats)
                    tb, wb, got = median_time(
                        lambda st=style, r=r: render_layers(r.regions, r.plan, r.fields, st,
                                                            seed=5, worker=worker),
                        args.repeats, pid=worker.proc.pid)
                    d = compare_images(got.rgb, ref.rgb)["max"] * 255
                    rows.append((size, style, tn, tb, wb))
                    print(f"{name:10s} {size:5d} {style:11s} {tn:9.3f} {tb:11.3f} {wb:12.3f} "
                          f"{d:12.4f}", flush=True)
        print("median per image (CPU s; Blender wall s):")
        for size in args.sizes:
            for style in styles:
                sel = [row[2:] for row in rows if row[0] == size and row[1] == style]
                tn, tb, wb = (statistics.median(x[k] for x in sel) for k in range(3))
                print(f"  {size}² {style:11s} numpy {tn:.3f}   blender {tb:.3f} (wall {wb:.3f})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
