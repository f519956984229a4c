"""``category="auto"``: a category hint from an input's file name (§3.2, offline planners).

Offline, the colours should still make sense when the file says what it is. For the
``semantic`` planner the stem, then the folder, is looked up in the category knowledge
base (``cat_face.png`` → cat, ``png/airplane/12.png`` → airplane: TU-Berlin keeps its
class in the folder name); for ``heuristic`` a word of it that is a colour name of the
lexicon (``strawberry_simple.png`` → strawberry). An explicit category wins; no match
changes nothing.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from typing import Any

from ._knowledge import load_knowledge
from ._lexicon import category_hint
from ._plan import ColorPlan
from ._settings import ColorSettings

__all__ = ["AUTO", "resolve_category", "note_category_hint", "knowledge_hint"]

#: The ``category`` value that asks for a hint from the input's name.
AUTO = "auto"


def resolve_category(options: Mapping[str, Any], key: str | None) -> tuple[dict[str, Any], str]:
    """``plan_colors`` options with ``category="auto"`` (or no category) resolved.

    Parameters
    ----------
    options : mapping
        ``plan_colors`` keyword arguments (``method`` defaults to
        :attr:`ColorSettings.method`, ``"semantic"``).
    key : str or None
        The input's :func:`~texsketch.seeds.input_key` (``"folder/stem"``); ``None`` for an
        unnamed input (an array), which gets no hint.

    Returns
    -------
    options : dict
        A copy, with ``category`` set from the name when it names a category of the
        knowledge base (``semantic``) or a word of it is a color name of the lexicon
        (``heuristic``), and without ``category="auto"`` otherwise.
    where : str
        Where the hint came from (``"file name 'strawberry_simple'"``), or ``""``.

    See Also
    --------
    category_hint : The lookup of a name's words.
    note_category_hint : Records the hint's origin in the plan.

    Examples
    --------
    >>> resolve_category({"category": "auto"}, "samples/cat_face")
    ({'category': 'cat'}, "file name 'cat_face'")
    >>> resolve_category({"category": "auto"}, "png/airplane/12")
    ({'category': 'airplane'}, "folder 'airplane'")
    >>> resolve_category({"method": "heuristic"}, "fruit/strawberry_simple")
    ({'method': 'heuristic', 'category': 'strawberry'}, "file name 'strawberry_simple'")
    >>> resolve_category({"category": "banana"}, "fruit/strawberry_simple")
    ({'category': 'banana'}, '')
    >>> resolve_category({}, None)
    ({}, '')
    """
    out = dict(options)
    if out.get("category", AUTO) != AUTO:
        return out, ""
    out.pop("category", None)
    method = out.get("method", ColorSettings.method)
    if key is None or method not in ("semantic", "heuristic"):
        return out, ""
    if method == "semantic":
        cat, where = knowledge_hint(key, out.get("knowledge"))
    else:
        cat, where = category_hint(key)
    if cat:
        out["category"] = cat
    return out, where


def knowledge_hint(key: str, knowledge: str | None = None) -> tuple[str | None, str]:
    """The knowledge-base category an input's name denotes: its file stem, then its folder.

    The stem may name it by a word of a compound (``cat_face``, ``house_freehand``); the
    folder must be the category's name or a synonym (``png/airplane/``), so a folder such
    as ``test_table_outputs`` names no table.

    Parameters
    ----------
    key : str
        ``"folder/stem"``, the :func:`texsketch.seeds.input_key` of a path.
    knowledge : str, optional
        A user knowledge file merged over the shipped one.

    Returns
    -------
    category : str or None
        The category's canonical name, None when neither name matches.
    where : str
        Where it came from (``"file name 'cat_face'"``), ``""`` for None.

    Examples
    --------
    >>> knowledge_hint("samples/house_freehand"), knowledge_hint("scans/0042")
    (('house', "file name 'house_freehand'"), (None, ''))
    """
    kb = load_knowledge(knowledge)
    folder, _, stem = str(key).rpartition("/")
    for part, where in ((stem, "file name"), (folder.rpartition("/")[2], "folder")):
        found = kb.find(part) if part else None
        # a folder names a class as a whole (png/airplane/), not by one of its words
        if found is not None and (where == "file name" or not found[1].startswith("word")):
            return found[0].name, f"{where} {part!r}"
    return None, ""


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
    >>> noted.params["category_from"], noted[1].identified_object
    ("file name 'lemon_3'", 'lemon body')
    >>> noted[1].rationale.endswith("category from the file name 'lemon_3'")
    True
    >>> options, where = resolve_category({"method": "heuristic"}, "fruit/lemon_3")
    >>> plan = plan_colors(None, Regions.from_labels(np.ones((4, 4), np.int32)), **options)
    >>> note_category_hint(plan, where)[1].rationale.endswith("hint from the file name 'lemon_3'")
    True
    """
    if not where:
        return plan
    if plan.method == "semantic":  # every choice follows from the category
        first = plan.colors[:1]
        colors = tuple(dataclasses.replace(c, rationale=f"{c.rationale}; category from the "
                                           f"{where}") for c in first) + plan.colors[1:]
        return dataclasses.replace(plan, colors=colors,
                                   params={**plan.params, "category_from": where})
    colors = tuple(
        dataclasses.replace(c, rationale=f"{c.rationale}; hint from the {where}")
        if "category hint" in c.identified_object else c
        for c in plan.colors
    )
    return dataclasses.replace(plan, colors=colors, params={**plan.params, "category_from": where})
