"""The SAM back end, run end to end through onnxruntime on tiny stand-in models.

The models (``texsketch/testing.py``) have the real export's names and shapes;
the decoder's masks, IoUs and logit amplitudes are functions of the gray level under the
prompt that the tests control, so each of SAM's filters is shown to keep or drop what it should.
"""

from __future__ import annotations

import sys

import numpy as np
import pytest
from scipy import ndimage as ndi

pytest.importorskip("onnxruntime")
pytest.importorskip("onnx")

from texsketch.errors import InputError  # noqa: E402
from texsketch.segmentation import finalize_labels  # noqa: E402
from texsketch.segmentation._sam import (  # noqa: E402
    PRESETS,
    SamConfig,
    encoder_input,
    generate_masks,
    load_sam_models,
    resolve_overlaps,
    segment_sam,
)
from texsketch.testing import (  # noqa: E402
    make_decoder,
    make_encoder,
    reference_mask,
    scene,
)

PPS = 16  # the full-grid runs: 256 prompts
#: One prompt per drawn region (x, y in pixels of the 1024 × 768 scene): paper ×2, A, B, C,
#: D, E, an outline; most tests use it as an explicit grid to stay fast.
PROMPTS = [
    (48, 48),
    (980, 740),
    (140, 140),
    (288, 256),
    (816, 224),
    (816, 576),
    (224, 632),
    (94, 300),
]
GRID = [(x / 1024, y / 768) for x, y in PROMPTS]
FEW = {"points_per_side": None, "point_grids": [GRID]}


@pytest.fixture(scope="module")
def sc():
    return scene()


@pytest.fixture(scope="module")
def models(sc):
    return load_sam_models(make_encoder(), make_decoder(sc.shades), threads=1)


@pytest.fixture(scope="module")
def result(sc, models):
    models.reset_counters()
    return generate_masks(sc.image, models, SamConfig(points_per_side=PPS))


@pytest.fixture(scope="module")
def model_files(sc, tmp_path_factory):
    d = tmp_path_factory.mktemp("sam_models")
    enc, dec = d / "encoder.onnx", d / "decoder.onnx"
    enc.write_bytes(make_encoder().SerializeToString())
    dec.write_bytes(make_decoder(sc.shades).SerializeToString())
    return enc, dec


def _close_to(masks, ref, tol):
    """Masks between ``ref`` eroded and dilated by ``tol`` px (Chebyshev)."""
    square = np.ones((2 * tol + 1, 2 * tol + 1), bool)
    inner = ndi.binary_erosion(ref, square)
    outer = ndi.binary_dilation(ref, square)
    return [m for m in masks if (m.segmentation >= inner).all() and (m.segmentation <= outer).all()]


def _matches(masks, ref, min_iou=0.999):
    out = []
    for m in masks:
        seg = m.segmentation
        iou = np.count_nonzero(seg & ref) / np.count_nonzero(seg | ref)
        if iou >= min_iou:
            out.append(m)
    return out


# -- the full generator on the scene ------------------------------------------------------

EXPECTED = {  # name -> gray levels of the mask the generator must keep
    "paper": [255],
    "A+B": [200, 160],
    "B": [160],
    "E": [40],
}


def test_expected_masks_kept_exactly(sc, result):
    assert len(result) == len(EXPECTED)
    for name, grays in EXPECTED.items():
        ref = reference_mask(sc.gray, grays)
        assert ref.any()
        exact = [m for m in result.masks if np.array_equal(m.segmentation, ref)]
        assert len(exact) == 1, name
        assert exact[0].area == np.count_nonzero(ref)
        ys, xs = np.nonzero(ref)
        assert exact[0].bbox == (ys.min(), xs.min(), ys.max() + 1, xs.max() + 1)


def test_single_mask_token_dropped(sc, result):
    # the decoder's token 0 is the whole frame with IoU 0.999; none may survive
    assert all(m.predicted_iou < 0.99 for m in result.masks)
    assert not any(m.area == sc.gray.size for m in result.masks)


