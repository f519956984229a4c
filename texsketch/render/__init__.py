"""The Blender renderer: §3.4 as the OSL shader of ``osl/`` rendered by Cycles.

Blender runs in its own process and environment (bpy 5.0.1 needs numpy < 2): the
worker :mod:`texsketch.render._worker` is started with ``.venv-blender/bin/python``
(``make blender`` creates it) or with the Blender executable that ``TEXSKETCH_BLENDER``
names. Inputs are baked by :func:`texsketch.stylization.prepare` — the same function
the NumPy renderer uses — and exchanged as ``.npy`` files; requests and answers are
JSON lines on the worker's stdin/stdout. A crash or a hang (timeout) of the worker
becomes a :class:`BlenderError` naming the image; the worker is restarted on the next
request and the main process carries on.
"""

from __future__ import annotations

import atexit
import json
import os
import queue
import shutil
import subprocess
import tempfile
import threading
import time
from pathlib import Path

import numpy as np

from ..errors import InputError
from ._params import GABOR_MAX, OSL_DIR, param_block, style_params

__all__ = ["PARITY", "compare_images", "shader_textures", "export_blend", "BlenderError",
           "BlenderWorker", "render_layers", "blender_command", "default_worker",
           "style_params", "param_block", "GABOR_MAX", "OSL_DIR", "SHADER", "MISSING"]

SHADER = OSL_DIR / "texsketch.osl"
WORKER = Path(__file__).with_name("_worker.py")
_ROOT = OSL_DIR.parent
#: the one line shown when no Blender can be found
MISSING = ("renderer 'blender': no Blender environment; create it with `make blender` "
           "(bpy 5.0.1 in .venv-blender) or set TEXSKETCH_BLENDER to a Blender executable")
#: seconds a render may take before the worker counts as hung
RENDER_TIMEOUT = float(os.environ.get("TEXSKETCH_BLENDER_TIMEOUT", "600"))


#: Whole-image parity of the two renderers, in the vocabulary of OSL's test suite: a
#: comparison fails if more than ``failpercent`` % of the pixels differ by more than
#: ``failthresh`` (any channel, on the 0–1 scale) or any pixel by more than ``hardfail``.
#: 2/255 is one step of the 8-bit output either way of a rounding boundary; 16/255 allows
#: a rare flip of a quantisation level or of a primitive's region at an exact tie, but no
#: missing stroke or wrong colour. Measured: max 0.002/255 on the bundled samples.
PARITY = {"failthresh": 2 / 255, "failpercent": 1.0, "hardfail": 16 / 255}


def compare_images(a, b, *, failthresh=PARITY["failthresh"],
                   failpercent=PARITY["failpercent"], hardfail=PARITY["hardfail"]) -> dict:
    """Per-pixel comparison of two (H, W, 3) float images: max and share over threshold.

    Returns ``{"ok", "max", "percent", "diff"}`` with ``diff`` the per-pixel maximum
    absolute channel difference.
    """
    d = np.abs(np.asarray(a, np.float32) - np.asarray(b, np.float32)).max(-1)
    percent = float((d > failthresh).mean() * 100)
    worst = float(d.max()) if d.size else 0.0
    return {"ok": percent <= failpercent and worst <= hardfail, "max": worst,
            "percent": percent, "diff": d}


class BlenderError(InputError):
    """The Blender worker is missing, crashed, hung or refused a request (one line)."""


def blender_command() -> list[str]:
    """The command that starts the worker: ``TEXSKETCH_BLENDER`` (a Blender executable)
    or ``.venv-blender``'s Python (``TEXSKETCH_BLENDER_PYTHON`` overrides its path)."""
    exe = os.environ.get("TEXSKETCH_BLENDER")
    if exe:
        path = shutil.which(exe) or exe
        if not Path(path).is_file():
            raise BlenderError(f"TEXSKETCH_BLENDER={exe}: no such executable")
        return [path, "-b", "--factory-startup", "--python-exit-code", "1", "--python",
                str(WORKER), "--"]
    py = os.environ.get("TEXSKETCH_BLENDER_PYTHON") or str(_ROOT / ".venv-blender" / "bin"
                                                           / "python")
    if not Path(py).is_file():
        raise BlenderError(MISSING)
    return [py, str(WORKER)]


