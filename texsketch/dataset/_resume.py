"""Resuming from the manifest: the inputs a finished run recorded are trusted without a task.

Reading one input's part costs ~16 ms of CPU (Parquet metadata for ~130 columns), so a
resume of 1,000 inputs spent most of its time reading parts twice (in the workers to
check them, in the driver to merge them). Here the previous ``manifest.parquet`` is
read once instead: an input whose rows match the run (``config``, key, source), whose
part is present and not newer than the manifest, and whose files have their recorded
sizes is skipped without a task, and its rows are taken from the previous manifest when
the new one is merged (:class:`PriorRows`).
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from .._optional import require
from ._manifest import FILE_KINDS, PURPOSE, manifest_schema

__all__ = ["trusted_inputs", "PriorRows"]


def trusted_inputs(manifest: Path, expected: Mapping[str, tuple[str, str, str]],
                   parts: Mapping[str, Path]) -> dict[str, int]:
    """Inputs of ``manifest`` that need no task: input id → its row count.

    ``expected[id] = (config, input_key, source)`` of this run's inputs; ``parts[id]``
    their part paths. A manifest of another schema (an older version) trusts nothing.
    """
    pq = require("pyarrow.parquet", purpose=PURPOSE)
    try:
        if not manifest.is_file() or not pq.read_schema(manifest).equals(manifest_schema()):
            return {}
        cols = ["input_id", "input_key", "source", "config",
                *(f"{k}_path" for k in FILE_KINDS), *(f"size_{k}" for k in FILE_KINDS)]
        batches = pq.ParquetFile(manifest).iter_batches(batch_size=8192, columns=cols)
        t_manifest = manifest.stat().st_mtime
        root = manifest.parent
        ok: dict[str, bool] = {}
        rows: dict[str, int] = {}
        sizes: dict[str, int | None] = {}
        for batch in batches:
            for r in batch.to_pylist():
                i = r["input_id"]
                good = ok.get(i, True) and expected.get(i) == (r["config"], r["input_key"],
                                                               r["source"])
                for k in FILE_KINDS:
                    rel = r[f"{k}_path"]
                    if good and rel is not None:
                        if rel not in sizes:
                            sizes[rel] = _size(root / rel)
                        good = r[f"size_{k}"] is not None and sizes[rel] == r[f"size_{k}"]
                ok[i] = good
                rows[i] = rows.get(i, 0) + 1
    except (OSError, ValueError):
        return {}
    out = {}
    for i, good in ok.items():
        part = parts.get(i)
        if good and part is not None and (s := _stat(part)) is not None \
                and s.st_mtime <= t_manifest:
            out[i] = rows[i]
    return out


def _stat(path: Path) -> os.stat_result | None:
    try:
        return path.stat()
    except OSError:
        return None


def _size(path: Path) -> int | None:
    s = _stat(path)
    return s.st_size if s is not None and os.path.isfile(path) else None


class PriorRows:
    """The rows of a previous manifest, one input at a time, read forward by row group.

    Inputs are taken in the order the manifest holds them (sorted input ids); a row group
    holds whole inputs (:func:`~texsketch.dataset._manifest.merge_parts` writes it so).
    """

    def __init__(self, path: Path) -> None:
        pq = require("pyarrow.parquet", purpose=PURPOSE)
        self.file = pq.ParquetFile(path)
        self.group = 0
        self.table: Any = None
        self.ids: list[str] = []
        self.pos = 0

    def take(self, input_id: str) -> Any:
        """The rows of ``input_id`` (a pyarrow Table), or None when it is not ahead."""
        while True:
            while self.pos < len(self.ids) and self.ids[self.pos] < input_id:
                self.pos += 1
            if self.pos < len(self.ids):
                if self.ids[self.pos] != input_id:
                    return None
                end = self.pos
                while end < len(self.ids) and self.ids[end] == input_id:
                    end += 1
                rows = self.table.slice(self.pos, end - self.pos)
                self.pos = end
                return rows
            if self.group >= self.file.num_row_groups:
                return None
            self.table = self.file.read_row_group(self.group).cast(manifest_schema())
            self.group += 1
            self.ids = self.table.column("input_id").to_pylist()
            self.pos = 0
