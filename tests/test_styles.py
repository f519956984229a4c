"""§5 styles: presets, validation, user TOML files."""


import dataclasses
from pathlib import Path

import numpy as np
import pytest

from texsketch import colorize as texsketch_colorize
from texsketch.errors import InputError
from texsketch.styles import Style, list_styles, load_style, preset_names


def test_presets_exist_and_describe_themselves():
    names = preset_names()
    assert {"base", "cel", "watercolor"} <= set(names)
    for name, desc in list_styles():
        assert desc and "\n" not in desc
        assert load_style(name).name == name


def test_presets_differ_as_the_paper_says():
    base, cel, wc = load_style("base"), load_style("cel"), load_style("watercolor")
    assert all(w == 0 for w in cel.gabor_weights)  # cel: no Gabor
    assert 2 <= cel.shadow_levels <= 3  # heavily quantised shadow bands
    assert 0 < cel.stroke_tau < 0.2 and 0 < cel.dot_tau < 0.2  # sparse primitives kept
    assert wc.mask_warp > 0  # warped masks
    assert (1 - wc.shadow_range[1]) < (1 - base.shadow_range[1]) / 2  # weaker shadow
    assert max(wc.gabor_frequencies) < min(base.gabor_frequencies)  # low frequency
    assert wc.wash_octaves > 1  # multi-scale


def test_unknown_key_and_out_of_range_name_the_parameter(tmp_path):
    (tmp_path / "a.toml").write_text('extends = "base"\nstroke_lenght = 3\n')
    with pytest.raises(InputError, match="unknown style parameter 'stroke_lenght'"):
        load_style(tmp_path / "a.toml")
    with pytest.raises(InputError, match="'dot_tau': must be in \\[0, 1\\], got 1.5"):
        load_style("base", dot_tau=1.5)
    with pytest.raises(InputError, match="'shadow_levels': expected an integer"):
        load_style("base", shadow_levels=2.5)
    with pytest.raises(InputError, match="'grain_range': expected 2 numbers"):
        Style(grain_range=(1.0,))
    with pytest.raises(InputError, match="unknown; presets: base"):
        load_style("nope")
    (tmp_path / "bad.toml").write_text("x = [")
    with pytest.raises(InputError, match="invalid TOML"):
        load_style(tmp_path / "bad.toml")


def test_user_toml_extends_and_sections(tmp_path):
    (tmp_path / "mine.toml").write_text(
        'extends = "cel"\ndescription = "mine"\n[stroke]\nlength = 40\n[shadow]\nlevels = 5\n'
    )
    st = load_style(str(tmp_path / "mine.toml"))
    assert st.name == "mine" and st.stroke_length == 40.0 and st.shadow_levels == 5
    assert st.gabor_weights == load_style("cel").gabor_weights


def test_round_trip_toml(tmp_path):
    st = load_style("watercolor")
    (tmp_path / "w.toml").write_text(st.to_toml())
    assert load_style(tmp_path / "w.toml").replace(name="watercolor") == st


def test_frozen():
    with pytest.raises(AttributeError):
        load_style("base").stroke_length = 1.0


def test_string_parameters_are_checked():
    with pytest.raises(InputError, match=r"\[describe\] shadow: unknown 'lambert'; valid: abs"):
        load_style("base", describe_shadow="lambert")
    with pytest.raises(InputError, match="'quantize_mode'"):
        load_style("base", quantize_mode=3)


def test_presets_light_one_side_and_paper_keeps_abs():
    for name in preset_names():
        expected = "abs" if name == "paper" else "signed"
        assert load_style(name).describe.shadow == expected, name


def test_paper_preset_is_the_papers_equations():
    from texsketch import samples

    st = load_style("paper")
    d = st.describe
    assert (d.shadow, d.nearest, d.span_radius, d.curv_smooth, d.hole_fraction) == (
        "abs", "jfa", 0.0, 0.0, 0.0)
    r = texsketch_colorize(samples.load("fish"), style="paper")
    assert r.fields.params["nearest"] == "jfa" and r.fields.params["shadow"] == "abs"
    c = r.layers.components
    assert (c["rim"] == 1).all() and not {"tooth", "wash", "edge"} & set(c)
    # L = L₀·𝒢·M_shadow·M_curv, then the stroke and dot layers (§3.4.6)
    region = r.layers.labels > 0
    _, _, L0 = r.plan.hsl_maps(r.layers.labels)
    L = (L0 * c["grain"] * c["shadow"] * c["curv"] * (1 - st.stroke_strength * c["strokes"])
         * (1 - st.dot_strength * c["dots"]))
    L = np.clip(L, *st.lightness_clip)
    np.testing.assert_allclose(r.layers.hsl[2][region], L[region], atol=1e-5)


