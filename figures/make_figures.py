"""Regenerate the figures in this folder from the library.

    .venv/bin/python figures/make_figures.py            # or: make figures

Every figure of the paper through one entry point, ``texsketch.figures.make_figures``
(fig_pipeline, fig_style_variants, fig_more_styles, fig_style_space, fig_our_results,
fig_comparison, fig_mean_rating_bars, tab_comparison, fig_ablations), each with a caption file ``<name>.txt`` stating what it was
made from, plus ``contact_sheet.png`` (every bundled sample, input + base / cel / watercolor,
the demo's contact sheet).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from texsketch import samples
from texsketch.errors import InputError
from texsketch.figures import FIGURES, make_figures
from texsketch.io import save_image
from texsketch.viz import contact_sheet, style_rows

HERE = Path(__file__).resolve().parent
STYLES = ("base", "cel", "watercolor")


def make_contact_sheet(out: Path, *, seed: int = 0, tile: int = 200) -> Path:
    """Write ``contact_sheet.png``: every bundled sample, input + base / cel / watercolor."""
    sketches = {n: samples.load(n) for n in samples.names()}
    rows = [[sk, *(r.image for r in res.values())]
            for _, sk, res in style_rows(sketches, STYLES, seed=seed)]
    return save_image(out, contact_sheet(rows, titles=["input", *STYLES], tile=tile))


def main(argv: list[str] | None = None) -> int:
    """Parse the command line, write the figures, print their paths; 2 on bad input."""
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("-o", "--out", default=str(HERE), help="output folder")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--sketches", help="folder of sketches for fig_our_results "
                    "(TU-Berlin, ImageNet-Sketch; default: the bundled samples)")
    ap.add_argument("--other", action="append", default=[], metavar="NAME=DIR",
                    help="another method's outputs for fig_comparison (repeatable)")
    ap.add_argument("--responses", help="study responses CSV (default: a like-paper "
                    "simulation, labelled SIMULATED)")
    ap.add_argument("--only", action="append", choices=[*FIGURES, "contact_sheet.png"],
                    help="write only these figures (repeatable)")
    args = ap.parse_args(argv)
    try:
        others = dict(o.split("=", 1) for o in args.other) if args.other else None
    except ValueError:
        print("make_figures: error: --other expects NAME=DIR", file=sys.stderr)
        return 2
    out = Path(args.out)
    only = args.only
    try:
        figs = [f for f in (only or FIGURES) if f != "contact_sheet.png"]
        done = make_figures(out, seed=args.seed, source=args.sketches, others=others,
                            responses=args.responses, only=figs) if figs else {}
    except InputError as e:
        print(f"make_figures: error: {e}", file=sys.stderr)
        return 2
    for p in done.values():
        print(p)
    if not only or "contact_sheet.png" in only:
        print(make_contact_sheet(out / "contact_sheet.png", seed=args.seed))
    return 0


if __name__ == "__main__":
    sys.exit(main())
