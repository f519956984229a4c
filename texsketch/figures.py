"""The paper's figures and table, regenerated from the library (``make figures``).

One function per figure, named after the paper's label, each writing the image and a
caption file (``<name>.txt``) that states what it was made from: samples, seed, back ends,
styles, and whether the data are simulated. :func:`make_figures` writes all of them.

=========================  ====================================================
file                       paper label
=========================  ====================================================
``fig_pipeline.png``       ``fig:pipeline``: every intermediate of one sketch
``fig_style_variants.png`` ``fig:style_variants``: input, base, cel, watercolor
``fig_more_styles.png``    the same rows in the further media (§6 future work)
``fig_style_space.png``    24 styles drawn by the style sampler on one sketch
``fig_our_results.png``    ``fig:our_results``: input / colored pairs
``fig_comparison.png``     ``fig:comparison``: input / other methods / ours
``fig_mean_rating_bars``   ``fig:mean-rating-bars`` (PDF): MOS with 95 % CI
``tab_comparison.tex``     ``tab:comparison``: the MOS table
``fig_ablations.png``      ablation grid (+ ``tab_ablations.csv`` metrics)
``fig_metric_validation``  metric validation: ρ cross-table and score curves
                           (+ ``tab_metric_validation.csv``; docs/metrics.md)
=========================  ====================================================
"""

from __future__ import annotations

import json
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from study.analysis import DEFAULT_CI, analyze, load_responses
from study.reference import PAPER_METHODS
from study.report import bar_chart, table_latex
from study.simulate import simulate_study

from . import __version__, samples
from ._optional import require
from .ablation import Variant, ablation_table, run_ablations
from .color import DEFAULT_METHOD, ColorPlan
from .errors import InputError
from .io import IMAGE_EXTS, atomic_path, load_sketch, save_image, write_text
from .metrics import (
    DEGRADATIONS,
    Validation,
    gram_distance,
    load_output,
    texture_statistics,
    validate,
    validation_set,
    write_csv,
)
from .pipeline import Result, colorize
from .seeds import derive_seed
from .segmentation import Regions
from .styles import Style, sample_style
from .viz import contact_sheet, panel_grid, pipeline_panels

__all__ = ["make_figures", "fig_pipeline", "fig_style_variants", "fig_more_styles",
           "fig_style_space", "sampled_styles", "style_coverage",
           "fig_our_results",
           "fig_comparison", "fig_mean_rating_bars", "fig_ablations", "load_sketches",
           "gallery", "colorize_all", "style_variants", "comparison_rows", "flat_fill",
           "FIGURES", "STYLE_VARIANT_SAMPLES", "COMPARISON_METHODS", "MORE_STYLES",
           "fig_metric_validation", "validation_figure"]

STYLES = ("base", "cel", "watercolor")
#: The further media of ``fig_more_styles`` (issue #22; the paper's §6 future work).
MORE_STYLES = ("pencil", "crosshatch", "marker", "gouache", "inkwash", "halftone")
#: Sketches of ``fig:style_variants`` (clean and freehand drawings).
STYLE_VARIANT_SAMPLES = ("cat_face", "house", "teapot", "fish", "person_bust")
#: The other methods of ``fig:comparison``, in the paper's column order.
COMPARISON_METHODS = ("SketchDeco", "ColorizeDiffusionXL")


def _caption(path: Path, text: str, **made_from: Any) -> Path:
    lines = [text.strip(), "", "made from:"]
    made_from = {"texsketch": __version__, **made_from}
    lines += [f"  {k}: {v if isinstance(v, str) else json.dumps(v, default=str)}"
              for k, v in made_from.items()]
    return write_text(path.with_suffix(".txt"), "\n".join(lines) + "\n")


def _sample(name: str, max_side: int | None) -> NDArray[np.float32]:
    sk = samples.load(name)
    return sk if max_side is None else load_sketch(sk, max_side=max_side)


def load_sketches(source: str | Path | None = None, *,
                  limit: int | None = None) -> dict[str, np.ndarray]:
    """Sketches by name, from a folder of sketch images or the bundled samples.

    Parameters
    ----------
    source : str or path-like, optional
        A folder of sketch images (e.g. TU-Berlin or ImageNet-Sketch): sub-folders are
        searched, files sorted, each loaded with ``max_side=512``; names are the relative
        paths without suffix. Default: the bundled samples.
    limit : int, optional
        Take the first ``limit`` sketches only.

    Returns
    -------
    dict of str to (H, W) ndarray
        ``{name: sketch}`` in order.

    Raises
    ------
    InputError
        ``source`` is not a folder or holds no sketch images.

    Examples
    --------
    >>> list(load_sketches(limit=3))
    ['house', 'cat_face', 'flower']
    >>> load_sketches("no/such/folder")
    Traceback (most recent call last):
    ...
    texsketch.errors.InputError: no/such/folder: not a folder of sketches
    """
    if source is None:
        names = samples.names()[:limit] if limit else samples.names()
        return {n: samples.load(n) for n in names}
    root = Path(source)
    if not root.is_dir():
        raise InputError(f"{root}: not a folder of sketches")
    files = sorted(p for p in root.rglob("*") if p.is_file() and p.suffix.lower() in IMAGE_EXTS)
    if not files:
        raise InputError(f"{root}: holds no sketch images")
    files = files[:limit] if limit else files
    return {str(p.relative_to(root).with_suffix("")): load_sketch(p, max_side=512)
            for p in files}


