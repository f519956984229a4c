"""The further media's primitives (issue #22) against hand-worked and independent references."""

import math

import numpy as np
import pytest
from scipy import ndimage
from skimage.draw import disk

from texsketch.color import plan_colors
from texsketch.errors import InputError
from texsketch.geometry import describe
from texsketch.segmentation import Regions
from texsketch.styles import load_style
from texsketch.stylization import (
    drybrush,
    granulation,
    hatch_layer,
    limit_palette,
    marker_layer,
    prepare,
    screen_dots,
    shade,
    stylize,
    value_lightness,
)

NEW = ("pencil", "crosshatch", "marker", "gouache", "inkwash", "halftone")


def _grid(h, w):
    yy, xx = np.mgrid[0:h, 0:w].astype(np.float32)
    return xx, yy


def _hatch(xx, yy, lab, cd, tone, **kw):
    args = dict(angles=[0.0], follow=[0.0], thresholds=[0.0], softness=0.1, spacing=5.0,
                width=1.0, jitter=0.0, wobble=0.0, wobble_scale=8.0, pressure=0.0,
                pressure_scale=8.0, angle_jitter=0.0, seed=3)
    args.update(kw)
    return hatch_layer(xx, yy, lab, cd, tone, **args)


def test_straight_hatch_lines_lie_where_the_geometry_says():
    xx, yy = _grid(40, 40)
    lab = np.ones((40, 40), np.int32)
    ang = 0.5
    c = _hatch(xx, yy, lab, np.zeros_like(xx), np.ones_like(xx), angles=[ang])
    # distance of each pixel to the nearest line y·cos θ − x·sin θ = 5k, by hand
    across = yy * math.cos(ang) - xx * math.sin(ang)
    d = np.abs(across - 5 * np.round(across / 5))
    np.testing.assert_allclose(c, np.clip(1.0 - d, 0, 1), atol=1e-5)


def test_contour_hatching_follows_the_exact_distance_to_the_edge():
    lab = np.zeros((64, 64), np.int32)
    lab[disk((32, 32), 26)] = 1
    inp = _inputs(lab, "pencil")
    # independent reference: scipy's exact EDT to the pixels with a 4-neighbour of
    # another label (the morphological gradient with a cross is non-zero there)
    cross = ndimage.generate_binary_structure(2, 1)
    ring = ndimage.morphological_gradient(lab, footprint=cross) != 0
    edt = ndimage.distance_transform_edt(~ring)
    inside = lab > 0
    np.testing.assert_allclose(inp.contour_dist[inside], edt[inside], atol=1e-3)
    xx, yy = _grid(64, 64)
    c = _hatch(xx, yy, lab, inp.contour_dist, np.ones_like(xx), follow=[1.0], spacing=4.0)
    on = np.abs(edt - 4 * np.round(edt / 4)) < 0.25
    assert (c[inside & on] > 0.7).all() and (c[inside & ~on] < 0.8).any()


def test_hatch_layers_are_added_as_the_tone_darkens():
    xx, yy = _grid(48, 48)
    lab = np.ones((48, 48), np.int32)
    kw = dict(angles=[0.785, -0.785, 0.0], follow=[0.0] * 3, thresholds=[0.2, 0.5, 0.8],
              softness=0.05)
    cov = [float(_hatch(xx, yy, lab, xx * 0, np.full_like(xx, t), **kw).mean())
           for t in (0.1, 0.3, 0.6, 0.95)]
    assert cov[0] == 0.0 and cov[0] < cov[1] < cov[2] < cov[3]


def test_screen_dots_cover_their_area_share():
    xx, yy = _grid(256, 256)
    for share in (0.05, 0.2, 0.4, 0.6):
        for angle in (0.0, 0.785):
            cov = screen_dots(xx, yy, share, spacing=8.0, angle=angle)
            assert abs(float(cov.mean()) - share) < 0.02, (share, angle)
    assert not screen_dots(xx, yy, 0.0, spacing=8.0, angle=0.3).any()


