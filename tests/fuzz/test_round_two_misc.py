"""Fuzz catalogue, round two (#26 items 15, 16): file names that are not UTF-8, and the
bench command's options."""

import os

import numpy as np
import pytest

from texsketch import samples
from texsketch.cli import main
from texsketch.io import save_image
from texsketch.seeds import derive_seed, input_key


def one_line(err: str, prefix: str) -> str:
    lines = [ln for ln in err.splitlines() if ln.startswith(prefix)]
    assert len(lines) == 1, err
    assert "Traceback" not in err
    return lines[0]


# item 15: a file name that is not UTF-8 ---------------------------------------------------------
def test_a_latin1_file_name_does_not_abort_the_batch(tmp_path, capsys):
    d = tmp_path / "in"
    for n in ("a", "b", "c"):
        save_image(d / f"{n}.png", samples.load("fish"))
    latin = os.fsdecode(os.fsencode(str(d)) + b"/latin\xe9.png")  # surrogate-escaped name
    save_image(latin, samples.load("house"))
    out = tmp_path / "o"
    assert main(["segment", str(d), "-o", str(out)]) == 0
    assert "Traceback" not in capsys.readouterr().err
    made = sorted(os.fsencode(p.name) for p in out.iterdir() if p.name.endswith("_labels.png"))
    assert made == [b"a_labels.png", b"b_labels.png", b"c_labels.png", b"latin\xe9_labels.png"]


def test_keys_of_utf8_names_are_unchanged():
    # os.fsencode gives UTF-8 for text, so every existing seed stays what it was
    assert derive_seed(0, "cat/7") == derive_seed(0, b"cat/7")
    assert derive_seed(0, "été") == derive_seed(0, "été".encode())
    assert isinstance(derive_seed(0, input_key("x/latin\udce9.png")), int)


# item 16: texsketch bench validates its options ------------------------------------------------
@pytest.mark.parametrize("args, message", [
    (["--sizes", "0"], "--sizes: must be in [16, 8192], got 0"),
    (["--sizes", "30000"], "--sizes: must be in [16, 8192], got 30000"),
    (["--repeats", "0"], "--repeats: must be in [1, 1000], got 0"),
    (["--sizes", "8192"], "sizes: 8192: stylize of a 8192x8192 image needs about"),
])
def test_bench_options_are_checked_before_any_run(capsys, args, message):
    assert main(["bench", *args]) == 2
    assert message in one_line(capsys.readouterr().err, "texsketch bench: error:")


# minor: zero-width characters from a model are escaped on the terminal --------------------------
def test_zero_width_characters_are_escaped():
    from texsketch._text import printable

    assert printable("sky\u200bblue\u200d\u2060\ufeff") == "sky\\u200bblue\\u200d\\u2060\\ufeff"
    assert printable("caf\udce9") == "caf\\udce9"
    assert printable("plain é and tab\t") == "plain é and tab\t"


# item 14: output paths and names ---------------------------------------------------------------
def test_evaluate_output_errors_are_one_line(tmp_path, capsys):
    src = tmp_path / "in"
    save_image(src / "house.png", samples.load("house"))
    outs = tmp_path / "m"
    save_image(outs / "house.png", np.stack([samples.load("house")] * 3, axis=-1))
    (tmp_path / "f.png").write_text("keep")
    assert main(["evaluate", str(src), str(outs), "-o", str(tmp_path / "f.png")]) == 2
    line = one_line(capsys.readouterr().err, "texsketch evaluate: error:")
    assert line.endswith(f"{tmp_path / 'f.png'}: exists and is not a folder")
    assert main(["evaluate", str(src), str(outs), "-o", "/proc/x"]) == 2
    assert "/proc/x" in one_line(capsys.readouterr().err, "texsketch evaluate: error:")


@pytest.mark.parametrize("argv, message", [
    (["segment", "in\0x.png", "-o", "o"], "inputs: 'in\\\\x00x.png' contains a NUL byte"),
    (["segment", "x.png", "-o", "o\0"], "contains a NUL byte"),
    (["segment", "x.png", "-o", ""], "-o: the output path is empty"),
])
def test_nul_bytes_and_empty_outputs(tmp_path, capsys, monkeypatch, argv, message):
    monkeypatch.chdir(tmp_path)
    assert main(argv) == 2
    assert message in one_line(capsys.readouterr().err, "texsketch segment: error:")
    assert list(tmp_path.iterdir()) == []


def test_a_cluster_directive_cannot_inject_a_line():
    pytest.importorskip("dask_jobqueue")
    from texsketch.dataset._cluster import make_cluster
    from texsketch.errors import InputError

    with pytest.raises(InputError, match="--cluster-directive: .* holds a line break"):
        make_cluster("slurm", job_directives=["--gres=tmp:10G\nrm -rf ~"])


# item 18: a malformed --vlm-url ----------------------------------------------------------------
@pytest.mark.parametrize("url", ["http://[::1", "http://x\r/v1", "ftp://host/v1", "http://h:port/"])
def test_a_malformed_vlm_url_is_one_line(tmp_path, capsys, url):
    save_image(tmp_path / "house.png", samples.load("house"))
    assert main(["colors", str(tmp_path / "house.png"), "--colors", "vlm", "--vlm-model", "m",
                 "--vlm-url", url]) == 2
    line = one_line(capsys.readouterr().err, "texsketch colors: error:")
    assert line.startswith("texsketch colors: error: --vlm-url: ") and "is not an http(s) URL" \
        in line
