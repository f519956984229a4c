"""``colors="vlm"`` in a dataset run: a local chat server, answers cached for resumed runs."""

from __future__ import annotations

import json
import shutil
import sys
import threading
from pathlib import Path

import pytest

from texsketch.dataset import generate

from .conftest import SIZE
from .test_generate import tree_digest

pytest.importorskip("httpcore")
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "color"))
from vlm_server import ChatServer, answer  # noqa: E402


def test_vlm_plans_are_bounded_and_cached(sketch_dir, client1, tmp_path):
    lock = threading.Lock()
    live = [0, 0]  # requests in flight, most ever in flight

    def reply(body, n):
        with lock:
            live[0] += 1
            live[1] = max(live)
        try:
            return ("stall", 0.05, answer(h=(37 * n) % 360, s=60, l=50))
        finally:
            with lock:
                live[0] -= 1

    inputs = [sketch_dir / "house.png", sketch_dir / "fish.png"]
    with ChatServer(reply) as srv:
        colors = {"method": "vlm", "base_url": srv.base_url, "model": "qwen2.5-vl-test",
                  "backoff": 0.01, "timeout": 10.0}
        kw = dict(colors=colors, size=SIZE, styles="base", variants=1, client=client1,
                  progress=False, vlm_concurrency=1)
        s = generate(inputs, tmp_path / "d", **kw)
        asked = len(srv.requests)
        assert s.done == 2 and s.failed == 0 and asked > 0
        assert live[1] == 1  # one worker, one request at a time
        before = tree_digest(tmp_path / "d")
        shutil.rmtree(tmp_path / "d" / "parts")  # the runs' records lost: both redone
        s = generate(inputs, tmp_path / "d", **kw)
        assert s.done == 2 and len(srv.requests) == asked  # every answer from the cache
    after = tree_digest(tmp_path / "d")
    assert sorted(after) == sorted(before)
    # the same images; the plans' own counters say the answers came from the cache
    assert {k: v for k, v in after.items() if not k.endswith(".parquet")} == \
        {k: v for k, v in before.items() if not k.endswith(".parquet")}
    first = [json.loads(r["plan"]) for r in before["manifest.parquet"]]
    again = [json.loads(r["plan"]) for r in after["manifest.parquet"]]
    assert [p["colors"] for p in again] == [p["colors"] for p in first]
    assert all(p["params"]["cache_hits"] == len(p["colors"]) for p in again)
    assert all(c["source"] == "vlm" for p in again for c in p["colors"])
