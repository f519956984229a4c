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
    assert all(float(r["coverage"]) == 0 and float(r["ink_kept"]) == 0 for r in blank)
    ours = [r for r in rows if r["method"] == "Ours"]
    assert all(float(r["coverage"]) > 0.95 and float(r["ink_kept"]) > 0.97 for r in ours)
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
    assert "no output matched" in capsys.readouterr().err
    assert main(["evaluate", str(sk), str(tmp_path / "a"), "--method", "x", "--method", "y",
                 "-o", str(tmp_path / "e")]) == 2
    assert "--method" in capsys.readouterr().err
    (tmp_path / "a" / "house.png").write_text("nope")
    assert main(["evaluate", str(sk), str(tmp_path / "a"), "-o", str(tmp_path / "e")]) == 2
    assert "house.png" in capsys.readouterr().err
