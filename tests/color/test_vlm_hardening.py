"""The VLM client against a misbehaving server (#12 items 4-8), over real local HTTP.

Every reply ends in a parsed answer, a retry or the recorded fallback; requests and
runs are bounded in time; replies are bounded in size; the cache is validated on read;
model text is escaped before it reaches a terminal.
"""

import json
import time

import pytest
from test_vlm import drawn_sketch
from vlm_server import ChatServer, answer, completion

from texsketch.color import plan_colors
from texsketch.color.vlm import MAX_REPLY_BYTES


def _plan(srv, regions, sketch, **kw):
    kw = {"base_url": srv.base_url, "model": "m", "api_key": "k", "cache_dir": False,
          "backoff": 0.01, "timeout": 5.0} | kw
    return plan_colors(sketch, regions, method="vlm", seed=0, **kw)


@pytest.fixture
def drawn():
    return drawn_sketch()


def _json_reply(body: bytes, code=200, **headers):
    return ("raw", code, {"Content-Type": "application/json", **headers}, body)


# item 4: any reply ends in an answer, a retry or the fallback ------------------------------
@pytest.mark.parametrize("body, why", [
    (b"<html>502 bad gateway</html>", "malformed reply (JSONDecodeError"),
    (b"[" * 100_000 + b"]" * 100_000, "malformed reply (RecursionError"),
    (b"{}", "invalid answer: the answer was empty"),
    (b'"just a string"', "invalid answer: the answer was empty"),
])
def test_bad_bodies_with_a_json_content_type_fall_back(drawn, body, why):
    sketch, regions = drawn
    with ChatServer(lambda b, n: _json_reply(body)) as srv:
        plan = _plan(srv, regions, sketch, max_retries=1)
    assert [c.source for c in plan] == ["fallback"] * len(regions)
    assert why in plan.colors[0].error


def test_deeply_nested_answer_text_is_an_invalid_answer(drawn):
    sketch, regions = drawn
    deep = "{" + '"a": ' + "[" * 50_000 + "]" * 50_000 + "}"
    script = {0: ("content", deep)}
    with ChatServer(lambda b, n: script.get(n, ("content", answer()))) as srv:
        plan = _plan(srv, regions, sketch)
    assert plan.colors[0].source == "vlm"  # retried once, then answered
    retry = srv.requests[1]["messages"]
    assert "nested too deeply" in retry[-1]["content"]


def test_a_bad_reply_then_a_good_one_is_used(drawn):
    sketch, regions = drawn
    script = {0: _json_reply(b"not json")}
    with ChatServer(lambda b, n: script.get(n, ("content", answer(h=77)))) as srv:
        plan = _plan(srv, regions, sketch)
    assert all(c.source == "vlm" and c.h == 77 for c in plan)


# item 5: deadlines ------------------------------------------------------------------------
def test_a_server_that_drips_is_cut_off_at_the_request_deadline(drawn):
    # one byte every 0.5 s: httpx's per-read timeout never fires; the deadline does
    sketch, regions = drawn
    body = json.dumps(completion(answer(), "m")).encode()
    with ChatServer(lambda b, n: ("drip", 0.5, body)) as srv:
        t = time.monotonic()
        plan = _plan(srv, regions, sketch, timeout=1.5, max_retries=1)
        took = time.monotonic() - t
    assert [c.source for c in plan] == ["fallback"] * len(regions)
    assert "RequestTimeout" in plan.colors[0].error
    assert len(srv.requests) == 2  # the first region's 2 attempts; then the fast path
    assert took < 2 * 1.5 + 3  # not len(body) × 0.5 s per attempt


def test_a_hung_server_costs_one_regions_attempts_not_every_regions(drawn):
    sketch, regions = drawn
    with ChatServer(lambda b, n: ("stall", 30, answer())) as srv:
        t = time.monotonic()
        plan = _plan(srv, regions, sketch, timeout=0.5, max_retries=2)
        took = time.monotonic() - t
    assert len(srv.requests) == 3
    assert all("server unusable" in c.error and "not retried" in c.error
               for c in plan.colors[1:])
    assert took < 3 * 0.5 + 3


