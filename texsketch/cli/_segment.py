"""``texsketch segment``: §3.1 segmentation to label maps and overlays."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import TYPE_CHECKING, Any

from .._checks import check_number
from ..segmentation import SAM_PRESETS, SEGMENTERS, SamConfig, SegmentSettings, segment
from . import COMMANDS, SubParsers
from ._common import default_help, for_each_input, library_default, load_later, user_options

if TYPE_CHECKING:  # the modules themselves for the checker; at run time loaded on first
    from .. import _options, io, viz  # use, so --help does not import every stage
else:
    _options, io, viz = load_later("_options", "io", "viz")

S = argparse.SUPPRESS
_S = SegmentSettings
#: The library's default back end.
SEGMENTER = library_default(segment, "method")


def add_segment_options(p: argparse.ArgumentParser) -> None:
    """Segmentation options shared by every command that segments."""
    g = p.add_argument_group("segmentation (§3.1)")
    g.add_argument("--segmenter", dest="method", default=S, choices=tuple(SEGMENTERS),
                   help=default_help("back end", SEGMENTER))
    _S.add_arguments(g, ["min_area"])
    g.add_argument("--keep-border", dest="drop_border", action="store_false", default=S,
                   help="keep regions touching the image border")
    _S.add_arguments(g, ["smooth_sigma"])
    g.add_argument("--max-side", dest="max_side", type=int, default=S,
                   help="downsample inputs so the longer side is at most this")
    g.add_argument("--sam-encoder", dest="encoder", default=S, help="SAM encoder .onnx")
    g.add_argument("--sam-decoder", dest="decoder", default=S, help="SAM decoder .onnx")
    g.add_argument("--sam-preset", dest="preset", default=S, choices=tuple(SAM_PRESETS),
                   help="SAM preset: SAM's settings or the line-art ones")
    g.add_argument("--sam-points-per-side", dest="points_per_side", type=int, default=S,
                   help=default_help("SAM point grid per side; half of it = 4x fewer decoder "
                                     "calls", SamConfig.points_per_side))
    g.add_argument("--sam-threads", dest="threads", type=int, default=S,
                   help="onnxruntime threads")


SEGMENT_OPTIONS = ("method", "min_area", "drop_border", "smooth_sigma", "encoder", "decoder",
                   "preset", "points_per_side", "threads")


def checked_segment_options(args: argparse.Namespace) -> tuple[dict[str, Any], dict[str, Any]]:
    """The segmentation and loading options the user set, checked once for the whole run.

    Returns ``(segment keyword arguments, load_sketch keyword arguments)``; a bad value
    raises before any input is read (and is reported once, not once per input).
    """
    seg = user_options(args, SEGMENT_OPTIONS)
    _options.check_segment_options(seg.get("method", SEGMENTER),
                          {k: v for k, v in seg.items() if k != "method"})
    load = user_options(args, ("max_side",))
    if "max_side" in load:
        check_number(load["max_side"], "max_side", lo=1, integer=True)
    return seg, load


def register(sub: SubParsers) -> None:
    p = sub.add_parser(
        "segment",
        help=COMMANDS["segment"],
        description="Segment sketches into closed regions (§3.1). Writes NAME_labels.png "
        "(16-bit label map, 0 = no region; NAME_labels.tif, 32-bit, when there are more "
        "than 65535 regions) and NAME_overlay.png for each input.",
    )
    p.add_argument("inputs", nargs="+", metavar="INPUT", help="sketch files or folders")
    p.add_argument("-o", "--out", required=True, help="output folder")
    add_segment_options(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    opts, load_opts = checked_segment_options(args)
    out = Path(args.out)

    def work(path: Path, name: str) -> None:
        sketch = io.load_sketch(path, **load_opts)
        regions = segment(sketch, **opts)
        labels = io.save_labels(out / f"{name}_labels.png", regions.labels)
        io.save_image(out / f"{name}_overlay.png", viz.region_overlay(regions, sketch))
        print(f"{path}: {len(regions)} regions -> {labels}, {out / name}_overlay.png")

    def outputs(name: str) -> list[Path]:
        return [out / f"{name}_labels.png", out / f"{name}_labels.tif",
                out / f"{name}_overlay.png"]

    return for_each_input(args.inputs, "segment", work, out=out, outputs=outputs)
