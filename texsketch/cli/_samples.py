"""``texsketch samples``: write the bundled sample sketches as PNG files."""

from __future__ import annotations

import argparse
from pathlib import Path

from .. import samples
from ..io import save_image
from . import COMMANDS, SubParsers


def register(sub: SubParsers) -> None:
    p = sub.add_parser(
        "samples",
        help=COMMANDS["samples"],
        description="Write the bundled, code-drawn 512x512 sample sketches as PNG files.",
    )
    p.add_argument("-o", "--out", required=True, help="output folder")
    p.add_argument("--list", action="store_true", help="only list the names and descriptions")
    p.add_argument("names", nargs="*", help="which samples (default: all)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    chosen = args.names or samples.names()
    if args.list:
        for n in chosen:
            print(f"{n:20s} {samples.describe_sample(n)}")
        return 0
    out = Path(args.out)
    for n in chosen:
        path = save_image(out / f"{n}.png", samples.load(n))
        print(path)
    return 0
