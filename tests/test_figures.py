"""texsketch.figures / ablation / widgets / viz: the notebook side of the library."""

import numpy as np
import pytest

from texsketch import InputError, ablation, figures, samples, viz, widgets
from texsketch.io import save_image

pytestmark = pytest.mark.slow


def test_make_figures_subset_with_captions(tmp_path):
    done = figures.make_figures(tmp_path, only=["fig_pipeline.png", "tab_comparison.tex"])
    assert set(done) == {"fig_pipeline.png", "fig_mean_rating_bars.pdf", "tab_comparison.tex"}
    for name in done:
        assert (tmp_path / name).stat().st_size > 0
        caption = (tmp_path / name).with_suffix(".txt").read_text()
        assert "made from:" in caption
    assert "seed: 0" in (tmp_path / "fig_pipeline.txt").read_text()
    tex = (tmp_path / "tab_comparison.tex").read_text()
    assert tex.startswith("% SIMULATED") and "ColorizeDiffusionXL" in tex
    assert "SIMULATED" in (tmp_path / "fig_mean_rating_bars.txt").read_text()
    assert (tmp_path / "fig_mean_rating_bars.pdf").read_bytes()[:4] == b"%PDF"
    with pytest.raises(InputError, match="unknown figure"):
        figures.make_figures(tmp_path, only=["fig_nope.png"])


def test_comparison_reads_other_methods_folders(tmp_path):
    sk = {"house": samples.load("house")}
    deco = tmp_path / "deco"
    save_image(deco / "house.png", np.zeros((256, 256, 3), np.uint8))  # another size
    titles, rows, note = figures.comparison_rows(sk, others={"SketchDeco": deco})
    assert titles == ["input", "SketchDeco", "ours"]
    assert rows[0][1].shape == (512, 512, 3) and rows[0][1].max() == 0
    assert "SketchDeco" in note
    titles, rows, note = figures.comparison_rows(sk)
    assert titles[1].startswith("flat fill") and "stand in" in note
    # a method without an output for a sketch: a "missing" tile, named in the note (#25)
    titles, rows, note = figures.comparison_rows(sk, others={"X": tmp_path})
    assert titles == ["input", "X", "ours"] and rows[0][1] is None
    assert "missing (shown as 'missing', not measured): X for 'house'" in note
    with pytest.raises(InputError):
        figures.comparison_rows(sk, others={"X": tmp_path / "no-such-folder"})


def test_style_variants_hold_segmentation_and_colors_fixed():
    res = figures.style_variants(samples.load("fish"), styles=("base", "cel"))
    assert res["cel"].regions is res["base"].regions and res["cel"].plan is res["base"].plan
    assert not np.array_equal(res["cel"].image, res["base"].image)


def test_ablations_remove_one_component_each():
    variants = {k: ablation.ABLATIONS[k] for k in ("full", "no strokes", "JFA (not EDT)",
                                                     "shadow |n·L| (Eq. 7)", "preset: paper")}
    rows = ablation.run_ablations(samples.load("fish"), variants=variants)
    by = {r["name"]: r for r in rows}
    assert by["full"]["result"].layers.components["strokes"].max() > 0
    assert by["no strokes"]["result"].layers.components["strokes"].max() == 0
    assert by["no strokes"]["result"].regions is by["full"]["result"].regions
    assert by["JFA (not EDT)"]["result"].fields.params["nearest"] == "jfa"
    assert by["shadow |n·L| (Eq. 7)"]["result"].fields.params["shadow"] == "abs"
    paper = by["preset: paper"]["result"]
    assert paper.style.name == "paper" and paper.fields.params["nearest"] == "jfa"
    assert paper.plan is by["full"]["result"].plan
    table = ablation.ablation_table(rows)
    assert [t["variant"] for t in table] == list(variants)
    assert all(0 <= t["coverage"] <= 1 for t in table)
    with pytest.raises(InputError, match="unknown stage"):
        ablation.run_ablations(samples.load("fish"), variants={"x": ("nope", {})},
                               metrics=False)


