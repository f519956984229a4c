"""Crash safety: a run SIGKILLed at several points resumes to the uninterrupted result."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import pytest
from PIL import Image

from texsketch.dataset import generate

from .conftest import SIZE
from .test_generate import tree_digest

pq = pytest.importorskip("pyarrow.parquet")

NAMES = ("house", "cat_face", "fish", "flower", "car", "tree")
OPTS = dict(styles="base,cel", variants=2, seed=11, style_jitter=0.5)


@pytest.fixture(scope="module")
def inputs(tmp_path_factory):
    from texsketch import samples
    from texsketch.io import load_sketch, save_image

    d = tmp_path_factory.mktemp("crash_in")
    for n in NAMES:
        save_image(d / f"{n}.png", load_sketch(samples.load(n), max_side=SIZE))
    return d


def _cli_args(src, out):
    return [sys.executable, "-m", "texsketch", "generate", str(src), "-o", str(out),
            "--styles", OPTS["styles"], "--variants", str(OPTS["variants"]),
            "--seed", str(OPTS["seed"]), "--style-jitter", str(OPTS["style_jitter"]),
            "--size", str(SIZE), "--workers", "1", "--format", "webdataset", "--shard-size", "7"]


def _parts(out) -> int:
    return len(list((out / "parts").rglob("*.parquet"))) if (out / "parts").is_dir() else 0


def _run_and_kill(src, out, ready) -> bool:
    """Start a run, SIGKILL its whole process group once ``ready(out)``; True if killed."""
    proc = subprocess.Popen(_cli_args(src, out), start_new_session=True,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 180
    try:
        while proc.poll() is None and time.monotonic() < deadline:
            if ready(out):
                os.killpg(proc.pid, signal.SIGKILL)
                proc.wait()
                return True
            time.sleep(0.02)
        return False
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
        _wait_group_gone(proc.pid)


def _wait_group_gone(pgid, timeout=30.0):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        try:
            os.killpg(pgid, 0)
        except ProcessLookupError:
            return
        time.sleep(0.05)
    raise AssertionError("worker processes survived the kill")


def _no_partial_files(out):
    """Every visible file is complete: PNGs decode, parquet files read."""
    for p in out.rglob("*"):
        if not p.is_file() or p.name.startswith("."):
            continue
        if p.suffix == ".png":
            with Image.open(p) as im:
                im.load()
        elif p.suffix == ".parquet":
            pq.read_table(p)


def test_killed_runs_resume_to_the_uninterrupted_result(inputs, client1, tmp_path):
    ref = tmp_path / "ref"
    generate([inputs], ref, client=client1, size=SIZE, format="webdataset", shard_size=7,
             progress=False, **OPTS)
    out = tmp_path / "crashed"
    kills = [
        lambda o: (o / "sketches").is_dir(),  # inside the first task
        lambda o: _parts(o) >= 2,
        lambda o: _parts(o) >= 4,
    ]
    killed = 0
    for ready in kills:
        killed += _run_and_kill(inputs, out, ready)
        _no_partial_files(out)
    assert killed >= 2, "the runs finished before they could be killed"
    assert not (out / "manifest.parquet").exists()  # never written before the end
    s = generate([inputs], out, client=client1, size=SIZE, format="webdataset", shard_size=7,
                 progress=False, **OPTS)
    assert s.failed == 0 and s.skipped >= 2 and s.done + s.skipped == len(NAMES)
    assert tree_digest(out) == tree_digest(ref)  # same files (no leftovers), same bytes
