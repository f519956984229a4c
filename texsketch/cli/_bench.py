"""``texsketch bench``: per-stage and total time of the default path."""

from __future__ import annotations

import argparse

from ..bench import bench_colorize, format_table
from ..errors import InputError
from . import COMMANDS, SubParsers
from ._common import default_help, library_default, shown, user_options

S = argparse.SUPPRESS


def register(sub: SubParsers) -> None:
    p = sub.add_parser("bench", help=COMMANDS["bench"],
                       description="Median per-stage and total time of colorize() on the "
                       "bundled samples at each size, in one process. Targets: total ≤ 0.25 s "
                       "at 512², 1024² ≤ 4.5× the 512² time.")
    p.add_argument("--sizes", default=S, help=default_help(
        "comma-separated sizes", library_default(bench_colorize, "sizes")))
    p.add_argument("--repeats", type=int, default=S, help=default_help(
        "runs per sample and size (the median is shown)",
        library_default(bench_colorize, "repeats")))
    p.add_argument("--style", default=S,
                   help=default_help("style", library_default(bench_colorize, "style")))
    p.add_argument("--samples", default="", help="comma-separated sample names (default: all)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    opts = user_options(args, ("repeats", "style"))
    if "sizes" in args:
        try:
            opts["sizes"] = tuple(int(x) for x in args.sizes.split(",") if x)
        except ValueError:
            example = shown(library_default(bench_colorize, "sizes"))
            raise InputError(f"--sizes: expected integers like {example}, "
                             f"got {args.sizes!r}") from None
    names = [x for x in args.samples.split(",") if x] or None
    res = bench_colorize(names=names, **opts)
    print(format_table(res))
    return 0
