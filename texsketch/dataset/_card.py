"""``dataset_card.md``: what a generated dataset holds and how to load it.

The card has no dates or timings, so the same run gives the same card.
"""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

from .. import __version__
from ..io import write_text
from ._jitter import JITTER
from ._settings import DatasetSettings

if TYPE_CHECKING:  # _generate imports this module
    from ._generate import Summary

__all__ = ["write_card", "CardStats", "LOAD_SNIPPETS"]

#: The card's loading code; the tests run it (the PyTorch class works without torch).
LOAD_SNIPPETS = (
    '''from pathlib import Path

import pandas as pd

root = Path(".")  # this folder
manifest = pd.read_parquet(root / "manifest.parquet")
print(len(manifest), "outputs", manifest["style"].value_counts().to_dict())''',
    '''from pathlib import Path

import numpy as np
import pandas as pd
from PIL import Image

try:
    from torch.utils.data import Dataset
except ImportError:  # without torch the class is a plain sequence
    Dataset = object


class TexSketchPairs(Dataset):
    """(sketch, color) pairs as float32 arrays in [0, 1]: (1, H, W) and (3, H, W)."""

    def __init__(self, root=".", style=None):
        self.root = Path(root)
        rows = pd.read_parquet(self.root / "manifest.parquet")
        if style is not None:
            rows = rows[rows["style"] == style]
        self.rows = rows.reset_index(drop=True)

    def __len__(self):
        return len(self.rows)

    def __getitem__(self, i):
        r = self.rows.iloc[i]
        sketch = np.asarray(Image.open(self.root / r["sketch_path"]), np.float32) / 255
        color = np.asarray(Image.open(self.root / r["color_path"]).convert("RGB"), np.float32)
        return sketch[None], color.transpose(2, 0, 1) / 255


pairs = TexSketchPairs(".")
sketch, color = pairs[0]  # torch.utils.data.DataLoader(pairs, batch_size=...) batches them''',
)

_WDS = '''from pathlib import Path

import webdataset as wds

from texsketch.dataset import decoders

shards = sorted(str(p) for p in Path("shards").rglob("shard-*.tar"))
# mask_handler first: the built-in decoders would turn the 16-bit label map into 8 bits
dataset = wds.WebDataset(shards, shardshuffle=False).decode(decoders.mask_handler, "rgb")
for sample in dataset:  # (H, W, 3) float arrays in [0, 1], uint16 labels, the manifest row
    sketch, color, labels = sample["sketch.png"], sample["color.png"], sample["mask.png"]
    meta = sample["json"]'''


def _fmt(v: object) -> str:
    if isinstance(v, float):
        return f"{v:.4g}"
    if isinstance(v, list | tuple):
        return "[" + ", ".join(_fmt(x) for x in v) + "]"
    return str(v)


class CardStats:
    """What the card reports, accumulated row by row (the manifest is never in memory)."""

    def __init__(self) -> None:
        self.inputs: set[str] = set()
        self.outputs = 0
        self.per_style: Counter = Counter()
        self.categories: Counter = Counter()
        self.angles = [math.inf, -math.inf]
        self.ranges: dict = {}  # (style, parameter) -> [lo, hi] (elementwise for tuples)
        self.splits: Counter = Counter()  # outputs per split
        self.split_inputs: dict[str, set[str]] = {}
        self.sizes: Counter = Counter()  # (width, height) -> outputs

    def add(self, row: dict) -> None:
        self.inputs.add(row["input_id"])
        self.outputs += 1
        self.per_style[row["style"]] += 1
        self.sizes[(row["width"], row["height"])] += 1
        if row.get("split") is not None:
            self.splits[row["split"]] += 1
            self.split_inputs.setdefault(row["split"], set()).add(row["input_id"])
        if row["category"] is not None:
            self.categories[row["category"]] += 1
        a = row["light_angle"]
        self.angles = [min(self.angles[0], a), max(self.angles[1], a)]
        for name, *_ in JITTER:
            v = row[f"param_{name}"]
            v = list(v) if isinstance(v, list | tuple) else [v]
            lo_hi = self.ranges.get((row["style"], name))
            if lo_hi is None:
                self.ranges[(row["style"], name)] = [list(v), list(v)]
            else:
                lo_hi[0] = [min(x, y) for x, y in zip(lo_hi[0], v, strict=True)]
                lo_hi[1] = [max(x, y) for x, y in zip(lo_hi[1], v, strict=True)]

    def range_lines(self, style: str) -> list[str]:
        lines = []
        for name, kind, spread, what in JITTER:
            if (style, name) not in self.ranges:
                continue
            lo, hi = self.ranges[(style, name)]
            lo, hi = (lo[0], hi[0]) if len(lo) == 1 else (lo, hi)
            sign = "×(1 ± " if kind == "scale" else "+(± "
            lines.append(f"| `{name}` | {what} | {sign}{spread:g}·a) | {_fmt(lo)} | "
                         f"{_fmt(hi)} |")
        return lines


