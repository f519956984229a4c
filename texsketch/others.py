"""Other methods' runs for ``fig:comparison``: their inputs prepared, their outputs arranged.

The toolkit does not run SketchDeco [1]_ or ColorizeDiffusionXL [2]_ (both need a GPU
and their own environments); ``docs/comparison.md`` gives their public repositories and
commands. This module does the two steps around a run on the GPU machine:

- :func:`prepare` writes a work folder with the method's inputs for every sketch, the
  commands that run it (``run.sh``) and a ``manifest.json`` (names, padding, order);
- :func:`collect` reads the method's output folder back and writes one
  ``<name>.png`` per sketch, the layout notebook 05 (``OTHERS``), ``fig_comparison``,
  ``texsketch evaluate`` and ``study design`` read (outputs named like their inputs).

Both methods take a square image (SketchDeco 512 x 512, ColorizeDiffusionXL 1024 x 1024),
so every sketch is padded with paper white to a square first; :func:`collect` crops the
padding off again.

SketchDeco colours regions of interest, each a binary mask with a palette file: they are
made from our own segmentation and colour plan (one mask per planned colour, the largest
``max_rois``), so both methods get the same regions and colours. ColorizeDiffusionXL is
reference-based; the reference is a folder of colour images named like the sketches
(default: our own outputs, made here), since the paper does not say which it used.

References
----------
.. [1] C. Utintu and Y.-Z. Song, "SketchDeco: Training-Free Latent Composition for Precise
   Sketch Colourisation", https://github.com/CHAITron/sketchdeco-code
.. [2] D. Yan et al., "ColorizeDiffusion XL",
   https://github.com/tellurion-kanata/ColorizeDiffusionXL
"""

from __future__ import annotations

import glob
import json
import os
import re
import shlex
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import cv2
import numpy as np
from numpy.typing import NDArray

from ._checks import Settings, setting
from .errors import InputError
from .io import IMAGE_EXTS, save_image, write_text
from .metrics import load_output
from .pipeline import colorize
from .seeds import check_seed

__all__ = ["OTHER_METHODS", "OthersSettings", "prepare", "collect"]

#: method -> (square side its inputs take, its repository).
OTHER_METHODS = {
    "sketchdeco": (512, "https://github.com/CHAITron/sketchdeco-code"),
    "cdxl": (1024, "https://github.com/tellurion-kanata/ColorizeDiffusionXL"),
}

_MANIFEST = "manifest.json"


@dataclass(frozen=True)
class OthersSettings(Settings):
    """How :func:`prepare` sets up another method's run."""

    where = "prepare"

    max_rois: int = setting(4, 1, 32, "SketchDeco: regions of interest per sketch, the "
                            "largest planned colours (one diffusion pass each)")
    tau: float = setting(0.4, 0.0, 1.0, "SketchDeco's --tau: colour harmonisation (0) vs "
                         "faithfulness to the masks (1); its README's value")


_O = OthersSettings


def _method(method: str) -> str:
    if method not in OTHER_METHODS:
        raise InputError(f"method: expected one of {', '.join(OTHER_METHODS)}, got {method!r}")
    return method


def _sketch_files(sketches: str | Path) -> dict[str, Path]:
    root = Path(sketches)
    if not root.is_dir():
        raise InputError(f"{root}: not a folder of sketches")
    files = sorted(p for p in root.iterdir() if p.is_file() and p.suffix.lower() in IMAGE_EXTS)
    if not files:
        raise InputError(f"{root}: holds no sketch images")
    named: dict[str, Path] = {}
    for p in files:
        if p.stem in named:
            raise InputError(f"{root}: two sketches named {p.stem!r} ({named[p.stem].name}, "
                             f"{p.name})")
        named[p.stem] = p
    return named


def _square(img: NDArray[Any], side: int, fill: float) -> tuple[NDArray[Any], list[int]]:
    """``img`` scaled to fit ``side`` and padded to ``side`` x ``side``; its box there."""
    h, w = img.shape[:2]
    s = side / max(h, w)
    nh, nw = max(1, round(h * s)), max(1, round(w * s))
    interp = cv2.INTER_AREA if s < 1 else cv2.INTER_CUBIC
    small = cv2.resize(np.ascontiguousarray(img), (nw, nh), interpolation=interp)
    out = np.full((side, side, *img.shape[2:]), fill, img.dtype)
    y0, x0 = (side - nh) // 2, (side - nw) // 2
    out[y0:y0 + nh, x0:x0 + nw] = small
    return out, [y0, x0, nh, nw]


def _u8(gray01: NDArray[Any]) -> NDArray[np.uint8]:
    return np.clip(np.round(np.asarray(gray01) * 255), 0, 255).astype(np.uint8)


