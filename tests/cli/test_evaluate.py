"""``texsketch evaluate``: metrics of several methods' output folders, CSVs, user errors."""

import csv

import numpy as np
import pytest

from texsketch.cli import main
from texsketch.io import save_image

pytestmark = pytest.mark.slow


def read(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def test_evaluate_methods_and_styles(tmp_path, capsys):
    sk = tmp_path / "sk"
    assert main(["samples", "-o", str(sk), "house", "fish"]) == 0
    for style in ("base", "cel"):
        assert main(["colorize", str(sk), "-o", str(tmp_path / "ours" / style),
                     "--style", style]) == 0
    # another method's outputs: flat white (nothing coloured, lines lost), at 2x size
    other = tmp_path / "other"
    for name in ("house", "fish"):
        save_image(other / f"{name}.png", np.full((1024, 1024, 3), 255, np.uint8))
    (other / "notes.txt").write_text("not an image")
    capsys.readouterr()
    out = tmp_path / "eval"
    assert main(["evaluate", str(sk), str(tmp_path / "ours"), str(other),
                 "--method", "Ours", "--method", "Blank", "-o", str(out)]) == 0
    rows = read(out / "per_image.csv")
    assert {(r["method"], r["style"]) for r in rows} == {("Ours", "base"), ("Ours", "cel"),
                                                         ("Blank", "-")}
    assert len(rows) == 6
    blank = [r for r in rows if r["method"] == "Blank"]
    assert all(float(r["coverage"]) == 0 and float(r["line_fidelity"]) == 0 for r in blank)
    ours = [r for r in rows if r["method"] == "Ours"]
    assert all(float(r["coverage"]) > 0.95 and float(r["line_fidelity"]) > 0.97 for r in ours)
    summary = read(out / "summary.csv")
    cell = next(r for r in summary if (r["method"], r["style"], r["metric"])
                == ("Ours", "cel", "coverage"))
    assert cell["n"] == "2" and float(cell["lo"]) <= float(cell["mean"]) <= float(cell["hi"])
    div = read(out / "diversity.csv")
    assert [r["image"] for r in div] == ["fish", "house"]
    assert all(0 < float(r["style_diversity"]) <= 1 for r in div)
    assert "style_diversity" in capsys.readouterr().out


def test_evaluate_user_errors_exit_2(tmp_path, capsys):
    sk = tmp_path / "sk"
    assert main(["samples", "-o", str(sk), "house"]) == 0
    capsys.readouterr()
    assert main(["evaluate", str(sk), str(tmp_path / "missing"), "-o", str(tmp_path / "e")]) == 2
    assert "not a folder" in capsys.readouterr().err
    (tmp_path / "a").mkdir()
    save_image(tmp_path / "a" / "other_name.png", np.zeros((8, 8, 3), np.uint8))
    assert main(["evaluate", str(sk), str(tmp_path / "a"), "-o", str(tmp_path / "e")]) == 2
    err = capsys.readouterr().err
    assert "none of its 1 image(s) is named like an input" in err
    assert "no OUTPUTS folder holds images named like the inputs" in err
    assert main(["evaluate", str(sk), str(tmp_path / "a"), "--method", "x", "--method", "y",
                 "-o", str(tmp_path / "e")]) == 2
    assert "--method" in capsys.readouterr().err
    (tmp_path / "a" / "house.png").write_text("nope")
    assert main(["evaluate", str(sk), str(tmp_path / "a"), "-o", str(tmp_path / "e")]) == 2
    assert "house.png" in capsys.readouterr().err


def test_evaluate_the_demo_layout_skips_inputs_and_compares_pairs(tmp_path, capsys):
    """The help's own example: ``texsketch evaluate sketches/ out/demo`` (issue #25)."""
    sk, demo = tmp_path / "sketches", tmp_path / "demo"
    names = ["house", "fish", "tree", "cat_face", "car", "teapot"]
    assert main(["samples", "-o", str(sk), *names]) == 0
    assert main(["demo", "-o", str(demo), "--styles", "base,cel", *names]) == 0
    capsys.readouterr()
    out = tmp_path / "eval"
    assert main(["evaluate", str(sk), str(demo), "-o", str(out)]) == 0
    err = capsys.readouterr().err
    assert f"skipped {demo / 'input'}: holds the input sketches themselves" in err
    assert f"skipped {demo}: none of its 1 image(s) is named like an input" in err
    assert "no output for" not in err
    rows = read(out / "per_image.csv")
    assert {r["style"] for r in rows} == {"base", "cel"}
    assert {r["style_diversity"] for r in read(out / "diversity.csv")} and all(
        r["styles"] == "2" for r in read(out / "diversity.csv"))
    pairs = read(out / "pairs.csv")
    assert {(r["a"], r["b"]) for r in pairs} == {("demo/base", "demo/cel")}
    by_metric = {r["metric"]: r for r in pairs}
    assert set(by_metric) == set(__import__("texsketch").metrics.METRICS)
    tex = by_metric["texture_grain"]  # base is textured, cel is flat: all 6 differ
    assert tex["n"] == "6" and float(tex["lo"]) > 0 and float(tex["diff"]) > 0
    assert float(tex["p"]) == pytest.approx(0.03125)  # exact two-sided, n = 6, all positive
    assert float(tex["p_holm"]) >= float(tex["p"])


def test_two_outputs_for_one_input_are_refused_not_guessed(tmp_path, capsys):
    # #26 minor: with house.png and house.jpg, evaluate silently scored one of them
    sk = tmp_path / "sk"
    assert main(["samples", "-o", str(sk), "house"]) == 0
    out = tmp_path / "m"
    out.mkdir()
    save_image(out / "house.png", np.zeros((8, 8, 3), np.uint8))
    save_image(out / "house.jpg", np.zeros((8, 8, 3), np.uint8))
    capsys.readouterr()
    assert main(["evaluate", str(sk), str(out), "-o", str(tmp_path / "e")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [f"texsketch evaluate: error: {out}: two outputs for 'house' "
                   "(house.jpg, house.png); keep one"]
