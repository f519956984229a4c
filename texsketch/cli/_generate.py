"""``texsketch generate``: paired sketch→color datasets at scale, on Dask."""

from __future__ import annotations

import argparse
import shlex
import sys
from typing import TYPE_CHECKING

from .._options import check_run_options
from ..dataset import (
    CLUSTERS,
    FORMATS,
    LAYOUTS,
    QUICKDRAW_SIZE,
    QUICKDRAW_WIDTH,
    DatasetSettings,
    generate,
    make_cluster,
)
from ..errors import InputError
from . import COMMANDS, SubParsers
from ._colorize import add_style_options, style_options
from ._colors import add_color_options, plan_kwargs
from ._common import default_help, library_default, shown, user_options
from ._segment import SEGMENT_OPTIONS, add_segment_options

if TYPE_CHECKING:  # the dist extra is optional: its types only for the checker
    from dask_jobqueue import JobQueueCluster

S = argparse.SUPPRESS

EPILOG = """examples:
  texsketch generate sketches/ -o data/pairs --styles base,cel,watercolor --variants 4 \\
      --style-jitter --size 512 --workers 8
  texsketch generate tu-berlin/ -o data/tub --layout tu-berlin --format webdataset
  texsketch generate sketch/ -o data/ins --layout imagenet-sketch --class-map LOC_synset_mapping.txt
  texsketch generate cat.ndjson -o data/qd --limit 1000 --shuffle --size 256 --line-width 3
  texsketch generate sketches/ -o data/train --size 256 --fit pad \
      --splits train=0.9,val=0.05,test=0.05 --aug-rotate 5 --aug-gaps 8 --aug-jpeg 40
  texsketch generate sketches/ -o data/big --cluster slurm --cluster-jobs 10 \\
      --cluster-cores 32 --cluster-memory 64GB --cluster-walltime 04:00:00
Re-running the same command resumes: finished inputs are checked (hashes) and skipped.
See docs/generate.md.
"""


#: Options whose value may start with dashes (``--cluster-directive --gres=tmp:10G``):
#: argparse would take such a value for an unknown option, so :func:`join_dash_values`
#: joins them into ``--cluster-directive=--gres=tmp:10G`` before parsing.
DASH_VALUES = ("--cluster-directive", "--cluster-prologue")


def join_dash_values(argv: list[str], options: set[str]) -> list[str]:
    """``argv`` with each :data:`DASH_VALUES` flag joined to the value after it by ``=``.

    A value that is itself one of ``options`` (the command's flags) is left alone, so a
    forgotten value still gets argparse's "expected one argument".

    Examples
    --------
    >>> join_dash_values(["x", "--cluster-directive", "--gres=tmp:10G", "-o", "d"], {"-o"})
    ['x', '--cluster-directive=--gres=tmp:10G', '-o', 'd']
    >>> join_dash_values(["--cluster-directive", "-o", "d"], {"-o"})
    ['--cluster-directive', '-o', 'd']
    """
    out: list[str] = []
    i = 0
    while i < len(argv):
        a = argv[i]
        if a == "--":
            return out + argv[i:]
        if a in DASH_VALUES and i + 1 < len(argv) and argv[i + 1].split("=")[0] not in options:
            out.append(f"{a}={argv[i + 1]}")
            i += 2
            continue
        out.append(a)
        i += 1
    return out


def _positive(text: str) -> int:
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {text!r}") from None
    if v < 1:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {text!r}")
    return v


def _gen(name: str) -> object:
    """The default of ``generate(name=...)``: the CLI passes every value on explicitly."""
    return library_default(generate, name)


def _job(name: str) -> object:
    """The default of ``make_cluster(name=...)``."""
    return library_default(make_cluster, name)


def register(sub: SubParsers) -> None:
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
    add_input_options(p)
    add_output_options(p)
    add_execution_options(p)
    add_dataset_options(p)
    add_color_options(p)
    add_segment_options(p)
    add_style_options(p, "each --styles preset's")
    p.set_defaults(func=run)


