"""The category knowledge base of the ``semantic`` planner (§3.2), and its look-up.

The shipped base is ``texsketch/data/categories.json`` (made by
``python -m texsketch.color._make_knowledge``): for every class of QuickDraw (345) and
TU-Berlin (250) and every bundled sample, the object's colour options with weights, its
typical parts (each with colour options and the geometric roles it is matched to) and its
synonyms, plurals and compound forms. A user's JSON or TOML file with the same schema
merges over it (``knowledge=`` / ``--knowledge``); see ``docs/color.md``.

>>> kb = load_knowledge()
>>> kb.find("Cats")[0].name, kb.find("cat_face")[0].name, kb.find("zorblax")
('cat', 'cat', None)
>>> sorted(kb.find("cat")[0].colors)[:3]
['black', 'brown', 'cream']
"""

from __future__ import annotations

import json
import math
import os
import re
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass, field
from functools import lru_cache
from importlib import resources
from pathlib import Path
from typing import Any

from ..errors import InputError
from ..io import read_text
from ._lexicon import singular_forms

__all__ = ["Category", "Part", "KnowledgeBase", "load_knowledge", "ROLE_TAGS",
           "RELATIONS", "OBJECT", "normalize_name"]

#: Geometric tags a role may join with ``+`` (computed by ``texsketch.color._roles``).
ROLE_TAGS = ("main", "inside", "nested", "outside", "top", "bottom", "side", "pair", "ring",
             "ring_center", "long", "round", "ground", "sky", "base", "big", "small",
             "tiny", "center", "below_pair", "piece", "tip")
#: Relations a role may name to another part of the same category (``in:eye``).
RELATIONS = ("in", "above", "below", "beside")
#: The colour option meaning "the colour drawn for the object".
OBJECT = "object"
_HEX = re.compile(r"^#[0-9a-fA-F]{6}$")


def normalize_name(name: str) -> str:
    """Lower case, ``_``/``-`` → space, runs of spaces collapsed.

    >>> normalize_name("  Teddy-Bear_2 ")
    'teddy bear 2'
    """
    return " ".join(re.sub(r"[_\-]+", " ", str(name)).lower().split())


@dataclass(frozen=True)
class Part:
    """A typical part of a category: its colour options and geometric roles.

    Parameters
    ----------
    name : str
        The part (``"ear"``, ``"trunk"``).
    colors : dict
        ``{colour name or "object": weight}``.
    roles : tuple of str
        Alternatives, most specific first: tags of :data:`ROLE_TAGS` joined by ``+``,
        or relations ``in:PART`` / ``above:PART`` / ``below:PART`` / ``beside:PART``.
    """

    name: str
    colors: dict[str, float]
    roles: tuple[str, ...]


@dataclass(frozen=True)
class Category:
    """One category: its colour options, parts and names.

    Parameters
    ----------
    name : str
        The canonical name (normalised).
    family : str
        The family it was written from (``"mammal"``, ``"vehicle"``, ...).
    colors : dict
        ``{colour name: weight}`` of the object as a whole.
    parts : dict
        ``{part name: Part}``, in matching order.
    synonyms : tuple of str
        Other names, plurals and compound forms (normalised).
    """

    name: str
    family: str
    colors: dict[str, float]
    parts: dict[str, Part]
    synonyms: tuple[str, ...] = ()


@dataclass(frozen=True)
class KnowledgeBase:
    """Named colours and categories, with a name index.

    Parameters
    ----------
    colors : dict
        ``{colour name: "#rrggbb"}``.
    categories : dict
        ``{name: Category}``.
    sources : tuple of str
        Where the facts come from, and any user file merged in.
    """

    colors: dict[str, str]
    categories: dict[str, Category]
    sources: tuple[str, ...] = ()
    _index: dict[str, str] = field(default_factory=dict, init=False, repr=False,
                                   compare=False)

    def __post_init__(self) -> None:
        idx: dict[str, str] = {}
        for name, cat in self.categories.items():
            for s in cat.synonyms:
                idx.setdefault(s, name)
        for name in self.categories:  # a category's own name wins over a synonym
            idx[name] = name
        self._index.update(idx)

    def hex(self, color: str) -> str:
        """The ``#rrggbb`` of a colour option.

        Parameters
        ----------
        color : str
            A name of :attr:`colors` or a ``#rrggbb`` code.

        Returns
        -------
        str
            ``"#rrggbb"``, lower case.

        Raises
        ------
        KeyError
            An unknown name.

        Examples
        --------
        >>> kb = load_knowledge()
        >>> kb.hex("orange tabby"), kb.hex("#AABBCC")
        ('#dc8a3f', '#aabbcc')
        """
        return color.lower() if _HEX.match(color) else self.colors[color]

    def find(self, name: str | None) -> tuple[Category, str] | None:
        """The category a name denotes, and how it was matched.

        Tried in order: the name itself or a synonym (``"kitties"``), the name without a
        parenthesised note (``"bear (animal)"``), then its words' phrases, longest first
        and the last first (the head noun of a compound: ``"ice_cream_cone"`` →
        ``ice cream``, ``"person_bust"`` → ``person``), skipping digits.

        Parameters
        ----------
        name : str or None
            A class name, file stem or user hint.

        Returns
        -------
        (Category, str) or None
            The category and ``"name"``, ``"synonym 'kitty'"`` or ``"word 'cat'"``; None
            when nothing matches.

        Examples
        --------
        >>> kb = load_knowledge()
        >>> [(c.name, how) for c, how in map(kb.find, ["bear (animal)", "house_freehand"])]
        [('bear', "synonym 'bear (animal)'"), ('house', "word 'house'")]
        """
        if not name:
            return None
        n = normalize_name(name)
        tries = [n, normalize_name(re.sub(r"\(.*?\)", " ", n))]
        tries += [s for t in tries[:2] for s in singular_forms(t)]
        for t in tries:
            if t in self._index:
                key = self._index[t]
                return self.categories[key], ("name" if t == key else f"synonym {t!r}")
        words = [w for w in re.split(r"[^a-z]+", n) if w]
        for k in range(len(words), 0, -1):  # all the words too: "lemon_3" → lemon
            for i in reversed(range(len(words) - k + 1)):
                phrase = " ".join(words[i:i + k])
                if phrase in self._index:
                    return self.categories[self._index[phrase]], f"word {phrase!r}"
        return None


