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

import os
import re

from .errors import InputError

__all__ = ["MEMORY_BUDGET", "BYTES_PER_PIXEL", "BASELINE_BYTES", "budget", "check_memory",
           "max_pixels"]

#: Default peak-RSS budget of one process on one image: 2 GiB.
MEMORY_BUDGET = 2 << 30
#: RSS of the interpreter with the core libraries imported (measured ≈ 190 MB).
BASELINE_BYTES = 320 << 20
#: Peak bytes per pixel of each stage on top of the baseline (measured, with margin;
#: ``benchmarks/bench_memory.py`` prints the current figures).
BYTES_PER_PIXEL = {
    "load": 24,
    "segment": 120,
    "plan_colors": 60,
    "describe": 200,
    "stylize": 260,
    "composite": 120,
}

_UNITS = {"": 1, "K": 1 << 10, "M": 1 << 20, "G": 1 << 30}


def budget() -> int:
    """The budget in bytes: ``$TEXSKETCH_MEMORY_BUDGET`` if set, else :data:`MEMORY_BUDGET`."""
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
    """The largest image (in pixels) ``stage`` processes within the budget."""
    return max(0, budget() - BASELINE_BYTES) // BYTES_PER_PIXEL[stage]


def check_memory(stage: str, shape, *, name: str | None = None, extra_bytes: int = 0) -> None:
    """Refuse (InputError) an image of ``shape`` that ``stage`` cannot process in the budget.

    ``extra_bytes`` adds a cost that does not scale with the pixel count.
    """
    h, w = int(shape[0]), int(shape[1])
    need = BASELINE_BYTES + h * w * BYTES_PER_PIXEL[stage] + int(extra_bytes)
    limit = budget()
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
