"""``texsketch describe``: the §3.3 descriptor fields of sketches, as PNGs and an .npz."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from .._checks import check_seed
from ..geometry import Fields, describe
from ..geometry._nearest import JFA_PASSES, METHODS
from ..geometry._settings import KMEANS, DescribeSettings
from ..io import atomic_path, load_sketch, save_image
from ..segmentation import segment
from . import COMMANDS, SubParsers
from ._common import default_help, for_each_input, library_default, user_options
from ._segment import add_segment_options, checked_segment_options

S = argparse.SUPPRESS
_D = DescribeSettings

#: describe() keyword arguments the command passes on when the user sets them.
DESCRIBE_OPTIONS = ("seed", "light_angle", "sigma", "gamma", "ring_radius", "pca_radius",
                    "passes", "blur", "span_radius", "d_max", "curv_fallback", "curv_smooth",
                    "kmeans")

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
    g.add_argument("--light-angle", dest="light_angle", type=float, default=S,
                   help=_D.help("light_angle", "light angle α, radians; None = from the seed"))
    g.add_argument("--sigma", type=float, default=S, help=_D.help("sigma", "falloff σ, px"))
    g.add_argument("--gamma", type=float, default=S, help=_D.help("gamma", "distance contrast γ"))
    g.add_argument("--ring-radius", dest="ring_radius", type=float, default=S,
                   help=_D.help("ring_radius", "ring radius R of the curvature, px"))
    g.add_argument("--pca-radius", dest="pca_radius", type=float, default=S,
                   help=_D.help("pca_radius", "PCA radius, px; None = the ring radius"))
    g.add_argument("--nearest", dest="describe_method", default=S, choices=METHODS,
                   help=_D.help("method", "nearest-boundary back end (edt: exact)"))
    g.add_argument("--passes", default=S, choices=tuple(JFA_PASSES),
                   help=_D.help("passes", "JFA pass schedule"))
    g.add_argument("--blur", type=int, default=S, help=_D.help("blur", "box blur side, odd px"))
    g.add_argument("--span-radius", dest="span_radius", type=float, default=S,
                   help=_D.help("span_radius", "pooling radius of L_e, px; 0 = off"))
    g.add_argument("--d-max", dest="d_max", type=float, default=S,
                   help=_D.help("d_max", "normaliser of M_global, px; None = the canvas diagonal"))
    g.add_argument("--curv-fallback", dest="curv_fallback", type=float, default=S,
                   help=_D.help("curv_fallback", "curvature where the ring meets < 2 branches"))
    g.add_argument("--curv-smooth", dest="curv_smooth", type=float, default=S,
                   help=_D.help("curv_smooth", "curvature mean radius along the contour, px"))
    g.add_argument("--kmeans", default=S, choices=KMEANS,
                   help=_D.help("kmeans", "k-means back end of the ring intersection"))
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
    desc_opts = user_options(args, DESCRIBE_OPTIONS)
    if hasattr(args, "describe_method"):
        desc_opts["method"] = args.describe_method
    # checked once here, not once per input
    DescribeSettings.from_options(**{k: v for k, v in desc_opts.items() if k != "seed"})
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