# --- loading and validation ----------------------------------------------------------------
def _fail(where: str, key: str, what: str) -> InputError:
    return InputError(f"{where}: {key}: {what}")


def _weights(value: Any, where: str, key: str, colors: Mapping[str, str]) -> dict[str, float]:
    if not isinstance(value, Mapping) or not value:
        raise _fail(where, key, f"expected a non-empty table {{colour: weight}}, got {value!r}")
    out = {}
    for c, w in value.items():
        if not isinstance(c, str) or not (c == OBJECT or c in colors or _HEX.match(c)):
            raise _fail(where, f"{key}.{c}", "unknown colour (not a name of 'colors', "
                        "'object' or #rrggbb)")
        if isinstance(w, bool) or not isinstance(w, int | float) or not math.isfinite(w) \
                or w <= 0:
            raise _fail(where, f"{key}.{c}", f"weight must be a positive number, got {w!r}")
        out[c] = float(w)
    return out


def _roles(value: Any, where: str, key: str) -> tuple[str, ...]:
    if isinstance(value, str) or not isinstance(value, list | tuple) or not value:
        raise _fail(where, key, f"expected a non-empty list of roles, got {value!r}")
    for alt in value:
        if not isinstance(alt, str) or not alt:
            raise _fail(where, key, f"expected role strings, got {alt!r}")
        for term in alt.split("+"):
            rel, sep, part = term.partition(":")
            if sep:
                if rel not in RELATIONS or not part:
                    raise _fail(where, key, f"unknown relation {term!r} in {alt!r}; valid: "
                                + ", ".join(f"{r}:PART" for r in RELATIONS))
            elif term not in ROLE_TAGS:
                raise _fail(where, key, f"unknown role tag {term!r} in {alt!r}; valid: "
                            + ", ".join(ROLE_TAGS))
    return tuple(value)


_CATEGORY_KEYS = ("family", "colors", "synonyms", "parts")


def _merge(base: dict[str, Any], user: Mapping[str, Any], where: str) -> dict[str, Any]:
    """``user`` (raw file data) over ``base`` (raw data), validated as it goes."""
    if not isinstance(user, Mapping):
        raise InputError(f"{where}: expected a table at the top level")
    unknown = set(user) - {"schema", "about", "sources", "colors", "roles", "categories"}
    if unknown:
        raise _fail(where, sorted(unknown)[0], "unknown key; valid: schema, about, sources, "
                    "colors, roles, categories")
    out = {k: (dict(v) if isinstance(v, Mapping) else v) for k, v in base.items()}
    ucolors = user.get("colors", {})
    if not isinstance(ucolors, Mapping):
        raise _fail(where, "colors", "expected a table {name: '#rrggbb'}")
    for name, code in ucolors.items():
        if not isinstance(code, str) or not _HEX.match(code):
            raise _fail(where, f"colors.{name}", f"expected '#rrggbb', got {code!r}")
        out["colors"][str(name)] = code.lower()
    uroles = user.get("roles", {})
    if not isinstance(uroles, Mapping):
        raise _fail(where, "roles", "expected a table {part: [roles]}")
    for name, r in uroles.items():
        out["roles"][str(name)] = list(_roles(r, where, f"roles.{name}"))
    ucats = user.get("categories", {})
    if not isinstance(ucats, Mapping):
        raise _fail(where, "categories", "expected a table {name: category}")
    for raw, entry in ucats.items():
        name = normalize_name(raw)
        key = f"categories.{raw}"
        if not isinstance(entry, Mapping):
            raise _fail(where, key, "expected a table (family, colors, synonyms, parts)")
        bad = set(entry) - set(_CATEGORY_KEYS)
        if bad:
            raise _fail(where, f"{key}.{sorted(bad)[0]}", "unknown key; valid: "
                        + ", ".join(_CATEGORY_KEYS))
        old = out["categories"].get(name, {"family": "user", "synonyms": [], "parts": {}})
        new = dict(old)
        if "colors" not in entry and "colors" not in old:
            raise _fail(where, f"{key}.colors", "a new category needs its colours")
        if "family" in entry:
            new["family"] = str(entry["family"])
        if "colors" in entry:
            new["colors"] = entry["colors"]
        if "synonyms" in entry:
            syn = entry["synonyms"]
            if isinstance(syn, str) or not isinstance(syn, list | tuple):
                raise _fail(where, f"{key}.synonyms", f"expected a list of names, got {syn!r}")
            new["synonyms"] = [normalize_name(s) for s in syn] + list(old.get("synonyms", []))
        if "parts" in entry:
            if not isinstance(entry["parts"], Mapping):
                raise _fail(where, f"{key}.parts", "expected a table {part: {colors, roles}}")
            parts = dict(old.get("parts", {}))
            for pname, p in entry["parts"].items():
                if not isinstance(p, Mapping) or set(p) - {"colors", "roles"}:
                    raise _fail(where, f"{key}.parts.{pname}",
                                "expected a table with 'colors' and optionally 'roles'")
                parts[str(pname)] = dict(p)
            new["parts"] = parts
        out["categories"][name] = new
    return out


