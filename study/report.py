"""Report files from :func:`study.analysis.analyze`: Table 1, the bar chart, JSON, summary.

``write_report(results, out_dir)`` writes ``table1.md``, ``table1.tex`` (booktabs,
the paper's row and column layout, best mean per criterion in bold), ``bars.png``
and ``bars.pdf`` (criteria in the paper's order with its short labels, one color
per method, 95 % CI error bars of the default interval), ``results.json`` (every
number) and ``report.md`` (screening, intervals and their assumptions, tests).
Everything made from simulated data says so.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from texsketch._optional import require
from texsketch.io import atomic_path, write_text

from .reference import CRITERIA, load_reference

__all__ = ["table_markdown", "table_latex", "bar_chart", "write_report", "PAPER_COLORS"]

#: The paper's bar colors (sblue, sorange, sgreen), then matplotlib's cycle.
PAPER_COLORS = ("#4C72B0", "#DD8452", "#55A868", "#C44E52", "#8172B3", "#937860")
_CRIT = {c.key: c for c in CRITERIA}
_LATEX_SPECIAL = {"&": r"\&", "%": r"\%", "$": r"\$", "#": r"\#", "_": r"\_", "{": r"\{",
                  "}": r"\}", "~": r"\textasciitilde{}", "^": r"\textasciicircum{}",
                  "\\": r"\textbackslash{}"}


def _tex(s: str) -> str:
    return "".join(_LATEX_SPECIAL.get(ch, ch) for ch in s)


def _means(results):
    return {(r["method"], r["criterion"]): r["mean"] for r in results["mos"]}


def _best(results):
    """Methods whose two-decimal mean is the maximum, per criterion (ties all bold)."""
    means = _means(results)
    best = {}
    for c in results["criteria"]:
        vals = {m: round(means[m, c], 2) for m in results["methods"]}
        top = max(vals.values())
        best[c] = {m for m, v in vals.items() if v == top}
    return best


def table_markdown(results) -> str:
    """Table 1 as Markdown: methods as rows, criteria as columns, best mean in bold."""
    means, best = _means(results), _best(results)
    crits = results["criteria"]
    lines = ["| Methods | " + " | ".join(_CRIT[c].label for c in crits) + " |",
             "|:--|" + "--:|" * len(crits)]
    for m in results["methods"]:
        cells = [f"**{means[m, c]:.2f}**" if m in best[c] else f"{means[m, c]:.2f}"
                 for c in crits]
        lines.append(f"| {m} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def table_latex(results, *, label="tab:comparison") -> str:
    """Table 1 as LaTeX (booktabs, ``makecell``, ``multirow``), the paper's layout."""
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


def bar_chart(results, paths, *, ci=None):
    """The bar chart (PNG/PDF by suffix): MOS per criterion and method with CI error bars."""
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
                        metadata={"Title": title} if str(p).endswith(".pdf") else None)
    plt.close(fig)


def _fmt_p(p):
    return "n/a" if p is None or (isinstance(p, float) and math.isnan(p)) else f"{p:.3g}"


def report_markdown(results) -> str:
    """A human-readable summary of :func:`study.analysis.analyze`'s results."""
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


def write_report(results, out_dir) -> dict:
    """Write every report file into ``out_dir``; returns ``{name: path}``."""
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
