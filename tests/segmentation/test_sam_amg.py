"""Stages of SAM's automatic mask generator, against hand-worked values and references."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import ndimage as ndi

from texsketch.errors import InputError
from texsketch.segmentation._sam import resolve_overlaps
from texsketch.segmentation._sam_amg import (
    SamMask,
    _near_crop_edge,
    _stability,
    box_nms,
    build_point_grid,
    crop_boxes,
    remove_small_regions,
)


def test_point_grid():
    g = build_point_grid(32)
    assert g.shape == (1024, 2)
    assert g[0].tolist() == [1 / 64, 1 / 64] and g[-1].tolist() == pytest.approx([63 / 64] * 2)
    assert np.all(g[:32, 1] == g[0, 1])  # rows of constant y, x fastest
    np.testing.assert_allclose(np.diff(g[:32, 0]), 1 / 32)


def test_crop_boxes_sam_defaults():
    # SAM's defaults on a 1500 × 2250 image, worked by hand: overlap = int(512/1500·1500) = 512,
    # crop w = ceil((512 + 2250) / 2) = 1381, h = ceil((512 + 1500) / 2) = 1006
    boxes, layers = crop_boxes((1500, 2250), 1, 512 / 1500)
    assert boxes == [
        (0, 0, 2250, 1500),
        (0, 0, 1381, 1006),
        (0, 494, 1381, 1500),
        (869, 0, 2250, 1006),
        (869, 494, 2250, 1500),
    ]
    assert layers == [0, 1, 1, 1, 1]
    boxes, layers = crop_boxes((100, 100), 2, 0.2)
    assert len(boxes) == 1 + 4 + 16 and layers.count(2) == 16


def _nms_reference(boxes, scores, thresh):
    """Plain greedy NMS, written independently (pairwise, Python floats)."""

    def iou(a, b):
        iw = max(0.0, min(a[2], b[2]) - max(a[0], b[0]))
        ih = max(0.0, min(a[3], b[3]) - max(a[1], b[1]))
        inter = iw * ih
        union = (a[2] - a[0]) * (a[3] - a[1]) + (b[2] - b[0]) * (b[3] - b[1]) - inter
        return inter / union if union > 0 else 0.0

    order = sorted(range(len(boxes)), key=lambda i: (-scores[i], i))
    keep = []
    for i in order:
        if all(iou(boxes[i], boxes[k]) <= thresh for k in keep):
            keep.append(i)
    return keep


@pytest.mark.parametrize("seed", range(5))
def test_box_nms_matches_reference(seed):
    rng = np.random.default_rng(seed)
    xy = rng.integers(0, 50, (60, 2))
    wh = rng.integers(0, 30, (60, 2))
    boxes = np.concatenate([xy, xy + wh], axis=1).astype(float)
    scores = rng.choice([0.5, 0.7, 0.9], 60)  # many ties
    for t in (0.0, 0.3, 0.7, 1.0):
        assert box_nms(boxes, scores, t).tolist() == _nms_reference(boxes.tolist(), scores, t)


def test_box_nms_ties_and_strictness():
    b = np.array([[0, 0, 10, 10], [0, 0, 10, 10], [0, 0, 10, 5]], float)
    assert box_nms(b, np.array([0.5, 0.5, 0.5]), 0.7).tolist() == [0, 2]  # earlier wins
    # IoU exactly 0.5 is not above 0.5: kept
    assert box_nms(b[[0, 2]], np.array([0.9, 0.8]), 0.5).tolist() == [0, 1]
    assert box_nms(np.zeros((0, 4)), np.zeros(0), 0.7).tolist() == []


def test_stability_definition():
    logits = np.array([[3.0, 1.5, 0.9, 0.2, -0.5, -1.0, -4.0]], np.float32)
    # above +1: 2 pixels; above -1: 5 pixels
    assert _stability(logits, 0.0, 1.0) == pytest.approx(2 / 5)
    assert _stability(logits, 0.0, 0.0) == 1.0
    assert _stability(np.full((2, 2), -5, np.float32), 0.0, 1.0) == 0.0


def test_remove_small_regions():
    m = np.zeros((7, 9), bool)
    m[1:6, 1:6] = True
    m[3, 3] = False  # 1-px hole
    m[1, 7] = m[2, 8] = True  # 2-px island, diagonal = one 8-connected island
    out, changed = remove_small_regions(m, 2, "holes")
    assert changed and out[3, 3] and out[1, 7]
    out, changed = remove_small_regions(m, 3, "islands")
    assert changed and not out[1, 7] and not out[2, 8] and not out[3, 3]
    out, changed = remove_small_regions(m, 2, "islands")  # island of 2 is not < 2
    assert not changed and out is m
    # every island small: keep the largest
    tiny = np.zeros((5, 5), bool)
    tiny[0, 0] = True
    tiny[3:5, 3:5] = True
    out, changed = remove_small_regions(tiny, 10, "islands")
    assert changed and out.sum() == 4 and not out[0, 0]
    with pytest.raises(InputError, match="mode"):
        remove_small_regions(m, 3, "specks")


def test_remove_small_regions_against_scipy():
    rng = np.random.default_rng(1)
    m = ndi.binary_opening(rng.random((60, 60)) > 0.45)
    out, _ = remove_small_regions(m, 12, "islands")
    lab, n = ndi.label(m, structure=np.ones((3, 3)))
    sizes = np.bincount(lab.ravel())
    keep = np.flatnonzero(sizes >= 12)
    keep = keep[keep > 0]
    np.testing.assert_array_equal(out, np.isin(lab, keep))


def test_near_crop_edge():
    crop, image = (0, 0, 600, 500), (1000, 800)
    assert not _near_crop_edge((10, 10, 100, 100), crop, image)  # at the image edge only
    assert _near_crop_edge((10, 10, 590, 100), crop, image)  # near the crop's right edge
    assert not _near_crop_edge((10, 10, 579, 100), crop, image)  # 21 px away


def _record(mask):
    ys, xs = np.nonzero(mask)
    y0, y1, x0, x1 = ys.min(), ys.max() + 1, xs.min(), xs.max() + 1
    return SamMask._from_crop(
        mask[y0:y1, x0:x1].copy(),
        y0,
        x0,
        predicted_iou=0.9,
        stability_score=0.97,
        point=(0.0, 0.0),
        crop_box=(0, 0, *mask.shape),
        image_shape=mask.shape,
    )


def test_mask_record_roundtrip():
    rng = np.random.default_rng(2)
    m = np.zeros((40, 50), bool)
    m[5:30, 7:41] = rng.random((25, 34)) > 0.3
    r = _record(m)
    np.testing.assert_array_equal(r.segmentation, m)
    assert r.area == m.sum() and r.bbox[0] == np.nonzero(m)[0].min()


def test_resolve_overlaps_order_and_ties():
    a = np.zeros((4, 6), bool)
    a[:, :4] = True  # area 16
    b = np.zeros((4, 6), bool)
    b[1:3, 2:6] = True  # area 8
    c = np.zeros((4, 6), bool)
    c[1:3, 0:4] = True  # area 8, same as b: later on top
    d = np.zeros((4, 6), bool)
    d[1:3, 2:4] = True  # area 4: the smallest, on top of everything
    labels = resolve_overlaps([b, a, c, d])
    expected = np.array(
        [
            [1, 1, 1, 1, 0, 0],
            [3, 3, 4, 4, 2, 2],
            [3, 3, 4, 4, 2, 2],
            [1, 1, 1, 1, 0, 0],
        ]
    )
    np.testing.assert_array_equal(labels, expected)
    # the same from records
    np.testing.assert_array_equal(resolve_overlaps([_record(x) for x in (b, a, c, d)]), expected)
    # a larger mask covered entirely by smaller ones leaves no label
    left, right = np.zeros((2, 4), bool), np.zeros((2, 4), bool)
    left[:, :2], right[:, 2:] = True, True
    lab = resolve_overlaps([np.ones((2, 4), bool), left, right])
    assert set(np.unique(lab)) == {2, 3}
    assert resolve_overlaps([], (3, 3)).shape == (3, 3)
    with pytest.raises(InputError, match="shape"):
        resolve_overlaps([])


def test_close_and_open_of_a_record():
    from texsketch.segmentation._sam_amg import _morph

    m = np.zeros((30, 40), bool)
    m[0:20, 0:16] = True  # touches the top and left image border
    m[0:20, 18:30] = True  # a 2-px gap at columns 16–17
    m[10, 30:36] = True  # a 1-px spur
    r = _morph(_record(m), 2, 1)
    seg = r.segmentation
    assert seg[5:15, 16:18].all()  # gap bridged by the close
    assert not seg[10, 33:36].any()  # spur cut by the open (its base is filled by the close)
    assert seg[0, 2:28].all() and seg[2:18, 0].all()  # not eaten along the image border
    ys, xs = np.nonzero(seg)
    assert r.area == seg.sum() and r.bbox == (0, 0, 20, xs.max() + 1) and xs.max() < 33
    # reference: OpenCV on the full-size mask
    import cv2

    full = m.astype(np.uint8)
    full = cv2.morphologyEx(full, cv2.MORPH_CLOSE, cv2.getStructuringElement(2, (5, 5)))
    full = cv2.morphologyEx(full, cv2.MORPH_OPEN, cv2.getStructuringElement(2, (3, 3)))
    np.testing.assert_array_equal(seg, full.astype(bool))
    inner = np.zeros((30, 40), bool)
    inner[5:15, 5:12] = inner[5:15, 14:20] = True
    full = cv2.morphologyEx(
        inner.astype(np.uint8), cv2.MORPH_CLOSE, cv2.getStructuringElement(2, (5, 5))
    )
    np.testing.assert_array_equal(_morph(_record(inner), 2, 0).segmentation, full.astype(bool))
    assert _morph(_record(np.pad(np.ones((1, 1), bool), 3)), 0, 1) is None


@pytest.mark.parametrize("size", [(1024, 1024), (700, 500), (300, 1024), (1500, 1100)])
def test_window_loses_nothing(size):
    # stability and the mask are computed inside a window around the low-res cells above the
    # lowest cutoff; outside it no upscaled logit may exceed that cutoff
    from texsketch.segmentation._sam_amg import _upscale_logits, _window

    rng = np.random.default_rng(sum(size))
    low = np.full((256, 256), -1.5, np.float32)  # just below the cutoff: blends reach over
    low[20:60, 60:90] = rng.normal(0.5, 2.0, (40, 30))
    low[59, 89] = 5.0  # a spike on the blob's corner
    full = _upscale_logits(low, size)
    assert full.shape == size
    y0, y1, x0, x1 = _window(low, -1.0, size)
    outside = full.copy()
    outside[y0:y1, x0:x1] = -np.inf
    assert outside.max() <= -1.0
    assert (full > -1.0).any()
    assert _window(np.full((256, 256), -2.0, np.float32), -1.0, size) is None
    if size == (300, 1024):  # a blob only in the frame's padding below the image
        pad = np.full((256, 256), -8.0, np.float32)
        pad[200:220, 10:20] = 3.0
        assert _window(pad, -1.0, size) is None and _upscale_logits(pad, size).max() < -1
