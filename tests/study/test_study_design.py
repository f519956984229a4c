"""study.design: Williams squares, pairing, blinding, orders, attention checks."""

from __future__ import annotations

import json
import re
from collections import Counter
from itertools import pairwise

import numpy as np
import pytest
from _study_helpers import METHODS, STEMS, make_study

from study.design import load_design, pair_outputs, public_design, williams_square
from study.reference import criterion_keys
from texsketch.errors import InputError


@pytest.mark.parametrize("n", [2, 3, 4, 5, 6, 7])
def test_williams_square_balance(n):
    sq = williams_square(n)
    rows = 2 * n if n % 2 else n
    assert sq.shape == (rows, n)
    for r in sq:  # every row a permutation
        assert sorted(r) == list(range(n))
    for col in sq.T:  # every treatment equally often in every position
        assert Counter(col.tolist()) == {t: rows // n for t in range(n)}
    carry = Counter((a, b) for r in sq for a, b in pairwise(r.tolist()))
    # every ordered pair of distinct treatments adjacent equally often
    assert len(carry) == n * (n - 1)
    assert set(carry.values()) == {rows * (n - 1) // (n * (n - 1))}


def test_williams_square_rejects_zero():
    with pytest.raises(InputError, match="n must be"):
        williams_square(0)


def test_pair_outputs_by_stem(image_dirs):
    sketches, dirs = image_dirs
    pairs = pair_outputs(sketches, dirs)
    assert sorted(pairs) == sorted(STEMS)  # 'lonely' has no outputs
    assert pairs["cat"]["outputs"]["Beta"].name == "cat.png"
    assert pairs["cat"]["outputs"]["Beta"].parent == dirs["Beta"]


def test_pair_outputs_needs_two_methods(image_dirs):
    sketches, dirs = image_dirs
    with pytest.raises(InputError, match="at least two methods"):
        pair_outputs(sketches, {"Alpha": dirs["Alpha"]})


def test_design_structure_and_counterbalancing(tmp_path, image_dirs):
    out, d = make_study(tmp_path, image_dirs, samples=4, participants=12, attention_checks=2)
    assert d == load_design(out)
    assert d["methods"] == list(METHODS)
    assert len(d["samples"]) == 4 and len(d["items"]) == 12
    assert [c["key"] for c in d["criteria"]] == list(criterion_keys())
    per_pos = Counter()
    for slot in d["participants"]:
        seq = slot["sequence"]
        items = [e["item"] for e in seq if "item" in e]
        assert sorted(items) == sorted(d["items"])  # every output exactly once
        checks = [k for k, e in enumerate(seq) if "check" in e]
        assert len(checks) == 2 and 0 < checks[0] < checks[1] < len(seq) - 1
        # a sample's outputs come together, in positions 1..3
        rated = [e for e in seq if "item" in e]
        for k in range(0, len(rated), 3):
            block = rated[k : k + 3]
            assert len({d["items"][e["item"]]["sample"] for e in block}) == 1
            assert [e["position"] for e in block] == [1, 2, 3]
            for e in block:
                per_pos[d["items"][e["item"]]["method"], e["position"]] += 1
    # 12 slots x 4 samples = 48 blocks; each method in each position 16 times
    assert per_pos == {(m, p): 16 for m in METHODS for p in (1, 2, 3)}
    # sample orders differ between participants (randomised), and are seeded
    orders = {tuple(d["items"][e["item"]]["sample"] for e in s["sequence"] if "item" in e)
              for s in d["participants"]}
    assert len(orders) > 1


def _unblinded(d):
    """A design with every secret name replaced by what it stands for."""
    items = d["items"]
    return {
        "samples": [r["name"] for r in d["samples"]],
        "checks": d["attention_checks"],
        "slots": [[(items[e["item"]]["sample"], e["position"]) if "item" in e else e["check"]
                   for e in s["sequence"]] for s in d["participants"]],
    }


def test_design_is_seeded_and_its_secrets_are_not(tmp_path, image_dirs):
    _, a = make_study(tmp_path / "a", image_dirs, seed=3)
    _, b = make_study(tmp_path / "b", image_dirs, seed=3)
    _, c = make_study(tmp_path / "c", image_dirs, seed=4)
    assert _unblinded(a) == _unblinded(b)  # the seed fixes selection, orders, checks
    assert _unblinded(a) != _unblinded(c)
    for key in ("study_id", "completion_secret"):  # ... but no secret (#26 item 3)
        assert a[key] != b[key]
    assert not set(a["items"]) & set(b["items"])


def test_form_and_images_are_blinded(tmp_path, image_dirs):
    out, d = make_study(tmp_path, image_dirs)
    html = (out / "index.html").read_text("utf-8")
    payload = html.split('<script type="application/json" id="design">')[1].split("</script>")[0]
    embedded = json.loads(payload)
    assert embedded["study_id"] == d["study_id"]
    for name in (*METHODS, *STEMS):
        assert not re.search(rf"\b{name}\b", html, re.IGNORECASE), name
    for f in (out / "images").iterdir():
        assert not any(s in f.stem for s in STEMS)
    pub = public_design(d)
    assert "methods" not in pub and "expected" not in json.dumps(pub["attention_checks"])
    # the images the form references exist, relative to STUDY_DIR
    for it in pub["items"].values():
        assert (out / it["image"]).is_file() and (out / it["sketch"]).is_file()
    # form is self-contained: no external scripts, styles or hosts
    assert "<script src" not in html and "<link" not in html and "http://" not in html


def test_attention_checks_are_instructed_response(tmp_path, image_dirs):
    _, d = make_study(tmp_path, image_dirs, attention_checks=3)
    for c in d["attention_checks"]:
        assert 1 <= c["expected"] <= 5
        assert f"({c['expected']})" in c["instruction"]
        assert "select" in c["instruction"]


def test_consent_and_criteria_definitions(tmp_path, image_dirs):
    _, d = make_study(tmp_path, image_dirs)
    assert "consent" in d["consent"].lower() and "voluntary" in d["consent"].lower()
    defs = {c["key"]: c["definition"] for c in d["criteria"]}
    assert "color bleeding" in defs["artifact_level"]
    assert "fine line details" in defs["sketch_fidelity"]


@pytest.mark.parametrize(
    ("kw", "match"),
    [
        ({"samples": 9}, r"^samples: 9 requested, but only 5 sketches"),
        ({"samples": 0}, r"^samples: must be in \[1, 1000\], got 0"),
        ({"samples": 2.5}, r"^samples: expected an integer, got 2.5"),
        ({"participants": 0}, r"^participants: must be in \[1, 100000\], got 0"),
        ({"attention_checks": -1}, r"^attention_checks: must be in \[0, 10\], got -1"),
        ({"seed": -1}, r"^seed: expected a non-negative integer, got -1"),
        ({"title": ""}, r"^title: expected 1 to 200 characters"),
    ],
)
def test_design_rejects_bad_input(tmp_path, image_dirs, kw, match):
    with pytest.raises(InputError, match=match):
        make_study(tmp_path, image_dirs, **kw)


def test_design_refuses_non_empty_dir(tmp_path, image_dirs):
    make_study(tmp_path, image_dirs)
    with pytest.raises(InputError, match="not empty"):
        make_study(tmp_path, image_dirs)


def test_load_design_errors(tmp_path):
    with pytest.raises(InputError, match="not found"):
        load_design(tmp_path)
    (tmp_path / "design.json").write_text("{bad")
    with pytest.raises(InputError, match="not valid JSON"):
        load_design(tmp_path)


def test_positions_use_square_rows(tmp_path, image_dirs):
    _, d = make_study(tmp_path, image_dirs, samples=3, participants=6)
    sq = np.array(d["counterbalancing"]["square"])
    idx = {m: i for i, m in enumerate(d["counterbalancing"]["labels"])}
    assert sorted(idx) == sorted(d["methods"])
    for p, slot in enumerate(d["participants"]):
        rated = [e for e in slot["sequence"] if "item" in e]
        for t in range(3):
            row = [idx[d["items"][e["item"]]["method"]] for e in rated[3 * t : 3 * t + 3]]
            assert row == sq[(p + t) % len(sq)].tolist()
