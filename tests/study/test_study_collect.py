"""study.collect: the HTTP collector (validation, traversal, concurrency) and the export."""

from __future__ import annotations

import copy
import csv
import http.client
import json
import socket
import sqlite3
import threading
import urllib.parse

import pytest
from _study_helpers import complete_submission

from study.collect import EXPORT_COLUMNS, export_responses, validate_submission
from study.design import load_design
from texsketch.errors import InputError


def _conn(srv):
    host, port = srv.server_address[:2]
    return http.client.HTTPConnection(host, port, timeout=30)


def _request(srv, method, path, body=None, headers=None):
    c = _conn(srv)
    try:
        c.request(method, path, body=body, headers=headers or {})
        r = c.getresponse()
        return r.status, r.read()
    finally:
        c.close()


def _post(srv, obj):
    body = obj if isinstance(obj, bytes) else json.dumps(obj).encode()
    return _request(srv, "POST", "/api/submit", body, {"Content-Type": "application/json"})


def _raw(srv, data: bytes) -> int:
    """Send raw bytes, return the response's status code."""
    host, port = srv.server_address[:2]
    with socket.create_connection((host, port), timeout=30) as s:
        s.sendall(data)
        head = b""
        while b"\r\n" not in head:
            chunk = s.recv(4096)
            if not chunk:
                break
            head += chunk
    return int(head.split(b" ", 2)[1])


def _count(study_dir, sql):
    con = sqlite3.connect(study_dir / "responses.sqlite")
    try:
        return con.execute(sql).fetchone()[0]
    finally:
        con.close()


def test_serves_form_and_images_only(collector, study_dir):
    d = load_design(study_dir)
    st, body = _request(collector, "GET", "/")
    assert st == 200 and body == (study_dir / "index.html").read_bytes()
    img = d["samples"][0]["sketch"]
    st, body = _request(collector, "GET", "/" + img)
    assert st == 200 and body == (study_dir / img).read_bytes()
    for path in ("/design.json", "/responses.sqlite", "/images/", "/images/nope.png",
                 "/index.html/x", "/api/nothing"):
        assert _request(collector, "GET", path)[0] == 404, path
    assert _request(collector, "HEAD", "/") == (200, b"")
    assert _request(collector, "HEAD", "/design.json") == (404, b"")


TRAVERSALS = (
    "/../design.json", "/images/../design.json", "/images/../../../etc/passwd",
    "/%2e%2e/design.json", "/images/%2e%2e%2fdesign.json", "/images/..%5cdesign.json",
    "/images/%2e%2e%2f%2e%2e%2fetc%2fpasswd", "/images/x%00.png", "/images/../responses.sqlite",
)


def test_path_traversal_rejected(collector):
    for path in TRAVERSALS:
        st = _raw(collector,
                  f"GET {path} HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n".encode())
        assert 400 <= st < 500, path


def test_ping_and_slots(collector, study_dir):
    d = load_design(study_dir)
    st, body = _request(collector, "GET", "/api/ping")
    assert st == 200 and json.loads(body) == {"collector": True, "study_id": d["study_id"]}
    slots = [json.loads(_request(collector, "GET", f"/api/slot?participant=p{k}")[1])["slot"]
             for k in range(8)]
    assert slots == [0, 1, 2, 3, 4, 5, 0, 1]  # arrival order, wrapping over 6 slots
    again = json.loads(_request(collector, "GET", "/api/slot?participant=p3")[1])["slot"]
    assert again == 3
    bad = "/api/slot?participant=" + urllib.parse.quote("a b")
    assert _request(collector, "GET", bad)[0] == 400


def test_valid_submission_stored_once(collector, study_dir):
    d = load_design(study_dir)
    sub = complete_submission(d, slot=2, participant="P-1", rating=4)
    st, body = _post(collector, sub)
    assert st == 200 and json.loads(body)["status"] == "stored"
    n_ratings = len(d["items"]) * 5
    assert _count(study_dir, "SELECT COUNT(*) FROM ratings") == n_ratings
    assert _count(study_dir, "PRAGMA journal_mode") == "wal"
    st, body = _post(collector, complete_submission(d, slot=2, participant="P-1", rating=1))
    assert st == 200 and json.loads(body)["status"] == "duplicate"
    assert _count(study_dir, "SELECT COUNT(*) FROM ratings") == n_ratings
    assert _count(study_dir, "SELECT MIN(rating) FROM ratings") == 4  # first submission kept


