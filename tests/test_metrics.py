"""texsketch.metrics on constructed images whose answers are known by construction."""

import math

import numpy as np
import pytest

from texsketch import InputError, metrics

RED, BLUE, GREEN = (255, 0, 0), (0, 0, 255), (0, 255, 0)
WHITE, BLACK = (255, 255, 255), (0, 0, 0)


def fill(shape, color):
    return np.broadcast_to(np.array(color, np.uint8), (*shape, 3)).copy()


def two_regions(h=64, w=64, split=32):
    lab = np.ones((h, w), np.int32)
    lab[:, split:] = 2
    img = fill((h, w), RED)
    img[:, split:] = BLUE
    return lab, img


def grating(h, w, period, amp, *, vertical=True, phase=0.0):
    x = np.arange(w if vertical else h, dtype=np.float64)
    v = 0.5 + amp * np.sin(2 * np.pi * x / period + phase)
    g = np.broadcast_to(v[None, :] if vertical else v[:, None], (h, w))
    return np.repeat(g[..., None], 3, axis=2)


# sketch fidelity -----------------------------------------------------------------------
def lines_sketch():
    sk = np.ones((96, 96))
    for c in (20, 50, 75):
        sk[10:86, c : c + 3] = 0.0
    sk[40:43, 10:86] = 0.0
    return sk


def as_rgb(sk):
    return np.repeat((sk * 255).astype(np.uint8)[..., None], 3, axis=2)


def test_line_fidelity_is_the_kept_share_of_line_contrast():
    sk = lines_sketch()
    assert metrics.line_fidelity(sk, as_rgb(sk)) == 1.0
    # lines multiplied over any fill are kept whole (the §3.5 composite)
    fill_rgb = fill(sk.shape, (40, 90, 200)).astype(np.float64)
    out = (fill_rgb * sk[..., None]).astype(np.uint8)
    assert metrics.line_fidelity(sk, out) == pytest.approx(1.0, abs=0.01)
    # at half their darkness, half of the contrast is left; painted over, none
    half = (fill_rgb * (0.5 + 0.5 * sk)[..., None]).astype(np.uint8)
    assert metrics.line_fidelity(sk, half) == pytest.approx(0.5, abs=0.02)
    assert metrics.line_fidelity(sk, fill_rgb.astype(np.uint8)) == 0.0
    # one of the four lines erased (with its crossing): the share of ink pixels left
    gone = out.copy()
    gone[10:86, 75:78] = fill_rgb[10:86, 75:78]
    ink = sk < 0.5
    lost = ink[10:86, 75:78].sum()
    assert metrics.line_fidelity(sk, gone) == pytest.approx(1 - lost / ink.sum(), abs=0.01)
    assert math.isnan(metrics.line_fidelity(np.ones((8, 8)), fill((8, 8), WHITE)))


def test_line_fidelity_ignores_texture_inside_regions():
    sk = lines_sketch()
    rng = np.random.default_rng(0)
    textured = fill(sk.shape, (200, 160, 60)).astype(np.float64)
    textured *= rng.uniform(0.6, 1.0, sk.shape)[..., None]  # strong grain off the lines
    out = (textured * sk[..., None]).astype(np.uint8)
    assert metrics.line_fidelity(sk, out) > 0.97
    with pytest.raises(InputError, match="sigma"):
        metrics.line_fidelity(sk, out, sigma=0)
    with pytest.raises(InputError, match="ink"):
        metrics.line_fidelity(sk, out, ink=1.5)


# bleeding and artifacts ----------------------------------------------------------------
def test_bleeding_is_the_bled_share_of_the_boundary_band():
    sk = np.ones((64, 64))
    lab, img = two_regions()
    assert metrics.bleeding(sk, img, lab) == 0.0
    img[:, 32:36] = RED  # red bleeds 4 columns into the blue region
    # the band is every column within 6 px of the edge pixels (columns 31 and 32): 25..38
    assert metrics.bleeding(sk, img, lab, reach=6) == pytest.approx(4 / 14)
    # and onto the paper: a region on white paper whose red runs 3 px outside
    lab2 = np.zeros((64, 64), np.int32)
    lab2[16:48, 16:48] = 1
    img2 = fill((64, 64), WHITE)
    img2[13:51, 13:51] = RED
    from scipy.ndimage import distance_transform_edt
    from skimage.segmentation import find_boundaries

    # the band is on the paper side: paper showing inside a region is a hole, not bleeding
    band = (distance_transform_edt(~find_boundaries(lab2, mode="thick")) <= 6) & (lab2 == 0)
    # (the 3 x 3 median filter rounds off the red square's 4 corners)
    bled = 38**2 - 32**2 - 4
    assert metrics.bleeding(sk, img2, lab2, reach=6) == pytest.approx(bled / band.sum())


