"""``category="auto"``: a category hint from an input's file name (§3.2, heuristic planner).

Offline, the largest region's color should still make sense when the file says what it
is: ``strawberry_simple.png`` → strawberry, ``png/lemon/12.png`` → lemon (TU-Berlin keeps
its class in the folder name). An explicit category wins; no match changes nothing.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from typing import Any

from ._lexicon import category_hint
from ._plan import ColorPlan

__all__ = ["AUTO", "resolve_category", "note_category_hint"]

#: The ``category`` value that asks for a hint from the input's name.
AUTO = "auto"


def resolve_category(options: Mapping[str, Any], key: str | None) -> tuple[dict[str, Any], str]:
    """``plan_colors`` options with ``category="auto"`` (or no category) resolved.

    Parameters
    ----------
    options : mapping
        ``plan_colors`` keyword arguments (``method`` defaults to ``"heuristic"``).
    key : str or None
        The input's :func:`~texsketch.seeds.input_key` (``"folder/stem"``); ``None`` for an
        unnamed input (an array), which gets no hint.

    Returns
    -------
    options : dict
        A copy, with ``category`` set from the name when a word of it is a color name of
        the lexicon, and without ``category="auto"`` otherwise.
    where : str
        Where the hint came from (``"file name 'strawberry_simple'"``), or ``""``.

    See Also
    --------
    category_hint : The lookup of a name's words.
    note_category_hint : Records the hint's origin in the plan.

    Examples
    --------
    >>> resolve_category({"category": "auto"}, "fruit/strawberry_simple")
    ({'category': 'strawberry'}, "file name 'strawberry_simple'")
    >>> resolve_category({"category": "banana"}, "fruit/strawberry_simple")
    ({'category': 'banana'}, '')
    >>> resolve_category({}, None)
    ({}, '')
    """
    out = dict(options)
    if out.get("category", AUTO) != AUTO:
        return out, ""
    out.pop("category", None)
    if key is None or out.get("method", "heuristic") != "heuristic":
        return out, ""
    cat, where = category_hint(key)
    if cat:
        out["category"] = cat
    return out, where


def note_category_hint(plan: ColorPlan, where: str) -> ColorPlan:
    """The plan with the origin of an automatic category hint recorded.

    Parameters
    ----------
    plan : ColorPlan
        A plan made with the ``category`` of :func:`resolve_category`.
    where : str
        Its second result, where the hint came from; ``""`` changes nothing.

    Returns
    -------
    ColorPlan
        ``plan`` with ``params["category_from"] = where`` and the origin appended to the
        rationale of the region the hint colored.

    Examples
    --------
    >>> import numpy as np
    >>> from texsketch.color import plan_colors
    >>> from texsketch.segmentation import Regions
    >>> options, where = resolve_category({"category": "auto"}, "fruit/lemon_3")
    >>> plan = plan_colors(None, Regions.from_labels(np.ones((4, 4), np.int32)), **options)
    >>> noted = note_category_hint(plan, where)
    >>> noted.params["category_from"]
    "file name 'lemon_3'"
    >>> noted[1].rationale.endswith("hint from the file name 'lemon_3'")
    True
    """
    if not where:
        return plan
    colors = tuple(
        dataclasses.replace(c, rationale=f"{c.rationale}; hint from the {where}")
        if "category hint" in c.identified_object else c
        for c in plan.colors
    )
    return dataclasses.replace(plan, colors=colors, params={**plan.params, "category_from": where})