def fig_pipeline(out: str | Path, *, sample: str = "cat_face", style: str = "base",
                 seed: int = 0, max_side: int | None = None) -> Path:
    """``fig:pipeline``: every intermediate of one run of :func:`texsketch.colorize`.

    Input → regions → colour plan → fields → shader components → stylized layer →
    composite (:func:`texsketch.viz.pipeline_panels`), with a caption file
    ``<out>.txt`` naming the sample, style, seed, back ends and light angle.

    Parameters
    ----------
    out : str or path-like
        The PNG to write (parent folders are created).
    sample : str, optional
        A bundled sample (:func:`texsketch.samples.names`).
    style : str, optional
        The style.
    seed : int, optional
        The seed.
    max_side : int, optional
        Downsample the sample to this longer side first (default: its full size).

    Returns
    -------
    Path
        ``out``.

    References
    ----------
    .. [1] TexSketch, Fig. ``fig:pipeline`` (overview of the pipeline); §3.1–§3.5.

    Examples
    --------
    >>> import tempfile
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     p = fig_pipeline(f"{tmp}/fig.png", sample="house", max_side=96)
    ...     print(p.name, p.with_suffix(".txt").read_text().splitlines()[4:7])
    fig.png ['  sample: house', '  max_side: 96', '  style: base']
    """
    out = Path(out)
    res = colorize(_sample(sample, max_side), style=style, seed=seed, category=sample)
    save_image(out, panel_grid(pipeline_panels(res), ncol=5, tile=220))
    extra = {} if max_side is None else {"max_side": max_side}
    _caption(out, "TexSketch pipeline (fig:pipeline): every intermediate of one run of "
             "colorize(): regions (§3.1), colour plan (§3.2), descriptor fields (§3.3), shader "
             "components and stylized layer (§3.4), composite (§3.5).",
             sample=sample, **extra, style=style, seed=seed,
             segmenter=res.provenance["segmenter"], colors=res.plan.method, category=sample,
             light_angle=round(res.fields.light_angle, 4))
    return out


def style_variants(sketch: Any, *, styles: Sequence[str] = STYLES, seed: int = 0,
                   category: str | None = None) -> dict[str, Result]:
    """One sketch in several styles with segmentation, colours and fields held fixed.

    The first style's run provides the shared stages; the others re-run only the
    stylization and compositing.

    Parameters
    ----------
    sketch : str, path-like or array_like
        Anything :func:`texsketch.colorize` accepts.
    styles : sequence of str, optional
        The styles, the first one run in full.
    seed : int, optional
        The seed of every run.
    category : str, optional
        What the sketch shows (the colour planner's ``category``; a bundled sample's
        name is its category).

    Returns
    -------
    dict of str to Result
        ``{style: Result}`` in the order of ``styles``.

    References
    ----------
    .. [1] TexSketch, §5 "Style Controllability" and Fig. ``fig:style_variants``.

    Examples
    --------
    >>> from texsketch import load_sketch
    >>> res = style_variants(load_sketch(samples.load("fish"), max_side=96),
    ...                      styles=("base", "cel"))
    >>> list(res), res["cel"].regions is res["base"].regions
    (['base', 'cel'], True)
    """
    first = colorize(sketch, style=styles[0], seed=seed, category=category)
    out = {styles[0]: first}
    for st in styles[1:]:
        out[st] = colorize(first.sketch, style=st, seed=seed, regions=first.regions,
                           plan=first.plan, fields=first.fields)
    return out


def fig_style_variants(out: str | Path, *, sketches: Mapping[str, Any] | None = None,
                       styles: Sequence[str] = STYLES, seed: int = 0) -> Path:
    """``fig:style_variants``: input, base, cel, watercolor per row.

    Each row is :func:`style_variants` of one sketch (segmentation and colour plan held
    fixed across the row); row ``k`` uses seed ``seed + k``.

    Parameters
    ----------
    out : str or path-like
        The PNG to write.
    sketches : mapping of str to sketch, optional
        ``{name: sketch}``; default the bundled :data:`STYLE_VARIANT_SAMPLES`.
    styles : sequence of str, optional
        The columns after the input.
    seed : int, optional
        The seed of the first row.

    Returns
    -------
    Path
        ``out``.

    References
    ----------
    .. [1] TexSketch, §5 "Style Controllability", Fig. ``fig:style_variants``.

    Examples
    --------
    >>> import tempfile
    >>> from texsketch import load_sketch
    >>> sk = {"fish": load_sketch(samples.load("fish"), max_side=96)}
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     p = fig_style_variants(f"{tmp}/variants.png", sketches=sk, styles=("base", "cel"))
    ...     load_sketch(p).shape
    (276, 744)
    """
    return _variant_rows(out, sketches, styles, seed, "Style variants (fig:style_variants)")


