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
    stated; timeouts, connection errors, HTTP 408/409/429 and 5xx are retried with
    exponential backoff; at most ``max_retries`` retries per region. A region that still
    fails takes the offline planner's color (``source="fallback"``, ``error`` set). When
    every attempt for a region was refused before any request of the run reached a
    server (wrong URL, server down), the remaining regions fall back at once rather than
    each waiting out its retries. A rejected key (401/403) or an unknown model/endpoint
    (404) stops the run with an :class:`InputError`, since no retry can fix them.

Cache
    Validated answers are stored as JSON files under ``cache_dir`` (default
    ``$TEXSKETCH_CACHE_DIR/vlm`` or ``~/.cache/texsketch/vlm``), keyed by the SHA-256 of
    the image sent, the region mask, the model, both prompts (history included) and the
    sampling parameters, so a re-run or a resumed dataset job makes no model call.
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
from functools import lru_cache
from importlib import resources
from pathlib import Path

import numpy as np

from ..errors import InputError
from ._plan import ColorPlan, RegionColor
from ._settings import RESPONSE_FORMATS, VlmSettings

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
RESPONSE_SCHEMA = {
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


@lru_cache(maxsize=2)
def _prompt(name: str) -> str:
    return resources.files("texsketch").joinpath(f"data/prompts/{name}.txt").read_text("utf-8")


def system_prompt() -> str:
    """The paper's system prompt (appendix A), verbatim."""
    return _prompt("system")


def history_block(history) -> str:
    """The history block: one line per earlier choice, in processing order.

    ``history`` is a sequence of :class:`RegionColor`.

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


def _pct(v: float):
    p = round(100.0 * v, 1)
    return int(p) if p == int(p) else p


def user_prompt(history=()) -> str:
    """The paper's user prompt with the history block filled in."""
    return _prompt("user").replace(HISTORY_PLACEHOLDER, history_block(history))


# the picture ------------------------------------------------------------------------------
def _resize(arr: np.ndarray, shape: tuple[int, int], *, nearest: bool) -> np.ndarray:
    import cv2

    interp = cv2.INTER_NEAREST if nearest else cv2.INTER_AREA
    return cv2.resize(arr, (shape[1], shape[0]), interpolation=interp)


def region_image(sketch, mask, *, max_side: int = 768, border: int | None = None) -> np.ndarray:
    """The sketch with one region shown as the appendix says.

    Parameters
    ----------
    sketch : (H, W) ndarray of float32 in [0, 1]
    mask : (H, W) ndarray of bool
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
    """
    from scipy import ndimage as ndi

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
    from PIL import Image

    buf = io.BytesIO()
    Image.fromarray(rgb).save(buf, format="PNG", optimize=False, compress_level=6)
    png = buf.getvalue()
    return "data:image/png;base64," + base64.b64encode(png).decode("ascii"), png


# the answer -------------------------------------------------------------------------------
_FENCE = re.compile(r"```(?:json|JSON)?\s*(.*?)```", re.S)


def _candidates(text: str):
    for m in _FENCE.finditer(text):
        yield m.group(1)
    yield text


def _first_object(text: str):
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


def _number(v, key):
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


def parse_answer(text) -> dict:
    """Parse and validate one model answer.

    Tolerant parsing: the first JSON object in the text, inside a code fence or with prose
    around it; key case is ignored; numbers may be strings (``"40%"``). Strict
    validation: H in [0, 360], S and L in [0, 100], all six keys, text fields strings.

    Returns
    -------
    dict
        ``identified_object, palette_concept, rationale`` (str) and ``h`` (degrees),
        ``s``, ``l`` (in [0, 1]).

    Raises
    ------
    ValueError
        With a message fit to be sent back to the model.

    >>> parse_answer('Sure! ```json\\n{"identified_object": "sky", "palette_concept": "calm",'
    ...              ' "H": 210, "S": 60, "L": 70, "rationale": "blue sky"}\\n```')["l"]
    0.7
    """
    if not isinstance(text, str) or not text.strip():
        raise ValueError("the answer was empty; reply with the JSON object")
    obj = _first_object(text)
    if obj is None:
        raise ValueError("no JSON object found in the answer; reply with only the raw JSON")
    low = {str(k).strip().lower(): v for k, v in obj.items()}
    missing = [k for k in RESPONSE_SCHEMA["required"] if k.lower() not in low]
    if missing:
        raise ValueError(f"the JSON object lacks the key(s) {', '.join(missing)}")
    out = {}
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
def _settings(base_url, model, api_key):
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


def _openai():
    try:
        import openai
    except ImportError:
        raise InputError(
            "method 'vlm' needs the openai package: pip install 'texsketch[vlm]'"
        ) from None
    return openai


def _default_cache_dir() -> Path:
    root = os.environ.get("TEXSKETCH_CACHE_DIR")
    if root:
        return Path(root) / "vlm"
    xdg = os.environ.get("XDG_CACHE_HOME")
    return Path(xdg or Path.home() / ".cache") / "texsketch" / "vlm"


class _Cache:
    def __init__(self, cache_dir):
        if cache_dir is False:
            self.dir = None
        else:
            self.dir = Path(cache_dir) if cache_dir is not None else _default_cache_dir()

    def get(self, key):
        if self.dir is None:
            return None
        p = self.dir / key[:2] / f"{key}.json"
        try:
            return json.loads(p.read_text("utf-8"))
        except (OSError, json.JSONDecodeError):
            return None

    def put(self, key, value):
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


def _cache_key(png, mask, model, system, user, sampling) -> str:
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


def _response_format(kind):
    if kind == "json_schema":
        return {
            "type": "json_schema",
            "json_schema": {"name": "region_color", "strict": True, "schema": RESPONSE_SCHEMA},
        }
    if kind == "json_object":
        return {"type": "json_object"}
    return None


class _Session:
    """One planning run: the client, the negotiated response format and counters."""

    def __init__(self, client, model, *, fmt, max_retries, backoff, sampling):
        self.client = client
        self.model = model
        self.formats = list(_FORMATS) if fmt == "auto" else [fmt]
        self.max_retries = max_retries
        self.backoff = backoff
        self.sampling = sampling
        self.requests = 0
        self.reached = False  # has any request reached a server in this run?
        self.openai = _openai()

    def _create(self, messages):
        kw = {k: v for k, v in self.sampling.items() if v is not None}
        while True:
            rf = _response_format(self.formats[0])
            if rf is not None:
                kw["response_format"] = rf
            else:
                kw.pop("response_format", None)
            self.requests += 1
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

    def ask(self, messages) -> tuple[dict, str, int]:
        """Returns (parsed answer, raw text, attempts); raises _Failed."""
        oa = self.openai
        messages = list(messages)
        error = None
        refused = 0  # attempts that never reached a server
        for attempt in range(self.max_retries + 1):
            if attempt and error and error[0] == "transient":
                _sleep(self.backoff * (2 ** (attempt - 1)))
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
                error = ("transient", f"{type(e).__name__}: {e}")
                refused += not isinstance(e, oa.APITimeoutError)
                continue
            except oa.APIStatusError as e:
                self.reached = True
                if e.status_code in (408, 409, 429) or e.status_code >= 500:
                    error = ("transient", f"HTTP {e.status_code}: {_status(e)}")
                    continue
                raise _Failed(f"HTTP {e.status_code}: {_status(e)}", attempt + 1) from None
            self.reached = True
            try:
                text = resp.choices[0].message.content
            except (AttributeError, IndexError, TypeError):
                text = None
            try:
                return parse_answer(text), text, attempt + 1
            except ValueError as e:
                error = ("invalid", f"invalid answer: {e}")
                messages = messages + [
                    {"role": "assistant", "content": text or ""},
                    {
                        "role": "user",
                        "content": f"Your answer was invalid: {e}. Return only the raw JSON "
                        "object of the output format, with H in 0-360 and S and L in 0-100.",
                    },
                ]
        unreachable = refused == self.max_retries + 1 and not self.reached
        raise _Failed(error[1] if error else "no answer", self.max_retries + 1,
                      unreachable=unreachable)


class _Failed(Exception):
    def __init__(self, message, attempts, *, unreachable=False):
        super().__init__(message)
        self.attempts = attempts
        self.unreachable = unreachable  # no attempt ever connected to a server


def _status(e) -> str:
    msg = getattr(e, "message", None) or str(e)
    return " ".join(str(msg).split())[:200]


def _fallback_color(regions, rid, history, seed, heuristic_options, memo):
    """The offline planner's color for a region the model failed on.

    The whole-partition heuristic plan's color when it still meets the contrast bound
    against the neighbours colored so far (so a run where the model fails everywhere is
    the heuristic plan); otherwise a heuristic color planned around the colors so far.
    """
    from ._contrast import hsl_to_lab, min_delta_e
    from ._heuristic import DELTA_E_MIN, plan_heuristic

    if "plan" not in memo:
        memo["plan"] = plan_heuristic(regions, seed=seed, **heuristic_options)
        memo["graph"] = regions.adjacency(gap=heuristic_options.get("gap", 3))
    c = memo["plan"][rid]
    done = {h.region_id: h for h in history}
    neigh = [done[n].hsl for n in memo["graph"][rid] if n in done]
    bound = float(heuristic_options.get("contrast", DELTA_E_MIN))
    if not neigh:
        return c
    if min_delta_e(hsl_to_lab(np.array([c.hsl])), hsl_to_lab(np.array(neigh)))[0] >= bound:
        return c
    return plan_heuristic(regions, seed=seed, exclude=done, **heuristic_options)[rid]


def plan_vlm(
    sketch,
    regions,
    *,
    seed=0,
    base_url=None,
    model=None,
    api_key=None,
    timeout=_D.timeout,
    cache_dir=None,
    max_side=_D.max_side,
    max_retries=_D.max_retries,
    max_tokens=_D.max_tokens,
    temperature=_D.temperature,
    response_format=_D.response_format,
    backoff=_D.backoff,
    client=None,
    **heuristic_options,
) -> ColorPlan:
    """Plan colors with a vision-language model (module docstring).

    Parameters
    ----------
    sketch : (H, W) ndarray of float32 in [0, 1]
    regions : Regions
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
        Seconds per request.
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
        Seconds before the first retry after a transient error; doubles each retry.
    client : object, optional
        A ready ``openai.OpenAI``-compatible client (``base_url``/``api_key``/``timeout``
        are then ignored).
    **heuristic_options
        Options of the offline planner, used for the fallback colors.
    """
    from ._heuristic import processing_order

    cfg = VlmSettings(timeout=timeout, max_side=max_side, max_retries=max_retries,
                      max_tokens=max_tokens, temperature=temperature,
                      response_format=response_format, backoff=backoff)
    timeout, max_side, max_retries = cfg.timeout, cfg.max_side, cfg.max_retries
    max_tokens, temperature, backoff = cfg.max_tokens, cfg.temperature, cfg.backoff
    openai = _openai()
    own_client = client is None
    if own_client:
        base_url, model, api_key = _settings(base_url, model, api_key)
        client = openai.OpenAI(base_url=base_url, api_key=api_key, timeout=timeout,
                               max_retries=0)
    else:
        model = model or os.environ.get("TEXSKETCH_VLM_MODEL")
        if not model:
            raise InputError("model: no VLM model; pass model= or set TEXSKETCH_VLM_MODEL")
        base_url = str(getattr(client, "base_url", base_url))
    sampling = {"max_tokens": int(max_tokens), "temperature": temperature}
    session = _Session(client, model, fmt=response_format, max_retries=max_retries,
                       backoff=float(backoff), sampling=dict(sampling))
    cache = _Cache(cache_dir)
    system = system_prompt()
    labels = np.asarray(regions.labels)
    history: list[RegionColor] = []
    memo: dict = {}
    stats = {"requests": 0, "cache_hits": 0, "fallbacks": 0, "retries": 0}
    # once every attempt for a region was refused before any request reached a server,
    # the rest fall back at once instead of waiting out the retries region by region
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
                ans = hit["answer"]
            else:
                messages = [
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
                    if unreachable:  # the server refused every connection so far
                        raise _Failed(f"{unreachable}; not retried", 0)
                    ans, raw, attempts = session.ask(messages)
                except _Failed as e:
                    if e.unreachable:
                        unreachable = f"server unreachable at {base_url} ({e})"
                    stats["fallbacks"] += 1
                    stats["retries"] += max(e.attempts - 1, 0)
                    c = _fallback_color(regions, rid, history, seed, heuristic_options, memo)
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
