"""Workers that join a running ``generate`` on an external scheduler are checked too (#23).

The run starts on a scheduler with no worker, so every worker joins after the run's
first check: a worker that sees the folders does the work (and has run the check), and
one that cannot see a folder stops the run in one line naming it. The worker that
cannot see is a real ``dask worker`` process in its own mount namespace, where a
``tmpfs`` hides the folder (a node without the shared file system); it needs
``unshare -m`` (root on Linux), and is skipped without it.
"""

from __future__ import annotations

import concurrent.futures
import json
import os
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest

import texsketch
from texsketch.dataset import generate
from texsketch.errors import InputError

distributed = pytest.importorskip("distributed")
pytest.importorskip("pyarrow")

# cluster_timeout=0: the run does not wait for a first worker, so every worker joins late
QUIET = dict(size=32, cluster_timeout=0, progress=False, log=lambda msg: None)
#: Seconds a worker gets to join and the run to finish, on a loaded machine.
WAIT = 180


def _drawings(folder: Path, n: int) -> Path:
    """``n`` QuickDraw boxes in one ``.ndjson`` file (two closed regions each)."""
    folder.mkdir(parents=True, exist_ok=True)
    lines = [json.dumps({"word": "box", "key_id": str(i),
                         "drawing": [[[0, 90 + i, 90 + i, 0, 0], [0, 0, 90, 90, 0]],
                                     [[0, 90 + i], [0, 90]]]}) for i in range(n)]
    path = folder / "boxes.ndjson"
    path.write_text("\n".join(lines) + "\n")
    return path


@pytest.fixture()
def empty_cluster():
    """A scheduler with no worker yet (workers are added by the test), and a client."""
    from texsketch.dataset._cluster import THREAD_ENV

    with distributed.LocalCluster(n_workers=0, processes=True, threads_per_worker=1,
                                  dashboard_address=":0", silence_logs=40,
                                  env=THREAD_ENV) as lc, distributed.Client(lc) as c:
        yield lc, c


def _queued(client: distributed.Client, timeout: float = WAIT) -> None:
    """Return when the scheduler holds the run's tasks (the run has started)."""
    t0 = time.monotonic()
    while not client.run_on_scheduler(lambda dask_scheduler: len(dask_scheduler.tasks)):
        if time.monotonic() - t0 > timeout:
            raise AssertionError("the run submitted no task")
        time.sleep(0.2)


def _seen(dask_worker=None):
    from texsketch.dataset import _cluster

    return dict(_cluster._SEEN)


def test_a_worker_that_joins_later_is_checked_and_works(tmp_path, empty_cluster):
    lc, client = empty_cluster
    src = _drawings(tmp_path / "in", 6)
    with concurrent.futures.ThreadPoolExecutor(1) as pool:
        run = pool.submit(generate, [src], tmp_path / "out", scheduler=lc.scheduler_address,
                          **QUIET)
        _queued(client)
        lc.scale(1)  # joins after the run's first check, which saw no worker
        summary = run.result(timeout=WAIT)
    assert (summary.done, summary.failed) == (6, 0)
    seen = client.run(_seen)
    assert len(seen) == 1
    checked = next(iter(seen.values()))
    assert len(checked) == 1 and list(checked.values()) == [None]  # one probe, all seen
    probe = Path(next(iter(checked)))
    assert probe.parent == tmp_path / "out" and probe.name.startswith(".texsketch-probe-")
    assert not probe.exists()  # removed with the run


def _can_hide_folders(tmp: Path) -> bool:
    if sys.platform != "linux" or shutil.which("unshare") is None:
        return False
    r = subprocess.run(["unshare", "-m", "sh", "-c", f"mount -t tmpfs tmpfs '{tmp}'"],
                       capture_output=True)
    return r.returncode == 0


def _hidden_worker(address: str, hidden: Path) -> subprocess.Popen:
    """A ``dask worker`` process that sees an empty ``tmpfs`` at ``hidden``."""
    root = str(Path(texsketch.__file__).resolve().parents[1])  # this checkout's texsketch
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(
        [root, *filter(None, [os.environ.get("PYTHONPATH")])])}
    script = 'mount -t tmpfs tmpfs "$0" && exec "$@"'
    return subprocess.Popen(
        ["unshare", "-m", "sh", "-c", script, str(hidden), sys.executable, "-m",
         "distributed.cli.dask_worker", address, "--nthreads", "1", "--no-nanny",
         "--no-dashboard"], env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


@pytest.mark.parametrize("hide", ["input", "output"])
def test_a_late_worker_that_cannot_see_a_folder_stops_the_run(tmp_path, empty_cluster, hide):
    if not _can_hide_folders(tmp_path):
        pytest.skip("needs unshare -m and mount (root on Linux) to hide a folder from a worker")
    lc, client = empty_cluster
    src = _drawings(tmp_path / "in", 6)
    out = tmp_path / "out"
    out.mkdir()
    hidden = src.parent if hide == "input" else out
    with concurrent.futures.ThreadPoolExecutor(1) as pool:
        run = pool.submit(generate, [src], out, scheduler=lc.scheduler_address, **QUIET)
        _queued(client)
        worker = _hidden_worker(lc.scheduler_address, hidden)
        try:
            with pytest.raises(InputError) as err:
                run.result(timeout=WAIT)
        finally:
            worker.terminate()
            worker.wait(timeout=60)
    msg = str(err.value)
    assert msg.splitlines() == [msg]
    # the mount point is an empty folder there: the input folder is seen without its file
    what = f"{hidden}: boxes.ndjson is not there" if hide == "input" else str(hidden)
    assert re.match(rf"worker tcp://\S+: cannot see the {hide} folder {re.escape(what)}; "
                    "workers must see the inputs and the output folder at the same absolute "
                    r"paths \(a shared file system\)$", msg), msg
    # nothing done, no manifest, the probe removed; a worker that sees resumes the run
    assert sorted(p.name for p in out.iterdir()) == []
    lc.scale(1)
    summary = generate([src], out, scheduler=lc.scheduler_address, **QUIET)
    assert (summary.done, summary.skipped, summary.failed) == (6, 0, 0)
