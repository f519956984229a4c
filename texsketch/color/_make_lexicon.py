"""Regenerate ``texsketch/data/color_lexicon.json`` from matplotlib's named colors.

The category lexicon of the heuristic planner is package data, so the planner itself
does not need matplotlib. This script rebuilds it (matplotlib ≥ 3.8 required)::

    python -m texsketch.color._make_lexicon

Sources: the 949 XKCD color-survey names (``matplotlib._color_data.XKCD_COLORS``,
CC0, https://xkcd.com/color/rgb/) and the 148 CSS4 names
(``matplotlib._color_data.CSS4_COLORS``). XKCD names win when both define a name.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from .._optional import require

OUT = Path(__file__).resolve().parents[1] / "data" / "color_lexicon.json"


def build() -> dict[str, Any]:
    """The lexicon as a dict (needs matplotlib).

    Returns
    -------
    dict
        ``{"source": str, "colors": {name: "#rrggbb"}}``, names lower case and sorted.

    Raises
    ------
    texsketch._optional.MissingDependency
        When matplotlib is not installed.
    """
    purpose = "regenerating the color lexicon"
    matplotlib = require("matplotlib", purpose=purpose)
    cd = require("matplotlib._color_data", purpose=purpose)
    colors: dict[str, str] = {}
    for name, code in cd.CSS4_COLORS.items():
        colors[name.lower()] = code.lower()
    for name, code in cd.XKCD_COLORS.items():
        colors[name.removeprefix("xkcd:").lower()] = code.lower()
    return {
        "source": f"matplotlib {matplotlib.__version__}: XKCD_COLORS (CC0) and CSS4_COLORS",
        "colors": dict(sorted(colors.items())),
    }


def main() -> None:  # pragma: no cover - a maintenance script
    """Write :data:`OUT` and say how many names it holds."""
    OUT.write_text(json.dumps(build(), indent=1) + "\n", encoding="utf-8")
    print(f"wrote {OUT} ({len(build()['colors'])} names)")


if __name__ == "__main__":  # pragma: no cover
    main()
