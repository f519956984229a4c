"""The paper's color planner: a vision-language model over an OpenAI-compatible API (§3.2).

For every region, largest first, the model sees the sketch with that region in a vibrant
bright red overlay with a dark red border (a PNG data URL, resized client side so that
its longer side is at most ``max_side``), the paper's system prompt and its user prompt
whose history block lists the earlier choices in processing order, and answers with
JSON ``{identified_object, palette_concept, H, S, L, rationale}``.

Robustness
    ``response_format`` ``json_schema`` is asked for first; a server that rejects it
    (HTTP 400/422, or a 5xx whose message names the response format, schema or grammar)
    is asked again with ``json_object``, then prompt-only, and the working format is kept
    for the rest of the run. Answers are parsed tolerantly (code fences,
    prose around the object) and validated strictly (H in [0, 360], S and L in [0, 100],
    all six keys, text fields strings). An invalid answer is retried with the error
    stated (quoting at most :data:`MAX_ECHO_CHARS` of it); timeouts, connection errors,
    malformed bodies (not JSON, nested too deeply), replies above :data:`MAX_REPLY_BYTES`
    (cut off unread), HTTP 408/409/429 and 5xx are retried with exponential backoff, or
    after the server's ``Retry-After``; at most ``max_retries`` retries per region. A
    region that still fails takes the offline planner's color (``source="fallback"``,
    ``error`` set).

Deadlines
    ``timeout`` bounds each request as a whole, headers and body, however slowly the
    server sends them; ``run_timeout`` bounds all the model calls of one plan. When
    every attempt for a region timed out or was refused (wrong URL, server down or
    hung), or the run deadline passed, the remaining regions fall back at once rather
    than each waiting out its retries: a hung server costs ``(max_retries + 1) ×
    timeout`` once, not per region. A rejected key (401/403) or an unknown
    model/endpoint (404) stops the run with an :class:`InputError`, since no retry can
    fix them.

Cache
    Validated answers are stored as JSON files under ``cache_dir`` (default
    ``$TEXSKETCH_CACHE_DIR/vlm`` or ``~/.cache/texsketch/vlm``), keyed by the SHA-256 of
    the image sent, the region mask, the model, both prompts (history included) and the
    sampling parameters, so a re-run or a resumed dataset job makes no model call. An
    entry is validated as strictly as a fresh answer when it is read; a bad one is
    deleted and the model asked again.
"""

from __future__ import annotations

import base64
import hashlib
import io
import json
import os
import re
import tempfile
import time
from collections.abc import Iterator, Mapping, Sequence
from email.utils import parsedate_to_datetime
from functools import lru_cache
from importlib import resources
from pathlib import Path
from types import ModuleType
from typing import TYPE_CHECKING, Any, Literal

import cv2
import numpy as np
from numpy.typing import ArrayLike, NDArray
from PIL import Image
from scipy import ndimage as ndi

from .._checks import check_seed
from .._optional import require
from .._text import printable
from ..errors import InputError
from ._contrast import hsl_to_lab, min_delta_e
from ._heuristic import plan_heuristic, processing_order
from ._plan import ColorPlan, RegionColor
from ._settings import RESPONSE_FORMATS, HeuristicSettings, VlmSettings

if TYPE_CHECKING:  # annotations only: the color stage needs no segmenter at run time
    from ..segmentation import Regions

_D = VlmSettings

__all__ = [
    "plan_vlm",
    "system_prompt",
    "user_prompt",
    "history_block",
    "region_image",
    "parse_answer",
    "RESPONSE_SCHEMA",
    "HISTORY_PLACEHOLDER",
]

#: The placeholder of the appendix's user prompt that the history replaces.
HISTORY_PLACEHOLDER = "{Previous HSL color choices and reasoning}"
#: Shown in the history block before the first region is colored.
EMPTY_HISTORY = "None yet: this is the first segment."

#: Overlay and border colors (RGB in [0, 1]) and the overlay opacity.
OVERLAY_RGB = (1.0, 0.0, 0.0)
BORDER_RGB = (0.5, 0.0, 0.0)
OVERLAY_ALPHA = 0.65