def test_every_parameter_of_every_preset_has_a_source_and_the_doc_is_current():
    from pathlib import Path

    from texsketch.styles import parameter_source, parameter_table, preset_notes

    for name in preset_names():
        st, notes = load_style(name), preset_notes(name)
        for flat in Style.flat_fields():
            if flat in ("name", "description"):
                continue
            src, why = parameter_source(st, flat, notes)
            assert src in ("paper", "chosen") and why, (name, flat)
    # the paper preset's deviations from the paper are only values the paper does not give
    st = load_style("paper")
    values = st.flat_params()
    for name, f in Style.flat_fields().items():
        if f.metadata.get("paper") is not None:
            assert values[name] == f.metadata["paper"], name
    doc = Path(__file__).parents[1] / "docs" / "style_parameters.md"
    assert doc.read_text("utf-8") == parameter_table() + "\n", (
        "docs/style_parameters.md is stale: texsketch styles --table > docs/style_parameters.md")


#: The presets issue #22 adds (the paper's §6 future work).
NEW_STYLES = ("pencil", "crosshatch", "marker", "gouache", "inkwash", "halftone")
#: Pairs allowed closer than base–cel (0.489): none. Gouache was the last (0.19 to base,
#: 0.30 to paper, 0.49 to cel in session 5) while it shaded in two bands and had a
#: continuous dry-brush band; flat fills with sparse dry-brush flecks put it ≥ 0.57 from
#: every other preset (session 6, issue #22).
KNOWN_CLOSE: frozenset[frozenset[str]] = frozenset()


@pytest.mark.slow
def test_new_styles_are_distinct_from_every_other_style():
    """Texture-statistics distance ≥ the base–cel distance (texsketch.metrics, issue #22)."""
    from itertools import combinations

    from texsketch import metrics
    from texsketch.bench import scaled_sample
    from texsketch.figures import style_variants

    names = preset_names()
    grams = {n: [] for n in names}
    for sample in ("house", "cat_face", "flower", "teapot"):
        res = style_variants(scaled_sample(sample, 256), styles=names, seed=0)
        for n, r in res.items():
            grams[n].append(metrics.texture_statistics(r.image, sketch=r.sketch,
                                                       regions=r.regions))

    def dist(a, b):  # mean over the samples
        return float(np.mean([metrics.gram_distance(x, y)
                              for x, y in zip(grams[a], grams[b], strict=True)]))

    bar = dist("base", "cel")
    close = {}
    for a, b in combinations(names, 2):
        if (a in NEW_STYLES or b in NEW_STYLES) and dist(a, b) < bar:
            close[frozenset((a, b))] = round(dist(a, b), 3)
    assert set(close) <= KNOWN_CLOSE, (
        f"closer than base–cel ({bar:.3f}): "
        + ", ".join(f"{'–'.join(sorted(k))} {v}" for k, v in close.items()
                    if k not in KNOWN_CLOSE))


def test_sampled_styles_stay_inside_their_family_and_are_reproducible():
    from texsketch.styles import plausible_range, sample_style, sampled_parameters

    for family in preset_names():
        preset = load_style(family)
        for k in range(5):
            st = sample_style(np.random.default_rng(k), family)
            assert st == sample_style(np.random.default_rng(k), family)
            assert st.name == f"{family}~sampled"
            changed = 0
            for name in sampled_parameters():
                v = getattr(st, name)
                vals = v if isinstance(v, tuple) else (v,)
                for x, (lo, hi) in zip(vals, plausible_range(name, family), strict=True):
                    assert lo - 1e-12 <= x <= hi + 1e-12, (family, name, x, lo, hi)
                changed += v != getattr(preset, name)
            assert changed > 5, family
            # what the sampler does not draw is the preset's (levels, modes, fields, ...)
            for f in dataclasses.fields(Style):
                if f.name not in sampled_parameters() and f.name not in ("name", "description"):
                    assert getattr(st, f.name) == getattr(preset, f.name), (family, f.name)
    # a term its family switches off stays off; a flat range stays flat
    cel = sample_style(np.random.default_rng(3), "cel")
    assert cel.mask_warp == 0 and cel.grain_range[0] == cel.grain_range[1]
    assert sample_style(np.random.default_rng(3), "base").hatch_strength == 0


