"""Peak memory per stage, in bytes per pixel, the figures behind ``texsketch.memory``.

Every (sample, size, stage) runs in a fresh process: the stage's inputs are computed,
the kernel's peak-RSS mark is reset (``/proc/self/clear_refs``), the stage runs, and
the peak RSS above the RSS before the stage (freed heap trimmed first), divided by the
pixel count, is printed next to the budget constant it is checked against;
``colorize`` is the whole pipeline from a loaded sketch. Then one row per style preset
(``--styles``) of ``stylize`` and ``colorize`` on the first sample at every size. The
children run with a budget of 64 GiB, so that what is measured is never refused.
Linux only.

Run: ``.venv/bin/python benchmarks/bench_memory.py [--sizes 1024 2048 4096] [--samples NAME ...]``
"""

import argparse
import json
import os
import subprocess
import sys

CHILD = r"""
import ctypes, json, sys
import numpy as np
from texsketch.bench import scaled_sample
from texsketch.pipeline import colorize
from texsketch.color import plan_colors
from texsketch.compositing import composite
from texsketch.geometry import describe
from texsketch.segmentation import segment
from texsketch.styles import load_style
from texsketch.stylization import stylize

name, size, stage, style = sys.argv[1], int(sys.argv[2]), sys.argv[3], sys.argv[4]

def status(key):
    for line in open("/proc/self/status"):
        if line.startswith(key):
            return int(line.split()[1]) * 1024

def reset_peak():
    ctypes.CDLL("libc.so.6").malloc_trim(0)  # hand freed heap back, so RSS is what is held
    with open("/proc/self/clear_refs", "w") as f:
        f.write("5")

st = load_style(style)
baseline = status("VmRSS:")
sk = scaled_sample(name, size)
run = {"segment": lambda: segment(sk), "colorize": lambda: colorize(sk, style=st)}
if stage not in ("segment", "colorize"):
    regions = segment(sk)
    run["plan_colors"] = lambda: plan_colors(sk, regions)
    if stage != "plan_colors":
        plan = plan_colors(sk, regions)
        run["describe"] = lambda: describe(regions)
        if stage != "describe":
            fields = describe(regions)
            run["stylize"] = lambda: stylize(regions, plan, fields, st)
            if stage == "composite":
                layers = stylize(regions, plan, fields, st)
                run["composite"] = lambda: composite(sk, layers.labels, layers.rgb,
                                                     mask_sigma=st.mask_sigma)
reset_peak()
before = status("VmRSS:")
run[stage]()
peak = status("VmHWM:")
print(json.dumps({"baseline": baseline, "bytes_per_pixel": (peak - before) / size**2}))
"""


def measure(name: str, size: int, stage: str, style: str) -> dict:
    env = {**os.environ, "TEXSKETCH_MEMORY_BUDGET": "64G"}
    out = subprocess.run([sys.executable, "-c", CHILD, name, str(size), stage, style],
                         capture_output=True, text=True, check=True, env=env)
    return json.loads(out.stdout.strip().splitlines()[-1])


def main():
    from texsketch import samples
    from texsketch.memory import BASELINE_BYTES, BYTES_PER_PIXEL
    from texsketch.styles import preset_names

    ap = argparse.ArgumentParser()
    ap.add_argument("--sizes", type=int, nargs="+", default=[1024, 2048, 4096])
    ap.add_argument("--samples", nargs="+", default=None)
    ap.add_argument("--style", default="watercolor")
    ap.add_argument("--stages", nargs="+", default=["segment", "plan_colors", "describe",
                                                     "stylize", "composite", "colorize"])
    ap.add_argument("--styles", nargs="*", default=None,
                    help="presets of the per-style rows (default: all; none to skip)")
    args = ap.parse_args()
    names = args.samples or samples.names()
    for stage in args.stages:
        worst = 0.0
        for size in args.sizes:
            for name in names:
                rec = measure(name, size, stage, args.style)
                worst = max(worst, rec["bytes_per_pixel"])
                print(f"{stage:12s} {size:5d}² {name:20s} {rec['bytes_per_pixel']:7.1f} B/px"
                      f"  (interpreter {rec['baseline'] / 2**20:.0f} MiB)", flush=True)
        const = BYTES_PER_PIXEL.get(stage, max(BYTES_PER_PIXEL.values()))
        print(f"{stage:12s} worst {worst:.1f} B/px above what is held before the stage; "
              f"checked against {const} B/px (+{BASELINE_BYTES >> 20} MiB baseline)\n",
              flush=True)
    styles = preset_names() if args.styles is None else args.styles
    if styles:
        print(f"per style, {names[0]} (B/px; stylize | colorize):")
        print("style       " + "".join(f"{s}²".rjust(18) for s in args.sizes))
        for style in styles:
            cells = []
            for size in args.sizes:
                a, b = (measure(names[0], size, st, style)["bytes_per_pixel"]
                        for st in ("stylize", "colorize"))
                cells.append(f"{a:7.1f} | {b:6.1f}")
            print(f"{style:11s} " + "".join(c.rjust(18) for c in cells), flush=True)


if __name__ == "__main__":
    main()