def test_low_iou_dropped(sc, result):
    # C (gray 100) has IoU 0.85 ≤ 0.88 and the outlines 0.3
    for grays in ([100], [0]):
        ref = reference_mask(sc.gray, grays)
        assert not _matches(result.masks, ref, 0.5)
    assert result.stats["after_iou"] < result.stats["predicted"]


def test_unstable_dropped(sc, result):
    # D (gray 80) has IoU 0.95 but logits of +0.5 inside: nothing above +1 → stability 0
    ref = reference_mask(sc.gray, [80])
    assert not _matches(result.masks, ref, 0.5)
    assert result.stats["after_stability"] < result.stats["after_iou"]


def test_duplicates_removed_by_nms(sc, result):
    # many grid points fall in each shape, and A's own mask (IoU 0.95) has the box of
    # A ∪ B (IoU 0.97): one mask per box survives, the best scored
    assert result.stats["after_crop_edge"] > 4 * len(result)
    a_box = [m for m in result.masks if m.bbox == (96, 96, 480, 608)]
    assert len(a_box) == 1 and a_box[0].predicted_iou == pytest.approx(0.97)
    assert result.stats["points"] == PPS**2


def test_decoder_called_once_per_point(result):
    assert result.stats["decoder_calls"] == PPS**2
    assert result.stats["encoder_calls"] == 1
    s = result.stats
    assert s["seconds_generator"] == pytest.approx(
        s["seconds_total"] - s["seconds_encoder"] - s["seconds_decoder"]
    )


def test_overlap_resolution_exact(sc, result):
    labels = resolve_overlaps(result)
    # independent painter: larger first, smaller on top
    refs = {k: reference_mask(sc.gray, g) for k, g in EXPECTED.items()}
    order = sorted(refs, key=lambda k: -np.count_nonzero(refs[k]))
    assert order == ["paper", "A+B", "E", "B"]
    expected = np.zeros(sc.gray.shape, np.int32)
    for i, k in enumerate(order, start=1):
        expected[refs[k]] = i
    assert labels.dtype == np.int32
    np.testing.assert_array_equal(labels, expected)
    # B is on top of A ∪ B
    assert labels[250, 250] == 4 and labels[150, 150] == 2


def test_border_filter_removes_background(sc, models):
    cand = segment_sam(sc.image, encoder=models, **FEW)
    assert set(np.unique(cand[sc.gray == 255])) == {1}
    final = finalize_labels(cand, smooth_sigma=0)
    assert final.max() == 3  # A ∪ B, B, E
    assert not np.any(final[sc.gray == 255])
    for grays in ([200], [160], [40]):
        inside = np.isin(sc.gray, grays)
        vals, counts = np.unique(final[inside], return_counts=True)
        assert vals[np.argmax(counts)] > 0
        assert counts.max() / inside.sum() > 0.98


def test_candidate_labels_from_paths(sc, result, model_files):
    enc, dec = model_files
    labels = segment_sam(sc.image, encoder=enc, decoder=str(dec), **FEW)
    np.testing.assert_array_equal(labels, resolve_overlaps(result))
    # sessions loaded from a path are reused
    m1 = load_sam_models(enc, dec)
    m2 = load_sam_models(str(enc), dec)
    assert m1.encoder is m2.encoder and m1.decoder is m2.decoder


def test_deterministic_and_input_untouched(sc, models):
    img = sc.image.copy()
    a = segment_sam(img, encoder=models, **FEW)
    b = segment_sam(img, encoder=models, **FEW)
    np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(img, sc.image)


# -- settings ------------------------------------------------------------------------------


def test_drawings_preset_keeps_lower_iou(sc, models):
    res = generate_masks(sc.image, models, SamConfig.from_preset("drawings", **FEW))
    assert _matches(res.masks, reference_mask(sc.gray, [100]), 0.98)  # C: IoU 0.85 > 0.80
    assert not _matches(res.masks, reference_mask(sc.gray, [80]), 0.5)  # D still unstable
    # an explicit setting overrides the preset
    res = generate_masks(
        sc.image, models, SamConfig.from_preset("drawings", **FEW, pred_iou_thresh=0.9)
    )
    assert not _matches(res.masks, reference_mask(sc.gray, [100]), 0.5)


