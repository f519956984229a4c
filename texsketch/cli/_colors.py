"""``texsketch colors``: §3.2 color plans, printed as a table."""

from __future__ import annotations

import argparse
import os
import shutil
import sys
from typing import Any, TextIO

import numpy as np

from .._options import check_plan_options
from ..color import (
    AUTO,
    DEFAULT_METHOD,
    METHOD_OPTIONS,
    format_plan,
    note_category_hint,
    parse_colors_option,
    plan_colors,
    resolve_category,
)
from ..color.vlm import default_cache_dir
from ..errors import InputError
from ..io import load_sketch, output_set, protect, read_labels, save_image, write_text
from ..seeds import input_key
from ..segmentation import Regions, segment
from ..settings import HeuristicSettings, SemanticSettings, VlmSettings
from . import COMMANDS, SubParsers
from ._common import default_help, library_default, user_options
from ._segment import add_segment_options, checked_segment_options

S = argparse.SUPPRESS

#: Heuristic planner options the command exposes (dest names = library keywords).
PLAN_OPTIONS = ("category", "knowledge", "scheme", "contrast", "base_url", "model", "timeout",
                "run_timeout", "cache_dir")


def add_color_options(p: argparse.ArgumentParser) -> None:
    """Color-planning options shared by the commands that plan colors (§3.2)."""
    g = p.add_argument_group("colors (§3.2)")
    g.add_argument(
        "--colors", default=DEFAULT_METHOD, metavar="SPEC",
        help=default_help("semantic | heuristic | vlm | palette:FILE | reference:IMAGE | "
                          "user:FILE | scribble:IMAGE", DEFAULT_METHOD),
    )
    g.add_argument("--category", default=S, metavar="NAME",
                   help=default_help("what the sketch shows, e.g. cat (semantic: a category "
                                     "of the knowledge base, synonyms and plurals too; "
                                     "heuristic: a colour word); "
                                     f"{AUTO}: from the file name or its folder (cat_face.png "
                                     "-> cat; heuristic: strawberry_simple.png -> "
                                     "strawberry), none if it names nothing known", AUTO))
    SemanticSettings.add_arguments(g, ["knowledge"], extra={"knowledge": {"metavar": "FILE"}})
    g.add_argument("--scheme", default=S, metavar="NAME",
                   help="force a palette (heuristic): analogous, complementary, "
                   "split-complementary, triadic, tetradic, curated or curated:NAME")
    HeuristicSettings.add_arguments(g, ["contrast"], extra={"contrast": {"metavar": "DE00"}})
    g.add_argument("--vlm-url", dest="base_url", default=S, metavar="URL",
                   help="OpenAI-compatible endpoint (default: $TEXSKETCH_VLM_BASE_URL)")
    g.add_argument("--vlm-model", dest="model", default=S, metavar="NAME",
                   help="model name (default: $TEXSKETCH_VLM_MODEL)")
    VlmSettings.add_arguments(g, ["timeout", "run_timeout"],
                              extra={n: {"metavar": "SEC"} for n in ("timeout", "run_timeout")})
    g.add_argument("--vlm-cache", dest="cache_dir", default=S, metavar="DIR",
                   help=default_help("VLM answer cache ($TEXSKETCH_CACHE_DIR/vlm when set)",
                                     default_cache_dir()))


def plan_kwargs(args: argparse.Namespace) -> dict[str, Any]:
    """``plan_colors`` keyword arguments from the parsed options."""
    kw = parse_colors_option(args.colors)
    allowed = METHOD_OPTIONS[kw["method"]]
    flags = {"category": "--category", "knowledge": "--knowledge", "scheme": "--scheme",
             "contrast": "--contrast",
             "base_url": "--vlm-url", "model": "--vlm-model", "timeout": "--vlm-timeout",
             "run_timeout": "--vlm-run-timeout",
             "cache_dir": "--vlm-cache"}
    for name, value in user_options(args, PLAN_OPTIONS).items():
        if name == "category" and value == "auto" and name not in allowed:
            continue  # auto means "a hint if the planner takes one"
        if name not in allowed:
            raise InputError(f"{flags[name]}: not used by --colors {args.colors}")
        kw[name] = value
    if "seed" in args:
        kw["seed"] = args.seed
    check_plan_options(kw)  # once for the run, not once per input
    return kw


