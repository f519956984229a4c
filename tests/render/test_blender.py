"""The OSL shader in Blender against the NumPy mirror (issue #13).

Runs the real worker (``.venv-blender``, created by ``make blender``; ``make test``
creates it and sets TEXSKETCH_REQUIRE_BLENDER=1 so that a missing environment fails
instead of skipping). Vocabulary of OSL's test suite: failthresh, failpercent, hardfail
(``texsketch.render.PARITY``).
"""

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from texsketch.render import (
    MISSING,
    OSL_DIR,
    PARITY,
    BlenderError,
    BlenderWorker,
    blender_command,
    compare_images,
    param_block,
    render_layers,
)
from texsketch.styles import load_style, preset_names
from texsketch.stylization import (
    fbm,
    gabor_geometry,
    gabor_noise,
    hash2,
    simplex2,
    stylize,
    to_unit,
)

DEBUG = OSL_DIR / "debug_noise.osl"
FAILURES = Path(os.environ.get("TEXSKETCH_PARITY_OUT", "out/parity-failures"))


def _have_blender() -> str | None:
    try:
        blender_command()
    except BlenderError as e:
        return str(e)
    return None


@pytest.fixture(scope="module")
def worker():
    why = _have_blender()
    if why:
        if os.environ.get("TEXSKETCH_REQUIRE_BLENDER"):
            pytest.fail(why)
        pytest.skip(why)
    with BlenderWorker() as w:
        yield w


def test_param_block_is_generated_from_style():
    text = (OSL_DIR / "lib" / "style_params.h").read_text("utf-8")
    assert text == param_block(), "run `python -m texsketch.render --write-params`"


def test_missing_environment_is_one_clear_line(monkeypatch, tmp_path):
    from texsketch import colorize

    monkeypatch.delenv("TEXSKETCH_BLENDER", raising=False)
    monkeypatch.setenv("TEXSKETCH_BLENDER_PYTHON", str(tmp_path / "none" / "python"))
    with pytest.raises(BlenderError, match="make blender"):
        colorize(np.ones((32, 32), np.float32), renderer="blender")
    env = dict(os.environ, TEXSKETCH_BLENDER_PYTHON=str(tmp_path / "none" / "python"))
    env.pop("TEXSKETCH_BLENDER", None)
    from texsketch import samples
    from texsketch.io import save_image

    save_image(tmp_path / "in.png", (samples.load("house") * 255).astype(np.uint8))
    r = subprocess.run([sys.executable, "-m", "texsketch", "colorize", str(tmp_path / "in.png"),
                        "-o", str(tmp_path / "out"), "--renderer", "blender"],
                       capture_output=True, text=True, env=env, timeout=300)
    assert r.returncode == 2
    assert MISSING in r.stderr + r.stdout and "Traceback" not in r.stderr


@pytest.mark.parametrize("name", sorted(p.name for p in OSL_DIR.glob("*.osl")))
def test_every_osl_compiles(worker, name):
    try:
        worker.compile(OSL_DIR / name)
    except BlenderError as e:
        pytest.fail(f"{name} does not compile: {e}")


def test_compiler_message_on_failure(worker, tmp_path):
    bad = tmp_path / "bad.osl"
    bad.write_text("shader bad(output color C = 0) { C = undefined_thing; }\n")
    with pytest.raises(BlenderError, match="undefined_thing"):
        worker.compile(bad)


@pytest.mark.parametrize("shape", [(23, 37), (64, 64), (5, 130)])
def test_uv_pixel_mapping_exact(worker, shape):
    """A texture whose texels hold their own (column, row) comes back unchanged."""
    h, w = shape
    tex = np.zeros((h, w, 3), np.float32)
    tex[..., 0] = np.arange(w)[None]
    tex[..., 1] = np.arange(h)[:, None]
    tex[..., 2] = np.float32(0.123456789) + np.arange(h * w).reshape(h, w) * np.float32(1e-3)
    out = worker.render(DEBUG, w, h, {"mode": 3}, {"tex": tex}, name="mapping")
    assert out.shape == (h, w, 3)
    assert np.array_equal(out, tex)