def test_bleeding_is_zero_on_an_uncoloured_page_and_ignores_noise_and_holes():
    sk = lines_sketch()
    from scipy import ndimage as ndi

    lab, _ = ndi.label(sk >= 0.5)
    assert metrics.bleeding(sk, as_rgb(sk), lab) == 0.0  # the input itself (issue #25)
    colours = np.array([WHITE, RED, BLUE, GREEN, (250, 200, 0), (120, 0, 160)] * 3, np.uint8)
    img = (colours[lab] * sk[..., None]).astype(np.uint8)
    assert metrics.bleeding(sk, img, lab) == 0.0
    rng = np.random.default_rng(2)
    noisy = np.clip(img + rng.normal(0, 30, img.shape), 0, 255).astype(np.uint8)
    assert metrics.bleeding(sk, noisy, lab) < 0.01
    holed = img.copy()
    holed[20:26, 30:36] = 255  # a hole next to a line
    assert metrics.bleeding(sk, holed, lab) == 0.0


def test_blotches_counts_off_colour_patches_not_holes_noise_or_shading():
    sk = np.ones((64, 64))
    lab = np.ones((64, 64), np.int32)
    img = fill((64, 64), RED)
    assert metrics.blotches(sk, img, lab) == 0.0
    img[10:20, 10:20] = GREEN  # a 100 px blotch (the median filter rounds 4 corners off)
    assert metrics.blotches(sk, img, lab) == pytest.approx(96 / 4096)
    img[40:50, 40:50] = WHITE  # a hole: white_holes', not a blotch
    img[30:34, 50:60] = (150, 0, 0)  # darker red: shading, the lightness is weighted down
    img[5, 50] = BLUE  # one pixel: noise
    assert metrics.blotches(sk, img, lab) == pytest.approx(96 / 4096)
    # a patch that starts at a line is not a blotch
    sk2 = np.ones((64, 64))
    sk2[:, 30] = 0.0
    lab2 = np.ones((64, 64), np.int32)
    lab2[:, 31:] = 2
    img2 = fill((64, 64), RED)
    img2[:, 31:] = BLUE
    img2[20:30, 32:40] = GREEN  # touches the line's edge
    assert metrics.blotches(sk2, img2, lab2) == 0.0


def test_color_noise_measures_chroma_noise_not_luminance_texture():
    sk = np.ones((64, 64))
    lab = np.ones((64, 64), np.int32)
    flat = fill((64, 64), (180, 90, 60))
    assert metrics.color_noise(sk, flat, lab) == 0.0
    gray_grain = (grating(64, 64, 4, 0.2) * 255).astype(np.uint8)  # a*, b* = 0
    assert metrics.color_noise(sk, gray_grain, lab) < 0.05
    rng = np.random.default_rng(3)
    noise = rng.normal(0, 1, flat.shape)
    got = [metrics.color_noise(sk, np.clip(flat + a * noise, 0, 255).astype(np.uint8), lab)
           for a in (5, 10, 20)]
    assert 0 < got[0] < got[1] < got[2]
    assert got[2] / got[1] == pytest.approx(2, rel=0.15)  # ∝ the noise σ


def test_bleeding_ignores_texture_within_tolerance():
    sk = np.ones((64, 64))
    lab, img = two_regions()
    rng = np.random.default_rng(1)
    noisy = np.clip(img.astype(int) + rng.integers(-6, 7, img.shape), 0, 255).astype(np.uint8)
    assert metrics.bleeding(sk, noisy, lab) == 0.0


def test_white_holes_counts_large_white_components_only():
    sk = np.ones((64, 64))
    lab = np.ones((64, 64), np.int32)
    img = fill((64, 64), RED)
    img[10:20, 10:20] = WHITE  # a 100 px hole
    img[40:42, 40:42] = WHITE  # a 4 px speck: grain, not a hole
    assert metrics.white_holes(sk, img, lab) == pytest.approx(100 / 4096)
    assert metrics.white_holes(sk, fill((64, 64), RED), lab) == 0.0


def test_coverage_is_the_colored_share_of_region_area():
    sk = np.ones((40, 40))
    lab = np.zeros((40, 40), np.int32)
    lab[:, :20] = 1
    lab[:, 20:] = 2
    img = fill((40, 40), WHITE)
    img[:, :20] = GREEN
    assert metrics.coverage(sk, img, lab) == pytest.approx(0.5)
    img[:, 20:30] = BLUE
    assert metrics.coverage(sk, img, lab) == pytest.approx(0.75)
    # ink pixels (and the 1 px around them) do not count either way: columns 0..28 remain
    sk[:, 30:] = 0.0
    assert metrics.coverage(sk, img, lab) == 1.0


