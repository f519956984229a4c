"""``generate()`` on Dask: determinism across worker counts, resume, failures, outputs."""

from __future__ import annotations

import hashlib
import json
import re
import shutil

import numpy as np
import pytest
from PIL import Image

from texsketch.dataset import TIMING_COLUMNS, generate
from texsketch.errors import InputError

from .conftest import SIZE

pq = pytest.importorskip("pyarrow.parquet")

RUN = dict(styles="base,cel", variants=2, size=SIZE, style_jitter=1.0, seed=5,
           save_fields=True, format="webdataset", shard_size=5, progress=False)


def tree_digest(root) -> dict:
    """relative path → sha256 of every file, parquet files by content minus timings."""
    out = {}
    for p in sorted(root.rglob("*")):
        if not p.is_file():
            continue
        rel = p.relative_to(root).as_posix()
        if p.suffix == ".parquet":
            out[rel] = manifest_rows(p)
        else:
            out[rel] = hashlib.sha256(p.read_bytes()).hexdigest()
    return out


def manifest_rows(path) -> list:
    rows = pq.read_table(path).to_pylist()
    for r in rows:
        for c in TIMING_COLUMNS:
            assert r.pop(c) >= 0
    return sorted(rows, key=lambda r: r["output_id"])


@pytest.fixture(scope="module")
def runs(sketch_dir, client1, client2, tmp_path_factory):
    base = tmp_path_factory.mktemp("gen")
    one = generate([sketch_dir], base / "one", client=client1, **RUN)
    two = generate([sketch_dir], base / "two", client=client2, **RUN)
    return base, one, two


def test_one_and_two_workers_write_identical_datasets(runs):
    base, one, two = runs
    assert (one.done, one.failed, one.outputs) == (3, 2, 12)
    assert (two.done, two.failed, two.outputs) == (3, 2, 12)
    a, b = tree_digest(base / "one"), tree_digest(base / "two")
    assert sorted(a) == sorted(b)
    assert a == b
    assert len(a["manifest.parquet"]) == 12


def test_manifest_records_files_params_and_provenance(runs):
    base, _, _ = runs
    root = base / "one"
    rows = manifest_rows(root / "manifest.parquet")
    from texsketch.seeds import derive_seed
    from texsketch.styles import Style

    for r in rows:
        for kind in ("sketch", "labels", "color", "flat", "fields"):
            data = (root / r[f"{kind}_path"]).read_bytes()
            assert hashlib.sha256(data).hexdigest() == r[f"sha256_{kind}"]
        assert r["seed"] == derive_seed(5, r["input_key"], r["style"], r["variant"])
        assert r["output_id"] == f"{r['input_id']}/{r['style']}/v{r['variant']}"
        plan = json.loads(r["plan"])
        assert len(plan["colors"]) == r["n_regions"] > 0
        Style().replace(**{k[6:]: tuple(v) if isinstance(v, list) else v
                           for k, v in r.items() if k.startswith("param_")})  # all, valid
        assert r["texsketch_version"]
    labels = np.asarray(Image.open(root / rows[0]["labels_path"]))
    assert labels.dtype == np.uint16 and labels.shape == (SIZE, SIZE)
    sketch = np.asarray(Image.open(root / rows[0]["sketch_path"]))
    assert sketch.dtype == np.uint8 and sketch.shape == (SIZE, SIZE)
    with np.load(root / rows[0]["fields_path"]) as z:
        assert z["shadow"].shape == (SIZE, SIZE) and "labels" in z


def test_variants_differ_visibly(runs):
    base, _, _ = runs
    rows = manifest_rows(base / "one" / "manifest.parquet")
    for key in {(r["input_id"], r["style"]) for r in rows}:
        imgs = [np.asarray(Image.open(base / "one" / r["color_path"]), np.float32)
                for r in rows if (r["input_id"], r["style"]) == key]
        assert len(imgs) == 2
        assert np.abs(imgs[0] - imgs[1]).mean() > 6.0, key  # of 255
    params = {r["param_stroke_length"] for r in rows if r["style"] == "base"}
    assert len(params) == 6  # jittered per output


