"""A Hugging Face ``datasets`` export of a generated dataset: Parquet shards and a card.

``DATASET/hf/`` is laid out as a Hub dataset repository: ``data/SPLIT-NNNNN-of-MMMMM.parquet``
(one row per output; images as the ``datasets`` ``Image`` feature, a struct of the PNG
``bytes`` and its ``path``) and ``README.md``, the dataset card with YAML metadata
(licence, features, splits with their sizes, the data files per split). The features are
also in each file's Arrow schema metadata (key ``huggingface``), so
``datasets.load_dataset("parquet", data_dir="DATASET/hf")`` and
``datasets.load_dataset("DATASET/hf")`` both decode the images. Writing needs only
pyarrow; the files are byte-identical between runs (no timestamps).
"""

from __future__ import annotations

import contextlib
import json
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any, Literal

from .. import __version__
from .._optional import require
from ..io import atomic_path, write_text
from ._manifest import PURPOSE
from ._settings import DatasetSettings

__all__ = ["HFWriter", "HF_IMAGES", "hf_features", "shard_name", "DEFAULT_SPLIT"]

#: Image columns -> the manifest file kind they hold.
HF_IMAGES = {"sketch": "sketch", "color": "color", "flat": "flat", "mask": "labels",
             "input": "input"}
#: Value columns copied from the manifest, with their ``datasets`` dtype.
HF_VALUES = {"output_id": "string", "input_id": "string", "input_key": "string",
             "category": "string", "style": "string", "variant": "int32", "seed": "int64",
             "width": "int32", "height": "int32", "n_regions": "int32",
             "light_angle": "float64", "plan": "string", "augment": "string"}
#: The split of every row of a dataset generated without ``splits``.
DEFAULT_SPLIT = "train"
#: Rows per Parquet row group (the Hub's viewer reads a row group at a time).
ROW_GROUP = 100


def shard_name(split: str, index: int, count: int) -> str:
    """``data/train-00000-of-00003.parquet``: the Hub's shard naming, by split.

    Parameters
    ----------
    split : str
        The split.
    index, count : int
        The shard's index and the split's shard count.

    Returns
    -------
    str
        The path relative to ``DATASET/hf``.

    Examples
    --------
    >>> shard_name("val", 1, 3)
    'data/val-00001-of-00003.parquet'
    """
    return f"data/{split}-{index:05d}-of-{count:05d}.parquet"


def hf_features(degraded: bool, augmented: bool) -> dict[str, dict[str, str]]:
    """The ``datasets`` features of the export, in column order.

    Parameters
    ----------
    degraded : bool
        Whether there is an ``input`` column (model-input augmentations).
    augmented : bool
        Whether there is an ``augment`` column.

    Returns
    -------
    dict
        Column -> ``{"_type": "Value", "dtype": ...}`` or ``{"_type": "Image"}``, as
        ``datasets.Features.to_dict()`` writes them.

    Examples
    --------
    >>> f = hf_features(False, False)
    >>> f["sketch"], f["variant"], "input" in f, "augment" in f
    ({'_type': 'Image'}, {'dtype': 'int32', '_type': 'Value'}, False, False)
    """
    out: dict[str, dict[str, str]] = {}
    for name, dtype in HF_VALUES.items():
        if name == "augment" and not augmented:
            continue
        out[name] = {"dtype": dtype, "_type": "Value"}
    for name in HF_IMAGES:
        if name == "input" and not degraded:
            continue
        out[name] = {"_type": "Image"}
    return out


def _arrow_schema(features: Mapping[str, Mapping[str, str]]) -> Any:
    pa = require("pyarrow", purpose=PURPOSE)
    image = pa.struct([("bytes", pa.binary()), ("path", pa.string())])
    types = {"string": pa.string(), "int32": pa.int32(), "int64": pa.int64(),
             "float64": pa.float64()}
    fields = [(n, image if f["_type"] == "Image" else types[f["dtype"]])
              for n, f in features.items()]
    meta = {"huggingface": json.dumps({"info": {"features": dict(features)}})}
    return pa.schema(fields, metadata=meta)


class _Split:
    """The open shard of one split and its buffered rows."""

    def __init__(self, name: str, shards: int) -> None:
        self.name, self.shards = name, shards
        self.index = self.in_shard = self.rows = self.bytes = 0
        self.buffer: list[dict[str, Any]] = []
        self.stack: contextlib.ExitStack | None = None
        self.writer: Any = None


