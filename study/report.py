"""Report files from :func:`study.analysis.analyze`: Table 1, the bar chart, JSON, summary.

``write_report(results, out_dir)`` writes ``table1.md``, ``table1.tex`` (booktabs,
the paper's row and column layout, best mean per criterion in bold), ``bars.png``
and ``bars.pdf`` (criteria in the paper's order with its short labels, one color
per method, 95 % CI error bars of the default interval), ``results.json`` (every
number) and ``report.md`` (screening, intervals and their assumptions, tests).
Everything made from simulated data says so. matplotlib (the ``study`` extra) is
needed by :func:`bar_chart` (and so :func:`write_report`) only.

References
----------
.. [1] TexSketch, §4 "Results and Comparison", Table 1 (tab:comparison) and
   Fig. 4 (fig:mean-rating-bars): the layouts reproduced here.
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from texsketch.extras import require
from texsketch.io import atomic_path, write_text

from .reference import CRITERIA, load_reference

__all__ = ["data_label", "table_markdown", "table_latex", "bar_chart", "report_markdown",
           "write_report", "PAPER_COLORS"]

#: The paper's bar colors (sblue, sorange, sgreen), then matplotlib's cycle.
PAPER_COLORS = ("#4C72B0", "#DD8452", "#55A868", "#C44E52", "#8172B3", "#937860")
_CRIT = {c.key: c for c in CRITERIA}
_LATEX_SPECIAL = {"&": r"\&", "%": r"\%", "$": r"\$", "#": r"\#", "_": r"\_", "{": r"\{",
                  "}": r"\}", "~": r"\textasciitilde{}", "^": r"\textasciicircum{}",
                  "\\": r"\textbackslash{}"}


def _tex(s: str) -> str:
    return "".join(_LATEX_SPECIAL.get(ch, ch) for ch in s)


def _means(results: dict[str, Any]) -> dict[tuple[str, str], float]:
    return {(r["method"], r["criterion"]): r["mean"] for r in results["mos"]}


def _best(results: dict[str, Any]) -> dict[str, set[str]]:
    """Methods whose two-decimal mean is the maximum, per criterion (ties all bold)."""
    means = _means(results)
    best = {}
    for c in results["criteria"]:
        vals = {m: round(means[m, c], 2) for m in results["methods"]}
        top = max(vals.values())
        best[c] = {m for m, v in vals.items() if v == top}
    return best


def data_label(results: dict[str, Any], responses: Path | str | None = None) -> str:
    """One Markdown line saying what the numbers come from: SIMULATED or collected data.

    The label SIMULATED is dropped only when no rating is marked simulated (a
    ``study export`` of real responses has ``source`` = ``collected``); a CSV written by
    ``study simulate`` keeps it wherever it is read from.

    Parameters
    ----------
    results : dict
        :func:`study.analysis.analyze`'s results.
    responses : path-like, optional
        The responses file the results were computed from (named in the label).

    Returns
    -------
    str
        ``**SIMULATED data** ...`` or ``**Responses** from ...``, with the participant,
        sample and rating counts.

    Examples
    --------
    >>> res = {"simulated": False, "participants_in": 3, "participants_analysed": 3,
    ...        "samples": 2, "ratings": 90}
    >>> data_label(res, "responses.csv")
    '**Responses** from `responses.csv`: 3 participants (3 analysed), 2 samples, 90 ratings'
    >>> data_label({**res, "simulated": True}, "simulated.csv")[:21]
    '**SIMULATED data** in'
    """
    counts = (f"{results['participants_in']} participants ({results['participants_analysed']}"
              f" analysed), {results['samples']} samples, {results['ratings']} ratings")
    if results["simulated"]:
        where = f" in `{responses}`" if responses else ""
        return (f"**SIMULATED data**{where} (`study simulate`, shaped like the paper's "
                f"Table 1; not a user study): {counts}")
    return f"**Responses**{f' from `{responses}`' if responses else ''}: {counts}"


def table_markdown(results: dict[str, Any]) -> str:
    """Table 1 as Markdown: methods as rows, criteria as columns, best mean in bold.

    Parameters
    ----------
    results : dict
        :func:`study.analysis.analyze`'s results (``methods``, ``criteria``, ``mos``).

    Returns
    -------
    str
        The table; every method whose two-decimal mean is a criterion's maximum is
        bold (ties all bold), like the paper's Table 1 [1]_.

    References
    ----------
    .. [1] TexSketch, §4 "Results and Comparison", Table 1 (tab:comparison).

    Examples
    --------
    >>> results = {"methods": ["A", "B"], "criteria": ["sketch_fidelity", "artifact_level"],
    ...            "mos": [{"method": m, "criterion": c, "mean": v} for m, c, v in [
    ...                ("A", "sketch_fidelity", 3.701), ("A", "artifact_level", 3.1),
    ...                ("B", "sketch_fidelity", 3.698), ("B", "artifact_level", 3.4)]]}
    >>> print(table_markdown(results))
    | Methods | Sketch fidelity | Artifact level |
    |:--|--:|--:|
    | A | **3.70** | 3.10 |
    | B | **3.70** | **3.40** |
    <BLANKLINE>
    """
    means, best = _means(results), _best(results)
    crits = results["criteria"]
    lines = ["| Methods | " + " | ".join(_CRIT[c].label for c in crits) + " |",
             "|:--|" + "--:|" * len(crits)]
    for m in results["methods"]:
        cells = [f"**{means[m, c]:.2f}**" if m in best[c] else f"{means[m, c]:.2f}"
                 for c in crits]
        lines.append(f"| {m} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def table_latex(results: dict[str, Any], *, label: str = "tab:comparison") -> str:
    r"""Table 1 as LaTeX (booktabs, ``makecell``, ``multirow``), the paper's layout.

    Parameters
    ----------
    results : dict
        :func:`study.analysis.analyze`'s results (``methods``, ``criteria``, ``mos``
        and ``simulated``, which puts "SIMULATED data" in the caption).
    label : str, optional
        The table's ``\label``.

    Returns
    -------
    str
        A ``table`` environment laid out like the paper's Table 1 [1]_ (its caption,
        ``l||c...`` columns, two-line ``\makecell`` headings, best mean in bold);
        method names are escaped.

    References
    ----------
    .. [1] TexSketch, §4 "Results and Comparison", Table 1 (tab:comparison).

    Examples
    --------
    >>> results = {"methods": ["A", "B"], "criteria": ["sketch_fidelity", "artifact_level"],
    ...            "mos": [{"method": m, "criterion": c, "mean": v} for m, c, v in [
    ...                ("A", "sketch_fidelity", 3.701), ("A", "artifact_level", 3.1),
    ...                ("B", "sketch_fidelity", 3.698), ("B", "artifact_level", 3.4)]]}
    >>> tex = table_latex(results)
    >>> print(*tex.splitlines()[7:13], sep="\n")
        \begin{tabular}{l||cc}
            \toprule
            \multirow{2}{*}{Methods} & \makecell{Sketch\\fidelity} & \makecell{Artifact\\level} \\
            \midrule
            A & \textbf{3.70} & 3.10 \\
            B & \textbf{3.70} & \textbf{3.40} \\
    """
    means, best = _means(results), _best(results)
    crits = results["criteria"]
    sim = results.get("simulated")
    cap = ("Mean opinion scores from the user study for each evaluation criterion, where "
           "higher scores indicate better perceptual quality.")
    if sim:
        cap = "SIMULATED data (not a real study). " + cap
    head = " & ".join(r"\makecell{" + r"\\".join(_tex(w) for w in _CRIT[c].label.split(" ", 1))
                      + "}" for c in crits)
    rows = []
    for m in results["methods"]:
        cells = [rf"\textbf{{{means[m, c]:.2f}}}" if m in best[c] else f"{means[m, c]:.2f}"
                 for c in crits]
        rows.append(f"        {_tex(m)} & " + " & ".join(cells) + r" \\")
    return "\n".join([
        r"% requires \usepackage{booktabs,makecell,multirow}",
        r"\begin{table}[t]",
        r"    \centering",
        r"    \scriptsize",
        rf"    \caption{{{cap}}}",
        r"    \setlength{\tabcolsep}{4pt}",
        rf"    \label{{{label}}}",
        r"    \begin{tabular}{l||" + "c" * len(crits) + "}",
        r"        \toprule",
        r"        \multirow{2}{*}{Methods} & " + head + r" \\",
        r"        \midrule",
        *rows,
        r"        \bottomrule",
        r"    \end{tabular}",
        r"\end{table}",
        "",
    ])


def bar_chart(results: dict[str, Any], paths: Sequence[Path | str], *,
              ci: str | None = None) -> None:
    r"""The bar chart (PNG/PDF by suffix): MOS per criterion and method with CI error bars.

    The paper's Fig. 4 [1]_: criteria in its order with its short labels, one bar per
    method in :data:`PAPER_COLORS`, y from 1 to 5, the interval ``ci`` as error bars.

    Parameters
    ----------
    results : dict
        :func:`study.analysis.analyze`'s results (``methods``, ``criteria``, ``mos``
        with its ``ci``, ``level``, ``default_ci``, ``simulated``).
    paths : sequence of path-like
        Files to write; the suffix (``.png``, ``.pdf``, ...) picks the format.
    ci : {"naive", "bootstrap", "mixed"}, optional
        The interval to draw (default: ``results["default_ci"]``).

    Raises
    ------
    MissingDependency
        Without matplotlib.

    References
    ----------
    .. [1] TexSketch, §4 "Results and Comparison", Fig. 4 (fig:mean-rating-bars).

    Examples
    --------
    >>> import tempfile
    >>> results = {"methods": ["A", "B"], "criteria": ["sketch_fidelity"], "level": 0.95,
    ...            "default_ci": "naive", "mos": [
    ...                {"method": m, "criterion": "sketch_fidelity", "mean": v,
    ...                 "ci": {"naive": {"lo": v - 0.1, "hi": v + 0.1}}}
    ...                for m, v in (("A", 3.7), ("B", 3.0))]}
    >>> tmp = tempfile.TemporaryDirectory()
    >>> bar_chart(results, [Path(tmp.name) / "bars.png"])
    >>> (Path(tmp.name) / "bars.png").read_bytes()[:4]
    b'\x89PNG'
    >>> tmp.cleanup()
    """
    matplotlib = require("matplotlib", purpose="the study bar chart")
    matplotlib.use("Agg", force=False)
    plt = require("matplotlib.pyplot", purpose="the study bar chart")
    ci = ci or results["default_ci"]
    crits, methods = results["criteria"], results["methods"]
    cell = {(r["method"], r["criterion"]): r for r in results["mos"]}
    x = np.arange(len(crits))
    width = 0.8 / len(methods)
    fig, ax = plt.subplots(figsize=(6.4, 3.0), dpi=150)
    for i, m in enumerate(methods):
        mean = np.array([cell[m, c]["mean"] for c in crits])
        lo = np.array([cell[m, c]["ci"][ci]["lo"] for c in crits])
        hi = np.array([cell[m, c]["ci"][ci]["hi"] for c in crits])
        color = PAPER_COLORS[i % len(PAPER_COLORS)]
        ax.bar(x + (i - (len(methods) - 1) / 2) * width, mean, width * 0.92, label=m,
               color=color, edgecolor=color, zorder=2,
               yerr=np.vstack([mean - lo, hi - mean]), capsize=2,
               error_kw={"elinewidth": 0.6, "capthick": 0.6})
    ax.set_ylim(1, 5)
    ax.set_ylabel("Mean rating (1–5)")
    ax.set_xticks(x, [_CRIT[c].short for c in crits], rotation=20, ha="right", fontsize=8)
    ax.yaxis.grid(True, color="#d9d9d9", linewidth=0.5, zorder=0)
    for s in ax.spines.values():
        s.set_color("#999999")
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, 1.2), ncol=len(methods), frameon=False,
              fontsize=8)
    title = f"MOS with {round(100 * results['level'])}% CI ({ci})"
    if results.get("simulated"):
        title = "SIMULATED data - " + title
    ax.set_title(title, fontsize=8, pad=22)
    fig.tight_layout()
    for p in paths:
        with atomic_path(p) as tmp:
            fig.savefig(tmp, format=Path(p).suffix.lstrip("."),
                        metadata={"Title": title, "CreationDate": None}  # reproducible bytes
                        if str(p).endswith(".pdf") else None)
    plt.close(fig)


def _fmt_p(p: float | None) -> str:
    return "n/a" if p is None or (isinstance(p, float) and math.isnan(p)) else f"{p:.3g}"


def report_markdown(results: dict[str, Any]) -> str:
    r"""A human-readable summary of :func:`study.analysis.analyze`'s results.

    Parameters
    ----------
    results : dict
        :func:`study.analysis.analyze`'s results.

    Returns
    -------
    str
        Markdown: participants, screening, Table 1 (:func:`table_markdown`), the three
        intervals per cell with their assumptions, the comparisons, and for simulated
        data a SIMULATED banner and the paper's reference.

    Examples
    --------
    >>> from study.analysis import analyze
    >>> from study.simulate import simulate_study
    >>> df = simulate_study(participants=6, samples=4, seed=1)
    >>> results = analyze(df[df["criterion"] == "sketch_fidelity"], methods=["Ours"],
    ...                   n_boot=200)
    >>> print(*report_markdown(results).splitlines()[:5], sep="\n")
    > **SIMULATED data** (`study simulate`), not responses of real participants.
    <BLANKLINE>
    # User-study report
    <BLANKLINE>
    Participants: 6 in, 6 analysed; 4 samples; 24 ratings.
    """
    sim = results.get("simulated")
    out = []
    if sim:
        out += ["> **SIMULATED data** (`study simulate`), not responses of real participants.", ""]
    a, b = results["attention"], results["bt500"]
    out += [
        "# User-study report", "",
        f"Participants: {results['participants_in']} in, {results['participants_analysed']} "
        f"analysed; {results['samples']} samples; {results['ratings']} ratings.", "",
        "## Screening", "",
        ("Attention checks: " + (f"{a['failed']} of {a['participants']} participants failed and "
                                 "were excluded" if a["available"] else "no attention data")
         + (f" ({', '.join(a['failed_ids'])})." if a["failed_ids"] else ".")),
        f"ITU-R BT.500 observer screening ({'applied' if b['applied'] else 'reported only'}): "
        f"{len(b['rejected'])} rejected"
        + (f" ({', '.join(b['rejected'])})" if b["rejected"] else "") + ".", "",
        "## Mean opinion scores", "",
        table_markdown(results),
        f"Intervals ({round(100 * results['level'])} %); the table's default is "
        f"`{results['default_ci']}`:", "",
    ]
    for k, v in results["ci_assumptions"].items():
        out.append(f"- `{k}`: {v}")
    out += ["", "| Method | Criterion | MOS | naive | bootstrap | mixed |",
            "|:--|:--|--:|--:|--:|--:|"]
    for r in results["mos"]:
        ci = r["ci"]
        out.append(f"| {r['method']} | {_CRIT[r['criterion']].label} | {r['mean']:.2f} | "
                   + " | ".join(f"[{ci[k]['lo']:.2f}, {ci[k]['hi']:.2f}]"
                                for k in ("naive", "bootstrap", "mixed")) + " |")
    out += ["", "## Comparisons (per-participant means)", "",
            "Friedman test over methods with Kendall's W; pairwise Wilcoxon signed-rank with "
            "Holm correction over the pairs of a criterion; rank-biserial effect size r.", ""]
    for c, res in results["comparisons"].items():
        f = res["friedman"]
        head = f"- **{_CRIT[c].label}**: "
        if f:
            head += (f"Friedman χ²({f['k'] - 1}) = {f['statistic']:.2f}, p = {_fmt_p(f['p'])}, "
                     f"W = {f['kendall_w']:.2f}; ")
        head += "; ".join(f"{p['a']} vs {p['b']}: p_Holm = {_fmt_p(p['p_holm'])}, "
                          f"r = {p['rank_biserial']:+.2f}" for p in res["pairwise"])
        out.append(head)
    if "paper_reference" in results:
        out += ["", "## Paper reference (Table 1)", "", results["paper_reference"]["citation"]]
    return "\n".join(out) + "\n"


def write_report(results: dict[str, Any], out_dir: Path | str) -> dict[str, Path]:
    """Write every report file into ``out_dir``.

    Parameters
    ----------
    results : dict
        :func:`study.analysis.analyze`'s results.
    out_dir : path-like
        The report directory (created).

    Returns
    -------
    dict of str -> Path
        ``table_md, table_tex, bars_png, bars_pdf, results, report`` -> the files
        ``table1.md``, ``table1.tex``, ``bars.png``, ``bars.pdf``, ``results.json``
        and ``report.md``.

    Raises
    ------
    MissingDependency
        Without matplotlib (for the chart).

    Examples
    --------
    >>> import json, tempfile
    >>> from study.analysis import analyze
    >>> from study.simulate import simulate_study
    >>> df = simulate_study(participants=6, samples=4, seed=1)
    >>> results = analyze(df[df["criterion"] == "sketch_fidelity"], methods=["Ours"],
    ...                   n_boot=200)
    >>> tmp = tempfile.TemporaryDirectory()
    >>> files = write_report(results, tmp.name)
    >>> [p.name for p in files.values()]
    ['table1.md', 'table1.tex', 'bars.png', 'bars.pdf', 'results.json', 'report.md']
    >>> saved = json.loads(files["results"].read_text())
    >>> saved["simulated"], saved["paper_reference"]["table1"]["Ours"]["sketch_fidelity"]
    (True, 3.7)
    >>> tmp.cleanup()
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    results = dict(results)
    if results.get("simulated"):
        ref = load_reference()
        results["paper_reference"] = {"citation": ref["citation"],
                                      "table1": ref["table1"]["means"],
                                      "disagreements": ref["disagreements"]}
    files = {
        "table_md": out / "table1.md",
        "table_tex": out / "table1.tex",
        "bars_png": out / "bars.png",
        "bars_pdf": out / "bars.pdf",
        "results": out / "results.json",
        "report": out / "report.md",
    }
    prefix = "<!-- SIMULATED data -->\n" if results.get("simulated") else ""
    write_text(files["table_md"], prefix + table_markdown(results))
    tex = table_latex(results)
    if results.get("simulated"):
        tex = "% SIMULATED data (study simulate), not a real user study\n" + tex
    write_text(files["table_tex"], tex)
    bar_chart(results, [files["bars_png"], files["bars_pdf"]])
    write_text(files["results"], json.dumps(results, indent=1, allow_nan=False))
    write_text(files["report"], report_markdown(results))
    return files