def test_bad_inputs_go_to_failures(runs):
    base, one, _ = runs
    lines = (base / "one" / "failures.jsonl").read_text().splitlines()
    fails = [json.loads(x) for x in lines]
    assert [f["id"] for f in fails] == [f"{f['key']}" for f in fails]
    by = {f["source"].rsplit("/", 1)[-1]: f["error"] for f in fails}
    assert set(by) == {"notes.png", "empty.png"}
    assert re.search(r"empty\.png: the file is empty", by["empty.png"])
    assert "notes.png: not an image" in by["notes.png"]
    assert one.exit_code == 0  # some inputs failed, not all
    assert not list((base / "one").rglob("*notes*"))  # nothing written for them


#: webdataset 1.0 leaves its tar file handles to the garbage collector.
WDS_LEAKS = [pytest.mark.filterwarnings("ignore::ResourceWarning"),
             pytest.mark.filterwarnings("ignore::pytest.PytestUnraisableExceptionWarning")]


def _collect():
    import gc

    gc.collect()  # close webdataset's leaked handles inside the test that made them


@WDS_LEAKS[0]
@WDS_LEAKS[1]
def test_webdataset_shards_read_back(runs):
    wds = pytest.importorskip("webdataset")
    base, _, _ = runs
    root = base / "one"
    shards = sorted(str(p) for p in (root / "shards").glob("shard-*.tar"))
    assert len(shards) == 3  # 12 samples, 5 per shard
    rows = {r["output_id"]: r for r in manifest_rows(root / "manifest.parquet")}
    seen = []
    for s in wds.WebDataset(shards, shardshuffle=False, empty_check=False):
        key = s["__key__"]
        seen.append(key)
        assert {"sketch.png", "color.png", "mask.png", "flat.png", "json"} <= set(s)
        meta = json.loads(s["json"])
        assert meta["output_id"] == key and meta["plan"]["colors"]
        assert s["color.png"] == (root / rows[key]["color_path"]).read_bytes()
        assert s["mask.png"] == (root / rows[key]["labels_path"]).read_bytes()
    order = [r["output_id"] for r in pq.read_table(root / "manifest.parquet").to_pylist()]
    assert seen == order == sorted(rows, key=lambda k: (rows[k]["input_id"], k))
    decoded = list(wds.WebDataset(shards[:1], shardshuffle=False).decode("rgb"))
    assert len(decoded) == 5 and decoded[0]["color.png"].shape == (SIZE, SIZE, 3)
    _collect()


@WDS_LEAKS[0]
@WDS_LEAKS[1]
def test_dataset_card_snippets_run(runs, monkeypatch):
    base, _, _ = runs
    root = base / "one"
    card = (root / "dataset_card.md").read_text()
    assert "| colored outputs | 12 |" in card and "| failed inputs (`failures.jsonl`) | 2 |" in card
    blocks = re.findall(r"```python\n(.*?)```", card, re.S)
    assert len(blocks) == 3
    monkeypatch.chdir(root)
    envs = []
    for code in blocks:
        envs.append({})
        exec(compile(code, "dataset_card.md", "exec"), envs[-1])  # noqa: S102 - the card's code
    assert len(envs[0]["manifest"]) == 12
    pairs, sketch, color = envs[1]["pairs"], envs[1]["sketch"], envs[1]["color"]
    assert len(pairs) == 12 and len(envs[1]["TexSketchPairs"](".", style="cel")) == 6
    assert sketch.shape == (1, SIZE, SIZE) and color.shape == (3, SIZE, SIZE)
    assert 0 <= color.min() and color.max() <= 1
    assert envs[2]["color"].shape == (SIZE, SIZE, 3) and envs[2]["meta"]["output_id"]
    envs.clear()
    _collect()


def test_rerun_skips_and_repairs(runs, client1, tmp_path):
    base, _, _ = runs
    root = tmp_path / "copy"
    shutil.copytree(base / "one", root)
    before = tree_digest(root)
    again = generate([_src(base)], root, client=client1, **RUN)
    assert (again.done, again.skipped, again.failed) == (0, 3, 2)
    assert tree_digest(root) == before
    # a damaged output is detected by its hash and regenerated, byte-identical
    rows = manifest_rows(root / "manifest.parquet")
    victim = root / rows[0]["color_path"]
    victim.write_bytes(b"damaged")
    (root / rows[-1]["flat_path"]).unlink()
    fixed = generate([_src(base)], root, client=client1, **RUN)
    assert (fixed.done, fixed.skipped) == (2, 1)
    assert tree_digest(root) == before


def _src(base):
    """The sketch folder the runs read (recorded as every row's source)."""
    from pathlib import Path

    return Path(manifest_rows(base / "one" / "manifest.parquet")[0]["source"]).parent


