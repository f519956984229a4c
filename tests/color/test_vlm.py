import base64
import io
import json
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image
from scipy import ndimage as ndi
from skimage.segmentation import find_boundaries
from vlm_server import FAMILY_HSL, ChatServer, answer, labelled_reply

from texsketch.color import hsl_to_rgb, plan_colors
from texsketch.color._heuristic import processing_order
from texsketch.color.vlm import (
    CATEGORY_LINE,
    EMPTY_HISTORY,
    HISTORY_PLACEHOLDER,
    parse_answer,
    region_image,
    user_prompt,
)
from texsketch.errors import InputError
from texsketch.metrics import color_family, labelled_set, semantic_plausibility
from texsketch.segmentation import Regions, segment

# The appendix of the paper, copied by hand (independent of the package data file).
SYSTEM = """You are an expert anime, illustration, and abstract art colorist. You are handed a sketch where ONE specific region is highlighted in a vibrant bright red overlay with a dark red border.

Your goal is to color the image beautifully and dynamically, segment by segment.

CRITICAL PIPELINE RULES:
1. Look ONLY at the area covered by the bright red mask.
2. Identify the object. 
   - If concrete: Identify the exact semantic object (e.g., "hair", "skin", "jacket").
   - If abstract/surreal: Identify its compositional role (e.g., "foreground geometric shape", "flowing background ribbon", "negative space").
3. Determine the color strategy:
   - For concrete items: Use natural/logical colors (e.g., human skin tones, matching hair).
   - For abstract items: Establish a cohesive but highly varied conceptual color palette (e.g., neon cyberpunk, pastel vaporwave, vibrant primary colors). 
4. Review the history to maintain harmony, but strictly enforce contrast. If the image is abstract, YOU MUST NOT color distinct overlapping shapes with the same hue. Force yourself to pick a contrasting color from your palette.

Output format must be strictly raw JSON:
{
  "identified_object": "<what physical object or abstract shape is inside the red mask>",
  "palette_concept": "<e.g., 'earth tones', 'neon', 'concrete realistic'>",
  "H": <0-360>,
  "S": <0-100>,
  "L": <0-100>,
  "rationale": "<short justification explaining why this color provides good contrast or logical matching>"
}"""  # noqa: E501, W291

USER_HEAD = """Analyze the image. One segment is highlighted with a red overlay.

--- ALREADY COLORED SECTOR HISTORY ---

"""
USER_TAIL = """

-------------------------------------

TASKS:
1. What is the object inside the red highlight? write it down in 'identified_object'.
2. Choose an appropriate HSL color. If it is skin or hair, use human-natural tones. If it matches a previous segment's item type, make it match or harmonize.
3. Return the JSON structure."""  # noqa: E501


def drawn_sketch():
    """A face drawn in black lines: sketch (1 = paper) and its regions (lines unassigned)."""
    lab = np.full((96, 128), 5, np.int32)
    yy, xx = np.mgrid[:96, :128]
    lab[(yy - 48) ** 2 + (xx - 64) ** 2 <= 40**2] = 1
    lab[(yy - 38) ** 2 + (xx - 48) ** 2 <= 7**2] = 2
    lab[(yy - 38) ** 2 + (xx - 80) ** 2 <= 7**2] = 3
    lab[52:66, 58:70] = 4
    lines = find_boundaries(lab, mode="thick")
    sketch = np.ones(lab.shape, np.float32)
    sketch[lines] = 0.0
    lab[lines] = 0
    return sketch, Regions.from_labels(lab)


ANSWERS = {
    1: ("skin", 25, 60, 75),
    5: ("background", 200, 40, 85),
    2: ("eye", 210, 70, 40),
    3: ("eye", 210, 70, 40),
    4: ("nose", 15, 55, 65),
}


