"""The command line: python -m study / texsketch study, end to end."""

from __future__ import annotations

import json
import subprocess
import sys
import urllib.request
from pathlib import Path

import pytest
from _study_helpers import complete_submission

from study.cli import main
from study.design import load_design

pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parents[2]


def test_simulate_analyze_end_to_end(tmp_path, capsys):
    csv_path = tmp_path / "sim.csv"
    assert main(["simulate", "--like-paper", "--seed", "2", "--inattentive", "1",
                 "-o", str(csv_path)]) == 0
    assert main(["analyze", str(csv_path), "-o", str(tmp_path / "rep"), "--bootstrap", "300"]) == 0
    out = capsys.readouterr().out
    assert "SIMULATED" in out
    rep = tmp_path / "rep"
    for name in ("table1.md", "table1.tex", "bars.png", "bars.pdf", "results.json", "report.md"):
        assert (rep / name).stat().st_size > 0, name
    res = json.loads((rep / "results.json").read_text())
    assert res["simulated"] is True and res["attention"]["failed"] == 1
    assert res["paper_reference"]["table1"]["Ours"]["artifact_level"] == 3.66
    for name in ("table1.md", "table1.tex", "report.md"):
        assert "SIMULATED" in (rep / name).read_text(), name
    assert (rep / "bars.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert (rep / "bars.pdf").read_bytes()[:5] == b"%PDF-"
    assert b"SIMULATED" in (rep / "bars.pdf").read_bytes()  # title metadata


@pytest.mark.parametrize(
    "argv",
    [
        ["analyze", "nope.csv", "-o", "x"],
        ["analyze"],
        ["design", "--method", "A", "--sketches", ".", "-o", "x"],
        ["export", "/nonexistent-study", "-o", "x.csv"],
        ["serve", "/nonexistent-study"],
        ["frobnicate"],
    ],
)
def test_user_errors_exit_2_one_line(argv, capsys):
    code = None
    try:
        code = main(argv)
    except SystemExit as e:  # argparse errors
        code = e.code
    assert code == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "error" in err and "Traceback" not in err


def test_design_export_via_cli(tmp_path, image_dirs, capsys):
    sketches, dirs = image_dirs
    out = tmp_path / "st"
    argv = ["design", "--sketches", str(sketches), "--samples", "2", "--participants", "3",
            "--seed", "5", "-o", str(out)]
    for m, d in dirs.items():
        argv += ["--method", f"{m}={d}"]
    assert main(argv) == 0
    d = load_design(out)
    assert d["methods"] == list(dirs) and len(d["samples"]) == 2
    assert main(["export", str(out), "-o", str(tmp_path / "r.csv")]) == 0
    assert (tmp_path / "r.csv").read_text().startswith("participant,sample,method,criterion")


def _run(*args, timeout=120):
    return subprocess.run([sys.executable, *args], cwd=ROOT, capture_output=True, text=True,
                          timeout=timeout, env={"PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin"})


def test_texsketch_study_equals_python_m_study(tmp_path):
    a = _run("-m", "texsketch", "study", "simulate", "--like-paper", "--seed", "4", "-o",
             str(tmp_path / "a.csv"))
    b = _run("-m", "study", "simulate", "--like-paper", "--seed", "4", "-o",
             str(tmp_path / "b.csv"))
    assert a.returncode == b.returncode == 0, a.stderr + b.stderr
    assert (tmp_path / "a.csv").read_bytes() == (tmp_path / "b.csv").read_bytes()
    h = _run("-m", "texsketch", "study", "--help")
    assert h.returncode == 0 and "analyze" in h.stdout
    e = _run("-m", "texsketch", "study", "analyze", str(tmp_path / "missing.csv"), "-o", "x")
    assert e.returncode == 2 and e.stderr.count("\n") == 1


def test_serve_subprocess_binds_localhost(study_dir, tmp_path):
    proc = subprocess.Popen([sys.executable, "-m", "study", "serve", str(study_dir), "--port", "0",
                             "--quiet"], cwd=ROOT, stdout=subprocess.PIPE, text=True,
                            env={"PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin"})
    try:
        line = proc.stdout.readline()
        assert "http://127.0.0.1:" in line, line
        url = line.split(" at ")[1].split(" ")[0]
        d = load_design(study_dir)
        req = urllib.request.Request(url + "api/submit",
                                     data=json.dumps(complete_submission(d)).encode(),
                                     headers={"Content-Type": "application/json"})
        with urllib.request.urlopen(req, timeout=30) as r:
            assert json.loads(r.read())["status"] == "stored"
    finally:
        proc.terminate()
        proc.wait(30)
        proc.stdout.close()
    assert main(["export", str(study_dir), "-o", str(tmp_path / "r.csv")]) == 0
    assert len((tmp_path / "r.csv").read_text().splitlines()) == 1 + len(d["items"]) * 5


def test_keyboard_interrupt_is_130(monkeypatch, capsys):
    import study.cli as cli

    def boom(args):
        raise KeyboardInterrupt

    monkeypatch.setattr(cli, "_simulate", boom)
    assert cli.main(["simulate", "--like-paper", "-o", "x.csv"]) == 130
    assert capsys.readouterr().err.strip() == "interrupted"


# a handful of collected responses: whether the mixed model fits a cell can turn on the last
# bits of the optimiser (it failed on one run of 15 cells and fitted on the next); where it
# does not, the analysis falls back to the bootstrap and says so in this warning (#26 item 17)
@pytest.mark.filterwarnings("ignore:mixed model. cannot be fitted:UserWarning")
def test_collected_pipeline_design_store_export_analyze(tmp_path, image_dirs):
    import numpy as np
    from _study_helpers import make_study

    from study.collect import ResponseStore, validate_submission

    out, d = make_study(tmp_path, image_dirs, samples=4, participants=6)
    store = ResponseStore(out / "responses.sqlite")
    rng = np.random.default_rng(0)
    bias = {"Alpha": 1, "Beta": 0, "Gamma": -1}
    for k in range(12):
        sub = complete_submission(d, slot=k % 6, participant=f"r{k:02d}")
        for r in sub["ratings"]:
            m = d["items"][r["item"]]["method"]
            r["rating"] = int(np.clip(3 + bias[m] + rng.integers(-1, 2), 1, 5))
        assert store.store(validate_submission(sub, d)) == "stored"
    store.close()
    csv_path = tmp_path / "responses.csv"
    assert main(["export", str(out), "-o", str(csv_path)]) == 0
    assert main(["analyze", str(csv_path), "-o", str(tmp_path / "rep"), "--bootstrap", "200",
                 "--ci", "bootstrap"]) == 0
    res = json.loads((tmp_path / "rep" / "results.json").read_text())
    assert res["simulated"] is False and res["methods"] == ["Alpha", "Beta", "Gamma"]
    assert res["participants_analysed"] == 12 and res["default_ci"] == "bootstrap"
    means = {(r["method"], r["criterion"]): r["mean"] for r in res["mos"]}
    assert all(means["Alpha", c] > means["Beta", c] > means["Gamma", c] for c in res["criteria"])
    assert "SIMULATED" not in (tmp_path / "rep" / "table1.tex").read_text()
    assert all(p["reject"] for c in res["comparisons"].values() for p in c["pairwise"])


_WITHOUT_EXTRAS = """
import sys
for m in ("pandas", "matplotlib", "statsmodels", "playwright"):
    sys.modules[m] = None  # importing it raises ImportError, as when the extra is missing
from study.cli import main
sys.exit(main(sys.argv[1:]))
"""


def test_without_the_study_extras(tmp_path):
    """``study --help`` needs no extra; a command that does says which, in one line."""
    def run(*argv):
        return subprocess.run([sys.executable, "-c", _WITHOUT_EXTRAS, *argv], cwd=ROOT,
                              capture_output=True, text=True, timeout=120)

    r = run("--help")
    assert r.returncode == 0 and "analyze" in r.stdout, r.stderr
    csv_path = tmp_path / "r.csv"
    csv_path.write_text("participant,sample,method,criterion,rating\n")
    r = run("analyze", str(csv_path), "-o", str(tmp_path / "rep"))
    assert r.returncode == 2
    assert r.stderr == ("study analyze: error: the study analysis needs pandas: "
                        "pip install 'texsketch[notebooks]'\n")
    r = run("simulate", "--like-paper", "-o", str(tmp_path / "s.csv"))
    assert r.returncode == 2 and r.stderr.endswith("needs pandas: pip install "
                                                   "'texsketch[notebooks]'\n")


def test_bar_chart_without_matplotlib(monkeypatch, tmp_path):
    from study.report import bar_chart
    from texsketch._optional import MissingDependency

    res = {"criteria": ["artifact_level"], "methods": ["A"], "default_ci": "naive",
           "level": 0.95, "mos": [{"method": "A", "criterion": "artifact_level", "mean": 3.0,
                                   "ci": {"naive": {"lo": 2.5, "hi": 3.5}}}]}
    bar_chart(res, [tmp_path / "a.png"])
    assert (tmp_path / "a.png").read_bytes()[:4] == b"\x89PNG"
    monkeypatch.setitem(sys.modules, "matplotlib", None)
    with pytest.raises(MissingDependency, match=r"^the study bar chart needs matplotlib: "):
        bar_chart(res, [tmp_path / "b.png"])
