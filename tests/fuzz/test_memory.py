"""Fuzz catalogue, memory and time (#12 item 1): hostile images run in a subprocess under
an address-space cap (``resource.setrlimit(RLIMIT_AS)``, the ``ulimit -v`` of the shell)
of 2.5 GiB, so an unbounded allocation fails the test instead of the machine.

The budget the library states is 2 GiB peak RSS (``texsketch.memory``); the cap here
is on *virtual* memory, which also counts thread stacks and library mappings that are
never touched, hence the extra half GiB.
"""

import resource
import subprocess
import sys

import pytest
from fuzz_files import write_grid_png

from texsketch.io import MAX_DECODE_BYTES, MAX_PIXELS

CAP = 5 << 29  # 2.5 GiB of address space


def capped(*args, timeout=300):
    def limit():
        resource.setrlimit(resource.RLIMIT_AS, (CAP, CAP))

    code = ("import resource, sys\n"
            "from texsketch.cli import main\n"
            "rc = main(sys.argv[1:])\n"
            "peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss\n"
            "print(f'PEAK_KB={peak}', file=sys.stderr)\n"
            "sys.exit(rc)\n")
    p = subprocess.run([sys.executable, "-c", code, *args], capture_output=True, text=True,
                       timeout=timeout, preexec_fn=limit)
    peak = int(p.stderr.rsplit("PEAK_KB=", 1)[1].split()[0]) if "PEAK_KB=" in p.stderr else None
    return p, peak


def test_one_bit_bomb_with_max_side_stays_bounded(tmp_path):
    # the case: a 150 KB 30000² 1-bit PNG with --max-side 512 peaked at 9.7 GB
    src = tmp_path / "bomb.png"
    size = write_grid_png(src, 30000, bits=1, pitch=3000, width=60)
    assert size < 500_000
    p, peak = capped("segment", str(src), "--max-side", "512", "-o", str(tmp_path / "o"),
                     timeout=600)  # about 7 s on a quiet machine; a guard against hangs only
    assert p.returncode == 0, p.stderr
    assert "Traceback" not in p.stderr
    assert peak is not None and peak * 1024 < 2 << 30  # the stated budget: 2 GiB peak RSS
    from PIL import Image

    with Image.open(tmp_path / "o" / "bomb_labels.png") as im:
        assert im.size == (512, 512)


def test_big_image_under_max_pixels_is_refused_before_allocating(tmp_path):
    # the case: a 17 KB 8000² PNG under MAX_PIXELS took 9 GB and 65 s
    src = tmp_path / "big.png"
    write_grid_png(src, 8000, bits=8, pitch=800, width=16)
    assert 8000 * 8000 <= MAX_PIXELS
    p, peak = capped("colorize", str(src), "-o", str(tmp_path / "o"), timeout=120)
    assert p.returncode == 2
    lines = [ln for ln in p.stderr.splitlines() if ln.startswith("texsketch colorize: skipped")]
    assert len(lines) == 1, p.stderr
    assert str(src) in lines[0] and "memory budget of 2.0 GiB" in lines[0]
    assert "--max-side" in lines[0] and "Traceback" not in p.stderr
    assert peak * 1024 < 2 << 30
    assert list((tmp_path / "o").iterdir()) == []  # nothing partial


def test_decode_ceiling_holds_even_with_max_side(tmp_path):
    src = tmp_path / "huge.png"
    write_grid_png(src, 40000, bits=1, idat=False)  # 1.6 G pixels of 1 byte when decoded
    assert 40000 * 40000 > MAX_DECODE_BYTES
    p, _ = capped("segment", str(src), "--max-side", "256", "-o", str(tmp_path / "o"),
                  timeout=60)
    assert p.returncode == 2
    assert f"{src}: 40000x40000 1 pixels take 1.5 GiB to decode" in p.stderr
    assert "even with max_side" in p.stderr and "Traceback" not in p.stderr


def test_load_sketch_max_side_matches_area_downsampling(tmp_path):
    """Strip-wise block averaging gives the area-downsampled image of the full decode."""
    import cv2
    import numpy as np
    from PIL import Image

    from texsketch import samples
    from texsketch.io import load_sketch

    ink = cv2.resize(samples.load("house"), (641, 997), interpolation=cv2.INTER_LINEAR)
    yy, xx = np.mgrid[:997, :641]
    img = np.zeros((997, 641, 4), np.uint8)  # colored ink, transparent paper
    img[..., 0] = (xx * 255 // 640).astype(np.uint8)
    img[..., 1] = (yy * 255 // 996).astype(np.uint8)
    img[..., 2] = 40
    img[..., 3] = np.rint((1 - ink) * 255).astype(np.uint8)
    Image.fromarray(img, "RGBA").save(tmp_path / "x.png")
    got = load_sketch(tmp_path / "x.png", max_side=100)
    a = img[..., 3:4] / 255.0
    gray = (img[..., :3] / 255.0) @ np.array([0.2126, 0.7152, 0.0722])
    full = (gray * a[..., 0] + (1 - a[..., 0])).astype(np.float32)
    ref = cv2.resize(full, (64, 100), interpolation=cv2.INTER_AREA)
    assert got.shape == ref.shape == (100, 64)
    assert np.abs(got - ref).max() < 1e-4  # the same area weights as cv2.INTER_AREA


@pytest.mark.parametrize("budget, ok", [("4G", True), ("300M", False)])
def test_budget_is_configurable(monkeypatch, budget, ok):
    import numpy as np

    from texsketch.errors import InputError
    from texsketch.segmentation import segment

    monkeypatch.setenv("TEXSKETCH_MEMORY_BUDGET", budget)
    sk = np.ones((256, 256), np.float32)
    if ok:
        with pytest.warns(UserWarning, match="no closed region"):
            segment(sk)
    else:
        with pytest.raises(InputError, match="memory budget of 0.3 GiB"):
            segment(sk)
