"""Training essentials of ``generate``: fixed sizes, hash splits, recorded augmentations."""

from __future__ import annotations

import hashlib
import json
import math

import cv2
import numpy as np
import pytest
from PIL import Image

from texsketch.cli import build_parser, main
from texsketch.dataset import (
    ALIGNED_AUGMENTS,
    INPUT_AUGMENTS,
    DatasetSettings,
    augment_sketch,
    degrade_input,
    fit_sketch,
    generate,
    parse_splits,
    split_of,
)
from texsketch.dataset._augment import affine, dropout, gaps, jpeg, line_width, wobble
from texsketch.errors import InputError

pq = pytest.importorskip("pyarrow.parquet")

N = 64


def _read(path, mode=None):
    with Image.open(path) as im:
        return np.asarray(im.convert(mode) if mode else im)


def _bar(h=30, w=60):
    img = np.ones((h, w), np.float32)
    img[h // 3: 2 * h // 3, 5: w - 5] = 0.0
    return img


# --- fit ------------------------------------------------------------------------------

def test_fit_pad_centres_on_paper_white():
    out = fit_sketch(_bar(), 40, "pad")
    assert out.shape == (40, 40) and out.dtype == np.float32
    # 60x30 -> 40x20, centred: rows 10..29 hold the image, the rest is paper
    assert (out[:10] == 1.0).all() and (out[30:] == 1.0).all()
    ref = cv2.resize(_bar(), (40, 20), interpolation=cv2.INTER_AREA)
    np.testing.assert_array_equal(out[10:30], np.clip(ref, 0, 1))


def test_fit_crop_keeps_the_centre_and_resize_stretches():
    img = np.ones((20, 80), np.float32)
    img[:, 38:42] = 0.0  # a vertical line in the middle: survives the centre crop
    img[:, :4] = 0.0  # one at the left edge: cropped away
    crop = fit_sketch(img, 20, "crop")
    assert crop.shape == (20, 20)
    np.testing.assert_array_equal(crop, img[:, 30:50])
    stretched = fit_sketch(img, 40, "resize")
    assert stretched.shape == (40, 40)
    assert stretched[:, :2].max() < 0.5  # the left line is kept, squeezed
    assert fit_sketch(img, 40, "long").shape == (10, 40)
    with pytest.raises(InputError, match="fit: unknown 'fill'"):
        fit_sketch(img, 40, "fill")


# --- splits ---------------------------------------------------------------------------

def test_splits_are_a_stable_function_of_the_key():
    table = parse_splits("train=0.8,val=0.1,test=0.1")
    keys = [f"cat/{i}" for i in range(2000)]
    first = {k: split_of(k, table) for k in keys}
    # an independent reference: the documented hash, by hand
    for k in keys[:50]:
        u = int(hashlib.sha256(k.encode()).hexdigest()[:16], 16) / 2 ** 64
        assert first[k] == ("train" if u < 0.8 else "val" if u < 0.9 else "test")
    more = keys + [f"dog/{i}" for i in range(2000)]  # adding inputs moves nothing
    assert all(split_of(k, table) == first[k] for k in more if k in first)
    counts = {s: sum(v == s for v in first.values()) / len(keys) for s, _ in table}
    assert abs(counts["train"] - 0.8) < 0.03 and abs(counts["val"] - 0.1) < 0.02


@pytest.mark.parametrize(("text", "match"), [
    ("train=0.9,val=0.2", "sum to 1.1"), ("train", "expected name=fraction"),
    ("train=0.5,train=0.5", "given twice"), ("train=x,val=1", "expected a fraction"),
    ("1a=1", "not a split name"), ("train=1.5,val=-0.5", r"must be in \(0, 1\]"),
])
def test_bad_splits_are_one_line(text, match):
    with pytest.raises(InputError, match=match):
        DatasetSettings(splits=text)


# --- augmentations --------------------------------------------------------------------

def _line(n=64, width=2):
    img = np.ones((n, n), np.float32)
    img[8:n - 8, n // 2 - width // 2: n // 2 - width // 2 + width] = 0.0
    return img


def test_line_width_changes_the_stroke_width_by_delta():
    img = _line(width=3)
    ink = lambda a: int((a[32] < 0.5).sum())  # noqa: E731 - width of row 32
    assert ink(line_width(img, 2.0)) == 5 and ink(line_width(img, 4.0)) == 7
    assert ink(line_width(img, -2.0)) == 1
    half = line_width(img, 1.0)  # fractional: the neighbours half inked
    assert ink(half) == 3 and math.isclose(float(half[32, 30]), 0.5, abs_tol=1e-6)


def test_affine_moves_a_point_as_the_matrix_says():
    img = np.ones((65, 65), np.float32)
    img[32, 52] = 0.0  # 20 px right of the centre (32, 32)
    out = affine(img, 90.0, 1.0, 0.0)  # counter-clockwise: the dot goes up
    y, x = np.unravel_index(np.argmin(out), out.shape)
    assert (y, x) == (12, 32)
    out = affine(img, 0.0, 1.5, 0.0)
    assert np.unravel_index(np.argmin(out), out.shape) == (32, 62)


def test_wobble_displaces_by_at_most_the_amplitude():
    img = np.ones((96, 96), np.float32)
    pts = [(20, 20), (48, 70), (75, 30)]
    for y, x in pts:
        img[y - 1:y + 2, x - 1:x + 2] = 0.0
    out = wobble(img, 4.0, np.random.default_rng(1))
    lab_n, lab = cv2.connectedComponents((out < 0.7).astype(np.uint8))
    assert lab_n - 1 == 3
    moved = []
    for i in range(1, lab_n):
        cy, cx = np.argwhere(lab == i).mean(axis=0)
        moved.append(min(math.hypot(cy - y, cx - x) for y, x in pts))
    assert max(moved) <= 4.0 + 0.5 and max(moved) > 0.5


def test_dropout_and_gaps_only_remove_ink():
    img = _line(128, 3)
    rng = np.random.default_rng(0)
    d = dropout(img, 0.5, rng)
    assert (d >= img).all()
    frac = (d < 0.5).sum() / (img < 0.5).sum()
    assert 0.2 < frac < 0.8  # about half the pieces are gone
    g = gaps(img, 5, np.random.default_rng(2))
    assert (g >= img - 1e-6).all()
    n_pieces = cv2.connectedComponents((g < 0.5).astype(np.uint8))[0] - 1
    assert 2 <= n_pieces <= 6  # cut in places (two gaps may overlap or hit an end)
    assert dropout(img, 0.0, rng) is img and gaps(img, 0, rng) is img


def test_jpeg_roundtrip_matches_opencv():
    img = _line(64, 2)
    q = np.clip(np.rint(img * 255), 0, 255).astype(np.uint8)
    ref = cv2.imdecode(cv2.imencode(".jpg", q, [cv2.IMWRITE_JPEG_QUALITY, 30])[1], 0) / 255.0
    np.testing.assert_allclose(jpeg(img, 30), ref, atol=1e-7)


def test_augmentations_are_deterministic_recorded_and_independent():
    img = _line(64, 3)
    every = DatasetSettings(**{**{n: 0.1 for n in ALIGNED_AUGMENTS + INPUT_AUGMENTS},
                               "aug_gaps": 3, "aug_jpeg": 50})
    a, ra = augment_sketch(img, every, 7)
    b, rb = augment_sketch(img, every, 7)
    assert ra == rb and (a == b).all() and sorted(ra) == [
        "line_width", "rotate", "scale", "shear", "wobble"]
    c, rc = degrade_input(a, every, 7)
    assert sorted(rc) == ["blur", "dropout", "gaps", "jpeg", "noise"] and 50 <= rc["jpeg"] <= 95
    # one augmentation's draw does not depend on which others are on
    only = DatasetSettings(aug_rotate=0.1)
    assert augment_sketch(img, only, 7)[1]["rotate"] == ra["rotate"]
    assert augment_sketch(img, DatasetSettings(), 7) == (img, {})
    assert augment_sketch(img, every, 8)[1] != ra


# --- generate -------------------------------------------------------------------------

AUG = dict(aug_line_width=1.0, aug_rotate=6.0, aug_scale=0.05, aug_dropout=0.2, aug_gaps=4,
           aug_noise=0.04, aug_blur=0.8, aug_jpeg=50)
RUN = dict(styles="base,cel", variants=2, size=N, fit="pad", seed=3, progress=False,
           splits="train=0.5,val=0.5", format="webdataset", shard_size=3, **AUG)


@pytest.fixture(scope="module")
def fitted(sketch_dir, client1, tmp_path_factory):
    base = tmp_path_factory.mktemp("fitted")
    src = base / "src"
    src.mkdir()
    for name in ("house", "fish"):
        (src / f"{name}.png").write_bytes((sketch_dir / f"{name}.png").read_bytes())
    wide = _read(sketch_dir / "cat_face.png")
    Image.fromarray(np.hstack([wide, np.full_like(wide, 255)])).save(src / "wide.png")
    s = generate([src], base / "out", client=client1, **RUN)
    return base, s


def test_every_output_has_the_fitted_size(fitted):
    base, s = fitted
    assert (s.done, s.failed, s.outputs) == (3, 0, 12)
    rows = pq.read_table(base / "out" / "manifest.parquet").to_pylist()
    for r in rows:
        assert (r["width"], r["height"]) == (N, N)
        for kind in ("sketch", "labels", "color", "flat", "input"):
            assert _read(base / "out" / r[f"{kind}_path"]).shape[:2] == (N, N), kind
    wide = next(r for r in rows if r["input_id"].endswith("wide"))
    sketch = _read(base / "out" / wide["sketch_path"])
    # the 2:1 input fills the middle half (rows 16..47); above and below is paper
    assert sketch[:12].min() >= 250 and sketch[52:].min() >= 250


def test_splits_column_and_shards_per_split(fitted):
    base, _ = fitted
    out = base / "out"
    rows = pq.read_table(out / "manifest.parquet").to_pylist()
    table = parse_splits(RUN["splits"])
    by_input = {}
    for r in rows:
        assert r["split"] == split_of(r["input_key"], table)
        by_input.setdefault(r["input_id"], set()).add(r["split"])
    assert all(len(v) == 1 for v in by_input.values())  # every variant and style together
    for split in {r["split"] for r in rows}:
        names = []
        for shard in sorted((out / "shards" / split).glob("shard-*.tar")):
            import tarfile
            with tarfile.open(shard) as tar:
                names += [m.name for m in tar.getmembers() if m.name.endswith(".json")]
                for m in tar.getmembers():
                    if m.name.endswith(".json"):
                        meta = json.loads(tar.extractfile(m).read())
                        assert meta["split"] == split and isinstance(meta["augment"], dict)
        want = sorted(f"{r['output_id']}.json" for r in rows if r["split"] == split)
        assert sorted(names) == want
    assert not list((out / "shards").glob("shard-*.tar"))


def test_augmentations_are_recorded_and_the_pair_stays_aligned(fitted):
    base, _ = fitted
    out = base / "out"
    rows = pq.read_table(out / "manifest.parquet").to_pylist()
    for r in rows:
        aug = json.loads(r["augment"])
        assert set(aug) == {"line_width", "rotate", "scale", "shear", "dropout", "gaps",
                            "noise", "blur", "jpeg"}
        assert abs(aug["rotate"]) <= 6.0 and 50 <= aug["jpeg"] <= 95
    by_id = {r["output_id"]: r for r in rows}
    r0, r1 = by_id["house/base/v0"], by_id["house/base/v1"]
    assert r0["sketch_path"] != r1["sketch_path"] and r0["augment"] != r1["augment"]
    c0 = by_id["house/cel/v0"]
    assert c0["sketch_path"] == r0["sketch_path"] and c0["augment"] == r0["augment"]
    assert c0["input_path"] == r0["input_path"]
    # aligned: the colored output's lines lie on the augmented sketch's lines
    sketch = _read(out / r0["sketch_path"]).astype(np.float32) / 255
    color = _read(out / r0["color_path"], "L").astype(np.float32) / 255
    ink = sketch < 0.6
    away = ~cv2.dilate(ink.astype(np.uint8), np.ones((5, 5))).astype(bool)
    assert color[ink].mean() < 0.45 and color[away].mean() > 0.5
    # model input only: the degraded input differs from the sketch, lines removed or blurred
    inp = _read(out / r0["input_path"]).astype(np.float32) / 255
    assert np.abs(inp - sketch).mean() > 0.005


def test_rerun_is_skipped_and_byte_identical(fitted, client1):
    base, _ = fitted
    out = base / "out"
    before = {p.relative_to(out): p.read_bytes() for p in out.rglob("*.png")}
    s = generate([base / "src"], out, client=client1, **RUN)
    assert (s.skipped, s.done) == (3, 0)
    # other splits: only the split column and the shards change, no image is redone
    s = generate([base / "src"], out, client=client1, **{**RUN, "splits": "a=0.2,b=0.8"})
    assert (s.skipped, s.done) == (3, 0)
    assert {p.relative_to(out): p.read_bytes() for p in out.rglob("*.png")} == before
    assert not (out / "shards" / "train").exists()
    assert {r["split"] for r in pq.read_table(out / "manifest.parquet").to_pylist()} <= {"a", "b"}


def test_fit_needs_a_size_and_bad_values_are_one_line(sketch_dir, client1, tmp_path):
    with pytest.raises(InputError, match="fit: 'pad' needs a size"):
        generate([sketch_dir], tmp_path / "x", fit="pad", client=client1, progress=False)
    with pytest.raises(InputError, match=r"aug_rotate: must be in \[0, 45\]"):
        generate([sketch_dir], tmp_path / "x", aug_rotate=90, client=client1, progress=False)


def test_cli_dataset_flags_errors_are_one_line(capsys, tmp_path):
    assert main(["generate", str(tmp_path), "-o", str(tmp_path / "o"),
                 "--splits", "train=0.9,val=0.2"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "splits: fractions sum to 1.1" in err[0]
    assert main(["generate", str(tmp_path), "-o", str(tmp_path / "o"),
                 "--aug-jpeg", "120"]) == 2
    assert "--aug-jpeg: must be in [0, 95], got 120" in capsys.readouterr().err


def test_subset_seed_keeps_the_subset_when_the_seed_changes(sketch_dir, client1, tmp_path):
    run = dict(client=client1, progress=False, size=48, limit=1, shuffle=True, subset_seed=9)
    chosen = set()
    for seed in (0, 1, 2):
        generate([sketch_dir], tmp_path / f"s{seed}", seed=seed, **run)
        rows = pq.read_table(tmp_path / f"s{seed}" / "manifest.parquet").to_pylist()
        chosen.add(rows[0]["input_id"] if rows else None)
    assert len(chosen) == 1


def test_rate_counts_only_work_done(fitted, client1):
    base, first = fitted
    assert first.made == first.outputs == 12
    again = generate([base / "src"], base / "out", client=client1, **RUN)
    assert again.made == 0 and again.line().endswith("0.00 outputs/s)")


def test_the_cluster_directive_example_parses():
    args = build_parser().parse_args(["generate", "x", "-o", "y", "--cluster", "slurm",
                                      "--cluster-directive=--gres=tmp:10G"])
    assert args.cluster_directive == ["--gres=tmp:10G"]


def test_a_folder_named_like_an_image_is_a_recorded_failure(sketch_dir, client1, tmp_path):
    src = tmp_path / "src"
    (src / "dir.png").mkdir(parents=True)
    (src / "house.png").write_bytes((sketch_dir / "house.png").read_bytes())
    s = generate([src], tmp_path / "out", client=client1, progress=False, size=48)
    assert (s.done, s.failed) == (1, 1)
    (fail,) = [json.loads(x) for x in (tmp_path / "out" / "failures.jsonl").read_text()
               .splitlines()]
    assert fail["source"].endswith("dir.png") and "director" in fail["error"].lower()