def _image_of(body):
    parts = body["messages"][1]["content"]
    url = next(p["image_url"]["url"] for p in parts if p["type"] == "image_url")
    assert url.startswith("data:image/png;base64,")
    png = base64.b64decode(url.split(",", 1)[1])
    assert png[:8] == b"\x89PNG\r\n\x1a\n"
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB")).astype(int)


def _text_of(body):
    parts = body["messages"][1]["content"]
    return next(p["text"] for p in parts if p["type"] == "text")


def _target(sketch, regions, img):
    """The region whose mask is exactly the red-dominated pixels of the picture."""
    red = (img[..., 0] - np.maximum(img[..., 1], img[..., 2])) > 60
    hits = [r.id for r in regions if np.array_equal(red, regions.labels == r.id)]
    assert len(hits) == 1
    return hits[0], red


def _by_target(sketch, regions):
    def reply(body, n):
        rid, _ = _target(sketch, regions, _image_of(body))
        obj, h, s, l = ANSWERS[rid]
        return ("content", answer(obj, h, s, l, why=f"region {rid}"))

    return reply


def _run(server, sketch, regions, tmp_path, **kw):
    kw = {"base_url": server.base_url, "model": "qwen2.5-vl-test", "cache_dir": tmp_path / "c",
          "backoff": 0.01, "timeout": 5.0} | kw
    return plan_colors(sketch, regions, method="vlm", seed=0, **kw)


def test_package_prompts_are_the_appendix_verbatim():
    from texsketch.color.vlm import HISTORY_PLACEHOLDER, system_prompt

    assert system_prompt() == SYSTEM
    assert user_prompt.__module__
    template = USER_HEAD + HISTORY_PLACEHOLDER + USER_TAIL
    from texsketch.color.vlm import prompt_text as _prompt

    assert _prompt("user") == template


def test_protocol_prompts_overlay_and_history(tmp_path):
    sketch, regions = drawn_sketch()
    with ChatServer(_by_target(sketch, regions)) as srv:
        plan = _run(srv, sketch, regions, tmp_path)
    order = processing_order(regions)
    assert len(srv.requests) == len(order)
    assert set(srv.paths) == {"/v1/chat/completions"}
    seen = []
    for k, (body, rid) in enumerate(zip(srv.requests, order, strict=True)):
        assert body["model"] == "qwen2.5-vl-test"
        assert body["messages"][0] == {"role": "system", "content": SYSTEM}
        assert body["response_format"]["type"] == "json_schema"
        img = _image_of(body)
        assert img.shape[:2] == sketch.shape
        target, red = _target(sketch, regions, img)
        assert target == rid  # largest first, exactly this region in red
        mask = regions.labels == rid
        edge = mask & ~ndi.binary_erosion(mask, structure=np.ones((3, 3)))
        dark = red & (img[..., 0] < 160)
        assert dark[edge].all() and not (dark & ~mask).any()  # dark red border, inside
        bright = red & ~dark
        assert (img[bright][:, 0] >= 250).all()  # bright red overlay on white paper
        outside = ~mask
        np.testing.assert_array_equal(img[outside][:, 0], img[outside][:, 1])  # gray elsewhere
        text = _text_of(body)
        assert text.startswith(USER_HEAD) and text.endswith(USER_TAIL)
        history = text[len(USER_HEAD) : -len(USER_TAIL)]
        if k == 0:
            assert history == EMPTY_HISTORY
        else:
            lines = history.split("\n")
            assert len(lines) == k
            for n, (line, prev) in enumerate(zip(lines, seen, strict=True), start=1):
                obj, h, s, l = ANSWERS[prev]
                head, rec = line.split(": ", 1)
                assert head == f"{n}. region {prev}"
                assert json.loads(rec) == {
                    "identified_object": obj, "palette_concept": "test palette",
                    "H": h, "S": s, "L": l, "rationale": f"region {prev}",
                }
        seen.append(rid)
    assert [c.region_id for c in plan] == order
    for c in plan:
        obj, h, s, l = ANSWERS[c.region_id]
        assert (c.identified_object, c.h, c.s, c.l) == (obj, h, s / 100, l / 100)
        assert c.source == "vlm" and c.error is None
    assert plan.params["requests"] == len(order) and plan.params["cache_hits"] == 0


