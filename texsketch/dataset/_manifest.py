"""The manifest: one row per colored output, written per task and merged.

Rows are plain dicts (what tasks return); :func:`manifest_schema` fixes their Arrow
types so parts written by different workers concatenate, whatever their values.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
from collections.abc import Callable, Iterable
from pathlib import Path
from types import ModuleType
from typing import Any

from .._optional import require
from ..errors import InputError
from ..io import atomic_path
from ..pipeline import STAGES
from ..styles import Style, load_style

__all__ = ["manifest_schema", "style_from_row", "TIMING_COLUMNS", "FILE_KINDS", "sha256_file",
           "write_table",
           "read_part", "merge_parts", "STAGES", "PURPOSE"]

#: What needs the ``dist`` extra, the start of :func:`texsketch._optional.require`'s message.
PURPOSE = "texsketch generate"

#: Files recorded per output: manifest columns ``<kind>_path``, ``sha256_<kind>`` and
#: ``size_<kind>`` (bytes: a resume trusts a finished file of this size, see ``verify``).
FILE_KINDS = ("sketch", "labels", "color", "flat", "fields", "input")
#: The only columns that differ between two runs of the same configuration: the stages
#: :func:`texsketch.colorize` times (:data:`texsketch.pipeline.STAGES`).
TIMING_COLUMNS = tuple(f"time_{s}" for s in STAGES)


def sha256_file(path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def _param_type(pa: ModuleType, f: dataclasses.Field) -> Any:
    d = f.default
    if isinstance(d, bool):
        return pa.bool_()
    if isinstance(d, int):
        return pa.int64()
    if isinstance(d, float):
        return pa.float64()
    if isinstance(d, tuple):
        return pa.list_(pa.float64())
    if d is None and f.metadata.get("min") is not None:  # an optional number
        return pa.int64() if f.metadata.get("integer") else pa.float64()
    return pa.string()


def manifest_schema() -> Any:
    """Arrow schema of the manifest (every style parameter as ``param_<name>``)."""
    pa = require("pyarrow", purpose=PURPOSE)

    cols = [
        ("output_id", pa.string()), ("input_id", pa.string()), ("input_key", pa.string()),
        ("source", pa.string()), ("category", pa.string()), ("style", pa.string()),
        ("variant", pa.int32()), ("seed", pa.int64()), ("jitter", pa.float64()),
        ("width", pa.int32()), ("height", pa.int32()), ("n_regions", pa.int32()),
        ("light_angle", pa.float64()), ("segmenter", pa.string()),
        ("colors_method", pa.string()), ("plan", pa.string()), ("split", pa.string()),
        ("augment", pa.string()), ("mask_bits", pa.int32()),
    ]
    for k in FILE_KINDS:
        cols += [(f"{k}_path", pa.string()), (f"sha256_{k}", pa.string()),
                 (f"size_{k}", pa.int64())]
    cols += [(c, pa.float64()) for c in TIMING_COLUMNS]
    cols += [("texsketch_version", pa.string()), ("config", pa.string())]
    cols += [(f"param_{name}", _param_type(pa, f)) for name, f in Style.flat_fields().items()
             if name not in ("name", "description")]
    return pa.schema(cols)


def write_table(rows: list[dict], path) -> Path:
    """Write rows as Parquet atomically (sorted by ``output_id``)."""
    pa = require("pyarrow", purpose=PURPOSE)
    pq = require("pyarrow.parquet", purpose=PURPOSE)

    schema = manifest_schema()
    rows = sorted(rows, key=lambda r: r["output_id"])
    table = pa.Table.from_pylist([{k: r.get(k) for k in schema.names} for r in rows],
                                 schema=schema)
    with atomic_path(path) as tmp:
        pq.write_table(table, tmp)
    return Path(path)


def read_part(path: str | Path) -> list[dict[str, Any]] | None:
    """Rows of a manifest part, or None when it cannot be read (treated as not done)."""
    pq = require("pyarrow.parquet", purpose=PURPOSE)
    try:
        return pq.read_table(path).to_pylist()
    except (OSError, ValueError):
        return None


#: Rows per row group of the merged manifest: a row group per part (one input) made a
#: 1,000-input manifest take minutes to write, every group carrying its own metadata.
ROW_GROUP = 4096


def merge_parts(parts: Iterable[Path], path: str | Path,
                on_row: Callable[[dict[str, Any]], None] | None = None,
                split: Callable[[str], str | None] | None = None,
                prior: Callable[[Path], Any] | None = None) -> int:
    """Concatenate manifest parts into one Parquet file, streaming (ROW_GROUP rows at a time).

    ``parts`` are part paths in the order wanted (the run sorts them by input id; rows
    within a part by output id). ``split(input_key)`` fills the ``split`` column (a part
    is one input, so one split). ``on_row(row)`` sees every row on the way (in order, a row
    group at a time). Returns the
    row count. The file is written atomically: readers see the old manifest or the new.
    ``prior(part)`` may give a part's rows (a pyarrow Table) from the previous manifest
    instead of the part file (None: the part is read).
    """
    pa = require("pyarrow", purpose=PURPOSE)
    pq = require("pyarrow.parquet", purpose=PURPOSE)

    schema = manifest_schema()
    n = 0
    buffer: list[Any] = []  # parts not yet written: one row group of about ROW_GROUP rows
    buffered = 0

    def flush(writer: Any) -> None:
        if buffer:
            table = pa.concat_tables(buffer).combine_chunks()
            writer.write_table(table)
            buffer.clear()
            if on_row is not None:
                for row in table.to_pylist():
                    on_row(row)

    with atomic_path(path) as tmp, pq.ParquetWriter(tmp, schema) as writer:
        for part in parts:
            table = prior(part) if prior is not None else None
            if table is None:
                table = pq.read_table(part, schema=schema).sort_by("output_id")
            elif split is None:  # the previous run's splits are not this run's
                i = schema.get_field_index("split")
                table = table.set_column(i, schema.field(i),
                                         pa.nulls(table.num_rows, pa.string()))
            if split is not None and table.num_rows:
                name = split(table.column("input_key")[0].as_py())
                i = schema.get_field_index("split")
                table = table.set_column(i, schema.field(i),
                                         pa.array([name] * table.num_rows, pa.string()))
            buffer.append(table)
            n += table.num_rows
            buffered += table.num_rows
            if buffered >= ROW_GROUP:
                flush(writer)
                buffered = 0
        flush(writer)
    return n


def plan_json(plan) -> str:
    return json.dumps(plan.to_dict(), sort_keys=True, default=str)


def style_from_row(row: dict[str, Any]) -> Style:
    """The exact style of one manifest row (its ``param_<name>`` columns).

    With the row's ``seed`` and its saved sketch (``sketch_path``) this renders the
    output again: ``colorize(sketch, style=style_from_row(row), seed=row["seed"])``
    (sampled and jittered styles included).

    Parameters
    ----------
    row : dict
        A manifest row (e.g. ``pyarrow.parquet.read_table(...).to_pylist()[i]``).

    Returns
    -------
    Style
        The validated style, named after the row's ``style``.

    Raises
    ------
    InputError
        A row without style parameters, or with an invalid one.

    Examples
    --------
    >>> row = {"style": "cel", **{f"param_{k}": v for k, v in load_style("cel").params.items()
    ...                           if k not in ("name", "description")}}
    >>> st = style_from_row(row)
    >>> st.name, st.params == load_style("cel").replace(description="").params
    ('cel', True)
    """
    params = {k.removeprefix("param_"): v for k, v in row.items() if k.startswith("param_")}
    if not params:
        raise InputError("row: no param_<name> columns (not a texsketch manifest row)")
    return load_style({**params, "name": str(row.get("style") or "custom")})
