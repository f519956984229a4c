"""Each shader component against what its §3.4 equation says."""

import math

import numpy as np
import pytest
from scipy import stats

from texsketch.stylization import (
    direction_vectors,
    dot_layer,
    gabor_kernel,
    gabor_noise,
    hash2,
    lowbias32,
    multi_gabor,
    quantize,
    remap,
    sample_position,
    simplex2,
    stroke_layer,
    to_unit,
    warp,
)


def test_lowbias32_reference_values():
    # computed by hand from the published constants (C. Wellons) with Python ints
    def ref(x):
        x &= 0xFFFFFFFF
        x ^= x >> 16
        x = (x * 0x7FEB352D) & 0xFFFFFFFF
        x ^= x >> 15
        x = (x * 0x846CA68B) & 0xFFFFFFFF
        x ^= x >> 16
        return x

    xs = [0, 1, 2, 12345, 0xFFFFFFFF, 0x80000000]
    assert lowbias32(np.array(xs, np.uint32)).tolist() == [ref(x) for x in xs]
    assert int(hash2(-1, 3, 7)) == ref(ref(ref(7) ^ 3) ^ 0xFFFFFFFF)


def test_hash_uniform_chi2():
    i, j = np.meshgrid(np.arange(400), np.arange(250))
    u = to_unit(hash2(i, j, 42)).ravel()
    assert u.min() >= 0 and u.max() < 1
    counts, _ = np.histogram(u, bins=64, range=(0, 1))
    chi2, p = stats.chisquare(counts)
    assert p > 0.001, (chi2, p)
    # neighbouring cells are uncorrelated
    assert abs(np.corrcoef(u[:-1], u[1:])[0, 1]) < 0.02


def test_quantize_levels_exact():
    v = np.linspace(0, 1, 1001, dtype=np.float32)
    for levels in (2, 3, 4, 7):
        q = quantize(v, levels)
        delta = 1 / (levels - 1)
        assert np.allclose(np.unique(q), np.arange(levels) * delta, atol=1e-6)
        assert np.all(q <= v + 1e-5) and np.all(v - q < delta + 1e-5)  # floor, not round
    assert np.array_equal(quantize(v, 0), v)


def test_remap_endpoints_and_linearity():
    assert remap(np.float32(2.0), 2, 6, -1, 1) == -1
    assert remap(np.float32(6.0), 2, 6, -1, 1) == 1
    assert remap(np.float32(4.0), 2, 6, -1, 1) == 0


def test_direction_decoding_and_sample_position():
    a = np.array([0.0, 0.25, 0.5, 0.75, 1.0], np.float32)
    ux, uy = direction_vectors(a)
    theta = 2 * np.pi * a - np.pi
    assert np.allclose(ux, np.cos(theta), atol=1e-6) and np.allclose(uy, np.sin(theta), atol=1e-6)
    x, y = sample_position(np.float32(10), np.float32(10), ux, uy)
    assert np.allclose(np.hypot(x - 10, y - 10), 0.5)


def test_warp_shifts_along_u():
    img = np.tile(np.arange(32, dtype=np.float32), (8, 1))  # I(x, y) = x
    ux, uy = np.ones((8, 32), np.float32), np.zeros((8, 32), np.float32)
    out = warp(img, 1.0, ux, uy, alpha=3.0)
    assert np.allclose(out[:, 5:20], img[:, 8:23])


def test_simplex_range_continuity_and_seed():
    y, x = np.mgrid[0:200, 0:200].astype(np.float32) / 13.0
    n = simplex2(x, y, 5)
    assert n.min() >= -1.0 and n.max() <= 1.0 and n.std() > 0.2
    assert np.abs(n.mean()) < 0.05
    # continuous (Lipschitz): differences shrink with the sampling step
    xs = np.arange(0, 20, 0.01, dtype=np.float32)
    line = simplex2(xs, np.float32(0.37), 5)
    assert np.abs(np.diff(line)).max() < 0.1
    assert np.abs(np.diff(line[::4])).max() < 4.5 * np.abs(np.diff(line)).max()
    assert not np.allclose(n, simplex2(x, y, 6))
    g2 = (3 - math.sqrt(3)) / 6  # a lattice vertex (i, j) = (3, 4), unskewed: noise is 0
    assert simplex2(np.float32(3 - 7 * g2), np.float32(4 - 7 * g2), 1) == pytest.approx(0, abs=1e-5)


