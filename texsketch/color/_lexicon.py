"""Word → color lexicon for the ``category`` hint of the heuristic planner.

The lexicon is ``texsketch/data/color_lexicon.json``: the XKCD color-survey names and
the CSS4 names as matplotlib ships them (regenerate with
``python -m texsketch.color._make_lexicon``). A category matches every color name that
contains it as whole words, e.g. ``"banana"`` → ``banana``, ``banana yellow``;
``"grass"`` → ``grass``, ``grass green``, ``dark grass green``, ``light grass green``.
"""

from __future__ import annotations

import json
import re
from functools import lru_cache
from importlib import resources

__all__ = ["lexicon", "lookup_category", "normalize_category", "category_hint", "singular_forms"]


@lru_cache(maxsize=1)
def lexicon() -> dict[str, str]:
    """``{color name: "#rrggbb"}`` from the package data (names lower case)."""
    text = resources.files("texsketch").joinpath("data/color_lexicon.json").read_text("utf-8")
    return dict(json.loads(text)["colors"])


def normalize_category(category: str) -> str:
    """Lower case, ``_``/``-`` → space, runs of spaces collapsed.

    >>> normalize_category("  Hot_Dog ")
    'hot dog'
    """
    return " ".join(re.sub(r"[_\-]+", " ", str(category)).lower().split())


def _matches(word: str) -> list[tuple[str, str]]:
    pat = re.compile(rf"(?:^| ){re.escape(word)}(?: |$)")
    return [(n, c) for n, c in sorted(lexicon().items()) if pat.search(n)]


#: English plural endings -> the singular's ending, tried in this order.
_PLURALS = (("ves", "f"), ("ies", "y"), ("es", ""), ("s", ""))


def singular_forms(word: str) -> list[str]:
    """Candidate singulars of a word or name, by its last word (``"leaves"`` → leaf, ...).

    The one set of plural rules of the package: every ending of ``-ves`` (→ ``-f``),
    ``-ies`` (→ ``-y``), ``-es`` and ``-s`` that leaves at least two letters, in that order.
    The callers keep the first candidate that is a known name.

    >>> singular_forms("leaves"), singular_forms("cherries"), singular_forms("boxes")
    (['leaf', 'leav', 'leave'], ['cherry', 'cherri', 'cherrie'], ['box', 'boxe'])
    >>> singular_forms("hot dogs"), singular_forms("es")
    (['hot dog'], [])
    """
    return [word[: -len(end)] + rep for end, rep in _PLURALS
            if word.endswith(end) and len(word) > len(end) + 1]


def lookup_category(category: str) -> list[tuple[str, str]]:
    """Color names matching a category word, exact name first, then alphabetical.

    A plural (``"bananas"``, ``"cherries"``) falls back to its singular when the plural
    itself matches nothing. Returns an empty list for unknown words.

    >>> lookup_category("Banana")
    [('banana', '#ffff7e'), ('banana yellow', '#fafe4b')]
    >>> lookup_category("zebra")
    []
    """
    word = normalize_category(category)
    if not word:
        return []
    for w in [word, *singular_forms(word)]:
        found = _matches(w)
        if found:
            found.sort(key=lambda nc: (nc[0] != w, nc[0]))
            return found
    return []


def _exact(word: str) -> str | None:
    """``word`` (or its singular) when it is itself a color name of the lexicon."""
    names = lexicon()
    return next((w for w in [word, *singular_forms(word)] if w in names), None)


def category_hint(key: str) -> tuple[str | None, str]:
    """A category word from an input's name: its file stem first, then its folder.

    The stem's and then the folder's words (split at ``_``, ``-``, spaces and digits),
    longest phrase first and, among equally long ones, the last first (the head noun of
    an English compound), are looked up as whole color names of the lexicon, so
    ``strawberry_simple`` gives ``strawberry``, ``ice_cream_cone`` ``cream`` (not
    ``ice``) and ``soft_drink`` nothing (``soft`` is only part of ``soft blue``).

    Parameters
    ----------
    key : str
        ``"folder/stem"``, the :func:`texsketch.seeds.input_key` of a path.

    Returns
    -------
    category : str or None
        The first word (or phrase) that is a color name, None when there is none.
    where : str
        Where it came from (``"file name 'strawberry_simple'"``), ``""`` for None.

    Examples
    --------
    >>> category_hint("fruit/strawberry_simple")
    ('strawberry', "file name 'strawberry_simple'")
    >>> category_hint("lemon/12")
    ('lemon', "folder 'lemon'")
    >>> category_hint("food/ice_cream_cone")[0]
    'cream'
    >>> category_hint("sketches/soft_drink")
    (None, '')
    """
    folder, _, stem = str(key).rpartition("/")
    for part, where in ((stem, "file name"), (folder, "folder")):
        words = [w for w in re.split(r"[^a-z]+", part.lower()) if w]
        for n in range(len(words), 0, -1):
            for i in reversed(range(len(words) - n + 1)):  # the head noun comes last
                found = _exact(" ".join(words[i : i + n]))
                if found:
                    return found, f"{where} {part!r}"
    return None, ""