def fig_more_styles(out: str | Path, *, sketches: Mapping[str, Any] | None = None,
                    styles: Sequence[str] = MORE_STYLES, seed: int = 0) -> Path:
    """The rows of ``fig:style_variants`` in the further media: pencil, ink, marker, ...

    The paper's future work (§6) is more procedural styles; each column is one preset
    of :data:`MORE_STYLES`, each row one sketch with its segmentation, colour plan and
    fields held fixed (:func:`style_variants`); row ``k`` uses seed ``seed + k``.

    Parameters
    ----------
    out : str or path-like
        The PNG to write.
    sketches : mapping of str to sketch, optional
        ``{name: sketch}``; default the bundled :data:`STYLE_VARIANT_SAMPLES`.
    styles : sequence of str, optional
        The columns after the input.
    seed : int, optional
        The seed of the first row.

    Returns
    -------
    Path
        ``out``.

    References
    ----------
    .. [1] TexSketch, §6 "Limitations and Future Directions" (additional rendering
       styles such as pencil rendering).

    Examples
    --------
    >>> import tempfile
    >>> from texsketch import load_sketch
    >>> sk = {"fish": load_sketch(samples.load("fish"), max_side=96)}
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     p = fig_more_styles(f"{tmp}/more.png", sketches=sk, styles=("pencil", "halftone"))
    ...     load_sketch(p).shape
    (276, 744)
    """
    return _variant_rows(out, sketches, styles, seed,
                         "More styles (issue #22; the paper's future work)")


def _variant_rows(out: str | Path, sketches: Mapping[str, Any] | None, styles: Sequence[str],
                  seed: int, title: str) -> Path:
    """A grid of :func:`style_variants` rows (input + one column per style) and its caption."""
    out = Path(out)
    sketches = sketches or {n: samples.load(n) for n in STYLE_VARIANT_SAMPLES}
    rows = []
    for k, (name, sk) in enumerate(sketches.items()):
        res = style_variants(sk, styles=styles, seed=seed + k, category=name)
        rows.append([sk, *(r.image for r in res.values())])
    save_image(out, contact_sheet(rows, titles=["input", *styles], tile=240))
    _caption(out, f"{title}: each row is one sketch; segmentation, colour plan and "
             "descriptor fields are computed once and held fixed, only the style changes.",
             sketches=list(sketches), styles=list(styles), seeds=f"{seed} + row index",
             segmenter="lineart", colors=DEFAULT_METHOD, category="the sketch's name")
    return out


def sampled_styles(n: int, *, seed: int = 0, families: Sequence[str] | None = None
                   ) -> list[Style]:
    """``n`` styles from :func:`texsketch.styles.sample_style`, reproducible from ``seed``.

    Style ``k`` is drawn with ``numpy.random.default_rng(derive_seed(seed, "style", k))``
    from family ``families[k % len(families)]`` (each family in turn), or from any
    family when ``families`` is None.

    Parameters
    ----------
    n : int
        How many styles.
    seed : int, optional
        The seed.
    families : sequence of str, optional
        Preset names to cycle through; default any family per draw.

    Returns
    -------
    list of Style
        The styles, named ``"<family>~sampled"``.

    Examples
    --------
    >>> a = sampled_styles(3, seed=1, families=["pencil", "cel"])
    >>> [s.name for s in a], a == sampled_styles(3, seed=1, families=["pencil", "cel"])
    (['pencil~sampled', 'cel~sampled', 'pencil~sampled'], True)
    """
    fams = list(families) if families else [None]
    return [sample_style(np.random.default_rng(derive_seed(seed, "style", k)),
                         fams[k % len(fams)]) for k in range(n)]


def fig_style_space(out: str | Path, *, sample: str = "teapot", n: int = 24, seed: int = 0,
                    families: Sequence[str] | None = None, tile: int = 200) -> Path:
    """``n`` styles of the style sampler (:func:`sampled_styles`) on one sketch.

    Segmentation, colour plan and fields are computed once; each tile is one sampled
    style with the shader seed ``seed``, so the tiles differ by their style only.

    Parameters
    ----------
    out : str or path-like
        The PNG to write.
    sample : str, optional
        A bundled sample.
    n : int, optional
        Number of styles (6 per row).
    seed : int, optional
        The seed of the draws and of the shader.
    families : sequence of str, optional
        Families to cycle through; default any family per draw.
    tile : int, optional
        Side of a tile, px.

    Returns
    -------
    Path
        ``out``.

    Examples
    --------
    >>> import tempfile
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     p = fig_style_space(f"{tmp}/space.png", sample="fish", n=2, tile=64)
    ...     load_sketch(p).shape
    (76, 146)
    """
    out = Path(out)
    styles = sampled_styles(n, seed=seed, families=families)
    first = colorize(load_sketch(samples.load(sample), max_side=tile), seed=seed)
    tiles = [colorize(first.sketch, style=st, seed=seed, regions=first.regions,
                      plan=first.plan, fields=first.fields).image for st in styles]
    rows = [tiles[i : i + 6] for i in range(0, len(tiles), 6)]
    save_image(out, contact_sheet(rows, tile=tile))
    _caption(out, f"Style space: {n} styles drawn by texsketch.styles.sample_style "
             "(row by row; their families in 'styles' below), on one sketch whose "
             "segmentation, colour plan and fields are held fixed.",
             sample=sample, seed=seed, families=list(families) if families else "any",
             styles=[s.name for s in styles])
    return out