@pytest.mark.parametrize(
    "text",
    [
        "```json\n" + answer(h=100, s=20, l=30) + "\n```",
        "Here is the color for the region:\n" + answer(h=100, s=20, l=30) + "\nHope it helps!",
        'Thinking... {not json} then ```\n{"identified_object": "x", "palette_concept": "p",'
        ' "h": "100", "s": "20%", "l": 30, "rationale": "r"}\n```',
    ],
)
def test_tolerant_parsing_needs_one_request(text, tmp_path):
    sketch, regions = drawn_sketch()
    with ChatServer(lambda body, n: ("content", text)) as srv:
        plan = _run(srv, sketch, regions, tmp_path, cache_dir=False)
    assert len(srv.requests) == len(regions)
    assert all((c.h, c.s, c.l, c.source) == (100.0, 0.2, 0.3, "vlm") for c in plan)


def test_out_of_range_is_retried_with_the_error_stated(tmp_path):
    sketch, regions = drawn_sketch()

    def reply(body, n):
        if len(body["messages"]) == 2:
            return ("content", answer(h=400, s=150, l=50))
        return ("content", answer(h=40, s=50, l=50))

    with ChatServer(reply) as srv:
        plan = _run(srv, sketch, regions, tmp_path, cache_dir=False)
    assert len(srv.requests) == 2 * len(regions)
    retry = srv.requests[1]["messages"]
    assert retry[2] == {"role": "assistant", "content": answer(h=400, s=150, l=50)}
    assert retry[3]["role"] == "user" and "H = 400 is outside [0, 360]" in retry[3]["content"]
    assert all(c.source == "vlm" and c.h == 40.0 for c in plan)
    assert plan.params["retries"] == len(regions)


def test_persistent_garbage_falls_back_and_the_run_goes_on(tmp_path):
    sketch, regions = drawn_sketch()
    order = processing_order(regions)
    bad = order[1]

    def reply(body, n):
        rid, _ = _target(sketch, regions, _image_of(body))
        if rid == bad:
            return ("content", "I cannot see any red region, sorry.")
        return _by_target(sketch, regions)(body, n)

    with ChatServer(reply) as srv:
        plan = _run(srv, sketch, regions, tmp_path, max_retries=2)
    assert len(srv.requests) == len(order) - 1 + 3  # 1 + 2 retries for the bad region
    fb = plan[bad]
    assert fb.source == "fallback"
    assert "no JSON object found" in fb.error and "3 attempt(s)" in fb.error
    assert 0.40 <= fb.l <= 0.80  # the heuristic's range
    others = [c for c in plan if c.region_id != bad]
    assert all(c.source == "vlm" for c in others)
    # the fallback color enters the history of the later regions
    later = _text_of(srv.requests[-1])
    assert f"region {bad}: " in later
    assert plan.params["fallbacks"] == 1


def test_http_500_and_stalls_are_retried_with_backoff(tmp_path):
    sketch, regions = drawn_sketch()
    script = {0: ("status", 500, "boom"), 1: ("status", 503, "busy")}

    def reply(body, n):
        if n in script:
            return script[n]
        if n == 2:
            return ("stall", 3.0, answer())  # longer than the client's timeout
        return ("content", answer())

    with ChatServer(reply) as srv:
        plan = _run(srv, sketch, regions, tmp_path, timeout=1.0, cache_dir=False)
    assert len(srv.requests) == len(regions) + 3
    assert all(c.source == "vlm" for c in plan)
    assert plan.params["retries"] == 3


