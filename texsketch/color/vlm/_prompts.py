"""What the model is shown and what it must answer (§3.2, Appendix A).

The paper's system and user prompts verbatim (``texsketch/data/prompts/``), the history
block of earlier choices, the picture of one region (the sketch with the region in a
vibrant bright red overlay with a dark red border) and the tolerant parser and strict
validator of the answer ``{identified_object, palette_concept, H, S, L, rationale}``.
"""

from __future__ import annotations

import base64
import io
import json
import re
from collections.abc import Iterator, Sequence
from functools import lru_cache
from importlib import resources
from typing import Any

import cv2
import numpy as np
from numpy.typing import ArrayLike, NDArray
from PIL import Image
from scipy import ndimage as ndi

from .._plan import RegionColor
from .._settings import VlmSettings

__all__ = [
    "system_prompt",
    "user_prompt",
    "history_block",
    "region_image",
    "png_data_url",
    "parse_answer",
    "RESPONSE_SCHEMA",
    "HISTORY_PLACEHOLDER",
    "EMPTY_HISTORY",
    "OVERLAY_RGB",
    "BORDER_RGB",
    "OVERLAY_ALPHA",
    "prompt_text",
    "CATEGORY_LINE",
]

_D = VlmSettings

#: The placeholder of the appendix's user prompt that the history replaces.
HISTORY_PLACEHOLDER = "{Previous HSL color choices and reasoning}"
#: The one line added before the paper's user prompt when the category is known (from
#: ``--category``, the file or folder name, a dataset's class): context the paper's
#: prompt does not have, kept apart from its text, which stays verbatim.
CATEGORY_LINE = "CONTEXT: the whole sketch shows: {category}."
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
_TEXT_KEYS = ("identified_object", "palette_concept", "rationale")


@lru_cache(maxsize=2)
def prompt_text(name: str) -> str:
    """The text of the prompt file ``name`` (``"system"`` or ``"user"``), as shipped.

    Parameters
    ----------
    name : str
        ``"system"`` or ``"user"``.

    Returns
    -------
    str
        The file's text, unchanged (the user prompt still holds
        :data:`HISTORY_PLACEHOLDER`).
    """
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
    return prompt_text("system")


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


def user_prompt(history: Sequence[RegionColor] = (), category: str | None = None) -> str:
    """The paper's user prompt (Appendix A) with the history block filled in.

    Parameters
    ----------
    history : sequence of RegionColor
        The regions colored so far (:func:`history_block`).
    category : str, optional
        What the sketch shows; when given, :data:`CATEGORY_LINE` and a blank line come
        before the paper's text (which is unchanged). Printable characters only, at
        most 80 (longer names are cut).

    Returns
    -------
    str
        The prompt, :data:`HISTORY_PLACEHOLDER` replaced.

    Examples
    --------
    >>> EMPTY_HISTORY in user_prompt()
    True
    >>> user_prompt(category="cat").splitlines()[:2]
    ['CONTEXT: the whole sketch shows: cat.', '']
    >>> user_prompt(category="cat").endswith(user_prompt())
    True
    """
    text = prompt_text("user").replace(HISTORY_PLACEHOLDER, history_block(history))
    name = " ".join("".join(ch for ch in (category or "") if ch.isprintable()).split())[:80]
    return f"{CATEGORY_LINE.format(category=name)}\n\n{text}" if name else text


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


def png_data_url(rgb: np.ndarray) -> tuple[str, bytes]:
    r"""A picture as the ``data:image/png;base64,...`` URL sent, and its PNG bytes.

    Parameters
    ----------
    rgb : (h, w, 3) ndarray of uint8
        The picture (:func:`region_image`).

    Returns
    -------
    tuple of (str, bytes)
        The data URL and the PNG file it encodes.

    Examples
    --------
    >>> url, png = png_data_url(np.zeros((2, 2, 3), np.uint8))
    >>> url.startswith("data:image/png;base64,"), png[:4]
    (True, b'\x89PNG')
    """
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