# colour ------------------------------------------------------------------------------------
def test_colorfulness_of_the_colouring_ignores_noise_inside_regions():
    lab, img = two_regions()
    img[:, :32], img[:, 32:] = (200, 70, 60), (60, 80, 190)  # room for noise in gamut
    sk = np.ones((64, 64))
    plain = metrics.colorfulness(img, sketch=sk, regions=lab)
    assert plain == pytest.approx(metrics.colorfulness(img))
    rng = np.random.default_rng(4)
    noisy = np.clip(img + rng.normal(0, 25, img.shape), 0, 255).astype(np.uint8)
    assert metrics.colorfulness(noisy, sketch=sk, regions=lab) == pytest.approx(plain, rel=0.02)
    assert metrics.colorfulness(noisy) > plain * 1.02
    with pytest.raises(InputError, match="both"):
        metrics.colorfulness(img, regions=lab)


def test_colorfulness_known_values():
    assert metrics.colorfulness(fill((8, 8), (90, 90, 90))) == 0.0
    # flat red: μ_rg = 255, μ_yb = 127.5 → 0.3·√(255² + 127.5²)
    assert metrics.colorfulness(fill((8, 8), RED)) == pytest.approx(0.3 * math.hypot(255, 127.5))
    # red/green checkerboard: σ_rg = 255, μ_rg = 0, yb = 127.5 everywhere
    img = fill((8, 8), RED)
    img[(np.add.outer(np.arange(8), np.arange(8)) % 2) == 1] = GREEN
    assert metrics.colorfulness(img) == pytest.approx(255 + 0.3 * 127.5)


def test_adjacent_contrast_black_white_is_100():
    sk = np.ones((32, 64))
    lab = np.ones((32, 64), np.int32)
    lab[:, 32:] = 2
    img = fill((32, 64), WHITE)
    img[:, 32:] = BLACK
    assert metrics.adjacent_contrast(sk, img, lab) == pytest.approx(100.0, abs=0.01)
    same = fill((32, 64), RED)
    assert metrics.adjacent_contrast(sk, same, lab) == pytest.approx(0.0, abs=1e-6)
    assert math.isnan(metrics.adjacent_contrast(sk, same, np.ones((32, 64), np.int32)))


# texture -------------------------------------------------------------------------------------
def test_texture_energy_scale_selective_and_linear_in_amplitude():
    sk = np.ones((96, 96))
    lab = np.ones((96, 96), np.int32)
    flat = metrics.texture_energy(sk, fill((96, 96), (128, 128, 128)), lab)
    assert flat["grain"] < 1e-12 and flat["stroke"] < 1e-12
    fine = metrics.texture_energy(sk, grating(96, 96, 4, 0.1), lab)
    coarse = metrics.texture_energy(sk, grating(96, 96, 24, 0.1), lab)
    assert fine["grain"] > 3 * fine["stroke"]
    assert coarse["stroke"] > 3 * coarse["grain"]
    double = metrics.texture_energy(sk, grating(96, 96, 4, 0.2), lab)
    assert double["grain"] == pytest.approx(2 * fine["grain"], rel=1e-5)
    # a step between two flat regions is not texture
    lab2, img2 = two_regions(96, 96, 48)
    step = metrics.texture_energy(sk, img2, lab2)
    assert step["grain"] < 1e-6 and step["stroke"] < 1e-6


def test_gram_distance_and_style_diversity():
    a = grating(64, 64, 8, 0.2)
    a_phase = grating(64, 64, 8, 0.2, phase=1.3)
    b = grating(64, 64, 8, 0.2, vertical=False)
    flat = np.full((64, 64, 3), 0.5)
    ga, gp, gb = (metrics.texture_statistics(x) for x in (a, a_phase, b))
    assert metrics.gram_distance(ga, ga) == 0.0
    assert metrics.gram_distance(ga, gp) < 0.05  # same texture, other phase
    assert metrics.gram_distance(ga, gb) > 0.5  # other orientation
    assert metrics.gram_distance(ga, metrics.texture_statistics(flat)) == pytest.approx(1.0)
    assert metrics.style_diversity([a, a]) == 0.0
    assert metrics.style_diversity({"x": a, "y": b, "z": flat}) > 0.5
    with pytest.raises(InputError, match="at least 2"):
        metrics.style_diversity([a])