def test_the_run_deadline_bounds_the_whole_plan(drawn):
    sketch, regions = drawn

    def reply(body, n):  # answers, slowly: 0.6 s per region
        return ("stall", 0.6, answer())

    with ChatServer(reply) as srv:
        t = time.monotonic()
        plan = _plan(srv, regions, sketch, timeout=5.0, run_timeout=1.0)
        took = time.monotonic() - t
    sources = [c.source for c in plan]
    assert sources[0] == "vlm" and sources[-1] == "fallback"
    assert "the run deadline of 1 s passed" in plan.colors[-1].error
    assert took < 1.0 + 1.5


def test_timeouts_are_finite_and_bounded():
    from texsketch.errors import InputError

    for kw in ({"timeout": float("inf")}, {"timeout": 0}, {"run_timeout": float("nan")},
               {"run_timeout": 1e9}):
        sketch, regions = drawn_sketch()
        with pytest.raises(InputError, match=next(iter(kw))):
            plan_colors(sketch, regions, method="vlm", base_url="http://x/v1", model="m", **kw)


# item 6: Retry-After, size cap, no echo of huge answers -------------------------------------
def test_retry_after_is_honoured(drawn, monkeypatch):
    import texsketch.color.vlm._planner as vlm

    sleeps = []
    monkeypatch.setattr(vlm, "_sleep", sleeps.append)
    sketch, regions = drawn
    err = b'{"error": {"message": "slow down"}}'
    script = {0: _json_reply(err, 429, **{"Retry-After": "3"}),
              1: _json_reply(err, 503, **{"Retry-After": "100000"})}
    with ChatServer(lambda b, n: script.get(n, ("content", answer()))) as srv:
        plan = _plan(srv, regions, sketch, backoff=0.25)
    assert plan.colors[0].source == "vlm"
    assert sleeps == [3.0, vlm.MAX_RETRY_AFTER]


@pytest.mark.parametrize("kind", ["content-length", "chunked"])
def test_replies_above_the_size_cap_are_cut_off(drawn, kind):

    sketch, regions = drawn
    if kind == "content-length":  # announced by its length: never read
        reply = _json_reply(json.dumps(completion("x" * (2 * MAX_REPLY_BYTES), "m")).encode())
    else:  # no length: counted while read, cut off at the cap
        reply = ("chunked", 200 * MAX_REPLY_BYTES)
    script = {0: reply}
    with ChatServer(lambda b, n: script.get(n, ("content", answer()))) as srv:
        plan = _plan(srv, regions, sketch, max_retries=0)
    assert plan.colors[0].source == "fallback"
    assert "cut off unread" in plan.colors[0].error
    assert [c.source for c in plan.colors[1:]] == ["vlm"] * (len(regions) - 1)


@pytest.mark.parametrize("layers", [1, 2])
def test_gzip_bombs_are_cut_off_at_the_decoded_size(drawn, layers):
    # #26 item 2: the cap counted compressed bytes; a 100 KB reply that inflates to
    # 100 MiB (or a 1 KB one that inflates twice) peaked at gigabytes
    import gzip
    import tracemalloc

    sketch, regions = drawn
    body = gzip.compress(bytes(100 << 20), 9)
    if layers == 2:
        body = gzip.compress(body, 9)
    assert len(body) < MAX_REPLY_BYTES
    encoding = ", ".join(["gzip"] * layers)
    script = {0: ("raw", 200, {"Content-Type": "application/json",
                               "Content-Encoding": encoding}, body)}
    tracemalloc.start()
    try:
        with ChatServer(lambda b, n: script.get(n, ("content", answer()))) as srv:
            plan = _plan(srv, regions, sketch, max_retries=0)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert plan.colors[0].source == "fallback"
    assert "cut off unread" in plan.colors[0].error
    assert [c.source for c in plan.colors[1:]] == ["vlm"] * (len(regions) - 1)
    assert peak < 8 * MAX_REPLY_BYTES  # a few copies of the cap, not the inflated body