def prepare(method: str, sketches: str | Path, out: str | Path, *, seed: int = 0,
            max_rois: int = _O.max_rois, reference: str | Path | None = None,
            tau: float = _O.tau) -> Path:
    """Write ``method``'s inputs for every sketch, its commands and a manifest.

    Parameters
    ----------
    method : {"sketchdeco", "cdxl"}
        The method.
    sketches : str or path-like
        A folder of sketch images (names = the output names).
    out : str or path-like
        The work folder to write (copy it to the GPU machine, next to the method's clone).
    seed : int, optional
        The seed of our colorization (SketchDeco's masks and palettes, the default
        ColorizeDiffusionXL reference) and of SketchDeco's ``--seed``.
    max_rois : int, optional
        SketchDeco: at most this many regions of interest per sketch (the largest
        planned colours; each costs the method one diffusion pass).
    reference : str or path-like, optional
        ColorizeDiffusionXL: a folder of colour references named like the sketches;
        default our own outputs.
    tau : float, optional
        SketchDeco's ``--tau`` (harmonisation vs faithfulness; its README's 0.4).

    Returns
    -------
    Path
        ``out/run.sh``: the commands to run in the method's repository.

    Raises
    ------
    InputError
        An unknown method, no sketches, a reference missing for a sketch, or a bad
        ``max_rois``.

    Examples
    --------
    >>> import tempfile
    >>> from texsketch import samples
    >>> tmp = Path(tempfile.mkdtemp())
    >>> _ = save_image(tmp / "sk" / "fish.png", samples.load("fish"))
    >>> run = prepare("sketchdeco", tmp / "sk", tmp / "deco")
    >>> sorted(p.name for p in (tmp / "deco" / "inputs" / "fish").iterdir())[:3]
    ['mask1.png', 'mask2.png', 'mask3.png']
    >>> print(run.read_text().splitlines()[-1])  # doctest: +ELLIPSIS
    python main.py --indir .../deco/inputs/fish --outdir .../deco/outputs/fish --tau 0.4 --seed 0
    """
    _method(method)
    OthersSettings(max_rois=max_rois, tau=tau)  # checked before any work
    seed = check_seed(seed)
    side, repo = OTHER_METHODS[method]
    files = _sketch_files(sketches)
    work = Path(out).resolve()
    refs: dict[str, Path] = {}
    if reference is not None:
        refs = ({p.stem: p for p in Path(reference).iterdir()
                 if p.suffix.lower() in IMAGE_EXTS} if Path(reference).is_dir() else {})
        if not refs:
            raise InputError(f"{reference}: not a folder of reference images")
        lacking = sorted(set(files) - set(refs))
        if lacking:
            raise InputError(f"{reference}: no reference for {', '.join(map(repr, lacking))}")
    manifest: dict[str, Any] = {"method": method, "repository": repo, "side": side,
                                "items": {}}
    lines = ["#!/bin/sh", f"# {method}: run in a clone of {repo} (docs/comparison.md)",
             "set -e"]
    for name, path in files.items():
        res = colorize(path, seed=seed)
        sk, box = _square(_u8(res.sketch), side, 255)
        manifest["items"][name] = {"box": box, "shape": list(res.sketch.shape)}
        if method == "sketchdeco":
            d = work / "inputs" / name
            save_image(d / "sketch.png", sk)
            labels = np.asarray(res.regions.labels)
            groups: dict[str, NDArray[np.bool_]] = {}
            for c in res.plan:
                m = labels == c.region_id
                groups[c.hex] = groups[c.hex] | m if c.hex in groups else m
            big = sorted(groups.items(), key=lambda kv: -int(kv[1].sum()))[:max_rois]
            for k, (hexcode, mask) in enumerate(big, start=1):
                square, _ = _square(mask.astype(np.uint8) * 255, side, 0)
                save_image(d / f"mask{k}.png", np.where(square > 127, 255, 0).astype(np.uint8))
                write_text(d / f"palette{k}.txt", hexcode.upper() + "\n")
            lines.append(f"python main.py --indir {shlex.quote(str(d))} --outdir "
                         f"{shlex.quote(str(work / 'outputs' / name))} --tau {tau:g} "
                         f"--seed {seed}")
        else:
            root = work / "dataroot"
            save_image(root / "sketch" / f"{name}.png", sk)
            ref_img = load_output(refs[name]) if refs else res.image
            ref_sq, _ = _square(np.asarray(ref_img), side, 255)
            for sub in ("reference", "color"):  # its loader opens color/ for every item too
                save_image(root / sub / f"{name}.png", ref_sq)
    if method == "cdxl":
        lines += ["# inference.py as its README gives it (read docs/comparison.md first)",
                  f"python inference.py --name texsketch --dataroot "
                  f"{shlex.quote(str(work / 'dataroot'))} --batch_size 1 "
                  f"-cfg configs/inference/xl-val.yaml -pt PRETRAINED_MODEL_PATH -gs 5",
                  "# outputs: checkpoints/texsketch/test/samples_cfg_scale_5.00/<batch>_<i>.png"]
    write_text(work / _MANIFEST, json.dumps(manifest, indent=1) + "\n")
    return write_text(work / "run.sh", "\n".join(lines) + "\n")


