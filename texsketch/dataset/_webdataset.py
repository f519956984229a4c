"""WebDataset shards of a generated dataset: plain POSIX tars, one sample per output.

Members of a sample share the output id as key: ``KEY.sketch.png``, ``KEY.color.png``,
``KEY.mask.png`` (the 16-bit region label map), ``KEY.flat.png``, ``KEY.input.png`` (the
degraded model input, with model-input augmentations) and ``KEY.json`` (the manifest row,
plan and augmentations decoded). Member metadata is fixed (mtime 0, uid 0, mode 0644), so
the same dataset gives byte-identical shards. With splits, each split has its own shards
(``shards/SPLIT/shard-NNNNNN.tar``).
"""

from __future__ import annotations

import contextlib
import io
import json
import tarfile
from pathlib import Path
from typing import Any, Literal

import numpy as np

from ..io import atomic_path
from ..seeds import derive_seed

__all__ = ["ShardWriter", "SplitShards", "ShuffleBuffer", "SAMPLE_MEMBERS", "QUIET"]

#: Sample member extension → manifest file kind.
SAMPLE_MEMBERS = {"sketch.png": "sketch", "color.png": "color", "mask.png": "labels",
                  "flat.png": "flat", "input.png": "input"}


#: Manifest columns left out of a sample's JSON when they hold this value (the columns
#: added with splits, augmentations and ``mask_bits``: shards of a run without them keep
#: their bytes).
QUIET: dict[str, object] = {"split": None, "augment": None, "input_path": None,
                            "sha256_input": None, "mask_bits": 16}


def _add(tar: tarfile.TarFile, name: str, data: bytes) -> None:
    info = tarfile.TarInfo(name)
    info.size = len(data)
    info.mtime = 0
    info.mode = 0o644
    info.uid = info.gid = 0
    info.uname = info.gname = ""
    tar.addfile(info, io.BytesIO(data))


class ShardWriter:
    """Write ``out/shards/shard-NNNNNN.tar`` of ``shard_size`` samples from manifest rows,
    one shard open at a time (each written atomically); stale shards of an earlier,
    larger run are removed on success.
    """

    def __init__(self, out: str | Path, shard_size: int, split: str | None = None) -> None:
        self.out = Path(out)
        self.folder = self.out / "shards" / split if split else self.out / "shards"
        self.size = shard_size
        self.paths: list[Path] = []
        self._stack: contextlib.ExitStack | None = None
        self._tar: tarfile.TarFile | None = None
        self._count = 0

    def _next(self) -> tarfile.TarFile:
        self._finish()
        path = self.folder / f"shard-{len(self.paths):06d}.tar"
        self._stack = contextlib.ExitStack()
        tmp = self._stack.enter_context(atomic_path(path))
        self._tar = tar = self._stack.enter_context(
            tarfile.open(tmp, "w", format=tarfile.PAX_FORMAT))
        self._count = 0
        self.paths.append(path)
        return tar

    def _finish(self) -> None:
        if self._stack is not None:
            self._stack.close()
            self._stack = self._tar = None

    def add(self, row: dict[str, Any]) -> None:
        tar = self._tar
        if tar is None or self._count == self.size:
            tar = self._next()
        key = row["output_id"]
        for ext, kind in SAMPLE_MEMBERS.items():
            if row.get(f"{kind}_path") is not None:
                _add(tar, f"{key}.{ext}", (self.out / row[f"{kind}_path"]).read_bytes())
        meta = {k: v for k, v in row.items() if not k.startswith("time_")
                and not (k in QUIET and v in (None, QUIET[k]))}
        meta["plan"] = json.loads(row["plan"])
        if meta.get("augment") is not None:
            meta["augment"] = json.loads(meta["augment"])
        _add(tar, f"{key}.json", json.dumps(meta, sort_keys=True).encode())
        self._count += 1

    def __enter__(self) -> ShardWriter:
        return self

    def __exit__(self, *exc: Any) -> Literal[False]:
        if exc[0] is not None:
            if self._stack is not None:
                self._stack.__exit__(*exc)  # the open shard's temporary file is removed
            return False
        self._finish()
        keep = {p.name for p in self.paths}
        if self.folder.is_dir():
            for p in self.folder.glob("shard-*.tar"):
                if p.name not in keep:
                    p.unlink()
        return False


