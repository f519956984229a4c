"""Fuzz catalogue, round two (#26 items 9, 10, 16): size and thread options are bounded
and checked against the memory budget before any work, in one line."""

import pytest
from test_memory import capped

from texsketch import samples
from texsketch.io import save_image


@pytest.fixture
def house(tmp_path):
    return save_image(tmp_path / "in" / "house.png", samples.load("house"))


def one_line(err: str, prefix: str) -> str:
    lines = [ln for ln in err.splitlines() if ln.startswith(prefix)]
    assert len(lines) == 1, err
    assert "Traceback" not in err
    return lines[0]


# item 9: generate --size ------------------------------------------------------------------------
@pytest.mark.parametrize("size, message", [
    ("30000", "size: expected an integer in [8, 8192], got 30000"),
    ("8192", "size: 8192 px sketches need about "),
])
def test_generate_size_is_checked_before_resampling(house, tmp_path, size, message):
    # --size 30000 reached 10.7 GB before "needs about 101 GiB"
    p, peak = capped("generate", str(house), "-o", str(tmp_path / "o"), "--size", size,
                     timeout=120)
    assert p.returncode == 2, p.stderr[-2000:]
    line = one_line(p.stderr, "texsketch generate: error:")
    assert message in line
    assert peak is not None and peak < 600 << 10  # KiB: nothing was resampled
    assert not (tmp_path / "o").exists() or not any((tmp_path / "o").rglob("*.png"))


# item 10: --sam-threads --------------------------------------------------------------------------
@pytest.mark.parametrize("threads", ["100000", "5000", "0"])
def test_sam_threads_is_bounded_by_the_cores(house, tmp_path, threads):
    import os

    enc = tmp_path / "enc.onnx"
    enc.write_bytes(b"not a model")  # the threads used to start before this was read
    p, _ = capped("segment", str(house), "--segmenter", "sam", "--sam-encoder", str(enc),
                  "--sam-decoder", str(enc), "--sam-threads", threads, "-o", str(tmp_path / "o"),
                  timeout=60)
    assert p.returncode == 2
    line = one_line(p.stderr, "texsketch segment: error:")
    assert line.endswith(f"--sam-threads: must be in [1, {os.cpu_count()}], got {threads}")


def test_missing_models_are_refused_before_any_session(tmp_path):
    from texsketch.errors import InputError
    from texsketch.segmentation._sam_models import load_sam_models

    enc = tmp_path / "enc.onnx"
    enc.write_bytes(b"not a model")
    with pytest.raises(InputError, match="decoder: ONNX file .* does not exist"):
        load_sam_models(enc, tmp_path / "missing.onnx", threads=1)
    with pytest.raises(InputError, match=r"threads: expected an integer in \[1, "):
        load_sam_models(enc, enc, threads=100000)
