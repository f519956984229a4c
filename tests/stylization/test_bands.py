"""The memory restructuring (#24) gives the bytes of one pass over the whole image.

Row bands of the shader and of compositing, Gabor noise without an orientation stack,
primitive splats in chunks, and the pruned search for similar regions are each checked
against an independent one-pass reference.
"""

import numpy as np
import pytest
from skimage.draw import disk, ellipse

import texsketch.compositing as compositing
import texsketch.stylization._primitives as primitives
import texsketch.stylization._shader as shader
from texsketch.color import plan_colors
from texsketch.color._heuristic import shape_iou, similar_groups
from texsketch.compositing import composite
from texsketch.geometry import describe
from texsketch.segmentation import Regions
from texsketch.stylization import gabor_kernel, gabor_noise, prepare, shade
from texsketch.stylization._noise import _impulse_image, gabor_geometry

PAPER_PRESETS = ("base", "cel", "paper", "watercolor")


def _scene():
    lab = np.zeros((170, 150), np.int32)
    lab[disk((85, 75), 70, shape=lab.shape)] = 1
    lab[disk((60, 60), 22, shape=lab.shape)] = 2
    lab[ellipse(120, 95, 18, 30, shape=lab.shape)] = 3
    regions = Regions.from_labels(lab)
    plan = plan_colors(None, regions, method="user",
                       colors={1: "#3355cc", 2: "#cc5533", 3: "#33aa55"})
    return regions, plan, describe(regions, light_angle=0.4)


@pytest.mark.parametrize("style", PAPER_PRESETS)
def test_shade_in_row_bands_equals_one_pass(style, monkeypatch):
    regions, plan, fields = _scene()
    inp = prepare(regions, plan, fields, style, seed=3)
    monkeypatch.setattr(shader, "BAND_PIXELS", 1 << 20)
    assert len(shader._bands(170, 150)) == 1
    one = shade(inp, style)
    monkeypatch.setattr(shader, "BAND_PIXELS", 5000)  # > 4096: hsl_to_rgb's 2-D path
    assert len(shader._bands(170, 150)) == 5
    banded = shade(inp, style)
    assert np.array_equal(one.rgb, banded.rgb)
    for a, b in zip(one.hsl, banded.hsl, strict=True):
        assert np.array_equal(a, b)
    assert list(one.components) == list(banded.components)
    for k, v in one.components.items():
        assert np.array_equal(v, banded.components[k]), k


def test_lazy_textures_equal_the_per_pixel_maps():
    regions, plan, fields = _scene()
    inp = prepare(regions, plan, fields, "base", seed=1)
    h, s, l = plan.hsl_maps(regions.labels)
    assert np.array_equal(inp.hue, h) and np.array_equal(inp.sat, s)
    assert np.array_equal(inp.light, l)
    phi = np.arctan2(np.sin(fields.dir), np.cos(fields.dir)).astype(np.float32)
    a = (phi + np.float32(np.pi)) / np.float32(2 * np.pi)
    assert np.array_equal(inp.dir_unit, a)
    assert np.array_equal(inp.texture("sat", slice(10, 20)), s[10:20])


def test_composite_in_row_bands_equals_one_pass(monkeypatch):
    regions, plan, fields = _scene()
    layers = shade(prepare(regions, plan, fields, "watercolor", seed=2), "watercolor")
    rng = np.random.default_rng(0)
    sketch = np.clip(1 - 0.8 * (rng.random(regions.shape) > 0.97), 0, 1).astype(np.float32)
    monkeypatch.setattr(compositing, "_BAND_PIXELS", 1 << 22)
    one = composite(sketch, layers.labels, layers.rgb, mask_sigma=1.2)
    monkeypatch.setattr(compositing, "_BAND_PIXELS", 700)  # 36 bands, windows across many
    assert len(compositing._bands(*regions.shape)) > 30
    assert np.array_equal(one, composite(sketch, layers.labels, layers.rgb, mask_sigma=1.2))


def test_gabor_noise_picks_orientations_like_a_stack():
    # the reference: every orientation convolved, stacked, and indexed per pixel
    h, w, f, bw, n = 48, 64, 0.16, 0.7, 6
    rng = np.random.default_rng(4)
    orient = rng.uniform(-4, 4, (h, w)).astype(np.float32)
    geo = gabor_geometry(f, bw, 6)
    pad = geo["cell"] + 1
    imp = _impulse_image((h, w), geo["cell"], 6, 9, pad)
    import cv2

    stack = np.stack([cv2.filter2D(imp, cv2.CV_32F, gabor_kernel(f, b * np.pi / n, bw),
                                   borderType=cv2.BORDER_CONSTANT)[pad:pad + h, pad:pad + w]
                      for b in range(n)])
    pos = np.mod(orient, np.float32(np.pi)) / np.float32(np.pi / n)
    lo = np.minimum(np.floor(pos).astype(np.intp), n - 1)
    frac = (pos - lo).astype(np.float32)
    g = (1 - frac) * np.take_along_axis(stack, lo[None], 0)[0]
    g += frac * np.take_along_axis(stack, ((lo + 1) % n)[None], 0)[0]
    ref = np.clip(g / np.float32(geo["scale"]), -1.0, 1.0).astype(np.float32)
    got = gabor_noise((h, w), frequency=f, orientation=orient, bandwidth=bw,
                      impulses_per_cell=6, seed=9, n_orientations=n)
    assert np.array_equal(got, ref)