def add_input_options(p: argparse.ArgumentParser) -> None:
    """How the inputs are found and normalised (``generate``'s discovery keywords)."""
    g = p.add_argument_group("inputs")
    g.add_argument("--layout", choices=LAYOUTS, default=_gen("layout"),
                   help=default_help("how folders are read (auto: TU-Berlin png/<category>/, "
                                     "ImageNet-Sketch sketch/<wnid>/, .ndjson, "
                                     "class-per-folder, plain)", _gen("layout")))
    g.add_argument("--class-map", default=None, metavar="FILE",
                   help="folder name (wnid) → class name: LOC_synset_mapping.txt or JSON")
    g.add_argument("--limit", type=_positive, default=None, metavar="N",
                   help="at most N inputs (after --shuffle)")
    g.add_argument("--shuffle", action="store_true",
                   help="shuffle inputs (seeded by --subset-seed, else --seed)")
    g.add_argument("--subset-seed", type=int, default=None, metavar="N",
                   help="seed of --shuffle's order, so of --limit's subset; without it "
                   "--seed, so changing the style seed changes the subset")
    g.add_argument("--size", type=_positive, default=None, metavar="PX",
                   help=default_help("long side of the normalised sketches, or their "
                                     "size with --fit pad|crop|resize (images: as they "
                                     "are); the canvas of QuickDraw drawings",
                                     QUICKDRAW_SIZE))
    g.add_argument("--line-width", type=float, default=None, metavar="PX",
                   help=f"QuickDraw line width (default: {shown(QUICKDRAW_WIDTH)} px at "
                   f"{QUICKDRAW_SIZE}, scaled with --size)")


def add_output_options(p: argparse.ArgumentParser) -> None:
    """What is written: styles, variants, seed, format."""
    g = p.add_argument_group("outputs")
    g.add_argument("--styles", default=shown(_gen("styles")), metavar="LIST",
                   help=default_help("comma-separated presets or .toml files",
                                     _gen("styles")))
    g.add_argument("--variants", type=_positive, default=_gen("variants"), metavar="K",
                   help=default_help("outputs per input and style (own seed: light, "
                                     "palette, jitter)", _gen("variants")))
    g.add_argument("--style-jitter", type=float, nargs="?", const=1.0,
                   default=_gen("style_jitter"), metavar="AMOUNT",
                   help=default_help("sample style parameters around each preset (AMOUNT × "
                                     "the documented spreads; 1 when given alone)",
                                     _gen("style_jitter")))
    g.add_argument("--seed", type=int, default=_gen("seed"),
                   help=default_help("the run's seed", _gen("seed")))
    g.add_argument("--save-fields", action="store_true",
                   help="also write the descriptor fields per output (.npz)")
    g.add_argument("--format", choices=FORMATS, default=_gen("format"),
                   help=default_help("files, webdataset (tar shards as well) or hf "
                                     "(Hugging Face Parquet shards and card in hf/)",
                                     _gen("format")))
    g.add_argument("--shard-size", type=_positive, default=_gen("shard_size"), metavar="N",
                   help=default_help("samples per webdataset or hf shard",
                                     _gen("shard_size")))
    g.add_argument("--strict", action="store_true",
                   help="exit code 2 if any input failed (without it: only if all failed)")