# many images ---------------------------------------------------------------------------------
def test_summarize_means_and_intervals():
    rows = [{"method": "m", "style": "s", "coverage": v} for v in (0.5, 0.7, 0.9, 1.1)]
    rows += [{"method": "n", "style": "s", "coverage": 0.3}]
    out = metrics.summarize(rows, by=("method",), metrics=["coverage"], n_boot=500)
    m = next(r for r in out if r["method"] == "m")
    assert m["n"] == 4 and m["mean"] == pytest.approx(0.8)
    assert 0.5 <= m["lo"] < 0.8 < m["hi"] <= 1.1
    n = next(r for r in out if r["method"] == "n")
    assert n["mean"] == 0.3 and math.isnan(n["lo"])


def test_evaluate_on_a_colorized_sample_and_a_blank_output():
    import texsketch
    from texsketch import samples

    sk = samples.load("house")
    res = texsketch.colorize(sk, style="cel", seed=1)
    good = metrics.evaluate(sk, res.image, res.regions)
    assert set(good) == set(metrics.METRICS)
    assert good["line_fidelity"] > 0.97 and good["coverage"] > 0.95 and good["holes"] < 0.01
    assert good["bleeding"] < 0.01 and good["blotches"] < 0.01 and good["contrast"] > 5
    blank = metrics.evaluate(sk, np.full((*sk.shape, 3), 255, np.uint8), res.regions)
    assert blank["coverage"] == 0.0 and blank["line_fidelity"] == 0.0
    assert blank["colorfulness"] == 0.0 and blank["bleeding"] == 0.0
    # another method's output at another size is resized to the sketch first
    big = np.repeat(np.repeat(res.image, 2, axis=0), 2, axis=1)
    again = metrics.evaluate(sk, big, res.regions)
    assert again["coverage"] == pytest.approx(good["coverage"], abs=0.01)
    with pytest.raises(InputError, match="image"):
        metrics.evaluate(sk, np.zeros((4, 4, 2)), res.regions)


def test_load_output_reads_colour_composites_alpha_and_resizes(tmp_path):
    from texsketch.io import save_image

    red = fill((4, 6), RED)
    assert np.array_equal(metrics.load_output(save_image(tmp_path / "red.png", red)), red)
    rgba = np.zeros((4, 6, 4), np.uint8)
    rgba[..., 2] = 255  # blue, alpha 0 on the left half, 255 on the right
    rgba[:, 3:, 3] = 255
    out = metrics.load_output(save_image(tmp_path / "rgba.png", rgba))
    assert (out[:, :3] == 255).all() and (out[:, 3:] == BLUE).all()
    assert metrics.load_output(tmp_path / "red.png", shape=(2, 3)).shape == (2, 3, 3)
    gray = metrics.load_output(save_image(tmp_path / "gray.png", np.full((4, 6), 0.5)))
    assert gray.shape == (4, 6, 3) and (gray == 128).all()
    # a colourful output keeps its colourfulness (it was read as gray once: M3 = 0)
    assert metrics.colorfulness(metrics.load_output(tmp_path / "red.png")) > 80
    (tmp_path / "bad.png").write_bytes(b"not a png")
    with pytest.raises(InputError, match="bad.png: not an image"):
        metrics.load_output(tmp_path / "bad.png")
    with pytest.raises(InputError, match="no such file"):
        metrics.load_output(tmp_path / "missing.png")


def test_holm_matches_statsmodels_and_pairs_are_paired():
    from statsmodels.stats.multitest import multipletests

    rng = np.random.default_rng(5)
    p = rng.uniform(0, 0.2, 9).tolist()
    assert metrics.holm(p) == pytest.approx(multipletests(p, method="holm")[1].tolist())
    # a per-image offset that swamps the method difference: the pairing removes it
    base = rng.uniform(0, 1, 8)
    rows = [{"method": m, "image": i, "coverage": b + (0.01 if m == "a" else 0.0),
             "holes": b} for m in ("a", "b") for i, b in enumerate(base)]
    by = {r["metric"]: r for r in metrics.compare_pairs(rows, metrics=["coverage", "holes"])}
    cov = by["coverage"]
    assert cov["n"] == 8 and cov["diff"] == pytest.approx(0.01)
    assert cov["lo"] == pytest.approx(0.01) and cov["hi"] == pytest.approx(0.01)
    assert cov["p"] == pytest.approx(2 / 2**8)  # exact: all 8 differences positive
    assert by["holes"]["p"] == 1.0 and by["holes"]["diff"] == 0.0
    assert cov["p_holm"] == pytest.approx(min(1.0, 2 * cov["p"]))
    with pytest.raises(InputError, match="reference"):
        metrics.compare_pairs(rows, reference="c")
