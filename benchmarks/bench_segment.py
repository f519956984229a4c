"""Segmentation time per bundled sample at 512² and 1024² (target: ≤ 60 ms median at 512²).

Run: ``.venv/bin/python benchmarks/bench_segment.py [--repeats N]``
"""

import argparse
import statistics
import time

from texsketch import samples
from texsketch.bench import scaled_sample
from texsketch.segmentation import segment


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args()
    for size in (512, 1024):
        meds, cpus = [], []
        for name in samples.names():
            s = scaled_sample(name, size)
            segment(s)
            ts, c0 = [], time.process_time()
            for _ in range(args.repeats):
                t = time.perf_counter()
                r = segment(s)
                ts.append(time.perf_counter() - t)
            cpus.append((time.process_time() - c0) / args.repeats)
            meds.append(statistics.median(ts))
            print(f"{size}² {name:20s} {len(r):3d} regions  median {meds[-1] * 1000:7.1f} ms"
                  f"  cpu {cpus[-1] * 1000:7.1f} ms")
        print(f"{size}² median over samples: {statistics.median(meds) * 1000:.1f} ms wall, "
              f"{statistics.median(cpus) * 1000:.1f} ms cpu")


if __name__ == "__main__":
    main()
