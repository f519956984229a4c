"""The command line: thin, exit code 2 on user errors without a traceback."""

import ast
import subprocess
import sys

import numpy as np
import pytest
from PIL import Image

from texsketch.cli import main


def run(*args):
    return subprocess.run([sys.executable, "-m", "texsketch", *args], capture_output=True,
                          text=True, timeout=300)


@pytest.mark.slow
def test_help_lists_commands():
    p = run("--help")
    assert p.returncode == 0
    for cmd in ("samples", "segment"):
        assert cmd in p.stdout
    assert "examples:" in p.stdout


def test_samples_and_segment(tmp_path, capsys):
    assert main(["samples", "-o", str(tmp_path / "s"), "house", "fish"]) == 0
    assert sorted(p.name for p in (tmp_path / "s").iterdir()) == ["fish.png", "house.png"]
    assert main(["segment", str(tmp_path / "s"), "-o", str(tmp_path / "seg")]) == 0
    with Image.open(tmp_path / "seg" / "house_labels.png") as im:
        lab = np.asarray(im)
    assert lab.dtype == np.uint16 and lab.max() >= 8
    with Image.open(tmp_path / "seg" / "house_overlay.png") as im:
        assert im.mode == "RGB" and im.size == (512, 512)
    assert "regions" in capsys.readouterr().out


@pytest.mark.slow
def test_bad_input_exit_2_no_traceback(tmp_path):
    (tmp_path / "bad.png").write_text("nope")
    p = run("segment", str(tmp_path / "bad.png"), str(tmp_path / "missing.png"), "-o",
            str(tmp_path / "o"))
    assert p.returncode == 2
    assert "Traceback" not in p.stderr
    assert "bad.png: not an image" in p.stderr and "missing.png: no such file" in p.stderr


def test_only_user_options_are_passed(monkeypatch, tmp_path):
    import texsketch.cli._segment as command
    import texsketch.segmentation as seg

    seen = {}

    def fake(sketch, **kw):
        seen.update(kw)
        return seg.Regions.from_labels(np.zeros(sketch.shape, np.int32))

    monkeypatch.setattr(command, "segment", fake)
    Image.new("L", (8, 8), 255).save(tmp_path / "a.png")
    main(["segment", str(tmp_path / "a.png"), "-o", str(tmp_path / "o"), "--min-area", "5"])
    assert seen == {"min_area": 5}


@pytest.mark.slow
def test_colorize_many_with_a_bad_one(tmp_path):
    main(["samples", "-o", str(tmp_path / "s"), "fish", "car"])
    (tmp_path / "s" / "broken.png").write_bytes(b"\x89PNG\r\n\x1a\n garbage")
    p = run("colorize", str(tmp_path / "s"), "-o", str(tmp_path / "c"), "--style", "cel",
            "--seed", "3", "--save-intermediates")
    assert p.returncode == 2 and "Traceback" not in p.stderr
    assert "broken.png" in p.stderr and "1 of 3 input(s) failed" in p.stderr
    made = {x.name for x in (tmp_path / "c").iterdir()}
    assert {"fish.png", "car.png", "fish.json", "fish_labels.png", "fish_flat.png",
            "fish_field_dir.png"} <= made
    assert not any(n.startswith("broken") for n in made)


def test_styles_command(capsys):
    assert main(["styles"]) == 0
    out = capsys.readouterr().out
    assert "base" in out and "cel" in out and "watercolor" in out
    assert main(["styles", "cel"]) == 0
    assert 'name = "cel"' in capsys.readouterr().out
    assert main(["styles", "nope"]) == 2


@pytest.mark.slow
def test_demo_writes_styles_and_contact_sheet(tmp_path, capsys):
    assert main(["demo", "-o", str(tmp_path), "--styles", "base,cel", "fish", "house"]) == 0
    for st in ("input", "base", "cel"):
        assert sorted(p.name for p in (tmp_path / st).iterdir()) == ["fish.png", "house.png"]
    with Image.open(tmp_path / "contact_sheet.png") as im:
        assert im.size[0] > im.size[1]  # 2 rows × 3 columns
    assert "contact sheet:" in capsys.readouterr().out


def test_segment_with_sam_back_end(tmp_path):
    """--segmenter sam end to end through onnxruntime, on the tiny SAM-shaped test models."""
    import onnx

    from texsketch import testing as tiny

    sc = tiny.scene()
    onnx.save(tiny.make_encoder(), tmp_path / "enc.onnx")
    onnx.save(tiny.make_decoder(sc.shades), tmp_path / "dec.onnx")
    Image.fromarray(sc.gray).save(tmp_path / "scene.png")
    code = main(["segment", str(tmp_path / "scene.png"), "-o", str(tmp_path / "o"),
                 "--segmenter", "sam", "--sam-encoder", str(tmp_path / "enc.onnx"),
                 "--sam-decoder", str(tmp_path / "dec.onnx"), "--sam-points-per-side", "8"])
    assert code == 0
    with Image.open(tmp_path / "o" / "scene_labels.png") as im:
        assert np.asarray(im).max() >= 1
    bad = main(["segment", str(tmp_path / "scene.png"), "-o", str(tmp_path / "o"),
                "--segmenter", "sam", "--sam-encoder", str(tmp_path / "dec.onnx"),
                "--sam-decoder", str(tmp_path / "dec.onnx")])
    assert bad == 2


@pytest.mark.slow
def test_start_up_imports_only_the_command_run():
    """``texsketch --help`` lists every command without importing one (no NumPy, no
    stage); ``texsketch styles`` imports its own module and the style presets, nothing
    else: the registry imports the module of the command being run only."""
    code = ("import sys\nfrom texsketch.cli import main\ntry:\n    main(%r)\n"
            "except SystemExit:\n    pass\nprint(sorted(sys.modules))")
    heavy = {"numpy", "cv2", "texsketch.io", "texsketch.pipeline", "texsketch.segmentation",
             "texsketch.styles", "texsketch.cli._common", "texsketch.cli._segment",
             "texsketch.cli._styles"}
    for argv, expected in ((["--help"], set()), (["--version"], set()),
                           (["styles"], {"texsketch.styles", "texsketch.cli._styles"})):
        p = subprocess.run([sys.executable, "-c", code % argv], capture_output=True,
                           text=True, timeout=120)
        loaded = set(ast.literal_eval(p.stdout.strip().splitlines()[-1]))
        assert heavy & loaded == expected, (argv, p.stderr)
    p = run("--help")
    assert all(name in p.stdout for name in ("demo", "segment", "generate", "study"))


def test_segment_help_does_not_import_the_other_stages():
    """``texsketch segment --help`` builds its parser from the segment settings only: the
    run-wide checks (which import every stage through texsketch.settings), the colour
    planners, the pipeline and the figures are loaded when a run needs them (#20)."""
    code = ("import sys\n"
            "from texsketch.cli import build_parser\n"
            "build_parser('segment').parse_args(['segment', 'a.png', '-o', 'out'])\n"
            "print(' '.join(m for m in ('texsketch.settings', 'texsketch.color', "
            "'texsketch.pipeline', 'texsketch.dataset', 'skimage.color') if m in sys.modules))\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout
    assert out.strip() == ""