def test_drawings_close_bridges_stroke_gaps(sc, models):
    # A ∪ B has B's 4-px outline as a gap; the close (r = 2) bridges it
    cfg = SamConfig(**FEW, mask_close_radius=2)
    res = generate_masks(sc.image, models, cfg)
    ab = [m for m in res.masks if m.bbox == (96, 96, 480, 608)]
    assert len(ab) == 1
    ring = np.zeros(sc.gray.shape, bool)
    ring[188:192, 200:376] = True  # B's top outline, away from its corners
    assert (sc.gray[ring] == 0).all()
    assert ab[0].segmentation[ring].all()
    assert not reference_mask(sc.gray, [200, 160])[ring].any()


def test_stability_offset(sc, models):
    # with offset 0.25 the +0.5 logits of D are above both cutoffs: D becomes stable
    res = generate_masks(sc.image, models, SamConfig(**FEW, stability_score_offset=0.25))
    d = _matches(res.masks, reference_mask(sc.gray, [80], inside=0.5), 0.999)
    assert len(d) == 1 and d[0].stability_score >= 0.95


def test_filters_disabled_at_zero(sc, models):
    cfg = SamConfig(**FEW, pred_iou_thresh=0, stability_score_thresh=0, box_nms_thresh=1.0)
    res = generate_masks(sc.image, models, cfg)
    s = res.stats
    assert s["predicted"] == s["after_iou"] == 3 * len(GRID)
    assert s["after_stability"] == s["after_iou"]


def test_explicit_point_grid(sc, models):
    # one prompt at the centre of B (x = 288, y = 256)
    cfg = SamConfig(points_per_side=None, point_grids=[[(288 / 1024, 256 / 768)]])
    res = generate_masks(sc.image, models, cfg)
    assert res.stats["decoder_calls"] == 1
    # token 1: B (IoU 0.93), token 2: A ∪ B (0.90 > 0.88), token 3: 0.3; SAM's order
    assert [m.predicted_iou for m in res.masks] == pytest.approx([0.93, 0.90])
    assert res.masks[0].point == res.masks[1].point == pytest.approx((288, 256))
    assert np.array_equal(res.masks[0].segmentation, reference_mask(sc.gray, [160]))
    assert np.array_equal(res.masks[1].segmentation, reference_mask(sc.gray, [200, 160]))


def test_threshold_ties(sc, models):
    # IoU must be strictly greater, in float32 as in SAM: float32(0.86) > 0.86 in float64,
    # yet a mask predicted at exactly float32(0.86) is dropped at pred_iou_thresh=0.86
    shades = dict(sc.shades)
    shades[100] = type(shades[100])(iou1=0.86)
    m = load_sam_models(models.encoder, make_decoder(shades), threads=1)
    c_only = {"points_per_side": None, "point_grids": [[(816 / 1024, 224 / 768)]]}
    assert float(np.float32(0.86)) > 0.86
    assert len(generate_masks(sc.image, m, SamConfig(**c_only, pred_iou_thresh=0.86))) == 0
    assert len(generate_masks(sc.image, m, SamConfig(**c_only, pred_iou_thresh=0.859))) == 1
    # stability must be at least the threshold
    b_only = {
        "points_per_side": None,
        "point_grids": [[(288 / 1024, 256 / 768)]],
        "pred_iou_thresh": 0.92,
    }
    (b,) = generate_masks(sc.image, models, SamConfig(**b_only)).masks
    assert 0.95 < b.stability_score < 1
    same = SamConfig(**b_only, stability_score_thresh=b.stability_score)
    above = SamConfig(
        **b_only,
        stability_score_thresh=float(np.nextafter(np.float32(b.stability_score), np.float32(1))),
    )
    assert len(generate_masks(sc.image, models, same)) == 1
    assert len(generate_masks(sc.image, models, above)) == 0


