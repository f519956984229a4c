"""WebDataset shards of a generated dataset: plain POSIX tars, one sample per output.

Members of a sample share the output id as key: ``KEY.sketch.png``, ``KEY.color.png``,
``KEY.mask.png`` (the 16-bit region label map), ``KEY.flat.png`` and ``KEY.json`` (the
manifest row, plan decoded). Member metadata is fixed (mtime 0, uid 0, mode 0644), so the
same dataset gives byte-identical shards.
"""

from __future__ import annotations

import io
import json
import tarfile
from pathlib import Path

from ..io import atomic_path

__all__ = ["write_shards", "SAMPLE_MEMBERS"]

#: Sample member extension → manifest file kind.
SAMPLE_MEMBERS = {"sketch.png": "sketch", "color.png": "color", "mask.png": "labels",
                  "flat.png": "flat"}


def _add(tar: tarfile.TarFile, name: str, data: bytes) -> None:
    info = tarfile.TarInfo(name)
    info.size = len(data)
    info.mtime = 0
    info.mode = 0o644
    info.uid = info.gid = 0
    info.uname = info.gname = ""
    tar.addfile(info, io.BytesIO(data))


def write_shards(out, rows: list[dict], shard_size: int) -> list[Path]:
    """Write ``out/shards/shard-NNNNNN.tar`` from manifest rows; returns the shard paths."""
    out = Path(out)
    folder = out / "shards"
    rows = sorted(rows, key=lambda r: r["output_id"])
    paths = []
    for i in range(0, len(rows), shard_size):
        path = folder / f"shard-{i // shard_size:06d}.tar"
        with atomic_path(path) as tmp, tarfile.open(tmp, "w", format=tarfile.PAX_FORMAT) as tar:
            for r in rows[i:i + shard_size]:
                key = r["output_id"]
                for ext, kind in SAMPLE_MEMBERS.items():
                    _add(tar, f"{key}.{ext}", (out / r[f"{kind}_path"]).read_bytes())
                meta = {k: v for k, v in r.items() if not k.startswith("time_")}
                meta["plan"] = json.loads(r["plan"])
                _add(tar, f"{key}.json", json.dumps(meta, sort_keys=True).encode())
        paths.append(path)
    keep = {p.name for p in paths}
    if folder.is_dir():
        for p in folder.glob("shard-*.tar"):
            if p.name not in keep:  # shards of an earlier, larger run
                p.unlink()
    return paths
