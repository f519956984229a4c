"""``texsketch bench``: per-stage and total time of the default path."""

from __future__ import annotations

from ..bench import bench_colorize, format_table
from ..errors import InputError
from . import COMMANDS


def register(sub) -> None:
    p = sub.add_parser("bench", help=COMMANDS["bench"],
                       description="Median per-stage and total time of colorize() on the "
                       "bundled samples at each size, in one process. Targets: total ≤ 0.25 s "
                       "at 512², 1024² ≤ 4.5× the 512² time.")
    p.add_argument("--sizes", default="512,1024", help="comma-separated sizes")
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--style", default="base")
    p.add_argument("--samples", default="", help="comma-separated sample names (default: all)")
    p.set_defaults(func=run)


def run(args) -> int:
    try:
        sizes = tuple(int(x) for x in args.sizes.split(",") if x)
    except ValueError:
        raise InputError(f"--sizes: expected integers like 512,1024, got {args.sizes!r}") from None
    names = [x for x in args.samples.split(",") if x] or None
    res = bench_colorize(sizes=sizes, repeats=args.repeats, names=names, style=args.style)
    print(format_table(res))
    return 0