def test_a_gzipped_answer_is_decoded(drawn):
    import gzip

    sketch, regions = drawn
    data = gzip.compress(json.dumps(completion(answer(h=123), "m")).encode())
    script = {0: ("raw", 200, {"Content-Type": "application/json",
                               "Content-Encoding": "gzip"}, data)}
    with ChatServer(lambda b, n: script.get(n, ("content", answer()))) as srv:
        plan = _plan(srv, regions, sketch, max_retries=0)
    assert plan.colors[0].source == "vlm" and plan.colors[0].h == 123.0
    assert "gzip" in srv.headers[0].get("Accept-Encoding", "")


def test_a_huge_invalid_answer_is_not_echoed_back_whole(drawn):
    import texsketch.color.vlm._planner as vlm

    sketch, regions = drawn
    script = {0: ("content", "no json here " * 50_000)}  # 650 KB: under the size cap
    with ChatServer(lambda b, n: script.get(n, ("content", answer()))) as srv:
        plan = _plan(srv, regions, sketch)
    assert plan.colors[0].source == "vlm"
    first, retry = (len(json.dumps(r)) for r in srv.requests[:2])
    assert retry - first < vlm.MAX_ECHO_CHARS + 1000


# item 7: the cache is validated on read ----------------------------------------------------
@pytest.mark.parametrize("entry", [{}, [], {"answer": {}}, "text",
                                   {"answer": {"identified_object": "a", "palette_concept": "b",
                                               "rationale": "c", "h": 9999, "s": 0.5,
                                               "l": 0.5}}])
def test_bad_cache_entries_are_dropped_and_re_asked(drawn, tmp_path, entry):
    sketch, regions = drawn
    cache = tmp_path / "c"
    with ChatServer(lambda b, n: ("content", answer(h=10))) as srv:
        _plan(srv, regions, sketch, cache_dir=cache)
        files = sorted(cache.rglob("*.json"))
        assert len(files) == len(regions)
        for f in files:
            f.write_text(json.dumps(entry))
        plan = _plan(srv, regions, sketch, cache_dir=cache)
    assert all(c.source == "vlm" and c.h == 10 for c in plan)
    assert plan.params["cache_hits"] == 0
    assert len(srv.requests) == 2 * len(regions)
    assert all(json.loads(f.read_text())["answer"]["h"] == 10 for f in files)  # rewritten


# item 8: model text is escaped on the terminal -------------------------------------------
def test_model_text_is_escaped_in_the_colors_table(drawn, tmp_path, capsys):
    from texsketch.cli import main
    from texsketch.io import save_image

    sketch, regions = drawn
    save_image(tmp_path / "s.png", sketch)
    np_labels = regions.labels.astype("uint16")
    save_image(tmp_path / "l.png", np_labels)
    evil = answer(obj="sky\x1b]0;pwned\x07", why="blue\x1b[2J\r\nfake line \u202eevil")
    with ChatServer(lambda b, n: ("content", evil)) as srv:
        rc = main(["colors", str(tmp_path / "s.png"), "--labels", str(tmp_path / "l.png"),
                   "--colors", "vlm", "--vlm-url", srv.base_url, "--vlm-model", "m",
                   "--vlm-cache", str(tmp_path / "c"), "--swatch", "never"])
    out = capsys.readouterr().out
    assert rc == 0
    assert "\x1b" not in out and "\x07" not in out and "\r" not in out and "\u202e" not in out
    assert "sky\\x1b]0;pwned\\x07" in out and "blue\\x1b[2J\\r\\nfake line \\u202eevil" in out
    assert len(out.strip().splitlines()) == len(regions) + 1  # no injected line
