"""Fuzz catalogue, files and paths (#12 items 3, 9-13): every case gives one line naming
the path, exit code 2 and no partial output; nothing is written over an input."""

import json
import os
import resource
import signal
import subprocess
import sys

import numpy as np
import pytest
from PIL import Image

from texsketch import samples
from texsketch.cli import main
from texsketch.io import save_image


@pytest.fixture
def sk(tmp_path):
    d = tmp_path / "sk"
    for n in ("house", "fish"):
        save_image(d / f"{n}.png", samples.load(n))
    return d


def one_line(err: str, prefix: str) -> str:
    lines = [ln for ln in err.splitlines() if ln.startswith(prefix)]
    assert len(lines) == 1, err
    assert "Traceback" not in err
    return lines[0]


def tree(d):
    return sorted(str(p.relative_to(d)) for p in d.rglob("*")) if d.exists() else []


# item 9: output errors -------------------------------------------------------------------
def test_out_is_an_existing_file(sk, tmp_path, capsys):
    (tmp_path / "f").write_text("keep")
    assert main(["segment", str(sk / "house.png"), "-o", str(tmp_path / "f")]) == 2
    line = one_line(capsys.readouterr().err, "texsketch segment: error:")
    assert line.endswith(f"{tmp_path / 'f'}: exists and is not a folder")
    assert (tmp_path / "f").read_text() == "keep"


def test_out_under_a_file(sk, tmp_path, capsys):
    (tmp_path / "f").write_text("keep")
    assert main(["colorize", str(sk / "house.png"), "-o", str(tmp_path / "f" / "sub")]) == 2
    line = one_line(capsys.readouterr().err, "texsketch colorize: error:")
    assert f"{tmp_path / 'f'}" in line and "a file is in the way" in line


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into read-only folders")
def test_out_read_only(sk, tmp_path, capsys):
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o555)
    try:
        assert main(["describe", str(sk / "house.png"), "-o", str(ro)]) == 2
        one_line(capsys.readouterr().err, f"texsketch describe: error: {ro}: ")
        assert tree(ro) == []
    finally:
        ro.chmod(0o755)


def _disk_full():
    signal.signal(signal.SIGXFSZ, signal.SIG_IGN)  # writes past the limit fail with EFBIG
    resource.setrlimit(resource.RLIMIT_FSIZE, (60_000, 60_000))


def test_disk_full_leaves_no_partial_set(sk, tmp_path):
    # describe used to leave the field PNGs without their .npz
    out = tmp_path / "o"
    p = subprocess.run([sys.executable, "-m", "texsketch", "describe", str(sk / "house.png"),
                        "-o", str(out)], capture_output=True, text=True, timeout=300,
                       preexec_fn=_disk_full)
    assert p.returncode == 2
    line = one_line(p.stderr, "texsketch describe: skipped:")
    assert f"{out / 'house_fields.npz'}: cannot write the output (File too large)" in line
    assert tree(out) == []  # no PNG, no temporary file


def test_colors_json_to_a_folder(sk, tmp_path, capsys):
    d = tmp_path / "j"
    d.mkdir()
    for target in (str(d), str(tmp_path / "new") + "/"):
        assert main(["colors", str(sk / "house.png"), "--json", target]) == 2
        line = one_line(capsys.readouterr().err, "texsketch colors: error:")
        assert f"--json {target}: is a folder" in line
    assert tree(d) == [] and not (tmp_path / "new").exists()


# item 10: never over an input, collision-free names --------------------------------------
def test_output_folder_is_the_input_folder(sk, capsys):
    before = (sk / "house.png").read_bytes()
    assert main(["colorize", str(sk / "house.png"), "-o", str(sk)]) == 0
    assert (sk / "house.png").read_bytes() == before
    assert "house_2.png" in capsys.readouterr().out
    with Image.open(sk / "house_2.png") as im:
        assert im.mode == "RGB"


def test_intermediate_names_do_not_collide_with_other_inputs(tmp_path, capsys):
    src = tmp_path / "in"
    save_image(src / "a.png", samples.load("house"))
    save_image(src / "a_labels.png", samples.load("fish"))
    out = tmp_path / "o"
    assert main(["colorize", str(src / "a.png"), str(src / "a_labels.png"), "-o", str(out),
                 "--save-intermediates"]) == 0
    rec_a = json.loads((out / "a.json").read_text())
    names = {p.name for p in out.iterdir()}
    # a's labels stay a_labels.png; the input a_labels.png gets another name
    assert "a_labels.png" in names and "a_labels_2.png" in names
    with Image.open(out / "a_labels.png") as im:
        assert np.asarray(im).dtype == np.uint16
    assert rec_a["provenance"]["seed"] == 0
    assert (out / "a_labels_2.json").exists()
    assert "a_labels.png -> " in capsys.readouterr().out


