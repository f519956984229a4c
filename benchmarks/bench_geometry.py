"""§3.3 descriptor fields: describe() and jump flooding against one exact EDT, at 512².

For each bundled sample (segmented once with the default line-art back end) this prints

- ``describe()`` time (default ``nearest="edt"`` and ``nearest="jfa"``),
- one exact ``scipy.ndimage.distance_transform_edt(..., return_indices=True)`` on the same
  image (seeds: every region's boundary set E),
- ``jump_flood()`` on the same seeds, and how exact it is (fraction of pixels whose JFA
  distance equals the exact one, over the image and over region pixels; largest error).

Targets (issue 3): describe() ≤ 4× one EDT; JFA ≤ 5× EDT. Times are the median over
``--repeats`` runs of CPU time (``time.process_time``, robust to other load on a shared
machine) and, for reference, of wall-clock time.

Run: ``PYTHONPATH=. python benchmarks/bench_geometry.py [--repeats N] [--size 512]``
"""

import argparse
import statistics
import time

import numpy as np
from scipy import ndimage as ndi

from texsketch import samples
from texsketch.bench import scaled_sample
from texsketch.geometry import describe, inner_boundary, jump_flood
from texsketch.segmentation import segment

BEST = {}  # (sample, what) -> fastest CPU seconds, a second estimate robust to load spikes


def timed(fn, repeats, key=None):
    """(median CPU seconds, median wall seconds, last result) over ``repeats`` calls."""
    fn()  # warm-up
    cpu, wall = [], []
    for _ in range(repeats):
        c, w = time.process_time(), time.perf_counter()
        out = fn()
        cpu.append(time.process_time() - c)
        wall.append(time.perf_counter() - w)
    if key is not None:
        BEST[key] = min(cpu)
    return statistics.median(cpu), statistics.median(wall), out


def boundary_seeds(regions):
    e = np.zeros(regions.shape, bool)
    for r in regions:
        sl = r.slices
        m = regions.labels[sl] == r.id
        e[sl] |= inner_boundary(m)
    return e


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--size", type=int, default=512)
    args = ap.parse_args()

    rows = []
    head = (
        f"{'sample':18s} {'regions':>7s} {'|E|':>6s} {'EDT':>7s} {'describe':>9s} "
        f"{'ratio':>6s} {'desc-jfa':>9s} {'JFA':>7s} {'ratio':>6s} "
        f"{'exact(all)':>10s} {'exact(reg)':>10s} {'maxerr':>6s}"
    )
    print(f"{args.size}², CPU ms (median of {args.repeats})")
    print(head)
    for name in samples.names():
        regions = segment(scaled_sample(name, args.size))
        seeds = boundary_seeds(regions)
        inside = regions.labels > 0
        edt_cpu, edt_wall, (d_ref, _) = timed(
            lambda s=seeds: ndi.distance_transform_edt(~s, return_indices=True),
            args.repeats,
            (name, "edt"),
        )
        desc_cpu, desc_wall, _ = timed(
            lambda r=regions: describe(r), args.repeats, (name, "describe")
        )
        dj_cpu, dj_wall, _ = timed(lambda r=regions: describe(r, nearest="jfa"), args.repeats)
        jfa_cpu, jfa_wall, (_, d_jfa) = timed(
            lambda s=seeds: jump_flood(s), args.repeats, (name, "jfa")
        )
        same = np.abs(d_jfa - d_ref) <= 1e-4
        row = {
            "name": name,
            "regions": len(regions),
            "E": int(seeds.sum()),
            "edt": edt_cpu,
            "describe": desc_cpu,
            "describe_jfa": dj_cpu,
            "jfa": jfa_cpu,
            "edt_wall": edt_wall,
            "describe_wall": desc_wall,
            "jfa_wall": jfa_wall,
            "exact_all": float(same.mean()),
            "exact_regions": float(same[inside].mean()) if inside.any() else 1.0,
            "maxerr": float((d_jfa - d_ref).max()),
        }
        rows.append(row)
        print(
            f"{name:18s} {row['regions']:7d} {row['E']:6d} {edt_cpu * 1e3:7.1f} "
            f"{desc_cpu * 1e3:9.1f} {desc_cpu / edt_cpu:6.2f} {dj_cpu * 1e3:9.1f} "
            f"{jfa_cpu * 1e3:7.1f} {jfa_cpu / edt_cpu:6.2f} {row['exact_all']:10.6f} "
            f"{row['exact_regions']:10.6f} {row['maxerr']:6.3f}"
        )

    def med(k):
        return statistics.median(r[k] for r in rows)

    print()
    print(f"median over {len(rows)} samples at {args.size}²:")
    print(
        f"  one EDT (return_indices)  {med('edt') * 1e3:7.1f} ms cpu  "
        f"{med('edt_wall') * 1e3:7.1f} ms wall"
    )
    print(
        f"  describe() [edt]          {med('describe') * 1e3:7.1f} ms cpu  "
        f"{med('describe_wall') * 1e3:7.1f} ms wall"
    )
    print(f"  describe(nearest='jfa')   {med('describe_jfa') * 1e3:7.1f} ms cpu")
    print(
        f"  jump_flood()              {med('jfa') * 1e3:7.1f} ms cpu  "
        f"{med('jfa_wall') * 1e3:7.1f} ms wall"
    )
    r_desc = statistics.median(r["describe"] / r["edt"] for r in rows)
    r_jfa = statistics.median(r["jfa"] / r["edt"] for r in rows)
    worst_desc = max(r["describe"] / r["edt"] for r in rows)
    worst_jfa = max(r["jfa"] / r["edt"] for r in rows)
    print(f"  describe / EDT: median {r_desc:.2f}, worst {worst_desc:.2f}  (target ≤ 4)")
    print(f"  JFA / EDT:      median {r_jfa:.2f}, worst {worst_jfa:.2f}  (target ≤ 5)")
    names = [r["name"] for r in rows]
    b_desc = [BEST[n, "describe"] / BEST[n, "edt"] for n in names]
    b_jfa = [BEST[n, "jfa"] / BEST[n, "edt"] for n in names]
    print(
        f"  fastest-run ratios: describe / EDT median {statistics.median(b_desc):.2f}, "
        f"worst {max(b_desc):.2f}; JFA / EDT median {statistics.median(b_jfa):.2f}, "
        f"worst {max(b_jfa):.2f}"
    )
    print(
        f"  JFA exact: ≥ {min(r['exact_all'] for r in rows):.6f} of all pixels, "
        f"≥ {min(r['exact_regions'] for r in rows):.6f} of region pixels; "
        f"largest error {max(r['maxerr'] for r in rows):.3f} px"
    )


if __name__ == "__main__":
    main()
