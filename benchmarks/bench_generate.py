"""``texsketch generate`` throughput and memory: 1 vs 2 local Dask workers at 512².

Every output has every side output: the sketch and its label mask, the flat colours and
the descriptor fields (``save_fields``). Prints

- outputs per second (wall clock, cluster start-up excluded) on the twelve bundled samples
  at 512², styles base, cel and watercolor, ``--variants`` each, with 1 and with 2
  workers, and the speed-up (target ≥ 1.8× on a 2-core machine);
- worker CPU seconds per output (``time.process_time`` of the worker processes, less
  sensitive to other load on a shared machine than wall clock; target ≤ 0.30 s);
- the resident memory of each worker over a run of ≥ ``--long`` (1,000) outputs (the
  samples in ``--long`` / 36 copies, one variant: tasks of 3 outputs, the same mix all
  along) at 100, 250, 500, 750 and 1,000 outputs, and its growth from 100 outputs to
  the end (target: flat, at most +5 MiB: :data:`FLAT_MIB`);
- the hours that TU-Berlin (20,000 sketches) × 3 styles × 4 variants would take on one
  32-core node, extrapolated from the 1-worker CPU time per output and the measured
  2-worker parallel efficiency.

- the wall time of a resume of ``--resume`` (default 1,000) already-done outputs (QuickDraw
  drawings at 64², one output each, so one task and one part per output: the worst
  case), trusting the parts and the file sizes (target ≤ 5 s), and with ``--verify``
  (every file re-hashed); on a running 2-worker cluster, its start-up excluded.

The load average is printed before and after: on a shared machine the wall-clock
speed-up is bounded by what the other processes leave free.

Run: ``PYTHONPATH=. python benchmarks/bench_generate.py [--variants 4] [--long 1000]
[--only speed|memory|resume]``
"""

from __future__ import annotations

import argparse
import math
import os
import tempfile
import threading
import time
from pathlib import Path

STYLES = "base,cel,watercolor"
TU_BERLIN = 20_000


def _rss() -> int:
    import psutil

    return psutil.Process().memory_info().rss


def _cpu() -> float:
    return time.process_time()


def write_samples(folder: Path, size: int, copies: int = 0) -> Path:
    """The bundled samples at ``size``; with ``copies``, in ``cNNN/`` copies (own keys)."""
    import shutil

    from texsketch import samples
    from texsketch.io import load_sketch, save_image

    for name in samples.names():
        save_image(folder / f"{name}.png", load_sketch(samples.load(name), max_side=size))
        for k in range(copies):
            (folder / f"c{k:03d}").mkdir(parents=True, exist_ok=True)
            shutil.copy(folder / f"{name}.png", folder / f"c{k:03d}" / f"{name}.png")
    return folder


def run(client, src, out, *, variants, size, sample_memory=False, per_part=0):
    """(wall seconds, outputs, worker CPU seconds, memory samples [(outputs, {worker: rss})]).

    With ``sample_memory``, every 0.5 s: the outputs written so far (``per_part`` x the
    manifest parts on disk: one part per input) and each worker's resident memory.
    """
    from texsketch.dataset import generate

    samples_mem: list = []
    stop = threading.Event()

    def sampler():
        parts = Path(out) / "parts"
        while not stop.is_set():
            try:
                done = per_part * sum(1 for _ in os.scandir(parts)) if parts.is_dir() else 0
                samples_mem.append((done, client.run(_rss)))
            except Exception:  # noqa: BLE001 - a sample lost at shutdown is no matter
                pass
            stop.wait(0.5)

    cpu0 = sum(client.run(_cpu).values())
    th = threading.Thread(target=sampler, daemon=True)
    if sample_memory:
        th.start()
    t = time.perf_counter()
    s = generate([src], out, styles=STYLES, variants=variants, size=size, style_jitter=1.0,
                 save_fields=True, client=client, progress=False, log=lambda msg: None)
    wall = time.perf_counter() - t
    stop.set()
    if sample_memory:
        th.join()
        samples_mem.append((s.outputs, client.run(_rss)))
    cpu = sum(client.run(_cpu).values()) - cpu0
    assert s.failed == 0 and s.done == s.total, s.line()
    return wall, s.outputs, cpu, samples_mem


#: Outputs at which the memory run prints each worker's resident memory.
CURVE = (100, 250, 500, 750, 1000)
#: "Flat": a worker's resident memory grows by at most this much from the first point of
#: the curve (100 outputs: imports, caches and the first allocations done) to the end.
FLAT_MIB = 5.0


def print_curve(mem: list, total: int) -> None:
    """Each worker's RSS at the :data:`CURVE` points (the first sample at or after each),
    and its growth from the first point to the end, against :data:`FLAT_MIB`.
    """
    points = [n for n in CURVE if n < total] + [total]
    workers = sorted({w for _, m in mem for w in m})
    print(f"  resident memory per worker (MiB) at outputs {', '.join(map(str, points))}; "
          f"flat = at most +{FLAT_MIB:g} MiB from {points[0]} outputs to the end:")
    for i, w in enumerate(workers):
        series = [(n, m[w] / 2**20) for n, m in mem if w in m]
        curve = [next((r for n, r in series if n >= p), series[-1][1]) for p in points]
        growth = series[-1][1] - curve[0]
        print(f"  worker {i}: " + "  ".join(f"{r:6.1f}" for r in curve)
              + f"  ({growth:+.1f} MiB: {'flat' if growth <= FLAT_MIB else 'GROWS'}; "
              f"peak {max(r for _, r in series):.1f})")