def _sample_lines(stats: CardStats, ds: DatasetSettings, size: int | None) -> list[str]:
    """The card's lines on fitting, splits and augmentations (none for a default run)."""
    text: list[str] = []
    if ds.fit != "long" and size is not None:
        text += ["", f"Every sample is {size} × {size} px (`--fit {ds.fit}`): the sketch is "
                 "fitted before colorization, so every output of a sample has that size."]
    if ds.split_table:
        text += ["", "| split | fraction | inputs | outputs |", "|---|---|---|---|"]
        text += [f"| `{name}` | {frac:g} | {len(stats.split_inputs.get(name, ()))} | "
                 f"{stats.splits.get(name, 0)} |" for name, frac in ds.split_table]
        text += ["", "Splits are a stable hash of the input key (`texsketch.dataset.split_of`)"
                 ": every style and variant of a sketch is in one split, and adding inputs "
                 "moves none."]
    on = {k: v for k, v in ds.params.items() if k.startswith("aug_") and v}
    if on:
        amounts = ", ".join(f"`{k}` = {_fmt(v)}" for k, v in on.items())
        text += ["", f"Augmentations ({amounts}); each sample's draws are in the manifest's "
                 "`augment` column (JSON). " + ("Line width, wobble and the affine map act "
                 "before colorization (the pair stays aligned). " if ds.aligned else "")
                 + ("Dropout, gaps, noise, blur and JPEG act on the model input only "
                    "(`inputs/ID_vK.png`)." if ds.degraded else "")]
    return text


def write_card(out: Path, stats: CardStats, summary: Summary, *, styles: Sequence[str],
               variants: int, seed: int, jitter: float, fmt: str,
               dataset: DatasetSettings | None = None, size: int | None = None) -> None:
    cats = stats.categories
    text = [
        "# TexSketch dataset",
        "",
        f"Generated with `texsketch generate` (texsketch {__version__}): every input sketch "
        f"× {len(styles)} style(s) × {variants} variant(s), seed {seed}, style jitter "
        f"{jitter:g}. Every output's seed is `derive_seed({seed}, input key, style, variant)`;"
        " `manifest.parquet` has one row per colored output with every parameter, the "
        "colour plan and the sha256 of every file.",
        "",
        "| | count |",
        "|---|---|",
        f"| input sketches | {len(stats.inputs)} |",
        f"| failed inputs (`failures.jsonl`) | {summary.failed} |",
        f"| colored outputs | {stats.outputs} |",
        f"| categories | {len(cats)} |",
    ]
    text += [f"| outputs in style `{s}` | {stats.per_style.get(s, 0)} |" for s in styles]
    if stats.outputs:
        text += ["", f"Light angles span {stats.angles[0]:.3f} to {stats.angles[1]:.3f} rad."]
    if cats:
        top = ", ".join(f"{c} ({n})" for c, n in sorted(cats.items(), key=lambda x: (-x[1], x[0]))
                        [:20])
        text += ["", f"Categories (outputs): {top}{', ...' if len(cats) > 20 else ''}."]
    ds = dataset or DatasetSettings()
    text += _sample_lines(stats, ds, size)
    text += [
        "",
        "## Files",
        "",
        "- `sketches/ID.png`: the normalised input sketch (8-bit gray, 255 = paper)"
        + ("; `sketches/ID_vK.png` per variant (aligned augmentations)" if ds.aligned else ""),
        "- `labels/ID.png`: the region label map (16-bit, 0 = no region)"
        + ("; `labels/ID_vK.png` per variant" if ds.aligned else ""),
        "- `color/STYLE/ID_vK.png`: the colored sketch; `flat/STYLE/ID_vK.png`: its flat colours",
        "- `fields/STYLE/ID_vK.npz`: the descriptor fields (when generated with "
        "`--save-fields`)",
        "- `parts/ID.parquet`: manifest rows per input (what a resumed run checks)",
    ]
    if ds.degraded:
        text.append("- `inputs/ID_vK.png`: the degraded model input (8-bit gray)")
    if fmt == "webdataset":
        where = "shards/SPLIT/shard-NNNNNN.tar" if ds.split_table else "shards/shard-NNNNNN.tar"
        text.append(f"- `{where}`: WebDataset shards (`sketch.png`, "
                    "`color.png`, `mask.png`, `flat.png`, "
                    + ("`input.png`, " if ds.degraded else "") + "`json` per sample)")
    if fmt == "hf":
        text.append("- `hf/data/SPLIT-NNNNN-of-MMMMM.parquet`, `hf/README.md`: the Hugging "
                    "Face export (`datasets.load_dataset(\"parquet\", data_dir=\"hf\")`)")
    text += ["", "## Style parameters", ""]
    if jitter:
        text += [f"Sampled per output around each preset (amount a = {jitter:g}); observed "
                 "ranges:", ""]
        for s in styles:
            text += [f"### `{s}`", "", "| parameter | changes | spread | min | max |",
                     "|---|---|---|---|---|", *stats.range_lines(s), ""]
    else:
        text += ["The presets as they are (no jitter); variants differ in light angle and "
                 "palette.", ""]
    text += ["## Loading", "", "With pandas (run from this folder):", "", "```python",
             LOAD_SNIPPETS[0], "```", "", "As a PyTorch `Dataset`:", "", "```python",
             LOAD_SNIPPETS[1], "```", ""]
    if fmt == "webdataset":
        text += ["With the `webdataset` library:", "", "```python", _WDS, "```", ""]
    write_text(out / "dataset_card.md", "\n".join(text))
