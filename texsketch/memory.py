"""The memory budget: every stage estimates its peak from the pixel count and refuses
an image it cannot process within the budget *before* allocating anything.

The budget is the peak resident memory (RSS) of one texsketch process working on one
image: :data:`MEMORY_BUDGET` = 2 GiB, or ``$TEXSKETCH_MEMORY_BUDGET`` (bytes, or with a
``K``/``M``/``G`` suffix). The per-stage costs in :data:`BYTES_PER_PIXEL` are the peak
bytes per pixel measured by ``benchmarks/bench_memory.py`` on the bundled samples at
1024² and 2048² (peak RSS above the interpreter, rounded up with a margin), and
:data:`BASELINE_BYTES` is the interpreter with NumPy, SciPy, OpenCV and Pillow loaded.

>>> check_memory("segment", (512, 512))  # well inside the budget
>>> max_pixels("segment") > 512 * 512
True
"""

from __future__ import annotations

import ctypes
import os
import platform
import re
from collections.abc import Iterable, Sequence

from .errors import InputError

__all__ = ["MEMORY_BUDGET", "BYTES_PER_PIXEL", "COLORIZE_TEXTURE_BYTES_PER_PIXEL",
           "BYTES_PER_REGION", "BYTES_PER_SPLAT_PIXEL", "SPLAT_CHUNK_PIXELS",
           "MAX_SPLAT_PIXELS_PER_PIXEL", "BASELINE_BYTES", "budget",
           "texture_bytes", "check_memory", "check_primitives", "max_pixels",
           "MMAP_THRESHOLD", "TRIM_THRESHOLD", "MALLOC_ENV", "tune_malloc"]

#: Default peak-RSS budget of one process on one image: 2 GiB.
MEMORY_BUDGET = 2 << 30
#: RSS of the interpreter with the core libraries imported (measured ≈ 190 MB).
BASELINE_BYTES = 320 << 20
#: Peak bytes per pixel of each stage on top of the baseline (measured, with margin;
#: ``benchmarks/bench_memory.py`` prints the current figures).
BYTES_PER_PIXEL = {
    "load": 24,
    "segment": 80,
    "plan_colors": 60,
    "describe": 100,
    "stylize": 80,
    "composite": 20,
    # the whole of colorize: its stages one after the other, each stage's output kept
    # (the Result holds them all), checked before the first stage runs; the fixed part
    # is in the baseline. Measured for base/cel: 128, 115, 102 B/px at 1024², 2048²,
    # 4096² (pencil, crosshatch 121 and 109 at 2048²)
    "colorize": 105,
}
#: Further bytes per pixel of stylize and of colorize for a style with whole-image
#: textures beyond the base preset's (mask warp, wash, edge pooling, dry brush:
#: watercolor, inkwash, marker, gouache): colorize measured 133-141 B/px at 2048², 175
#: for watercolor at 1024² (stylize 124).
COLORIZE_TEXTURE_BYTES_PER_PIXEL = 40

#: Peak bytes per region of the stages whose cost also grows with the region count (a
#: drawing with thousands of tiny cells costs far more than its pixels say): measured
#: on a 1024² grid of 12-px cells (7225 regions), ~21 KB per region for plan_colors;
#: segment stays within its pixel cost (28900 regions of a 2048² grid: 66 B/px).
BYTES_PER_REGION = {
    "plan_colors": 48 << 10,
}
#: Peak bytes per evaluated window pixel of a stochastic primitive layer
#: (:func:`~texsketch.stylization.dot_layer`, :func:`~texsketch.stylization.stroke_layer`
#: evaluate every pixel of a (2R + 1)² window around each primitive at once): measured
#: 54 (dots) and 86 (strokes) on 256² layers of 5-6 million window pixels.
BYTES_PER_SPLAT_PIXEL = {"dots": 64, "strokes": 96}
#: Window pixels a primitive layer evaluates at once (bounds its temporaries: a few tens
#: of MB whatever the primitive count).
SPLAT_CHUNK_PIXELS = 1 << 18
#: The most window pixels a primitive layer may evaluate per image pixel: the base style
#: evaluates about 4 (strokes 3.5, dots 0.6), inkwash's fine stipple 2.4; the largest
#: primitives on the finest lattices of the style ranges would take hundreds, minutes of
#: work at 512² and hours at 4096².
MAX_SPLAT_PIXELS_PER_PIXEL = 128

