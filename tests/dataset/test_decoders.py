"""16-bit label maps through a real ``webdataset`` pipeline, 8-bit masks, shuffled shards."""

from __future__ import annotations

import gc
import hashlib

import numpy as np
import pytest
from PIL import Image

from texsketch.dataset import decoders, generate, read_webdataset
from texsketch.io import save_image

pq = pytest.importorskip("pyarrow.parquet")
wds = pytest.importorskip("webdataset")

#: webdataset 1.0 leaves its tar file handles to the garbage collector.
pytestmark = [pytest.mark.filterwarnings("ignore::ResourceWarning"),
              pytest.mark.filterwarnings("ignore::pytest.PytestUnraisableExceptionWarning")]


def _grid(cells=20, pitch=11):
    """A sketch of cells × cells closed squares: more than 255 regions."""
    n = cells * pitch + 1
    img = np.ones((n, n), np.float32)
    img[::pitch, :] = 0.0
    img[:, ::pitch] = 0.0
    return img


def _read(path):
    with Image.open(path) as im:
        return np.asarray(im)


def _samples(out, *handlers):
    shards = sorted(str(p) for p in (out / "shards").rglob("shard-*.tar"))
    out = list(wds.WebDataset(shards, shardshuffle=False, empty_check=False)
               .decode(*handlers))
    gc.collect()  # close the leaked handles inside the test that made them
    return out


@pytest.fixture(scope="module")
def grid(client1, tmp_path_factory):
    base = tmp_path_factory.mktemp("grid")
    save_image(base / "grid.png", _grid())
    s = generate([base / "grid.png"], base / "out", client=client1, progress=False,
                 format="webdataset", seed=1)
    return base, s


def test_mask_handler_keeps_labels_above_255(grid):
    base, s = grid
    out = base / "out"
    assert s.done == 1
    (row,) = pq.read_table(out / "manifest.parquet").to_pylist()
    labels = _read(out / row["labels_path"])
    assert labels.dtype == np.uint16 and labels.max() > 300 and row["mask_bits"] == 16
    (sample,) = _samples(out, decoders.mask_handler, "rgb")
    assert sample["mask.png"].dtype == np.uint16
    np.testing.assert_array_equal(sample["mask.png"], labels)
    assert sample["color.png"].shape[-1] == 3  # the other members still go to "rgb"
    # what the issue reproduced: the built-in decoders flatten it to 8 bits
    (plain,) = _samples(out, "l8")
    assert plain["mask.png"].max() <= 255 and not np.array_equal(plain["mask.png"], labels)


def test_mask_bits_auto_writes_8_bit_masks_that_any_decoder_reads(sketch_dir, client1,
                                                                  tmp_path):
    out = tmp_path / "auto"
    generate([sketch_dir], out, client=client1, progress=False, format="webdataset",
             size=64, mask_bits="auto", seed=1)
    rows = pq.read_table(out / "manifest.parquet").to_pylist()
    assert rows and {r["mask_bits"] for r in rows} == {8}
    by_id = {r["output_id"]: r for r in rows}
    for sample in _samples(out, "l8"):
        labels = _read(out / by_id[sample["__key__"]]["labels_path"])
        assert labels.dtype == np.uint8
        np.testing.assert_array_equal(sample["mask.png"], labels)
        np.testing.assert_array_equal(decoders.mask_handler("mask.png", (
            out / by_id[sample["__key__"]]["labels_path"]).read_bytes()), labels)


def test_shuffle_buffer_spreads_a_sketchs_outputs_deterministically(sketch_dir, client1,
                                                                   tmp_path):
    run = dict(client=client1, progress=False, format="webdataset", size=48, seed=4,
               styles="base,cel", variants=2, shard_size=100, shuffle_buffer=8)
    generate([sketch_dir], tmp_path / "a", **run)
    generate([sketch_dir], tmp_path / "b", **run)
    shard = tmp_path / "a" / "shards" / "shard-000000.tar"
    digest = lambda p: hashlib.sha256(p.read_bytes()).hexdigest()  # noqa: E731
    assert digest(shard) == digest(tmp_path / "b" / "shards" / "shard-000000.tar")
    keys = [s["__key__"] for s in _samples(tmp_path / "a")]
    manifest = [r["output_id"] for r in pq.read_table(tmp_path / "a" / "manifest.parquet")
                .to_pylist()]
    assert sorted(keys) == sorted(manifest) and keys != manifest
    inputs = [k.split("/")[1] for k in keys]
    runs = sum(a != b for a, b in zip(inputs, inputs[1:], strict=False)) + 1
    assert runs > 3  # not three blocks of one sketch each


def test_read_webdataset_decodes_masks_and_rows(grid):
    base, _ = grid
    (sample,) = list(read_webdataset(base / "out"))
    gc.collect()
    assert sample["mask.png"].dtype == np.uint16 and sample["mask.png"].max() > 255
    assert sample["json"]["output_id"] == sample["__key__"]
