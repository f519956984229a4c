"""The style sampler (issue #22): new styles inside each family's plausible ranges.

Each sampled parameter declares a ``spread`` (:func:`texsketch._checks.setting`): the
half-width of the range around a preset's value that still looks like that family.
"""

from __future__ import annotations

import dataclasses
from typing import Any, Protocol

from ..errors import InputError
from ._model import Style
from ._presets import load_style, preset_names

__all__ = ["sample_style", "plausible_range", "sampled_parameters", "sampler_table",
           "FAMILIES_ANY"]

#: The ``family`` that draws the family itself uniformly among the presets.
FAMILIES_ANY = "any"


class _Rng(Protocol):
    def uniform(self, low: float, high: float) -> Any: ...

    def integers(self, low: int, high: int) -> Any: ...


def sampled_parameters() -> list[str]:
    """The Style fields the sampler draws (those that declare a ``spread``).

    Returns
    -------
    list of str
        In field order.

    Examples
    --------
    >>> sampled_parameters()[:3]
    ['warp_alpha', 'gabor_orientations', 'gabor_bandwidth']
    """
    return [f.name for f in dataclasses.fields(Style) if f.metadata.get("spread") is not None]


def _bounds(f: dataclasses.Field[Any]) -> tuple[float, float]:
    lo, hi = f.metadata.get("min"), f.metadata.get("max")
    return (-float("inf") if lo is None else float(lo), float("inf") if hi is None else float(hi))


def _kept(value: float, f: dataclasses.Field[Any]) -> bool:
    """A value that switches its term off: 0 at a lower bound of 0."""
    return value == 0 and f.metadata.get("min") == 0


def plausible_range(name: str, family: str) -> list[tuple[float, float]]:
    """The range(s) the sampler draws ``name`` from for ``family``, one per element.

    Parameters
    ----------
    name : str
        A sampled parameter (:func:`sampled_parameters`).
    family : str
        A preset name.

    Returns
    -------
    list of tuple of float
        ``(lo, hi)`` per element (one for a scalar); ``lo == hi`` where the family
        switches the term off.

    Raises
    ------
    InputError
        An unknown family or a parameter that is not sampled.

    Examples
    --------
    >>> plausible_range("hatch_spacing", "pencil"), plausible_range("mask_warp", "base")
    ([(2.5, 4.5)], [(0.0, 0.0)])
    """
    if family not in preset_names():
        raise InputError(f"family {family!r}: unknown; presets: {', '.join(preset_names())}")
    fields = {f.name: f for f in dataclasses.fields(Style)}
    f = fields.get(name)
    if f is None or f.metadata.get("spread") is None:
        raise InputError(f"style parameter {name!r}: not sampled; see sampled_parameters()")
    value = getattr(load_style(family), name)
    values = value if isinstance(value, tuple) else (value,)
    lo, hi = _bounds(f)
    s = float(f.metadata["spread"])
    return [(x, x) if _kept(x, f) else (max(lo, x - s), min(hi, x + s)) for x in values]


def sample_style(rng: _Rng, family: str | None = None) -> Any:
    """A complete :class:`~texsketch.styles.Style` drawn inside a family's plausible ranges.

    Parameters
    ----------
    rng : numpy.random.Generator
        The source of randomness (``numpy.random.default_rng(seed)``); the same state
        gives the same style.
    family : str, optional
        A preset name, or ``None`` / ``"any"``: the family is drawn uniformly from the
        presets first.

    Returns
    -------
    Style
        Every parameter of the family's preset, the sampled ones (:func:`sampled_parameters`)
        drawn uniformly from :func:`plausible_range`; named ``"<family>~sampled"``.

    Raises
    ------
    InputError
        An unknown family.

    Examples
    --------
    >>> import numpy as np
    >>> a = sample_style(np.random.default_rng(7), "pencil")
    >>> b = sample_style(np.random.default_rng(7), "pencil")
    >>> a == b, a.name, a.hatch_strength != 0.8, 2.5 <= a.hatch_spacing <= 4.5
    (True, 'pencil~sampled', True, True)
    >>> sample_style(np.random.default_rng(7), "base").mask_warp   # off in base: stays off
    0.0
    """
    names = preset_names()
    if family is None or family == FAMILIES_ANY:
        family = names[int(rng.integers(0, len(names)))]
    if family not in names:
        raise InputError(f"family {family!r}: unknown; presets: {', '.join(names)} or "
                         f"{FAMILIES_ANY!r}")
    base = load_style(family)
    changes: dict[str, Any] = {}
    for f in dataclasses.fields(Style):
        spread = f.metadata.get("spread")
        if spread is None:
            continue
        value = getattr(base, f.name)
        values = value if isinstance(value, tuple) else (value,)
        together = len(set(values)) == 1  # equal elements move as one (a flat range)
        u = [float(rng.uniform(-1.0, 1.0)) for _ in values]  # always drawn: stable streams
        if together:
            u = [u[0]] * len(values)
        lo, hi = _bounds(f)
        new = [x if _kept(x, f) else min(hi, max(lo, x + float(spread) * d))
               for x, d in zip(values, u, strict=True)]
        changes[f.name] = tuple(new) if isinstance(value, tuple) else new[0]
    return base.replace(name=f"{family}~sampled", description=f"sampled from {family}",
                        **changes)


def sampler_table() -> str:
    """Markdown: every sampled parameter, its spread and each family's plausible range.

    ``docs/style_sampler.md`` holds this table; a test keeps it current.

    Returns
    -------
    str
        One row per sampled parameter, one column per family.

    Examples
    --------
    >>> print(sampler_table().splitlines()[0])
    | parameter | valid | spread | base | cel | crosshatch | gouache | halftone | inkwash | marker | paper | pencil | watercolor |
    """  # noqa: E501
    fams = preset_names()
    fields = {f.name: f for f in dataclasses.fields(Style)}
    out = ["| parameter | valid | spread | " + " | ".join(fams) + " |",
           "|---|---|---|" + "---|" * len(fams)]

    def fmt(r: list[tuple[float, float]]) -> str:
        parts = [f"{a:g}" if a == b else f"{a:g}–{b:g}" for a, b in r]
        return parts[0] if len(parts) == 1 else "(" + ", ".join(parts) + ")"

    for name in sampled_parameters():
        lo, hi = _bounds(fields[name])
        out.append(f"| `{name}` | [{lo:g}, {hi:g}] | ±{fields[name].metadata['spread']:g} | "
                   + " | ".join(fmt(plausible_range(name, fam)) for fam in fams) + " |")
    return "\n".join(out)
