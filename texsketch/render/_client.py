"""The Blender worker client: starts ``_worker.py`` in Blender's environment and talks to it.

Blender runs in its own process and environment (bpy 5.0.1 needs numpy < 2): the
worker :mod:`texsketch.render._worker` is started with ``.venv-blender/bin/python``
(``make blender`` creates it) or with the Blender executable that ``TEXSKETCH_BLENDER``
names. Requests and answers are JSON lines on the worker's stdin/stdout, arrays travel
as ``.npy`` files. A crash or a hang (timeout) of the worker becomes a
:class:`BlenderError` naming the image; the worker is restarted on the next request and
the main process carries on.
"""

from __future__ import annotations

import atexit
import json
import os
import queue
import shlex
import shutil
import subprocess
import tempfile
import threading
import time
from collections.abc import Mapping
from pathlib import Path
from typing import Any, BinaryIO

import numpy as np
from numpy.typing import ArrayLike

from ..errors import InputError
from ._params import OSL_DIR

__all__ = ["BlenderError", "BlenderWorker", "blender_command", "default_worker", "MISSING",
           "RENDER_TIMEOUT", "WORKER"]

WORKER = Path(__file__).with_name("_worker.py")
#: The source tree's root (``make blender`` creates ``.venv-blender`` there); in an
#: installed package, the folder holding it (which has no ``.venv-blender``).
_ROOT = Path(__file__).resolve().parents[2]
#: the one line shown when no Blender can be found
MISSING = ("renderer 'blender': no Blender environment; create it with `make blender` "
           "(bpy 5.0.1 in .venv-blender) or set TEXSKETCH_BLENDER to a Blender executable")
#: seconds a render may take before the worker counts as hung
RENDER_TIMEOUT = float(os.environ.get("TEXSKETCH_BLENDER_TIMEOUT", "600"))


class BlenderError(InputError):
    """The Blender worker is missing, crashed, hung or refused a request (one line).

    An :class:`~texsketch.errors.InputError`, so the CLI reports it in one line (exit 2)
    and a batch carries on with the next image.
    """