def _mutations(d):
    base = complete_submission(d)

    def m(fn):
        s = copy.deepcopy(base)
        fn(s)
        return s

    return {
        "rating 0": m(lambda s: s["ratings"][0].update(rating=0)),
        "rating 6": m(lambda s: s["ratings"][0].update(rating=6)),
        "rating str": m(lambda s: s["ratings"][0].update(rating="3")),
        "rating bool": m(lambda s: s["ratings"][0].update(rating=True)),
        "rating float": m(lambda s: s["ratings"][0].update(rating=3.5)),
        "rating null": m(lambda s: s["ratings"][0].update(rating=None)),
        "rt negative": m(lambda s: s["ratings"][0].update(rt_ms=-1)),
        "rt str": m(lambda s: s["ratings"][0].update(rt_ms="fast")),
        "unknown item": m(lambda s: s["ratings"][0].update(item="i-nope")),
        "unknown criterion": m(lambda s: s["ratings"][0].update(criterion="beauty")),
        "wrong position": m(lambda s: s["ratings"][0].update(position=9)),
        "missing rating": m(lambda s: s["ratings"].pop()),
        "duplicate rating": m(lambda s: s["ratings"].__setitem__(1, s["ratings"][0])),
        "ratings not list": m(lambda s: s.update(ratings={"a": 1})),
        "wrong study": m(lambda s: s.update(study_id="st-other")),
        "slot out of range": m(lambda s: s.update(slot=99)),
        "slot str": m(lambda s: s.update(slot="0")),
        "participant bad chars": m(lambda s: s.update(participant="../../x")),
        "participant int": m(lambda s: s.update(participant=5)),
        "missing attention": m(lambda s: s.update(attention=[])),
        "attention out of range": m(lambda s: s["attention"][0].update(response=7)),
        "body is a list": [base],
    }


def test_invalid_submissions_rejected(collector, study_dir):
    d = load_design(study_dir)
    for name, sub in _mutations(d).items():
        st, body = _post(collector, sub)
        assert 400 <= st < 500, name
        assert "error" in json.loads(body), name
    assert _count(study_dir, "SELECT COUNT(*) FROM ratings") == 0
    assert _count(study_dir, "SELECT COUNT(*) FROM submissions") == 0


def test_malformed_bodies_rejected(collector):
    assert _post(collector, b"{not json")[0] == 400
    assert _post(collector, b"\xff\xfe")[0] == 400
    st, _ = _request(collector, "POST", "/api/submit", b"{}", {"Content-Type": "text/plain"})
    assert st == 415
    assert _request(collector, "POST", "/elsewhere", b"{}",
                    {"Content-Type": "application/json"})[0] == 404
    # no Content-Length
    assert _raw(collector, b"POST /api/submit HTTP/1.1\r\nHost: x\r\n"
                b"Content-Type: application/json\r\nConnection: close\r\n\r\n") == 411


def test_oversized_body_rejected_unread(collector):
    big = collector.max_bytes + 1
    st = _raw(collector, (f"POST /api/submit HTTP/1.1\r\nHost: x\r\nContent-Type: "
                          f"application/json\r\nContent-Length: {big}\r\n\r\n{{").encode())
    assert st == 413


def test_oversized_real_body(study_dir):
    from study.collect import make_server

    srv = make_server(study_dir, port=0, max_bytes=2000)
    t = threading.Thread(target=srv.serve_forever, kwargs={"poll_interval": 0.05},
                         daemon=True)
    t.start()
    try:
        d = load_design(study_dir)
        sub = complete_submission(d)
        body = json.dumps(sub).encode()
        assert len(body) > 2000
        assert _raw(srv, (f"POST /api/submit HTTP/1.1\r\nHost: x\r\nContent-Type: "
                          f"application/json\r\nContent-Length: {len(body)}\r\n\r\n").encode()
                    + body) == 413
    finally:
        srv.close()