def write_drawings(path: Path, n: int) -> Path:
    """``n`` QuickDraw drawings (a seeded random rectangle with a diagonal: two closed
    regions each) in one ``.ndjson`` file.
    """
    import json

    import numpy as np

    rng = np.random.default_rng(0)
    lines = []
    for i in range(n):
        w, h = (int(v) for v in rng.integers(120, 250, 2))
        xs, ys = [0, w, w, 0, 0], [0, 0, h, h, 0]
        lines.append(json.dumps({"word": "box", "key_id": str(i),
                                 "drawing": [[xs, ys], [[0, w], [0, h]]]}))
    path.write_text("\n".join(lines) + "\n")
    return path


def bench_resume(tmp: Path, n: int, keep: Path | None = None) -> None:
    """Time an all-skipped rerun of ``n`` outputs, trusting sizes and with ``verify``."""
    from texsketch.dataset import generate, open_client

    root = keep or tmp
    root.mkdir(parents=True, exist_ok=True)
    src = root / "boxes.ndjson"
    if not src.is_file():
        write_drawings(src, n)
    out = root / "resume"
    kw = dict(styles="base", size=64, progress=False, log=lambda msg: None)
    with open_client(workers=2) as client:
        s = generate([src], out, client=client, **kw)
        print(f"resume: first run {s.line()} ({n} drawings at 64², base)")
        for label, extra in (("trusting parts and sizes", {}), ("--verify (re-hash)",
                                                                 {"verify": True})):
            t = time.perf_counter()
            s = generate([src], out, client=client, **kw, **extra)
            wall = time.perf_counter() - t
            print(f"  rerun, {label}: {wall:.2f} s for {s.skipped} skipped inputs "
                  f"({s.outputs} outputs, {s.failed} failed again)"
                  + (" (target <= 5 s)" if not extra else ""))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", type=int, default=512)
    ap.add_argument("--variants", type=int, default=4, help="variants per style (default 4)")
    ap.add_argument("--long", type=int, default=1000, help="outputs of the memory run")
    ap.add_argument("--resume", type=int, default=1000, help="outputs of the resume run")
    ap.add_argument("--keep", type=Path, default=None,
                    help="dataset folder of the resume run, kept (a second call times "
                    "the resume only)")
    ap.add_argument("--only", choices=("speed", "memory", "resume"), default=None,
                    help="run one part (the whole script takes ~10 min on an idle 2-core box)")
    args = ap.parse_args()
    if args.only == "resume":
        print(f"load average before: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
        with tempfile.TemporaryDirectory() as tmp:
            bench_resume(Path(tmp), args.resume, args.keep)
        print(f"load average after: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
        return
    from texsketch import samples
    from texsketch.dataset import open_client

    n_inputs = len(samples.names())
    per_input = 3 * args.variants
    print(f"texsketch generate: {n_inputs} bundled samples at {args.size}², {STYLES}, "
          f"{args.variants} variants, style jitter 1 ({n_inputs * per_input} outputs a run)")
    print(f"load average before: {' '.join(f'{x:.2f}' for x in os.getloadavg())} "
          f"on {os.cpu_count()} cores (a shared machine: other processes compete)")
    results = {}
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        src = write_samples(tmp / "in", args.size)
        for n in (1, 2) if args.only != "memory" else ():
            with open_client(workers=n) as client:
                run(client, src, tmp / f"warm{n}", variants=1, size=args.size)  # imports, caches
                wall, outs, cpu, _ = run(client, src, tmp / f"run{n}", variants=args.variants,
                                         size=args.size)
            results[n] = (wall, outs, cpu)
            print(f"  {n} worker{'s' if n > 1 else ' '}: {outs} outputs in {wall:6.1f} s = "
                  f"{outs / wall:5.2f} outputs/s; worker CPU {cpu / outs:.3f} s/output")
        if args.only != "memory":
            speedup = (results[2][1] / results[2][0]) / (results[1][1] / results[1][0])
            cpu_ratio = (results[1][2] / results[1][1]) / (results[2][2] / results[2][1])
            print(f"  speed-up 2 vs 1 workers: {speedup:.2f}x wall clock (target >= 1.8x)")
            print(f"  CPU per output, 1 worker / 2 workers: {cpu_ratio:.2f} -> "
                  f"{2 * cpu_ratio:.2f}x with two free cores (what the wall-clock figure "
                  "tends to when the machine is otherwise idle)")

        # many small tasks (3 outputs each, every sample at every stage of the run), so the
        # curve compares the same work and growth across tasks shows
        copies = max(1, math.ceil(args.long / (n_inputs * 3)) - 1)
        if args.only != "speed":
            with open_client(workers=2) as client:
                many = write_samples(tmp / "many", args.size, copies)
                wall, outs, _, mem = run(client, many, tmp / "long", variants=1,
                                         size=args.size, sample_memory=True, per_part=3)
            print(f"memory, 2 workers, {outs} outputs in {wall:.1f} s ({len(mem)} samples):")
            print_curve(mem, outs)
        if args.only is None:
            bench_resume(tmp, args.resume)
    print(f"load average after: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    if args.only == "memory":
        return
    cpu_per_output = results[1][2] / results[1][1]
    for label, efficiency in (("measured wall-clock", min(1.0, speedup / 2)),
                              ("CPU-bound", min(1.0, cpu_ratio))):
        hours = TU_BERLIN * 12 * cpu_per_output / (32 * efficiency) / 3600
        print(f"TU-Berlin ({TU_BERLIN} sketches) x 3 styles x 4 variants at {args.size}² on one "
              f"32-core node ({label} efficiency {efficiency:.2f}): {TU_BERLIN * 12} outputs x "
              f"{cpu_per_output:.3f} CPU s / (32 workers x {efficiency:.2f}) = {hours:.1f} h")


if __name__ == "__main__":
    main()
