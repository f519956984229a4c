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
