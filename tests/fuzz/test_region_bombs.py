"""Fuzz catalogue, round two (#26 items 6, 7): costs that grow with the number of regions
or of stochastic primitives, not with the pixels, are estimated before the work starts
and refused in one line; the text of a plan no longer grows quadratically.
"""

import json

import numpy as np
import pytest
from test_memory import capped

from texsketch.cli import main
from texsketch.errors import InputError
from texsketch.io import save_image
from texsketch.memory import BYTES_PER_REGION, check_memory, check_primitives
from texsketch.styles import Style
from texsketch.stylization import _primitives as primitives
from texsketch.stylization import dot_layer, stroke_layer


def grid(side: int, pitch: int = 12) -> np.ndarray:
    g = np.ones((side, side), np.float32)
    g[::pitch, :] = 0
    g[:, ::pitch] = 0
    return g


def one_line(err: str, prefix: str) -> str:
    lines = [ln for ln in err.splitlines() if ln.startswith(prefix)]
    assert len(lines) == 1, err
    assert "Traceback" not in err
    return lines[0]


# item 6: region-count bombs ------------------------------------------------------------------
def test_a_plan_of_a_grid_has_short_reasons(tmp_path, capsys):
    # a 1.3 KB PNG, 512² with a line every 12 px: 1764 similar cells; --json wrote 23 MB
    save_image(tmp_path / "grid.png", grid(512))
    out = tmp_path / "plan.json"
    assert main(["colors", str(tmp_path / "grid.png"), "--json", str(out)]) == 0
    colors = json.loads(out.read_text())["colors"]
    assert len(colors) == 1764
    longest = max(len(c["rationale"]) for c in colors)
    assert longest < 400, longest  # was thousands of ids in every region's reason
    assert out.stat().st_size < 1_500_000
    # the default (semantic) planner names the part's pieces, the heuristic the group
    shared = next(c["rationale"] for c in colors
                  if "shared by" in c["rationale"] or "one part:" in c["rationale"])
    assert "regions)" in shared and "..." in shared  # the group is summarised, with its size


def test_the_region_term_refuses_before_planning(tmp_path, capsys, monkeypatch):
    save_image(tmp_path / "grid.png", grid(512))
    # the pixels alone fit 400 MiB (load, segment); 1764 regions at the plan's cost do not
    monkeypatch.setenv("TEXSKETCH_MEMORY_BUDGET", "400M")
    assert main(["colors", str(tmp_path / "grid.png"), "--json", str(tmp_path / "p.json")]) == 2
    line = one_line(capsys.readouterr().err, "texsketch colors: error:")
    assert "plan_colors of 1764 regions needs about" in line
    assert "--min-area" in line
    assert not (tmp_path / "p.json").exists()
    assert BYTES_PER_REGION["plan_colors"] * 1764 > 50 << 20


@pytest.mark.slow
def test_a_1024_grid_is_planned_within_the_budget(tmp_path):
    # 7225 regions: peaked at 1.35 GB and wrote 113 MB of JSON
    save_image(tmp_path / "grid.png", grid(1024))
    p, peak = capped("colors", str(tmp_path / "grid.png"), "--json", str(tmp_path / "p.json"),
                     timeout=600)
    assert p.returncode == 0, p.stderr[-2000:]
    assert peak is not None and peak * 1024 < 1 << 30
    assert (tmp_path / "p.json").stat().st_size < 6_000_000


# item 7: style values inside their ranges that multiply into GiB -------------------------------
def test_big_dots_on_a_fine_lattice_are_refused_before_allocating():
    lab = np.ones((512, 512), np.int32)
    with pytest.raises(InputError) as e:
        dot_layer(lab, spacing=2, r0=32, tau_p=0.5)
    msg = str(e.value)
    assert msg.startswith("style: dot_spacing=2, dot_r0=32 make ")
    # the windows are evaluated in chunks, so the memory is bounded: the work is not
    assert "dots of 67x67 px: " in msg and " per image pixel (at most 128)" in msg
    assert dot_layer(lab, spacing=Style.dot_spacing, r0=Style.dot_r0).shape == lab.shape


