"""colorize() end to end and §3.5 compositing."""

import dataclasses
import io

import numpy as np
import pytest
from PIL import Image

import texsketch
from texsketch import samples
from texsketch.compositing import composite, screen
from texsketch.errors import InputError


@pytest.fixture(scope="module")
def fish():
    return samples.load("fish")


@pytest.fixture(scope="module")
def results(fish):
    return {st: texsketch.colorize(fish, style=st, seed=1) for st in ("base", "cel", "watercolor")}


def png_bytes(img):
    buf = io.BytesIO()
    Image.fromarray(img).save(buf, "PNG")
    return buf.getvalue()


def test_result_holds_every_stage(results, fish):
    r = results["base"]
    assert r.image.shape == (*fish.shape, 3) and r.image.dtype == np.uint8
    assert len(r.regions) >= 8 and len(r.plan) == len(r.regions)
    assert r.fields.shape == fish.shape and r.layers.rgb.shape == (*fish.shape, 3)
    assert {"segment", "colors", "describe", "stylize", "composite", "total"} <= set(r.timings)
    assert r.provenance["seed"] == 1 and r.provenance["style"]["name"] == "base"
    assert r.flat.shape == r.image.shape


@pytest.mark.parametrize("style", ["base", "cel", "watercolor"])
def test_ink_stays_dark_paper_stays_white_regions_colored(results, fish, style):
    r = results[style]
    img = r.image.astype(np.float32) / 255
    ink = fish < 0.3
    assert (img[ink].max(axis=1) < 0.35).mean() >= 0.98
    # paper: outside every region and away from the boundary (watercolor bleeds near it)
    from scipy import ndimage as ndi

    far = ~ndi.binary_dilation(r.regions.foreground | ink, iterations=8)
    assert (img[far] > 0.99).all()
    for reg in r.regions:
        m = (r.regions.labels == reg.id) & ~ink
        pix = img[m]
        sat = pix.max(axis=1) - pix.min(axis=1)
        assert np.median(sat) > 0.05 or np.median(pix.mean(axis=1)) < 0.9  # colored, not paper


def test_styles_are_distinguishable(results):
    a, b, c = (results[s].image.astype(np.float32) for s in ("base", "cel", "watercolor"))
    assert np.abs(a - b).mean() > 2 and np.abs(a - c).mean() > 2 and np.abs(b - c).mean() > 2
    # cel is flat: much less local texture than base
    def texture(x):
        g = x.mean(axis=2)
        return np.abs(np.diff(g, axis=1)).mean()

    assert texture(b) < 0.7 * texture(a)


def test_same_seed_byte_identical_png_different_seed_differs(fish, results):
    again = texsketch.colorize(fish, style="base", seed=1)
    assert png_bytes(again.image) == png_bytes(results["base"].image)
    other = texsketch.colorize(fish, style="base", seed=2)
    assert other.fields.light_angle != again.fields.light_angle
    assert not np.array_equal(other.layers.components["strokes"],
                              again.layers.components["strokes"])
    assert [c.hsl for c in other.plan] != [c.hsl for c in again.plan]


def test_stage_reuse_for_ablations(results, fish):
    r = results["base"]
    swapped = texsketch.colorize(fish, style="cel", seed=1, regions=r.regions, plan=r.plan,
                                 fields=r.fields)
    assert swapped.plan is r.plan and swapped.regions is r.regions
    # the style fixes the fields it shades (cel ignores larger holes): reused base fields
    # give the cel image of base's field settings
    assert swapped.fields is r.fields
    same = texsketch.colorize(fish, style="cel", seed=1,
                              hole_fraction=r.style.describe.hole_fraction)
    assert np.array_equal(swapped.image, same.image)


