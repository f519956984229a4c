"""The paper's color planner: a vision-language model over an OpenAI-compatible API (§3.2).

For every region, largest first, the model sees the sketch with that region in a vibrant
bright red overlay with a dark red border (a PNG data URL, resized client side so that
its longer side is at most ``max_side``), the paper's system prompt and its user prompt
whose history block lists the earlier choices in processing order, and answers with
JSON ``{identified_object, palette_concept, H, S, L, rationale}``. When the category is
known (``category=``: ``--category``, the file or folder name, a dataset's class), one
line before the paper's unchanged user prompt says it (:data:`CATEGORY_LINE`, with the
knowledge base's name for the hint).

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

import hashlib
import os
import re
import time
from collections.abc import Mapping, Sequence
from email.utils import parsedate_to_datetime
from typing import TYPE_CHECKING, Any, Literal

import numpy as np
from numpy.typing import ArrayLike

from ..._text import printable
from ...errors import InputError
from ...seeds import check_seed
from .._contrast import hsl_to_lab, min_delta_e
from .._heuristic import plan_heuristic, processing_order
from .._knowledge import load_knowledge
from .._plan import ColorPlan, RegionColor
from .._settings import RESPONSE_FORMATS, HeuristicSettings, VlmSettings
from ._cache import AnswerCache, cache_key
from ._prompts import (
    RESPONSE_SCHEMA,
    parse_answer,
    png_data_url,
    prompt_text,
    region_image,
    system_prompt,
    user_prompt,
)
from ._transport import (
    MAX_REPLY_BYTES,
    ChatClient,
    ConnectError,
    ReplyTooLarge,
    RequestTimeout,
    StatusError,
)

if TYPE_CHECKING:  # annotations only: the color stage needs no segmenter at run time
    from ...segmentation import Regions

__all__ = ["plan_vlm", "MAX_ECHO_CHARS", "MAX_RETRY_AFTER"]

_D = VlmSettings
_FORMATS = RESPONSE_FORMATS
#: Words in a 5xx error message that mean the server choked on ``response_format``
#: (some llama.cpp builds answer an unsupported schema with HTTP 500).
_FORMAT_WORDS = re.compile(r"response_format|json_schema|json schema|grammar", re.I)
_sleep = time.sleep  # the backoff's clock (replaced in tests)
#: At most this much of an invalid answer is quoted back to the model in the retry.
MAX_ECHO_CHARS = 2000
#: The longest ``Retry-After`` honoured, in seconds (a longer one waits this long).
MAX_RETRY_AFTER = 120.0


def _endpoint(base_url: str | None, model: str | None,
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


def _response_format(kind: str) -> dict[str, Any] | None:
    if kind == "json_schema":
        return {
            "type": "json_schema",
            "json_schema": {"name": "region_color", "strict": True, "schema": RESPONSE_SCHEMA},
        }
    if kind == "json_object":
        return {"type": "json_object"}
    return None


def _retry_after(e: StatusError) -> float | None:
    """Seconds from a ``Retry-After`` header (delta-seconds or an HTTP date), if any."""
    raw = e.headers.get("retry-after")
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


class _Session:
    """One planning run: the client, the negotiated response format, deadlines, counters."""

    def __init__(self, client: ChatClient, model: str, *, fmt: str, max_retries: int,
                 backoff: float, sampling: dict[str, Any],
                 run_timeout: float | None = None) -> None:
        self.client = client
        self.model = model
        self.formats = list(_FORMATS) if fmt == "auto" else [fmt]
        self.max_retries = max_retries
        self.backoff = backoff
        self.sampling = sampling
        self.run_timeout = run_timeout
        self.run_deadline = None if run_timeout is None else time.monotonic() + run_timeout
        self.requests = 0
        self.reached = False  # has any request reached a server in this run?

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
            try:  # the whole request, capped by the run's deadline
                return self.client.complete(
                    {"model": self.model, "messages": messages, **kw},
                    timeout=max(1e-3, min(self.client.timeout, self.run_left())))
            except StatusError as e:
                rejected = e.status_code in (400, 422) or (
                    e.status_code >= 500 and _FORMAT_WORDS.search(_status(e))
                )
                if rf is None or len(self.formats) == 1 or not rejected:
                    raise
                self.formats.pop(0)  # the server does not take this response_format

    def ask(self, messages: list[dict[str, Any]]) -> tuple[dict[str, Any], str | None, int]:
        """Returns (parsed answer, raw text, attempts); raises _Failed."""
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
            except StatusError as e:
                self.reached = True
                if e.status_code in (401, 403):
                    raise InputError(
                        f"api_key: rejected by the VLM server ({_status(e)})") from None
                if e.status_code == 404:
                    raise InputError(
                        f"model: {self.model!r} or the chat endpoint was not found "
                        f"(does base_url end in /v1?) ({_status(e)})"
                    ) from None
                if e.status_code in (408, 409, 429) or e.status_code >= 500:
                    error = ("transient", f"HTTP {e.status_code}: {_status(e)}")
                    after = _retry_after(e)
                    if after is not None:
                        wait = max(after, self.backoff * (2 ** attempt))
                    continue
                raise _Failed(f"HTTP {e.status_code}: {_status(e)}", attempt + 1) from None
            except ReplyTooLarge:
                self.reached = True
                error = ("transient", f"reply larger than {MAX_REPLY_BYTES} bytes, "
                         "cut off unread")
                continue
            except (RequestTimeout, ConnectError) as e:
                error = ("transient", f"{type(e).__name__}: {_status(e)}")
                refused += 1
                continue
            except (ValueError, RecursionError) as e:  # a body that is not a completion
                self.reached = True
                error = ("transient", f"malformed reply ({type(e).__name__}: {_status(e)})")
                continue
            self.reached = True
            try:
                text = resp["choices"][0]["message"]["content"]
            except (KeyError, IndexError, TypeError):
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


def _category_context(category: str | None) -> str | None:
    """The category told to the model: the knowledge base's name for the hint, else the
    hint in words (``"cat_face"`` → ``"cat"``, ``"zorblax_2"`` → ``"zorblax 2"``).
    """
    if not category:
        return None
    found = load_knowledge().find(category)
    return found[0].name if found else " ".join(re.sub(r"[_\-]+", " ", category).split())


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
    client: ChatClient | None = None,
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
    client : ChatClient, optional
        A ready client (:class:`~texsketch.color.vlm.ChatClient`, e.g. with extra
        headers); ``base_url``, ``api_key`` and ``timeout`` are then its own.
    **heuristic_options
        Options of the offline planner, used for the fallback colors
        (:class:`~texsketch.color.HeuristicSettings`).

    Returns
    -------
    ColorPlan
        ``method="vlm"``; ``params`` holds the request settings and the counts of
        requests, cache hits, retries and fallbacks.

    References
    ----------
    .. [1] TexSketch, §3.2 "Semantic Color Assignment".
    .. [2] TexSketch, Appendix A "Prompts".

    Examples
    --------
    With no server listening, every region takes the offline planner's colour, and the
    plan says why:

    >>> from texsketch import samples, segment
    >>> sketch = samples.load("house")
    >>> plan = plan_vlm(sketch, segment(sketch), base_url="http://127.0.0.1:9/v1",
    ...                 model="qwen2.5-vl", cache_dir=False, max_retries=0)
    >>> {c.source for c in plan}, plan.params["fallbacks"] == len(plan)
    ({'fallback'}, True)
    """
    cfg = VlmSettings(timeout=timeout, max_side=max_side, max_retries=max_retries,
                      max_tokens=max_tokens, temperature=temperature,
                      response_format=response_format, backoff=backoff,
                      run_timeout=run_timeout)
    # the fallbacks' settings, checked up front
    fill = HeuristicSettings.from_options(**heuristic_options)
    seed = check_seed(seed)
    client, base_url, model, own_client = _vlm_client(client, base_url, model, api_key,
                                                      timeout=cfg.timeout)
    sampling = {"max_tokens": int(cfg.max_tokens), "temperature": cfg.temperature}
    session = _Session(client, model, fmt=response_format, max_retries=cfg.max_retries,
                       backoff=float(cfg.backoff), sampling=dict(sampling),
                       run_timeout=cfg.run_timeout)
    cache = AnswerCache(cache_dir)
    system = system_prompt()
    context = _category_context(fill.category)
    history: list[RegionColor] = []
    memo: dict = {}
    stats = {"requests": 0, "cache_hits": 0, "fallbacks": 0, "retries": 0}
    # once every attempt for a region timed out or was refused, or the run deadline
    # passed, the rest fall back at once instead of waiting out the retries region by region
    unreachable = None
    try:
        for k, rid in enumerate(processing_order(regions)):
            mask = np.asarray(regions.labels) == rid
            url, png = png_data_url(region_image(sketch, mask, max_side=cfg.max_side))
            user = user_prompt(history, context)
            req_sampling = sampling | {"seed": int(seed) + k}
            key = cache_key(png, mask, model, system, user, req_sampling)
            ans = cache.get(key)
            if ans is not None:
                stats["cache_hits"] += 1
            else:
                session.sampling = req_sampling
                try:
                    if unreachable:  # the server is unusable for this run
                        raise _Failed(f"{unreachable}; not retried", 0)
                    ans, raw, attempts = session.ask(_messages(system, user, url))
                except _Failed as e:
                    if e.unreachable:
                        unreachable = f"server unusable at {base_url} ({e})"
                    elif e.expired:
                        unreachable = str(e)
                    stats["fallbacks"] += 1
                    stats["retries"] += max(e.attempts - 1, 0)
                    history.append(_after_failure(
                        rid, _fallback_color(regions, rid, history, seed, fill, memo), e))
                    continue
                stats["retries"] += attempts - 1
                cache.put(key, {"answer": ans, "raw": raw, "model": model})
            history.append(_from_answer(rid, ans))
    finally:
        stats["requests"] = session.requests
        if own_client:
            client.close()
    params = {
        "seed": int(seed), "base_url": base_url, "model": model, "max_side": cfg.max_side,
        "response_format": session.formats[0], "temperature": cfg.temperature,
        "max_tokens": int(cfg.max_tokens), "cache_dir": str(cache.dir) if cache.dir else None,
        "order": "largest first", "category": context,
        "prompts_sha256": hashlib.sha256((system + prompt_text("user")).encode()).hexdigest(),
    }
    return ColorPlan(colors=tuple(history), method="vlm", params=params | stats)