def test_min_mask_region_area_fills_holes_and_drops_islands(models):
    s2 = scene(holes_and_islands=True)
    m2 = load_sam_models(models.encoder, make_decoder(s2.shades))
    few = {
        "points_per_side": None,
        "point_grids": [GRID + [(450 / 1024, 600 / 768), (664 / 1024, 48 / 768)]],
    }
    plain = generate_masks(s2.image, m2, SamConfig(**few))
    clean = generate_masks(s2.image, m2, SamConfig(**few, min_mask_region_area=200))
    hole = (slice(616, 624), slice(496, 504))
    island = (slice(728, 740), slice(40, 52))

    def find(res, point):
        return [m for m in res.masks if m.segmentation[point]]

    f_plain = [m for m in find(plain, (600, 450)) if m.area < 40000]
    f_clean = [m for m in find(clean, (600, 450)) if m.area < 40000]
    assert len(f_plain) == len(f_clean) == 1
    # the hole's corners are rounded off by the bilinear upscaling; its inside is open
    assert not f_plain[0].segmentation[618:622, 498:502].any()
    assert f_clean[0].segmentation[hole].all()
    g_plain, g_clean = find(plain, (48, 664)), find(clean, (48, 664))
    assert len(g_plain) == len(g_clean) == 1
    assert g_plain[0].segmentation[island][1:-1, 1:-1].all()
    assert g_plain[0].bbox == (24, 40, 740, 688)
    assert g_clean[0].bbox == (24, 640, 72, 688) and g_clean[0].area == 48 * 48 - 4  # corners


# -- model variants ---------------------------------------------------------------------


def test_batched_decoder_same_result_fewer_calls(sc, result):
    m = load_sam_models(make_encoder(), make_decoder(sc.shades, batched=True), threads=1)
    assert m.decoder_batched
    res = generate_masks(sc.image, m, SamConfig(**FEW))  # 8 prompts, batches of 64
    assert res.stats["decoder_calls"] == 1
    np.testing.assert_array_equal(resolve_overlaps(res), resolve_overlaps(result))
    res = generate_masks(sc.image, m, SamConfig(**FEW, points_per_batch=3))
    assert res.stats["decoder_calls"] == 3
    np.testing.assert_array_equal(resolve_overlaps(res), resolve_overlaps(result))


def test_hwc_encoder_with_embedded_preprocessing(sc, models, result):
    m = load_sam_models(make_encoder("hwc"), models.decoder)
    assert m.encoder_layout == "hwc"
    np.testing.assert_allclose(m.embed(sc.image), models.embed(sc.image), atol=1e-5)
    res = generate_masks(sc.image, m, SamConfig(**FEW))
    np.testing.assert_array_equal(resolve_overlaps(res), resolve_overlaps(result))


def test_single_mask_export(sc):
    m = load_sam_models(make_encoder(), make_decoder(sc.shades, single_mask=True))
    res = generate_masks(sc.image, m, SamConfig(**FEW))
    # only token 1 (the gray under the point): A without B instead of A ∪ B
    assert len(_matches(res.masks, reference_mask(sc.gray, [200]))) == 1
    assert len(res) == 4


@pytest.mark.parametrize("transpose", [False, True])
def test_resized_non_square_images(sc, models, transpose):
    # half size: the image is resized ×2 into the frame, points are scaled with it, and
    # portrait images are padded on the right instead of the bottom
    img = sc.image[::2, ::2]
    gray = sc.gray[::2, ::2]
    if transpose:
        img, gray = img.T.copy(), gray.T.copy()
    res = generate_masks(img, models, SamConfig(**FEW))
    for grays in EXPECTED.values():
        # boundaries blur by the resize: within 2 px of the drawn shape, never outside it
        ref = np.isin(gray, grays)
        got = _close_to(res.masks, ref, 2)
        assert len(got) == 1 and (got[0].segmentation <= ref).all()
    assert len(res) == 4