def test_server_down_falls_back_for_every_region(tmp_path):
    sketch, regions = drawn_sketch()
    with ChatServer(lambda b, n: ("status", 500, "down")) as srv:
        plan = _run(srv, sketch, regions, tmp_path, max_retries=1)
    assert len(srv.requests) == 2 * len(regions)
    assert all(c.source == "fallback" and "HTTP 500" in c.error for c in plan)
    heur = plan_colors(None, regions, seed=0)
    assert [c.hsl for c in plan] == [c.hsl for c in heur]  # the offline planner's colors


def test_response_format_downgrade(tmp_path):
    sketch, regions = drawn_sketch()

    def reply(body, n):
        rf = body.get("response_format")
        if rf is not None:
            return ("status", 400, f"response_format {rf['type']} is not supported")
        return ("content", answer())

    with ChatServer(reply) as srv:
        plan = _run(srv, sketch, regions, tmp_path, cache_dir=False)
    kinds = [b.get("response_format", {}).get("type") for b in srv.requests]
    assert kinds == ["json_schema", "json_object", None] + [None] * (len(regions) - 1)
    assert plan.params["response_format"] == "none"
    assert all(c.source == "vlm" for c in plan)


def test_response_format_rejected_with_http_500_message(tmp_path):
    sketch, regions = drawn_sketch()

    def reply(body, n):
        rf = body.get("response_format")
        if rf is not None and rf["type"] == "json_schema":
            return ("status", 500, "failed to parse grammar from json_schema")
        return ("content", answer())

    with ChatServer(reply) as srv:
        plan = _run(srv, sketch, regions, tmp_path, cache_dir=False)
    kinds = [b.get("response_format", {}).get("type") for b in srv.requests]
    assert kinds == ["json_schema"] + ["json_object"] * len(regions)
    assert plan.params["response_format"] == "json_object"


def test_cache_second_run_makes_zero_requests(tmp_path):
    sketch, regions = drawn_sketch()
    with ChatServer(_by_target(sketch, regions)) as srv:
        first = _run(srv, sketch, regions, tmp_path)
        n = len(srv.requests)
        second = _run(srv, sketch, regions, tmp_path)
        assert len(srv.requests) == n  # zero requests
        assert second.colors == first.colors
        assert second.params["cache_hits"] == len(regions) and second.params["requests"] == 0
        _run(srv, sketch, regions, tmp_path, model="another-model")
        assert len(srv.requests) == 2 * n  # a different model is a different key


def test_client_side_resize_bounds_the_picture(tmp_path):
    lab = np.zeros((600, 1000), np.int32)
    lab[100:500, 100:900] = 1
    regions = Regions.from_labels(lab)
    sketch = np.ones(lab.shape, np.float32)
    with ChatServer(lambda b, n: ("content", answer())) as srv:
        _run(srv, sketch, regions, tmp_path, max_side=256, cache_dir=False)
    img = _image_of(srv.requests[0])
    assert img.shape[:2] == (154, 256)
    red = (img[..., 0] - img[..., 1]) > 60
    np.testing.assert_array_equal(red[40:128, 26:230], True)
    assert not red[:20].any()


def test_environment_variables(tmp_path, monkeypatch):
    sketch, regions = drawn_sketch()
    with ChatServer(lambda b, n: ("content", answer())) as srv:
        monkeypatch.setenv("TEXSKETCH_VLM_BASE_URL", srv.base_url)
        monkeypatch.setenv("TEXSKETCH_VLM_MODEL", "env-model")
        monkeypatch.setenv("OPENAI_API_KEY", "sk-test-123")
        plan_colors(sketch, regions, method="vlm", cache_dir=False)
    assert srv.requests[0]["model"] == "env-model"
    headers = {k.lower(): v for k, v in srv.headers[0].items()}
    assert headers["authorization"] == "Bearer sk-test-123"
    monkeypatch.delenv("TEXSKETCH_VLM_BASE_URL")
    with pytest.raises(InputError, match="base_url: no VLM endpoint"):
        plan_colors(sketch, regions, method="vlm")


