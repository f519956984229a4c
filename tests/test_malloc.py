"""glibc malloc thresholds for image work (texsketch.memory.tune_malloc), checked in fresh
processes through glibc's own accounting (``mallinfo2``: bytes held in mmap'ed blocks)."""

from __future__ import annotations

import json
import os
import platform
import subprocess
import sys

import pytest

pytestmark = pytest.mark.skipif(platform.libc_ver()[0] != "glibc", reason="glibc only")

PROBE = r"""
import ctypes, json, sys
import numpy as np
from texsketch import memory

class Mallinfo2(ctypes.Structure):
    _fields_ = [(n, ctypes.c_size_t) for n in ("arena", "ordblks", "smblks", "hblks",
                "hblkhd", "usmblks", "fsmblks", "uordblks", "fordblks", "keepcost")]

libc = ctypes.CDLL(None)
libc.mallinfo2.restype = Mallinfo2

def mmapped_by(nbytes):
    before = libc.mallinfo2().hblkhd
    a = np.ones(nbytes, np.uint8)  # touched, so it is really allocated
    grown = libc.mallinfo2().hblkhd - before
    del a
    return grown

first = mmapped_by(4 << 20)
tuned = memory.tune_malloc(ignore=json.loads(sys.argv[1]))
again = memory.tune_malloc()  # once per process: the first answer
print(json.dumps({"first": first, "tuned": tuned, "again": again,
                  "after": mmapped_by(4 << 20)}))
"""

DASK = [["MALLOC_TRIM_THRESHOLD_", "65536"]]


def _probe(env: dict[str, str], ignore=()) -> dict:
    clean = {k: v for k, v in os.environ.items()
             if not k.startswith("MALLOC_") and k != "GLIBC_TUNABLES"}
    out = subprocess.run([sys.executable, "-c", PROBE, json.dumps(list(ignore))],
                         env={**clean, **env}, capture_output=True, text=True, timeout=120,
                         check=True)
    return json.loads(out.stdout)


def test_dask_default_is_replaced():
    # Dask's nanny variable fixes glibc's threshold at 128 KiB: a 4 MiB array is mmap'ed
    r = _probe({"MALLOC_TRIM_THRESHOLD_": "65536"}, DASK)
    assert r["first"] >= 4 << 20
    assert r["tuned"] is True and r["again"] is True
    assert r["after"] == 0  # now served from the heap


def test_plain_process_is_tuned():
    r = _probe({})
    assert r["first"] >= 4 << 20  # glibc's start: mmap above 128 KiB
    assert r["tuned"] is True and r["after"] == 0


@pytest.mark.parametrize("env", [{"MALLOC_TRIM_THRESHOLD_": "65536"},  # not ignored here
                                 {"MALLOC_MMAP_THRESHOLD_": "200000"},
                                 {"GLIBC_TUNABLES": "glibc.malloc.mmap_threshold=200000"}])
def test_users_own_settings_are_kept(env):
    r = _probe(env)
    assert r["tuned"] is False
    assert r["after"] >= 4 << 20  # still the user's threshold


def test_other_tunables_do_not_count():
    r = _probe({"GLIBC_TUNABLES": "glibc.rtld.optional_static_tls=2048"})
    assert r["tuned"] is True and r["after"] == 0


def test_dataset_worker_tunes_under_dask_variable():
    # generate's task preparation replaces Dask's default as a nanny's worker sees it
    code = ("from texsketch import memory; from texsketch.dataset import _task;"
            "_task._prepare_worker(); print(memory.tune_malloc())")
    env = {**os.environ, "MALLOC_TRIM_THRESHOLD_": "65536"}
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                         text=True, timeout=120, check=True)
    assert out.stdout.strip() == "True"