def test_hash_bit_exact(worker):
    h, w = 48, 61
    out = worker.render(DEBUG, w, h, {"mode": 0, "seed": 12345}, {}, name="hash")
    ref = hash2(np.arange(w)[None], np.arange(h)[:, None], 12345)
    assert np.array_equal(out[..., 0], to_unit(ref))
    assert np.array_equal(out[..., 1].astype(np.uint32), ref & np.uint32(0xFFFF))
    assert np.array_equal(out[..., 2].astype(np.uint32), ref >> np.uint32(16))


@pytest.mark.parametrize("seed", [0, 777, 2**31 - 1])
def test_simplex_and_fbm_parity(worker, seed):
    h, w = 40, 52
    out = worker.render(DEBUG, w, h, {"mode": 1, "seed": seed, "scale": 7.3, "octaves": 3},
                        {}, name="simplex")
    yy, xx = np.mgrid[0:h, 0:w].astype(np.float32)
    np.testing.assert_allclose(out[..., 0], simplex2(xx / 7.3, yy / 7.3, seed), atol=1e-5)
    np.testing.assert_allclose(out[..., 1], fbm(xx / 7.3, yy / 7.3, seed, octaves=3),
                               atol=1e-5)
    assert np.std(out[..., 0]) > 0.1  # a real noise, not a constant


@pytest.mark.parametrize("freq,theta,impulses", [(0.32, 0.0, 6), (0.16, 1.1, 8), (0.05, 2.3, 4)])
def test_gabor_parity(worker, freq, theta, impulses):
    h, w = 45, 58
    geo = gabor_geometry(freq, 0.7, impulses)
    params = {"mode": 2, "seed": 99, "frequency": freq, "theta": theta, "impulses": impulses,
              "gabor_a": geo["a"], "gabor_cell": geo["cell"], "gabor_r2max": geo["r2max"],
              "gabor_scale": geo["scale"]}
    out = worker.render(DEBUG, w, h, params, {}, name="gabor")
    ref = gabor_noise((h, w), frequency=freq, orientation=theta, bandwidth=0.7,
                      impulses_per_cell=impulses, seed=99)
    np.testing.assert_allclose(out[..., 0], ref, atol=1e-5)
    assert np.std(ref) > 0.05


def _scene(name, size):
    from texsketch import colorize
    from texsketch.bench import scaled_sample

    return colorize(scaled_sample(name, size), seed=3)


@pytest.fixture(scope="module")
def scenes():
    return {}


@pytest.mark.slow
@pytest.mark.parametrize("size", [128, 256])
@pytest.mark.parametrize("sample", ["house", "cat_face", "flower"])
def test_whole_image_parity(worker, scenes, sample, size):
    """Every preset: Blender vs NumPy within PARITY; a diff image is saved on failure."""
    key = (sample, size)
    if key not in scenes:
        scenes[key] = _scene(sample, size)
    r = scenes[key]
    failed = []
    for style in preset_names():
        ref = stylize(r.regions, r.plan, r.fields, style, seed=11)
        got = render_layers(r.regions, r.plan, r.fields, style, seed=11, worker=worker,
                            name=f"{sample}-{size}-{style}")
        assert np.array_equal(got.labels, ref.labels)
        cmp = compare_images(got.rgb, ref.rgb)
        if not cmp["ok"]:
            from texsketch.io import save_image

            FAILURES.mkdir(parents=True, exist_ok=True)
            diff = np.clip(cmp["diff"] / PARITY["hardfail"], 0, 1)
            path = FAILURES / f"{sample}-{size}-{style}-diff.png"
            save_image(path, np.rint(diff * 255).astype(np.uint8))
            failed.append(f"{style}: max {cmp['max'] * 255:.2f}/255, "
                          f"{cmp['percent']:.3f}% > failthresh (diff: {path})")
    assert not failed, "; ".join(failed)