@pytest.mark.parametrize(("code", "match"), [(401, "api_key: rejected"), (404, "model: 'm'")])
def test_configuration_errors_stop_the_run(code, match, tmp_path):
    sketch, regions = drawn_sketch()
    with ChatServer(lambda b, n: ("status", code, "nope")) as srv:
        with pytest.raises(InputError, match=match):
            _run(srv, sketch, regions, tmp_path, model="m")
    assert len(srv.requests) == 1


def test_fallback_options_are_refused_before_any_request(tmp_path):
    sketch, regions = drawn_sketch()
    with ChatServer(lambda b, n: ("content", answer())) as srv:
        with pytest.raises(InputError, match=r"^contrast: must be in \[0, 100\], got 500$"):
            _run(srv, sketch, regions, tmp_path, contrast=500)
    assert srv.requests == []


def test_missing_transport_is_one_line_naming_the_extra(monkeypatch):
    sketch, regions = drawn_sketch()
    monkeypatch.setitem(sys.modules, "httpcore", None)  # import httpcore raises ImportError
    with pytest.raises(InputError) as e:
        plan_colors(sketch, regions, method="vlm", base_url="http://127.0.0.1:9", model="m")
    assert str(e.value) == "method 'vlm' needs httpcore: pip install 'texsketch[vlm]'"


def test_region_image_unit():
    sketch = np.ones((10, 10), np.float32)
    sketch[0] = 0.0
    mask = np.zeros((10, 10), bool)
    mask[2:8, 2:8] = True
    img = region_image(sketch, mask, border=2).astype(int)
    assert img[0, 0].tolist() == [0, 0, 0] and img[9, 9].tolist() == [255, 255, 255]
    assert img[2, 2].tolist() == [128, 0, 0] and img[3, 4].tolist() == [128, 0, 0]
    assert img[4, 4].tolist() == [255, 89, 89]  # 0.35 white + 0.65 red


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("", "empty"),
        ("no json here", "no JSON object"),
        ('{"H": 1, "S": 2, "L": 3}', "lacks the key"),
        (answer(s=-1), "S = -1 is outside"),
        (answer(l=101), "L = 101 is outside"),
        (answer(h="red"), "H must be a number"),
        (answer(obj=5), "identified_object must be a string"),
    ],
)
def test_parse_answer_rejects(text, match):
    with pytest.raises(ValueError, match=match):
        parse_answer(text)


def test_parse_answer_converts_scale():
    got = parse_answer(answer(h=360, s=100, l=0))
    assert (got["h"], got["s"], got["l"]) == (0.0, 1.0, 0.0)


def test_backoff_doubles_and_is_not_used_for_invalid_answers(tmp_path, monkeypatch):
    import texsketch.color.vlm._planner as vlm

    sleeps = []
    monkeypatch.setattr(vlm, "_sleep", sleeps.append)
    sketch, regions = drawn_sketch()
    script = {0: ("status", 500, "a"), 1: ("status", 502, "b"), 2: ("status", 429, "c"),
              3: ("content", "garbage")}

    def reply(body, n):
        return script.get(n, ("content", answer()))

    with ChatServer(reply) as srv:
        plan = _run(srv, sketch, regions, tmp_path, backoff=0.5, max_retries=4,
                    cache_dir=False)
    assert sleeps == [0.5, 1.0, 2.0]  # after each transient error; none after "garbage"
    assert plan.colors[0].source == "vlm"
    assert len(srv.requests) == len(regions) + 4


def test_injected_client(tmp_path):
    from texsketch.color.vlm import ChatClient

    sketch, regions = drawn_sketch()
    with ChatServer(lambda b, n: ("content", answer(h=5))) as srv:
        client = ChatClient(srv.base_url, "k", timeout=5, headers={"X-Team": "vision"})
        try:
            plan = plan_colors(sketch, regions, method="vlm", client=client, model="x",
                               cache_dir=False)
        finally:
            client.close()
    assert all(c.h == 5.0 for c in plan)
    assert plan.params["base_url"].startswith(srv.base_url)
    sent = [{k.lower(): v for k, v in h.items()} for h in srv.headers]
    assert all(h["x-team"] == "vision" and h["authorization"] == "Bearer k" for h in sent)


