"""The answer cache of the VLM planner: validated answers as JSON files, keyed by request.

A re-run or a resumed dataset job asks the model nothing it has answered before. The key
is the SHA-256 of the picture sent, the region mask, the model, both prompts (history
included) and the sampling settings; an entry is validated as strictly as a fresh answer
when it is read, and a bad one is deleted so that the model is asked again.
"""

from __future__ import annotations

import hashlib
import json
import os
import tempfile
from collections.abc import Mapping
from pathlib import Path
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike

from ._prompts import _TEXT_KEYS
from ._transport import MAX_REPLY_BYTES

__all__ = ["AnswerCache", "cache_key", "default_cache_dir"]


def default_cache_dir() -> Path:
    """Where answers are cached by default.

    Returns
    -------
    pathlib.Path
        ``$TEXSKETCH_CACHE_DIR/vlm``, else ``$XDG_CACHE_HOME/texsketch/vlm``, else
        ``~/.cache/texsketch/vlm``.

    Examples
    --------
    >>> import os
    >>> default_cache_dir().name
    'vlm'
    """
    root = os.environ.get("TEXSKETCH_CACHE_DIR")
    if root:
        return Path(root) / "vlm"
    xdg = os.environ.get("XDG_CACHE_HOME")
    return Path(xdg or Path.home() / ".cache") / "texsketch" / "vlm"


class AnswerCache:
    """The answer cache: one JSON file per key under ``dir`` (None: no cache).

    Parameters
    ----------
    cache_dir : str, path-like, False or None
        The folder; None for :func:`default_cache_dir`, False for no cache.
    """

    def __init__(self, cache_dir: str | os.PathLike[str] | Literal[False] | None) -> None:
        self.dir: Path | None
        if cache_dir is False:
            self.dir = None
        else:
            self.dir = Path(cache_dir) if cache_dir is not None else default_cache_dir()

    def get(self, key: str) -> dict[str, Any] | None:
        """A validated cached answer, or None; a bad entry is deleted (and re-asked).

        Parameters
        ----------
        key : str
            The entry's key (:func:`cache_key`).

        Returns
        -------
        dict or None
            The answer as :func:`~texsketch.color.vlm.parse_answer` returns it.
        """
        if self.dir is None:
            return None
        p = self.dir / key[:2] / f"{key}.json"
        try:
            raw = p.read_bytes()
        except OSError:
            return None
        try:
            if len(raw) > MAX_REPLY_BYTES:
                raise ValueError("too large")
            return _cached_answer(json.loads(raw.decode("utf-8")))
        except (ValueError, RecursionError, UnicodeDecodeError):
            p.unlink(missing_ok=True)
            return None

    def put(self, key: str, value: Mapping[str, Any]) -> None:
        """Store an entry atomically; an unwritable cache is skipped silently.

        Parameters
        ----------
        key : str
            The entry's key (:func:`cache_key`).
        value : mapping
            ``{"answer": ..., "raw": ..., "model": ...}``.
        """
        if self.dir is None:
            return
        d = self.dir / key[:2]
        try:
            d.mkdir(parents=True, exist_ok=True)
            fd, tmp = tempfile.mkstemp(dir=d, suffix=".tmp")
            with os.fdopen(fd, "w", encoding="utf-8") as f:
                json.dump(value, f, ensure_ascii=False)
            os.replace(tmp, d / f"{key}.json")
        except OSError:  # an unwritable cache must not stop the run
            pass


def _cached_answer(entry: object) -> dict[str, Any]:
    """The answer of a cache entry, checked as strictly as a fresh one (ValueError)."""
    ans = entry.get("answer") if isinstance(entry, dict) else None
    if not isinstance(ans, dict):
        raise ValueError("no answer")
    out: dict[str, Any] = {}
    for k in _TEXT_KEYS:
        if not isinstance(ans.get(k), str):
            raise ValueError(f"{k} is not a string")
        out[k] = ans[k]
    for k, hi in (("h", 360.0), ("s", 1.0), ("l", 1.0)):
        v = ans.get(k)
        if isinstance(v, bool) or not isinstance(v, int | float) or not 0.0 <= v <= hi:
            raise ValueError(f"{k} is out of range")
        out[k] = float(v)
    out["h"] %= 360.0
    return out


def cache_key(png: bytes, mask: ArrayLike, model: str, system: str, user: str,
              sampling: Mapping[str, Any]) -> str:
    """The SHA-256 key of one request: picture, mask, model, prompts and sampling.

    Parameters
    ----------
    png : bytes
        The picture sent.
    mask : array_like of bool
        The region.
    model : str
        The model name.
    system, user : str
        The prompts sent (history included).
    sampling : mapping
        The sampling settings sent (seed included).

    Returns
    -------
    str
        64 hex digits.

    Examples
    --------
    >>> import numpy as np
    >>> key = cache_key(b"png", np.ones((2, 2), bool), "m", "sys", "user", {"seed": 0})
    >>> len(key), key == cache_key(b"png", np.ones((2, 2), bool), "m", "sys", "user",
    ...                            {"seed": 1})
    (64, False)
    """
    h = hashlib.sha256()
    for part in (
        b"texsketch-vlm-1",
        png,
        np.packbits(np.asarray(mask, bool)).tobytes(),
        repr(np.asarray(mask).shape).encode(),
        model.encode(),
        system.encode(),
        user.encode(),
        json.dumps(sampling, sort_keys=True).encode(),
    ):
        h.update(len(part).to_bytes(8, "little"))
        h.update(part)
    return h.hexdigest()