def test_primitive_splats_in_chunks_equal_one_chunk(monkeypatch):
    regions, plan, fields = _scene()
    a = fields.dir_unit
    whole = (primitives.stroke_layer(regions.labels, a, seed=5),
             primitives.dot_layer(regions.labels, seed=5))
    monkeypatch.setattr(primitives, "_SPLAT_CHUNK", 2000)
    chunked = (primitives.stroke_layer(regions.labels, a, seed=5),
               primitives.dot_layer(regions.labels, seed=5))
    assert whole[0].max() > 0 and whole[1].max() > 0
    for x, y in zip(whole, chunked, strict=True):
        assert np.array_equal(x, y)


def _canvas_iou(regions, a, b):
    """shape_iou by pasting both masks into one canvas (the definition)."""
    def paste(mask, cy, cx, size):
        out = np.zeros(size, bool)
        ys, xs = np.nonzero(mask)
        out[ys + size[0] // 2 - int(round(cy)), xs + size[1] // 2 - int(round(cx))] = True
        return out

    ra, rb = regions[a], regions[b]
    ma, mb = regions.labels[ra.slices] == a, regions.labels[rb.slices] == b
    size = (max(ma.shape[0], mb.shape[0]) * 2 + 3, max(ma.shape[1], mb.shape[1]) * 2 + 3)
    ca = (ra.centroid[0] - ra.bbox[0], ra.centroid[1] - ra.bbox[1])
    cb = (rb.centroid[0] - rb.bbox[0], rb.centroid[1] - rb.bbox[1])
    pa = paste(ma, *ca, size)
    best = 0.0
    for m, c in ((mb, cb), (mb[:, ::-1], (cb[0], mb.shape[1] - 1 - cb[1]))):
        pb = paste(m, *c, size)
        best = max(best, float((pa & pb).sum() / max((pa | pb).sum(), 1)))
    return best


def _brute_groups(regions, graph, order, area_ratio, min_iou):
    """similar_groups by trying every group in turn (the definition)."""
    meta = {r.id: r for r in regions}

    def ratio(u, v):
        return min(u, v) / max(u, v)

    def similar(x, y):
        a, b = meta[x], meta[y]
        return (ratio(a.area, b.area) >= area_ratio
                and ratio(a.bbox[2] - a.bbox[0], b.bbox[2] - b.bbox[0]) >= 0.8
                and ratio(a.bbox[3] - a.bbox[1], b.bbox[3] - b.bbox[1]) >= 0.8
                and _canvas_iou(regions, x, y) >= min_iou)

    groups = []
    for rid in order:
        for g in groups:
            if not (graph[rid] & set(g)) and similar(rid, g[0]):
                g.append(rid)
                break
        else:
            groups.append([rid])
    return groups


def test_similar_groups_and_shape_iou_match_their_definitions():
    rng = np.random.default_rng(2)
    lab = np.zeros((90, 180), np.int32)
    k = 1
    for _ in range(40):  # blobs, and below their mirror images (mirror pairs share)
        hh, ww = rng.integers(2, 9, 2)
        y, x = rng.integers(0, 80), rng.integers(0, 80)
        sub = lab[y:y + hh, x:x + ww]
        sub[(rng.random(sub.shape) > 0.25) & (sub == 0)] = k
        k += 1
    lab[:, 90:] = np.where(lab[:, :90][:, ::-1] > 0, lab[:, :90][:, ::-1] + k, 0)
    regions = Regions.from_labels(lab)
    ids = [r.id for r in regions]
    for a, b in rng.choice(ids, (300, 2)):
        assert shape_iou(regions, a, b) == _canvas_iou(regions, a, b)
    graph = regions.adjacency(gap=2)
    order = ids[::-1]
    for ar, mi in ((0.85, 0.9), (0.5, 0.3), (0.0, 0.0)):
        got = similar_groups(regions, graph, order, area_ratio=ar, min_iou=mi)
        assert got == _brute_groups(regions, graph, order, ar, mi)
    assert any(len(g) > 1 for g in similar_groups(regions, graph, order))


@pytest.mark.parametrize("style", ["watercolor", "cel"])
def test_a_uniform_layer_is_one_value_and_equals_the_layer(style, monkeypatch):
    # a layer the style switches off (watercolor's strokes and dots, cel's grain) is kept
    # as one value broadcast over the image; it equals the full array made pixel by pixel
    regions, plan, fields = _scene()
    inp = prepare(regions, plan, fields, style, seed=2)
    got = shade(inp, style)
    flat = {"watercolor": ("strokes", 0.0), "cel": ("grain", 1.0)}[style]
    v = got.components[flat[0]]
    assert v.shape == regions.shape and v.strides == (0, 0) and v.dtype == np.float32
    assert np.array_equal(v, np.full(regions.shape, flat[1], np.float32))
    # every other output keeps its own memory
    assert all(a.strides != (0, 0) for a in (got.rgb, *got.hsl))


def test_a_layer_uniform_in_the_first_bands_only_is_filled_back(monkeypatch):
    # no region in the top rows: the first bands of strokes and dots are all 0,
    # the later ones are not; the rows before the first differing band get the value
    lab = np.zeros((170, 150), np.int32)
    lab[disk((120, 75), 45, shape=lab.shape)] = 1
    regions = Regions.from_labels(lab)
    plan = plan_colors(None, regions, method="user", colors={1: "#3355cc"})
    inp = prepare(regions, plan, describe(regions, light_angle=0.4), "base", seed=3)
    monkeypatch.setattr(shader, "BAND_PIXELS", 1 << 20)
    one = shade(inp, "base")
    monkeypatch.setattr(shader, "BAND_PIXELS", 5000)
    banded = shade(inp, "base")
    for k in ("strokes", "dots"):
        assert not (one.components[k][:34] != 0).any() and (one.components[k] != 0).any()
        assert banded.components[k].strides != (0, 0)
        assert np.array_equal(one.components[k], banded.components[k]), k
    assert np.array_equal(one.rgb, banded.rgb)


def _composite_reference(sketch, labels, rgb, sigma, boundary_strength, line_blend):
    """Algorithm 1's compositing written out over the whole image, one region at a time."""
    from texsketch.compositing import screen
    from texsketch.masks import mask_windows, soft_mask

    h, w = labels.shape
    canvas = np.zeros((h, w, 3), np.float32)
    cover = np.zeros((h, w), np.float32)
    edges = np.zeros((h, w), np.float32)
    for i, (ys, xs) in mask_windows(labels, sigma=sigma):
        m = soft_mask(labels, i, (ys, xs), sigma=sigma)
        canvas[ys, xs] = screen(canvas[ys, xs], rgb[ys, xs] * m[..., None])
        cover[ys, xs] += m
        edges[ys, xs] = np.maximum(edges[ys, xs], 4.0 * m * (1.0 - m))
    cover = np.clip(cover, 0.0, 1.0)
    canvas += (1.0 - cover)[..., None] * np.ones(3, np.float32)
    canvas -= np.float32(boundary_strength) * (edges * cover)[..., None] * canvas
    lines = 1.0 - np.float32(line_blend) * (1.0 - sketch)
    o = np.clip(canvas, 0.0, 1.0) * lines[..., None]
    return np.clip(np.rint(o * 255.0), 0, 255).astype(np.uint8)


@pytest.mark.parametrize(("sigma", "strength", "blend"), [(1.2, 0.3, 1.0), (2.5, 0.8, 0.6)])
def test_composite_equals_algorithm_1_written_out(sigma, strength, blend):
    regions, plan, fields = _scene()
    layers = shade(prepare(regions, plan, fields, "base", seed=4), "base")
    yy, xx = np.mgrid[0:170, 0:150]
    sketch = (0.6 + 0.4 * np.cos(xx / 7.0) * np.sin(yy / 5.0)).astype(np.float32)
    got = composite(sketch, layers.labels, layers.rgb, mask_sigma=sigma,
                    boundary_strength=strength, line_blend=blend)
    ref = _composite_reference(sketch, layers.labels, layers.rgb, sigma, strength, blend)
    assert np.array_equal(got, ref)


def test_gabor_orientation_remainder_is_numpys():
    from texsketch.stylization._noise import _mod_pi

    rng = np.random.default_rng(3)
    pi = np.float32(np.pi)
    steps = pi * np.arange(-6, 7, dtype=np.float32)
    x = np.concatenate([rng.uniform(-20, 20, 20000).astype(np.float32), steps,
                        np.nextafter(steps, np.float32(np.inf)),
                        np.nextafter(steps, -np.float32(np.inf)),
                        np.array([0.0, -0.0, 1e-30, -1e-30], np.float32)])
    assert _mod_pi(x).tobytes() == np.mod(x, pi).tobytes()


def test_flat_image_equals_the_per_pixel_conversion():
    from texsketch.color import hsl_to_rgb

    for shape in ((170, 150), (40, 50)):  # OpenCV's 2-D path and the small-image path
        lab = np.zeros(shape, np.int32)
        lab[5:30, 5:30], lab[30:, 20:] = 1, 2
        regions = Regions.from_labels(lab)
        plan = plan_colors(None, regions, method="user", colors={1: "#3355cc", 2: "#f0e0a1"})
        h, s, l = plan.hsl_maps(lab)
        ref = hsl_to_rgb(h, s, l)
        ref[lab == 0] = 1.0
        assert np.array_equal(plan.flat_image(lab), ref)
