"""``texsketch colorize``: Algorithm 1 end to end on many inputs."""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

from .._checks import add_argument
from .._options import check_run_options
from ..io import load_sketch, save_image, save_labels, write_text
from ..pipeline import PipelineSettings, Result, colorize
from ..render import blender_command
from ..seeds import input_key
from ..styles import Style, load_style
from . import COMMANDS, SubParsers
from ._colors import add_color_options, plan_kwargs
from ._common import default_help, for_each_input, library_default, user_options
from ._describe import FIELD_PNGS
from ._segment import add_segment_options, checked_segment_options

S = argparse.SUPPRESS


def register(sub: SubParsers) -> None:
    p = sub.add_parser(
        "colorize",
        help=COMMANDS["colorize"],
        description="Colorize sketches with a procedural style. Writes NAME.png per input "
        "(and NAME_{labels,flat,fields}.* plus NAME.json with --save-intermediates). "
        "A bad input is reported and skipped; the exit code is 2 if any failed.",
    )
    p.add_argument("inputs", nargs="+", metavar="INPUT", help="sketch files or folders")
    p.add_argument("-o", "--out", required=True, help="output folder")
    p.add_argument("--style", default=S, help=default_help(
        "preset name or .toml file", PipelineSettings().style.name))
    p.add_argument("--seed", type=int, default=S,
                   help=default_help("random seed", library_default(colorize, "seed")))
    PipelineSettings.add_arguments(p, ["renderer"])
    p.add_argument("--save-intermediates", action="store_true",
                   help="also write labels, flat colours, fields and a JSON record")
    add_color_options(p)
    add_segment_options(p)
    add_style_options(p)
    p.set_defaults(func=run)


#: Style parameters that are not options (the preset's name and description).
_NOT_OPTIONS = ("name", "description")


def add_style_options(p: argparse.ArgumentParser, which: str = "the --style preset's") -> None:
    """One option per style parameter, derived from its declaration (``--stroke-length``).

    Each changes ``which`` value; the §3.3 ``[describe]`` settings take their own flags
    (``--sigma``), as in ``texsketch describe``.
    """
    g = p.add_argument_group(f"style parameters (§3.3-3.5): change {which} "
                             "(docs/style_parameters.md)")
    for name, f in Style.flat_fields().items():
        if name not in _NOT_OPTIONS:
            shown = {} if f.metadata.get("choices") else {"metavar": f.name.upper()}
            add_argument(g, f, dest=f"style.{name}", default="the style's", **shown)


def style_options(args: argparse.Namespace) -> dict[str, Any]:
    """The style parameters set on the command line, by their flat names."""
    return {name: getattr(args, f"style.{name}") for name in Style.flat_fields()
            if hasattr(args, f"style.{name}")}


def save_result(result: Result, out: Path, name: str, *, intermediates: bool) -> None:
    """Write a Result's image (and optionally its intermediates) under ``out/name``."""
    save_image(out / f"{name}.png", result.image)
    if not intermediates:
        return
    save_labels(out / f"{name}_labels.png", result.regions.labels)
    save_image(out / f"{name}_flat.png", result.flat)
    for key, arr in result.fields.to_uint8().items():
        save_image(out / f"{name}_field_{key}.png", arr)
    record = {"plan": result.plan.to_dict(), "timings": result.timings,
              "provenance": result.provenance}
    write_text(out / f"{name}.json", json.dumps(record, indent=2, default=str))


def run(args: argparse.Namespace) -> int:
    opts = user_options(args, ("style", "seed", "renderer"))
    colors = plan_kwargs(args)
    colors.pop("seed", None)  # colorize derives the colour seed from --seed
    opts["colors"] = colors
    seg, load = checked_segment_options(args)
    if "method" in seg:
        opts["segmenter"] = seg.pop("method")
    opts.update(seg)
    out = Path(args.out)
    # every setting is checked once for the run, naming the option or the style file
    changes = style_options(args)
    style = load_style(opts.get("style", PipelineSettings().style), **changes)
    if "style" in opts or changes:
        opts["style"] = style
    check_run_options(segmenter=opts.get("segmenter", PipelineSettings.segmenter),
                      colors=colors, styles=[style],
                      seed=opts.get("seed", library_default(colorize, "seed")), overrides=seg)
    if opts.get("renderer") == "blender":
        blender_command()  # no Blender: one line saying how to get it

    def work(path: Path, name: str) -> None:
        # the input's seed and name hint come from its path, also when it is loaded here
        sketch = load_sketch(path, **load) if load else path
        result = colorize(sketch, input_id=input_key(path), **opts)
        save_result(result, out, name, intermediates=args.save_intermediates)
        print(f"{path} -> {out / name}.png ({len(result.regions)} regions, "
              f"{result.timings['total']:.2f} s)")

    def outputs(name: str) -> list[Path]:
        files = [out / f"{name}.png"]
        if args.save_intermediates:
            files += [out / f"{name}_{k}" for k in ("labels.png", "labels.tif", "flat.png")]
            files += [out / f"{name}_field_{k}.png" for k in FIELD_PNGS] + [out / f"{name}.json"]
        return files

    return for_each_input(args.inputs, "colorize", work, out=out, outputs=outputs)
