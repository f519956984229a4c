"""texsketch.others / ``texsketch others``: other methods' inputs prepared, outputs arranged.

The outputs of SketchDeco and ColorizeDiffusionXL are stood in for by files written the
way their code writes them (SketchDeco's ``local_stage.py``: ``{count:05}_{class}.png``
and ``..._composited.png`` per run; ColorizeDiffusionXL's ``logger.py``:
``{batch}_{index}.png`` in the order its loader globbed the sketches).
"""

import glob
import json
import os

import numpy as np
import pytest

from texsketch import InputError, colorize, load_sketch, samples
from texsketch.cli import main
from texsketch.io import save_image
from texsketch.metrics import load_output
from texsketch.others import collect, prepare


@pytest.fixture(scope="module")
def sketches(tmp_path_factory):
    """A wide fish (96 x 64) and a square tree: padding has to come off again."""
    root = tmp_path_factory.mktemp("sk")
    fish = load_sketch(samples.load("fish"), max_side=96)[16:80]
    save_image(root / "fish.png", (fish * 255).astype(np.uint8))
    save_image(root / "tree.png", samples.load("tree")[::8, ::8])
    return root


def test_sketchdeco_inputs_are_our_regions_and_colours(sketches, tmp_path):
    run = prepare("sketchdeco", sketches, tmp_path / "deco", seed=3, max_rois=2, tau=0.6)
    lines = run.read_text().splitlines()
    assert lines[-2:] == [
        f"python main.py --indir {tmp_path}/deco/inputs/{n} --outdir "
        f"{tmp_path}/deco/outputs/{n} --tau 0.6 --seed 3" for n in ("fish", "tree")]
    d = tmp_path / "deco" / "inputs" / "fish"
    assert sorted(p.name for p in d.iterdir()) == ["mask1.png", "mask2.png", "palette1.txt",
                                                   "palette2.txt", "sketch.png"]
    sk = load_output(d / "sketch.png")
    assert sk.shape == (512, 512, 3)
    assert (sk[:80] == 255).all() and (sk[-80:] == 255).all()  # 96 x 64 padded top and bottom
    res = colorize(sketches / "fish.png", seed=3)
    labels = np.asarray(res.regions.labels)
    area = {}
    for c in res.plan:
        area[c.hex.upper()] = area.get(c.hex.upper(), 0) + int((labels == c.region_id).sum())
    largest = sorted(area, key=lambda h: -area[h])[:2]
    for k, hexcode in enumerate(largest, start=1):
        assert (d / f"palette{k}.txt").read_text() == hexcode + "\n"
        mask = load_output(d / f"mask{k}.png")[..., 0]
        assert set(np.unique(mask)) <= {0, 255}
        # the mask covers that colour's regions: its share of the 96 px wide box
        assert abs((mask > 0).sum() / (512 / 96) ** 2 - area[hexcode]) < 0.1 * area[hexcode]
    manifest = json.loads((tmp_path / "deco" / "manifest.json").read_text())
    assert manifest["items"]["fish"] == {"box": [85, 0, 341, 512], "shape": [64, 96]}


def test_sketchdeco_outputs_arranged_cropped_and_missing_named(sketches, tmp_path):
    work = tmp_path / "deco"
    prepare("sketchdeco", sketches, work, max_rois=1)
    box = json.loads((work / "manifest.json").read_text())["items"]["fish"]["box"]
    y0, x0, h, w = box
    out = np.zeros((512, 512, 3), np.uint8)
    out[..., 2] = 255  # blue padding
    out[y0:y0 + h, x0:x0 + w] = (200, 30, 30)  # red drawing
    composited = np.full((512, 512, 3), 7, np.uint8)
    save_image(work / "outputs" / "fish" / "00000_fish_composited.png", composited)
    save_image(work / "outputs" / "fish" / "00000_fish.png", out)
    r = collect(work, tmp_path / "arranged")
    assert r == {"method": "sketchdeco", "written": ["fish"], "missing": ["tree"]}
    got = load_output(tmp_path / "arranged" / "fish.png")
    assert got.shape == (64, 96, 3)
    assert np.abs(got.astype(int) - (200, 30, 30)).max() <= 2  # no padding, not the composite
    assert main(["others", "collect", str(work), "-o", str(tmp_path / "cli")]) == 0


