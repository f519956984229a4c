"""``texsketch describe``: the §3.3 descriptor fields of sketches, as PNGs and an .npz."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from ..geometry import DescribeSettings, Fields, describe
from ..io import atomic_path, load_sketch, save_image
from ..seeds import check_seed
from ..segmentation import segment
from . import COMMANDS, SubParsers
from ._common import default_help, for_each_input, library_default, user_options
from ._segment import add_segment_options, checked_segment_options

S = argparse.SUPPRESS
_D = DescribeSettings


FIELD_PNGS = ("dist", "dist_global", "dist_interior", "curv", "shadow", "dir")


def register(sub: SubParsers) -> None:
    p = sub.add_parser(
        "describe",
        help=COMMANDS["describe"],
        description="Segment each sketch (§3.1) and compute its geometric descriptor fields "
        "(§3.3). Writes NAME_<field>.png for dist, dist_global, dist_interior, curv, shadow "
        "(round(v·255)) and dir (M_dir = round((φ+π)/2π·255)), and NAME_fields.npz with "
        "every field as float32 (and distance, nearest, labels, light_angle, params).",
    )
    p.add_argument("inputs", nargs="+", metavar="INPUT", help="sketch files or folders")
    p.add_argument("-o", "--out", required=True, help="output folder")
    g = p.add_argument_group("descriptor fields (§3.3)")
    g.add_argument("--seed", type=int, default=S,
                   help=default_help("seed of the light angle", library_default(describe, "seed")))
    _D.add_arguments(g)  # every setting, derived from its declaration
    add_segment_options(p)
    p.set_defaults(func=run)


def save_fields(fields: Fields, labels: np.ndarray, out: Path, name: str) -> None:
    """Write ``NAME_<field>.png`` (8-bit encodings) and ``NAME_fields.npz`` under ``out``."""
    for key, arr in fields.to_uint8().items():
        save_image(out / f"{name}_{key}.png", arr)
    arrays = {k: getattr(fields, k) for k in (
        "dist", "dist_global", "dist_interior", "distance", "curv", "shadow", "dir", "nearest")}
    with atomic_path(out / f"{name}_fields.npz") as tmp:
        np.savez_compressed(tmp, **arrays, labels=labels,
                            light_angle=np.float64(fields.light_angle),
                            params=np.array(json.dumps(fields.params, default=str)))


def run(args: argparse.Namespace) -> int:
    seg_opts, load_opts = checked_segment_options(args)
    desc_opts = _D.options_from(args)
    # checked once here, not once per input
    DescribeSettings.from_options(**desc_opts)
    desc_opts |= user_options(args, ("seed",))
    if "seed" in desc_opts:
        check_seed(desc_opts["seed"])
    out = Path(args.out)

    def work(path: Path, name: str) -> None:
        regions = segment(load_sketch(path, **load_opts), **seg_opts)
        fields = describe(regions, **desc_opts)
        save_fields(fields, regions.labels, out, name)
        print(f"{path}: {len(regions)} regions, light α = {fields.light_angle:.3f} rad -> "
              f"{out / name}_{{{','.join(FIELD_PNGS)}}}.png, {name}_fields.npz")

    def outputs(name: str) -> list[Path]:
        return [out / f"{name}_{k}.png" for k in FIELD_PNGS] + [out / f"{name}_fields.npz"]

    return for_each_input(args.inputs, "describe", work, out=out, outputs=outputs)
