"""``texsketch evaluate``: automatic metrics of colorized outputs (any method's)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from .. import metrics
from ..errors import InputError
from ..io import IMAGE_EXTS, load_sketch, prepare_folder
from ..metrics import load_output
from ..segmentation import segment
from . import COMMANDS, SubParsers
from ._common import default_help, for_each_input, iter_inputs, library_default
from ._segment import add_segment_options, checked_segment_options

S = argparse.SUPPRESS

LAYOUT = """layout: INPUTS is a folder of sketches (or sketch files). Each OUTPUTS folder is one
method; an output is paired with the input of the same file stem (house.png -> house.png,
any image format). Sub-folders of an OUTPUTS folder are that method's styles, e.g. the demo's
out/demo/{base,cel,watercolor}/; images directly in it are the style "-". Files without a
matching input are ignored, and so is a folder none of whose images is named like an input
(e.g. the demo's contact sheet) or one that holds the input sketches themselves (the demo's
out/demo/input/); what is skipped is said, with the reason. An output of another size is
resized to the input's.

writes (under -o): per_image.csv (one row per method x style x image with every metric),
summary.csv (per method x style x metric: n, mean and a 95% bootstrap CI over images),
pairs.csv (every two method/style: per metric the mean paired difference A - B over the
images both have, its 95% paired-bootstrap CI, a Wilcoxon signed-rank test and its p-value
Holm-corrected across the metrics) and diversity.csv (style diversity per method x image
when a method has >= 2 styles).

examples:
  texsketch demo -o out/demo
  texsketch samples -o sketches/
  texsketch evaluate sketches/ out/demo -o out/eval
  texsketch evaluate sketches/ out/sketchdeco out/cdxl out/demo \\
      --method SketchDeco --method ColorizeDiffusionXL --method Ours -o out/eval
"""


def register(sub: SubParsers) -> None:
    p = sub.add_parser(
        "evaluate",
        help=COMMANDS["evaluate"],
        description="Measure colorized outputs against their input sketches with the "
        "automatic proxies of the user study's criteria (texsketch.metrics, validated on "
        "graded degradations: docs/metrics.md): line fidelity, bleeding, blotches, colour "
        "noise, white holes, coverage, colourfulness (Hasler-Süsstrunk M3), adjacent-region "
        "CIEDE2000 contrast, texture energy and style diversity. Regions are those of the "
        "input sketch, so any method's outputs can be measured.",
        epilog=LAYOUT,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("inputs", metavar="INPUTS", help="folder of input sketches (or one sketch)")
    p.add_argument("outputs", nargs="+", metavar="OUTPUTS", help="one folder per method")
    p.add_argument("--method", dest="methods", action="append", default=None, metavar="NAME",
                   help="name of each OUTPUTS folder, in order (default: the folder's name)")
    p.add_argument("-o", "--out", required=True, help="folder for the CSV files")
    p.add_argument("--seed", type=int, default=library_default(metrics.summarize, "seed"),
                   help=default_help("seed of the bootstrap",
                                     library_default(metrics.summarize, "seed")))
    add_segment_options(p)
    p.set_defaults(func=run)


def output_sets(folder: str | Path, method: str) -> dict[tuple[str, str], dict[str, Path]]:
    """``{(method, style): {stem: path}}`` of one method's OUTPUTS folder (see LAYOUT)."""
    root = Path(folder)
    if not root.is_dir():
        raise InputError(f"{root}: not a folder (OUTPUTS are folders of images, one per method)")

    def images(d: Path) -> dict[str, Path]:
        found: dict[str, Path] = {}
        for q in sorted(d.iterdir()):
            if q.is_file() and q.suffix.lower() in IMAGE_EXTS:
                if q.stem in found:  # which one is the output? never guess
                    raise InputError(f"{d}: two outputs for {q.stem!r} ({found[q.stem].name}, "
                                     f"{q.name}); keep one")
                found[q.stem] = q
        return found

    sets = {}
    top = images(root)
    if top:
        sets[(method, "-")] = top
    for d in sorted(q for q in root.iterdir() if q.is_dir()):
        found = images(d)
        if found:
            sets[(method, d.name)] = found
    if not sets:
        raise InputError(f"{root}: holds no images (nor sub-folders of images)")
    return sets


def _same_as_inputs(found: dict[str, Path], inputs: dict[str, Path], probe: int = 3) -> bool:
    """Whether a folder's images are the input sketches themselves (first ``probe``)."""
    for stem in sorted(found)[:probe]:
        try:
            a, b = load_sketch(found[stem]), load_sketch(inputs[stem])
        except InputError:
            return False
        if a.shape != b.shape or float(np.abs(a - b).mean()) > 1.5 / 255:
            return False
    return True