def style_coverage(n: int = 200, *, seed: int = 0, sample: str = "teapot", size: int = 160,
                   families: Sequence[str] | None = None,
                   threshold: float = 0.05) -> dict[str, Any]:
    """How much of the style space the sampler covers: pairwise distances of ``n`` styles.

    Renders :func:`sampled_styles` ``(n, seed, families)`` on one sketch (segmentation,
    colours and fields fixed) and measures every pair's texture-statistics distance
    (:func:`texsketch.metrics.gram_distance` of :func:`texsketch.metrics.texture_statistics`
    over the region interiors).

    Parameters
    ----------
    n : int, optional
        Number of sampled styles.
    seed : int, optional
        The seed of the draws and of the shader.
    sample : str, optional
        The bundled sample rendered.
    size : int, optional
        Longest side of the sketch, px.
    families : sequence of str, optional
        Families to cycle through; default any.
    threshold : float, optional
        Pairs closer than this count as near-duplicates.

    Returns
    -------
    dict
        ``n``, ``pairs``, ``threshold``, ``near_duplicates`` (share of pairs below the
        threshold), ``min``, ``median`` and ``p05`` of the distances, and ``distances``
        (the condensed pairwise array).

    Examples
    --------
    >>> c = style_coverage(4, size=64)
    >>> c["pairs"], 0 <= c["near_duplicates"] <= 1, len(c["distances"])
    (6, True, 6)
    """
    first = colorize(load_sketch(samples.load(sample), max_side=size), seed=seed)
    grams = []
    for st in sampled_styles(n, seed=seed, families=families):
        r = colorize(first.sketch, style=st, seed=seed, regions=first.regions, plan=first.plan,
                     fields=first.fields)
        grams.append(texture_statistics(r.image, sketch=r.sketch, regions=r.regions))
    d = np.array([gram_distance(grams[i], grams[j])
                  for i in range(n) for j in range(i + 1, n)])
    return {"n": n, "pairs": len(d), "threshold": threshold,
            "near_duplicates": float(np.mean(d < threshold)), "min": float(d.min()),
            "p05": float(np.percentile(d, 5)), "median": float(np.median(d)), "distances": d}


def colorize_all(sketches: Mapping[str, Any], *, style: str = "base",
                 seed: int = 0) -> list[Result]:
    """:func:`texsketch.colorize` every sketch; sketch ``k`` uses seed ``seed + k``.

    So a gallery does not repeat one palette, and a re-run reproduces every image.

    Parameters
    ----------
    sketches : mapping of str to sketch
        ``{name: sketch}``, anything :func:`texsketch.colorize` accepts.
    style : str, optional
        The style of every run.
    seed : int, optional
        The seed of the first sketch.

    Returns
    -------
    list of Result
        One :class:`~texsketch.pipeline.Result` per sketch, in order.

    Examples
    --------
    >>> from texsketch import load_sketch
    >>> sk = {n: load_sketch(samples.load(n), max_side=64) for n in ("house", "fish")}
    >>> [r.seed for r in colorize_all(sk, seed=3)]
    [3, 4]
    """
    return [colorize(sk, style=style, seed=seed + k, category=name)
            for k, (name, sk) in enumerate(sketches.items())]


def gallery(results: Iterable[Result], *, pairs_per_row: int = 3,
            tile: int = 200) -> NDArray[np.uint8]:
    """The ``fig:our_results`` layout: input / colored pairs, ``pairs_per_row`` a row.

    Parameters
    ----------
    results : iterable of Result
        Runs of :func:`texsketch.colorize`.
    pairs_per_row : int, optional
        Input / colored pairs per row.
    tile : int, optional
        The tile size in px.

    Returns
    -------
    (H, W, 3) ndarray of uint8
        The contact sheet, headed "input sketch", "color sketch" per pair.

    References
    ----------
    .. [1] TexSketch, Fig. ``fig:our_results``.

    Examples
    --------
    >>> from texsketch import load_sketch
    >>> sk = {n: load_sketch(samples.load(n), max_side=64) for n in ("house", "fish")}
    >>> gallery(colorize_all(sk), pairs_per_row=1, tile=32).shape
    (106, 82, 3)
    """
    cells: list[np.ndarray] = []
    for r in results:
        cells += [r.sketch, r.image]
    per = 2 * pairs_per_row
    rows = [cells[i : i + per] for i in range(0, len(cells), per)]
    return contact_sheet(rows, titles=["input sketch", "color sketch"] * pairs_per_row,
                         tile=tile)


def fig_our_results(out: str | Path, *, source: str | Path | None = None, style: str = "base",
                    seed: int = 0, pairs_per_row: int = 3, limit: int = 12) -> Path:
    """``fig:our_results``: the gallery layout of input / colored pairs.

    Parameters
    ----------
    out : str or path-like
        The PNG to write.
    source : str or path-like, optional
        A folder of sketches (TU-Berlin, ImageNet-Sketch; see :func:`load_sketches`);
        default the bundled samples.
    style : str, optional
        The style.
    seed : int, optional
        The seed of the first sketch (sketch ``k`` uses ``seed + k``).
    pairs_per_row : int, optional
        Input / colored pairs per row.
    limit : int, optional
        At most this many sketches.

    Returns
    -------
    Path
        ``out``.

    References
    ----------
    .. [1] TexSketch, §4 "Results and Comparison", Fig. ``fig:our_results``.

    Examples
    --------
    >>> import tempfile
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     _ = save_image(f"{tmp}/in/house.png", load_sketch(samples.load("house"), max_side=96))
    ...     p = fig_our_results(f"{tmp}/results.png", source=f"{tmp}/in")
    ...     load_sketch(p).shape, p.with_suffix(".txt").read_text().splitlines()[4]
    ((236, 418), '  sketches: ["house"]')
    """
    out = Path(out)
    sketches = load_sketches(source, limit=limit)
    save_image(out, gallery(colorize_all(sketches, style=style, seed=seed),
                            pairs_per_row=pairs_per_row))
    _caption(out, "Results (fig:our_results): input / colored sketch pairs.",
             sketches=list(sketches), source=str(source) if source else "bundled samples",
             style=style, seeds=f"{seed} + sketch index", segmenter="lineart",
             colors=DEFAULT_METHOD, category="the sketch's name")
    return out


