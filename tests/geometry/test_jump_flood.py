"""Nearest boundary: inner_boundary, nearest_boundary (EDT) and jump_flood vs exact EDT."""

import numpy as np
import pytest
from scipy import ndimage as ndi

from texsketch.errors import InputError
from texsketch.geometry import inner_boundary, jump_flood, nearest_boundary
from texsketch.segmentation import Regions


def exact_sq(seeds):
    """Exact squared distance to the nearest seed (scipy EDT, the reference)."""
    _, ind = ndi.distance_transform_edt(~seeds, return_indices=True)
    yy, xx = np.indices(seeds.shape)
    return (ind[0] - yy) ** 2 + (ind[1] - xx) ** 2


def jfa_sq(seeds, **kw):
    nearest, d = jump_flood(seeds, **kw)
    yy, xx = np.indices(seeds.shape)
    d2 = (nearest[..., 0] - yy) ** 2 + (nearest[..., 1] - xx) ** 2
    assert np.allclose(d, np.sqrt(d2))
    assert seeds[nearest[..., 0], nearest[..., 1]].all()  # every answer is a seed
    return d2


def test_inner_boundary_literal():
    m = np.array(
        [
            [1, 1, 1, 0, 0],
            [1, 1, 1, 1, 0],
            [1, 1, 1, 1, 0],
            [0, 1, 1, 1, 0],
        ],
        bool,
    )
    expected = np.array(
        [
            [1, 1, 1, 0, 0],
            [1, 0, 0, 1, 0],
            [1, 0, 0, 1, 0],
            [0, 1, 1, 1, 0],
        ],
        bool,
    )
    np.testing.assert_array_equal(inner_boundary(m), expected)


def test_inner_boundary_matches_regions_boundaries(scene_labels):
    lab = scene_labels()
    regions = Regions.from_labels(lab)
    union = np.zeros(lab.shape, bool)
    for r in regions:
        union |= inner_boundary(lab == r.id)
    # Regions.boundaries also marks background pixels next to a region (label 0 counts as
    # a label there); on region pixels the two definitions of E must agree.
    np.testing.assert_array_equal(union, regions.boundaries(mode="inner") & (lab > 0))


@pytest.mark.parametrize("dtype", [bool, np.uint8, np.int32, np.float32])
def test_mask_dtypes(dtype):
    m = np.zeros((6, 7), dtype)
    m[1:5, 1:6] = 1
    e, nearest, d = nearest_boundary(m)
    assert e.dtype == bool and nearest.dtype == np.int32 and d.dtype == np.float32
    assert float(d[2, 3]) == 1.0 and e.sum() == 14


def test_nearest_boundary_literal():
    m = np.zeros((5, 9), bool)
    m[1:4, 1:8] = True
    e, nearest, d = nearest_boundary(m)
    np.testing.assert_array_equal(d[2], [1, 0, 1, 1, 1, 1, 1, 0, 1])
    assert nearest[2, 4].tolist() in ([1, 4], [3, 4])
    assert nearest[2, 1].tolist() == [2, 1]


@pytest.mark.parametrize("method", ["edt", "jfa"])
def test_nearest_boundary_no_region(method):
    e, nearest, d = nearest_boundary(np.zeros((4, 4), bool), method=method)
    assert not e.any() and (nearest == -1).all() and np.isinf(d).all()


@pytest.mark.parametrize("n_seeds", [1, 7, 60, 1500])
@pytest.mark.parametrize("shape", [(128, 128), (97, 203)])
def test_jfa_random_seeds_vs_edt(n_seeds, shape):
    rng = np.random.default_rng(n_seeds * 1000 + shape[1])
    seeds = np.zeros(shape, bool)
    seeds[rng.integers(0, shape[0], n_seeds), rng.integers(0, shape[1], n_seeds)] = True
    ref = exact_sq(seeds)
    got = jfa_sq(seeds)
    assert (got >= ref).all()  # JFA never beats the exact nearest seed
    assert np.mean(got == ref) >= 0.999
    assert np.sqrt(got).max() - np.sqrt(ref).max() <= 1.0
    assert (np.sqrt(got) - np.sqrt(ref)).max() <= 2.0


