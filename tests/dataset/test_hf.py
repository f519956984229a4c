"""``generate(format="hf")``: Parquet shards loaded by the real Hugging Face ``datasets``."""

from __future__ import annotations

import hashlib
import io

import numpy as np
import pytest
from PIL import Image

from texsketch.dataset import generate, pair_sheet, read_hf, read_webdataset
from texsketch.errors import InputError

pq = pytest.importorskip("pyarrow.parquet")
datasets = pytest.importorskip("datasets")
yaml = pytest.importorskip("yaml")

RUN = dict(styles="base", variants=2, size=48, fit="pad", seed=2, progress=False,
           format="hf", shard_size=3, splits="train=0.5,test=0.5", aug_rotate=4.0,
           aug_gaps=3, license="cc-by-4.0")


@pytest.fixture(scope="module")
def hf(sketch_dir, client1, tmp_path_factory):
    base = tmp_path_factory.mktemp("hf")
    src = base / "src"
    src.mkdir()
    for name in ("house", "cat_face", "fish"):
        (src / f"{name}.png").write_bytes((sketch_dir / f"{name}.png").read_bytes())
    s = generate([src], base / "out", client=client1, **RUN)
    return base, s


def _digest(root):
    return {p.relative_to(root).as_posix(): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(root.rglob("*")) if p.is_file()}


def test_shards_are_named_per_split_and_hold_every_row(hf):
    base, s = hf
    out = base / "out"
    assert (s.done, s.outputs) == (3, 6)
    manifest = pq.read_table(out / "manifest.parquet").to_pylist()
    want = {}
    for r in manifest:
        want.setdefault(r["split"], set()).add(r["output_id"])
    files = sorted(p.name for p in (out / "hf" / "data").glob("*.parquet"))
    for split, ids in want.items():
        n = -(-len(ids) // RUN["shard_size"])
        mine = [f for f in files if f.startswith(f"{split}-")]
        assert mine == [f"{split}-{i:05d}-of-{n:05d}.parquet" for i in range(n)]
        got = set()
        for f in mine:
            t = pq.read_table(out / "hf" / "data" / f)
            assert t.num_rows <= RUN["shard_size"]
            got |= set(t.column("output_id").to_pylist())
            assert t.schema.field("sketch").type.names == ["bytes", "path"]
            assert b"huggingface" in t.schema.metadata
        assert got == ids


def test_load_dataset_parquet_decodes_images_and_16_bit_masks(hf, tmp_path):
    base, _ = hf
    out = base / "out"
    ds = datasets.load_dataset("parquet", data_dir=str(out / "hf"),
                               cache_dir=str(tmp_path / "cache"))
    manifest = {r["output_id"]: r for r in pq.read_table(out / "manifest.parquet").to_pylist()}
    assert sorted(ds) == sorted({r["split"] for r in manifest.values()})
    assert sum(len(ds[s]) for s in ds) == len(manifest)
    feats = ds[next(iter(ds))].features
    assert isinstance(feats["sketch"], datasets.Image) and isinstance(feats["mask"],
                                                                       datasets.Image)
    assert isinstance(feats["input"], datasets.Image) and "augment" in feats
    for split in ds:
        for row in ds[split]:
            m = manifest[row["output_id"]]
            assert m["split"] == split
            assert row["sketch"].size == (48, 48)
            with Image.open(out / m["color_path"]) as ref:
                np.testing.assert_array_equal(np.asarray(row["color"]), np.asarray(ref))
            with Image.open(out / m["labels_path"]) as ref:
                labels = np.asarray(ref)
            mask = np.asarray(row["mask"])
            assert labels.dtype == np.uint16
            np.testing.assert_array_equal(mask.astype(np.int64), labels.astype(np.int64))
            assert mask.dtype in (np.uint16, np.int32)  # 16-bit labels, not 8-bit gray
            assert row["augment"] == m["augment"] and row["plan"] == m["plan"]


def test_card_yaml_lists_features_splits_licence_and_the_call(hf, tmp_path):
    base, _ = hf
    text = (base / "out" / "hf" / "README.md").read_text()
    head = yaml.safe_load(text.split("---")[1])
    assert head["license"] == "cc-by-4.0"
    names = [f["name"] for f in head["dataset_info"]["features"]]
    assert names[:2] == ["output_id", "input_id"] and {"sketch", "color", "mask", "input"} <= \
        set(names)
    splits = {s["name"]: s["num_examples"] for s in head["dataset_info"]["splits"]}
    manifest = pq.read_table(base / "out" / "manifest.parquet").to_pylist()
    assert splits == {s: sum(r["split"] == s for r in manifest) for s in splits}
    assert "generate([" in text and "fit='pad'" in text and "aug_rotate=4.0" in text
    # the Hub's own reading of the card: configs with data files per split
    ds = datasets.load_dataset(str(base / "out" / "hf"), cache_dir=str(tmp_path / "c2"))
    assert {s: len(ds[s]) for s in ds} == splits


def test_rerun_rewrites_identical_shards_and_drops_stale_ones(hf, client1):
    base, _ = hf
    out = base / "out"
    before = _digest(out / "hf")
    s = generate([base / "src"], out, client=client1, **RUN)
    assert s.skipped == 3 and _digest(out / "hf") == before
    s = generate([base / "src"], out, client=client1, **{**RUN, "splits": "none"})
    files = sorted(p.name for p in (out / "hf" / "data").glob("*.parquet"))
    assert files == ["train-00000-of-00002.parquet", "train-00001-of-00002.parquet"]
    t = pq.read_table(out / "hf" / "data" / files[0])
    img = t.column("color")[0].as_py()
    with Image.open(io.BytesIO(img["bytes"])) as im:
        assert im.size == (48, 48) and img["path"].startswith("color/base/")


def test_read_hf_and_its_errors(hf, tmp_path):
    base, _ = hf
    ds = read_hf(base / "out", cache_dir=str(tmp_path / "c3"))
    assert sum(len(ds[s]) for s in ds) == 6
    sheet = pair_sheet(ds["train"], n=2, tile=32)
    assert sheet.shape[1] == 4 * 32 + 5 * 6  # sketch, model input, colored, mask
    with pytest.raises(InputError, match="no Hugging Face export"):
        read_hf(tmp_path)
    with pytest.raises(InputError, match="no WebDataset shards"):
        next(read_webdataset(base / "out"))