def _load_manifest(work: Path) -> dict[str, Any]:
    path = work / _MANIFEST
    if not path.is_file():
        raise InputError(f"{work}: no {_MANIFEST} (made by `texsketch others prepare`)")
    try:
        m = json.loads(path.read_text())
        _method(m["method"])
        items = m["items"]
        if not isinstance(items, Mapping):
            raise TypeError
    except (ValueError, KeyError, TypeError):
        raise InputError(f"{path}: not a manifest of `texsketch others prepare`") from None
    return dict(m)


def _sketchdeco_outputs(work: Path, names: list[str]) -> dict[str, Path]:
    """``outputs/<name>/NNNNN_<class>.png`` (the last one; never ``*_composited``)."""
    found = {}
    for name in names:
        d = work / "outputs" / name
        final = sorted(p for p in d.glob("*.png") if not p.stem.endswith("_composited")
                       and re.match(r"\d{5}_", p.name)) if d.is_dir() else []
        if final:
            found[name] = final[-1]
    return found


def _cdxl_outputs(work: Path, names: list[str], run: Path | None) -> dict[str, Path]:
    """``<batch>_<i>.png`` back to names in the order inference.py read the sketches.

    Its loader lists ``dataroot/sketch/*.png`` with :func:`glob.glob` (directory order,
    not sorted), so that listing is repeated here on the same folder; the batch size is
    the largest ``<i>`` plus one.
    """
    where = "checkpoints/<name>/test/samples_cfg_scale_<gs>/"
    if run is None:
        raise InputError(f"--run: give ColorizeDiffusionXL's samples folder ({where})")
    if not run.is_dir():
        raise InputError(f"--run: {run}: not a folder of ColorizeDiffusionXL samples ({where})")
    sketch_root = os.path.abspath(work / "dataroot" / "sketch")
    order = [Path(f).stem for f in glob.glob(os.path.join(sketch_root, "*.png"))]
    outs = {}
    for p in run.glob("*.png"):
        m = re.fullmatch(r"(\d+)_(\d+)", p.stem)
        if m:
            outs[int(m[1]), int(m[2])] = p
    if not outs:
        return {}
    batch = max(i for _, i in outs) + 1
    found = {}
    for k, name in enumerate(order):
        hit = outs.get((k // batch, k % batch))
        if hit is not None and name in names:
            found[name] = hit
    return found


def collect(work: str | Path, out: str | Path, *, run: str | Path | None = None
            ) -> dict[str, Any]:
    """Arrange a method's outputs as ``out/<name>.png``, cropped back to each sketch.

    Parameters
    ----------
    work : str or path-like
        The work folder of :func:`prepare`, after the run (SketchDeco writes into its
        ``outputs/``).
    out : str or path-like
        The folder to write, one ``<name>.png`` per sketch with an output, at the sketch's
        size: the layout notebook 05's ``OTHERS`` takes.
    run : str or path-like, optional
        ColorizeDiffusionXL: its samples folder
        (``checkpoints/<name>/test/samples_cfg_scale_<gs>``).

    Returns
    -------
    dict
        ``written`` (names), ``missing`` (names without an output) and ``method``.

    Raises
    ------
    InputError
        No manifest in ``work``, or (ColorizeDiffusionXL) no samples folder.

    Examples
    --------
    >>> import tempfile
    >>> from texsketch import samples
    >>> tmp = Path(tempfile.mkdtemp())
    >>> for n in ("fish", "tree"):
    ...     _ = save_image(tmp / "sk" / f"{n}.png", samples.load(n))
    >>> _ = prepare("sketchdeco", tmp / "sk", tmp / "deco", max_rois=1)
    >>> fake = np.full((512, 512, 3), 90, np.uint8)  # what SketchDeco would write
    >>> _ = save_image(tmp / "deco" / "outputs" / "fish" / "00000_fish.png", fake)
    >>> r = collect(tmp / "deco", tmp / "out")
    >>> r["written"], r["missing"], load_output(tmp / "out" / "fish.png").shape
    (['fish'], ['tree'], (512, 512, 3))
    """
    work = Path(work)
    m = _load_manifest(work)
    names = sorted(m["items"])
    if m["method"] == "sketchdeco":
        found = _sketchdeco_outputs(work, names)
    else:
        found = _cdxl_outputs(work, names, None if run is None else Path(run))
    side = int(m["side"])
    for name, path in found.items():
        img: NDArray[Any] = load_output(path)
        if img.shape[:2] != (side, side):
            img = cv2.resize(np.ascontiguousarray(img), (side, side),
                             interpolation=cv2.INTER_AREA)
        y0, x0, h, w = m["items"][name]["box"]
        H, W = m["items"][name]["shape"]
        crop: NDArray[Any] = np.ascontiguousarray(img[y0:y0 + h, x0:x0 + w])
        if (h, w) != (H, W):
            crop = cv2.resize(crop, (W, H), interpolation=cv2.INTER_AREA)
        save_image(Path(out) / f"{name}.png", crop)
    return {"method": m["method"], "written": sorted(found),
            "missing": [n for n in names if n not in found]}
