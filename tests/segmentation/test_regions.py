"""The Regions partition: metadata, adjacency, boundaries."""

import numpy as np
import pytest
from scipy import ndimage as ndi

from texsketch.errors import InputError
from texsketch.segmentation import Regions, finalize_labels, smooth_labels


def lab3():
    lab = np.zeros((10, 12), np.int32)
    lab[1:4, 1:5] = 1
    lab[1:4, 6:11] = 2  # separated from 1 by one column of line pixels
    lab[5:10, :] = 3  # touches the border
    return lab


def test_metadata_against_scipy():
    lab = lab3()
    r = Regions.from_labels(lab)
    assert r.ids == [1, 2, 3]
    for x, com in zip(r, ndi.center_of_mass(np.ones_like(lab), lab, [1, 2, 3]), strict=True):
        assert x.area == int((lab == x.id).sum())
        assert x.centroid == pytest.approx(com)
        sl = x.slices
        assert (lab[sl] == x.id).any() and (lab == x.id).sum() == (lab[sl] == x.id).sum()
    assert [x.touches_border for x in r] == [False, False, True]
    assert not r.labels.flags.writeable


def test_from_labels_copies_and_validates():
    lab = lab3()
    r = Regions.from_labels(lab)
    lab[:] = 0
    assert r.labels.max() == 3
    with pytest.raises(InputError, match="2-D"):
        Regions.from_labels(np.zeros(5, int))
    with pytest.raises(InputError, match="negative"):
        Regions.from_labels(-np.ones((2, 2), int))
    with pytest.raises(InputError, match="integer"):
        Regions.from_labels(np.zeros((2, 2)))


def test_adjacency_gap():
    r = Regions.from_labels(lab3())
    assert r.adjacency(gap=1) == {1: set(), 2: set(), 3: set()}
    assert r.adjacency(gap=2) == {1: {2, 3}, 2: {1, 3}, 3: {1, 2}}


def test_boundaries_inner_is_region_edge():
    lab = np.zeros((7, 7), np.int32)
    lab[1:6, 1:6] = 1
    b = Regions.from_labels(lab).boundaries()
    expected = (lab == 1) & ~ndi.binary_erosion(lab == 1)
    assert np.array_equal(b, expected)
    with pytest.raises(InputError, match="mode"):
        Regions.from_labels(lab).boundaries(mode="sideways")


def test_smooth_labels_keeps_straight_edges_and_removes_spurs():
    lab = np.zeros((20, 20), np.int32)
    lab[:, :10] = 1
    lab[:, 10:] = 2
    spur = lab.copy()
    spur[5, 10] = 1
    assert np.array_equal(smooth_labels(spur, sigma=1.0), lab)


def test_finalize_drops_border_and_small_and_relabels():
    lab = np.zeros((20, 20), np.int32)
    lab[0:5, 0:5] = 7  # touches the border
    lab[8:16, 8:16] = 9
    lab[2:4, 12:14] = 4  # 4 px
    out = finalize_labels(lab, min_area=10, smooth_sigma=0)
    assert sorted(np.unique(out)) == [0, 1]
    assert (out == 1).sum() == 64