#: JSON Schema of the answer (the appendix's output format).
RESPONSE_SCHEMA: dict[str, Any] = {
    "type": "object",
    "properties": {
        "identified_object": {"type": "string"},
        "palette_concept": {"type": "string"},
        "H": {"type": "number", "minimum": 0, "maximum": 360},
        "S": {"type": "number", "minimum": 0, "maximum": 100},
        "L": {"type": "number", "minimum": 0, "maximum": 100},
        "rationale": {"type": "string"},
    },
    "required": ["identified_object", "palette_concept", "H", "S", "L", "rationale"],
    "additionalProperties": False,
}
_FORMATS = RESPONSE_FORMATS
#: Words in a 5xx error message that mean the server choked on ``response_format``
#: (some llama.cpp builds answer an unsupported schema with HTTP 500).
_FORMAT_WORDS = re.compile(r"response_format|json_schema|json schema|grammar", re.I)
_TEXT_KEYS = ("identified_object", "palette_concept", "rationale")
_sleep = time.sleep  # the backoff's clock (replaced in tests)
#: Replies (HTTP bodies) longer than this are cut off unread: an answer is < 1 KB.
MAX_REPLY_BYTES = 1 << 20
#: At most this much of an invalid answer is quoted back to the model in the retry.
MAX_ECHO_CHARS = 2000
#: The longest ``Retry-After`` honoured, in seconds (a longer one waits this long).
MAX_RETRY_AFTER = 120.0


@lru_cache(maxsize=2)
def _prompt(name: str) -> str:
    return resources.files("texsketch").joinpath(f"data/prompts/{name}.txt").read_text("utf-8")


def system_prompt() -> str:
    """The paper's system prompt (Appendix A), verbatim.

    Returns
    -------
    str
        The text of ``texsketch/data/prompts/system.txt``.

    Examples
    --------
    >>> system_prompt().startswith("You are an expert anime, illustration")
    True
    """
    return _prompt("system")


def history_block(history: Sequence[RegionColor]) -> str:
    """The history block: one line per earlier choice, in processing order.

    Parameters
    ----------
    history : sequence of RegionColor
        The regions colored so far, in processing order.

    Returns
    -------
    str
        One numbered line per choice with the answer's JSON fields (S and L on the
        prompt's 0–100 scale), or :data:`EMPTY_HISTORY`.

    Examples
    --------
    >>> from texsketch.color import RegionColor
    >>> c = RegionColor(4, 30.0, 0.5, 0.6, "hair", "earth tones", "warm brown")
    >>> print(history_block([c]))
    1. region 4: {"identified_object": "hair", "palette_concept": "earth tones", "H": 30, "S": 50, "L": 60, "rationale": "warm brown"}
    """  # noqa: E501
    if not history:
        return EMPTY_HISTORY
    lines = []
    for n, c in enumerate(history, start=1):
        rec = {
            "identified_object": c.identified_object,
            "palette_concept": c.palette_concept,
            "H": round(c.h, 1) if c.h % 1 else int(c.h),
            "S": _pct(c.s),
            "L": _pct(c.l),
            "rationale": c.rationale,
        }
        lines.append(f"{n}. region {c.region_id}: {json.dumps(rec, ensure_ascii=False)}")
    return "\n".join(lines)


def _pct(v: float) -> float | int:
    p = round(100.0 * v, 1)
    return int(p) if p == int(p) else p


def user_prompt(history: Sequence[RegionColor] = ()) -> str:
    """The paper's user prompt (Appendix A) with the history block filled in.

    Parameters
    ----------
    history : sequence of RegionColor
        The regions colored so far (:func:`history_block`).

    Returns
    -------
    str
        The prompt, :data:`HISTORY_PLACEHOLDER` replaced.

    Examples
    --------
    >>> EMPTY_HISTORY in user_prompt()
    True
    """
    return _prompt("user").replace(HISTORY_PLACEHOLDER, history_block(history))


# the picture ------------------------------------------------------------------------------
def _resize(arr: np.ndarray, shape: tuple[int, int], *, nearest: bool) -> np.ndarray:
    interp = cv2.INTER_NEAREST if nearest else cv2.INTER_AREA
    return np.asarray(cv2.resize(arr, (shape[1], shape[0]), interpolation=interp))