def test_crop_layers(sc, models):
    cfg = SamConfig(points_per_side=8, crop_n_layers=1, crop_n_points_downscale_factor=2)
    res = generate_masks(sc.image, models, cfg)
    assert res.stats["encoder_calls"] == 5
    assert res.stats["points"] == 64 + 4 * 16
    assert res.stats["after_crop_nms"] < res.stats["after_nms"]  # duplicates across crops
    for name, grays in EXPECTED.items():
        assert len(_close_to(res.masks, np.isin(sc.gray, grays), 3)) == 1, name
    # nothing cut by a crop edge survives: every kept mask is a whole shape
    assert len(res) == 4
    # duplicates across crops keep the mask from the smaller crop
    ab = _close_to(res.masks, np.isin(sc.gray, [200, 160]), 3)[0]
    assert ab.crop_box == (0, 0, 515, 643)


# -- preprocessing ----------------------------------------------------------------------


def test_encoder_input_normalises_and_pads():
    rng = np.random.default_rng(0)
    img = rng.random((600, 1024), np.float32)
    x = encoder_input(img)
    assert x.shape == (1, 3, 1024, 1024) and x.dtype == np.float32
    g = np.round(img.astype(np.float64) * 255)
    for c, (mu, sd) in enumerate(
        zip([123.675, 116.28, 103.53], [58.395, 57.12, 57.375], strict=True)
    ):
        np.testing.assert_allclose(x[0, c, :600], (g - mu) / sd, atol=1e-5)
    assert not x[0, :, 600:].any()
    hwc = encoder_input((img * 255).astype(np.uint8), "hwc")
    assert hwc.shape == (600, 1024, 3) and hwc.max() <= 255


def test_encoder_input_resizes_longest_side():
    img = np.zeros((300, 200), np.float32)
    img[:, 100:] = 1.0
    x = encoder_input(img, "hwc")
    assert x.shape == (1024, 683, 3)
    assert (x[:, :300] == 0).all() and (x[:, -300:] == 255).all()
    with pytest.raises(InputError, match="layout"):
        encoder_input(img, "chw")
    with pytest.raises(InputError, match="image"):
        encoder_input(np.zeros((4, 4, 2)))


# -- errors ---------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("kwargs", "pattern"),
    [
        ({"drop_input": "point_labels"}, r"missing input 'point_labels'.*the file has inputs"),
        ({"drop_input": "orig_im_size"}, r"missing input 'orig_im_size'"),
        ({"drop_output": "low_res_masks"}, r"missing output 'low_res_masks'"),
        ({"drop_output": "iou_predictions"}, r"missing output 'iou_predictions'"),
        (
            {"embed_hw": 32},
            r"'image_embeddings' has shape \[1,256,32,32\], expected "
            r"\[1,256,64,64\]",
        ),
    ],
)
def test_wrong_decoder_named(sc, kwargs, pattern):
    with pytest.raises(InputError, match=pattern) as e:
        load_sam_models(make_encoder(), make_decoder(sc.shades, **kwargs))
    msg = str(e.value)
    assert "\n" not in msg and msg.startswith("decoder:")
    assert "expected inputs image_embeddings [1,256,64,64], point_coords [1,N,2]" in msg or (
        "expected outputs iou_predictions" in msg
    )


def test_wrong_encoder_named(sc):
    dec = make_decoder(sc.shades)
    with pytest.raises(
        InputError,
        match=r"encoder:.*expected input input_image.*the file has "
        r"inputs input_image \[1,3,1024,1024\] and outputs "
        r"features",
    ):
        load_sam_models(make_encoder(output_name="features"), dec)
    with pytest.raises(InputError, match=r"encoder:.*inputs image \[1,3,1024,1024\]"):
        load_sam_models(make_encoder(input_name="image"), dec)
    # swapped files: each message says what the file has
    with pytest.raises(InputError, match=r"encoder:.*the file has inputs image_embeddings"):
        load_sam_models(dec, make_encoder())
    with pytest.raises(InputError, match=r"decoder:.*missing input 'image_embeddings'"):
        load_sam_models(make_encoder(), make_encoder())


def test_sam2_export_recognised(sc):
    import onnx

    m = make_decoder(sc.shades)
    m.graph.input[0].name = "image_embed"
    for node in m.graph.node:
        node.input[:] = ["image_embed" if i == "image_embeddings" else i for i in node.input]
    onnx.checker.check_model(m)
    with pytest.raises(InputError, match="SAM 2 export"):
        load_sam_models(make_encoder(), m)