_UNITS = {"": 1, "K": 1 << 10, "M": 1 << 20, "G": 1 << 30}


def texture_bytes(style: object, shape: Sequence[int]) -> int:
    """The extra bytes of a style's whole-image textures on an image of ``shape``.

    Parameters
    ----------
    style : Style
        The style (its ``mask_warp``, ``wash_octaves``, ``edge_darkening`` and
        ``drybrush_strength``).
    shape : sequence of int
        The image's ``(H, W, ...)``.

    Returns
    -------
    int
        H·W·:data:`COLORIZE_TEXTURE_BYTES_PER_PIXEL` when the style makes any of those
        textures, else 0: the ``extra_bytes`` of the stylize and colorize checks.

    Examples
    --------
    >>> from texsketch.styles import load_style
    >>> [texture_bytes(load_style(s), (100, 100)) for s in ("base", "watercolor")]
    [0, 400000]
    """
    textured = any(float(getattr(style, k, 0) or 0) > 0 for k in
                   ("mask_warp", "wash_octaves", "edge_darkening", "drybrush_strength"))
    return int(shape[0]) * int(shape[1]) * COLORIZE_TEXTURE_BYTES_PER_PIXEL if textured else 0


def budget() -> int:
    """The memory budget of one process on one image, in bytes.

    Returns
    -------
    int
        ``$TEXSKETCH_MEMORY_BUDGET`` if set (bytes, or a number with a ``K``/``M``/``G``
        suffix, optionally followed by ``iB``/``B``), else :data:`MEMORY_BUDGET`.

    Raises
    ------
    InputError
        ``$TEXSKETCH_MEMORY_BUDGET`` is set but is not a size.

    Examples
    --------
    >>> from unittest import mock
    >>> with mock.patch.dict("os.environ", {"TEXSKETCH_MEMORY_BUDGET": "1.5G"}):
    ...     budget()
    1610612736
    >>> MEMORY_BUDGET
    2147483648
    """
    raw = os.environ.get("TEXSKETCH_MEMORY_BUDGET", "").strip()
    if not raw:
        return MEMORY_BUDGET
    m = re.fullmatch(r"(\d+(?:\.\d+)?)\s*([KMG]?)i?B?", raw, re.I)
    if not m:
        raise InputError(
            f"TEXSKETCH_MEMORY_BUDGET: expected bytes or a size such as 4G, got {raw!r}"
        )
    return int(float(m.group(1)) * _UNITS[m.group(2).upper()])


def max_pixels(stage: str) -> int:
    """The largest image (in pixels) ``stage`` processes within the budget.

    Parameters
    ----------
    stage : str
        A stage of :data:`BYTES_PER_PIXEL` (``"load"``, ``"segment"``, ...).

    Returns
    -------
    int
        (:func:`budget` - :data:`BASELINE_BYTES`) / the stage's bytes per pixel.

    Examples
    --------
    >>> max_pixels("describe") == (budget() - BASELINE_BYTES) // BYTES_PER_PIXEL["describe"]
    True
    """
    return max(0, budget() - BASELINE_BYTES) // BYTES_PER_PIXEL[stage]