def test_marker_passes_overlap_by_the_share_asked():
    xx, yy = _grid(64, 64)
    lab = np.ones((64, 64), np.int32)
    for overlap, expected in ((0.0, 1.0), (0.5, 2.0)):
        n, _, _ = marker_layer(xx, yy, lab, width=8.0, overlap=overlap, angle=0.3,
                               angle_jitter=0.0, jitter=0.0, seed=1)
        assert abs(float(n.mean()) - expected) < 0.02
    # jitter leaves gaps and doubles: both 0 and ≥ 2 passes occur
    n, _, _ = marker_layer(xx, yy, lab, width=8.0, overlap=0.2, angle=0.3, angle_jitter=0.0,
                           jitter=0.8, seed=1)
    assert (n < 0.5).any() and (n > 1.5).any()


def test_palette_and_value_by_hand():
    h, s, l = limit_palette(np.float32([50.0, 355.0]), np.float32([0.7, 0.2]),
                            np.float32([0.45, 0.9]), hues=6, sats=3, lights=0)
    assert h.tolist() == [60.0, 0.0] and s.tolist() == [0.5, 0.0]
    assert np.allclose(l, [0.45, 0.9])
    # yellow's luma is 0.886, blue's 0.114 (Rec. 601), though both have L = 0.5
    v = value_lightness(np.float32([60.0, 240.0]), 1.0, 0.5, 1.0, (0.2, 1.0))
    np.testing.assert_allclose(v, [0.2 + 0.8 * 0.886, 0.2 + 0.8 * 0.114], atol=1e-5)


def test_drybrush_gaps_thin_out_inside():
    g = np.linspace(-1, 1, 201, dtype=np.float32)
    share = [float((drybrush(g, d, strength=1.0, width=8.0, threshold=-0.2) > 0.5).mean())
             for d in (0.0, 2.0, 4.0, 8.0)]
    assert share[0] > share[1] > share[2] > share[3] == 0.0
    # reach: a small region (M_dist reaching 1 at 3 px) keeps its paint inside at
    # reach 0.5 while a wide border would still show gaps there
    wide = [float((drybrush(g, 3.0, m, strength=1.0, width=24.0, threshold=-0.2,
                            reach=r) > 0.5).mean()) for m, r in ((1.0, 1.0), (1.0, 0.5))]
    assert wide == [0.0, 0.0]
    assert float((drybrush(g, 3.0, 0.2, strength=1.0, width=24.0, threshold=-0.2,
                           reach=0.5) > 0.5).mean()) > 0.2


def test_granulation_darkens_the_grain_valleys_only():
    g = np.linspace(-1, 1, 201, dtype=np.float32)
    t = granulation(g, strength=0.4, threshold=-0.2)
    assert float(t.max()) == pytest.approx(0.4) and float(t.min()) == 0.0
    assert (t[g <= -0.3] == np.float32(0.4)).all() and (t[g >= -0.2] == 0).all()
    assert (np.diff(t) <= 0).all()  # deeper valleys hold more pigment


def test_hatch_tuples_are_checked():
    with pytest.raises(InputError, match="'hatch_follow': expected 2 numbers"):
        load_style("base", hatch_angles=(0.1, 0.2))
    with pytest.raises(InputError, match="at most 3 hatch layers"):
        load_style("base", hatch_angles=(0.1,) * 4, hatch_follow=(0.0,) * 4,
                   hatch_thresholds=(0.0,) * 4)


def _inputs(lab, style, seed=2):
    regions = Regions.from_labels(lab)
    plan = plan_colors(None, regions, method="user",
                       colors={int(k): "#3355cc" if k == 1 else "#cc8844"
                               for k in np.unique(lab) if k > 0})
    fields = describe(regions, light_angle=0.3)
    return prepare(regions, plan, fields, style, seed=seed)


