"""``texsketch generate``: paired sketch→color datasets at scale, on Dask."""

from __future__ import annotations

import argparse
import sys

from ..dataset import CLUSTERS, FORMATS, LAYOUTS, generate, make_cluster
from ..errors import InputError
from . import COMMANDS
from ._colors import add_color_options, plan_kwargs
from ._common import user_options
from ._segment import SEGMENT_OPTIONS, add_segment_options

S = argparse.SUPPRESS

EPILOG = """examples:
  texsketch generate sketches/ -o data/pairs --styles base,cel,watercolor --variants 4 \\
      --style-jitter --size 512 --workers 8
  texsketch generate tu-berlin/ -o data/tub --layout tu-berlin --format webdataset
  texsketch generate sketch/ -o data/ins --layout imagenet-sketch --class-map LOC_synset_mapping.txt
  texsketch generate cat.ndjson -o data/qd --limit 1000 --shuffle --size 256 --line-width 3
  texsketch generate sketches/ -o data/big --cluster slurm --cluster-jobs 10 \\
      --cluster-cores 32 --cluster-memory 64GB --cluster-walltime 04:00:00
Re-running the same command resumes: finished inputs are checked (hashes) and skipped.
See docs/generate.md.
"""


def _positive(text: str) -> int:
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {text!r}") from None
    if v < 1:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {text!r}")
    return v


def register(sub) -> None:
    p = sub.add_parser(
        "generate",
        help=COMMANDS["generate"],
        description="Colorize every input in every style and variant into a dataset folder: "
        "normalised sketches, 16-bit region label maps, colored and flat-color PNGs, "
        "manifest.parquet (one row per output with every parameter and file hash), "
        "failures.jsonl and dataset_card.md. Deterministic whatever the worker count; "
        "re-running resumes. Needs the dist extra.",
        epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("inputs", nargs="+", metavar="INPUT",
                   help="sketch files, folders (recursive), globs, list files (.txt: one path "
                   "a line) or QuickDraw .ndjson files")
    p.add_argument("-o", "--out", required=True, metavar="DATASET", help="dataset folder")
    g = p.add_argument_group("inputs")
    g.add_argument("--layout", choices=LAYOUTS, default="auto",
                   help="how folders are read (default auto: TU-Berlin png/<category>/, "
                   "ImageNet-Sketch sketch/<wnid>/, .ndjson, class-per-folder, plain)")
    g.add_argument("--class-map", default=None, metavar="FILE",
                   help="folder name (wnid) → class name: LOC_synset_mapping.txt or JSON")
    g.add_argument("--limit", type=_positive, default=None, metavar="N",
                   help="at most N inputs (after --shuffle)")
    g.add_argument("--shuffle", action="store_true", help="shuffle inputs (seeded by --seed)")
    g.add_argument("--size", type=_positive, default=None, metavar="PX",
                   help="long side of the normalised sketches (QuickDraw canvas, default 256)")
    g.add_argument("--line-width", type=float, default=None, metavar="PX",
                   help="QuickDraw line width (default 3 px at 256)")
    g = p.add_argument_group("outputs")
    g.add_argument("--styles", default="base", metavar="LIST",
                   help="comma-separated presets or .toml files (default base)")
    g.add_argument("--variants", type=_positive, default=1, metavar="K",
                   help="outputs per input and style (own seed: light, palette, jitter)")
    g.add_argument("--style-jitter", type=float, nargs="?", const=1.0, default=0.0,
                   metavar="AMOUNT", help="sample style parameters around each preset "
                   "(AMOUNT × the documented spreads; 1 when given alone)")
    g.add_argument("--seed", type=int, default=0, help="the run's seed (default 0)")
    g.add_argument("--save-fields", action="store_true",
                   help="also write the descriptor fields per output (.npz)")
    g.add_argument("--format", choices=FORMATS, default="files",
                   help="files (default) or webdataset (tar shards as well)")
    g.add_argument("--shard-size", type=_positive, default=1000, metavar="N",
                   help="samples per webdataset shard (default 1000)")
    g.add_argument("--strict", action="store_true",
                   help="exit code 2 if any input failed (default: only if all failed)")
    g = p.add_argument_group("execution (Dask)")
    g.add_argument("--workers", type=_positive, default=None, metavar="N",
                   help="local worker processes, one thread each (default: one per core)")
    g.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="run on an existing Dask cluster, e.g. tcp://host:8786")
    g.add_argument("--cluster", choices=tuple(CLUSTERS), default=None,
                   help="build a batch cluster with dask-jobqueue")
    g.add_argument("--cluster-jobs", type=_positive, default=1, metavar="N",
                   help="batch jobs to submit (default 1)")
    g.add_argument("--cluster-cores", type=_positive, default=1, metavar="N",
                   help="cores per job (default 1)")
    g.add_argument("--cluster-processes", type=_positive, default=None, metavar="N",
                   help="worker processes per job (default: = cores)")
    g.add_argument("--cluster-memory", default="4GB", metavar="SIZE",
                   help="memory per job (default 4GB)")
    g.add_argument("--cluster-queue", default=None, metavar="NAME", help="partition / queue")
    g.add_argument("--cluster-account", default=None, metavar="NAME", help="account / project")
    g.add_argument("--cluster-walltime", default=None, metavar="HH:MM:SS", help="time limit")
    g.add_argument("--cluster-directive", action="append", default=[], metavar="TEXT",
                   help="extra #SBATCH/#PBS directive (repeatable), e.g. --gres=tmp:10G")
    g.add_argument("--cluster-prologue", action="append", default=[], metavar="CMD",
                   help="shell line before each worker starts (repeatable), e.g. "
                   "'source ~/venv/bin/activate'")
    g.add_argument("--cluster-interface", default=None, metavar="NIC",
                   help="network interface of the workers, e.g. ib0")
    g.add_argument("--print-job-script", action="store_true",
                   help="with --cluster: print the batch job script and exit")
    g.add_argument("--dashboard", action="store_true",
                   help="print the Dask dashboard address for local runs too "
                   "(its pages need bokeh)")
    g.add_argument("--vlm-concurrency", type=_positive, default=1, metavar="K",
                   help="VLM requests in flight per worker with --colors vlm (default 1; "
                   "local workers get as many threads)")
    add_color_options(p)
    add_segment_options(p)
    p.set_defaults(func=run)


