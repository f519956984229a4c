"""The study collector under hostile clients (#12 items 14-17)."""

from __future__ import annotations

import json
import socket
import threading
import time

import pytest
from _study_helpers import complete_submission, make_study
from test_study_collect import _count, _post, _request

from study.design import completion_code, load_design


# item 14: one participant id, one person --------------------------------------------------
def test_ids_are_matched_whole(collector, study_dir):
    d = load_design(study_dir)
    assert _post(collector, complete_submission(d, participant="p-ok-1"))[0] == 200
    st, body = _post(collector, complete_submission(d, participant="p-ok-1\n"))
    assert st == 422 and "participant" in json.loads(body)["error"]
    assert _request(collector, "GET", "/api/slot?participant=p-ok-1%0A")[0] == 400
    assert _count(study_dir, "SELECT COUNT(*) FROM submissions") == 1


# item 15: malformed bodies get a 400, never a dropped connection ---------------------------
def _malformed(d):
    base = complete_submission(d)

    def m(fn):
        s = json.loads(json.dumps(base))
        fn(s)
        return json.dumps(s).encode()

    return {
        "item is a list": m(lambda s: s["ratings"][0].update(item=["i"])),
        "item is a dict": m(lambda s: s["ratings"][0].update(item={"a": 1})),
        "criterion is a list": m(lambda s: s["ratings"][0].update(criterion=[1])),
        "check is a list": m(lambda s: s["attention"][0].update(check=["c"])),
        "study_id is a dict": m(lambda s: s.update(study_id={"x": 1})),
        "participant is a list": m(lambda s: s.update(participant=["p"])),
        "5000-digit number": json.dumps(base).replace('"rating": 3', '"rating": ' + "9" * 5000,
                                                      1).encode(),
        "deep nesting": b'{"ratings": ' + b"[" * 100_000 + b"]" * 100_000 + b"}",
        "deep nesting in a field": m(lambda s: s["ratings"][0].update(rating=[[[[[[1]]]]]])),
    }


def test_malformed_posts_get_400_and_the_server_keeps_serving(collector, study_dir, capfd):
    d = load_design(study_dir)
    for name, body in _malformed(d).items():
        st, reply = _post(collector, body)
        assert st in (400, 422), name
        assert "error" in json.loads(reply), name
    assert _request(collector, "GET", "/api/ping")[0] == 200
    assert "Traceback" not in capfd.readouterr().err
    assert _count(study_dir, "SELECT COUNT(*) FROM submissions") == 0


# item 16: slow and stalled clients do not pin the server -----------------------------------
@pytest.fixture
def quick_collector(study_dir, monkeypatch):
    from study import collect

    monkeypatch.setattr(collect._Handler, "timeout", 0.5)
    srv = collect.make_server(study_dir, port=0)
    srv.connection_lifetime = 2.0
    t = threading.Thread(target=srv.serve_forever, kwargs={"poll_interval": 0.05}, daemon=True)
    t.start()
    yield srv
    srv.close()
    t.join(5)


def test_two_hundred_stalled_connections(quick_collector):
    srv = quick_collector
    host, port = srv.server_address[:2]
    before = threading.active_count()
    socks = []
    for _ in range(200):  # a request line and then nothing (slowloris)
        s = socket.create_connection((host, port), timeout=10)
        s.sendall(b"GET /api/ping HTTP/1.1\r\nHost: x\r\n")
        socks.append(s)
    time.sleep(0.3)
    assert threading.active_count() - before <= srv.max_connections  # bounded threads
    time.sleep(1.0)  # past the idle timeout: the stalled connections are closed
    closed = 0
    for s in socks:
        try:
            closed += s.recv(4096) is not None
        except OSError:
            closed += 1
        s.close()
    assert closed == 200
    assert _request(srv, "GET", "/api/ping")[0] == 200  # and the server serves again


def test_a_dripping_client_is_cut_at_the_connection_lifetime(quick_collector):
    srv = quick_collector
    host, port = srv.server_address[:2]
    t0 = time.monotonic()
    with socket.create_connection((host, port), timeout=10) as s:
        try:
            for ch in b"GET /api/ping HTTP/1.1\r\nX-Slow: " + b"a" * 1000:
                s.sendall(bytes([ch]))
                time.sleep(0.2)  # under the idle timeout every time
        except OSError:
            pass
    assert time.monotonic() - t0 < srv.connection_lifetime + 2


# item 17: the completion code, the slot, the slot table, the title --------------------------
def test_completion_code_only_after_an_accepted_submission(collector, study_dir):
    d = load_design(study_dir)
    code = completion_code(d, "p9")
    for path in ("/", "/index.html"):
        st, page = _request(collector, "GET", path)
        assert st == 200 and code.encode() not in page
        assert d["completion_secret"].encode() not in page
    assert code not in (study_dir / "index.html").read_text()
    st, body = _post(collector, complete_submission(d, participant="p9", rating=9))
    assert st == 422 and code not in body.decode()
    st, body = _post(collector, complete_submission(d, participant="p9"))
    assert st == 200 and json.loads(body)["completion_code"] == code


def test_the_submitted_slot_must_be_the_assigned_one(collector, study_dir):
    d = load_design(study_dir)
    slot = json.loads(_request(collector, "GET", "/api/slot?participant=pz")[1])["slot"]
    other = (slot + 1) % len(d["participants"])
    st, body = _post(collector, complete_submission(d, slot=other, participant="pz"))
    assert st == 409 and f"assigned slot {slot}" in json.loads(body)["error"]
    assert _post(collector, complete_submission(d, slot=slot, participant="pz"))[0] == 200


def test_asking_for_slots_adds_no_rows(collector, study_dir):
    for k in range(50):
        assert _request(collector, "GET", f"/api/slot?participant=nobody-{k}")[0] == 200
    assert _count(study_dir, "SELECT COUNT(*) FROM slots") == 0
    d = load_design(study_dir)
    slot = json.loads(_request(collector, "GET", "/api/slot?participant=real")[1])["slot"]
    assert _post(collector, complete_submission(d, slot=slot, participant="real"))[0] == 200
    assert _count(study_dir, "SELECT COUNT(*) FROM slots") == 1
    again = json.loads(_request(collector, "GET", "/api/slot?participant=real")[1])["slot"]
    assert again == slot


def test_a_title_with_the_template_marker_stays_text(tmp_path, image_dirs):
    out, design = make_study(tmp_path, image_dirs, title="Rate __DESIGN__ and __TITLE__ <b>")
    html = (out / "index.html").read_text()
    head = html[html.index("<title>"):html.index("</title>")]
    assert head == "<title>Rate __DESIGN__ and __TITLE__ &lt;b&gt;"
    assert html.count('"slots":') == 1  # the design JSON appears once, in its script tag