def test_hang_and_crash_become_errors_and_the_worker_restarts(worker):
    tex = {"tex": np.zeros((8, 8, 3), np.float32)}
    worker.timeout, saved = 1e-3, worker.timeout
    try:
        with pytest.raises(BlenderError, match="hung-image.*did not answer"):
            worker.render(DEBUG, 8, 8, {"mode": 3}, tex, name="hung-image")
    finally:
        worker.timeout = saved
    worker.render(DEBUG, 8, 8, {"mode": 3}, tex, name="warm")  # compiled and running
    worker.proc.kill()  # Blender dies while it holds the next request
    worker.proc.wait()
    start = worker.start
    worker.start = lambda: None
    try:
        with pytest.raises(BlenderError, match="crashed-image.*exited"):
            worker.render(DEBUG, 8, 8, {"mode": 3}, tex, name="crashed-image")
    finally:
        worker.start = start
    assert worker.proc is None
    out = worker.render(DEBUG, 8, 8, {"mode": 3}, tex, name="after")
    assert np.array_equal(out, tex["tex"])


def test_colorize_with_blender_renderer(worker, monkeypatch):
    import texsketch.render._client as client
    from texsketch import colorize, samples

    monkeypatch.setattr(client, "_DEFAULT", worker)
    img = samples.load("flower")[::4, ::4].copy()
    a = colorize(img, style="cel", seed=2, renderer="blender")
    b = colorize(img, style="cel", seed=2)
    assert a.provenance["renderer"] == "blender"
    d = np.abs(a.image.astype(int) - b.image.astype(int))
    assert d.max() <= 2


def test_exported_blend_renders_the_same_image(worker, tmp_path):
    """The .blend of python -m texsketch.render is self-contained: moved to another folder
    and opened by a fresh bpy process, F12 (render with the compositor) gives colorize's
    final image; without its textures/ folder, unpacking the packed images restores it."""
    from PIL import Image

    from texsketch import colorize
    from texsketch.bench import scaled_sample
    from texsketch.render import export_blend

    cmd = blender_command()
    if not cmd[-1].endswith("_worker.py"):
        pytest.skip("TEXSKETCH_BLENDER: the check runs with .venv-blender's bpy")
    r = colorize(scaled_sample("cat_face", 96), style="base", seed=1)
    shader_seed = r.provenance["stage_seeds"]["shader"]
    blend = export_blend(r.regions, r.plan, r.fields, tmp_path / "scene", r.style,
                         seed=shader_seed, sketch=r.sketch, worker=worker)
    assert sorted(p.name for p in (tmp_path / "scene").iterdir()) == ["texsketch.blend",
                                                                     "textures"]
    # nothing in it names the folder it was written to
    assert str(tmp_path / "scene").encode() not in blend.read_bytes()
    moved = tmp_path / "elsewhere" / "copy"
    moved.parent.mkdir()
    shutil.move(tmp_path / "scene", moved)
    script = tmp_path / "open.py"
    script.write_text(
        "import os, sys, json, bpy\n"
        f"bpy.ops.wm.open_mainfile(filepath={str(moved / blend.name)!r})\n"
        "if sys.argv[-1] == 'unpack':\n"
        "    bpy.ops.file.unpack_all(method='WRITE_ORIGINAL')\n"
        "node = next(n for n in bpy.data.materials['texsketch'].node_tree.nodes\n"
        "            if n.bl_idname == 'ShaderNodeScript')\n"
        "info = {'mode': node.mode, 'bytecode': bool(node.bytecode),\n"
        "        'packed': sorted(i.name for i in bpy.data.images if i.packed_file),\n"
        "        'texts': sorted(t.name for t in bpy.data.texts),\n"
        "        'missing': sorted(p for p in bpy.utils.blend_paths(absolute=True)\n"
        "                          if not os.path.exists(p))}\n"
        "print('@info ' + json.dumps(info))\n"
        "bpy.context.scene.render.filepath = sys.argv[-2]\n"
        "bpy.ops.render.render(write_still=True)\n"
        "os._exit(0)\n")

    def f12(out, *extra):
        p = subprocess.run([cmd[0], str(script), str(out), *extra], capture_output=True,
                           text=True, timeout=300)
        assert p.returncode == 0, p.stderr[-2000:]
        info = json.loads(next(x for x in p.stdout.splitlines()
                               if x.startswith("@info "))[6:])
        with Image.open(out) as im:
            return info, np.asarray(im.convert("RGB"))

    info, got = f12(tmp_path / "f12.png", "open")
    assert info["mode"] == "INTERNAL" and info["bytecode"] and info["missing"] == []
    assert info["texts"] == ["texsketch.osl"]
    assert info["packed"] == [f"texsketch_{k}" for k in
                              ("baked", "base", "fields", "maps", "masks", "paper", "post")]
    ok = compare_images(got / 255.0, r.image / 255.0)
    assert ok["ok"], (ok["max"] * 255, ok["percent"])
    # the .blend alone: its packed images are written back where the shader reads them
    shutil.rmtree(moved / "textures")
    info, again = f12(tmp_path / "unpacked.png", "unpack")
    assert info["missing"] == [] and (moved / "textures" / "base.exr").is_file()
    assert np.array_equal(again, got)