def cluster_from_args(args):
    """The dask-jobqueue cluster object the ``--cluster*`` options describe (not scaled)."""
    return make_cluster(
        args.cluster, cores=args.cluster_cores, memory=args.cluster_memory,
        processes=args.cluster_processes, queue=args.cluster_queue,
        account=args.cluster_account, walltime=args.cluster_walltime,
        job_directives=args.cluster_directive, prologue=args.cluster_prologue,
        interface=args.cluster_interface)


def run(args: argparse.Namespace) -> int:
    chosen = [n for n, v in (("--workers", args.workers), ("--scheduler", args.scheduler),
                             ("--cluster", args.cluster)) if v is not None]
    if len(chosen) > 1:
        raise InputError(f"{' and '.join(chosen)}: choose one way to run")
    if args.print_job_script and not args.cluster:
        raise InputError("--print-job-script: needs --cluster")
    colors = plan_kwargs(args)
    colors.pop("seed", None)  # every output's colour seed derives from --seed
    seg = user_options(args, SEGMENT_OPTIONS)
    segmenter = seg.pop("method", "lineart")
    if "max_side" in args:
        raise InputError("--max-side: use --size (the long side of the normalised sketches)")
    cluster = cluster_from_args(args) if args.cluster else None
    if args.print_job_script:
        print(cluster.job_script())
        cluster.close()
        return 0
    summary = generate(
        args.inputs, args.out, styles=args.styles, variants=args.variants, seed=args.seed,
        style_jitter=args.style_jitter, size=args.size, line_width=args.line_width,
        layout=args.layout, class_map=args.class_map, limit=args.limit, shuffle=args.shuffle,
        colors=colors, segmenter=segmenter, save_fields=args.save_fields, format=args.format,
        shard_size=args.shard_size, strict=args.strict, workers=args.workers,
        scheduler=args.scheduler, cluster=cluster, jobs=args.cluster_jobs,
        dashboard=args.dashboard, vlm_concurrency=args.vlm_concurrency, **seg)
    for f in summary.failures:
        print(f"texsketch generate: failed: {f['error']}"
              + ("" if f["error"].startswith(f["source"]) else f" ({f['source']})"),
              file=sys.stderr)
    print(f"texsketch generate: {summary.line()}", file=sys.stderr)
    if summary.failed:
        print(f"texsketch generate: failures in {summary.out / 'failures.jsonl'}",
              file=sys.stderr)
    return summary.exit_code
