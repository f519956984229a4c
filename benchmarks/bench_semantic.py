"""Semantic plausibility per colour planner on the hand-labelled set (#21).

The set (``texsketch.metrics.labelled_set``) is the 12 bundled samples plus 36 line
drawings of ``texsketch/data/labelled``, every region labelled by hand with the colour
families a person accepts for it, written independently of the semantic planner's
knowledge base. For every drawing (its category is the planner's hint) and ``--seeds``
seeds, each planner's plan is scored with ``texsketch.metrics.semantic_plausibility``
(area-weighted share of acceptable colour); printed per planner: the mean over the 36
drawings (``drawn``), over the 12 samples and over all 48, the worst plan, the hue bins
(of 12) the colours cover over the bundled samples (variety), the count of adjacent
regions whose colours are closer than the contrast bound (ΔE00 < 20, paper included,
as the planner reports them), and the planning time (CPU, median per plan).

Planners: ``heuristic`` (harmony, the baseline), ``semantic`` (the default) and
``vlm (fake)``: the VLM planner answering from a real local HTTP server (the tests'
OpenAI-protocol fake, ``tests/color/vlm_server.py``) that answers each request with the
labelled colour of the region its picture highlights — one seed; it checks the plumbing
(picture, prompt, transport, parsing, region ids: 1.000 only if every answer is filed
under the region it was asked about), not a model.

Run: ``OPENBLAS_NUM_THREADS=1 .venv/bin/python benchmarks/bench_semantic.py [--seeds 5]
[--worst 8]``
"""

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np

from texsketch.color import plan_colors
from texsketch.metrics import labelled_set, semantic_plausibility
from texsketch.segmentation import segment

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "color"))
from vlm_server import ChatServer, labelled_reply  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--worst", type=int, default=8, help="list the N worst drawings")
    args = ap.parse_args()
    items = labelled_set()
    data = []
    for it in items:
        reg = segment(it.image())
        data.append((it, reg, it.labels(reg)))
    print(f"{len(items)} drawings ({sum(not i.source.startswith('sample:') for i in items)} "
          f"drawn + 12 samples), {len({i.category for i in items})} categories, "
          f"{args.seeds} seeds")
    print(f"{'planner':12s} {'drawn':>6s} {'samples':>7s} {'all':>6s} {'worst':>6s} "
          f"{'hue bins':>9s} {'violations':>10s} {'ms/plan':>8s}")
    runs = {"heuristic": {}, "semantic": {"category": True}}
    per_item: dict[str, dict[str, list[float]]] = {}
    for method, kw in runs.items():
        scores: dict[str, list[float]] = {}
        hues, secs, viol = set(), [], 0
        for it, reg, labels in data:
            for seed in range(args.seeds):
                t0 = time.process_time()
                extra = {"category": it.category} if kw else {}
                plan = plan_colors(None, reg, method=method, seed=seed, **extra)
                secs.append(time.process_time() - t0)
                scores.setdefault(it.name, []).append(
                    semantic_plausibility(plan, reg, labels))
                if it.source.startswith("sample:"):
                    hues |= {int(c.h // 30) for c in plan if c.s > 0.15}
                viol += len(plan.params.get("contrast_violations", []))
        per_item[method] = scores
        _row(method, items, scores, f"{len(hues):6d}/12", f"{viol:10d}",
             f"{1000 * statistics.median(secs):8.1f}")
    _fake_vlm_row(data)
    sem = per_item["semantic"]
    worst = sorted(sem, key=lambda n: np.mean(sem[n]))[: args.worst]
    print("worst drawings (semantic / heuristic):",
          ", ".join(f"{n} {np.mean(sem[n]):.2f}/{np.mean(per_item['heuristic'][n]):.2f}"
                    for n in worst))


def _row(method, items, scores, hues, viol, ms) -> None:
    drawn = [s for i in items if not i.source.startswith("sample:") for s in scores[i.name]]
    samp = [s for i in items if i.source.startswith("sample:") for s in scores[i.name]]
    every = drawn + samp
    print(f"{method:12s} {np.mean(drawn):6.3f} {np.mean(samp):7.3f} {np.mean(every):6.3f} "
          f"{min(every):6.3f} {hues:>9s} {viol:>10s} {ms:>8s}")


def _fake_vlm_row(data) -> None:
    scores: dict[str, list[float]] = {}
    secs, requests = [], 0
    for it, reg, labels in data:
        t0 = time.process_time()
        with ChatServer(labelled_reply(it, reg)) as server:
            plan = plan_colors(it.image(), reg, method="vlm", base_url=server.base_url,
                               model="fake", cache_dir=False, category=it.category, seed=0)
            requests += len(server.requests)
        secs.append(time.process_time() - t0)
        scores[it.name] = [semantic_plausibility(plan, reg, labels)]
    _row("vlm (fake)", [d[0] for d in data], scores, "-", f"{requests} req",
         f"{1000 * statistics.median(secs):8.1f}")


if __name__ == "__main__":
    main()