def add_execution_options(p: argparse.ArgumentParser) -> None:
    """Where the work runs: local workers, a Dask scheduler or a batch cluster."""
    g = p.add_argument_group("execution (Dask)")
    g.add_argument("--workers", type=_positive, default=None, metavar="N",
                   help="local worker processes, one thread each (default: one per core)")
    g.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="run on an existing Dask cluster, e.g. tcp://host:8786")
    g.add_argument("--cluster", choices=tuple(CLUSTERS), default=None,
                   help="build a batch cluster with dask-jobqueue")
    g.add_argument("--cluster-jobs", type=_positive, default=_gen("jobs"), metavar="N",
                   help=default_help("batch jobs to submit", _gen("jobs")))
    g.add_argument("--cluster-cores", type=_positive, default=_job("cores"), metavar="N",
                   help=default_help("cores per job", _job("cores")))
    g.add_argument("--cluster-processes", type=_positive, default=None, metavar="N",
                   help="worker processes per job (default: = cores)")
    g.add_argument("--cluster-memory", default=_job("memory"), metavar="SIZE",
                   help=default_help("memory per job", _job("memory")))
    g.add_argument("--cluster-queue", default=None, metavar="NAME", help="partition / queue")
    g.add_argument("--cluster-account", default=None, metavar="NAME", help="account / project")
    g.add_argument("--cluster-walltime", default=None, metavar="HH:MM:SS", help="time limit")
    g.add_argument("--cluster-directive", action="append", default=[], metavar="TEXT",
                   help="extra #SBATCH/#PBS directive (repeatable), e.g. "
                   "--cluster-directive --gres=tmp:10G")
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
    g.add_argument("--vlm-concurrency", type=_positive, default=_gen("vlm_concurrency"),
                   metavar="K", help=default_help(
                       "VLM requests in flight per worker with --colors vlm; local workers "
                       "get as many threads", _gen("vlm_concurrency")))


#: Metavars of the DatasetSettings flags other than the augmentation amounts (A).
_METAVARS = {"splits": "NAME=FRAC,...", "license": "SPDX", "fit": None,
             "style_sampler": "FAMILY[,FAMILY...]", "styles_per_input": "N",
             "cluster_timeout": "SEC"}


def add_dataset_options(p: argparse.ArgumentParser) -> None:
    """One flag per :class:`~texsketch.dataset.DatasetSettings` field (``aug_wobble`` →
    ``--aug-wobble``), typed, documented and checked by the declaration.
    """
    g = p.add_argument_group("samples (size, splits, augmentations; docs/generate.md)")
    DatasetSettings.add_arguments(g, extra={n: {"metavar": _METAVARS.get(n, "A")}
                                            for n in DatasetSettings.names()
                                            if _METAVARS.get(n, "A")})


def cluster_from_args(args: argparse.Namespace) -> JobQueueCluster:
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
    segmenter = seg.pop("method", _gen("segmenter"))
    dataset = DatasetSettings.from_options(**DatasetSettings.options_from(args))
    if "max_side" in args:
        raise InputError("--max-side: use --size (the long side of the normalised sketches)")
    # generate() checks them too; here they fail before a batch cluster is built
    check_run_options(segmenter=segmenter, colors=colors, seed=args.seed,
                      overrides=seg | style_options(args))
    if args.cluster:
        cluster = cluster_from_args(args)
        if args.print_job_script:
            print(cluster.job_script())
            cluster.close()
            return 0
    else:
        cluster = None
    summary = generate(
        args.inputs, args.out, styles=args.styles, variants=args.variants, seed=args.seed,
        style_jitter=args.style_jitter, size=args.size, line_width=args.line_width,
        layout=args.layout, class_map=args.class_map, limit=args.limit, shuffle=args.shuffle,
        subset_seed=args.subset_seed,
        colors=colors, segmenter=segmenter, save_fields=args.save_fields, format=args.format,
        shard_size=args.shard_size, strict=args.strict, workers=args.workers,
        scheduler=args.scheduler, cluster=cluster, jobs=args.cluster_jobs,
        dashboard=args.dashboard, vlm_concurrency=args.vlm_concurrency, dataset=dataset,
        command=shlex.join(["texsketch", *sys.argv[1:]]) if sys.argv[1:2] == ["generate"]
        else None, **seg, **style_options(args))
    for f in summary.failures:
        print(f"texsketch generate: failed: {f['error']}"
              + ("" if f["error"].startswith(f["source"]) else f" ({f['source']})"),
              file=sys.stderr)
    print(f"texsketch generate: {summary.line()}", file=sys.stderr)
    if summary.failed:
        print(f"texsketch generate: failures in {summary.out / 'failures.jsonl'}",
              file=sys.stderr)
    return summary.exit_code
