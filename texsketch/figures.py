"""The paper's figures and table, regenerated from the library (``make figures``).

One function per figure, named after the paper's label, each writing the image and a
caption file (``<name>.txt``) that states what it was made from: samples, seed, back ends,
styles, and whether the data are simulated. :func:`make_figures` writes all of them.

=========================  ====================================================
file                       paper label
=========================  ====================================================
``fig_pipeline.png``       ``fig:pipeline``: every intermediate of one sketch
``fig_style_variants.png`` ``fig:style_variants``: input, base, cel, watercolor
``fig_our_results.png``    ``fig:our_results``: input / colored pairs
``fig_comparison.png``     ``fig:comparison``: input / other methods / ours
``fig_mean_rating_bars``   ``fig:mean-rating-bars`` (PDF): MOS with 95 % CI
``tab_comparison.tex``     ``tab:comparison``: the MOS table
``fig_ablations.png``      ablation grid (+ ``tab_ablations.csv`` metrics)
=========================  ====================================================
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from .errors import InputError

__all__ = ["make_figures", "fig_pipeline", "fig_style_variants", "fig_our_results",
           "fig_comparison", "fig_mean_rating_bars", "fig_ablations", "load_sketches",
           "gallery", "colorize_all", "style_variants", "comparison_rows", "flat_fill",
           "FIGURES", "STYLE_VARIANT_SAMPLES", "COMPARISON_METHODS"]

STYLES = ("base", "cel", "watercolor")
#: Sketches of ``fig:style_variants`` (clean and freehand drawings).
STYLE_VARIANT_SAMPLES = ("cat_face", "house", "teapot", "fish", "person_bust")
#: The other methods of ``fig:comparison``, in the paper's column order.
COMPARISON_METHODS = ("SketchDeco", "ColorizeDiffusionXL")


def _caption(path: Path, text: str, **made_from) -> Path:
    from . import __version__
    from .io import write_text

    lines = [text.strip(), "", "made from:"]
    made_from = {"texsketch": __version__, **made_from}
    lines += [f"  {k}: {v if isinstance(v, str) else json.dumps(v, default=str)}"
              for k, v in made_from.items()]
    return write_text(path.with_suffix(".txt"), "\n".join(lines) + "\n")


def load_sketches(source=None, *, limit: int | None = None) -> dict:
    """``{name: sketch}`` from a folder of sketch images (e.g. TU-Berlin or ImageNet-Sketch;
    sub-folders are searched, sorted, the first ``limit`` taken) or, by default, the
    bundled samples."""
    from . import samples
    from .io import load_sketch

    if source is None:
        names = samples.names()[:limit] if limit else samples.names()
        return {n: samples.load(n) for n in names}
    root = Path(source)
    if not root.is_dir():
        raise InputError(f"{root}: not a folder of sketches")
    exts = {".png", ".jpg", ".jpeg", ".tif", ".tiff", ".bmp", ".webp"}
    files = sorted(p for p in root.rglob("*") if p.is_file() and p.suffix.lower() in exts)
    if not files:
        raise InputError(f"{root}: holds no sketch images")
    files = files[:limit] if limit else files
    return {str(p.relative_to(root).with_suffix("")): load_sketch(p, max_side=512)
            for p in files}


def fig_pipeline(out, *, sample: str = "cat_face", style: str = "base", seed: int = 0) -> Path:
    """``fig:pipeline``: input → regions → colour plan → fields → shader components →
    stylized layer → composite, as real intermediates of one run."""
    from . import samples
    from .io import save_image
    from .pipeline import colorize
    from .viz import panel_grid, pipeline_panels

    out = Path(out)
    res = colorize(samples.load(sample), style=style, seed=seed)
    save_image(out, panel_grid(pipeline_panels(res), ncol=5, tile=220))
    _caption(out, "TexSketch pipeline (fig:pipeline): every intermediate of one run of "
             "colorize(): regions (§3.1), colour plan (§3.2), descriptor fields (§3.3), shader "
             "components and stylized layer (§3.4), composite (§3.5).",
             sample=sample, style=style, seed=seed, segmenter=res.provenance["segmenter"],
             colors=res.plan.method, light_angle=round(res.fields.light_angle, 4))
    return out


def style_variants(sketch, *, styles=STYLES, seed: int = 0) -> dict:
    """One sketch in several styles with segmentation, colours and fields held fixed
    (§5): ``{style: Result}``; the first style's run provides the shared stages."""
    from .pipeline import colorize

    first = colorize(sketch, style=styles[0], seed=seed)
    out = {styles[0]: first}
    for st in styles[1:]:
        out[st] = colorize(first.sketch, style=st, seed=seed, regions=first.regions,
                           plan=first.plan, fields=first.fields)
    return out


