"""``texsketch others``: prepare SketchDeco's / ColorizeDiffusionXL's runs, collect outputs."""

from __future__ import annotations

import argparse
import inspect
from typing import Any

from ..others import OTHER_METHODS, OthersSettings, collect, prepare
from . import COMMANDS, SubParsers

EXAMPLES = """examples (docs/comparison.md):
  texsketch others prepare sketchdeco sketches/ -o gpu/sketchdeco   # then run gpu/sketchdeco/run.sh
  texsketch others collect gpu/sketchdeco -o out/sketchdeco
  texsketch others prepare cdxl sketches/ -o gpu/cdxl
  texsketch others collect gpu/cdxl -o out/cdxl \\
      --run checkpoints/texsketch/test/samples_cfg_scale_5.00
"""


def register(sub: SubParsers) -> None:
    p = sub.add_parser("others", help=COMMANDS["others"], epilog=EXAMPLES,
                       formatter_class=argparse.RawDescriptionHelpFormatter,
                       description="Other methods for fig:comparison: write their inputs and "
                       "commands (prepare), arrange their outputs as OUT/<sketch>.png "
                       "(collect), the layout notebook 05's OTHERS reads.")
    steps = p.add_subparsers(dest="step", metavar="STEP", required=True)
    a = steps.add_parser("prepare", help="write a method's inputs, run.sh and manifest.json")
    a.add_argument("method", choices=list(OTHER_METHODS))
    a.add_argument("sketches", metavar="SKETCHES", help="folder of sketch images")
    a.add_argument("-o", "--out", required=True, metavar="WORK", help="work folder to write")
    a.add_argument("--seed", type=int, default=argparse.SUPPRESS,
                   help="seed of our colours (masks, palettes, reference) and of the run "
                   f"(default: {inspect.signature(prepare).parameters['seed'].default})")
    a.add_argument("--reference", default=argparse.SUPPRESS, metavar="DIR",
                   help="cdxl: colour references named like the sketches (default: ours)")
    OthersSettings.add_arguments(a)
    a.set_defaults(func=run_prepare)
    c = steps.add_parser("collect", help="arrange a method's outputs as OUT/<sketch>.png")
    c.add_argument("work", metavar="WORK", help="the work folder of prepare, after the run")
    c.add_argument("-o", "--out", required=True, metavar="OUT", help="folder to write")
    c.add_argument("--run", default=argparse.SUPPRESS, metavar="DIR",
                   help="cdxl: its samples folder (checkpoints/NAME/test/samples_cfg_scale_GS)")
    c.set_defaults(func=run_collect)


def _given(args: argparse.Namespace, *names: str) -> dict[str, Any]:
    return {n: getattr(args, n) for n in names if hasattr(args, n)}


def run_prepare(args: argparse.Namespace) -> int:
    script = prepare(args.method, args.sketches, args.out,
                     **_given(args, "seed", "reference", *OthersSettings.names()))
    print(f"{script}: run it in a clone of {OTHER_METHODS[args.method][1]}; then "
          f"`texsketch others collect {args.out} -o OUT`")
    return 0


def run_collect(args: argparse.Namespace) -> int:
    r = collect(args.work, args.out, **_given(args, "run"))
    print(f"{args.out}: {len(r['written'])} {r['method']} output(s) arranged")
    if r["missing"]:
        print(f"{args.out}: no output for {', '.join(r['missing'])} (notebook 05 shows "
              "them as 'missing')")
    return 0
