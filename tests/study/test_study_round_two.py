"""The study tools under the second hostile audit (#26 items 4, 5, 12, 13, 17)."""

from __future__ import annotations

import csv
import json

import pytest
from _study_helpers import complete_submission
from test_study_collect import _post

from study.analysis import load_responses
from study.collect import ResponseStore, export_responses, validate_submission
from study.design import load_design


def _store(study_dir, *subs):
    d = load_design(study_dir)
    store = ResponseStore(study_dir / "responses.sqlite")
    try:
        for slot, pid, extra in subs:
            sub = complete_submission(d, slot=slot, participant=pid)
            for r in sub["ratings"]:
                r.update(extra)
            assert store.store(validate_submission(sub, d)) == "stored"
    finally:
        store.close()


# item 4: CSV formula injection ---------------------------------------------------------------
def test_a_formula_as_timestamp_is_refused(collector, study_dir):
    d = load_design(study_dir)
    sub = complete_submission(d, participant="p1")
    sub["ratings"][0]["timestamp"] = '=HYPERLINK("http://evil.example","x")'
    st, body = _post(collector, sub)
    assert st == 422
    assert json.loads(body)["error"].startswith("ratings[0].timestamp: '=HYPERLINK(")
    assert "not an ISO 8601 timestamp" in json.loads(body)["error"]
    sub = complete_submission(d, participant="p1")
    sub["finished"] = "@SUM(1+1)"
    assert _post(collector, sub)[0] == 422


def test_no_exported_cell_starts_a_formula(study_dir, tmp_path):
    _store(study_dir, (0, "@SUM", {}), (1, "-2.3", {}),
           (2, "p.ok", {"timestamp": "2026-12-13T20:00:00.000Z"}))
    out = tmp_path / "r.csv"
    export_responses(study_dir, out)
    with open(out, newline="", encoding="utf-8") as f:
        rows = list(csv.reader(f))
    cells = [c for row in rows[1:] for c in row]
    assert not [c for c in cells if c[:1] in ("=", "+", "-", "@", "\t", "\r")]
    assert {r[0] for r in rows[1:]} == {"'@SUM", "'-2.3", "p.ok"}


# item 5: ids that pandas would read as missing ------------------------------------------------
def test_ids_na_null_nan_are_ids(study_dir, tmp_path):
    _store(study_dir, (0, "NA", {}), (1, "null", {}), (2, "nan", {}))
    out = tmp_path / "r.csv"
    export_responses(study_dir, out)
    df = load_responses(out)
    assert sorted(set(df["participant"])) == ["NA", "nan", "null"]
    assert df["rt"].dtype.kind == "f"  # the numeric columns still read as numbers


@pytest.mark.parametrize("cell", ["", "  "])
def test_an_empty_id_is_still_refused(tmp_path, cell):
    from texsketch.errors import InputError

    p = tmp_path / "r.csv"
    p.write_text(f"participant,sample,method,criterion,rating\n{cell},s,m,c,3\n")
    if cell:
        assert load_responses(p)["participant"].tolist() == [cell]
    else:
        with pytest.raises(InputError, match="empty values in column participant"):
            load_responses(p)


# item 12: slowloris ----------------------------------------------------------------------------
def _attack(srv, stop, n, mode):
    """``n`` connections that drip a request head (or send nothing, or hang up on the
    reply), reconnecting whenever the server drops one."""
    import socket
    import time

    host, port = srv.server_address[:2]
    socks: list = []
    head = b"GET /api/ping HTTP/1.1\r\nHost: x\r\nX-Slow: "
    while not stop.is_set():
        while len(socks) < n:
            try:
                s = socket.create_connection((host, port), timeout=5)
                s.setblocking(False)
            except OSError:
                break
            if mode == "rude":  # a whole request, then gone before the answer (a reset)
                try:
                    s.send(b"GET /index.html HTTP/1.1\r\nHost: x\r\n\r\n")
                    s.setsockopt(socket.SOL_SOCKET, socket.SO_LINGER, b"\1\0\0\0\0\0\0\0")
                except OSError:
                    pass
                finally:
                    s.close()
                continue
            socks.append([s, 0])
        for entry in list(socks):
            s, k = entry
            try:
                if mode == "drip":
                    s.send(head[k:k + 1] if k < len(head) else b"a")
                    entry[1] = k + 1
                elif s.recv(1) == b"":
                    raise OSError
            except BlockingIOError:
                pass
            except OSError:  # dropped: reconnect
                s.close()
                socks.remove(entry)
        time.sleep(0.3)
    for s, _ in socks:
        s.close()


@pytest.mark.slow
def test_slowloris_does_not_delay_a_real_submission(collector, study_dir, capfd):
    import threading
    import time

    stop = threading.Event()
    attackers = [threading.Thread(target=_attack, args=(collector, stop, n, mode), daemon=True)
                 for n, mode in ((100, "drip"), (100, "silent"), (20, "rude"))]
    for t in attackers:
        t.start()
    try:
        time.sleep(3.0)  # 200 slow connections open, reconnecting as they are dropped
        d = load_design(study_dir)
        times = []
        for k in range(3):
            t0 = time.monotonic()
            st, body = _post(collector, complete_submission(d, slot=k, participant=f"real-{k}"))
            times.append(time.monotonic() - t0)
            assert st == 200, body
            t0 = time.monotonic()
            assert _post(collector, b"{}")[0] in (400, 422)
            times.append(time.monotonic() - t0)
            time.sleep(0.5)
    finally:
        stop.set()
        for t in attackers:
            t.join(10)
    assert max(times) < 2.0, times  # was 56-60 s or a time-out
    err = capfd.readouterr().err
    assert "Traceback" not in err and "BrokenPipe" not in err  # was 177 tracebacks


# item 17: a small pilot -----------------------------------------------------------------------
@pytest.mark.slow
def test_a_small_pilot_falls_back_to_the_bootstrap(tmp_path, capsys):
    import subprocess
    import sys

    from study.simulate import simulate_study

    csv_path = tmp_path / "pilot.csv"
    simulate_study(participants=3, samples=2, seed=0).to_csv(csv_path, index=False)
    # the mixed model's fit is singular here: LinAlgError, and no report
    p = subprocess.run([sys.executable, "-m", "study", "analyze", str(csv_path), "-o",
                        str(tmp_path / "r"), "--ci", "mixed", "--bootstrap", "200"],
                       capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr[-2000:]
    err = p.stderr
    assert "Traceback" not in err
    notes = [ln for ln in err.splitlines() if "mixed model: cannot be fitted" in ln]
    assert len(notes) == 1 and "clustered bootstrap" in notes[0]
    results = json.loads((tmp_path / "r" / "results.json").read_text())
    cells = [c for c in results["mos"] if c["ci"]["mixed"].get("fallback") == "bootstrap"]
    assert cells and all(c["ci"]["mixed"]["lo"] == c["ci"]["bootstrap"]["lo"] for c in cells)