def blender_command() -> list[str]:
    """The command that starts the worker.

    ``TEXSKETCH_BLENDER`` (a Blender executable, run headless with the worker script)
    or ``.venv-blender``'s Python (``TEXSKETCH_BLENDER_PYTHON`` overrides its path).

    Returns
    -------
    list of str
        The argument vector.

    Raises
    ------
    BlenderError
        Neither names an existing file (the message says how to create the environment).

    Examples
    --------
    >>> import os, sys
    >>> saved = dict(os.environ)
    >>> _ = os.environ.pop("TEXSKETCH_BLENDER", None)
    >>> os.environ["TEXSKETCH_BLENDER_PYTHON"] = sys.executable
    >>> cmd = blender_command()
    >>> cmd[0] == sys.executable, Path(cmd[1]).name
    (True, '_worker.py')
    >>> os.environ["TEXSKETCH_BLENDER_PYTHON"] = "/nonexistent/python"
    >>> blender_command()
    Traceback (most recent call last):
    ...
    texsketch.render._client.BlenderError: renderer 'blender': no Blender environment; ...
    >>> os.environ.clear(); os.environ.update(saved)
    """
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

    Requests are serialised (threads may share a worker); a crash or a hang becomes a
    :class:`BlenderError` and the next request starts a new process. Use it as a context
    manager, or :func:`default_worker` for the process-wide one.

    Parameters
    ----------
    threads : int
        Cycles render threads (0 = all cores).
    timeout : float
        Seconds one request may take.

    Attributes
    ----------
    proc : subprocess.Popen or None
        The running worker, if any.
    startup : float or None
        Seconds the last start took.
    version : str or None
        Blender's version string, once started.

    See Also
    --------
    render_layers : Renders an image with it.
    """

    def __init__(self, threads: int = 0, timeout: float = RENDER_TIMEOUT) -> None:
        self.threads = int(threads)
        self.timeout = float(timeout)
        self.proc: subprocess.Popen[str] | None = None
        self.startup: float | None = None
        self.version: str | None = None
        self._answers: queue.Queue[dict[str, Any] | None] = queue.Queue()
        self._tmp = Path(tempfile.mkdtemp(prefix="texsketch-blender-"))
        self._compiled: dict[tuple[str, tuple[int, ...]], Path] = {}
        self._count = 0
        self._log: BinaryIO | None = None
        self._lock = threading.RLock()  # one request at a time (threads may share a worker)

    # process management -------------------------------------------------------------------
    def start(self) -> None:
        """Start the worker unless it is running, and wait until Blender is ready.

        Raises
        ------
        BlenderError
            No Blender environment, or Blender failed to start.
        """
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
        try:
            msg = self._answers.get(timeout=300.0)
        except queue.Empty:
            msg = {"ok": False, "error": f"{shlex.join(cmd)} did not answer within 300 s"}
        if msg is None or (msg.get("ok") and not msg.get("ready")):
            code = self.proc.poll()
            if msg is None and code is None:  # its output closed: it is exiting, reap it
                try:
                    code = self.proc.wait(timeout=5.0)
                except subprocess.TimeoutExpired:
                    code = None
            tail = self._tail()
            self.close()
            raise BlenderError(
                f"renderer 'blender': {shlex.join(cmd[:1])} "
                + (f"exited (code {code})" if code is not None else "is running")
                + " without the texsketch worker's handshake: it is not Blender's Python "
                "with bpy (.venv-blender) nor a Blender executable (TEXSKETCH_BLENDER), or it "
                "did not run texsketch/render/_worker.py" + (f" ({tail})" if tail else ""))
        if not msg.get("ok"):
            self.close()
            raise BlenderError(f"renderer 'blender': {msg.get('error')}")
        self.startup = time.perf_counter() - t0
        self.version = msg.get("blender")
        self._compiled = {}

    @staticmethod
    def _read(proc: subprocess.Popen[str], answers: queue.Queue[dict[str, Any] | None]) -> None:
        for line in proc.stdout or ():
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

    def _wait(self, what: str, timeout: float) -> dict[str, Any]:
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

    def request(self, what: str, timeout: float | None = None, **msg: Any) -> dict[str, Any]:
        """Send one request to the worker (starting it if needed) and wait for the answer.

        Parameters
        ----------
        what : str
            What the request is for (an image name), for error messages.
        timeout : float, optional
            Seconds to wait; the worker's ``timeout`` by default.
        **msg
            The request: ``op`` and its fields (see :mod:`texsketch.render._worker`).

        Returns
        -------
        dict
            The answer, with ``ok`` true.

        Raises
        ------
        BlenderError
            The worker refused the request, crashed or did not answer in time.
        """
        with self._lock:
            return self._request(what, timeout, msg)

    def _request(self, what: str, timeout: float | None, msg: dict[str, Any]) -> dict[str, Any]:
        self.start()
        proc = self.proc
        if proc is None or proc.stdin is None:
            raise BlenderError(f"{what}: the Blender worker is not running")
        try:
            proc.stdin.write(json.dumps(msg) + "\n")
            proc.stdin.flush()
        except (BrokenPipeError, OSError):
            self._wait(what, 5.0)  # reports the exit
            raise BlenderError(f"{what}: the Blender worker is gone") from None
        ans = self._wait(what, self.timeout if timeout is None else timeout)
        if not ans.get("ok"):
            raise BlenderError(f"{what}: {ans.get('error')}")
        return ans

    def close(self) -> None:
        """Stop the worker (asked to quit, killed after 10 s); the next request restarts it."""
        proc, self.proc = self.proc, None
        if proc is not None:
            if proc.poll() is None:
                try:
                    if proc.stdin is not None:
                        proc.stdin.write(json.dumps({"op": "quit"}) + "\n")
                        proc.stdin.flush()
                    proc.wait(timeout=10)
                except (OSError, subprocess.TimeoutExpired, ValueError):
                    proc.kill()
                    proc.wait()
            for f in (proc.stdin, proc.stdout):
                try:
                    if f is not None:
                        f.close()
                except OSError:
                    pass
        if self._log is not None:
            self._log.close()
            self._log = None

    def __enter__(self) -> BlenderWorker:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
        shutil.rmtree(self._tmp, ignore_errors=True)

    # shaders and images -------------------------------------------------------------------
    def compile(self, source: Path | str, what: str | None = None) -> Path:
        """Compile an ``.osl`` file (with Blender's OSL compiler) to a cached ``.oso``.

        The cache key is the file and the modification times of it and of ``lib/*.h``
        beside it, so an edited shader is compiled again.

        Parameters
        ----------
        source : path-like
            The ``.osl`` file.
        what : str, optional
            For error messages; the file name by default.

        Returns
        -------
        Path
            The compiled ``.oso`` (in the worker's temporary folder).

        Raises
        ------
        BlenderError
            The compiler's message, when compilation fails.
        """
        with self._lock:
            return self._compile(source, what)

    def _compile(self, source: Path | str, what: str | None) -> Path:
        source = Path(source).resolve()
        if not source.is_file():
            hint = ("texsketch's own shader is missing: the installation is incomplete, "
                    "reinstall texsketch" if source.parent == OSL_DIR else
                    "give the path of an .osl file")
            raise BlenderError(f"{source}: no such OSL shader ({hint})")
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

    def render(self, shader: Path | str, width: int, height: int, params: Mapping[str, Any],
               textures: Mapping[str, ArrayLike], name: str = "image") -> np.ndarray:
        """Render ``shader`` on a ``width`` × ``height`` plane, one sample per pixel.

        Parameters
        ----------
        shader : path-like
            An ``.osl`` file (compiled on first use) or an ``.oso``.
        width, height : int
            Image size, px.
        params : dict of str to int or float
            Shader parameters (:func:`style_params` and the seeds).
        textures : dict of str to array_like
            String parameters of the shader → (H, W) or (H, W, C) float arrays, passed
            as float EXR textures.
        name : str
            The image's name, for error messages.

        Returns
        -------
        (H, W, 3) ndarray of float32
            The rendered RGB, row 0 on top.

        Raises
        ------
        BlenderError
            The worker failed (the message names ``name``).
        """
        with self._lock:
            return self._render(shader, width, height, params, textures, name)

    def _render(self, shader: Path | str, width: int, height: int, params: Mapping[str, Any],
                textures: Mapping[str, ArrayLike], name: str) -> np.ndarray:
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
    """The process-wide worker (started on first use, stopped at exit).

    Returns
    -------
    BlenderWorker
        The same object on every call; no process runs until its first request.

    Examples
    --------
    >>> default_worker() is default_worker()
    True
    """
    global _DEFAULT
    if _DEFAULT is None:
        _DEFAULT = BlenderWorker()
        atexit.register(_DEFAULT.__exit__, None, None, None)
    return _DEFAULT