def test_overrides_route_to_stages(fish):
    r = texsketch.colorize(fish, seed=0, min_area=5000, stroke_length=30.0, sigma=20.0)
    assert r.style.stroke_length == 30.0
    assert all(x.area >= 5000 for x in r.regions)
    from texsketch.pipeline import PipelineSettings, pipeline_options

    s, seg, col = pipeline_options(open_width=9.0, span_radius=0, tones=3, encoder="e.onnx")
    assert s.lineart.open_width == 9.0 and s.style.describe.span_radius == 0
    assert s.heuristic.tones == 3 and seg == {"encoder": "e.onnx"} and col == {}
    # the same run from a PipelineSettings, changed with dataclasses.replace
    cfg = PipelineSettings()
    cfg = dataclasses.replace(cfg, segment=dataclasses.replace(cfg.segment, min_area=5000),
                              style=cfg.style.replace(stroke_length=30.0, describe_sigma=20.0))
    assert np.array_equal(texsketch.colorize(fish, cfg, seed=0).image, r.image)
    # a plain name two planners declare sets both; the qualified one sets one
    s = PipelineSettings().replace(contrast=30.0, palette_gap=5)
    assert s.heuristic.contrast == s.palette.contrast == 30.0
    assert (s.palette.gap, s.heuristic.gap) == (5, 3)
    with pytest.raises(InputError, match="unknown parameter 'bogus'"):
        texsketch.colorize(fish, bogus=1)
    with pytest.raises(InputError, match="seed"):
        texsketch.colorize(fish, seed=-1)
    with pytest.raises(InputError, match="renderer"):
        texsketch.colorize(fish, renderer="cycles-not-here")


def test_input_not_mutated(fish):
    before = fish.copy()
    texsketch.colorize(fish, style="cel")
    assert np.array_equal(fish, before)


def test_composite_lines_paper_and_screen():
    sketch = np.ones((20, 20), np.float32)
    sketch[10, :] = 0.0
    labels = np.zeros((20, 20), np.int32)
    labels[2:18, 2:18] = 1
    rgb = np.zeros((20, 20, 3), np.float32)
    rgb[...] = (0.8, 0.2, 0.2)
    out = composite(sketch, labels, rgb, boundary_strength=0.0)
    assert (out[10] == 0).all()  # ink multiplied back
    assert (out[0, 0] == 255).all()  # ReplaceBlack → paper
    assert tuple(out[6, 6]) == (204, 51, 51)
    assert screen(np.float32(0.0), np.float32(0.3)) == pytest.approx(0.3)
    with pytest.raises(InputError, match="shapes differ"):
        composite(sketch, labels[:5], rgb)


@pytest.mark.parametrize("style", ["base", "watercolor"])
def test_blank_page_gives_paper_and_a_warning(style):
    with pytest.warns(UserWarning, match="no closed region"):
        r = texsketch.colorize(np.ones((40, 60), np.float32), style=style)
    assert len(r.regions) == 0 and (r.image == 255).all()


def test_tiny_and_non_square_inputs():
    s = np.ones((30, 90), np.float32)
    s[5, 5:80] = s[25, 5:80] = 0
    s[5:26, 5] = s[5:26, 79] = 0
    r = texsketch.colorize(s, min_area=10)
    assert len(r.regions) == 1 and r.image.shape == (30, 90, 3)


def test_renamed_options_name_their_new_name(fish):
    with pytest.raises(InputError, match=r"^colorize: 'describe_method' is now 'nearest'$"):
        texsketch.colorize(fish, describe_method="jfa")
    with pytest.raises(InputError, match=r"^colorize: 'color_tones' is now 'tones'$"):
        texsketch.colorize(fish, color_tones=3)
    with pytest.raises(InputError, match=r"^colorize: 'preprocess_options' is now "
                       r"'preprocess_<name>"):
        texsketch.colorize(fish, preprocess_options={"sigma_space": 3.0})
    with pytest.raises(InputError, match=r"'fields_method': now 'nearest' in the \[describe\]"):
        texsketch.colorize(fish, fields_method="jfa")