def check_memory(stage: str, shape: Sequence[int], *, name: str | None = None,
                 extra_bytes: int = 0, regions: int = 0) -> None:
    """Refuse an image of ``shape`` that ``stage`` cannot process within the budget.

    Parameters
    ----------
    stage : str
        A stage of :data:`BYTES_PER_PIXEL`.
    shape : sequence of int
        The image's ``(H, W, ...)``; only the first two are used.
    name : str, optional
        The input's name for the message (default ``"sketch"``).
    extra_bytes : int
        A cost that does not scale with the pixel count (e.g. a file's decoded pixels).
    regions : int
        The number of regions, for the stages of :data:`BYTES_PER_REGION`.

    Returns
    -------
    None
        When :data:`BASELINE_BYTES` + H·W·bytes per pixel + regions·bytes per region +
        ``extra_bytes`` fits :func:`budget`.

    Raises
    ------
    InputError
        Otherwise: one line with the estimate, the budget and a ``--max-side`` that fits
        (or, when the regions cost most, a larger ``--min-area``).

    Examples
    --------
    >>> check_memory("stylize", (1024, 1024))
    >>> check_memory("stylize", (40000, 30000), name="big.png")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    texsketch.errors.InputError: big.png: stylize of a 30000x40000 image needs about 89.7 GiB, ...
    >>> check_memory("plan_colors", (2048, 2048), regions=200_000)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    texsketch.errors.InputError: sketch: plan_colors of 200000 regions needs about 9.7 GiB, ...
    """
    h, w = int(shape[0]), int(shape[1])
    by_regions = int(regions) * BYTES_PER_REGION.get(stage, 0)
    need = BASELINE_BYTES + h * w * BYTES_PER_PIXEL[stage] + by_regions + int(extra_bytes)
    limit = budget()
    if need > limit and by_regions > h * w * BYTES_PER_PIXEL[stage]:
        raise InputError(
            f"{name or 'sketch'}: {stage} of {int(regions)} regions needs about {_gib(need)} "
            f"GiB, above the memory budget of {_gib(limit)} GiB; merge the small ones "
            "(a larger --min-area / min_area=), downsample (--max-side) or raise "
            "TEXSKETCH_MEMORY_BUDGET"
        )
    if need > limit:
        # a --max-side that the most demanding stage of the pipeline fits in
        worst = max(BYTES_PER_PIXEL.values())
        side = int((max(0, limit - BASELINE_BYTES - extra_bytes)
                    / worst * max(h, w) / max(min(h, w), 1)) ** 0.5)
        raise InputError(
            f"{name or 'sketch'}: {stage} of a {w}x{h} image needs about {_gib(need)} GiB, "
            f"above the memory budget of {_gib(limit)} GiB; downsample it (--max-side "
            f"{max(side, 1)} / max_side=) or raise TEXSKETCH_MEMORY_BUDGET"
        )


def _gib(n: int) -> str:
    return f"{n / (1 << 30):.1f}"


def check_primitives(kind: str, count: int, radius: int, shape: Sequence[int], *,
                     settings: str, chunk: int = SPLAT_CHUNK_PIXELS) -> None:
    """Refuse a primitive layer whose windows are too much work or would not fit the budget.

    A layer evaluates every pixel of a (2R + 1)² window around each of its ``count``
    primitives, ``chunk`` window pixels at a time; the style's lattice step and
    primitive size set both, so values each inside their documented range can still
    multiply into hours of work. The work is bounded by :data:`MAX_SPLAT_PIXELS_PER_PIXEL`
    window pixels per image pixel (the base style evaluates about 4), the memory by the
    stylize cost of the pixels and one chunk.

    Parameters
    ----------
    kind : str
        The layer: a key of :data:`BYTES_PER_SPLAT_PIXEL` (``"dots"``, ``"strokes"``).
    count : int
        The number of primitives.
    radius : int
        R, the half-width of each primitive's window, px.
    shape : sequence of int
        The image's ``(H, W)``.
    settings : str
        The style settings that chose ``count`` and ``radius``, for the message.
    chunk : int
        Window pixels evaluated at once (at least one whole window).

    Returns
    -------
    None
        When count·(2R + 1)² ≤ :data:`MAX_SPLAT_PIXELS_PER_PIXEL`·max(H·W, 256²) and
        :data:`BASELINE_BYTES` + the stylize cost of the pixels + one chunk of
        :data:`BYTES_PER_SPLAT_PIXEL` of ``kind`` fits :func:`budget`.

    Raises
    ------
    InputError
        Otherwise: one line naming the settings, the work or the memory, and the limit.

    Examples
    --------
    >>> check_primitives("dots", 4096, 2, (512, 512), settings="dot_spacing=8, dot_r0=1.2")
    >>> check_primitives("dots", 65536, 33, (512, 512), settings="dot_spacing=2, dot_r0=32")
    ... # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    texsketch.errors.InputError: style: dot_spacing=2, dot_r0=32 make 65536 dots of 67x67 px: ...
    """
    h, w = int(shape[0]), int(shape[1])
    side = 2 * int(radius) + 1
    work = int(count) * side * side
    allowed = MAX_SPLAT_PIXELS_PER_PIXEL * max(h * w, 1 << 16)
    if work > allowed:
        raise InputError(
            f"style: {settings} make {int(count)} {kind} of {side}x{side} px: {work / 1e6:.0f} "
            f"million window pixels to evaluate, {work / max(h * w, 1):.0f} per image pixel "
            f"(at most {MAX_SPLAT_PIXELS_PER_PIXEL}); use a larger spacing or smaller "
            "primitives"
        )
    need = (BASELINE_BYTES + h * w * BYTES_PER_PIXEL["stylize"]
            + min(work, max(int(chunk), side * side)) * BYTES_PER_SPLAT_PIXEL[kind])
    limit = budget()
    if need > limit:
        raise InputError(
            f"style: {settings} make {int(count)} {kind} of {side}x{side} px that need about "
            f"{_gib(need)} GiB, above the memory budget of {_gib(limit)} GiB; use a larger "
            "spacing or smaller primitives (or raise TEXSKETCH_MEMORY_BUDGET)"
        )