def test_jfa_region_boundaries_vs_edt(scene_labels):
    # as describe() uses it: seeds = E of one region, in its bounding box, scored on the
    # region's own pixels (where the Voronoi structure of a contour is hardest)
    lab = scene_labels(384)
    good = total = 0
    for rid in np.unique(lab)[1:]:
        m = lab == rid
        sl = ndi.find_objects(m.astype(np.int32))[0]
        e = inner_boundary(m[sl])
        ref, got = exact_sq(e), jfa_sq(e)
        inside = m[sl]
        good += int((got == ref)[inside].sum())
        total += int(inside.sum())
        assert (np.sqrt(got) - np.sqrt(ref)).max() <= 0.5
    assert good / total >= 0.999


def test_jfa_all_boundaries_exact_fraction(scene_labels):
    lab = scene_labels(512)
    seeds = Regions.from_labels(lab).boundaries(mode="inner") & (lab > 0)
    ref, got = exact_sq(seeds), jfa_sq(seeds)
    assert np.mean(got == ref) >= 0.999


def test_jfa_schedules_reduce_errors():
    # Dense random seeds: plain JFA misses a few nearest seeds, the extra passes fix them.
    errs = {"jfa": 0, "1+jfa": 0, "jfa+2": 0, "1+jfa+2": 0}
    for k in range(3):
        rng = np.random.default_rng(k)
        seeds = np.zeros((256, 256), bool)
        seeds[rng.integers(0, 256, 2000), rng.integers(0, 256, 2000)] = True
        ref = exact_sq(seeds)
        for p in errs:
            errs[p] += int((jfa_sq(seeds, passes=p) != ref).sum())
    assert errs["jfa"] > 0
    assert errs["jfa+2"] < errs["jfa"] and errs["1+jfa"] < errs["jfa"]


def test_jfa_single_seed_is_exact():
    seeds = np.zeros((50, 70), bool)
    seeds[13, 61] = True
    nearest, d = jump_flood(seeds)
    assert (nearest == [13, 61]).all()
    yy, xx = np.indices(seeds.shape)
    np.testing.assert_allclose(d, np.hypot(yy - 13, xx - 61), rtol=1e-6)


def test_jfa_no_seed_and_tiny_images():
    nearest, d = jump_flood(np.zeros((3, 5), bool))
    assert (nearest == -1).all() and np.isinf(d).all()
    nearest, d = jump_flood(np.ones((1, 1), bool))
    assert nearest.tolist() == [[[0, 0]]] and d.tolist() == [[0.0]]


def test_jfa_tie_breaking_is_pinned():
    # (2, 2) is at distance 2 from both seeds; the one found first (the seed itself
    # propagates in raster order of offsets: dy = -k first) is kept, every run the same.
    seeds = np.zeros((5, 5), bool)
    seeds[0, 2] = seeds[4, 2] = True
    a = jump_flood(seeds)[0]
    b = jump_flood(seeds.copy())[0]
    np.testing.assert_array_equal(a, b)
    assert a[2, 2].tolist() == [0, 2]


def test_jfa_does_not_modify_input():
    seeds = np.zeros((20, 20), bool)
    seeds[3, 4] = True
    before = seeds.copy()
    jump_flood(seeds)
    np.testing.assert_array_equal(seeds, before)


def test_bad_inputs():
    with pytest.raises(InputError, match="passes"):
        jump_flood(np.ones((3, 3), bool), passes="jfa+9")
    with pytest.raises(InputError, match="seeds"):
        jump_flood(np.ones((3, 3, 3), bool))
    with pytest.raises(InputError, match="method"):
        nearest_boundary(np.ones((3, 3), bool), method="fast")
    with pytest.raises(InputError, match="mask"):
        inner_boundary(np.array([["a"]]))