def test_sampler_any_family_and_errors():
    from texsketch.styles import plausible_range, sample_style

    fams = {sample_style(np.random.default_rng(k)).name for k in range(60)}
    assert fams == {f"{n}~sampled" for n in preset_names()}
    with pytest.raises(InputError, match="family 'oil': unknown"):
        sample_style(np.random.default_rng(0), "oil")
    with pytest.raises(InputError, match="'shadow_levels': not sampled"):
        plausible_range("shadow_levels", "base")


def test_style_sampler_doc_is_current():
    from pathlib import Path

    from texsketch.styles import sampler_table

    doc = (Path(__file__).parents[1] / "docs" / "style_sampler.md").read_text("utf-8")
    assert sampler_table() in doc, "docs/style_sampler.md is stale: paste sampler_table()"


def test_gabor_lists_of_different_lengths_are_refused_when_loaded(tmp_path):
    # #26 minor: such a style passed `texsketch styles` and failed on every input later
    bad = tmp_path / "bad.toml"
    bad.write_text('extends = "base"\ngabor_frequencies = [0.3, 0.1]\n'
                   'gabor_weights = [0.5, 0.3, 0.2]\n')
    with pytest.raises(InputError, match="one entry per gabor_frequencies component"):
        load_style(bad)


def test_a_setting_declared_once_works_everywhere(tmp_path):
    """marker_streak_length (#20 item 1): one declaration in Style, and then the library,
    the style TOML, the CLI option, the slider, the docs and the OSL parameter block."""
    from PIL import Image

    from texsketch import load_sketch, samples
    from texsketch.cli import main
    from texsketch.io import save_image
    from texsketch.render import param_block, style_params
    from texsketch.widgets import STYLE_GROUPS

    f = Style.__dataclass_fields__["marker_streak_length"]
    assert f.default == 80.0 and load_style("marker").marker_streak_length == 80.0
    sk = load_sketch(samples.load("house"), max_side=96)
    save_image(tmp_path / "house.png", np.rint(sk * 255).astype(np.uint8))
    plain = texsketch_colorize(tmp_path / "house.png", style="marker", seed=1)
    lib = texsketch_colorize(tmp_path / "house.png", style="marker", seed=1,
                             marker_streak_length=20.0, marker_streak=0.3)
    assert not np.array_equal(lib.image, plain.image)
    # a style file: the [marker] table's streak_length
    toml = tmp_path / "mine.toml"
    toml.write_text('extends = "marker"\n[marker]\nstreak_length = 20.0\nstreak = 0.3\n')
    assert load_style(toml).replace(name="marker") == lib.style
    # the CLI option, derived from the declaration
    assert main(["colorize", str(tmp_path / "house.png"), "-o", str(tmp_path / "o"),
                 "--style", "marker", "--seed", "1", "--marker-streak-length", "20",
                 "--marker-streak", "0.3"]) == 0
    with Image.open(tmp_path / "o" / "house.png") as im:
        assert np.array_equal(np.asarray(im.convert("RGB")), lib.image)
    with pytest.raises(InputError, match=r"'marker_streak_length': must be in \[1, 4096\]"):
        load_style("marker", marker_streak_length=0.5)
    # the notebook slider, the docs and the OSL parameter block
    assert "marker_streak_length" in STYLE_GROUPS["Marker"]
    assert Style.widget("marker_streak_length", 20.0) == (
        "marker_streak_length", 10, 240, 5, 20.0, "marker streak length")
    doc = (Path(__file__).parents[1] / "docs" / "style_parameters.md").read_text("utf-8")
    assert "| `marker_streak_length` | 80 | chosen |" in doc
    assert "float marker_streak_length = 80.0 [[ string label = \"Marker: streak length\"" \
        in param_block()
    assert style_params(lib.style)["marker_streak_length"] == 20.0
