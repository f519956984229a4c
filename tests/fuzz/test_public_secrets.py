"""Fuzz catalogue, round two (#26 item 3): nothing secret is derivable from the public form.

The audit recovered the design seed, the study id and the completion code from the
public ``index.html`` with a short script: the names came from one RNG seeded by
``--seed``, the items were listed per sample in ``--method`` order, and every
submission (also from a made-up id) received the one study-wide code.
"""

import csv
import json
import threading
import urllib.request

import pytest

from study.collect import export_responses, make_server
from study.design import completion_code, design_study, example_inputs

METHODS = ("Ours", "Baseline", "Other")


@pytest.fixture(scope="module")
def inputs(tmp_path_factory):
    root = tmp_path_factory.mktemp("inputs")
    return example_inputs(root, stems=("cat", "dog", "fish", "tree"), methods=METHODS)


def _design(root, inputs, seed=0):
    sketches, methods = inputs
    return design_study(methods, sketches=sketches, out_dir=root, samples=4, participants=6,
                        seed=seed, attention_checks=0)


def _public(study_dir):
    page = (study_dir / "index.html").read_text("utf-8")
    return json.loads(page.split('<script type="application/json" id="design">')[1]
                      .split("</script>")[0])


def test_the_seed_does_not_give_the_names_or_the_code(tmp_path, inputs):
    """The attack: rebuild the design with the same seed and read off its secrets."""
    victim = _design(tmp_path / "victim", inputs, seed=0)
    guess = _design(tmp_path / "attacker", inputs, seed=0)  # same inputs, same seed
    assert guess["study_id"] != victim["study_id"]
    assert not set(guess["items"]) & set(victim["items"])
    images = {r["image"] for r in victim["items"].values()}
    assert not images & {r["image"] for r in guess["items"].values()}
    assert completion_code(guess, "p1") != completion_code(victim, "p1")


def test_the_public_order_says_nothing_about_the_method(tmp_path, inputs):
    """Guess each item's method from its place in the page, by both leaks the audit used."""
    listing_hits = square_hits = total = 0
    for k in range(12):
        d = _design(tmp_path / f"s{k}", inputs, seed=0)
        public = _public(tmp_path / f"s{k}")
        methods = d["methods"]
        # leak 1: items listed per sample in --method order
        order = list(public["items"])
        assert order == sorted(order)  # the secret ids' order, unrelated to the methods
        for j, iid in enumerate(order):
            listing_hits += d["items"][iid]["method"] == methods[j % len(methods)]
        # leak 2: the (public) Williams square maps slot p's t-th sample to row (p + t)
        sq = d["counterbalancing"]["square"]
        for p, seq in enumerate(public["slots"]):
            for e in seq:
                t = [x["item"] for x in seq].index(e["item"]) // len(methods)
                guessed = methods[sq[(p + t) % len(sq)][e["position"] - 1]]
                square_hits += d["items"][e["item"]]["method"] == guessed
                total += 1
    n_items = 12 * 4 * len(METHODS)
    # chance is 1/3; the old design gave 100 % by both
    assert listing_hits < 0.6 * n_items
    assert square_hits < 0.6 * total


def _submission(d, participant):
    seq = d["participants"][0]["sequence"]
    return {"study_id": d["study_id"], "participant": participant, "slot": 0, "attention": [],
            "ratings": [{"item": e["item"], "criterion": c["key"], "rating": 4, "rt_ms": 900,
                         "position": e["position"]} for e in seq for c in d["criteria"]]}


def test_codes_are_per_participant_and_the_export_verifies_them(tmp_path, inputs):
    d = _design(tmp_path / "study", inputs)
    srv = make_server(tmp_path / "study", port=0)
    t = threading.Thread(target=srv.serve_forever, kwargs={"poll_interval": 0.05})
    t.start()
    codes = {}
    try:
        for pid in ("real-1", "made-up"):
            req = urllib.request.Request(srv.url + "api/submit",
                                         json.dumps(_submission(d, pid)).encode(),
                                         {"Content-Type": "application/json"})
            with urllib.request.urlopen(req, timeout=10) as r:
                codes[pid] = json.load(r)["completion_code"]
    finally:
        srv.close()
        t.join()
    assert codes["real-1"] != codes["made-up"]  # a made-up id's code fits nobody else
    assert codes == {p: completion_code(d, p) for p in codes}
    out = tmp_path / "responses.csv"
    export_responses(tmp_path / "study", out)
    with open(out, newline="", encoding="utf-8") as f:
        exported = {(r["participant"], r["completion_code"]) for r in csv.DictReader(f)}
    assert exported == set(codes.items())


def test_an_old_design_keeps_its_study_wide_code(tmp_path, inputs):
    d = _design(tmp_path / "study", inputs)
    old = {k: v for k, v in d.items() if k != "completion_secret"} | {"completion_code": "OLD1"}
    assert completion_code(old, "anyone") == "OLD1"