def fig_style_variants(out, *, sketches=None, styles=STYLES, seed: int = 0) -> Path:
    """``fig:style_variants``: input, base, cel, watercolor per row, segmentation and colour
    plan held fixed across the row."""
    from . import samples
    from .io import save_image
    from .viz import contact_sheet

    out = Path(out)
    sketches = sketches or {n: samples.load(n) for n in STYLE_VARIANT_SAMPLES}
    rows = []
    for k, sk in enumerate(sketches.values()):
        res = style_variants(sk, styles=styles, seed=seed + k)
        rows.append([sk, *(r.image for r in res.values())])
    save_image(out, contact_sheet(rows, titles=["input", *styles], tile=240))
    _caption(out, "Style variants (fig:style_variants): each row is one sketch; segmentation, "
             "colour plan and descriptor fields are computed once and held fixed, only the "
             "style changes.", sketches=list(sketches), styles=list(styles),
             seeds=f"{seed} + row index", segmenter="lineart", colors="heuristic")
    return out


def colorize_all(sketches, *, style: str = "base", seed: int = 0) -> list:
    """``colorize`` every sketch of ``{name: sketch}``; sketch ``k`` uses seed ``seed + k``
    (so a gallery does not repeat one palette, and a re-run reproduces every image)."""
    from .pipeline import colorize

    return [colorize(sk, style=style, seed=seed + k) for k, sk in enumerate(sketches.values())]


def gallery(results, *, pairs_per_row: int = 3, tile: int = 200) -> np.ndarray:
    """The ``fig:our_results`` layout of :class:`~texsketch.pipeline.Result` objects:
    input / colored pairs, ``pairs_per_row`` a row."""
    from .viz import contact_sheet

    cells = []
    for r in results:
        cells += [r.sketch, r.image]
    per = 2 * pairs_per_row
    rows = [cells[i : i + per] for i in range(0, len(cells), per)]
    return contact_sheet(rows, titles=["input sketch", "color sketch"] * pairs_per_row,
                         tile=tile)


def fig_our_results(out, *, source=None, style: str = "base", seed: int = 0,
                    pairs_per_row: int = 3, limit: int = 12) -> Path:
    """``fig:our_results``: the gallery layout (input / colored pairs, three pairs a row) on
    the bundled samples or on a folder of sketches (TU-Berlin, ImageNet-Sketch)."""
    from .io import save_image

    out = Path(out)
    sketches = load_sketches(source, limit=limit)
    save_image(out, gallery(colorize_all(sketches, style=style, seed=seed),
                            pairs_per_row=pairs_per_row))
    _caption(out, "Results (fig:our_results): input / colored sketch pairs.",
             sketches=list(sketches), source=str(source) if source else "bundled samples",
             style=style, seeds=f"{seed} + sketch index", segmenter="lineart",
             colors="heuristic")
    return out


def flat_fill(sketch, regions, plan) -> np.ndarray:
    """The flat-fill baseline: each region its base colour, lines multiplied back."""
    rgb = plan.flat_image(regions.labels) * np.asarray(sketch)[..., None]
    return np.clip(np.rint(rgb * 255), 0, 255).astype(np.uint8)


