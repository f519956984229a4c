"""Style presets and files: the bundled TOML presets, ``extends`` chains and their reasons.

A style is data, not code: presets are TOML files next to this module (``base``,
``cel``, ``watercolor``, ...). A user's own TOML file works wherever a preset name does;
it may start with ``extends = "base"`` and change only a few keys. TOML sections flatten
into parameter prefixes: ``[gabor] frequencies = [...]`` sets ``gabor_frequencies``.
"""

from __future__ import annotations

import os
from importlib import resources
from pathlib import Path
from typing import Any

from .._text import read_text
from ..errors import InputError
from ._model import RENAMED, Style, StyleLike
from ._toml import flatten, read_toml

__all__ = ["preset_names", "load_style", "preset_notes"]


def preset_names() -> list[str]:
    """Names of the bundled presets.

    Returns
    -------
    list of str
        The ``*.toml`` files next to this module, sorted, without the suffix.

    Examples
    --------
    >>> print(*preset_names())
    base cel crosshatch gouache halftone inkwash marker paper pencil watercolor
    """
    root = resources.files(__package__ or "")
    return sorted(p.name[:-5] for p in root.iterdir() if p.name.endswith(".toml"))


def load_style(style: StyleLike = "base", **overrides: Any) -> Style:
    """A :class:`Style` from a preset name, a TOML path, a ``Style`` or a dict.

    Parameters
    ----------
    style : str, path-like, Style or dict
        A preset name (see :func:`preset_names`), a path to a ``.toml`` file, an
        existing ``Style``, or a mapping of parameters.
    **overrides
        Parameters to change (validated like the file's).

    Returns
    -------
    Style
        The validated style; a preset's or a file's ``name`` defaults to its stem.

    Raises
    ------
    InputError
        Unknown preset or parameter, or an out-of-range value, naming it.

    Examples
    --------
    >>> load_style("cel").name
    'cel'
    >>> load_style("base", stroke_length=30.0).stroke_length
    30.0
    """
    return _load(style, overrides, depth=0)


def _load(style: StyleLike, overrides: dict[str, Any], depth: int,
          folder: Path | None = None) -> Style:
    """``folder``: where a relative ``extends`` path of the including file is resolved."""
    if depth > 8:
        raise InputError("style: 'extends' chain is too deep (a cycle?)")
    if isinstance(style, Style):
        return style.replace(**overrides) if overrides else style
    here = None
    if isinstance(style, dict):
        data, origin = dict(style), "style"
    elif isinstance(style, str | os.PathLike):  # PathLike: anything with __fspath__
        text_path = Path(style)
        if folder is not None and not text_path.is_absolute():
            text_path = folder / text_path
        if isinstance(style, str) and style in preset_names():
            origin = f"preset {style!r}"
            text = resources.files(__package__ or "").joinpath(f"{style}.toml").read_text("utf-8")
        elif text_path.suffix == ".toml" or text_path.exists():
            origin = str(text_path)
            text = read_text(text_path, name="style")
            here = text_path.parent
        else:
            raise InputError(
                f"style {style!r}: unknown; presets: {', '.join(preset_names())} "
                "(or give a .toml file)"
            )
        data = read_toml(text, origin)
    else:
        raise InputError(
            f"style: expected a preset name, a .toml path, a Style or a dict, got {style!r}"
        )
    data = flatten(data)
    for k in [k for k in data if k.startswith("why_")]:
        del data[k]  # the reasons, read by parameter_table()
    parent = data.pop("extends", None)
    if parent is not None and not (isinstance(parent, str) and parent):
        raise InputError(
            f"{origin}: 'extends' must be a preset name or a .toml path, got {parent!r}"
        )
    try:
        base = _load(parent, {}, depth + 1, here) if parent else Style()
    except InputError as e:
        msg = str(e)
        raise InputError(msg if msg.startswith(origin) else f"{origin}: {msg}") from None
    fields = set(Style.flat_fields()) | set(RENAMED)
    for k in data:
        if k not in fields:
            raise InputError(f"{origin}: unknown style parameter {k!r}")
    if "name" not in data and not isinstance(style, Style | dict):
        data["name"] = Path(str(style)).stem
    try:
        return base.replace(**(data | overrides))
    except InputError as e:
        if origin == "style" or str(e).startswith(origin):
            raise
        raise InputError(f"{origin}: {e}") from None


def _preset_data(name: str) -> dict[str, Any]:
    text = resources.files(__package__ or "").joinpath(f"{name}.toml").read_text("utf-8")
    return read_toml(text, f"preset {name!r}")


def preset_notes(name: str) -> dict[str, str]:
    """The reasons a preset gives for its values (its TOML's ``[why]`` table).

    A reason is inherited through ``extends`` only while the child keeps the value; a
    reason starting with ``"paper:"`` marks a value the paper prescribes.

    Parameters
    ----------
    name : str
        A preset name (:func:`preset_names`).

    Returns
    -------
    dict of str to str
        Parameter name → reason.

    Raises
    ------
    InputError
        A ``[why]`` entry names a parameter that does not exist.

    Examples
    --------
    >>> preset_notes("cel")["dot_tau"]
    "§5 keeps 'sparse ... stochastic drawing primitives': 4 % of the cells"
    """
    chain: list[dict[str, Any]] = []
    cur: str | None = name
    while cur:
        data = _preset_data(cur)
        chain.append(data)
        cur = data.get("extends")
    fields = set(Style.flat_fields())
    notes: dict[str, str] = {}
    for data in reversed(chain):
        own = flatten(dict(data.get("why", {})))
        flat = flatten({k: v for k, v in data.items() if k != "why"})
        for k in flat:
            notes.pop(k, None)
        for k, v in own.items():
            if k not in fields:
                raise InputError(f"preset {name!r}: [why] names unknown parameter {k!r}")
            notes[k] = str(v)
    return notes
