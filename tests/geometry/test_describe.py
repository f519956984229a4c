"""describe(): the dense §3.3 fields against analytic values and independent references."""

import math

import numpy as np
import pytest
from scipy.spatial.distance import cdist

from texsketch.errors import InputError
from texsketch.geometry import (
    Fields,
    boundary_features,
    describe,
    falloff,
    fill_small_holes,
    inner_boundary,
    light_angle_from_seed,
)
from texsketch.segmentation import Regions

FIELDS01 = ("dist", "dist_global", "dist_interior", "curv", "shadow")


def wrap(a):
    return (a + math.pi) % (2 * math.pi) - math.pi


def test_falloff_known_values():
    d = np.array([0.0, 60.0, 60.0 * math.log(2), 120.0])
    np.testing.assert_allclose(falloff(d), [1.0, math.exp(-1), 0.5, math.exp(-2)])
    np.testing.assert_allclose(falloff(np.array([10.0]), sigma=10.0), [math.exp(-1)])
    with pytest.raises(InputError, match="sigma"):
        falloff(1.0, sigma=0)


def test_ranges_dtypes_and_outside(scene_labels):
    lab = scene_labels()
    f = describe(Regions.from_labels(lab), seed=4)
    assert isinstance(f, Fields) and f.shape == lab.shape
    inside = lab > 0
    for name in FIELDS01 + ("distance", "dir"):
        a = getattr(f, name)
        assert a.dtype == np.float32 and a.shape == lab.shape, name
        assert np.isfinite(a).all(), name
        assert (a[~inside] == 0).all(), name
    for name in FIELDS01:
        a = getattr(f, name)
        assert a.min() >= 0 and a.max() <= 1, name
    assert f.dir[inside].min() > -math.pi and f.dir.max() <= math.pi
    assert f.nearest.dtype == np.int32 and f.nearest.shape == lab.shape + (2,)
    assert (f.nearest[~inside] == -1).all()
    # nearest(p) is a boundary pixel of p's own region
    ny, nx = f.nearest[inside].T
    assert (lab[ny, nx] == lab[inside]).all()
    e = np.zeros(lab.shape, bool)
    for rid in np.unique(lab)[1:]:
        e |= inner_boundary(lab == rid)
    assert e[ny, nx].all()
    u8 = f.to_uint8()
    assert set(u8) == set(FIELDS01) | {"dir"} and all(v.dtype == np.uint8 for v in u8.values())