@pytest.mark.slow
def test_500_concurrent_submissions(collector, study_dir):
    d = load_design(study_dir)
    n = 500
    subs = [complete_submission(d, slot=k % len(d["participants"]), participant=f"c{k:03d}",
                                rating=1 + k % 5) for k in range(n)]
    barrier = threading.Barrier(n, timeout=120)
    results = [None] * n

    def send(k):
        body = json.dumps(subs[k]).encode()
        barrier.wait()
        for _ in range(3):  # a connection refused under load may be retried
            try:
                results[k] = _post(collector, body)
                return
            except OSError as e:  # pragma: no cover - only under extreme load
                results[k] = e
    threads = [threading.Thread(target=send, args=(k,)) for k in range(n)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(180)
    statuses = Counter_of([r[0] if isinstance(r, tuple) else repr(r) for r in results])
    assert statuses == {200: n}
    assert all(json.loads(r[1])["status"] == "stored" for r in results)
    assert _count(study_dir, "SELECT COUNT(*) FROM submissions") == n
    assert _count(study_dir, "SELECT COUNT(DISTINCT participant) FROM ratings") == n
    assert _count(study_dir, "SELECT COUNT(*) FROM ratings") == n * len(d["items"]) * 5
    # each participant's ratings are their own (nothing mixed up between threads)
    bad = _count(study_dir, "SELECT COUNT(*) FROM ratings WHERE rating != "
                 "1 + (CAST(substr(participant, 2) AS INTEGER) % 5)")
    assert bad == 0


def Counter_of(xs):  # noqa: N802 - tiny helper
    from collections import Counter

    return dict(Counter(xs))


def test_export_tidy_long(collector, study_dir, tmp_path):
    d = load_design(study_dir)
    _post(collector, complete_submission(d, slot=0, participant="a1", rating=5))
    _post(collector, complete_submission(d, slot=1, participant="a2", rating=2, check_answer=1
                                         if d["attention_checks"][0]["expected"] != 1 else 2))
    out = tmp_path / "responses.csv"
    n = export_responses(study_dir, out)
    rows = list(csv.DictReader(out.read_text().splitlines()))
    assert n == len(rows) == 2 * len(d["items"]) * 5
    assert tuple(rows[0]) == EXPORT_COLUMNS
    by_item = {(r["participant"], r["sample"], r["method"], r["criterion"]) for r in rows}
    assert len(by_item) == len(rows)  # one row per rating
    assert {r["method"] for r in rows} == set(d["methods"])  # unblinded
    assert {r["sample"] for r in rows} == {s["name"] for s in d["samples"]}
    assert {r["rt"] for r in rows} == {"1.500"}  # seconds
    att = {r["participant"]: r["attention_ok"] for r in rows}
    assert att == {"a1": "1", "a2": "0"}
    assert [r["method"] for r in rows[: len(d["samples"]) * 5 : 5]] == [d["methods"][0]] * 3
    pos = {(r["participant"], r["sample"], r["method"]): r["position"] for r in rows}
    slot0 = {e["item"]: e["position"] for e in d["participants"][0]["sequence"] if "item" in e}
    for iid, p in slot0.items():
        it = d["items"][iid]
        assert pos["a1", it["sample"], it["method"]] == str(p)


def test_export_includes_downloaded_csv(study_dir, tmp_path):
    d = load_design(study_dir)
    sub = complete_submission(d, slot=4, participant="offline-1", rating=3)
    path = tmp_path / "download.csv"
    cols = ["study_id", "participant", "slot", "prolific_pid", "prolific_study_id", "session_id",
            "item", "criterion", "rating", "rt_ms", "position", "trial", "timestamp"]
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(cols)
        base = [d["study_id"], "offline-1", 4, "", "", ""]
        for r in sub["ratings"]:
            w.writerow(base + [r["item"], r["criterion"], r["rating"], r["rt_ms"], r["position"],
                               r["trial"], r["timestamp"]])
        for a in sub["attention"]:
            w.writerow(base + [a["check"], "attention", a["response"], a["rt_ms"], "", "", ""])
    out = tmp_path / "r.csv"
    assert export_responses(study_dir, out, include=[path]) == len(d["items"]) * 5
    assert export_responses(study_dir, out, include=[path]) == len(d["items"]) * 5  # idempotent
    bad = tmp_path / "bad.csv"
    bad.write_text(path.read_text().replace(",3,1500.5,", ",9,1500.5,", 1))
    with pytest.raises(InputError, match="rating"):
        export_responses(study_dir, out, include=[bad])


def test_validate_submission_normalises(study_dir):
    d = load_design(study_dir)
    clean = validate_submission(complete_submission(d, slot=3), d)
    assert clean["slot"] == 3 and clean["attention_ok"] == 1
    assert {r["method"] for r in clean["ratings"]} == set(d["methods"])