def test_missing_and_unreadable_files(tmp_path, model_files):
    enc, dec = model_files
    with pytest.raises(InputError, match=r"encoder: ONNX file .*nope.onnx' does not exist"):
        load_sam_models(tmp_path / "nope.onnx", dec)
    bad = tmp_path / "bad.onnx"
    bad.write_bytes(b"not an onnx file")
    with pytest.raises(InputError, match=r"decoder: onnxruntime cannot load '.*bad.onnx'"):
        load_sam_models(enc, bad)
    with pytest.raises(InputError, match=r"decoder: expected a path"):
        load_sam_models(enc, 3.5)
    with pytest.raises(InputError, match=r"encoder=E.onnx and decoder=D.onnx"):
        segment_sam(np.ones((8, 8), np.float32))


def test_missing_onnxruntime(monkeypatch, model_files):
    monkeypatch.setitem(sys.modules, "onnxruntime", None)
    one_line = r"^method: the 'sam' segmenter needs onnxruntime: pip install 'texsketch\[sam\]'$"
    with pytest.raises(InputError, match=one_line):
        segment_sam(
            np.ones((8, 8), np.float32), encoder=model_files[0], decoder=model_files[1]
        )


@pytest.mark.parametrize(
    ("settings", "pattern"),
    [
        ({"preset": "anime"}, r"preset: unknown SAM preset 'anime'; valid: sam, drawings"),
        ({"points_per_sid": 8}, r"points_per_sid: unknown SAM setting"),
        ({"pred_iou_thresh": 1.5}, r"pred_iou_thresh: must be in \[0, 1\]"),
        ({"points_per_side": 0}, r"points_per_side: must be in \[1, 256\], got 0"),
        ({"points_per_side": 100_000}, r"points_per_side: must be in \[1, 256\]"),
        ({"points_per_batch": 2.5}, r"points_per_batch: expected an integer, got 2.5"),
        ({"stability_score_offset": -1}, r"stability_score_offset: must be in \[0, 64\]"),
        ({"min_mask_region_area": -3}, r"min_mask_region_area: must be in \[0, 16777216\]"),
        ({"crop_n_layers": 9}, r"crop_n_layers: must be in \[0, 4\], got 9"),
        ({"mask_threshold": float("nan")}, r"mask_threshold: expected a finite number"),
        ({"point_grids": [[(0.5, 0.5)]]}, r"give exactly one of points_per_side"),
        ({"points_per_side": None, "point_grids": [[(0.5, 1.5)]]}, r"point_grids: each grid"),
        (
            {"points_per_side": 2, "crop_n_layers": 1, "crop_n_points_downscale_factor": 4},
            r"crop_n_points_downscale_factor: leaves no grid point",
        ),
    ],
)
def test_bad_settings(settings, pattern):
    # settings are checked before any model is loaded
    with pytest.raises(InputError, match=pattern):
        segment_sam(np.ones((8, 8), np.float32), **settings)


def test_presets_documented():
    assert set(PRESETS) == {"sam", "drawings"}
    assert SamConfig.from_preset("sam") == SamConfig()
    d = SamConfig.from_preset("drawings")
    assert d.pred_iou_thresh < SamConfig().pred_iou_thresh
    assert d.stability_score_thresh < SamConfig().stability_score_thresh
    assert d.mask_close_radius > 0 and d.mask_open_radius > 0


# -- through segment() ----------------------------------------------------------------------


def test_segment_method_sam(sc, model_files, monkeypatch):
    pytest.importorskip("texsketch.io")
    import texsketch.segmentation as seg

    # the tiny decoder keys on exact gray levels, so bypass the bilateral filter
    monkeypatch.setattr(seg, "preprocess", lambda img, **kw: np.asarray(img, np.float32))
    enc, dec = model_files
    regions = seg.segment(sc.image, method="sam", encoder=enc, decoder=dec, **FEW)
    assert len(regions) == 3
    assert not any(r.touches_border for r in regions.regions)
    assert regions.method == "sam" and regions.params["points_per_side"] is None
