"""Cost of the SAM back end's own work (automatic mask generation without model inference).

Runs the generator at 1024² on the tiny stand-in models of the tests (whose inference is
negligible and timed separately), and prints the decoder-call count per image, the time spent
in onnxruntime, and the generator's own time (grid, IoU/stability filters, mask upscaling,
boxes, NMS, clean-up, overlap resolution), per image and per mask that passed the IoU filter.

    PYTHONPATH=. python benchmarks/bench_sam.py [--repeat 3] [--points-per-side 32]

With ``--encoder E.onnx --decoder D.onnx [--image sketch.png]`` the same table is measured on
real exported models (the "infer" column is then the CPU time to expect; see docs/sam.md).
"""

from __future__ import annotations

import argparse
import pathlib
import sys
import time

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from texsketch.segmentation._sam import (  # noqa: E402
    SamConfig,
    generate_masks,
    load_sam_models,
    resolve_overlaps,
)
from texsketch.testing import make_decoder, make_encoder, scene  # noqa: E402


def square_scene():
    """The test scene on a 1024 × 1024 page (extra paper at the bottom)."""
    sc = scene(holes_and_islands=True)
    img = np.ones((1024, 1024), np.float32)
    img[:768] = sc.image
    return img, sc.shades


def run(label, img, models, cfg, repeat):
    best = None
    for _ in range(repeat):
        t0 = time.perf_counter()
        res = generate_masks(img, models, cfg)
        t1 = time.perf_counter()
        resolve_overlaps(res)
        t2 = time.perf_counter()
        s = dict(res.stats)
        s["seconds_overlaps"] = t2 - t1
        s["seconds_own"] = s["seconds_generator"] + s["seconds_overlaps"]
        s["wall"] = t2 - t0
        if best is None or s["seconds_own"] < best["seconds_own"]:
            best = s
    s = best
    per_mask = 1e3 * s["seconds_own"] / max(s["after_iou"], 1)
    print(
        f"{label:<34} {s['decoder_calls']:>6} {s['encoder_calls']:>4} "
        f"{s['predicted']:>6} {s['after_iou']:>6} {s['after_nms']:>4} {len_final(s):>4} "
        f"{s['seconds_encoder'] + s['seconds_decoder']:>8.2f} {s['seconds_own']:>8.2f} "
        f"{per_mask:>8.2f}"
    )
    return s


def len_final(s):
    return s["after_small_regions"]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3, help="best of N runs (default 3)")
    ap.add_argument("--points-per-side", type=int, default=32)
    ap.add_argument(
        "--threads",
        type=int,
        default=None,
        help="onnxruntime threads (default: 1 for the tiny models, all for real)",
    )
    ap.add_argument("--encoder", help="real exported SAM encoder (.onnx)")
    ap.add_argument("--decoder", help="real exported SAM decoder (.onnx)")
    ap.add_argument(
        "--image", help="sketch to segment with the real models (default: the test scene at 1024²)"
    )
    args = ap.parse_args(argv)

    img, shades = square_scene()
    if args.image:
        from PIL import Image

        img = np.asarray(Image.open(args.image).convert("L"), np.float32) / 255.0
    if args.encoder or args.decoder:
        static = load_sam_models(args.encoder, args.decoder, threads=args.threads)
        batched = static if static.decoder_batched else None
        what = "real models"
    else:
        threads = args.threads or 1
        static = load_sam_models(make_encoder(), make_decoder(shades), threads=threads)
        batched = load_sam_models(
            make_encoder(), make_decoder(shades, batched=True), threads=threads
        )
        what = "tiny models"
    pps = args.points_per_side
    h, w = img.shape
    print(f"image {h}×{w}, {pps}×{pps} grid, {what}, best of {args.repeat}; times in seconds")
    print(
        f"{'configuration':<34} {'dec':>6} {'enc':>4} {'masks':>6} {'>iou':>6} {'nms':>4} "
        f"{'kept':>4} {'infer':>8} {'own':>8} {'ms/mask':>8}"
    )
    label = "sam, batched decoder" if static.decoder_batched else "sam, official decoder (batch 1)"
    run(label, img, static, SamConfig(points_per_side=pps), args.repeat)
    if batched is not None and batched is not static:
        run(
            "sam, batched decoder (64/call)",
            img,
            batched,
            SamConfig(points_per_side=pps),
            args.repeat,
        )
    run(
        "drawings preset",
        img,
        static,
        SamConfig.from_preset("drawings", points_per_side=pps),
        args.repeat,
    )
    run(
        "sam + crop_n_layers=1 (÷2 points)",
        img,
        static,
        SamConfig(points_per_side=pps, crop_n_layers=1, crop_n_points_downscale_factor=2),
        args.repeat,
    )
    print(
        "dec/enc = model calls per image; masks = predicted (3 per prompt), >iou = passed the\n"
        "IoU filter (each is upscaled to full size), nms = after NMS, kept = final; infer =\n"
        "onnxruntime time (encoder + decoder); own = generator + overlap resolution;\n"
        "ms/mask = own time per mask that passed the IoU filter."
    )


if __name__ == "__main__":
    main()