def test_cdxl_dataroot_and_outputs_in_its_loader_order(sketches, tmp_path):
    refs = tmp_path / "refs"
    for n, v in (("fish", 40), ("tree", 160)):
        save_image(refs / f"{n}.png", np.full((30, 30, 3), v, np.uint8))
    run = prepare("cdxl", sketches, tmp_path / "cdxl", reference=refs)
    root = tmp_path / "cdxl" / "dataroot"
    for sub in ("sketch", "reference", "color"):
        assert sorted(p.name for p in (root / sub).iterdir()) == ["fish.png", "tree.png"]
    assert load_output(root / "sketch" / "tree.png").shape == (1024, 1024, 3)
    assert (load_output(root / "reference" / "tree.png") == 160).all()
    assert "-cfg configs/inference/xl-val.yaml" in run.read_text()
    # its loader: glob(sketch/*.png) in directory order, batches of B, {batch}_{i}.png
    order = [os.path.basename(f)[:-4] for f in glob.glob(os.path.join(root, "sketch", "*.png"))]
    samples_dir = tmp_path / "checkpoints" / "texsketch" / "test" / "samples_cfg_scale_5.00"
    colour = {"fish": (10, 200, 10), "tree": (10, 10, 200)}
    for k, name in enumerate(order):  # batch size 1
        save_image(samples_dir / f"{k}_0.png", np.full((1024, 1024, 3), colour[name], np.uint8))
    r = collect(tmp_path / "cdxl", tmp_path / "arranged", run=samples_dir)
    assert r["written"] == ["fish", "tree"] and r["missing"] == []
    for name, c in colour.items():
        assert (load_output(tmp_path / "arranged" / f"{name}.png") == c).all()


def test_others_errors_are_one_line(sketches, tmp_path, capsys):
    with pytest.raises(InputError, match="method: expected one of sketchdeco, cdxl"):
        prepare("magic", sketches, tmp_path / "x")
    with pytest.raises(InputError, match="max_rois"):
        prepare("sketchdeco", sketches, tmp_path / "x", max_rois=0)
    (tmp_path / "refs").mkdir()
    save_image(tmp_path / "refs" / "fish.png", np.zeros((4, 4, 3), np.uint8))
    with pytest.raises(InputError, match="no reference for 'tree'"):
        prepare("cdxl", sketches, tmp_path / "x", reference=tmp_path / "refs")
    with pytest.raises(InputError, match="no manifest.json"):
        collect(tmp_path, tmp_path / "y")
    assert not (tmp_path / "y").exists()
    prepare("cdxl", sketches, tmp_path / "c")
    assert main(["others", "collect", str(tmp_path / "c"), "-o", str(tmp_path / "y")]) == 2
    err = capsys.readouterr().err.strip()
    assert "--run" in err and "\n" not in err and "Traceback" not in err


def test_collected_folder_is_what_notebook_05_reads(sketches, tmp_path):
    from texsketch import figures

    work = tmp_path / "deco"
    prepare("sketchdeco", sketches, work, max_rois=1)
    save_image(work / "outputs" / "tree" / "00003_tree.png", np.full((512, 512, 3), 90, np.uint8))
    collect(work, tmp_path / "sketchdeco")
    named = figures.load_sketches(sketches)
    titles, rows, note = figures.comparison_rows(named, others={"SketchDeco": tmp_path /
                                                                "sketchdeco"})
    assert titles == ["input", "SketchDeco", "ours"]
    by = dict(zip(named, rows, strict=True))
    assert by["fish"][1] is None and "SketchDeco for 'fish'" in note
    assert by["tree"][1].shape[:2] == named["tree"].shape and (by["tree"][1] == 90).all()