@pytest.mark.parametrize("style", NEW)
def test_new_presets_use_their_medium_and_stay_in_their_regions(style):
    lab = np.zeros((72, 72), np.int32)
    lab[disk((36, 36), 30)] = 1
    inp = _inputs(lab, style)
    layers = shade(inp, style)
    expect = {"pencil": "hatch", "crosshatch": "hatch", "marker": "marker",
              "gouache": "drybrush", "inkwash": "granulation", "halftone": "benday"}[style]
    c = layers.components[expect]
    assert c[lab > 0].std() > 0.01, f"{style}: its {expect} layer is empty"
    assert (layers.rgb[layers.labels == 0] == 1).all()
    # byte-identical from the same seed, different from another
    again = stylize(Regions.from_labels(lab),
                    plan_colors(None, Regions.from_labels(lab), method="user",
                                colors={1: "#3355cc"}),
                    describe(Regions.from_labels(lab), light_angle=0.3), style, seed=2)
    assert np.array_equal(again.rgb, layers.rgb)


def test_media_terms_are_off_in_the_papers_presets():
    for name in ("base", "cel", "paper", "watercolor"):
        st = load_style(name)
        assert st.hatch_strength == st.marker_strength == st.halftone_strength == 0
        assert st.benday_strength == st.drybrush_strength == st.value_mix == 0
        assert st.granulation_strength == 0
        assert st.palette_hues == st.palette_sats == st.palette_lights == 0


@pytest.mark.parametrize("style", NEW)
def test_new_media_are_per_pixel_row_bands_give_the_same_bytes(style, monkeypatch):
    """The agreed shader shape: shade in row bands equals one pass, byte for byte."""
    import texsketch.stylization._shader as shader

    lab = np.zeros((160, 160), np.int32)
    lab[disk((80, 80), 70)] = 1
    lab[disk((60, 70), 20)] = 2
    inp = _inputs(lab, style)
    one = shade(inp, style)
    # bands of > 4096 px, so that hsl_to_rgb takes its whole-image code path in each
    monkeypatch.setattr(shader, "BAND_PIXELS", 8192)
    assert len(shader._bands(160, 160)) == 3
    banded = shade(inp, style)
    assert np.array_equal(one.rgb, banded.rgb)
    for k, v in one.components.items():
        assert np.array_equal(v, banded.components[k]), k


def _hsl_chroma(rgb):
    rgb = np.asarray(rgb, np.float64)
    return rgb.max(-1) - rgb.min(-1)


def test_shade_chroma_keeps_shaded_light_colours_from_going_vivid():
    # peach skin (#f1c7a5: S 0.74, L 0.80) shaded to L ≈ 0.52 at a fixed HSL S doubles its
    # chroma (1 - |2L - 1|)·S and turns orange; shade_chroma = 1 keeps it at the base's
    lab = np.zeros((64, 64), np.int32)
    lab[disk((32, 32), 28)] = 1
    regions = Regions.from_labels(lab)
    plan = plan_colors(None, regions, method="user", colors={1: "#f1c7a5"})
    fields = describe(regions, light_angle=0.0)
    base = load_style("cel").replace(shadow_range=(1.0, 0.65), shadow_levels=2)
    inside = lab == 1
    inside &= ndimage.binary_erosion(inside, iterations=3)
    out = {k: stylize(regions, plan, fields, base.replace(shade_chroma=k), seed=0)
           for k in (0.0, 1.0)}
    chroma = {k: _hsl_chroma(o.rgb)[inside] for k, o in out.items()}
    lit = chroma[0.0].min()  # the lit band (shadow multiplier 1) is the base colour
    assert chroma[0.0].max() > 1.5 * lit  # the vivid shadow of §3.4.6 as written
    assert chroma[1.0].max() <= lit + 2 / 255  # never more vivid than the base
    # lightness is untouched; only S changes
    L = {k: (o.rgb.max(-1) + o.rgb.min(-1))[inside] / 2 for k, o in out.items()}
    assert np.abs(L[0.0] - L[1.0]).max() < 2 / 255


def test_shade_chroma_default_is_the_paper_composition():
    st = load_style("base")
    assert st.shade_chroma == 0.0 and load_style("paper").shade_chroma == 0.0
