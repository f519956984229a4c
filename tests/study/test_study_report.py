"""study.report: Table 1 (Markdown/LaTeX layout, bold best), chart, JSON."""

from __future__ import annotations

import json

from study.reference import reference_means
from study.report import table_latex, table_markdown, write_report

CRITS = ["color_consistency", "overall_aesthetics", "semantic_correctness", "sketch_fidelity",
         "artifact_level"]


def _results(means, simulated=False):
    """A minimal results dict with the given means and +-0.1 intervals."""
    mos = []
    for m, row in means.items():
        for c in CRITS:
            v = row[c]
            ci = {"lo": v - 0.1, "hi": v + 0.1}
            mos.append({"method": m, "criterion": c, "mean": v,
                        "ci": {"naive": ci, "bootstrap": ci, "mixed": ci}})
    return {"simulated": simulated, "level": 0.95, "methods": list(means), "criteria": CRITS,
            "default_ci": "mixed", "mos": mos, "ci_assumptions": {}, "participants_in": 40,
            "participants_analysed": 40, "samples": 15, "ratings": 9000,
            "attention": {"available": False, "participants": 40, "failed": 0,
                          "failed_ids": []},
            "bt500": {"rejected": [], "applied": False}, "comparisons": {}}


def test_latex_table_reproduces_paper_layout():
    tex = table_latex(_results(reference_means()))
    body = [ln.strip() for ln in tex.splitlines()]
    assert r"\begin{tabular}{l||ccccc}" in body
    assert body.index(r"\toprule") < body.index(r"\midrule") < body.index(r"\bottomrule")
    assert (r"\multirow{2}{*}{Methods} & \makecell{Color\\consistency} & "
            r"\makecell{Overall\\aesthetics} & \makecell{Semantic\\correctness} & "
            r"\makecell{Sketch\\fidelity} & \makecell{Artifact\\level} \\") in body
    # the paper's rows, with the paper's bold cells (Ours best everywhere)
    assert r"ColorizeDiffusionXL & 3.59 & 3.45 & 3.17 & 3.37 & 3.34 \\" in body
    assert r"SketchDeco & 3.23 & 3.20 & 2.78 & 2.96 & 2.99 \\" in body
    assert (r"Ours & \textbf{3.66} & \textbf{3.55} & \textbf{3.47} & \textbf{3.70} & "
            r"\textbf{3.66} \\") in body
    assert "SIMULATED" not in tex


def test_bold_marks_best_per_criterion_and_ties():
    means = {"A": dict.fromkeys(CRITS, 3.0), "B": dict.fromkeys(CRITS, 2.0)}
    means["B"]["artifact_level"] = 3.5
    means["B"]["color_consistency"] = 3.001  # ties with A at two decimals: both bold
    md = table_markdown(_results(means))
    rows = md.splitlines()
    assert rows[2] == "| A | **3.00** | **3.00** | **3.00** | **3.00** | 3.00 |"
    assert rows[3] == "| B | **3.00** | 2.00 | 2.00 | 2.00 | **3.50** |"


def test_latex_escapes_method_names():
    means = {"Ours_v2 & co": dict.fromkeys(CRITS, 3.0), "B": dict.fromkeys(CRITS, 2.0)}
    assert r"Ours\_v2 \& co" in table_latex(_results(means))


def test_write_report_simulated_everywhere(tmp_path):
    files = write_report(_results(reference_means(), simulated=True), tmp_path)
    assert "SIMULATED" in files["table_md"].read_text()
    assert "SIMULATED" in files["table_tex"].read_text()
    assert "SIMULATED" in files["report"].read_text()
    res = json.loads(files["results"].read_text())
    assert res["simulated"] is True and len(res["paper_reference"]["disagreements"]) == 2
    assert files["bars_png"].stat().st_size > 1000 and files["bars_pdf"].stat().st_size > 1000


def test_bar_chart_bytes_reproducible(tmp_path):
    """Two renderings a second apart give the same PDF and PNG (no timestamps)."""
    import time

    from study.report import bar_chart

    results = _results(reference_means())
    a, b = [tmp_path / "a.pdf", tmp_path / "a.png"], [tmp_path / "b.pdf", tmp_path / "b.png"]
    bar_chart(results, a)
    time.sleep(1.1)
    bar_chart(results, b)
    assert [p.read_bytes() for p in a] == [p.read_bytes() for p in b]