class BlenderWorker:
    """One Blender worker process, started on first use and restarted after a failure.

    Parameters
    ----------
    threads : int
        Cycles render threads (0 = all cores).
    timeout : float
        Seconds one request may take.
    """

    def __init__(self, threads: int = 0, timeout: float = RENDER_TIMEOUT):
        self.threads = int(threads)
        self.timeout = float(timeout)
        self.proc = None
        self.startup = None
        self.version = None
        self._answers: queue.Queue = queue.Queue()
        self._tmp = Path(tempfile.mkdtemp(prefix="texsketch-blender-"))
        self._compiled: dict = {}
        self._count = 0
        self._log = None
        self._lock = threading.RLock()  # one request at a time (threads may share a worker)

    # process management -------------------------------------------------------------------
    def start(self) -> None:
        if self.proc is not None and self.proc.poll() is None:
            return
        cmd = blender_command()
        env = dict(os.environ, TEXSKETCH_BLENDER_THREADS=str(self.threads))
        self._log = open(self._tmp / "worker.log", "ab")  # noqa: SIM115 - lives with proc
        t0 = time.perf_counter()
        self.proc = subprocess.Popen(cmd, stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                     stderr=self._log, env=env, text=True, bufsize=1)
        self._answers = queue.Queue()
        threading.Thread(target=self._read, args=(self.proc, self._answers),
                         daemon=True).start()
        msg = self._wait("starting Blender", 300.0)
        if not msg.get("ok"):
            self.close()
            raise BlenderError(f"renderer 'blender': {msg.get('error')}")
        self.startup = time.perf_counter() - t0
        self.version = msg.get("blender")
        self._compiled = {}

    @staticmethod
    def _read(proc, answers):
        for line in proc.stdout:
            if line.startswith("@texsketch "):
                try:
                    answers.put(json.loads(line[len("@texsketch "):]))
                except json.JSONDecodeError:
                    answers.put({"ok": False, "error": f"bad answer {line.strip()!r}"})
        answers.put(None)  # end of output: the worker exited

    def _tail(self) -> str:
        try:
            text = (self._tmp / "worker.log").read_text("utf-8", "replace").strip()
        except OSError:
            return ""
        lines = [x.strip() for x in text.splitlines() if "rror" in x]
        return lines[-1][:300] if lines else ""

    def _wait(self, what: str, timeout: float) -> dict:
        try:
            msg = self._answers.get(timeout=timeout)
        except queue.Empty:
            self.close()
            raise BlenderError(f"{what}: Blender did not answer within {timeout:.0f} s "
                               "(worker stopped; it restarts on the next image)") from None
        if msg is None:
            code = self.proc.wait() if self.proc else None
            tail = self._tail()
            self.close()
            raise BlenderError(f"{what}: the Blender worker exited (code {code})"
                               + (f": {tail}" if tail else "")
                               + "; it restarts on the next image")
        return msg

    def request(self, what: str, timeout: float | None = None, **msg) -> dict:
        """Send one request; the answer dict (``ok`` true) or a :class:`BlenderError`."""
        with self._lock:
            return self._request(what, timeout, msg)

    def _request(self, what, timeout, msg) -> dict:
        self.start()
        try:
            self.proc.stdin.write(json.dumps(msg) + "\n")
            self.proc.stdin.flush()
        except (BrokenPipeError, OSError):
            self._wait(what, 5.0)  # reports the exit
            raise BlenderError(f"{what}: the Blender worker is gone") from None
        ans = self._wait(what, self.timeout if timeout is None else timeout)
        if not ans.get("ok"):
            raise BlenderError(f"{what}: {ans.get('error')}")
        return ans

    def close(self) -> None:
        proc, self.proc = self.proc, None
        if proc is not None:
            if proc.poll() is None:
                try:
                    proc.stdin.write(json.dumps({"op": "quit"}) + "\n")
                    proc.stdin.flush()
                    proc.wait(timeout=10)
                except (OSError, subprocess.TimeoutExpired, ValueError):
                    proc.kill()
                    proc.wait()
            for f in (proc.stdin, proc.stdout):
                try:
                    f.close()
                except OSError:
                    pass
        if self._log is not None:
            self._log.close()
            self._log = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        shutil.rmtree(self._tmp, ignore_errors=True)

    # shaders and images -------------------------------------------------------------------
    def compile(self, source, what: str | None = None) -> Path:
        """Compile an ``.osl`` file (with Blender's OSL compiler) to a cached ``.oso``."""
        with self._lock:
            return self._compile(source, what)

    def _compile(self, source, what):
        source = Path(source).resolve()
        stamp = (source.stat().st_mtime_ns, *(p.stat().st_mtime_ns
                                               for p in sorted(source.parent.glob("lib/*.h"))))
        key = (str(source), stamp)
        if key in self._compiled:
            return self._compiled[key]
        oso = self._tmp / f"{source.stem}-{len(self._compiled)}.oso"
        self.request(what or source.name, timeout=300.0, op="compile", source=str(source),
                     oso=str(oso))
        self._compiled[key] = oso
        return oso

    def render(self, shader, width: int, height: int, params: dict, textures: dict,
               name: str = "image") -> np.ndarray:
        """Render ``shader`` on a ``width`` × ``height`` plane; (H, W, 3) float32 RGB.

        ``textures`` maps string parameters to arrays ((H, W) or (H, W, C) float).
        """
        with self._lock:
            return self._render(shader, width, height, params, textures, name)

    def _render(self, shader, width, height, params, textures, name):
        oso = (self.compile(shader, f"{name} ({Path(shader).name})")
               if str(shader).endswith(".osl") else Path(shader))
        self._count += 1
        job = self._tmp / f"job{self._count}"
        job.mkdir()
        try:
            tex = {}
            for k, arr in textures.items():
                p = job / f"{k}.npy"
                np.save(p, np.ascontiguousarray(arr, np.float32))
                tex[k] = str(p)
            out = job / "out.npy"
            self.request(name, op="render", shader=str(oso), width=int(width),
                         height=int(height), params=params, textures=tex, output=str(out))
            return np.load(out)
        finally:
            shutil.rmtree(job, ignore_errors=True)