def comparison_rows(sketches, *, others=None, style: str = "base", seed: int = 0):
    """Rows of ``fig:comparison``: ``(titles, rows, note)``. ``others`` maps a method name
    to a folder of its outputs named like the sketches (``<name>.png``, any image format);
    without it the columns are a flat-fill baseline and our base and watercolor styles."""
    from .metrics import load_output

    titles = ["input"]
    rows = []
    if others:
        for name, folder in others.items():
            if not Path(folder).is_dir():
                raise InputError(f"{name}: {folder} is not a folder of outputs")
        titles += [*others, "ours"]
    else:
        titles += ["flat fill (baseline)", "ours (base)", "ours (watercolor)"]
    for k, (name, sk) in enumerate(sketches.items()):
        res = style_variants(sk, styles=(style, "watercolor"), seed=seed + k)
        row = [sk]
        if others:
            for method, folder in others.items():
                found = sorted(Path(folder).glob(f"{Path(name).name}.*"))
                if not found:
                    raise InputError(f"{method}: no output for {name!r} in {folder}")
                row.append(load_output(found[0], shape=np.asarray(sk).shape))
            row.append(res[style].image)
        else:
            first = res[style]
            row += [flat_fill(first.sketch, first.regions, first.plan), first.image,
                    res["watercolor"].image]
        rows.append(row)
    note = ("outputs of other methods read from " + ", ".join(f"{m}: {f}" for m, f in
                                                                others.items())
            if others else "no other methods' outputs given: a flat-fill baseline and our "
            "styles stand in for SketchDeco and ColorizeDiffusionXL")
    return titles, rows, note


def fig_comparison(out, *, others=None, samples_=("house", "cat_face", "flower", "car"),
                   source=None, style: str = "base", seed: int = 0) -> Path:
    """``fig:comparison``: input / SketchDeco / ColorizeDiffusionXL / ours when ``others``
    gives their output folders, else input / flat fill / ours (base, watercolor)."""
    from . import samples
    from .io import save_image
    from .viz import contact_sheet

    out = Path(out)
    sketches = (load_sketches(source) if source
                else {n: samples.load(n) for n in samples_})
    titles, rows, note = comparison_rows(sketches, others=others, style=style, seed=seed)
    save_image(out, contact_sheet(rows, titles=titles, tile=220))
    _caption(out, f"Qualitative comparison (fig:comparison); {note}.",
             sketches=list(sketches), columns=titles, seeds=f"{seed} + row index",
             segmenter="lineart", colors="heuristic")
    return out


def fig_mean_rating_bars(out_pdf, out_tex, *, responses=None, seed: int = 0,
                         ci: str | None = None) -> tuple[Path, Path]:
    """``fig:mean-rating-bars`` (PDF) and ``tab:comparison`` (LaTeX) from a responses CSV
    (``study export``) or, by default, a like-paper simulated study (labelled SIMULATED)
    — analysed and drawn by the ``study`` package."""
    from study.analysis import analyze, load_responses
    from study.reference import PAPER_METHODS
    from study.report import bar_chart, table_latex
    from study.simulate import simulate_study

    from .io import write_text

    df = load_responses(responses) if responses else simulate_study(seed=seed)
    present = list(dict.fromkeys(df["method"]))
    methods = [m for m in PAPER_METHODS if m in present] + [m for m in present
                                                            if m not in PAPER_METHODS]
    results = analyze(df, methods=methods, seed=seed, **({"default_ci": ci} if ci else {}))
    out_pdf, out_tex = Path(out_pdf), Path(out_tex)
    out_pdf.parent.mkdir(parents=True, exist_ok=True)
    bar_chart(results, [out_pdf])
    tex = table_latex(results)
    if results["simulated"]:
        tex = "% SIMULATED data (study.simulate), not a real user study\n" + tex
    write_text(out_tex, tex)
    src = str(responses) if responses else f"simulate_study(seed={seed}) (like-paper, SIMULATED)"
    for p, what in ((out_pdf, "Mean opinion score per criterion and method "
                     "(fig:mean-rating-bars)"), (out_tex, "MOS table (tab:comparison)")):
        _caption(p, f"{what}, with {results['default_ci']} 95 % intervals"
                 + (" — SIMULATED data, not a real study." if results["simulated"] else "."),
                 responses=src, participants=results["participants_analysed"],
                 samples=results["samples"], methods=methods, ci=results["default_ci"])
    return out_pdf, out_tex