def usable_sets(sets: dict[tuple[str, str], dict[str, Path]], inputs: dict[str, Path]
                ) -> tuple[dict[tuple[str, str], dict[str, Path]], list[str]]:
    """The OUTPUTS sets to measure and a reason for every set left out (see LAYOUT)."""
    keep, skipped = {}, []
    in_dirs = {p.parent.resolve() for p in inputs.values()}
    for key, found in sets.items():
        folder = next(iter(found.values())).parent
        matched = {k: v for k, v in found.items() if k in inputs}
        if folder.resolve() in in_dirs:
            skipped.append(f"{folder}: is the INPUTS folder")
        elif not matched:
            skipped.append(f"{folder}: none of its {len(found)} image(s) is named like an "
                           "input")
        elif _same_as_inputs(matched, inputs):
            skipped.append(f"{folder}: holds the input sketches themselves, not outputs")
        else:
            keep[key] = matched
    return keep, skipped


def run(args: argparse.Namespace) -> int:
    out = prepare_folder(args.out)  # first: one line for a file in the way or /proc/x
    names = args.methods or [Path(o).name for o in args.outputs]
    if len(names) != len(args.outputs):
        raise InputError(f"--method: {len(names)} name(s) for {len(args.outputs)} OUTPUTS "
                         "folder(s); give one --method per folder, in order")
    if len(set(names)) != len(names):
        raise InputError(f"--method: names must differ, got {', '.join(names)}")
    sets = {}
    for folder, name in zip(args.outputs, names, strict=True):
        sets.update(output_sets(folder, name))
    inputs = {p.stem: p for p in iter_inputs([args.inputs], [])}
    sets, skipped = usable_sets(sets, inputs)
    for msg in skipped:
        print(f"texsketch evaluate: skipped {msg}", file=sys.stderr)
    if not sets:
        raise InputError("no OUTPUTS folder holds images named like the inputs "
                         "(see texsketch evaluate -h)")
    seg_opts, _ = checked_segment_options(args)
    rows, diversity, missing = [], [], {k: 0 for k in sets}

    def work(path: Path, name: str) -> None:
        stem = Path(path).stem
        mine = {k: v[stem] for k, v in sets.items() if stem in v}
        for k in sets:
            missing[k] += k not in mine
        if not mine:
            return
        sketch = load_sketch(path)
        regions = segment(sketch, **seg_opts)
        per_method: dict[str, dict[str, np.ndarray]] = {}
        for (method, style), p in mine.items():
            img = load_output(p, shape=sketch.shape)
            m = metrics.evaluate(sketch, img, regions)
            rows.append({"method": method, "style": style, "image": stem, **m})
            per_method.setdefault(method, {})[style] = img
        for method, imgs in per_method.items():
            if len(imgs) >= 2:
                d = metrics.style_diversity(imgs, sketch=sketch, regions=regions)
                diversity.append({"method": method, "image": stem, "styles": len(imgs),
                                  "style_diversity": d})
        print(f"{path}: {len(regions)} regions, {len(mine)} output(s) measured")

    code = for_each_input([args.inputs], "evaluate", work)
    for (method, style), n in missing.items():
        if n:
            print(f"texsketch evaluate: {method}/{style}: no output for {n} input(s)",
                  file=sys.stderr)
    if not rows:
        raise InputError("no output matched an input by file stem (see texsketch evaluate -h)")
    metrics.write_csv(out / "per_image.csv", rows, ["method", "style", "image", *metrics.METRICS])
    summary = metrics.summarize(rows, by=("method", "style"), seed=args.seed)
    if diversity:
        summary += [{**r, "style": "*"} for r in metrics.summarize(
            diversity, by=("method",), metrics=["style_diversity"], seed=args.seed)]
        metrics.write_csv(out / "diversity.csv", diversity,
                  ["method", "image", "styles", "style_diversity"])
    metrics.write_csv(out / "summary.csv", summary,
              ["method", "style", "metric", "n", "mean", "lo", "hi"])
    pairs = metrics.compare_pairs(rows, by=("method", "style"), seed=args.seed)
    if pairs:
        metrics.write_csv(out / "pairs.csv", pairs, metrics.PAIR_COLUMNS)
    print(metrics.summary_table(summary))
    print(f"-> {out / 'per_image.csv'}, {out / 'summary.csv'}"
          + (f", {out / 'pairs.csv'}" if pairs else "")
          + (f", {out / 'diversity.csv'}" if diversity else ""))
    return code
