"""The VLM planner of §3.2: prompts, transport, answer cache and the planner itself.

``plan_vlm`` (:mod:`._planner`) asks a vision-language model served behind any
OpenAI-compatible chat endpoint (vLLM, Ollama, LM Studio, llama.cpp) for one colour per
region, with the paper's prompts (:mod:`._prompts`), over a bounded HTTP client of its
own (:mod:`._transport`, no ``openai`` package), caching validated answers
(:mod:`._cache`).
"""

from ._cache import AnswerCache, cache_key, default_cache_dir
from ._planner import MAX_ECHO_CHARS, MAX_RETRY_AFTER, plan_vlm
from ._prompts import (
    BORDER_RGB,
    CATEGORY_LINE,
    EMPTY_HISTORY,
    HISTORY_PLACEHOLDER,
    OVERLAY_ALPHA,
    OVERLAY_RGB,
    RESPONSE_SCHEMA,
    history_block,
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
    TransportError,
    inflate,
)

__all__ = [
    "plan_vlm",
    "ChatClient",
    "TransportError",
    "StatusError",
    "RequestTimeout",
    "ConnectError",
    "ReplyTooLarge",
    "inflate",
    "AnswerCache",
    "cache_key",
    "default_cache_dir",
    "system_prompt",
    "user_prompt",
    "history_block",
    "region_image",
    "png_data_url",
    "parse_answer",
    "prompt_text",
    "RESPONSE_SCHEMA",
    "HISTORY_PLACEHOLDER",
    "CATEGORY_LINE",
    "EMPTY_HISTORY",
    "OVERLAY_RGB",
    "BORDER_RGB",
    "OVERLAY_ALPHA",
    "MAX_REPLY_BYTES",
    "MAX_ECHO_CHARS",
    "MAX_RETRY_AFTER",
]