class SplitShards:
    """One :class:`ShardWriter` per split (``shards/SPLIT/``), or one for all without
    splits (``shards/``); shards and split folders of an earlier run that this one did not
    write are removed on success.
    """

    def __init__(self, out: str | Path, shard_size: int) -> None:
        self.out, self.size = Path(out), shard_size
        self.writers: dict[str | None, ShardWriter] = {}

    def add(self, row: dict[str, Any]) -> None:
        split = row.get("split")
        if split not in self.writers:
            self.writers[split] = ShardWriter(self.out, self.size, split)
        self.writers[split].add(row)

    def __enter__(self) -> SplitShards:
        return self

    def __exit__(self, *exc: Any) -> Literal[False]:
        for w in self.writers.values():
            w.__exit__(*exc)
        if exc[0] is not None:
            return False
        kept = {p for w in self.writers.values() for p in w.paths}
        root = self.out / "shards"
        if root.is_dir():
            for p in sorted(root.glob("**/shard-*.tar")):
                if p not in kept:
                    p.unlink()
            for d in sorted(root.iterdir()):
                if d.is_dir() and not any(d.iterdir()):
                    d.rmdir()
        return False


class ShuffleBuffer:
    """Rows to a shard writer through a seeded shuffle buffer, one per split.

    The manifest is in input order, so without it a shard holds every variant and style
    of a sketch side by side. A buffer of ``size`` rows emits a random one (drawn from
    ``derive_seed(seed, "shard-shuffle", split)``) for each row added once full, and the
    rest in a random order at :meth:`drain`; ``size`` ≥ the row count is a full shuffle,
    0 passes rows through in order. The manifest order is deterministic, so the shards
    are too.

    Parameters
    ----------
    sink : object
        Has ``add(row)`` (:class:`SplitShards`, :class:`~texsketch.dataset._hf.HFWriter`).
    size : int
        Rows held per split.
    seed : int
        The run's seed.

    Examples
    --------
    >>> class Sink(list):
    ...     add = list.append
    >>> sink = Sink()
    >>> buf = ShuffleBuffer(sink, 4, seed=0)
    >>> for i in range(10):
    ...     buf.add({"i": i})
    >>> buf.drain()
    >>> sorted(r["i"] for r in sink) == list(range(10)), [r["i"] for r in sink] != list(range(10))
    (True, True)
    """

    def __init__(self, sink: Any, size: int, seed: int) -> None:
        self.sink, self.size, self.seed = sink, size, seed
        self.buffers: dict[str | None, list[dict[str, Any]]] = {}
        self.rngs: dict[str | None, np.random.Generator] = {}

    def add(self, row: dict[str, Any]) -> None:
        """Buffer one row, passing one on when the split's buffer is full."""
        if self.size <= 0:
            self.sink.add(row)
            return
        split = row.get("split")
        buf = self.buffers.setdefault(split, [])
        if split not in self.rngs:
            self.rngs[split] = np.random.default_rng(
                derive_seed(self.seed, "shard-shuffle", split or ""))
        if len(buf) < self.size:
            buf.append(row)
            return
        i = int(self.rngs[split].integers(self.size))
        self.sink.add(buf[i])
        buf[i] = row

    def drain(self) -> None:
        """Pass on every buffered row, in a random order per split."""
        for split in sorted(self.buffers, key=lambda s: s or ""):
            buf = self.buffers.pop(split)
            for i in self.rngs[split].permutation(len(buf)):
                self.sink.add(buf[int(i)])