#: glibc's ``M_MMAP_THRESHOLD`` that :func:`tune_malloc` sets: arrays up to 32 MiB (its
#: largest allowed value on 64-bit systems; a 2048² float64 field) come from the heap and
#: are reused, instead of each being a fresh ``mmap`` whose pages fault in again.
MMAP_THRESHOLD = 32 << 20
#: glibc's ``M_TRIM_THRESHOLD`` that :func:`tune_malloc` sets: freed memory at the top of
#: the heap is given back to the system above 64 MiB.
TRIM_THRESHOLD = 64 << 20
#: The environment variables by which a user fixes glibc's malloc settings themselves
#: (``GLIBC_TUNABLES`` when it names a ``glibc.malloc`` tunable); :func:`tune_malloc`
#: leaves such a process alone.
MALLOC_ENV = ("MALLOC_MMAP_THRESHOLD_", "MALLOC_TRIM_THRESHOLD_", "MALLOC_TOP_PAD_",
              "MALLOC_MMAP_MAX_", "MALLOC_ARENA_MAX", "GLIBC_TUNABLES")
_M_TRIM_THRESHOLD, _M_MMAP_THRESHOLD = -1, -3  # glibc's <malloc.h>
_TUNED: list[bool] = []  # once per process


def tune_malloc(ignore: Iterable[tuple[str, str]] = ()) -> bool:
    """Set glibc's malloc thresholds for image work, once per process; True if set.

    glibc serves each allocation above its mmap threshold (128 KiB at start) from a
    fresh ``mmap`` until the first such block is freed, and for ever once any threshold is
    fixed through the environment (Dask's nannies set ``MALLOC_TRIM_THRESHOLD_=65536``
    for their workers): every whole-image temporary then pays its page faults again. This
    sets :data:`MMAP_THRESHOLD` and :data:`TRIM_THRESHOLD` with ``mallopt``. Measured on
    ``colorize`` (house, 512², watercolor, CPU per call over a fresh process's first 15
    calls): 164 -> 119 ms, and 380 -> 129 ms with Dask's variable; 1024²/2048²: 6-8 %
    less, the same peak RSS. A warm process without the variable gains nothing
    (``texsketch bench`` at 512²: 92.4 vs 94.0 ms), nor do local ``generate`` workers
    (which run without it): the gain is for processes with a fixed threshold, such as
    batch and ``--scheduler`` workers. ``texsketch generate``'s workers call it before
    their first task.

    Nothing is changed (False) when the C library is not glibc, or when the user fixed a
    malloc setting (:data:`MALLOC_ENV`) other than the ``(name, value)`` pairs of
    ``ignore`` (another program's defaults, such as Dask's).

    Parameters
    ----------
    ignore : iterable of (str, str)
        Environment entries that are not the user's choice.

    Returns
    -------
    bool
        Whether this process's thresholds are now texsketch's (the first call's answer).

    Examples
    --------
    In a Dask worker (glibc, no malloc setting of the user's):

    >>> tune_malloc(ignore=[("MALLOC_TRIM_THRESHOLD_", "65536")])
    True
    """
    if not _TUNED:
        _TUNED.append(_tune({(str(k), str(v)) for k, v in ignore}))
    return _TUNED[0]


def _tune(ignore: set[tuple[str, str]]) -> bool:
    for name in MALLOC_ENV:
        value = os.environ.get(name)
        if value is None or (name, value) in ignore:
            continue
        if name != "GLIBC_TUNABLES" or "glibc.malloc." in value:
            return False  # the user's own malloc settings
    if platform.libc_ver()[0] != "glibc":
        return False
    try:
        mallopt = ctypes.CDLL(None).mallopt
    except (OSError, AttributeError):
        return False
    mallopt.argtypes, mallopt.restype = (ctypes.c_int, ctypes.c_int), ctypes.c_int
    return bool(mallopt(_M_MMAP_THRESHOLD, MMAP_THRESHOLD) == 1
                and mallopt(_M_TRIM_THRESHOLD, TRIM_THRESHOLD) == 1)
