"""Cel shading reads as cel: every Q level reachable, smooth band edges, connected bands."""

import cv2
import numpy as np
import pytest

import texsketch
from texsketch import samples
from texsketch.stylization import quantize, smooth_quantize


def test_paper_q_reaches_its_top_level_only_at_one():
    v = np.linspace(0, 1, 1001, dtype=np.float32)
    q = quantize(v, 3)
    assert (q == 1).sum() == 1 and q[-1] == 1  # only v = 1 exactly
    assert np.isclose(np.mean(q == 0.5), 0.5, atol=0.01)


def test_all_levels_mode_uses_equal_bins():
    v = np.linspace(0, 1, 3001, dtype=np.float32)[:-1]
    for levels in (2, 3, 4, 7):
        q = quantize(v, levels, mode="all")
        vals, counts = np.unique(q, return_counts=True)
        np.testing.assert_allclose(vals, np.linspace(0, 1, levels), atol=1e-6)
        np.testing.assert_allclose(counts / len(v), 1 / levels, atol=2e-3)
    assert quantize(np.float32(1.0), 3, mode="all") == 1


@pytest.mark.parametrize("mode", ["paper", "all"])
def test_smooth_quantize_is_q_away_from_edges_and_blends_at_them(mode):
    x = np.linspace(0, 1, 400, dtype=np.float32)
    v = np.tile(x, (5, 1))  # a ramp: 1/400 per px
    hard, soft = quantize(v, 3, mode=mode), smooth_quantize(v, 3, 2.0, mode=mode)
    edge = np.abs(soft - hard) > 1e-6
    assert edge.mean() < 0.02  # only pixels within a px of a threshold change
    assert np.all(np.diff(soft[2]) >= -1e-6)  # still monotone
    steps = np.abs(np.diff(soft[2]))
    assert steps.max() < 0.5  # each level step spread over more than one pixel


def _bands(result):
    """Per region and tone band, the areas of the band's connected pieces."""
    sh = result.layers.components["shadow"]
    lab, st = result.layers.labels, result.style
    levels = np.linspace(*st.shadow_range, st.shadow_levels).astype(np.float32)
    idx = np.argmin(np.abs(sh[..., None] - levels), axis=-1)
    out = []
    for rid in np.unique(lab)[1:]:
        m = lab == rid
        for k in range(len(levels)):
            b = (m & (idx == k)).astype(np.uint8)
            if b.any():
                _, _, stats, _ = cv2.connectedComponentsWithStats(b, connectivity=8)
                out.append((int(m.sum()), np.sort(stats[1:, cv2.CC_STAT_AREA])[::-1]))
    return out


def test_cel_has_two_or_three_flat_tones_in_connected_bands():
    pairs, bad, specks, area = 0, 0, 0, 0
    for name in samples.names():
        r = texsketch.colorize(samples.load(name), style="cel", seed=0)
        assert r.style.shadow_levels in (2, 3) and r.style.gabor_weights == (0.0, 0.0, 0.0)
        for region_area, pieces in _bands(r):
            pairs += 1
            big = pieces[pieces >= 0.01 * region_area]
            bad += len(big) > 2
            specks += pieces[pieces < 0.01 * region_area].sum()
            area += pieces.sum()
    # each band of a region is one or two pieces (a U-shaped wall around a door may
    # have three); slivers below 1 % of the region cover almost nothing
    assert bad <= 0.01 * pairs, (bad, pairs)
    assert specks <= 0.005 * area, specks / area


def test_cel_shadow_follows_the_light():
    sk = samples.load("teapot")
    a = texsketch.colorize(sk, style="cel", seed=0, light_angle=0.0)
    b = texsketch.colorize(sk, style="cel", seed=0, light_angle=np.pi)
    assert a.fields.params["shadow"] == "signed"
    assert np.abs(a.image.astype(int) - b.image.astype(int)).max() > 40