def flat_fill(sketch: np.ndarray, regions: Regions, plan: ColorPlan) -> NDArray[np.uint8]:
    """The flat-fill baseline: each region its base colour, lines multiplied back.

    Parameters
    ----------
    sketch : (H, W) ndarray
        The sketch, float in [0, 1] (1 = paper).
    regions : Regions
        The §3.1 partition.
    plan : ColorPlan
        The §3.2 colour plan (one base colour per region).

    Returns
    -------
    (H, W, 3) ndarray of uint8
        The flat-filled sketch.

    References
    ----------
    .. [1] TexSketch, §3.2 "Semantic Color Assignment" (the base albedo) and §3.5
       (lines over the composite), without the §3.4 stylization.

    Examples
    --------
    >>> from texsketch import load_sketch
    >>> res = colorize(load_sketch(samples.load("house"), max_side=96))
    >>> img = flat_fill(res.sketch, res.regions, res.plan)
    >>> [c.hex for c in res.plan][0], [c.region_id for c in res.plan][0]
    ('#c066b8', 3)
    >>> paper = (res.regions.labels == 3) & (res.sketch == 1)  # away from the lines
    >>> np.unique(img[paper], axis=0).tolist()  # 0xc0, 0x66, 0xb8
    [[192, 102, 184]]
    """
    rgb = plan.flat_image(regions.labels) * np.asarray(sketch)[..., None]
    return np.clip(np.rint(rgb * 255), 0, 255).astype(np.uint8)


def comparison_rows(sketches: Mapping[str, Any], *, others: Mapping[str, str | Path] | None = None,
                    style: str = "base",
                    seed: int = 0
                    ) -> tuple[list[str], list[list[np.ndarray | None]], str]:
    """Rows of ``fig:comparison``: the column titles, the image rows and a note.

    Parameters
    ----------
    sketches : mapping of str to sketch
        ``{name: sketch}``; row ``k`` uses seed ``seed + k``.
    others : mapping of str to path, optional
        ``{method: folder}`` of other methods' outputs named like the sketches
        (``<name>.png``, any image format; resized to the sketch). Without it the
        columns are a flat-fill baseline and our ``style`` and watercolor.
    style : str, optional
        Our style.
    seed : int, optional
        The seed of the first row.

    Returns
    -------
    tuple
        ``(titles, rows, note)``: the column titles, one list of images per sketch and
        a sentence saying where the other columns came from. A method's output that is
        missing for a sketch is ``None`` in its row (:func:`texsketch.viz.contact_sheet`
        draws it as "missing") and is named in the note.

    Raises
    ------
    InputError
        A method's folder is missing.

    References
    ----------
    .. [1] TexSketch, §4 "Results and Comparison", Fig. ``fig:comparison``.

    Examples
    --------
    >>> from texsketch import load_sketch
    >>> titles, rows, note = comparison_rows({"fish": load_sketch(samples.load("fish"),
    ...                                                          max_side=64)})
    >>> titles, len(rows[0])
    (['input', 'flat fill (baseline)', 'ours (base)', 'ours (watercolor)'], 4)
    """
    titles = ["input"]
    rows: list[list[np.ndarray | None]] = []
    missing = []
    if others:
        for name, folder in others.items():
            if not Path(folder).is_dir():
                raise InputError(f"{name}: {folder} is not a folder of outputs")
        titles += [*others, "ours"]
    else:
        titles += ["flat fill (baseline)", "ours (base)", "ours (watercolor)"]
    for k, (name, sk) in enumerate(sketches.items()):
        res = style_variants(sk, styles=(style, "watercolor"), seed=seed + k, category=name)
        row: list[np.ndarray | None] = [np.asarray(sk)]
        if others:
            for method, folder in others.items():
                found = sorted(Path(folder).glob(f"{Path(name).name}.*"))
                if not found:
                    missing.append(f"{method} for {name!r}")
                    row.append(None)
                    continue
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
    if missing:
        note += "; missing (shown as 'missing', not measured): " + ", ".join(missing)
    return titles, rows, note


