"""``texsketch demo``: the main job on the bundled samples (what ``make demo`` runs)."""

from __future__ import annotations

import argparse
from pathlib import Path

from .. import samples
from ..io import save_image
from ..viz import contact_sheet, style_rows
from . import COMMANDS, SubParsers
from ._common import default_help, library_default, progress

#: The styles and the output folder of ``texsketch demo`` (and ``make demo``).
DEMO_STYLES = ("base", "cel", "watercolor")
DEMO_OUT = "out/demo"


def register(sub: SubParsers) -> None:
    p = sub.add_parser("demo", help=COMMANDS["demo"],
                       description="Colorize every bundled sample sketch in the "
                       f"{', '.join(DEMO_STYLES)} styles and write a contact sheet (input + "
                       "styles per row).")
    p.add_argument("-o", "--out", default=DEMO_OUT,
                   help=default_help("output folder", DEMO_OUT))
    p.add_argument("--seed", type=int, default=library_default(style_rows, "seed"),
                   help=default_help("random seed", library_default(style_rows, "seed")))
    p.add_argument("--styles", default=",".join(DEMO_STYLES),
                   help=default_help("comma-separated styles", DEMO_STYLES))
    p.add_argument("names", nargs="*", help="which samples (default: all)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    out = Path(args.out)
    styles = [s for s in args.styles.split(",") if s]
    names = args.names or samples.names()
    rows = []
    todo = style_rows({n: samples.load(n) for n in names}, styles, seed=args.seed)
    for name, sketch, results in progress(todo, label="demo", total=len(names)):
        save_image(out / "input" / f"{name}.png", sketch)
        for st, res in results.items():
            save_image(out / str(st) / f"{name}.png", res.image)
        rows.append([sketch, *(r.image for r in results.values())])
        print(f"{name:20s} {len(res.regions):3d} regions")
    sheet = save_image(out / "contact_sheet.png",
                       contact_sheet(rows, titles=["input", *styles], tile=256))
    print(f"results: {out.resolve()}/{{{','.join(styles)}}}/*.png")
    print(f"contact sheet: {sheet.resolve()}")
    return 0