def test_widgets_static_fallback_and_live(tmp_path, capsys, monkeypatch):
    calls = []

    def render(*, a, b):
        calls.append((a, b))
        return np.full((8, 8), a / 10)

    groups = {"g": [widgets.Param("a", 0, 10, 1, 3), widgets.Param("b", 0, 1, 0.1, 0.5)]}
    monkeypatch.setenv("TEXSKETCH_WIDGETS", "static")
    assert not widgets.frontend()
    st = widgets.interactive(render, groups, title="t")
    assert st["widget"] is None and calls == [(3, 0.5)]
    assert "static rendering" in capsys.readouterr().out
    live = widgets.interactive(render, groups, live=True)
    live["sliders"]["a"].value = 7
    assert calls[-1] == (7, 0.5) and live["values"]["a"] == 7
    assert float(live["image"][0, 0]) == pytest.approx(0.7)
    ex = widgets.style_explorer(samples.load("fish"), preview=256, live=True,
                                toml_path=tmp_path / "mine.toml")
    before = ex["image"].copy()
    assert before.min() < 100  # a coloured preview, not blank paper
    ex["sliders"]["stroke_length"].value = 40
    assert not np.array_equal(before, ex["image"])
    from texsketch import load_style

    assert ex["controls"]["saved"].value == ""  # nothing written, nothing said
    assert load_style(ex["save"]()).stroke_length == 40
    assert "wrote" in ex["controls"]["saved"].value
    with pytest.raises(InputError, match="unknown slider"):
        widgets.interactive(render, groups, live=True)["set_values"]({"nope": 1})
    widgets.interactive(render, groups, live=True)["set_values"]({"a": 2, "b": 0.2})
    assert calls[-1] == (2, 0.2) and calls[-2] != (2, 0.5)  # one render after both moved
    with pytest.raises(InputError, match="repeat"):
        widgets.interactive(render, {"x": groups["g"], "y": groups["g"][:1]}, live=False)


def test_style_explorer_presets_seed_and_save_label(tmp_path):
    """The dropdown lists every preset; sliders start at the chosen style's values; the
    seed box re-plans colours; the save line changes only once a file is written (#25)."""
    from texsketch import load_style
    from texsketch.styles import preset_names

    ex = widgets.style_explorer(samples.load("cat_face"), category="cat_face", preview=96,
                                live=True, toml_path=tmp_path / "no" / "such" / "dir" / "x.toml")
    c = ex["controls"]
    assert list(c["style"].options) == preset_names()
    assert {"pencil", "crosshatch", "marker", "gouache", "inkwash", "halftone"} <= set(
        c["style"].options)
    assert ex["style"]().name == "base-custom"
    c["style"].value = "crosshatch"
    hatch = load_style("crosshatch")
    assert ex["sliders"]["hatch_strength"].value == pytest.approx(hatch.hatch_strength)
    assert ex["sliders"]["stroke_tau"].value == pytest.approx(hatch.stroke_tau)
    assert ex["style"]().name == "crosshatch-custom"
    ex["choose"]("halftone")  # the programmatic call moves the dropdown too
    assert c["style"].value == "halftone"
    assert ex["sliders"]["halftone_strength"].value == pytest.approx(
        load_style("halftone").halftone_strength)
    before = ex["image"].copy()
    c["seed"].value = 5
    assert not np.array_equal(before, ex["image"])  # new colours and light
    # a click whose write fails says so and writes nothing
    (tmp_path / "no").write_text("a file where a folder should be")
    c["save"].click()
    assert "not saved" in c["saved"].value and "wrote" not in c["saved"].value
    ok = widgets.style_explorer(samples.load("fish"), preview=64, live=True,
                                toml_path=tmp_path / "mine.toml")
    assert ok["controls"]["saved"].value == ""
    ok["controls"]["save"].click()
    assert "wrote" in ok["controls"]["saved"].value
    assert load_style(tmp_path / "mine.toml").name == "base-custom"


def test_viz_panels_and_images():
    import texsketch

    res = texsketch.colorize(samples.load("fish"), style="base")
    panels = viz.pipeline_panels(res)
    names = [n for n, _ in panels]
    assert names[0] == "input sketch" and names[-1] == "§3.5 composite"
    assert any("M_shadow" in n for n in names) and any("strokes" in n for n in names)
    grid = viz.panel_grid(panels, ncol=5, tile=64)
    assert grid.dtype == np.uint8 and grid.shape[1] == 5 * 70 + 6
    assert viz.png_bytes(grid)[:8] == b"\x89PNG\r\n\x1a\n"
    sw = viz.swatches(res.plan)
    assert sw.shape[0] >= len(res.plan) * 44
    rec = viz.plan_records(res.plan)
    assert {r["region"] for r in rec} == {c.region_id for c in res.plan}
    img = viz.field_image(np.array([[0.0, 1.0]]), mask=np.array([[True, False]]))
    assert img[0, 1].tolist() == [255, 255, 255] and img[0, 0].tolist() != [255, 255, 255]


def test_comparison_marks_a_missing_output_and_goes_on(tmp_path):
    """One missing file of another method is 'missing' in the grid, not an error (#25)."""
    import numpy as np

    from texsketch import figures, load_sketch, samples, viz
    from texsketch.io import save_image

    sketches = {n: load_sketch(samples.load(n), max_side=64) for n in ("fish", "tree")}
    save_image(tmp_path / "deco" / "fish.png", np.full((64, 64, 3), 200, np.uint8))
    titles, rows, note = figures.comparison_rows(sketches, others={"SketchDeco": tmp_path / "deco"})
    assert titles == ["input", "SketchDeco", "ours"]
    assert rows[0][1] is not None and rows[1][1] is None
    assert "missing (shown as 'missing', not measured): SketchDeco for 'tree'" in note
    sheet = viz.contact_sheet(rows, titles=titles, tile=64)
    assert sheet.shape[0] > 2 * 64