def test_deterministic_and_light_from_seed(scene_labels):
    regions = Regions.from_labels(scene_labels(128))
    a, b = describe(regions, seed=11), describe(regions, seed=11)
    for name in FIELDS01 + ("distance", "dir", "nearest"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
    ref = np.random.default_rng(np.random.SeedSequence(11)).uniform(0, 2 * math.pi)
    assert a.light_angle == ref == light_angle_from_seed(11)
    assert a.params["light_angle"] == ref and a.params["seed"] == 11
    c = describe(regions, seed=12)
    assert c.light_angle != a.light_angle and not np.array_equal(c.shadow, a.shadow)
    np.testing.assert_array_equal(c.curv, a.curv)  # only the shadow depends on the light
    d = describe(regions, seed=12, light_angle=a.light_angle)
    np.testing.assert_array_equal(d.shadow, a.shadow)


def test_distance_matches_brute_force_and_disk(disk_labels):
    rho = 30
    lab, (cy, cx) = disk_labels(rho)
    f = describe(lab)
    m = lab > 0
    p = np.argwhere(m)
    e = np.argwhere(inner_boundary(m))
    brute = cdist(p, e).min(1)
    np.testing.assert_allclose(f.distance[m], brute, atol=1e-5)
    r = np.hypot(p[:, 0] - cy, p[:, 1] - cx)
    assert np.abs(f.distance[m] - (rho - r)).max() <= 1.0  # d = ρ − r, to the pixel
    # d(p) is the distance to the recorded nearest boundary pixel
    np.testing.assert_allclose(f.distance[m], np.hypot(*(f.nearest[m] - p).T), atol=1e-5)


def test_distance_fields_follow_eq3_eq4(disk_labels):
    lab, _ = disk_labels(25)
    f = describe(lab, blur=1, span_radius=0)
    m = lab > 0
    h, w = lab.shape
    d = f.distance.astype(np.float64)
    np.testing.assert_allclose(f.dist_global[m], (d[m] / math.hypot(h - 1, w - 1)) ** 0.5, 1e-5)
    # L_e by an independent loop: the largest d over the pixels mapped to e
    span = {}
    for (y, x), (ey, ex) in zip(np.argwhere(m), f.nearest[m], strict=True):
        span[ey, ex] = max(span.get((ey, ex), 0.0), d[y, x])
    ref = np.array(
        [
            (d[y, x] / span[ey, ex]) ** 0.5 if span[ey, ex] > 0 else 0.0
            for (y, x), (ey, ex) in zip(np.argwhere(m), f.nearest[m], strict=True)
        ]
    )
    np.testing.assert_allclose(f.dist_interior[m], ref, atol=1e-5)
    np.testing.assert_allclose(f.dist[m], ref, atol=1e-5)  # M_interior inside, 0 on E
    g = describe(lab, blur=1, span_radius=0, gamma=1.0, d_max=100.0)
    np.testing.assert_allclose(g.dist_global[m], d[m] / 100.0, atol=1e-6)
    np.testing.assert_allclose(g.dist_interior[m], ref**2, atol=1e-5)


def test_span_pooling_only_raises_l(disk_labels):
    lab, _ = disk_labels(25)
    a = describe(lab, blur=1, span_radius=0)
    b = describe(lab, blur=1)
    m = lab > 0
    assert (b.dist_interior[m] <= a.dist_interior[m] + 1e-6).all()
    assert b.dist_interior.max() == pytest.approx(1.0, abs=1e-6)


def test_curvature_and_shadow_propagation_is_eq8(disk_labels):
    lab, _ = disk_labels(40)
    alpha = 0.7
    f = describe(lab, light_angle=alpha, blur=1)
    feats = boundary_features(lab > 0)
    at = {tuple(c): i for i, c in enumerate(feats.coords.tolist())}
    m = lab > 0
    j = np.array([at[tuple(e)] for e in f.nearest[m].tolist()])
    w = np.exp(-f.distance[m].astype(np.float64) / 60.0)
    np.testing.assert_allclose(f.curv[m], feats.curv[j] * w, atol=1e-6)
    s = np.abs(feats.normal @ np.array([math.cos(alpha), math.sin(alpha)]))
    np.testing.assert_allclose(f.shadow[m], s[j] * w, atol=1e-6)
    np.testing.assert_allclose(f.dir[m], feats.phi[j], atol=1e-6)


@pytest.mark.parametrize("alpha", [0.0, 1.1, 4.0])
@pytest.mark.parametrize("blur", [1, 5])
def test_shadow_on_disk_is_abs_cos(disk_labels, alpha, blur):
    rho = 50
    lab, (cy, cx) = disk_labels(rho)
    m = lab > 0
    ys, xs = np.nonzero(m)
    r = np.hypot(ys - cy, xs - cx)
    f = describe(lab, light_angle=alpha, blur=blur)
    # the boundary normal is radial: s = |cos(angle between radius and L)|, d = ρ − r
    ref = np.abs(np.cos(np.arctan2(ys - cy, xs - cx) - alpha)) * np.exp(-(rho - r) / 60.0)
    err = np.abs(f.shadow[m] - ref)[r > 10]  # the centre is a Voronoi singularity
    assert err.max() <= 0.1 and err.mean() <= 0.02


def test_direction_on_disk_is_perpendicular_to_radius_without_seams(disk_labels):
    rho = 50
    lab, (cy, cx) = disk_labels(rho)
    f = describe(lab)
    m = lab > 0
    ys, xs = np.nonzero(m)
    r = np.hypot(ys - cy, xs - cx)
    radial = np.arctan2(ys - cy, xs - cx)
    near_rim = r > rho - 15
    # tangent ⟂ radius, oriented so that the inside is on its left: φ = radial + π/2
    assert np.abs(wrap(f.dir[m] - radial - math.pi / 2))[near_rim].max() <= 0.12
    # no seam: neighbouring pixels agree (mod 2π) away from the centre, including across
    # the line where φ wraps from π to −π
    ring = m & (np.hypot(*np.indices(lab.shape) - np.array([cy, cx])[:, None, None]) > 8)
    both = ring[:, 1:] & ring[:, :-1]
    jump = np.abs(wrap(f.dir[:, 1:] - f.dir[:, :-1]))[both]
    assert jump.max() <= 0.35
    assert (f.dir[m] > 3.0).any() and (f.dir[m] < -3.0).any()  # the wrap is inside


def test_square_curvature_corners_and_edges(square_labels):
    lab = square_labels(80)
    f = describe(lab, blur=1)
    lo, hi = 10, 89
    assert min(f.curv[lo, lo], f.curv[lo, hi], f.curv[hi, lo], f.curv[hi, hi]) >= 0.4
    mid = (lo + hi) // 2
    assert max(f.curv[lo, mid], f.curv[mid, lo], f.curv[hi, mid], f.curv[mid, hi]) <= 0.02


def test_regions_are_independent(scene_labels):
    lab = scene_labels(200)
    full = describe(lab, seed=3)
    for rid in (1, 2, 3, 6):
        alone = np.where(lab == rid, lab, 0)
        one = describe(alone, seed=3)
        m = lab == rid
        for name in FIELDS01 + ("distance", "dir", "nearest"):
            np.testing.assert_array_equal(getattr(one, name)[m], getattr(full, name)[m], name)
    # a far-away region added to a larger canvas does not change the others (same d_max)
    big = np.zeros((200, 260), np.int32)
    big[:, :200] = lab
    big[80:120, 220:250] = 9
    g = describe(big, seed=3, d_max=full.params["d_max"])
    for name in FIELDS01 + ("distance", "dir"):
        np.testing.assert_array_equal(getattr(g, name)[:, :200], getattr(full, name), name)


def test_jfa_method_agrees_with_edt(scene_labels):
    lab = scene_labels(200)
    a, b = describe(lab, nearest="edt"), describe(lab, nearest="jfa")
    m = lab > 0
    assert np.mean(np.abs(a.distance[m] - b.distance[m]) <= 1e-5) >= 0.999
    assert np.abs(a.distance - b.distance).max() <= 1.0
    assert b.params["nearest"] == "jfa" and b.params["passes"] == "jfa+2"


def test_empty_and_edge_regions():
    f = describe(np.zeros((20, 30), np.int32))
    assert (f.dist == 0).all() and (f.nearest == -1).all()
    lab = np.zeros((20, 30), np.int32)
    lab[:, :10] = 1  # touches three canvas edges: those pixels are on E
    f = describe(lab)
    assert (f.distance[:, 0] == 0).all() and f.distance[10, 5] == 4.0


def test_does_not_modify_input(scene_labels):
    lab = scene_labels(100)
    before = lab.copy()
    describe(lab)
    np.testing.assert_array_equal(lab, before)


@pytest.mark.parametrize(
    "kw, match",
    [
        ({"sigma": 0}, "sigma"),
        ({"gamma": -1}, "gamma"),
        ({"blur": 4}, "blur"),
        ({"blur": 0}, "blur"),
        ({"method": "exact"}, "method"),
        ({"passes": "x"}, "passes"),
        ({"light_angle": float("nan")}, "light_angle"),
        ({"seed": -1}, "seed"),
        ({"seed": 1.5}, "seed"),
        ({"d_max": 0}, "d_max"),
        ({"span_radius": -1}, "span_radius"),
        ({"ring_radius": 0}, "ring_radius"),
        ({"shadow": "lambert"}, "shadow"),
        ({"hole_fraction": -0.1}, "hole_fraction"),
        ({"hole_fraction": float("nan")}, "hole_fraction"),
    ],
)
def test_bad_parameters(kw, match):
    lab = np.zeros((8, 8), np.int32)
    lab[2:6, 2:6] = 1
    with pytest.raises(InputError, match=match):
        describe(lab, **kw)


def test_bad_regions():
    with pytest.raises(InputError, match="regions"):
        describe("labels.png")


@pytest.mark.parametrize("k", range(4))
def test_random_partitions_stay_in_range(k):
    # ragged random regions, one-pixel specks and lines, regions touching each other and the
    # canvas edge: no NaN, no warning (pytest turns warnings into errors), ranges hold
    from scipy import ndimage as ndi

    rng = np.random.default_rng(k)
    noise = ndi.gaussian_filter(rng.standard_normal((90, 110)), 2 + k)
    lab = np.digitize(noise, np.quantile(noise, [0.2, 0.4, 0.6, 0.8])).astype(np.int32)
    lab, _ = ndi.label(lab > 0) if k % 2 else (lab, None)
    lab[rng.integers(0, 90, 20), rng.integers(0, 110, 20)] = lab.max() + 1
    lab[45, 5:100] = lab.max() + 1
    f = describe(lab.astype(np.int32), seed=k, nearest=("edt", "jfa")[k % 2])
    for name in FIELDS01:
        a = getattr(f, name)
        assert np.isfinite(a).all() and a.min() >= 0 and a.max() <= 1, name
    assert np.isfinite(f.dir).all() and f.dir.min() > -math.pi and f.dir.max() <= math.pi
    inside = lab > 0
    assert (f.nearest[inside] >= 0).all() and (f.nearest[~inside] == -1).all()


def _rims(f, lab, cy, cx, rho):
    """Mean shadow on the left and right rims (within 6 px of the boundary)."""
    ys, xs = np.nonzero(lab > 0)
    r = np.hypot(ys - cy, xs - cx)
    rim = r > rho - 6
    left = rim & (xs < cx - rho * 0.8)
    right = rim & (xs > cx + rho * 0.8)
    return f.shadow[ys[left], xs[left]].mean(), f.shadow[ys[right], xs[right]].mean()


def test_signed_shadow_lights_one_side_abs_both(disk_labels):
    # α = 0: L = (1, 0) points to the right, toward the light
    rho = 40
    lab, (cy, cx) = disk_labels(rho)
    left, right = _rims(describe(lab, light_angle=0.0, shadow="signed"), lab, cy, cx, rho)
    assert right < 0.1 and left > 0.8  # lit on the right, shadowed on the left
    left, right = _rims(describe(lab, light_angle=0.0, shadow="abs"), lab, cy, cx, rho)
    assert left > 0.8 and right > 0.8 and abs(left - right) < 0.02
    # α and α + π: the same field under |n·L|, different under the half-Lambert
    a = describe(lab, light_angle=0.4)
    b = describe(lab, light_angle=0.4 + math.pi)
    np.testing.assert_allclose(a.shadow, b.shadow, atol=1e-5)
    a = describe(lab, light_angle=0.4, shadow="signed")
    b = describe(lab, light_angle=0.4 + math.pi, shadow="signed")
    assert np.abs(a.shadow - b.shadow).max() > 0.5


def test_signed_shadow_is_half_lambert_on_a_disk(disk_labels):
    rho, alpha = 50, 1.1
    lab, (cy, cx) = disk_labels(rho)
    m = lab > 0
    ys, xs = np.nonzero(m)
    r = np.hypot(ys - cy, xs - cx)
    f = describe(lab, light_angle=alpha, shadow="signed")
    # inward normal n = −(radial unit vector): s = (1 − cos(angle between radius and L)) / 2
    ref = 0.5 * (1 - np.cos(np.arctan2(ys - cy, xs - cx) - alpha)) * np.exp(-(rho - r) / 60.0)
    err = np.abs(f.shadow[m] - ref)[r > 10]
    assert err.max() <= 0.1 and err.mean() <= 0.02


def test_small_holes_are_not_boundaries(disk_labels):
    rho = 40
    lab, (cy, cx) = disk_labels(rho)
    filled = lab.copy()
    lab[cy - 3 : cy + 3, cx + 10 : cx + 16] = 2  # a seed: 36 px, 0.7 % of the disk
    lab[cy - 12 : cy - 4, cx - 20 : cx - 4] = 3  # an eye: 128 px, 2.5 %
    own = lab == 1
    ref = describe(filled, light_angle=0.3)
    on = describe(lab, light_angle=0.3)  # default: holes < 5 % are ignored
    off = describe(lab, light_angle=0.3, hole_fraction=0)  # the paper
    for name in FIELDS01 + ("distance", "dir", "nearest"):
        # ignoring the holes gives the disk's own fields, as if they were not there
        np.testing.assert_array_equal(getattr(on, name)[own], getattr(ref, name)[own], name)
    near = own & (np.abs(np.arange(lab.shape[0])[:, None] - cy) < 8)
    assert np.abs(off.distance[near] - ref.distance[near]).max() > 5  # holes ring the disk
    # the holes keep their own fields; a hole larger than the fraction stays a boundary
    np.testing.assert_array_equal(on.distance[lab == 2], off.distance[lab == 2])
    big = describe(lab, light_angle=0.3, hole_fraction=0.01)
    assert big.distance[cy - 3, cx - 12] < 3 <= on.distance[cy - 3, cx - 12]
    assert on.params["hole_fraction"] == 0.05 and off.params["hole_fraction"] == 0.0


def test_fill_small_holes_keeps_open_and_large_gaps():
    m = np.ones((20, 20), bool)
    m[5:8, 5:8] = False  # enclosed, 9 px
    m[12:20, 10:12] = False  # reaches the edge: not a hole
    out = fill_small_holes(m, 0.05)
    assert out[5:8, 5:8].all() and not out[12:20, 10:12].any()
    assert not fill_small_holes(m, 0.01)[6, 6]
    np.testing.assert_array_equal(fill_small_holes(m, 0.0), m)
