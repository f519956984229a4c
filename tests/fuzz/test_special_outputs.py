"""Fuzz catalogue, round two (#26 item 1): outputs that are devices, FIFOs or symlinks.

An atomic write renames a temporary file over its target. That must never replace a
device node or a FIFO with a regular file (it writes through instead), must follow a
symlink to the regular file it names (the link stays), and must never reach an input,
whatever name (symlink, hard link) the output is given.
"""

import json
import os
import stat

import pytest

from texsketch import samples
from texsketch.cli import main
from texsketch.io import save_image, write_text


@pytest.fixture
def house(tmp_path):
    return save_image(tmp_path / "house.png", samples.load("house"))


def one_line(err: str, prefix: str) -> str:
    lines = [ln for ln in err.splitlines() if ln.startswith(prefix)]
    assert len(lines) == 1, err
    assert "Traceback" not in err
    return lines[0]


def _mknod(path, minor):
    try:  # mem devices 1:3 (null) and 1:7 (full); never the system's /dev nodes
        os.mknod(path, stat.S_IFCHR | 0o666, os.makedev(1, minor))
    except OSError as e:
        pytest.skip(f"cannot create a device node here ({e})")


def test_a_device_node_stays_a_device(house, tmp_path, capsys):
    dev = tmp_path / "mynull"
    _mknod(dev, 3)
    assert main(["colors", str(house), "--json", str(dev)]) == 0
    assert main(["colors", str(house), "--flat", str(tmp_path / "flat.png"),
                 "--json", str(dev)]) == 0
    assert stat.S_ISCHR(os.stat(dev).st_mode)  # was replaced by a regular file
    assert os.stat(dev).st_rdev == os.makedev(1, 3)
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith(".")] == []


def test_a_full_device_is_one_line_and_stays(house, tmp_path, capsys):
    dev = tmp_path / "myfull"
    _mknod(dev, 7)
    assert main(["colors", str(house), "--json", str(dev)]) == 2
    line = one_line(capsys.readouterr().err, "texsketch colors: error:")
    assert line.endswith(f"{dev}: cannot write the output (No space left on device)")
    assert stat.S_ISCHR(os.stat(dev).st_mode)


def test_a_fifo_is_written_through(house, tmp_path):
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    rd = os.open(fifo, os.O_RDONLY | os.O_NONBLOCK)  # a reader, so the writer does not block
    try:
        assert main(["colors", str(house), "--json", str(fifo)]) == 0
        try:
            got = os.read(rd, 1 << 20)
        except BlockingIOError:  # nothing came through the FIFO
            got = b""
    finally:
        os.close(rd)
    assert stat.S_ISFIFO(os.stat(fifo).st_mode)
    assert json.loads(got)["colors"]


def test_a_symlink_is_followed_and_stays_a_link(house, tmp_path):
    real = tmp_path / "real.json"
    real.write_text("old")
    link = tmp_path / "link.json"
    link.symlink_to(real.name)
    assert main(["colors", str(house), "--json", str(link)]) == 0
    assert link.is_symlink() and os.readlink(link) == real.name
    assert json.loads(real.read_text())["colors"]


def test_a_dangling_symlink_creates_what_it_names(tmp_path):
    link = tmp_path / "link.txt"
    link.symlink_to("sub/target.txt")
    write_text(link, "through")
    assert link.is_symlink()
    assert (tmp_path / "sub" / "target.txt").read_text() == "through"


def test_a_symlink_loop_is_one_line(house, tmp_path, capsys):
    (tmp_path / "a.json").symlink_to("b.json")
    (tmp_path / "b.json").symlink_to("a.json")
    assert main(["colors", str(house), "--json", str(tmp_path / "a.json")]) == 2
    line = one_line(capsys.readouterr().err, "texsketch colors: error:")
    assert line.endswith(f"{tmp_path / 'a.json'}: symlink loop; cannot resolve the output")


@pytest.mark.parametrize("kind", ["symlink", "hardlink"])
def test_an_input_is_never_overwritten_under_another_name(house, tmp_path, capsys, kind):
    before = house.read_bytes()
    other = tmp_path / "other.png"
    if kind == "symlink":
        other.symlink_to(house)
    else:
        os.link(house, other)
    assert main(["colors", str(house), "--flat", str(other)]) == 2
    line = one_line(capsys.readouterr().err, "texsketch colors: error:")
    assert line.endswith(f"{other}: refusing to overwrite an input")
    assert house.read_bytes() == before
    out = tmp_path / "o"
    assert main(["segment", str(house), "-o", str(out)]) == 0  # a batch still writes beside


def test_long_valid_name_still_gets_a_temporary_file(tmp_path):
    name = "x" * 250 + ".txt"  # 254 bytes: valid, but not with a long temporary prefix
    assert write_text(tmp_path / name, "ok").read_text() == "ok"


def test_special_entries_in_an_input_folder_are_reported(house, tmp_path, capsys):
    d = house.parent
    os.mkfifo(d / "pipe.png")
    (d / "gone.png").symlink_to("nowhere.png")
    (d / "l1.png").symlink_to("l2.png")
    (d / "l2.png").symlink_to("l1.png")
    assert main(["segment", str(d), "-o", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    for name, why in (("pipe.png", "not a regular file"), ("gone.png", "a dangling symlink"),
                      ("l1.png", "symlink loop")):
        assert one_line(err, f"texsketch segment: skipped: {d / name}: ").find(why) > 0
    assert (tmp_path / "o" / "house_labels.png").exists()