def _from_answer(rid: int, ans: Mapping[str, Any]) -> RegionColor:
    """Region ``rid``'s colour as the model's (validated) answer gives it."""
    return RegionColor(
        region_id=rid, h=float(ans["h"]), s=float(ans["s"]), l=float(ans["l"]),
        identified_object=ans["identified_object"],
        palette_concept=ans["palette_concept"],
        rationale=ans["rationale"],
        source="vlm",
    )


def _vlm_client(client: ChatClient | None, base_url: str | None, model: str | None,
                api_key: str | None, *, timeout: float) -> tuple[ChatClient, str, str, bool]:
    """The client, endpoint and model of a run, and whether the run made (so closes) the
    client: a given client keeps its own endpoint, key and timeout.
    """
    if client is None:
        base_url, model, api_key = _endpoint(base_url, model, api_key)
        return ChatClient(base_url, api_key, timeout=timeout), base_url, model, True
    model = model or os.environ.get("TEXSKETCH_VLM_MODEL")
    if not model:
        raise InputError("model: no VLM model; pass model= or set TEXSKETCH_VLM_MODEL")
    return client, client.base_url, model, False


def _messages(system: str, user: str, url: str) -> list[dict[str, Any]]:
    """The chat request of one region: the system prompt, the picture and the user prompt."""
    return [
        {"role": "system", "content": system},
        {
            "role": "user",
            "content": [
                {"type": "image_url", "image_url": {"url": url}},
                {"type": "text", "text": user},
            ],
        },
    ]


def _after_failure(rid: int, c: RegionColor, e: _Failed) -> RegionColor:
    """The offline planner's colour ``c`` of region ``rid``, recorded as the fallback after
    the model's failure ``e``.
    """
    return RegionColor(
        region_id=rid, h=c.h, s=c.s, l=c.l,
        identified_object=c.identified_object,
        palette_concept=c.palette_concept,
        rationale=f"offline planner after the model failed: {c.rationale}",
        source="fallback",
        error=f"{e} (after {e.attempts} attempt(s))" if e.attempts else str(e),
    )
