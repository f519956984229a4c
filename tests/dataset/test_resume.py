"""Resume, stale outputs, renamed folders and relative paths on a running scheduler (#23)."""

from __future__ import annotations

import hashlib
import shutil

import pytest

from texsketch.cli import main
from texsketch.dataset import generate
from texsketch.dataset._cluster import check_workers
from texsketch.errors import InputError

from .conftest import SIZE

pq = pytest.importorskip("pyarrow.parquet")

QUIET = dict(size=SIZE, progress=False, log=lambda msg: None)


def _images(root):
    """relative path → sha256 of every PNG under the dataset's file folders."""
    return {p.relative_to(root).as_posix(): hashlib.sha256(p.read_bytes()).hexdigest()
            for d in ("sketches", "labels", "color", "flat") for p in sorted((root / d).rglob("*"))
            if p.is_file()}


@pytest.fixture()
def two_sketches(sketch_dir, tmp_path):
    src = tmp_path / "drawings"
    (src / "more").mkdir(parents=True)
    shutil.copy(sketch_dir / "house.png", src / "house.png")
    shutil.copy(sketch_dir / "fish.png", src / "more" / "fish.png")
    return src


def test_renaming_the_input_folder_changes_no_output(two_sketches, tmp_path, client1):
    a = generate([two_sketches], tmp_path / "a", client=client1, **QUIET)
    renamed = two_sketches.rename(tmp_path / "renamed")
    b = generate([renamed], tmp_path / "b", client=client1, **QUIET)
    assert a.done == b.done == 2
    ha, hb = _images(tmp_path / "a"), _images(tmp_path / "b")
    assert ha == hb and "color/base/more/fish_v0.png" in ha and "color/base/house_v0.png" in ha
    keys = [pq.read_table(tmp_path / d / "manifest.parquet").column("input_key").to_pylist()
            for d in ("a", "b")]
    assert keys[0] == keys[1] == ["house", "more/fish"]


def test_resume_trusts_sizes_and_verify_rehashes(two_sketches, tmp_path, client1):
    out = tmp_path / "d"
    generate([two_sketches], out, client=client1, **QUIET)
    color = out / "color" / "base" / "house_v0.png"
    good = color.read_bytes()
    rows = pq.read_table(out / "manifest.parquet").to_pylist()
    assert all(r["size_color"] == (out / r["color_path"]).stat().st_size for r in rows)
    # the same size, other bytes: a resume trusts the part (no hashing) ...
    color.write_bytes(good[:-5] + bytes(5))
    s = generate([two_sketches], out, client=client1, **QUIET)
    assert (s.done, s.skipped) == (0, 2) and color.read_bytes() != good
    # ... --verify re-hashes and redoes the input
    s = generate([two_sketches], out, client=client1, verify=True, **QUIET)
    assert (s.done, s.skipped) == (1, 1) and color.read_bytes() == good
    # a file of another size is redone without --verify
    color.write_bytes(good[:100])
    s = generate([two_sketches], out, client=client1, **QUIET)
    assert (s.done, s.skipped) == (1, 1) and color.read_bytes() == good


def test_a_resume_trusts_the_manifest_without_a_task(two_sketches, tmp_path, client1):
    import distributed

    out = tmp_path / "d"
    generate([two_sketches], out, client=client1, splits="train=0.5,val=0.5", **QUIET)
    first = pq.read_table(out / "manifest.parquet").to_pylist()
    assert {r["split"] for r in first} <= {"train", "val"} and None not in {
        r["split"] for r in first}
    with distributed.get_task_stream(client1) as ts:
        s = generate([two_sketches], out, client=client1, **QUIET)  # no splits now
    assert (s.done, s.skipped, s.outputs) == (0, 2, 2)
    assert not [t for t in ts.data if "run_task" in t["key"]]  # not one task
    again = pq.read_table(out / "manifest.parquet").to_pylist()
    assert [r["split"] for r in again] == [None, None]
    assert [{**r, "split": None} for r in first] == again  # the rows as they were
    # a part newer than the manifest (a later, interrupted run wrote it) is checked by a task
    part = out / "parts" / "house.parquet"
    os_stat = (out / "manifest.parquet").stat()
    import os

    os.utime(part, (os_stat.st_atime, os_stat.st_mtime + 10))
    with distributed.get_task_stream(client1) as ts:
        s = generate([two_sketches], out, client=client1, splits="train=0.5,val=0.5", **QUIET)
    assert (s.done, s.skipped) == (0, 2)
    assert len([t for t in ts.data if "run_task" in t["key"]]) == 1
    assert pq.read_table(out / "manifest.parquet").to_pylist() == first


def test_stale_outputs_are_reported_and_pruned(two_sketches, tmp_path, client1):
    out = tmp_path / "d"
    generate([two_sketches], out, client=client1, variants=2, **QUIET)
    before = _images(out)
    messages: list[str] = []
    s = generate([two_sketches], out, client=client1, variants=2, limit=1, size=SIZE,
                 progress=False, log=messages.append)
    assert s.outputs == 2 and _images(out) == before  # reported, nothing removed
    stale = [m for m in messages if "not in this run's manifest" in m]
    assert len(stale) == 1 and stale[0].startswith("texsketch generate: 7 file(s)")
    assert "--prune" in stale[0]
    s = generate([two_sketches], out, client=client1, variants=2, limit=1, prune=True,
                 size=SIZE, progress=False, log=messages.append)
    rows = pq.read_table(out / "manifest.parquet").to_pylist()
    listed = {r[f"{k}_path"] for r in rows for k in ("sketch", "labels", "color", "flat")}
    assert set(_images(out)) == listed and len(listed) == 2 + 2 * 2
    assert sorted(p.name for p in (out / "parts").rglob("*.parquet")) == ["house.parquet"]
    assert not (out / "color" / "base" / "more").exists()  # emptied folders go too
    assert messages[-1] == "texsketch generate: pruned 7 file(s) of an earlier run"


def test_relative_paths_on_a_scheduler(two_sketches, tmp_path, client1, capsys, monkeypatch):
    # the workers run in another working folder than this command line
    monkeypatch.chdir(tmp_path)
    address = client1.scheduler.address
    code = main(["generate", "drawings", "-o", "rel", "--scheduler", address,
                 "--size", str(SIZE)])
    err = capsys.readouterr().err
    assert code == 0, err
    assert "2 done, 0 skipped, 0 failed of 2 inputs; 2 outputs in rel" in err
    rows = pq.read_table(tmp_path / "rel" / "manifest.parquet").to_pylist()
    assert sorted(r["source"] for r in rows) == ["drawings/house.png", "drawings/more/fish.png"]
    assert len(list((tmp_path / "rel" / "color").rglob("*.png"))) == 2
    (tmp_path / "drawings" / "broken.png").write_text("not an image")
    code = main(["generate", "drawings", "-o", "rel", "--scheduler", address,
                 "--size", str(SIZE)])
    err = capsys.readouterr().err
    assert "0 done, 2 skipped, 1 failed of 3 inputs" in err
    assert "failed: drawings/broken.png:" in err and str(tmp_path) not in err


def test_a_worker_that_cannot_see_a_folder_stops_the_run(tmp_path, client1):
    (tmp_path / "out").mkdir()
    check_workers(client1, tmp_path / "out", [str(tmp_path)])
    with pytest.raises(InputError, match=r"^worker tcp://\S+: cannot see the input folder "
                       r"\S+/gone; workers must see"):
        check_workers(client1, tmp_path / "out", [str(tmp_path / "gone")])
    assert not list((tmp_path / "out").iterdir())  # the probe file is gone