def test_unreachable_server_falls_back_without_retrying_every_region(tmp_path, monkeypatch):
    import socket

    import texsketch.color.vlm._planner as vlm

    sleeps = []
    monkeypatch.setattr(vlm, "_sleep", sleeps.append)
    with socket.socket() as s:  # a port with nothing listening
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    sketch, regions = drawn_sketch()
    plan = plan_colors(sketch, regions, method="vlm", base_url=f"http://127.0.0.1:{port}/v1",
                       model="m", api_key="k", cache_dir=False, max_retries=2, timeout=5)
    assert [c.source for c in plan] == ["fallback"] * len(regions)
    assert "after 3 attempt(s)" in plan.colors[0].error  # the first region tried in full
    assert all("server unusable" in c.error and "not retried" in c.error
               for c in plan.colors[1:])
    assert len(sleeps) == 2  # backoff only while trying the first region


def test_the_labelled_fake_checks_the_plumbing_end_to_end():
    """bench_semantic's 'vlm (fake)' row: a real HTTP server answers each request with the
    labelled colour of the region its picture highlights, so a plan scores 1.0 only if
    every picture highlights the region the planner files the answer under."""
    for fam, (h, s, l) in FAMILY_HSL.items():
        assert color_family(np.asarray(hsl_to_rgb(h, s / 100, l / 100), float)) == fam
    items = {i.name: i for i in labelled_set()}
    for name in ("cat_face",):
        item = items[name]
        regions = segment(item.image())
        with ChatServer(labelled_reply(item, regions)) as server:
            plan = plan_colors(item.image(), regions, method="vlm", base_url=server.base_url,
                               model="fake", cache_dir=False, category=item.category)
        assert {c.source for c in plan} == {"vlm"} and len(server.requests) == len(regions)
        assert semantic_plausibility(plan, regions, item.labels(regions)) == 1.0
        roles = {int(regions.labels[r.at[1], r.at[0]]): r.role for r in item.regions}
        assert {c.region_id: c.identified_object for c in plan} == roles


def test_the_category_is_one_line_before_the_papers_prompt():
    """The user prompt is the paper's verbatim; a known category adds CATEGORY_LINE before
    it (the knowledge base's name for a file stem), an unknown one is said in words, and
    without a category the request carries no such line."""
    paper = (Path(__file__).resolve().parents[2] / "texsketch" / "data" / "prompts"
             / "user.txt").read_text(encoding="utf-8")
    assert user_prompt().startswith(paper.split(HISTORY_PLACEHOLDER)[0])
    lab = np.zeros((40, 40), np.int32)
    lab[4:36, 4:36] = 1
    lab[10:16, 10:16] = 2
    regions = Regions.from_labels(lab)
    sketch = np.ones((40, 40), np.float32)
    sent = {}
    for category in (None, "cat_face", "zorblax_2"):
        with ChatServer(lambda body, n: ("content", answer())) as server:
            plan = plan_colors(sketch, regions, method="vlm", base_url=server.base_url,
                               model="m", cache_dir=False, category=category)
        texts = [part["text"] for body in server.requests for m in body["messages"]
                 if m["role"] == "user" for part in m["content"] if part["type"] == "text"]
        assert len(texts) == 2
        sent[category] = (texts, plan.params["category"])
    plain, _ = sent[None]
    assert all("CONTEXT" not in t for t in plain) and sent[None][1] is None
    for category, said in (("cat_face", "cat"), ("zorblax_2", "zorblax 2")):
        texts, recorded = sent[category]
        line = CATEGORY_LINE.format(category=said)
        assert recorded == said
        for t, p in zip(texts, plain, strict=True):
            assert t == f"{line}\n\n{p}" and t.count("CONTEXT") == 1
