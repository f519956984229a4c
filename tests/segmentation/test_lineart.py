"""§3.1 line-art segmentation on drawn shapes with known answers."""

import warnings

import cv2
import numpy as np
import pytest

from texsketch import samples
from texsketch.errors import InputError
from texsketch.segmentation import SEGMENTERS, preprocess, segment
from texsketch.segmentation._lineart import trapped_ball_fill


def canvas(n=256):
    return np.full((n, n), 255, np.uint8)


def done(img):
    return img.astype(np.float32) / 255.0


def circle(img, c, r, gap_deg=None, t=3):
    if gap_deg is None:
        cv2.circle(img, c, r, 0, t, cv2.LINE_AA)
    else:  # an arc leaving a gap centred at angle 0
        cv2.ellipse(img, c, (r, r), 0, gap_deg[0], gap_deg[1], 0, t, cv2.LINE_AA)
    return img


def test_single_circle_area():
    img = done(circle(canvas(), (128, 128), 80))
    r = segment(img)
    assert len(r) == 1
    # the mask reaches the middle of the 3 px line: area ≈ π·80²
    assert r.regions[0].area == pytest.approx(np.pi * 80**2, rel=0.03)
    assert not r.regions[0].touches_border


def test_nested_shapes():
    img = canvas()
    cv2.rectangle(img, (28, 28), (228, 228), 0, 3)
    circle(img, (128, 128), 60)
    r = segment(done(img))
    assert len(r) == 2
    areas = sorted(x.area for x in r)
    assert areas[0] == pytest.approx(np.pi * 60**2, rel=0.04)
    assert areas[1] == pytest.approx(200**2 - np.pi * 60**2, rel=0.04)


def test_adjacent_shapes_and_adjacency():
    img = canvas()
    cv2.rectangle(img, (28, 60), (128, 180), 0, 3)
    cv2.rectangle(img, (128, 60), (228, 180), 0, 3)
    r = segment(done(img))
    assert len(r) == 2
    for x in r:
        assert x.area == pytest.approx(100 * 120, rel=0.05)
    a, b = r.ids
    assert r.adjacency() == {a: {b}, b: {a}}


@pytest.mark.parametrize("gap", [1, 2, 3, 4])
def test_gap_does_not_leak(gap):
    img = canvas()
    # an arc of radius 80 with an opening of `gap` pixels (angle ≈ gap / r)
    half = np.degrees(gap / 80.0) / 2 + np.degrees(1.5 / 80)  # line caps eat ~1.5 px each side
    circle(img, (128, 128), 80, gap_deg=(half, 360 - half), t=3)
    if gap >= 2:  # the drawing really has an opening at the right of the circle
        ink = img < 153
        assert not ink[120:137, 205:212].any(axis=1).all()
    r = segment(done(img))
    assert len(r) == 1
    assert r.regions[0].area == pytest.approx(np.pi * 80**2, rel=0.05)


def test_wide_opening_is_not_a_region():
    img = canvas()
    circle(img, (128, 128), 80, gap_deg=(20, 340))  # a wide mouth: it is open
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        r = segment(done(img))
    assert len(r) == 0 or max(x.area for x in r) < 0.5 * np.pi * 80**2


def test_blank_page_warns_and_is_empty():
    with pytest.warns(UserWarning, match="no closed region"):
        r = segment(np.ones((64, 64), np.float32))
    assert len(r) == 0 and r.labels.shape == (64, 64) and not r.labels.any()


def test_background_excluded_and_tight_crop_kept():
    img = canvas(100)
    cv2.rectangle(img, (0, 0), (99, 99), 0, 3)  # outline on the image edge
    r = segment(done(img))
    assert len(r) == 1  # the square's inside is a region, though its line touches the edge
    assert r.regions[0].area > 0.9 * 100 * 100


def test_constricted_area_is_one_region():
    img = canvas()
    pts = np.array([[30, 40], [220, 40], [220, 90], [140, 100], [140, 110], [220, 120],
                    [220, 200], [30, 200], [30, 120], [110, 110], [110, 100], [30, 90]])
    cv2.polylines(img, [pts], True, 0, 3, cv2.LINE_AA)  # a bow tie with a 10 px waist
    assert len(segment(done(img))) == 1


def test_deterministic_and_no_mutation():
    s = samples.load("cat_face_freehand")
    before = s.copy()
    a, b = segment(s), segment(s)
    assert np.array_equal(a.labels, b.labels)
    assert np.array_equal(s, before)


def test_unknown_method_lists_valid():
    with pytest.raises(InputError, match="valid: lineart, sam"):
        segment(np.ones((8, 8)), method="magic")
    assert set(SEGMENTERS) == {"lineart", "sam"}


def test_min_area_filter():
    img = canvas()
    circle(img, (60, 60), 6, t=2)  # tiny
    circle(img, (160, 160), 50)
    assert len(segment(done(img), min_area=500)) == 1
    assert len(segment(done(img), min_area=10)) == 2


def test_trapped_ball_separates_through_gap():
    free = np.ones((40, 80), bool)
    free[:, 39:41] = False
    free[18:21, 39:41] = True  # a 3 px hole in the wall
    lab = trapped_ball_fill(free, radii=(3,))
    assert lab[20, 10] != lab[20, 70] and lab[20, 10] > 0 and lab[20, 70] > 0


def test_preprocess_keeps_range_and_contours():
    img = done(circle(canvas(64), (32, 32), 20))
    noisy = np.clip(img + np.random.default_rng(0).normal(0, 0.05, img.shape), 0, 1)
    pre = preprocess(noisy.astype(np.float32))
    assert pre.dtype == np.float32 and pre.min() >= 0 and pre.max() <= 1
    assert pre[32, 12] < 0.4 and pre[32, 32] > 0.9  # line still dark, paper still white
    assert np.std(pre[28:36, 28:36]) < np.std(noisy[28:36, 28:36])  # noise suppressed


@pytest.mark.parametrize("name", samples.names())
def test_every_sample_has_regions(name):
    r = segment(samples.load(name))
    assert 8 <= len(r) <= 40
    assert not any(x.touches_border for x in r)


def test_fragment_chains_merge_downhill_into_the_large_region():
    from texsketch.segmentation._lineart import _merge_fragments

    labels = np.zeros((10, 30), np.int32)
    labels[:, :20] = 1  # large
    labels[:, 20:23] = 3  # small pieces in a chain 1 | 3 | 2 | 4
    labels[:, 23:26] = 2
    labels[:, 26:30] = 4
    free = np.ones(labels.shape, bool)
    out = _merge_fragments(labels, free, merge_area=80)  # 2 ∪ 4 = 70 px is still small
    assert (out == 1).all()  # every sliver ended in the large region, none swapped


def test_isolated_small_pieces_merge_into_each_other_not_in_circles():
    from texsketch.segmentation._lineart import _merge_fragments

    labels = np.zeros((6, 6), np.int32)
    labels[:3, :3], labels[:3, 3:], labels[3:, :3], labels[3:, 3:] = 1, 2, 3, 4
    out = _merge_fragments(labels, np.ones(labels.shape, bool), merge_area=100)
    assert len(np.unique(out)) == 1  # all four are small: they join into one piece