_DEFAULT: BlenderWorker | None = None


def default_worker() -> BlenderWorker:
    """The process-wide worker (started on first use, stopped at exit)."""
    global _DEFAULT
    if _DEFAULT is None:
        _DEFAULT = BlenderWorker()
        atexit.register(_DEFAULT.__exit__, None, None, None)
    return _DEFAULT


def shader_textures(inputs) -> dict:
    """The four float textures of ``osl/texsketch.osl`` from baked :class:`ShaderInputs`."""
    st = np.stack
    return {
        "base_tex": st([inputs.hue, inputs.sat, inputs.light], -1),
        "fields_tex": st([inputs.labels.astype(np.float32), inputs.dir_unit, inputs.dist], -1),
        "maps_tex": st([inputs.shadow, inputs.curv, inputs.edge_dist], -1),
        "baked_tex": st([inputs.warp_noise, inputs.wash, np.zeros_like(inputs.wash)], -1),
    }


def render_layers(regions, plan, fields, style="base", *, seed: int = 0, worker=None,
                  name: str = "image"):
    """§3.4 with the OSL shader in Blender: the :class:`~texsketch.stylization.Layers`
    that :func:`texsketch.stylization.stylize` returns, ``rgb`` rendered by Cycles
    (``hsl`` converted back from it; ``components`` stay empty: the shader returns only
    the colour)."""
    from ..styles import load_style
    from ..stylization import Layers, prepare

    st = load_style(style)
    params = style_params(st)  # before any work: refuses what the shader cannot take
    inputs = prepare(regions, plan, fields, st, seed=seed)
    if int(inputs.labels.max(initial=0)) >= 1 << 24:
        raise BlenderError(f"{name}: more than 2^24 regions cannot travel as float labels")
    params.update({f"seed_{k}": inputs.seeds[k] for k in ("gabor", "dots", "strokes",
                                                          "dither")})
    h, w = inputs.labels.shape
    wk = worker or default_worker()
    rgb = wk.render(SHADER, w, h, params, shader_textures(inputs), name=name)
    if rgb.shape != (h, w, 3) or not np.isfinite(rgb).all():
        raise BlenderError(f"{name}: Blender returned an image of shape {rgb.shape} "
                           "or with non-finite values")
    from ..color import rgb_to_hsl

    rgb = np.clip(rgb, 0.0, 1.0).astype(np.float32)
    hsl = tuple(np.asarray(c, np.float32) for c in rgb_to_hsl(rgb))
    return Layers(rgb=rgb, labels=inputs.labels, hsl=hsl, components={}, seeds=inputs.seeds)


def export_blend(regions, plan, fields, folder, style="base", *, seed: int = 0, worker=None):
    """Write a ``.blend`` that renders this image with the OSL shader (open it, press F12).

    ``folder`` receives ``texsketch.blend``, the compiled ``texsketch.oso`` and the four
    input textures as float EXR (referenced by absolute path, so keep them there).
    """
    from ..styles import load_style
    from ..stylization import prepare

    st = load_style(style)
    folder = Path(folder).resolve()
    folder.mkdir(parents=True, exist_ok=True)
    params = style_params(st)
    inputs = prepare(regions, plan, fields, st, seed=seed)
    params.update({f"seed_{k}": inputs.seeds[k] for k in ("gabor", "dots", "strokes",
                                                          "dither")})
    wk = worker or default_worker()
    oso = folder / "texsketch.oso"
    shutil.copyfile(wk.compile(SHADER), oso)
    tex = {}
    for k, arr in shader_textures(inputs).items():
        p = folder / f"{k.removesuffix('_tex')}.npy"
        np.save(p, np.ascontiguousarray(arr, np.float32))
        tex[k] = str(p)
    h, w = inputs.labels.shape
    blend = folder / "texsketch.blend"
    try:
        wk.request(str(blend), op="save", shader=str(oso), width=w, height=h, params=params,
                   textures=tex, blend=str(blend))
    finally:
        for p in tex.values():
            Path(p).unlink(missing_ok=True)
    return blend