@pytest.mark.slow
def test_sampled_styles_parity(worker, scenes):
    """Styles of the style sampler (issue #22), one per family, within PARITY at 128²."""
    from texsketch.figures import sampled_styles

    key = ("cat_face", 128)
    if key not in scenes:
        scenes[key] = _scene(*key)
    r = scenes[key]
    failed = []
    for st in sampled_styles(len(preset_names()), seed=5, families=preset_names()):
        ref = stylize(r.regions, r.plan, r.fields, st, seed=11)
        got = render_layers(r.regions, r.plan, r.fields, st, seed=11, worker=worker,
                            name=f"sampled-{st.name}")
        cmp = compare_images(got.rgb, ref.rgb)
        if not cmp["ok"]:
            failed.append(f"{st.name}: max {cmp['max'] * 255:.2f}/255")
    assert not failed, "; ".join(failed)


@pytest.mark.slow
def test_exposed_shader_constants_parity(worker, scenes):
    """The settings that were constants in both renderers (#20, #22), away from their
    defaults: Blender vs NumPy within PARITY, and each one changes the image."""
    key = ("cat_face", 128)
    if key not in scenes:
        scenes[key] = _scene(*key)
    r = scenes[key]
    changes = {"marker": {"marker_streak": 0.3, "marker_streak_width": 4.0,
                          "marker_streak_length": 20.0},
               "watercolor": {"wash_gain": 4.0, "dot_r_min": 0.8,
                              "stroke_strength_min": 0.1}}
    failed = []
    for preset, kw in changes.items():
        st = load_style(preset, **kw)
        ref = stylize(r.regions, r.plan, r.fields, st, seed=11)
        assert not np.array_equal(ref.rgb, stylize(r.regions, r.plan, r.fields, preset,
                                                   seed=11).rgb)
        got = render_layers(r.regions, r.plan, r.fields, st, seed=11, worker=worker,
                            name=f"constants-{preset}")
        cmp = compare_images(got.rgb, ref.rgb)
        if not cmp["ok"]:
            failed.append(f"{preset} {kw}: max {cmp['max'] * 255:.2f}/255")
    assert not failed, "; ".join(failed)


def test_a_program_that_is_not_blender_is_named(monkeypatch, tmp_path):
    """TEXSKETCH_BLENDER pointing at another program: one line naming it and the handshake."""
    true = shutil.which("true")
    if true is None:
        pytest.skip("no 'true' program")
    monkeypatch.setenv("TEXSKETCH_BLENDER", true)
    with BlenderWorker() as w, pytest.raises(BlenderError) as e:
        w.start()
    msg = str(e.value)
    assert "\n" not in msg and true in msg and "handshake" in msg and "exited (code 0)" in msg


def test_a_missing_shader_is_one_line(worker, tmp_path):
    with pytest.raises(BlenderError, match="no such OSL shader"):
        worker.compile(tmp_path / "gone" / "texsketch.osl")
    # the package's own shader folder: the installation is broken, say so
    with pytest.raises(BlenderError, match=r"no such OSL shader \(texsketch's own shader is "
                       r"missing: the installation is incomplete, reinstall texsketch\)$"):
        worker.compile(OSL_DIR / "gone.osl")
