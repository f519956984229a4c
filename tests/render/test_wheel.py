"""The shader ships with the package: a wheel installed in a fresh venv renders through Blender.

Copies the checkout's files (``git ls-files``: no stale ``build/`` or ``*.egg-info``
gets in), builds its sdist and from that the wheel (``uv build``), installs the wheel
without dependencies into a temporary venv whose only other path is the test
environment's site-packages (its editable texsketch is not on it: ``.pth`` files on an
added path are not processed), and renders one small image with ``renderer="blender"``
from that install, far from the source tree. The image must match the NumPy mirror
within the parity tests' hardfail.
"""

import json
import os
import shutil
import subprocess
import sys
import sysconfig
from pathlib import Path

import numpy as np
import pytest

from texsketch.render import PARITY, BlenderError, blender_command

ROOT = Path(__file__).resolve().parents[2]

SCRIPT = """
import json, sys
import numpy as np
import texsketch
from texsketch import colorize, samples
img = samples.load("flower")[::4, ::4].copy()
r = colorize(img, style="inkwash", seed=2, renderer="blender")
np.save(sys.argv[1], r.image)
print(json.dumps({"file": texsketch.__file__, "renderer": r.provenance["renderer"]}))
"""


def _uv() -> str:
    here = Path(sys.executable).with_name("uv")
    uv = str(here) if here.is_file() else shutil.which("uv")
    if not uv:
        pytest.fail("uv is needed to build the wheel (make installs it into .venv)")
    return uv


@pytest.mark.slow
def test_an_installed_wheel_renders_through_blender(tmp_path):
    try:
        blender = blender_command()
    except BlenderError as e:
        if os.environ.get("TEXSKETCH_REQUIRE_BLENDER"):
            pytest.fail(str(e))
        pytest.skip(str(e))
    uv = _uv()
    src, dist = tmp_path / "src", tmp_path / "dist"
    files = subprocess.run(["git", "-C", str(ROOT), "ls-files", "-z", "--cached", "--others",
                            "--exclude-standard"], check=True, capture_output=True).stdout
    for name in filter(None, files.decode().split("\0")):
        a, b = ROOT / name, src / name
        if a.is_symlink() or a.is_file():  # links kept as links (texsketch/osl -> ../osl)
            b.parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(a, b, follow_symlinks=False)
    subprocess.run([uv, "build", "--quiet", "--out-dir", str(dist), str(src)],
                   check=True, capture_output=True, timeout=300)
    (wheel,) = dist.glob("texsketch-*.whl")
    venv = tmp_path / "venv"
    subprocess.run([uv, "venv", "--quiet", "--python", sys.executable, str(venv)], check=True,
                   capture_output=True, timeout=120)
    py = venv / "bin" / "python"
    subprocess.run([uv, "pip", "install", "--quiet", "--no-deps", "--python", str(py),
                    str(wheel)], check=True, capture_output=True, timeout=300)
    site = subprocess.run([str(py), "-c", "import sysconfig; print(sysconfig.get_paths()"
                           "['purelib'])"], check=True, capture_output=True, text=True)
    # the dependencies from this environment, without its editable texsketch
    Path(site.stdout.strip(), "deps.pth").write_text(sysconfig.get_paths()["purelib"] + "\n")
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    if "TEXSKETCH_BLENDER" not in env:  # the installed package has no .venv-blender beside it
        env["TEXSKETCH_BLENDER_PYTHON"] = blender[0]
    out = tmp_path / "img.npy"
    run = subprocess.run([str(py), "-c", SCRIPT, str(out)], cwd=tmp_path, env=env,
                         capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stderr[-2000:]
    info = json.loads(run.stdout.strip().splitlines()[-1])
    assert Path(info["file"]).is_relative_to(venv), info  # the wheel's texsketch, not ours
    assert info["renderer"] == "blender"
    assert (Path(info["file"]).parent / "osl" / "texsketch.osl").is_file()

    from texsketch import colorize, samples

    ref = colorize(samples.load("flower")[::4, ::4].copy(), style="inkwash", seed=2).image
    got = np.load(out)
    assert got.shape == ref.shape
    assert np.abs(got.astype(int) - ref.astype(int)).max() <= round(PARITY["hardfail"] * 255)