def fig_comparison(out: str | Path, *, others: Mapping[str, str | Path] | None = None,
                   samples_: Sequence[str] = ("house", "cat_face", "flower", "car"),
                   source: str | Path | None = None, style: str = "base",
                   seed: int = 0) -> Path:
    """``fig:comparison``: input / SketchDeco / ColorizeDiffusionXL / ours.

    With ``others`` giving the other methods' output folders the columns are theirs
    and ours (:func:`comparison_rows`); without, input / flat fill / ours (base,
    watercolor), and the caption says so.

    Parameters
    ----------
    out : str or path-like
        The PNG to write.
    others : mapping of str to path, optional
        ``{method: folder}`` of other methods' outputs (e.g. :data:`COMPARISON_METHODS`).
    samples_ : sequence of str, optional
        The bundled samples of the rows (without ``source``).
    source : str or path-like, optional
        A folder of sketches for the rows instead (:func:`load_sketches`).
    style : str, optional
        Our style.
    seed : int, optional
        The seed of the first row.

    Returns
    -------
    Path
        ``out``.

    References
    ----------
    .. [1] TexSketch, §4 "Results and Comparison", Fig. ``fig:comparison``.

    Examples
    --------
    >>> import tempfile
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     _ = save_image(f"{tmp}/in/fish.png", load_sketch(samples.load("fish"), max_side=96))
    ...     p = fig_comparison(f"{tmp}/cmp.png", source=f"{tmp}/in")
    ...     load_sketch(p).shape
    (256, 910)
    """
    out = Path(out)
    sketches = (load_sketches(source) if source
                else {n: samples.load(n) for n in samples_})
    titles, rows, note = comparison_rows(sketches, others=others, style=style, seed=seed)
    save_image(out, contact_sheet(rows, titles=titles, tile=220))
    _caption(out, f"Qualitative comparison (fig:comparison); {note}.",
             sketches=list(sketches), columns=titles, seeds=f"{seed} + row index",
             segmenter="lineart", colors=DEFAULT_METHOD, category="the sketch's name")
    return out


def fig_mean_rating_bars(out_pdf: str | Path, out_tex: str | Path, *,
                         responses: str | Path | None = None, seed: int = 0,
                         ci: str | None = None) -> tuple[Path, Path]:
    """``fig:mean-rating-bars`` (PDF) and ``tab:comparison`` (LaTeX) of a user study.

    The responses CSV (``study export``) or, by default, a like-paper simulated study
    (labelled SIMULATED in the table and both captions) is analysed and drawn by the
    ``study`` package (bars need matplotlib, the analysis pandas and statsmodels: the
    ``study`` extra).

    Parameters
    ----------
    out_pdf : str or path-like
        The bar chart to write (PDF).
    out_tex : str or path-like
        The LaTeX table to write.
    responses : str or path-like, optional
        Tidy ratings (``participant, sample, method, criterion, rating``).
    seed : int, optional
        The seed of the simulation and of the bootstrap intervals.
    ci : str, optional
        The interval method of :func:`study.analysis.analyze` (its default otherwise).

    Returns
    -------
    tuple of Path
        ``(out_pdf, out_tex)``.

    Raises
    ------
    InputError
        A missing or malformed responses file.

    References
    ----------
    .. [1] TexSketch, §4 "Results and Comparison": Table ``tab:comparison`` and Fig.
       ``fig:mean-rating-bars`` (40 participants, 15 samples, five criteria).

    Examples
    --------
    The simulated study takes seconds; a missing responses file fails at once:

    >>> fig_mean_rating_bars("bars.pdf", "table.tex", responses="no/such.csv")
    Traceback (most recent call last):
    ...
    texsketch.errors.InputError: responses: no/such.csv not found
    """
    df = load_responses(responses) if responses else simulate_study(seed=seed)
    present = list(dict.fromkeys(df["method"]))
    methods = [m for m in PAPER_METHODS if m in present] + [m for m in present
                                                            if m not in PAPER_METHODS]
    results = analyze(df, methods=methods, seed=seed, default_ci=ci or DEFAULT_CI)
    pdf, tex_path = Path(out_pdf), Path(out_tex)
    pdf.parent.mkdir(parents=True, exist_ok=True)
    bar_chart(results, [pdf])
    tex = table_latex(results)
    if results["simulated"]:
        tex = "% SIMULATED data (study.simulate), not a real user study\n" + tex
    write_text(tex_path, tex)
    src = str(responses) if responses else f"simulate_study(seed={seed}) (like-paper, SIMULATED)"
    for p, what in ((pdf, "Mean opinion score per criterion and method "
                     "(fig:mean-rating-bars)"), (tex_path, "MOS table (tab:comparison)")):
        _caption(p, f"{what}, with {results['default_ci']} 95 % intervals"
                 + (" — SIMULATED data, not a real study." if results["simulated"] else "."),
                 responses=src, participants=results["participants_analysed"],
                 samples=results["samples"], methods=methods, ci=results["default_ci"])
    return pdf, tex_path


def fig_ablations(out: str | Path, *, sample: str = "teapot", style: str = "base",
                  seed: int = 0, variants: Mapping[str, Variant] | None = None,
                  max_side: int | None = None) -> Path:
    """The ablation grid (one component removed per tile) and ``tab_ablations.csv``.

    :func:`texsketch.ablation.run_ablations` on one sample; the CSV beside ``out``
    holds every variant's metrics (the timings, which vary from run to run, are left
    out).

    Parameters
    ----------
    out : str or path-like
        The PNG to write; ``tab_ablations.csv`` is written into the same folder.
    sample : str, optional
        A bundled sample.
    style : str, optional
        The style of the full run.
    seed : int, optional
        The seed.
    variants : mapping of str to (str, mapping), optional
        The variants; default :data:`texsketch.ablation.ABLATIONS`.
    max_side : int, optional
        Downsample the sample to this longer side first (default: its full size).

    Returns
    -------
    Path
        ``out``.

    References
    ----------
    .. [1] TexSketch, §3.3–§3.4 (the components removed) and Algorithm 1.

    Examples
    --------
    >>> import tempfile
    >>> from texsketch.ablation import ABLATIONS
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     p = fig_ablations(f"{tmp}/abl.png", variants={"no dots": ABLATIONS["no dots"]},
    ...                       max_side=96)
    ...     print(p.with_name("tab_ablations.csv").read_text().split(",")[:3])
    ['variant', 'stage', 'line_fidelity']
    """
    out = Path(out)
    rows = run_ablations(_sample(sample, max_side), style=style, seed=seed, variants=variants,
                         category=sample)
    save_image(out, panel_grid([(r["name"], r["result"].image) for r in rows], ncol=4,
                               tile=240))
    # timings vary from run to run; they are in notebook 07, not in the regenerated table
    table = [{k: v for k, v in t.items() if k != "seconds"} for t in ablation_table(rows)]
    write_csv(out.with_name("tab_ablations.csv"), table, list(table[0]))
    extra = {} if max_side is None else {"max_side": max_side}
    _caption(out, "Ablations: one component removed (or one stage's back end swapped) per "
             "tile, every other stage reused; metrics in tab_ablations.csv.",
             sample=sample, **extra, style=style, seed=seed,
             variants={r["name"]: r["changes"] for r in rows})
    return out


