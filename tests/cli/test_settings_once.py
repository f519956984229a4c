"""A bad stage setting is one error for the run, before any input is read (#10).

With two or more inputs the old commands reported it once per input and wrote the
output folder; now the settings are checked once: one line naming the option on
stderr, exit code 2, nothing written.
"""

import pytest
from PIL import Image

from texsketch.cli import main

BAD = [
    ("colorize", ["--contrast", "nan"], "--contrast: expected a finite number, got nan"),
    ("colorize", ["--min-area", "-3"], "--min-area: must be in [0, "),
    ("colorize", ["--smooth-sigma", "inf"], "--smooth-sigma: expected a finite number"),
    ("colorize", ["--seed", "-1"], "--seed: expected a non-negative integer, got -1"),
    ("colorize", ["--vlm-timeout", "0", "--colors", "vlm"], "--vlm-timeout: must be in (0, "),
    ("colorize", ["--colors", "palette:no-such-palette.txt"],
     "palette: no such file 'no-such-palette.txt'"),
    ("colorize", ["--style", "no-such-style"], "no-such-style"),
    ("segment", ["--min-area", "-3"], "--min-area: must be in [0, "),
    ("segment", ["--max-side", "0"], "--max-side: must be in [1, "),
    ("segment", ["--sam-encoder", "enc.onnx"], "--sam-encoder: not an option of the 'lineart'"),
    ("segment", ["--segmenter", "sam", "--sam-points-per-side", "0"],
     "--sam-points-per-side: must be in [1, 256], got 0"),
    ("describe", ["--sigma", "-1"], "--sigma: must be in (0, "),
    ("describe", ["--blur", "4"], "--blur: must be odd, got 4"),
    ("describe", ["--light-angle", "nan"], "--light-angle: expected a finite number"),
    ("describe", ["--min-area", "-3"], "--min-area: must be in [0, "),
]


@pytest.fixture
def two_inputs(tmp_path):
    paths = []
    for name in ("a", "b"):
        Image.new("L", (16, 16), 255).save(tmp_path / f"{name}.png")
        paths.append(str(tmp_path / f"{name}.png"))
    return paths


@pytest.mark.parametrize(("command", "options", "message"), BAD,
                         ids=[f"{c}{''.join(o[:1])}" for c, o, _ in BAD])
def test_bad_setting_is_one_line_before_any_input(command, options, message, two_inputs,
                                                  tmp_path, capsys):
    out = tmp_path / "out"
    code = main([command, *two_inputs, "-o", str(out), *options])
    err = capsys.readouterr().err
    assert code == 2
    assert err.count("\n") == 1, err  # once for the run, not once per input
    assert err.startswith(f"texsketch {command}: error: ") and message in err, err
    assert not out.exists()  # nothing written, not even the folder


def test_colors_checks_its_settings_before_segmenting(two_inputs, tmp_path, capsys):
    code = main(["colors", two_inputs[0], "--contrast", "-5", "--json", str(tmp_path / "p.json")])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and "--contrast: must be in [0, 100]" in err
    assert not (tmp_path / "p.json").exists()


def test_generate_checks_its_settings_once(two_inputs, tmp_path, capsys):
    pytest.importorskip("distributed")
    out = tmp_path / "data"
    for options, message in ((["--min-area", "-3"], "--min-area: must be in [0, "),
                             (["--contrast", "inf"], "--contrast: expected a finite number"),
                             (["--smooth-sigma", "nan"], "--smooth-sigma: expected a finite")):
        code = main(["generate", *two_inputs, "-o", str(out), *options])
        err = capsys.readouterr().err
        assert code == 2 and err.count("\n") == 1 and message in err, err
        assert not out.exists()


def test_generate_library_checks_overrides_before_any_task(two_inputs, tmp_path):
    pytest.importorskip("distributed")
    from texsketch.dataset import generate
    from texsketch.errors import InputError

    with pytest.raises(InputError, match=r"^sigma: must be in \(0, "):
        generate(two_inputs, tmp_path / "data", sigma=-1)
    with pytest.raises(InputError, match=r"'stroke_length': must be in \[0, 512\], got -1.0"):
        generate(two_inputs, tmp_path / "data", stroke_length=-1.0)
    assert not (tmp_path / "data").exists()