def region_image(sketch: ArrayLike, mask: ArrayLike, *, max_side: int = _D.max_side,
                 border: int | None = None) -> NDArray[np.uint8]:
    """The sketch with one region shown as the appendix says.

    Parameters
    ----------
    sketch : (H, W) array_like of float32
        The sketch in [0, 1].
    mask : (H, W) array_like of bool
        The region.
    max_side : int
        The longer side of the picture is scaled down to at most this many pixels.
    border : int, optional
        Border width in output pixels; default ``max(2, longer side // 192)``.

    Returns
    -------
    (h, w, 3) ndarray of uint8
        Outside the region: the sketch in gray. Inside: the sketch blended with bright red
        (:data:`OVERLAY_RGB`, opacity :data:`OVERLAY_ALPHA`), its inner ``border`` pixels
        dark red (:data:`BORDER_RGB`).

    Examples
    --------
    >>> import numpy as np
    >>> mask = np.zeros((8, 8), bool); mask[2:7, 2:7] = True
    >>> img = region_image(np.ones((8, 8), np.float32), mask, border=1)
    >>> img[0, 0].tolist(), img[2, 2].tolist(), img[4, 4].tolist()
    ([255, 255, 255], [128, 0, 0], [255, 89, 89])
    """
    sk = np.asarray(sketch, np.float32)
    m = np.asarray(mask, bool)
    h, w = sk.shape
    scale = min(1.0, float(max_side) / max(h, w))
    if scale < 1.0:
        shape = (max(1, round(h * scale)), max(1, round(w * scale)))
        sk = _resize(sk, shape, nearest=False)
        m = _resize(m.astype(np.uint8), shape, nearest=True).astype(bool)
    if border is None:
        border = max(2, max(sk.shape) // 192)
    rgb = np.repeat(sk[..., None], 3, axis=-1)
    a = OVERLAY_ALPHA
    rgb[m] = (1.0 - a) * rgb[m] + a * np.asarray(OVERLAY_RGB, np.float32)
    inner = ndi.binary_erosion(m, structure=np.ones((3, 3), bool), iterations=border,
                               border_value=0)
    rgb[m & ~inner] = BORDER_RGB
    return np.clip(np.rint(rgb * 255.0), 0, 255).astype(np.uint8)


def _png_data_url(rgb: np.ndarray) -> tuple[str, bytes]:
    buf = io.BytesIO()
    Image.fromarray(rgb).save(buf, format="PNG", optimize=False, compress_level=6)
    png = buf.getvalue()
    return "data:image/png;base64," + base64.b64encode(png).decode("ascii"), png


# the answer -------------------------------------------------------------------------------
_FENCE = re.compile(r"```(?:json|JSON)?\s*(.*?)```", re.S)


def _candidates(text: str) -> Iterator[str]:
    for m in _FENCE.finditer(text):
        yield m.group(1)
    yield text


def _first_object(text: str) -> dict[str, Any] | None:
    dec = json.JSONDecoder()
    for chunk in _candidates(text):
        for i, ch in enumerate(chunk):
            if ch == "{":
                try:
                    obj, _ = dec.raw_decode(chunk, i)
                except json.JSONDecodeError:
                    continue
                if isinstance(obj, dict):
                    return obj
    return None


def _number(v: object, key: str) -> float:
    if isinstance(v, bool):
        raise ValueError(f"{key} must be a number, got {v!r}")
    if isinstance(v, str):
        s = v.strip().rstrip("%°").strip()
        try:
            return float(s)
        except ValueError:
            raise ValueError(f"{key} must be a number, got {v!r}") from None
    if isinstance(v, (int, float)):
        return float(v)
    raise ValueError(f"{key} must be a number, got {v!r}")


def parse_answer(text: str | None) -> dict[str, Any]:
    r"""Parse and validate one model answer.

    Tolerant parsing: the first JSON object in the text, inside a code fence or with prose
    around it; key case is ignored; numbers may be strings (``"40%"``). Strict
    validation: H in [0, 360], S and L in [0, 100], all six keys, text fields strings.

    Parameters
    ----------
    text : str or None
        The text of the model's reply (None when the reply had none).

    Returns
    -------
    dict
        ``identified_object, palette_concept, rationale`` (str) and ``h`` (degrees),
        ``s``, ``l`` (in [0, 1]).

    Raises
    ------
    ValueError
        With a message fit to be sent back to the model.

    Examples
    --------
    >>> parse_answer('Sure! ```json\n{"identified_object": "sky", "palette_concept": "calm",'
    ...              ' "H": 210, "S": 60, "L": 70, "rationale": "blue sky"}\n```')["l"]
    0.7
    >>> parse_answer('{"H": 400}')
    Traceback (most recent call last):
    ...
    ValueError: the JSON object lacks the key(s) identified_object, palette_concept, S, L, rationale
    """
    if not isinstance(text, str) or not text.strip():
        raise ValueError("the answer was empty; reply with the JSON object")
    try:
        obj = _first_object(text)
    except RecursionError:
        raise ValueError("the JSON is nested too deeply; reply with the flat object") from None
    if obj is None:
        raise ValueError("no JSON object found in the answer; reply with only the raw JSON")
    low = {str(k).strip().lower(): v for k, v in obj.items()}
    missing = [k for k in RESPONSE_SCHEMA["required"] if k.lower() not in low]
    if missing:
        raise ValueError(f"the JSON object lacks the key(s) {', '.join(missing)}")
    out: dict[str, Any] = {}
    for k in _TEXT_KEYS:
        if not isinstance(low[k], str):
            raise ValueError(f"{k} must be a string, got {low[k]!r}")
        out[k] = low[k].strip()
    h = _number(low["h"], "H")
    s = _number(low["s"], "S")
    l = _number(low["l"], "L")
    for key, v, hi in (("H", h, 360.0), ("S", s, 100.0), ("L", l, 100.0)):
        if not (np.isfinite(v) and 0.0 <= v <= hi):
            raise ValueError(f"{key} = {v:g} is outside [0, {hi:g}]")
    out.update(h=h % 360.0 if h < 360.0 else 0.0, s=s / 100.0, l=l / 100.0)
    return out


# the client -------------------------------------------------------------------------------
def _settings(base_url: str | None, model: str | None,
              api_key: str | None) -> tuple[str, str, str]:
    base_url = base_url or os.environ.get("TEXSKETCH_VLM_BASE_URL")
    model = model or os.environ.get("TEXSKETCH_VLM_MODEL")
    if not base_url:
        raise InputError(
            "base_url: no VLM endpoint; pass base_url= (--vlm-url) or set "
            "TEXSKETCH_VLM_BASE_URL, e.g. http://localhost:8000/v1"
        )
    if not model:
        raise InputError(
            "model: no VLM model; pass model= (--vlm-model) or set TEXSKETCH_VLM_MODEL, "
            "e.g. Qwen/Qwen2.5-VL-7B-Instruct"
        )
    api_key = api_key or os.environ.get("OPENAI_API_KEY") or "EMPTY"
    return str(base_url), str(model), str(api_key)


def _openai() -> ModuleType:
    """The ``openai`` package (the ``vlm`` extra), or one line saying how to install it."""
    return require("openai", purpose="method 'vlm'")


def _default_cache_dir() -> Path:
    root = os.environ.get("TEXSKETCH_CACHE_DIR")
    if root:
        return Path(root) / "vlm"
    xdg = os.environ.get("XDG_CACHE_HOME")
    return Path(xdg or Path.home() / ".cache") / "texsketch" / "vlm"


class _Cache:
    """The answer cache: one JSON file per key under ``dir`` (None: no cache)."""

    def __init__(self, cache_dir: str | os.PathLike[str] | Literal[False] | None) -> None:
        self.dir: Path | None
        if cache_dir is False:
            self.dir = None
        else:
            self.dir = Path(cache_dir) if cache_dir is not None else _default_cache_dir()

    def get(self, key: str) -> dict[str, Any] | None:
        """A validated cached answer, or None; a bad entry is deleted (and re-asked)."""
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


def _cache_key(png: bytes, mask: ArrayLike, model: str, system: str, user: str,
               sampling: Mapping[str, Any]) -> str:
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


def _response_format(kind: str) -> dict[str, Any] | None:
    if kind == "json_schema":
        return {
            "type": "json_schema",
            "json_schema": {"name": "region_color", "strict": True, "schema": RESPONSE_SCHEMA},
        }
    if kind == "json_object":
        return {"type": "json_object"}
    return None


class _ReplyTooLarge(Exception):
    """A reply longer than :data:`MAX_REPLY_BYTES` (cut off unread)."""


class _Clock:
    """The deadline of the request in flight (set per request, read by every socket op)."""

    def __init__(self) -> None:
        self.deadline: float | None = None

    def left(self) -> float | None:
        """Seconds left until the deadline; None when there is none."""
        return None if self.deadline is None else self.deadline - time.monotonic()


def _bounded_http_client(timeout: float, clock: _Clock) -> Any:
    """An ``httpx.Client`` whose requests end by ``clock.deadline`` and read at most
    :data:`MAX_REPLY_BYTES`.

    httpx's timeouts bound each socket operation, so a server that drips a byte at a
    time never trips them; here every connect, read and write gets at most the time
    left until the deadline of the whole request (headers and body alike).
    """
    # the vlm extra's transport (installed with openai): modules loaded at run time whose
    # classes are the bases below, so mypy takes them as Any
    httpcore: Any = require("httpcore", purpose="method 'vlm'")
    httpx: Any = require("httpx", purpose="method 'vlm'")

    class TooLarge(httpx.RemoteProtocolError, _ReplyTooLarge):
        """A transport error (so openai reports a connection error) caused by the size."""

    def clamp(t: float | None) -> float | None:
        left = clock.left()
        if left is None:
            return t
        if left <= 0:
            raise httpcore.ReadTimeout("the reply did not complete in time")
        return left if t is None else min(t, left)

    class Stream(httpcore.NetworkStream):
        def __init__(self, inner):
            self.inner = inner

        def read(self, max_bytes, timeout=None):
            return self.inner.read(max_bytes, clamp(timeout))

        def write(self, buffer, timeout=None):
            self.inner.write(buffer, clamp(timeout))

        def close(self):
            self.inner.close()

        def start_tls(self, ssl_context, server_hostname=None, timeout=None):
            return Stream(self.inner.start_tls(ssl_context, server_hostname, clamp(timeout)))

        def get_extra_info(self, info):
            return self.inner.get_extra_info(info)

    class Backend(httpcore.NetworkBackend):
        def __init__(self):
            self.inner = httpcore.SyncBackend()

        def connect_tcp(self, host, port, timeout=None, local_address=None,
                        socket_options=None):
            return Stream(self.inner.connect_tcp(host, port, clamp(timeout), local_address,
                                                 socket_options))

        def connect_unix_socket(self, path, timeout=None, socket_options=None):
            return Stream(self.inner.connect_unix_socket(path, clamp(timeout), socket_options))

        def sleep(self, seconds):
            self.inner.sleep(seconds)

    class Capped(httpx.SyncByteStream):
        def __init__(self, inner):
            self.inner = inner

        def __iter__(self):
            n = 0
            for chunk in self.inner:
                n += len(chunk)
                if n > MAX_REPLY_BYTES:
                    raise TooLarge(f"reply larger than {MAX_REPLY_BYTES} bytes, cut off")
                yield chunk

        def close(self):
            self.inner.close()

    class Transport(httpx.HTTPTransport):
        def handle_request(self, request):
            resp = super().handle_request(request)
            size = resp.headers.get("Content-Length", "")
            if size.isdigit() and int(size) > MAX_REPLY_BYTES:
                resp.close()  # the body is never read
                raise TooLarge(f"reply of {size} bytes is larger than {MAX_REPLY_BYTES}")
            return httpx.Response(resp.status_code, headers=resp.headers,
                                  stream=Capped(resp.stream), extensions=resp.extensions)

    transport = Transport()
    pool = getattr(transport, "_pool", None)
    if pool is not None and hasattr(pool, "_network_backend"):
        pool._network_backend = Backend()
    return httpx.Client(transport=transport, timeout=timeout)


def _retry_after(e: BaseException) -> float | None:
    """Seconds from a ``Retry-After`` header (delta-seconds or an HTTP date), if any."""
    resp = getattr(e, "response", None)
    raw = resp.headers.get("retry-after") if resp is not None else None
    if not raw:
        return None
    raw = raw.strip()
    try:
        secs = float(raw)
    except ValueError:
        try:
            when = parsedate_to_datetime(raw)
        except (TypeError, ValueError, IndexError):
            return None
        secs = when.timestamp() - time.time()
    return max(0.0, secs) if secs == secs else None


def _caused_by(e: BaseException | None, kind: type[BaseException]) -> bool:
    while e is not None:
        if isinstance(e, kind):
            return True
        e = e.__cause__ or e.__context__
    return False


class _Session:
    """One planning run: the client, the negotiated response format, deadlines, counters."""

    def __init__(self, client: Any, model: str, *, fmt: str, max_retries: int, backoff: float,
                 sampling: dict[str, Any], timeout: float | None = None,
                 run_timeout: float | None = None, clock: _Clock | None = None) -> None:
        self.client = client
        self.model = model
        self.formats = list(_FORMATS) if fmt == "auto" else [fmt]
        self.max_retries = max_retries
        self.backoff = backoff
        self.sampling = sampling
        self.timeout = timeout
        self.clock = clock or _Clock()
        self.run_timeout = run_timeout
        self.run_deadline = None if run_timeout is None else time.monotonic() + run_timeout
        self.requests = 0
        self.reached = False  # has any request reached a server in this run?
        self.openai = _openai()

    def run_left(self) -> float:
        """Seconds left of the run's deadline (inf without one)."""
        return float("inf") if self.run_deadline is None else self.run_deadline - time.monotonic()

    def _create(self, messages: list[dict[str, Any]]) -> Any:
        kw = {k: v for k, v in self.sampling.items() if v is not None}
        while True:
            rf = _response_format(self.formats[0])
            if rf is not None:
                kw["response_format"] = rf
            else:
                kw.pop("response_format", None)
            self.requests += 1
            if self.timeout is not None:  # the whole request, capped by the run's deadline
                self.clock.deadline = time.monotonic() + min(self.timeout, self.run_left())
            try:
                return self.client.chat.completions.create(
                    model=self.model, messages=messages, **kw
                )
            except self.openai.APIStatusError as e:
                rejected = e.status_code in (400, 422) or (
                    e.status_code >= 500 and _FORMAT_WORDS.search(_status(e))
                )
                if rf is None or len(self.formats) == 1 or not rejected:
                    raise
                self.formats.pop(0)  # the server does not take this response_format
            finally:
                self.clock.deadline = None

    def ask(self, messages: list[dict[str, Any]]) -> tuple[dict[str, Any], str | None, int]:
        """Returns (parsed answer, raw text, attempts); raises _Failed."""
        oa = self.openai
        messages = list(messages)
        error = None
        wait = None
        refused = 0  # attempts that timed out or never reached a server
        for attempt in range(self.max_retries + 1):
            if self.run_left() <= 0:
                raise _Failed(f"the run deadline of {self.run_timeout:g} s passed", attempt,
                              expired=True)
            if attempt and error and error[0] == "transient":
                pause = self.backoff * (2 ** (attempt - 1)) if wait is None else wait
                _sleep(max(0.0, min(pause, MAX_RETRY_AFTER, self.run_left())))
            wait = None
            try:
                resp = self._create(messages)
            except (oa.AuthenticationError, oa.PermissionDeniedError) as e:
                raise InputError(f"api_key: rejected by the VLM server ({_status(e)})") from None
            except oa.NotFoundError as e:
                raise InputError(
                    f"model: {self.model!r} or the chat endpoint was not found "
                    f"(does base_url end in /v1?) ({_status(e)})"
                ) from None
            except (oa.APITimeoutError, oa.APIConnectionError) as e:
                if _caused_by(e, _ReplyTooLarge):
                    self.reached = True
                    error = ("transient", f"reply larger than {MAX_REPLY_BYTES} bytes, "
                             "cut off unread")
                    continue
                error = ("transient", f"{type(e).__name__}: {_status(e)}")
                refused += 1
                continue
            except oa.APIStatusError as e:
                self.reached = True
                if e.status_code in (408, 409, 429) or e.status_code >= 500:
                    error = ("transient", f"HTTP {e.status_code}: {_status(e)}")
                    after = _retry_after(e)
                    if after is not None:
                        wait = max(after, self.backoff * (2 ** attempt))
                    continue
                raise _Failed(f"HTTP {e.status_code}: {_status(e)}", attempt + 1) from None
            except (ValueError, RecursionError) as e:  # a body that is not a completion
                self.reached = True
                error = ("transient", f"malformed reply ({type(e).__name__}: {_status(e)})")
                continue
            self.reached = True
            try:
                text = resp.choices[0].message.content
            except (AttributeError, IndexError, TypeError):
                text = None
            try:
                return parse_answer(text), text, attempt + 1
            except ValueError as e:
                why = _clip(str(e), 300)
                error = ("invalid", f"invalid answer: {why}")
                messages = messages + [
                    {"role": "assistant", "content": _clip(text or "", MAX_ECHO_CHARS)},
                    {
                        "role": "user",
                        "content": f"Your answer was invalid: {why}. Return only the raw JSON "
                        "object of the output format, with H in 0-360 and S and L in 0-100.",
                    },
                ]
        attempts = self.max_retries + 1
        raise _Failed(error[1] if error else "no answer", attempts,
                      unreachable=refused == attempts)


def _clip(text: str, n: int) -> str:
    return text if len(text) <= n else text[: n - 1] + "…"


class _Failed(Exception):
    def __init__(self, message: str, attempts: int, *, unreachable: bool = False,
                 expired: bool = False) -> None:
        super().__init__(message)
        self.attempts = attempts
        self.unreachable = unreachable  # every attempt timed out or was refused
        self.expired = expired  # the run deadline passed


def _status(e: BaseException) -> str:
    msg = getattr(e, "message", None) or str(e)
    return printable(" ".join(str(msg)[:2000].split())[:200])


def _fallback_color(regions: Regions, rid: int, history: Sequence[RegionColor], seed: int,
                    fill: HeuristicSettings, memo: dict[str, Any]) -> RegionColor:
    """The offline planner's color for a region the model failed on.

    The whole-partition heuristic plan's color when it still meets the contrast bound
    against the neighbours colored so far (so a run where the model fails everywhere is
    the heuristic plan); otherwise a heuristic color planned around the colors so far.
    """
    options = fill.params
    if "plan" not in memo:
        memo["plan"] = plan_heuristic(regions, seed=seed, **options)
        memo["graph"] = regions.adjacency(gap=fill.gap)
    c: RegionColor = memo["plan"][rid]
    done = {h.region_id: h for h in history}
    neigh = [done[n].hsl for n in memo["graph"][rid] if n in done]
    if not neigh:
        return c
    if min_delta_e(hsl_to_lab(np.array([c.hsl])), hsl_to_lab(np.array(neigh)))[0] >= fill.contrast:
        return c
    return plan_heuristic(regions, seed=seed, exclude=done, **options)[rid]


def plan_vlm(
    sketch: ArrayLike,
    regions: Regions,
    *,
    seed: int = 0,
    base_url: str | None = None,
    model: str | None = None,
    api_key: str | None = None,
    timeout: float = _D.timeout,
    cache_dir: str | os.PathLike[str] | Literal[False] | None = None,
    max_side: int = _D.max_side,
    max_retries: int = _D.max_retries,
    max_tokens: int = _D.max_tokens,
    temperature: float | None = _D.temperature,
    response_format: str = _D.response_format,
    backoff: float = _D.backoff,
    run_timeout: float = _D.run_timeout,
    client: Any = None,
    **heuristic_options: Any,
) -> ColorPlan:
    """Plan colors with a vision-language model (module docstring).

    Parameters
    ----------
    sketch : (H, W) array_like of float32
        The sketch in [0, 1].
    regions : Regions
        The partition to color.
    seed : int
        Sent as the request ``seed`` (``seed + k`` for the k-th region) and used by the
        offline planner for fallbacks.
    base_url : str, optional
        OpenAI-compatible endpoint, e.g. ``http://localhost:8000/v1`` (vLLM),
        ``http://localhost:11434/v1`` (Ollama); default ``$TEXSKETCH_VLM_BASE_URL``.
    model : str, optional
        Model name on the server; default ``$TEXSKETCH_VLM_MODEL``.
    api_key : str, optional
        Default ``$OPENAI_API_KEY``, else ``"EMPTY"`` (local servers ignore it).
    timeout : float
        Seconds per request, for the whole reply (a server that drips its reply a byte
        at a time is cut off at the deadline too), in (0, 3600].
    cache_dir : str, path or False, optional
        Answer cache; default ``$TEXSKETCH_CACHE_DIR/vlm`` or ``~/.cache/texsketch/vlm``;
        False disables it.
    max_side : int
        Longer side of the picture sent, in pixels (Qwen-VL's token count grows with the
        pixel count: about one token per 28 × 28 pixels).
    max_retries : int
        Retries per region, for invalid answers and for transient HTTP errors together.
    max_tokens : int
        Completion token limit.
    temperature : float, optional
        Sampling temperature; the server's default when None.
    response_format : {"auto", "json_schema", "json_object", "none"}
        ``"auto"`` tries them in this order and keeps the first the server accepts.
    backoff : float
        Seconds before the first retry after a transient error; doubles each retry. A
        ``Retry-After`` header (HTTP 429/503) is honoured up to :data:`MAX_RETRY_AFTER`.
    run_timeout : float
        Seconds for all model calls of the plan (default 1800); when they are used up,
        the remaining regions take the offline planner's colors at once.
    client : object, optional
        A ready ``openai.OpenAI``-compatible client (``base_url``/``api_key``/``timeout``
        are then ignored).
    **heuristic_options
        Options of the offline planner, used for the fallback colors
        (:class:`~texsketch.color._settings.HeuristicSettings`).

    Returns
    -------
    ColorPlan
        ``method="vlm"``; ``params`` holds the request settings and the counts of
        requests, cache hits, retries and fallbacks.

    References
    ----------
    .. [1] TexSketch, §3.2 "Semantic Color Assignment".
    .. [2] TexSketch, Appendix A "Prompts".
    """
    cfg = VlmSettings(timeout=timeout, max_side=max_side, max_retries=max_retries,
                      max_tokens=max_tokens, temperature=temperature,
                      response_format=response_format, backoff=backoff,
                      run_timeout=run_timeout)
    # the fallbacks' settings, checked up front
    fill = HeuristicSettings.from_options(**heuristic_options)
    seed = check_seed(seed)
    timeout, max_side, max_retries = cfg.timeout, cfg.max_side, cfg.max_retries
    max_tokens, temperature, backoff = cfg.max_tokens, cfg.temperature, cfg.backoff
    openai = _openai()
    own_client = client is None
    clock = _Clock()
    if own_client:
        base_url, model, api_key = _settings(base_url, model, api_key)
        client = openai.OpenAI(base_url=base_url, api_key=api_key, timeout=timeout,
                               max_retries=0,
                               http_client=_bounded_http_client(timeout, clock))
    else:
        model = model or os.environ.get("TEXSKETCH_VLM_MODEL")
        if not model:
            raise InputError("model: no VLM model; pass model= or set TEXSKETCH_VLM_MODEL")
        base_url = str(getattr(client, "base_url", base_url))
    sampling = {"max_tokens": int(max_tokens), "temperature": temperature}
    session = _Session(client, model, fmt=response_format, max_retries=max_retries,
                       backoff=float(backoff), sampling=dict(sampling),
                       timeout=timeout if own_client else None,
                       run_timeout=cfg.run_timeout, clock=clock)
    cache = _Cache(cache_dir)
    system = system_prompt()
    labels = np.asarray(regions.labels)
    history: list[RegionColor] = []
    memo: dict = {}
    stats = {"requests": 0, "cache_hits": 0, "fallbacks": 0, "retries": 0}
    # once every attempt for a region timed out or was refused, or the run deadline
    # passed, the rest fall back at once instead of waiting out the retries region by region
    unreachable = None
    try:
        for k, rid in enumerate(processing_order(regions)):
            mask = labels == rid
            rgb = region_image(sketch, mask, max_side=max_side)
            url, png = _png_data_url(rgb)
            user = user_prompt(history)
            req_sampling = sampling | {"seed": int(seed) + k}
            key = _cache_key(png, mask, model, system, user, req_sampling)
            hit = cache.get(key)
            if hit is not None:
                stats["cache_hits"] += 1
                ans = hit
            else:
                messages: list[dict[str, Any]] = [
                    {"role": "system", "content": system},
                    {
                        "role": "user",
                        "content": [
                            {"type": "image_url", "image_url": {"url": url}},
                            {"type": "text", "text": user},
                        ],
                    },
                ]
                session.sampling = req_sampling
                try:
                    if unreachable:  # the server is unusable for this run
                        raise _Failed(f"{unreachable}; not retried", 0)
                    ans, raw, attempts = session.ask(messages)
                except _Failed as e:
                    if e.unreachable:
                        unreachable = f"server unusable at {base_url} ({e})"
                    elif e.expired:
                        unreachable = str(e)
                    stats["fallbacks"] += 1
                    stats["retries"] += max(e.attempts - 1, 0)
                    c = _fallback_color(regions, rid, history, seed, fill, memo)
                    history.append(RegionColor(
                        region_id=rid, h=c.h, s=c.s, l=c.l,
                        identified_object=c.identified_object,
                        palette_concept=c.palette_concept,
                        rationale=f"offline planner after the model failed: {c.rationale}",
                        source="fallback",
                        error=f"{e} (after {e.attempts} attempt(s))" if e.attempts else str(e),
                    ))
                    continue
                stats["retries"] += attempts - 1
                cache.put(key, {"answer": ans, "raw": raw, "model": model})
            history.append(RegionColor(
                region_id=rid, h=float(ans["h"]), s=float(ans["s"]), l=float(ans["l"]),
                identified_object=ans["identified_object"],
                palette_concept=ans["palette_concept"],
                rationale=ans["rationale"],
                source="vlm",
            ))
    finally:
        stats["requests"] = session.requests
        if own_client:
            client.close()
    params = {
        "seed": int(seed),
        "base_url": base_url,
        "model": model,
        "max_side": max_side,
        "response_format": session.formats[0],
        "temperature": temperature,
        "max_tokens": int(max_tokens),
        "cache_dir": None if cache.dir is None else str(cache.dir),
        "order": "largest first",
        "prompts_sha256": hashlib.sha256((system + _prompt("user")).encode()).hexdigest(),
        **stats,
    }
    return ColorPlan(colors=tuple(history), method="vlm", params=params)