def fig_ablations(out, *, sample: str = "teapot", style: str = "base", seed: int = 0,
                  variants=None) -> Path:
    """The ablation grid (one component removed per tile) and ``tab_ablations.csv`` with
    every variant's metrics (:mod:`texsketch.ablation`)."""
    from . import samples
    from .ablation import ablation_table, run_ablations
    from .cli._evaluate import write_csv
    from .io import save_image
    from .viz import panel_grid

    out = Path(out)
    rows = run_ablations(samples.load(sample), style=style, seed=seed, variants=variants)
    save_image(out, panel_grid([(r["name"], r["result"].image) for r in rows], ncol=4,
                               tile=240))
    # timings vary from run to run; they are in notebook 07, not in the regenerated table
    table = [{k: v for k, v in t.items() if k != "seconds"} for t in ablation_table(rows)]
    write_csv(out.with_name("tab_ablations.csv"), table, list(table[0]))
    _caption(out, "Ablations: one component removed (or one stage's back end swapped) per "
             "tile, every other stage reused; metrics in tab_ablations.csv.",
             sample=sample, style=style, seed=seed,
             variants={r["name"]: r["changes"] for r in rows})
    return out


#: Every figure :func:`make_figures` writes, by file name.
FIGURES = ("fig_pipeline.png", "fig_style_variants.png", "fig_our_results.png",
           "fig_comparison.png", "fig_mean_rating_bars.pdf", "tab_comparison.tex",
           "fig_ablations.png")


def make_figures(out_dir, *, seed: int = 0, source=None, others=None, responses=None,
                 only=None) -> dict:
    """Write every figure of :data:`FIGURES` (or those named in ``only``) into ``out_dir``
    with its caption file; returns ``{file name: path}``.

    ``source``: a folder of sketches for ``fig:our_results`` (default: bundled samples);
    ``others``: ``{method: folder}`` of other methods' outputs for ``fig:comparison``;
    ``responses``: a study responses CSV (default: a like-paper simulation).
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    wanted = set(FIGURES if only is None else only)
    unknown = wanted - set(FIGURES)
    if unknown:
        raise InputError(f"only: unknown figure {sorted(unknown)[0]!r}; valid: "
                         f"{', '.join(FIGURES)}")
    done = {}
    if "fig_pipeline.png" in wanted:
        done["fig_pipeline.png"] = fig_pipeline(out / "fig_pipeline.png", seed=seed)
    if "fig_style_variants.png" in wanted:
        done["fig_style_variants.png"] = fig_style_variants(out / "fig_style_variants.png",
                                                            seed=seed)
    if "fig_our_results.png" in wanted:
        done["fig_our_results.png"] = fig_our_results(out / "fig_our_results.png",
                                                      source=source, seed=seed)
    if "fig_comparison.png" in wanted:
        done["fig_comparison.png"] = fig_comparison(out / "fig_comparison.png", others=others,
                                                    seed=seed)
    if wanted & {"fig_mean_rating_bars.pdf", "tab_comparison.tex"}:
        pdf, tex = fig_mean_rating_bars(out / "fig_mean_rating_bars.pdf",
                                        out / "tab_comparison.tex", responses=responses,
                                        seed=seed)
        done.update({"fig_mean_rating_bars.pdf": pdf, "tab_comparison.tex": tex})
    if "fig_ablations.png" in wanted:
        done["fig_ablations.png"] = fig_ablations(out / "fig_ablations.png", seed=seed)
    return done
