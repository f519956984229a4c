"""A color plan as a text table (``texsketch colors``)."""

from __future__ import annotations

from collections.abc import Iterable

from .._text import printable
from ._plan import ColorPlan

__all__ = ["format_plan"]


def _swatch(rgb: Iterable[float]) -> str:
    r, g, b = (int(round(v * 255)) for v in rgb)
    return f"\x1b[48;2;{r};{g};{b}m    \x1b[0m"


def format_plan(plan: ColorPlan, *, swatch: bool = False, width: int | None = None) -> str:
    """Render a :class:`ColorPlan` as an aligned table.

    Model and file text is shown with escapes and control characters made printable.

    Parameters
    ----------
    plan : ColorPlan
        The plan to show, one line per region in its order.
    swatch : bool
        Add a column of 24-bit ANSI color swatches (for terminals that support them).
    width : int, optional
        Truncate lines' rationale so each line fits in ``width`` characters.

    Returns
    -------
    str
        A header line and one line per region: id, object, H, S%, L%, hex, source and
        rationale (with the error of a fallback), without a final newline.

    Examples
    --------
    >>> from texsketch.color import ColorPlan, RegionColor
    >>> p = ColorPlan((RegionColor(3, 210.0, 0.5, 0.4, "sky", "calm", "blue sky"),))
    >>> print(format_plan(p))
    region  object  H    S%  L%  hex      source     rationale
    3       sky     210  50  40  #336699  heuristic  blue sky
    """
    head = ["region", "object", "H", "S%", "L%", "hex"]
    rows = []
    for c in plan:
        obj = printable(c.identified_object) or "-"  # model or file text: no escapes
        rows.append(
            [str(c.region_id), obj, f"{c.h:.0f}", f"{100 * c.s:.0f}", f"{100 * c.l:.0f}", c.hex]
        )
    tail_head = ["source", "rationale"]
    tails = []
    for c in plan:
        why = c.rationale
        if c.error:
            why = f"{why} [error: {c.error}]" if why else f"[error: {c.error}]"
        tails.append([printable(c.source), printable(why) if why else "-"])
    cols = len(head)
    widths = [max([len(head[i])] + [len(r[i]) for r in rows]) for i in range(cols)]
    src_w = max([len(tail_head[0])] + [len(t[0]) for t in tails])

    def line(cells: list[str], sw: str, tail: list[str]) -> str:
        parts = [cells[i].ljust(widths[i]) for i in range(cols)]
        if swatch:
            parts.append(sw)
        parts.append(tail[0].ljust(src_w))
        text = "  ".join(parts)
        prefix_len = sum(widths) + 2 * cols + src_w + 2 + (6 if swatch else 0)
        why = tail[1]
        if width is not None and prefix_len + len(why) > width:
            room = max(8, width - prefix_len)
            why = why[: room - 1] + "…" if len(why) > room else why
        return (text + "  " + why).rstrip()

    out = [line(head, "    ", tail_head)]
    for c, r, t in zip(plan, rows, tails, strict=True):
        out.append(line(r, _swatch(c.rgb), t))
    return "\n".join(out)