def register(sub: SubParsers) -> None:
    p = sub.add_parser(
        "colors",
        help=COMMANDS["colors"],
        description="Segment a sketch (§3.1), plan a base color for every region (§3.2) and "
        "print the plan: region, identified object, HSL, hex, a swatch on terminals that "
        "show 24-bit color, source and rationale.",
        epilog="examples:\n"
        "  texsketch colors sketch.png --seed 3\n"
        "  texsketch colors sketch.png --category cat\n"
        "  texsketch colors sketch.png --category cat --knowledge my_categories.toml\n"
        "  texsketch colors sketch.png --colors reference:photo.jpg\n"
        "  texsketch colors sketch.png --colors vlm --vlm-url http://localhost:8000/v1 "
        "--vlm-model Qwen/Qwen2.5-VL-7B-Instruct\n",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("input", metavar="INPUT", help="sketch image")
    p.add_argument("--seed", type=int, default=S,
                   help=default_help("random seed", library_default(plan_colors, "seed")))
    p.add_argument("--labels", default=None, metavar="FILE",
                   help="use this label map (texsketch segment's NAME_labels.png, or .npy) "
                   "instead of segmenting")
    p.add_argument("--json", dest="json_out", default=None, metavar="FILE",
                   help="also write the plan as JSON ('-' = stdout instead of the table)")
    p.add_argument("--flat", default=None, metavar="PNG",
                   help="also write the flat-colored sketch (regions in their base colors, "
                   "lines on top)")
    p.add_argument("--swatch", choices=("auto", "always", "never"), default="auto",
                   help="color swatch column (auto: when stdout is a color terminal)")
    add_color_options(p)
    add_segment_options(p)
    p.set_defaults(func=run)


def _use_swatch(mode: str, stream: TextIO) -> bool:
    if mode != "auto":
        return mode == "always"
    if os.environ.get("NO_COLOR") or not stream.isatty():
        return False
    term = os.environ.get("TERM", "")
    return os.environ.get("COLORTERM", "") in ("truecolor", "24bit") or "direct" in term


def run(args: argparse.Namespace) -> int:
    kw = plan_kwargs(args)
    seg_opts, load_opts = checked_segment_options(args)
    for flag, target in (("--json", args.json_out), ("--flat", args.flat)):
        if target and target != "-" and (target.endswith(("/", os.sep)) or os.path.isdir(target)):
            raise InputError(f"{flag} {target}: is a folder; expected a file name")
    sketch = load_sketch(args.input, **load_opts)
    if args.labels:
        labels = read_labels(args.labels, name="--labels")
        if labels.shape != sketch.shape:
            raise InputError(
                f"--labels: label map {labels.shape} does not match the sketch {sketch.shape}"
            )
        regions = Regions.from_labels(labels, method="file")
    else:
        regions = segment(sketch, **seg_opts)
    if len(regions) == 0:
        print(f"texsketch colors: {args.input}: no closed region", file=sys.stderr)
        return 1
    kw, hint = resolve_category(kw, input_key(args.input))
    plan = note_category_hint(plan_colors(sketch, regions, **kw), hint)
    if args.json_out == "-":
        print(plan.to_json())
        return 0
    with protect([args.input] + ([args.labels] if args.labels else [])), output_set():
        if args.json_out:
            write_text(args.json_out, plan.to_json() + "\n")
        if args.flat:
            flat = plan.flat_image(regions.labels) * sketch[..., None]
            save_image(args.flat, np.clip(np.rint(flat * 255), 0, 255).astype(np.uint8))
    tty = sys.stdout.isatty()
    width = shutil.get_terminal_size().columns if tty else None
    print(format_plan(plan, swatch=_use_swatch(args.swatch, sys.stdout), width=width))
    fell = sum(c.source == "fallback" for c in plan)
    if fell:
        print(f"texsketch colors: {fell} region(s) fell back to the offline planner",
              file=sys.stderr)
    return 0