def _build(raw: Mapping[str, Any], where: str, sources: tuple[str, ...]) -> KnowledgeBase:
    colors = dict(raw["colors"])
    roles = raw["roles"]
    cats = {}
    for name, entry in raw["categories"].items():
        key = f"categories.{name}"
        obj = _weights(entry.get("colors"), where, f"{key}.colors", colors)
        if OBJECT in obj:
            raise _fail(where, f"{key}.colors.object", "'object' is only for parts")
        parts = {}
        for pname, p in entry.get("parts", {}).items():
            pk = f"{key}.parts.{pname}"
            r = p.get("roles", roles.get(pname))
            if r is None:
                raise _fail(where, f"{pk}.roles", "a part not in the 'roles' table needs "
                            "its roles")
            parts[pname] = Part(pname, _weights(p.get("colors"), where, f"{pk}.colors",
                                                colors), _roles(r, where, f"{pk}.roles"))
        # a synonym two categories list goes to the first (the index keeps the first)
        syn = tuple(dict.fromkeys(normalize_name(s) for s in entry.get("synonyms", [])))
        cats[name] = Category(name, str(entry.get("family", "user")), obj, parts, syn)
    return KnowledgeBase(colors, cats, sources)


@lru_cache(maxsize=1)
def _shipped() -> dict[str, Any]:
    text = resources.files("texsketch").joinpath("data/categories.json").read_text("utf-8")
    data: dict[str, Any] = json.loads(text)
    return data


@lru_cache(maxsize=8)
def _load(path: str | None, stamp: float) -> KnowledgeBase:
    base = _shipped()
    sources = tuple(base.get("sources", ()))
    if path is None:
        return _build(base, "texsketch/data/categories.json", sources)
    text = read_text(path, name="knowledge")
    try:
        user = tomllib.loads(text) if path.lower().endswith(".toml") else json.loads(text)
    except (json.JSONDecodeError, tomllib.TOMLDecodeError) as e:
        raise InputError(f"knowledge: {path!r} is not valid "
                         f"{'TOML' if path.lower().endswith('.toml') else 'JSON'}: {e}") from None
    merged = _merge(base, user, path)
    return _build(merged, path, (*sources, f"user file {path}"))


def load_knowledge(path: str | os.PathLike[str] | None = None) -> KnowledgeBase:
    """The shipped knowledge base, with a user file merged over it.

    Parameters
    ----------
    path : str or path-like, optional
        A JSON or TOML file (``.toml``) of the schema of ``docs/color.md``. Its
        ``colors`` add or replace named colours; each of its ``categories`` merges over
        the shipped entry of that name (``colors`` and ``family`` replace, ``synonyms``
        extend, ``parts`` replace part by part) or adds a new one.

    Returns
    -------
    KnowledgeBase
        Cached per file and modification time.

    Raises
    ------
    InputError
        One line naming the file and the key: an unreadable or malformed file, an
        unknown colour, a weight that is not positive, an unknown role tag or key.

    Examples
    --------
    >>> import json, tempfile, pathlib
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "mine.json"
    >>> _ = p.write_text(json.dumps({"categories": {"cat": {"colors": {"black": 1}}}}))
    >>> load_knowledge(p).find("cat")[0].colors
    {'black': 1.0}
    >>> _ = p.write_text(json.dumps({"categories": {"cat": {"colors": {"purpl": 1}}}}))
    >>> load_knowledge(p)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    texsketch.errors.InputError: ...mine.json: categories.cat.colors.purpl: unknown colour ...
    """
    if path is None:
        return _load(None, 0.0)
    p = Path(path)
    try:
        stamp = p.stat().st_mtime
    except OSError:
        stamp = 0.0  # read_text reports the missing file
    return _load(str(p), stamp)