def test_refuses_to_overwrite_an_input_even_by_name(tmp_path):
    from texsketch.errors import InputError
    from texsketch.io import protect, write_text

    f = tmp_path / "in.txt"
    f.write_text("keep")
    with protect([f]), pytest.raises(InputError, match="refusing to overwrite an input"):
        write_text(f, "new")
    assert f.read_text() == "keep"


# item 11: a folder among the inputs ------------------------------------------------------
def test_folder_without_images_is_skipped_and_the_rest_processed(sk, tmp_path, capsys):
    empty = tmp_path / "empty"
    empty.mkdir()
    out = tmp_path / "o"
    rc = main(["segment", str(sk / "house.png"), str(empty), str(sk), "-o", str(out)])
    assert rc == 2
    err = capsys.readouterr().err
    one_line(err, f"texsketch segment: skipped: {empty}: the folder holds no image files")
    assert "1 of 4 input(s) failed" in err
    assert {"house_labels.png", "house_2_labels.png", "fish_labels.png"} <= set(tree(out))


# item 12: style files --------------------------------------------------------------------
@pytest.mark.parametrize("content, message", [
    (b"extends = 5\n", "'extends' must be a preset name or a .toml path, got 5"),
    (b'extends = ["base"]\n', "'extends' must be a preset name or a .toml path"),
    (b'name = "caf\xe9"\n', "not UTF-8 text"),
    (b"stroke_length = 1e9\n",
     "style parameter 'stroke_length': must be in [0, 512], got 1000000000.0"),
    (b"stroke_length = \n", "invalid TOML"),
])
def test_bad_style_file_is_one_error_naming_it(sk, tmp_path, capsys, content, message):
    f = tmp_path / "bad.toml"
    f.write_bytes(content)
    rc = main(["colorize", str(sk), "-o", str(tmp_path / "o"), "--style", str(f)])
    assert rc == 2
    line = one_line(capsys.readouterr().err, "texsketch colorize:")  # once, not per input
    # the file's own errors name it; an unreadable file is io.read_text's --style: 'FILE' ...
    assert line.startswith((f"texsketch colorize: error: {f}: ",
                            f"texsketch colorize: error: --style: '{f}' ")) and message in line
    assert tree(tmp_path / "o") == []


def test_relative_extends_resolves_against_the_toml_folder(sk, tmp_path, monkeypatch):
    from texsketch.styles import load_style

    (tmp_path / "st" / "sub").mkdir(parents=True)
    (tmp_path / "st" / "sub" / "parent.toml").write_text('extends = "cel"\ndot_strength = 0.5\n')
    (tmp_path / "st" / "child.toml").write_text('extends = "sub/parent.toml"\n')
    monkeypatch.chdir(sk)  # somewhere else entirely
    st = load_style(tmp_path / "st" / "child.toml")
    assert st.dot_strength == 0.5 and st.shadow_levels == load_style("cel").shadow_levels


def test_error_in_an_extended_file_names_the_chain(tmp_path):
    from texsketch.errors import InputError
    from texsketch.styles import load_style

    (tmp_path / "p.toml").write_text("nope = 1\n")
    (tmp_path / "c.toml").write_text('extends = "p.toml"\n')
    with pytest.raises(InputError) as e:
        load_style(tmp_path / "c.toml")
    assert str(e.value) == f"{tmp_path / 'c.toml'}: {tmp_path / 'p.toml'}: unknown style " \
        "parameter 'nope'"


# item 13: warnings print the message, not Python's source line ---------------------------
def test_empty_result_warning_is_one_plain_line(tmp_path):
    save_image(tmp_path / "blank.png", np.ones((64, 64)))
    p = subprocess.run([sys.executable, "-m", "texsketch", "segment", str(tmp_path / "blank.png"),
                        "-o", str(tmp_path / "o")], capture_output=True, text=True, timeout=300)
    assert p.returncode == 0
    assert p.stderr.strip() == "texsketch segment: warning: segment: the sketch has no " \
        "closed region"


# item 3: label maps with more than 65535 regions -----------------------------------------
def test_label_maps_above_16_bit_are_written_as_32_bit_tiff(tmp_path, capsys):
    n = 262  # 3-px cells: 68644 closed regions once the border ring is dropped
    grid = np.ones((3 * n + 1, 3 * n + 1))
    grid[::3, :] = 0
    grid[:, ::3] = 0
    save_image(tmp_path / "grid.png", grid)
    out = tmp_path / "o"
    assert main(["segment", str(tmp_path / "grid.png"), "--min-area", "0", "--smooth-sigma",
                 "0", "-o", str(out)]) == 0
    assert f"{out / 'grid_labels.tif'}" in capsys.readouterr().out
    assert not (out / "grid_labels.png").exists()
    with Image.open(out / "grid_labels.tif") as im:
        lab = np.asarray(im)
    ids = np.unique(lab[lab > 0])
    assert len(ids) == ids.max() == 68644  # every label intact, none wrapped around