def test_exit_codes(sketch_dir, client1, tmp_path):
    bad = [sketch_dir / "notes.png", sketch_dir / "empty.png"]
    s = generate(bad, tmp_path / "bad", client=client1, progress=False, size=SIZE)
    assert (s.done, s.failed, s.exit_code) == (0, 2, 2)
    s = generate([sketch_dir / "house.png", *bad], tmp_path / "strict", client=client1,
                 progress=False, size=SIZE, strict=True)
    assert (s.done, s.failed, s.exit_code) == (1, 2, 2)


def test_option_errors_are_input_errors(sketch_dir, client1, tmp_path):
    kw = dict(client=client1, progress=False)
    with pytest.raises(InputError, match="unknown parameter 'no_such'"):
        generate([sketch_dir], tmp_path / "x", no_such=1, **kw)
    with pytest.raises(InputError, match="style 'nope'"):
        generate([sketch_dir], tmp_path / "x", styles="base,nope", **kw)
    with pytest.raises(InputError, match="variants"):
        generate([sketch_dir], tmp_path / "x", variants=0, **kw)
    with pytest.raises(InputError, match="style jitter"):
        generate([sketch_dir], tmp_path / "x", style_jitter=5.0, **kw)


def test_a_dataset_inside_its_input_folder_is_not_read_back(sketch_dir, client1, tmp_path):
    """``generate sketches/ -o sketches/data`` twice: the second run does not take the
    first run's sketches, labels and colored images as new inputs."""
    import shutil

    src = tmp_path / "in"
    src.mkdir()
    shutil.copy(sketch_dir / "house.png", src / "house.png")
    kw = dict(client=client1, progress=False, size=SIZE, log=lambda msg: None)
    first = generate([src], src / "data", **kw)
    again = generate([src], src / "data", **kw)
    assert (first.total, first.done) == (1, 1)
    assert (again.total, again.skipped, again.outputs) == (1, 1, 1)


def test_style_sampler_draws_per_input_styles_rebuilt_from_the_manifest(sketch_dir, client1,
                                                                       tmp_path):
    """generate(style_sampler=..., styles_per_input=N): each input its own sampled looks,
    every parameter in the manifest, and the row rebuilds the output exactly."""
    from texsketch import colorize
    from texsketch.dataset import style_from_row
    from texsketch.io import load_sketch

    kw = dict(client=client1, progress=False, size=SIZE, seed=9)
    s = generate([sketch_dir / "house.png", sketch_dir / "fish.png"], tmp_path / "s",
                 style_sampler="pencil,halftone", styles_per_input=3, **kw)
    assert (s.done, s.outputs) == (2, 6)
    rows = pq.read_table(tmp_path / "s" / "manifest.parquet").to_pylist()
    assert sorted({r["style"] for r in rows}) == ["sampled0", "sampled1", "sampled2"]
    styles = [style_from_row(r) for r in rows]
    # six different looks: no two rows share their parameters
    assert len({tuple(sorted(st.params.items(), key=str)).__repr__() for st in styles}) == 6
    by = {(r["input_key"].rsplit("/", 1)[-1], r["style"]): st
          for r, st in zip(rows, styles, strict=True)}
    assert by[("house", "sampled0")].hatch_strength > 0       # family pencil
    assert by[("house", "sampled1")].benday_strength > 0      # family halftone
    # the row rebuilds the output: saved sketch + style_from_row + the row's seed
    r = rows[0]
    sk = load_sketch(tmp_path / "s" / r["sketch_path"])
    again = colorize(sk, style=style_from_row(r), seed=r["seed"])
    saved = np.asarray(Image.open(tmp_path / "s" / r["color_path"]).convert("RGB"))
    assert np.array_equal(again.image, saved)
    # the same seed draws the same styles
    t = generate([sketch_dir / "house.png", sketch_dir / "fish.png"], tmp_path / "t",
                 style_sampler="pencil,halftone", styles_per_input=3, **kw)
    assert t.outputs == 6
    rows_t = pq.read_table(tmp_path / "t" / "manifest.parquet").to_pylist()
    assert [style_from_row(x) for x in rows_t] == styles
    with pytest.raises(InputError, match="style_sampler: unknown family 'oil'"):
        generate([sketch_dir], tmp_path / "x", style_sampler="pencil,oil", **kw)
