"""``dataset_card.md``: what a generated dataset holds and how to load it.

The card has no dates or timings, so the same run gives the same card.
"""

from __future__ import annotations

from collections import Counter

from ..io import write_text
from ._jitter import JITTER

__all__ = ["write_card", "LOAD_SNIPPETS"]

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

shards = sorted(str(p) for p in Path("shards").glob("shard-*.tar"))
dataset = wds.WebDataset(shards, shardshuffle=False).decode("rgb")
for sample in dataset:  # (H, W, 3) float arrays in [0, 1] and the manifest row
    sketch, color, meta = sample["sketch.png"], sample["color.png"], sample["json"]'''


def _fmt(v) -> str:
    if isinstance(v, float):
        return f"{v:.4g}"
    if isinstance(v, list | tuple):
        return "[" + ", ".join(_fmt(x) for x in v) + "]"
    return str(v)


def _ranges(rows, style: str) -> list[str]:
    mine = [r for r in rows if r["style"] == style]
    lines = []
    for name, kind, spread, what in JITTER:
        vals = [r[f"param_{name}"] for r in mine]
        if not vals:
            continue
        if isinstance(vals[0], list):
            lo = [min(v[i] for v in vals) for i in range(len(vals[0]))]
            hi = [max(v[i] for v in vals) for i in range(len(vals[0]))]
        else:
            lo, hi = min(vals), max(vals)
        sign = "×(1 ± " if kind == "scale" else "+(± "
        lines.append(f"| `{name}` | {what} | {sign}{spread:g}·a) | {_fmt(lo)} | {_fmt(hi)} |")
    return lines


def write_card(out, rows, summary, *, styles, variants, seed, jitter, fmt) -> None:
    from .. import __version__

    inputs = sorted({r["input_id"] for r in rows})
    cats = Counter(r["category"] for r in rows if r["category"] is not None)
    per_style = Counter(r["style"] for r in rows)
    angles = [r["light_angle"] for r in rows]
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
        f"| input sketches | {len(inputs)} |",
        f"| failed inputs (`failures.jsonl`) | {summary.failed} |",
        f"| colored outputs | {len(rows)} |",
        f"| categories | {len(cats)} |",
    ]
    text += [f"| outputs in style `{s}` | {per_style.get(s, 0)} |" for s in styles]
    if angles:
        text += ["", f"Light angles span {min(angles):.3f} to {max(angles):.3f} rad."]
    if cats:
        top = ", ".join(f"{c} ({n})" for c, n in sorted(cats.items(), key=lambda x: (-x[1], x[0]))
                        [:20])
        text += ["", f"Categories (outputs): {top}{', ...' if len(cats) > 20 else ''}."]
    text += [
        "",
        "## Files",
        "",
        "- `sketches/ID.png`: the normalised input sketch (8-bit gray, 255 = paper)",
        "- `labels/ID.png`: the region label map (16-bit, 0 = no region)",
        "- `color/STYLE/ID_vK.png`: the colored sketch; `flat/STYLE/ID_vK.png`: its flat colours",
        "- `fields/STYLE/ID_vK.npz`: the descriptor fields (when generated with "
        "`--save-fields`)",
        "- `parts/ID.parquet`: manifest rows per input (what a resumed run checks)",
    ]
    if fmt == "webdataset":
        text.append("- `shards/shard-NNNNNN.tar`: WebDataset shards (`sketch.png`, "
                    "`color.png`, `mask.png`, `flat.png`, `json` per sample)")
    text += ["", "## Style parameters", ""]
    if jitter:
        text += [f"Sampled per output around each preset (amount a = {jitter:g}); observed "
                 "ranges:", ""]
        for s in styles:
            text += [f"### `{s}`", "", "| parameter | changes | spread | min | max |",
                     "|---|---|---|---|---|", *_ranges(rows, s), ""]
    else:
        text += ["The presets as they are (no jitter); variants differ in light angle and "
                 "palette.", ""]
    text += ["## Loading", "", "With pandas (run from this folder):", "", "```python",
             LOAD_SNIPPETS[0], "```", "", "As a PyTorch `Dataset`:", "", "```python",
             LOAD_SNIPPETS[1], "```", ""]
    if fmt == "webdataset":
        text += ["With the `webdataset` library:", "", "```python", _WDS, "```", ""]
    write_text(out / "dataset_card.md", "\n".join(text))