def validation_figure(v: Validation, path: str | Path) -> Path:
    r"""Draw a :func:`texsketch.metrics.validate` outcome: the ρ cross-table and the curves.

    Left, every metric (rows) on every degradation (columns): the mean Spearman ρ and
    the shift (median change at strength 5 as a share of the metric's own degradation's
    change, the cell's colour), the cells a metric must track framed; right, per framed
    cell the score at strengths 0 … 5, median and interquartile band over the outputs.

    Parameters
    ----------
    v : Validation
        The outcome of :func:`texsketch.metrics.validate`.
    path : str or path-like
        The PNG to write (atomically).

    Returns
    -------
    Path
        ``path``.

    Raises
    ------
    texsketch.errors.OptionalDependencyError
        Without matplotlib.

    Examples
    --------
    >>> import tempfile
    >>> from texsketch.metrics import validate, validation_set
    >>> v = validate(validation_set(side=48, styles=("cel",), names=("fish", "tree")),
    ...              degradations=["holes"], metrics=["coverage"])
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     validation_figure(v, f"{tmp}/v.png").read_bytes()[:4]
    b'\x89PNG'
    """
    matplotlib = require("matplotlib", purpose="the metric-validation figure")
    matplotlib.use("Agg", force=False)
    plt = require("matplotlib.pyplot", purpose="the metric-validation figure")
    rho = np.array([[v.rho[(m, d)] for d in v.degradations] for m in v.metrics])
    shift = np.array([[v.shift[(m, d)] for d in v.degradations] for m in v.metrics])
    pairs = [(m, d) for m in v.metrics for d in v.targets(m)]
    ncol = 4
    nrow = max(1, -(-len(pairs) // ncol))
    fig = plt.figure(figsize=(14, max(5.2, 1.8 * nrow)), dpi=110)
    grid = fig.add_gridspec(nrow, 1 + ncol, width_ratios=[3.2] + [1] * ncol)
    ax = fig.add_subplot(grid[:, 0])
    im = ax.imshow(np.clip(shift, -1, 1), cmap="RdBu", vmin=-1, vmax=1, aspect="auto")
    ax.set_xticks(range(len(v.degradations)), v.degradations, rotation=40, ha="right",
                  fontsize=7)
    ax.set_yticks(range(len(v.metrics)), v.metrics, fontsize=7)
    for i, m in enumerate(v.metrics):
        for j, d in enumerate(v.degradations):
            val, sh = rho[i, j], shift[i, j]
            txt = "-" if not np.isfinite(val) else f"ρ {val:+.2f}\n{sh:+.2f}"
            ax.text(j, i, txt, ha="center", va="center", fontsize=5.5,
                    color="white" if np.isfinite(sh) and abs(sh) > 0.6 else "black")
            if d in v.targets(m):
                ax.add_patch(matplotlib.patches.Rectangle((j - 0.5, i - 0.5), 1, 1,
                                                          fill=False, lw=1.6, color="k"))
    ax.set_title(f"mean Spearman ρ (strength vs score) and shift (colour), {v.n_items} "
                 "outputs\nframed: the metric's own degradations", fontsize=7.5)
    fig.colorbar(im, ax=ax, fraction=0.035, pad=0.02, label="shift")
    for k, (m, d) in enumerate(pairs):
        a = fig.add_subplot(grid[k // ncol, 1 + k % ncol])
        c = v.curves(m, d)
        lv = np.arange(c.shape[1])
        a.fill_between(lv, np.nanpercentile(c, 25, axis=0), np.nanpercentile(c, 75, axis=0),
                       color="#9ecae1", lw=0)
        a.plot(lv, np.nanmedian(c, axis=0), color="#08519c", lw=1.2, marker="o", ms=2)
        a.set_title(f"{m}\n{d}", fontsize=6.5)
        a.tick_params(labelsize=6)
        a.set_xticks(lv)
    fig.tight_layout()
    out = Path(path)
    with atomic_path(out) as tmp:
        fig.savefig(tmp, format="png")
    plt.close(fig)
    return out


def fig_metric_validation(out: str | Path, *, side: int = 128, seed: int = 0,
                          validation: Validation | None = None) -> Path:
    """The metric-validation figure and ``tab_metric_validation.csv`` (docs/metrics.md).

    Runs :func:`texsketch.metrics.validate` on the bundled samples in ``base`` and
    ``cel`` (24 outputs; a few minutes on 2 cores) unless ``validation`` is given.

    Parameters
    ----------
    out : str or path-like
        The PNG; the CSV and the caption are written next to it.
    side : int, optional
        The sketches' longest side in px.
    seed : int, optional
        The seed of the outputs and of the degradations.
    validation : Validation, optional
        An outcome to draw instead of running the suite.

    Returns
    -------
    Path
        The PNG's path.

    Examples
    --------
    >>> import tempfile
    >>> from texsketch.metrics import validate, validation_set
    >>> v = validate(validation_set(side=48, styles=("cel",), names=("fish", "tree")),
    ...              degradations=["holes"], metrics=["coverage", "holes"])
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     p = fig_metric_validation(f"{tmp}/fig.png", validation=v)
    ...     print(p.with_name("tab_metric_validation.csv").read_text().splitlines()[1])
    coverage,holes,-1,-1,-1,-1
    """
    out = Path(out)
    v = validation or validate(validation_set(side=side, seed=seed), seed=seed)
    validation_figure(v, out)
    write_csv(out.with_name("tab_metric_validation.csv"), v.table(),
              ["metric", "degradation", "target", "rho", "rho_min", "shift"])
    fails = v.failures()
    _caption(out, "Metric validation: every metric on every controlled degradation at "
             "strengths 0-5 of good outputs (the bundled samples in base and cel). Cells a "
             "metric must track are framed; they need mean rho >= 0.9 in the expected "
             "direction, and an off-target degradation may move a metric by at most 25 % "
             "of its own degradation's change. " + (
                 "All pass." if not fails else "Failing: " + "; ".join(fails)),
             outputs=v.n_items, side=side, seed=seed, degradations=list(DEGRADATIONS))
    return out


#: Every figure :func:`make_figures` writes, by file name.
FIGURES = ("fig_pipeline.png", "fig_style_variants.png", "fig_more_styles.png",
           "fig_style_space.png", "fig_our_results.png",
           "fig_comparison.png", "fig_mean_rating_bars.pdf", "tab_comparison.tex",
           "fig_ablations.png", "fig_metric_validation.png")


def make_figures(out_dir: str | Path, *, seed: int = 0, source: str | Path | None = None,
                 others: Mapping[str, str | Path] | None = None,
                 responses: str | Path | None = None,
                 only: Iterable[str] | None = None) -> dict[str, Path]:
    """Write every figure of :data:`FIGURES` (or those named in ``only``) with its caption.

    Parameters
    ----------
    out_dir : str or path-like
        The folder (created).
    seed : int, optional
        The seed of every figure.
    source : str or path-like, optional
        A folder of sketches for ``fig:our_results`` (default: the bundled samples).
    others : mapping of str to path, optional
        ``{method: folder}`` of other methods' outputs for ``fig:comparison``.
    responses : str or path-like, optional
        A study responses CSV for ``fig:mean-rating-bars`` and ``tab:comparison``
        (default: a like-paper simulation, labelled SIMULATED).
    only : iterable of str, optional
        File names of :data:`FIGURES` to write; the bar chart and the table are made
        together.

    Returns
    -------
    dict of str to Path
        ``{file name: path}`` of what was written.

    Raises
    ------
    InputError
        A name in ``only`` that is not in :data:`FIGURES`.

    References
    ----------
    .. [1] TexSketch: Fig. ``fig:pipeline``, ``fig:style_variants``, ``fig:our_results``,
       ``fig:comparison``, ``fig:mean-rating-bars`` and Table ``tab:comparison``.

    Examples
    --------
    Every figure takes seconds to minutes (``make figures``); a wrong name fails at once:

    >>> make_figures("figures", only=["fig_nope.png"])  # doctest: +NORMALIZE_WHITESPACE
    Traceback (most recent call last):
    ...
    texsketch.errors.InputError: only: unknown figure 'fig_nope.png'; valid: fig_pipeline.png,
    fig_style_variants.png, fig_more_styles.png, fig_style_space.png, fig_our_results.png,
    fig_comparison.png, fig_mean_rating_bars.pdf, tab_comparison.tex, fig_ablations.png,
    fig_metric_validation.png
    """
    out = Path(out_dir)
    wanted = set(FIGURES if only is None else only)
    unknown = wanted - set(FIGURES)
    if unknown:
        raise InputError(f"only: unknown figure {sorted(unknown)[0]!r}; valid: "
                         f"{', '.join(FIGURES)}")
    out.mkdir(parents=True, exist_ok=True)
    done = {}
    if "fig_pipeline.png" in wanted:
        done["fig_pipeline.png"] = fig_pipeline(out / "fig_pipeline.png", seed=seed)
    if "fig_style_variants.png" in wanted:
        done["fig_style_variants.png"] = fig_style_variants(out / "fig_style_variants.png",
                                                            seed=seed)
    if "fig_more_styles.png" in wanted:
        done["fig_more_styles.png"] = fig_more_styles(out / "fig_more_styles.png", seed=seed)
    if "fig_style_space.png" in wanted:
        done["fig_style_space.png"] = fig_style_space(out / "fig_style_space.png", seed=seed)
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
    if "fig_metric_validation.png" in wanted:
        done["fig_metric_validation.png"] = fig_metric_validation(
            out / "fig_metric_validation.png", seed=seed)
    return done