def _peak(g):
    f = np.abs(np.fft.fftshift(np.fft.fft2(g - g.mean())))
    h, w = g.shape
    ky, kx = np.unravel_index(np.argmax(f), f.shape)
    fy, fx = (ky - h // 2) / h, (kx - w // 2) / w
    return math.hypot(fx, fy), math.atan2(fy, fx) % math.pi


@pytest.mark.parametrize("freq,theta", [(0.125, 0.0), (0.25, 1.0), (0.0625, 2.2)])
def test_gabor_spectrum_peaks_at_frequency_and_orientation(freq, theta):
    g = gabor_noise((256, 256), frequency=freq, orientation=theta, bandwidth=0.3, seed=3)
    f, th = _peak(g)
    assert f == pytest.approx(freq, abs=0.02)
    d = abs(th - theta % math.pi)
    assert min(d, math.pi - d) < 0.15


def test_gabor_kernel_and_normalisation():
    k = gabor_kernel(0.25, 0.0, 0.8)
    assert k.shape[0] % 2 == 1 and k[k.shape[0] // 2, k.shape[1] // 2] == pytest.approx(1.0)
    g = gabor_noise((256, 256), frequency=0.25, seed=1)
    assert -1 <= g.min() and g.max() <= 1 and 0.15 < g.std() < 0.5  # ≈ 1/3 by construction


def test_gabor_follows_orientation_field():
    h = w = 128
    field = np.zeros((h, w), np.float32)
    field[:, w // 2 :] = np.pi / 2
    g = gabor_noise((h, w), frequency=0.2, orientation=field, bandwidth=0.3, seed=2)
    _, left = _peak(g[:, : w // 2 - 16])
    _, right = _peak(g[:, w // 2 + 16 :])
    assert min(left, math.pi - left) < 0.2 and abs(right - math.pi / 2) < 0.2


def test_multi_gabor_weights():
    a = multi_gabor((64, 64), frequencies=[0.2, 0.1], weights=[1, 0], orientations=[0, 0], seed=1)
    b = gabor_noise((64, 64), frequency=0.2, orientation=0.0, seed=1)
    np.testing.assert_allclose(a, b, atol=1e-6)


def test_dot_density_matches_tau():
    labels = np.ones((400, 400), np.int32)
    for tau in (0.2, 0.8):
        cov = dot_layer(labels, spacing=10, tau_p=tau, eta=0.0, r0=1.0, seed=9)
        from scipy import ndimage as ndi

        _, n = ndi.label(cov > 0.5)
        assert n / 40**2 == pytest.approx(tau, abs=0.05)


def test_dots_clipped_to_region():
    labels = np.zeros((100, 100), np.int32)
    labels[:, 50:] = 1
    cov = dot_layer(labels, spacing=6, tau_p=1.0, r0=2.0, seed=1)
    assert cov[:, :50].max() == 0 and cov[:, 52:].max() > 0


@pytest.mark.parametrize("angle", [0.0, 0.7, -1.2])
def test_strokes_follow_direction(angle):
    from skimage.measure import label, regionprops

    labels = np.ones((300, 300), np.int32)
    a = np.full(labels.shape, (angle + np.pi) / (2 * np.pi), np.float32)
    cov = stroke_layer(labels, a, spacing=(30, 30), length=20, width=1.5, eta=0, seed=3)
    props = [p for p in regionprops(label(cov > 0.3)) if p.area > 15]
    assert len(props) > 25
    # skimage orientation: angle between the row axis and the major axis
    got = np.array([math.atan2(math.cos(p.orientation), math.sin(p.orientation)) % math.pi
                    for p in props])
    want = angle % math.pi
    diff = np.minimum(np.abs(got - want), math.pi - np.abs(got - want))
    assert np.median(diff) < 0.12


def test_stroke_spawn_density_matches_tau():
    labels = np.ones((400, 400), np.int32)
    a = np.full(labels.shape, 0.5, np.float32)
    from scipy import ndimage as ndi

    cov = stroke_layer(labels, a, spacing=(40, 40), tau_p=0.5, length=12, eta=0, seed=5)
    _, n = ndi.label(cov > 0.2)
    assert n / 11**2 == pytest.approx(0.5, abs=0.12)


def test_hsl_to_rgb_image_path_equals_formula():
    from texsketch.color import hsl_to_rgb

    rng = np.random.default_rng(0)
    h, s, l = (rng.uniform(0, m, (80, 80)).astype(np.float32) for m in (360, 1, 1))
    img = hsl_to_rgb(h, s, l)  # OpenCV path for images
    ref = hsl_to_rgb(h.ravel(), s.ravel(), l.ravel()).reshape(80, 80, 3)  # the formula
    np.testing.assert_allclose(img, ref, atol=1e-5)