class HFWriter:
    """Stream manifest rows into ``DATASET/hf``: shards of ``shard_size`` rows per split.

    ``counts`` (rows per split, known from the finished inputs before the manifest is
    merged) fixes each split's shard count, so every shard is written once, atomically,
    under its final ``-of-`` name. Files of an earlier run that this one did not write
    are removed on success, and the card is written last.

    Parameters
    ----------
    out : str or path-like
        The dataset folder.
    shard_size : int
        Rows per shard.
    counts : mapping of str to int
        Rows per split (``{"train": n}`` without splits).
    dataset : DatasetSettings
        The run's sample settings (columns present, licence).
    """

    def __init__(self, out: str | Path, shard_size: int, counts: Mapping[str, int],
                 dataset: DatasetSettings) -> None:
        self.out = Path(out)
        self.root = self.out / "hf"
        self.size = shard_size
        self.dataset = dataset
        self.features = hf_features(dataset.degraded, any(
            getattr(dataset, n) for n in DatasetSettings.names() if n.startswith("aug_")))
        self.schema = _arrow_schema(self.features)
        order = [name for name, _ in dataset.split_table] or [DEFAULT_SPLIT]
        self.splits = {name: _Split(name, max(1, math.ceil(counts[name] / shard_size)))
                       for name in order if counts.get(name)}  # the declared order
        self.paths: list[Path] = []

    def add(self, row: dict[str, Any]) -> None:
        """Add one manifest row (its files are read from the dataset folder)."""
        sp = self.splits[row.get("split") or DEFAULT_SPLIT]
        record: dict[str, Any] = {}
        for name in self.features:
            if name in HF_IMAGES:
                rel = row[f"{HF_IMAGES[name]}_path"]
                data = (self.out / rel).read_bytes()
                record[name] = {"bytes": data, "path": rel}
                sp.bytes += len(data)
            else:
                record[name] = row.get(name)
        sp.buffer.append(record)
        sp.rows += 1
        sp.in_shard += 1
        if len(sp.buffer) >= ROW_GROUP or sp.in_shard == self.size:
            self._flush(sp)
        if sp.in_shard == self.size:
            self._close_shard(sp)

    def _flush(self, sp: _Split) -> None:
        pa = require("pyarrow", purpose=PURPOSE)
        pq = require("pyarrow.parquet", purpose=PURPOSE)
        if not sp.buffer:
            return
        if sp.writer is None:
            path = self.root / shard_name(sp.name, sp.index, sp.shards)
            sp.stack = contextlib.ExitStack()
            tmp = sp.stack.enter_context(atomic_path(path))
            sp.writer = sp.stack.enter_context(pq.ParquetWriter(tmp, self.schema))
            self.paths.append(path)
        sp.writer.write_table(pa.Table.from_pylist(sp.buffer, schema=self.schema))
        sp.buffer = []

    def _close_shard(self, sp: _Split) -> None:
        if sp.stack is not None:
            sp.stack.close()
        sp.stack = sp.writer = None
        sp.index += 1
        sp.in_shard = 0

    def __enter__(self) -> HFWriter:
        return self

    def __exit__(self, *exc: Any) -> Literal[False]:
        if exc[0] is not None:
            for sp in self.splits.values():
                if sp.stack is not None:
                    sp.stack.__exit__(*exc)  # the open shard's temporary file is removed
            return False
        for sp in self.splits.values():
            self._flush(sp)
            if sp.in_shard:
                self._close_shard(sp)
        keep = set(self.paths)
        data = self.root / "data"
        if data.is_dir():
            for p in data.glob("*.parquet"):
                if p not in keep:
                    p.unlink()
        return False

    def card(self, *, styles: Sequence[str], variants: int, seed: int, call: str,
             command: str | None = None) -> Path:
        """Write ``hf/README.md``: YAML metadata (licence, features, splits, data files),
        then what the dataset holds, how it was generated and how to load it.

        Parameters
        ----------
        styles : sequence of str
            The styles of the run.
        variants : int
            Variants per input and style.
        seed : int
            The run's seed.
        call : str
            The :func:`~texsketch.dataset.generate` call that made the dataset.
        command : str, optional
            The command line, when the run came from one.

        Returns
        -------
        Path
            The card.
        """
        splits = [sp for sp in self.splits.values() if sp.rows]
        y = ["---", f"license: {self.dataset.license}",
             "pretty_name: TexSketch sketch-to-color pairs",
             "task_categories:", "- image-to-image",
             "tags:", "- sketch-colorization", "- line-art", "- synthetic", "- texsketch",
             "configs:", "- config_name: default", "  data_files:"]
        for sp in splits:
            y += [f"  - split: {sp.name}", f"    path: data/{sp.name}-*"]
        y += ["dataset_info:", "  features:"]
        for name, f in self.features.items():
            y += [f"  - name: {name}",
                  f"    dtype: {'image' if f['_type'] == 'Image' else f['dtype']}"]
        y += ["  splits:"]
        for sp in splits:
            y += [f"  - name: {sp.name}", f"    num_bytes: {sp.bytes}",
                  f"    num_examples: {sp.rows}"]
        y += [f"  download_size: {sum(p.stat().st_size for p in self.paths)}",
              f"  dataset_size: {sum(sp.bytes for sp in splits)}", "---", ""]
        cols = ", ".join(f"`{n}`" for n in self.features)
        body = [
            "# TexSketch sketch-to-color pairs", "",
            f"Generated with texsketch {__version__} (`texsketch generate --format hf`): every "
            f"input sketch × {len(styles)} style(s) ({', '.join(styles)}) × {variants} "
            f"variant(s), seed {seed}. One row per colored output; columns {cols}. `mask` is "
            "the region label map (16-bit PNG, 0 = no region); `plan` is the colour plan "
            "(JSON)" + ("; `augment` the augmentations drawn (JSON)" if "augment" in
                        self.features else "")
            + ("; `input` the degraded model input" if "input" in self.features else "")
            + ".", "",
            "| split | rows | image bytes |", "|---|---|---|",
            *[f"| {sp.name} | {sp.rows} | {sp.bytes} |" for sp in splits], "",
            "## Generating call", "", "```python", call, "```", "",
        ]
        if command:
            body += ["From the command line:", "", "```bash", command, "```", ""]
        body += ["## Loading", "", "```python", "import numpy as np",
                 "from datasets import load_dataset", "",
                 'ds = load_dataset("parquet", data_dir="hf")  # this folder',
                 f'row = ds["{splits[0].name if splits else DEFAULT_SPLIT}"][0]',
                 'sketch, color = row["sketch"], row["color"]  # PIL images',
                 'labels = np.asarray(row["mask"])  # uint16 region ids', "```", ""]
        return write_text(self.root / "README.md", "\n".join(y + body))
