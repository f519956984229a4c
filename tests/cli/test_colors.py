import json

import numpy as np
import pytest
from PIL import Image

from texsketch.cli import main


@pytest.fixture
def drawn(tmp_path):
    """A sketch file and a matching 16-bit label PNG with three regions."""
    lab = np.zeros((40, 60), np.uint16)
    lab[2:38, 2:29] = 1
    lab[2:38, 31:58] = 2
    lab[10:20, 10:20] = 3
    sketch = np.full((40, 60), 255, np.uint8)
    sketch[lab == 0] = 0
    sk, lb = tmp_path / "s.png", tmp_path / "s_labels.png"
    Image.fromarray(sketch).save(sk)
    Image.fromarray(lab).save(lb)
    return sk, lb


def test_table_from_label_file(drawn, capsys):
    sk, lb = drawn
    assert main(["colors", str(sk), "--labels", str(lb), "--seed", "4"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0].split() == ["region", "object", "H", "S%", "L%", "hex", "source", "rationale"]
    assert [line.split()[0] for line in out[1:]] == ["2", "1", "3"]  # largest first
    assert all(" heuristic " in line for line in out[1:])
    assert "\x1b[" not in "".join(out)  # no swatch when stdout is not a terminal


def test_json_output_matches_library(drawn, capsys, tmp_path):
    from texsketch.color import ColorPlan, plan_colors
    from texsketch.segmentation import Regions

    sk, lb = drawn
    assert main(["colors", str(sk), "--labels", str(lb), "--seed", "4", "--json", "-"]) == 0
    plan = ColorPlan.from_dict(json.loads(capsys.readouterr().out))
    lab = np.asarray(Image.open(lb)).astype(np.int32)
    want = plan_colors(None, Regions.from_labels(lab), seed=4)
    assert plan.colors == want.colors


def test_flat_image_output(drawn, capsys, tmp_path):
    sk, lb = drawn
    out = tmp_path / "flat.png"
    assert main(["colors", str(sk), "--labels", str(lb), "--colors", "user:" + str(
        _write(tmp_path / "c.json", {"1": "#ff0000", "2": "#0000ff", "3": "#00ff00"})),
        "--flat", str(out)]) == 0
    img = np.asarray(Image.open(out).convert("RGB"))
    assert img[5, 5].tolist() == [255, 0, 0] and img[5, 40].tolist() == [0, 0, 255]
    assert img[15, 15].tolist() == [0, 255, 0] and img[0, 0].tolist() == [0, 0, 0]  # line


def _write(path, obj):
    path.write_text(json.dumps(obj))
    return path


def test_swatch_always_and_palette_spec(drawn, capsys, tmp_path):
    sk, lb = drawn
    pal = tmp_path / "p.txt"
    pal.write_text("#ff0000\n#00ff00\n#0000ff\n")
    assert main(["colors", str(sk), "--labels", str(lb), "--colors", f"palette:{pal}",
                 "--swatch", "always"]) == 0
    out = capsys.readouterr().out
    assert "\x1b[48;2;255;0;0m" in out and "\x1b[48;2;0;0;255m" in out
    assert out.count("m  palette  region") == 3


def test_segments_when_no_labels(tmp_path, capsys):
    from texsketch import samples
    from texsketch.io import save_image

    p = save_image(tmp_path / "house.png", samples.load("house"))
    assert main(["colors", str(p), "--category", "brick"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert len(out) > 5
    assert "brick (category hint; largest region)" in out[1]


@pytest.mark.parametrize(
    ("argv", "match"),
    [
        (["--colors", "rainbow"], "--colors: unknown planner 'rainbow'"),
        (["--colors", "palette:/no/such.txt"], "palette: no such file"),
        (["--colors", "reference:x.png", "--category", "sky"], "--category: not used by"),
        (["--labels", "/no/labels.png"], "--labels: no such file"),
    ],
)
def test_user_errors_exit_2(drawn, capsys, argv, match):
    sk, lb = drawn
    extra = [] if "--labels" in argv else ["--labels", str(lb)]
    assert main(["colors", str(sk), *extra, *argv]) == 2
    err = capsys.readouterr().err
    assert err.startswith("texsketch colors: error: ") and match in err
    assert "Traceback" not in err


@pytest.mark.slow
def test_vlm_through_the_cli(drawn, capsys, tmp_path):
    from vlm_server import ChatServer, answer

    sk, lb = drawn

    def reply(body, n):
        if n == 0:
            return ("content", answer("left panel", 30, 60, 50, why="warm"))
        return ("content", "no idea")

    with ChatServer(reply) as srv:
        code = main(["colors", str(sk), "--labels", str(lb), "--colors", "vlm",
                     "--vlm-url", srv.base_url, "--vlm-model", "qwen-test",
                     "--vlm-cache", str(tmp_path / "cache")])
    assert code == 0
    assert srv.requests[0]["model"] == "qwen-test"
    cap = capsys.readouterr()
    lines = cap.out.splitlines()
    assert "left panel" in lines[1] and " vlm " in lines[1]
    assert all(" fallback " in line for line in lines[2:])
    assert "2 region(s) fell back to the offline planner" in cap.err