def test_the_base_style_at_4096_is_a_bounded_amount_of_work(monkeypatch):
    # #26's guard assumed unchunked windows and refused a 4096² base drawing (3.0 GiB
    # estimated, 1.84 GB measured); the count and windows are the base style's own
    calls = []
    monkeypatch.setattr(primitives, "_splat_max", lambda out, *a, **k: calls.append(a) or out)
    lab = np.ones((4096, 4096), np.int32)
    a = np.full(lab.shape, 0.5, np.float32)
    st = Style()
    stroke_layer(lab, a, spacing=st.stroke_spacing, tau_p=st.stroke_tau, length=st.stroke_length,
                 width=st.stroke_width, eta=st.stroke_eta)
    dot_layer(lab, spacing=st.dot_spacing, tau_p=st.dot_tau, r0=st.dot_r0, eta=st.dot_eta)
    (_, owner, *_), (_, dots, *_) = calls
    assert len(owner) > 100_000 and len(dots) > 200_000  # every cell of the lattices
    check_primitives("strokes", len(owner), 11, lab.shape, settings="base")
    # a budget the pixels fit but not the pixels and one chunk of windows: memory terms
    monkeypatch.setenv("TEXSKETCH_MEMORY_BUDGET", "350M")
    check_memory("stylize", (512, 512))
    with pytest.raises(InputError, match=r"make 1000 strokes of 23x23 px that need about"):
        check_primitives("strokes", 1000, 11, (512, 512), settings="base")


def test_strokes_at_their_maxima_are_refused_before_allocating():
    lab = np.ones((512, 512), np.int32)
    a = np.full(lab.shape, 0.5, np.float32)
    with pytest.raises(InputError, match=r"^style: stroke_spacing=2,2, stroke_length=18, "
                                         r"stroke_width=32 make \d+ strokes of 53x53 px"):
        stroke_layer(lab, a, spacing=(2, 2), width=32, tau_p=0.5)
    with pytest.raises(InputError, match="stroke_length=512, stroke_width=32"):
        stroke_layer(lab, a, spacing=(2, 2), length=512, width=32, eta=64, tau_p=1.0)


def test_the_cli_names_the_style_settings(tmp_path, capsys):
    save_image(tmp_path / "g.png", grid(256, 64))
    st = tmp_path / "big.toml"
    st.write_text('extends = "watercolor"\ndot_spacing = 2.0\ndot_r0 = 32.0\ndot_tau = 1.0\n')
    assert main(["colorize", str(tmp_path / "g.png"), "--style", str(st), "-o",
                 str(tmp_path / "o")]) == 2
    line = one_line(capsys.readouterr().err, "texsketch colorize: skipped:")
    assert "dot_spacing=2, dot_r0=32 make" in line
    assert not (tmp_path / "o").exists() or not list((tmp_path / "o").iterdir())


# item 8: reference and scribble images go through io's guards ---------------------------------
@pytest.mark.parametrize("kind", ["reference", "scribble"])
@pytest.mark.parametrize("side", [9000, 14000])  # over MAX_PIXELS; ≥ 179 Mpx was Pillow's bomb
def test_a_huge_colour_image_is_refused_in_one_line(tmp_path, capsys, kind, side):
    from fuzz_files import write_grid_png

    save_image(tmp_path / "s.png", grid(128, 32))
    big = tmp_path / "big.png"
    assert write_grid_png(big, side, bits=1, pitch=900) < 200_000
    assert main(["colors", str(tmp_path / "s.png"), "--colors", f"{kind}:{big}"]) == 2
    line = one_line(capsys.readouterr().err, "texsketch colors: error:")
    assert f"{kind}: {big}: {side}x{side} = {side * side} pixels exceeds the limit" in line
