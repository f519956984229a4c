"""One set of input checks for every public entry point.

Each check returns the value normalised (a Python ``int``/``float``/``str``) or raises
:class:`~texsketch.errors.InputError` with one line that starts with the parameter's
name. NaN and ±inf are refused by name wherever a number is expected.

Stages with many settings declare them once in a frozen :class:`Settings` dataclass whose
fields carry their valid range in the metadata (:func:`setting`, as :class:`Style` does);
:meth:`Settings.__post_init__` checks every field in one place.

Seeds are checked by :func:`texsketch.seeds.check_seed` (the one seed path).

>>> check_number(float("nan"), "smooth_sigma", lo=0, hi=32)
Traceback (most recent call last):
...
texsketch.errors.InputError: smooth_sigma: expected a finite number, got nan
>>> check_options({"bogus": 1}, ["min_area", "margin"], where="segment")
Traceback (most recent call last):
...
texsketch.errors.InputError: bogus: not an option of segment; valid: margin, min_area
"""

from __future__ import annotations

import argparse
import dataclasses
import inspect
import math
import numbers
from collections.abc import Callable, Iterable, Mapping
from typing import Any, ClassVar, Self, TypeVar

from .errors import InputError

F = TypeVar("F", bound=Callable[..., Any])

__all__ = [
    "check_number",
    "check_bool",
    "check_choice",
    "check_options",
    "check_field",
    "keyword_names",
    "setting",
    "nested",
    "Settings",
    "read_only",
    "range_text",
    "format_value",
    "field_text",
    "cli_flag",
    "shown_value",
    "help_text",
    "add_argument",
    "table_rows",
    "widget_spec",
    "parameters_section",
    "keyword_settings",
]

def format_value(x: object) -> str:
    """A bound or default as messages and docs show it: floats in ``%g``, else ``str``.

    Parameters
    ----------
    x : object
        The value.

    Returns
    -------
    str
        Its text.

    Examples
    --------
    >>> format_value(1e5), format_value(0.5), format_value(None)
    ('100000', '0.5', 'None')
    """
    return f"{x:g}" if isinstance(x, float) else str(x)


def _interval(lo: float | None, hi: float | None, lo_open: bool) -> str:
    """``[lo, hi]`` (``(`` for an open lower bound; ``-inf``/``inf`` for a missing bound)."""
    a = "-inf" if lo is None else format_value(lo)
    b = "inf" if hi is None else format_value(hi)
    return f"{'(' if lo_open else '['}{a}, {b}]"


def read_only(value: Any) -> Any:
    """Make the NumPy arrays in ``value`` read-only, in place.

    Result objects are frozen dataclasses: their arrays are read-only too, so a caller
    cannot change a stage's output by accident.

    Parameters
    ----------
    value : ndarray, or tuple, list or dict of them (nested)
        Anything else is left alone.

    Returns
    -------
    object
        ``value`` itself.

    Examples
    --------
    >>> import numpy as np
    >>> read_only({"a": np.zeros(2)})["a"].flags.writeable
    False
    """
    if isinstance(value, dict):
        for v in value.values():
            read_only(v)
    elif isinstance(value, tuple | list):
        for v in value:
            read_only(v)
    elif hasattr(value, "setflags") and hasattr(value, "flags"):
        value.setflags(write=False)
    return value


def check_bool(value: Any, name: str) -> bool:
    """``True`` or ``False`` (also NumPy's ``bool_``); 0/1 and strings are refused.

    Parameters
    ----------
    value : bool
        The value to check.
    name : str
        The parameter's name for the message.

    Returns
    -------
    bool
        ``value`` as a Python ``bool``.

    Raises
    ------
    InputError
        Anything but a boolean.

    Examples
    --------
    >>> check_bool("yes", "drop_border")
    Traceback (most recent call last):
    ...
    texsketch.errors.InputError: drop_border: expected True or False, got 'yes'
    """
    if isinstance(value, bool) or type(value).__name__ == "bool_":
        return bool(value)
    raise InputError(f"{name}: expected True or False, got {value!r}")


def check_number(
    value: Any,
    name: str,
    *,
    lo: float | None = None,
    hi: float | None = None,
    lo_open: bool = False,
    integer: bool = False,
    odd: bool = False,
) -> int | float:
    """A finite real number in ``[lo, hi]`` (``(lo, hi]`` with ``lo_open``).

    ``bool`` is never a number here.

    Parameters
    ----------
    value : int or float
        The value to check (any ``numbers.Real``).
    name : str
        The parameter's name for the message.
    lo, hi : float, optional
        The bounds; None = unbounded.
    lo_open : bool
        Exclude ``lo`` itself.
    integer : bool
        Require an integral value (``5`` or ``5.0``).
    odd : bool
        Require an odd value.

    Returns
    -------
    int or float
        An ``int`` with ``integer``, else a ``float``.

    Raises
    ------
    InputError
        Not a number, NaN or ±inf, out of range, not integral or not odd.

    Examples
    --------
    >>> check_number(5.0, "blur", lo=1, hi=255, integer=True)
    5
    >>> check_number(2, "blur", lo=1, hi=255, integer=True, odd=True)
    Traceback (most recent call last):
    ...
    texsketch.errors.InputError: blur: must be odd, got 2
    >>> check_number(10000, "ring_radius", lo=0, hi=256, lo_open=True)
    Traceback (most recent call last):
    ...
    texsketch.errors.InputError: ring_radius: must be in (0, 256], got 10000
    """
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        kind = "an integer" if integer else "a number"
        raise InputError(f"{name}: expected {kind}, got {value!r}")
    x = float(value)
    if not math.isfinite(x):
        raise InputError(f"{name}: expected a finite number, got {x!r}")
    if integer:
        if x != math.floor(x):
            raise InputError(f"{name}: expected an integer, got {value!r}")
        # an int as given (its float may round), else the integral float
        x = int(value) if isinstance(value, numbers.Integral) else int(x)
    below = lo is not None and (x <= lo if lo_open else x < lo)
    above = hi is not None and x > hi
    if below or above:
        shown = value if isinstance(value, numbers.Integral) else x
        raise InputError(f"{name}: must be in {_interval(lo, hi, lo_open)}, got {shown!r}")
    if odd and int(x) % 2 == 0:
        raise InputError(f"{name}: must be odd, got {x}")
    return x


def check_choice(value: Any, name: str, choices: Iterable[str], what: str = "") -> str:
    """One of the documented string modes (an unknown mode raises, never falls back).

    Parameters
    ----------
    value : str
        The value to check.
    name : str
        The parameter's name for the message.
    choices : iterable of str
        The valid modes, in the order the message lists them.
    what : str
        What a mode is, for the message (e.g. ``"color planner"``).

    Returns
    -------
    str
        ``value``.

    Raises
    ------
    InputError
        ``value`` is not one of ``choices``.

    Examples
    --------
    >>> check_choice("jfa", "method", ("edt", "jfa"))
    'jfa'
    >>> check_choice("crayon", "method", ("heuristic", "vlm"), "color planner")
    Traceback (most recent call last):
    ...
    texsketch.errors.InputError: method: unknown color planner 'crayon'; valid: heuristic, vlm
    """
    choices = tuple(choices)
    if not isinstance(value, str) or value not in choices:
        what = f"{what} " if what else ""
        raise InputError(f"{name}: unknown {what}{value!r}; valid: {', '.join(choices)}")
    return value


def keyword_names(*functions: Callable) -> tuple[str, ...]:
    """Keyword-only parameter names of ``functions``, in order.

    Their signatures are the one source of the options they take.

    Parameters
    ----------
    *functions : callable
        The functions, in order; a name taken by several is listed once.

    Returns
    -------
    tuple of str
        The names, in order of first appearance.

    Examples
    --------
    >>> def f(a, *, b=1, c=2): ...
    >>> keyword_names(f)
    ('b', 'c')
    """
    names: dict[str, None] = {}
    for f in functions:
        for p in inspect.signature(f).parameters.values():
            if p.kind is p.KEYWORD_ONLY:
                names[p.name] = None
    return tuple(names)


def check_options(options: Mapping[str, Any], valid: Iterable[str], *, where: str) -> None:
    """Refuse option names that ``where`` does not take, naming the first one.

    Parameters
    ----------
    options : mapping
        Keyword options (their names are checked).
    valid : iterable of str
        The names ``where`` takes.
    where : str
        What takes them, for the message.

    Returns
    -------
    None
        When every name is valid.

    Raises
    ------
    InputError
        The first unknown name (alphabetically) and the valid ones.

    Examples
    --------
    >>> check_options({"margin": 4}, ["min_area", "margin"], where="segment")
    """
    valid = tuple(valid)
    unknown = sorted(set(options) - set(valid))
    if unknown:
        raise InputError(
            f"{unknown[0]}: not an option of {where}; valid: {', '.join(sorted(valid))}"
        )


def setting(
    default: Any,
    lo: float | None = None,
    hi: float | None = None,
    doc: str = "",
    *,
    lo_open: bool = False,
    integer: bool = False,
    odd: bool = False,
    choices: tuple[str, ...] | None = None,
    optional: bool = False,
    units: str = "",
    symbol: str = "",
    ref: str = "",
    flag: str = "",
    widget: tuple[float, ...] | None = None,
    paper: Any = None,
    why: str = "",
    off: float | None = None,
    spread: float | None = None,
    any_length: bool = False,
) -> Any:
    """A :class:`Settings` field: the one declaration of a setting.

    Everything else about the setting is derived from what is declared here: the
    generated ``Parameters`` section, ``--help`` (:func:`help_text`), the CLI option
    (:func:`add_argument`), the ``docs/settings.md`` table (:func:`table_rows`), the
    notebook sliders (:func:`widget_spec`) and, for the shader's settings, the OSL
    parameter block (:mod:`texsketch.render`).

    Parameters
    ----------
    default : object
        The default; a ``bool`` default makes a boolean field, an ``int`` an integer one.
    lo, hi : float, optional
        Bounds of a number.
    doc : str
        The field's meaning, without its units.
    lo_open : bool
        Exclude ``lo`` itself.
    integer : bool
        Require an integral value.
    odd : bool
        Require an odd value.
    choices : tuple of str, optional
        The valid strings.
    optional : bool
        Admit ``None`` (meaning "derived", documented per field).
    units : str
        The units (``"px"``, ``"rad"``, ``"s"``); shown after the meaning,
        ``"<doc>, <units>"``.
    symbol : str
        The paper's symbol (``"σ"``, ``"γ"``, ``"R"``), the slider's label.
    ref : str
        Where the paper defines it (``"§3.3.1 Eq. 4"``).
    flag : str
        The CLI option; default ``--`` and the name with dashes.
    widget : tuple of float, optional
        The notebook slider ``(lo, hi, step)`` or ``(lo, hi, step, start)`` (``start``
        for a setting whose default is None); None = no slider.
    paper : object, optional
        The paper's value when it gives one (or the value that leaves out a term the
        paper does not have); None = the paper gives none.
    why : str
        Why the default is what it is, when it is a choice.
    off : float, optional
        A value outside ``[lo, hi]`` that is also valid and switches the term off.
    spread : float, optional
        Half-width of the plausible range a sampler draws from around a preset's value
        (``texsketch.styles.sample_style``), in the setting's units; None = not sampled.
    any_length : bool
        A list setting of any length (one entry per component); else it has its
        default's length. Each entry is checked against ``[lo, hi]``.

    Returns
    -------
    dataclasses.Field
        The field, to assign in the class body.

    Examples
    --------
    >>> f = setting(5, 0, 31, "bilateral neighbourhood", units="px")
    >>> f.default, f.metadata["max"], f.metadata["doc"], f.metadata["units"]
    (5, 31, 'bilateral neighbourhood', 'px')
    """
    meta = {"min": lo, "max": hi, "doc": doc, "lo_open": lo_open, "integer": integer,
            "odd": odd, "choices": choices, "optional": optional, "units": units,
            "symbol": symbol, "ref": ref, "flag": flag, "widget": widget, "paper": paper,
            "why": why, "off": off, "spread": spread, "any_length": any_length}
    return dataclasses.field(default=default, metadata=meta)


def nested(cls: type, doc: str, *, default: Callable[[], Any] | None = None,
           ref: str = "") -> Any:
    """A :class:`Settings` field holding a whole stage's settings object.

    A pipeline's settings are composed of its stages' (``PipelineSettings.describe`` is a
    :class:`~texsketch.geometry.DescribeSettings`), so each setting keeps its one
    declaration in its stage's class.

    Parameters
    ----------
    cls : type
        The stage's settings class (a frozen dataclass that validates itself).
    doc : str
        What the stage is.
    default : callable, optional
        Makes the default (default: ``cls()``, the stage's own defaults).
    ref : str
        Where the paper describes the stage.

    Returns
    -------
    dataclasses.Field
        The field, to assign in the class body.

    Examples
    --------
    >>> @dataclasses.dataclass(frozen=True)
    ... class Blur(Settings):
    ...     \"\"\"Settings of ``smooth``.\"\"\"
    ...     sigma: float = setting(1.0, 0.0, 8.0, "σ", units="px")
    >>> @dataclasses.dataclass(frozen=True)
    ... class Run(Settings):
    ...     \"\"\"Settings of a run.\"\"\"
    ...     blur: Blur = nested(Blur, "the blur")
    >>> Run().blur.sigma, Run.flat_names()["sigma"]
    (1.0, (('blur', 'sigma'),))
    >>> Run(blur=2.0)
    Traceback (most recent call last):
    ...
    texsketch.errors.InputError: blur: expected a Blur, got 2.0
    """
    meta = {"doc": doc, "nested": cls, "ref": ref, "min": None, "max": None}
    return dataclasses.field(default_factory=default or cls, metadata=meta)


def check_field(f: dataclasses.Field, value: Any, name: str | None = None) -> Any:
    """Check one value against a :func:`setting` field's metadata.

    Parameters
    ----------
    f : dataclasses.Field
        A field made by :func:`setting`.
    value : object
        The value to check.
    name : str, optional
        The name for the message (default: the field's).

    Returns
    -------
    object
        ``value`` normalised (``int``/``float``/``bool``), or as given for fields without
        a range (tuples are checked by their class).

    Raises
    ------
    InputError
        ``value`` is not valid for the field.

    Examples
    --------
    >>> f = setting(0.7, 0.0, 16.0, "σ, px")
    >>> f.name = "sigma"
    >>> check_field(f, 2)
    2.0
    >>> check_field(f, 20)
    Traceback (most recent call last):
    ...
    texsketch.errors.InputError: sigma: must be in [0, 16], got 20
    """
    name = name or f.name
    meta = f.metadata
    if meta.get("nested") is not None:  # a stage's settings object validates itself
        if not isinstance(value, meta["nested"]):
            raise InputError(f"{name}: expected a {meta['nested'].__name__}, got {value!r}")
        return value
    if value is None and meta.get("optional"):
        return None
    if meta.get("choices") is not None:
        return check_choice(value, name, meta["choices"])
    if isinstance(f.default, bool):
        return check_bool(value, name)
    if isinstance(f.default, str):
        if not isinstance(value, str):
            raise InputError(f"{name}: expected a string, got {value!r}")
        return value
    if isinstance(f.default, tuple):
        if meta.get("min") is None and meta.get("max") is None:
            return value  # sequences of other things are checked by their class
        return _check_items(f, value, name)
    if meta.get("min") is None and meta.get("max") is None and not isinstance(
        f.default, numbers.Real
    ) and not meta.get("integer"):
        return value
    return _check_scalar(f, value, name, integer=meta.get("integer", False)
                         or isinstance(f.default, int))


def _check_scalar(f: dataclasses.Field, value: Any, name: str, *, integer: bool) -> int | float:
    """One number of a :func:`setting` field: in its range, or its ``off`` value."""
    meta = f.metadata
    off = meta.get("off")
    if (off is not None and isinstance(value, numbers.Real) and not isinstance(value, bool)
            and value == off):
        return int(float(value)) if integer else float(value)
    try:
        return check_number(value, name, lo=meta.get("min"), hi=meta.get("max"),
                            lo_open=meta.get("lo_open", False), integer=integer,
                            odd=meta.get("odd", False))
    except InputError as e:
        if off is None or "must be in" not in str(e):
            raise
        raise InputError(f"{e} (or {format_value(off)}, off)") from None


def _check_items(f: dataclasses.Field, value: Any, name: str) -> tuple[Any, ...]:
    """A list :func:`setting`: a non-empty list of numbers, each in the range."""
    d: tuple[Any, ...] = f.default  # type: ignore[assignment]  # a tuple (check_field)
    integer = bool(d) and all(isinstance(x, int) and not isinstance(x, bool) for x in d)
    if isinstance(value, str) or not isinstance(value, tuple | list) or not value:
        kind = "integers" if integer else "numbers"
        raise InputError(f"{name}: expected a list of {kind}, got {value!r}")
    if not f.metadata.get("any_length") and len(value) != len(d):
        raise InputError(f"{name}: expected {len(d)} numbers, got {len(value)}")
    return tuple(_check_scalar(f, x, name, integer=integer) for x in value)


def range_text(meta: Mapping[str, Any]) -> str:
    """A :func:`setting` field's numeric range as docs and ``--help`` show it.

    Parameters
    ----------
    meta : mapping
        The field's metadata (``min``, ``max``, ``lo_open``).

    Returns
    -------
    str
        ``"[lo, hi]"`` (``"(lo, hi]"`` for an open lower bound, ``-inf``/``inf`` for a
        missing bound), or ``""`` when the field has no range.

    Examples
    --------
    >>> range_text(setting(60.0, 0.0, 1e5, "sigma", lo_open=True).metadata)
    '(0, 100000]'
    """
    if meta.get("min") is None and meta.get("max") is None:
        return ""
    return _interval(meta.get("min"), meta.get("max"), bool(meta.get("lo_open")))


def _valid(meta: Mapping[str, Any]) -> str:
    """The valid values of a :func:`setting` field, as the docs and ``--help`` show them."""
    if meta.get("choices"):
        return "one of " + ", ".join(repr(c) for c in meta["choices"])
    valid = range_text(meta)
    if not valid:
        return ""
    if meta.get("off") is not None:  # a value outside the range that switches a term off
        valid += f" or {format_value(meta['off'])} (off)"
    return valid + (" or None" if meta.get("optional") else "")


def parameters_section(fields: Iterable[tuple[str, str, dataclasses.Field]]) -> str:
    """A numpydoc ``Parameters`` section generated from :func:`setting` fields.

    The settings classes (and :class:`~texsketch.styles.Style`) document their fields
    this way, so each field's meaning, default and range have one home: its declaration.

    Parameters
    ----------
    fields : iterable of (str, str, dataclasses.Field)
        ``(name, type annotation, field)`` in declaration order.

    Returns
    -------
    str
        The section, unindented, ending in a newline.

    Examples
    --------
    >>> f = setting(0.5, 0.0, 1.0, "blend weight")
    >>> parameters_section([("w", "float", f)]).splitlines()[2:]
    ['w : float, default 0.5', '    blend weight; valid [0, 1].']
    """
    out = ["Parameters", "----------"]
    for name, annotation, f in fields:
        d = f.default
        shown = f"{d:g}" if isinstance(d, float) else repr(d) if isinstance(d, str) else str(d)
        out.append(f"{name} : {annotation}, default {shown}")
        doc = field_text(f) or name.replace("_", " ")
        valid = _valid(f.metadata)
        text = doc + (f"; {valid}" if valid.startswith("one of") else
                      f"; valid {valid}" if valid else "")
        if f.metadata.get("ref"):  # where the paper defines it (Style's fields)
            text += f"; paper: {f.metadata['ref']}"
        out.append(f"    {text}{'' if text.endswith('.') else '.'}")
    return "\n".join(out) + "\n"


def field_text(f: dataclasses.Field) -> str:
    """A :func:`setting` field's meaning with its units after the first clause.

    ``"<doc>, <units>"``, or ``"<first clause>, <units>; <rest>"`` when the doc goes on
    after a semicolon (``"local PCA radius, px; None = ring_radius"``).

    Parameters
    ----------
    f : dataclasses.Field
        A field made by :func:`setting`.

    Returns
    -------
    str
        The text every generated doc, ``--help`` and slider shows.

    Examples
    --------
    >>> f = setting(2.0, 0.0, 64.0, "spatial σ", units="px")
    >>> field_text(f)
    'spatial σ, px'
    >>> field_text(setting(None, 1.0, 32.0, "PCA radius; None = R", units="px"))
    'PCA radius, px; None = R'
    """
    meta = f.metadata
    doc = str(meta.get("doc", "")).strip()
    units = meta.get("units")
    if not units or not doc:
        return doc or str(units or "")
    head, sep, rest = doc.partition("; ")
    return f"{head}, {units}{sep}{rest}"


def cli_flag(f: dataclasses.Field) -> str:
    """A :func:`setting` field's command-line option: its ``flag``, else ``--the-name``.

    Parameters
    ----------
    f : dataclasses.Field
        A named field made by :func:`setting`.

    Returns
    -------
    str
        The long option.

    Examples
    --------
    >>> f = setting(6.0, 1.0, 32.0, "ring radius"); f.name = "ring_radius"
    >>> cli_flag(f)
    '--ring-radius'
    """
    return f.metadata.get("flag") or "--" + f.name.replace("_", "-")


def shown_value(value: Any) -> str:
    """A default as ``--help`` and the docs show it: ``0.5``, ``edt``, ``6,4,3,2``, ``None``.

    Parameters
    ----------
    value : object
        The value.

    Returns
    -------
    str
        Its text (sequences comma-separated, floats in ``%g``).

    Examples
    --------
    >>> shown_value((6, 4, 3, 2)), shown_value(60.0)
    ('6,4,3,2', '60')
    """
    if isinstance(value, tuple | list):
        return ",".join(shown_value(v) for v in value)
    return format_value(value)


def help_text(f: dataclasses.Field, text: str | None = None, *,
              default: str | None = None) -> str:
    """``--help`` of a :func:`setting` field: its meaning, default and valid range.

    Parameters
    ----------
    f : dataclasses.Field
        A field made by :func:`setting`.
    text : str, optional
        A different meaning to show (default: :func:`field_text`).
    default : str, optional
        Where the default comes from, when it is not the declared one (``"the style's"``).

    Returns
    -------
    str
        ``"<text> (default: D; valid [lo, hi])"``, percent signs doubled for argparse.

    Examples
    --------
    >>> help_text(setting(0.15, 0.0, 10.0, "range σ", lo_open=True))
    'range σ (default: 0.15; valid (0, 10])'
    """
    parts = [f"default: {shown_value(f.default) if default is None else default}"]
    valid = range_text(f.metadata)
    if valid:
        parts.append(f"valid {valid}")
    return f"{field_text(f) if text is None else text} ({'; '.join(parts)})".replace("%", "%%")


def _optional(kind: Callable[[str], Any]) -> Callable[[str], Any]:
    """An argparse ``type`` that reads ``none`` as None and anything else with ``kind``."""
    def parse(text: str) -> Any:
        return None if text.strip().lower() == "none" else kind(text)
    parse.__name__ = getattr(kind, "__name__", "value")  # argparse names it in errors
    return parse


def _sequence(kind: Callable[[str], Any]) -> Callable[[str], tuple[Any, ...]]:
    """An argparse ``type`` for a comma-separated list (``6,4,3,2``)."""
    def parse(text: str) -> tuple[Any, ...]:
        return tuple(kind(x) for x in text.split(",") if x.strip())
    parse.__name__ = f"list of {getattr(kind, '__name__', 'value')}"
    return parse


def add_argument(group: Any, f: dataclasses.Field, *, dest: str | None = None,
                 default: str | None = None, **extra: Any) -> Any:
    """The command-line option of a :func:`setting` field, added to an argparse group.

    The option is :func:`cli_flag`, its ``--help`` :func:`help_text`, its type and
    choices those of the field; its default is ``argparse.SUPPRESS``, so a command
    passes on only what the user set and the library's default stays the one source.
    A boolean becomes ``--name/--no-name``, a sequence a comma-separated list, an
    optional number also takes ``none``.

    Parameters
    ----------
    group : argparse parser or argument group
        Where the option goes.
    f : dataclasses.Field
        A named field made by :func:`setting`.
    dest : str, optional
        The attribute of the parsed namespace (default: the field's name).
    default : str, optional
        Where the default comes from, for ``--help``, when it is not the declared one.
    **extra
        Further ``add_argument`` keywords (e.g. ``metavar``), overriding the derived ones.

    Returns
    -------
    argparse.Action
        The option.

    Examples
    --------
    >>> import argparse
    >>> f = setting(6.0, 1.0, 32.0, "ring radius", units="px"); f.name = "ring_radius"
    >>> p = argparse.ArgumentParser()
    >>> add_argument(p, f).help
    'ring radius, px (default: 6; valid [1, 32])'
    >>> vars(p.parse_args(["--ring-radius", "4"])), vars(p.parse_args([]))
    ({'ring_radius': 4.0}, {})
    """
    meta, d = f.metadata, f.default
    kw: dict[str, Any] = {"dest": dest or f.name, "default": argparse.SUPPRESS,
                          "help": help_text(f, default=default)}
    if meta.get("choices"):
        kw["choices"] = tuple(meta["choices"])
    elif isinstance(d, bool):
        kw["action"] = argparse.BooleanOptionalAction
    else:
        kind: Callable[[str], Any]
        if isinstance(d, tuple):
            element = int if d and all(isinstance(x, int) for x in d) else float
            kind = _sequence(element)
        elif isinstance(d, int) or meta.get("integer"):
            kind = int
        elif isinstance(d, float) or meta.get("min") is not None:
            kind = float
        else:
            kind = str
        kw["type"] = _optional(kind) if meta.get("optional") else kind
    kw.update(extra)
    return group.add_argument(cli_flag(f), **kw)


def table_rows(fields: Iterable[dataclasses.Field]) -> list[str]:
    """Markdown rows ``| setting | default | valid | meaning | paper |`` of settings.

    Parameters
    ----------
    fields : iterable of dataclasses.Field
        Named fields made by :func:`setting`, in the order to list them.

    Returns
    -------
    list of str
        The header, the separator and one row per field (``docs/settings.md``).

    Examples
    --------
    >>> f = setting(64, 0, 100, "regions with fewer pixels are removed"); f.name = "min_area"
    >>> table_rows([f])[2]
    '| `min_area` | 64 | [0, 100] | regions with fewer pixels are removed |  |'
    """
    out = ["| setting | default | valid | meaning | paper |", "|---|---|---|---|---|"]
    for f in fields:
        m = f.metadata
        if m.get("nested") is not None:  # a stage's settings: its own table
            out.append(f"| `{f.name}` | its defaults | a `{m['nested'].__name__}` | "
                       f"{field_text(f)} | {m.get('ref') or ''} |")
            continue
        if m.get("choices"):
            valid = ", ".join(f"`{c}`" for c in m["choices"])
        elif m.get("min") is not None:
            valid = range_text(m) + (" or None" if m.get("optional") else "")
        elif isinstance(f.default, bool):
            valid = "true, false"
        else:
            valid = "see meaning"
        out.append(f"| `{f.name}` | {format_value(f.default)} | {valid} | {field_text(f)} "
                   f"| {m.get('ref') or ''} |")
    return out


def widget_spec(f: dataclasses.Field,
                value: Any = None) -> tuple[str, float, float, float, Any, str]:
    """A notebook slider of a :func:`setting` field: ``(name, lo, hi, step, start, label)``.

    Parameters
    ----------
    f : dataclasses.Field
        A named field made by :func:`setting` with a ``widget`` range.
    value : float, optional
        Where the slider starts (default: the field's default, or the ``widget``'s
        start for a setting whose default is None).

    Returns
    -------
    tuple
        What :class:`texsketch.widgets.Param` takes; the label is the paper's symbol, or
        the name with spaces.

    Raises
    ------
    InputError
        The field declares no slider.

    Examples
    --------
    >>> f = setting(0.5, 0.0, 16.0, "γ", symbol="γ", widget=(0.1, 2, 0.05)); f.name = "gamma"
    >>> widget_spec(f)
    ('gamma', 0.1, 2, 0.05, 0.5, 'γ')
    """
    w = f.metadata.get("widget")
    if not w:
        raise InputError(f"{f.name}: has no slider (declare setting(..., widget=(lo, hi, step)))")
    start = value if value is not None else f.default if f.default is not None else w[3]
    label = str(f.metadata.get("symbol") or f.name.replace("_", " "))
    return (f.name, w[0], w[1], w[2], start, label)


def keyword_settings(cls: type[Settings], *, others: bool = False) -> Callable[[F], F]:
    """Give a stage function the keyword form of its settings class, generated from it.

    The function is written as ``fn(data, settings=None, *, ..., **options)`` and builds
    its settings with ``cls.from_options(settings, **options)`` (or, with ``others``,
    :meth:`Settings.split_options`). This decorator puts one keyword-only parameter per
    setting (the declared default) into its signature in place of ``**options`` (before
    it, with ``others``) and adds their entries (meaning, default, range, paper
    reference) to the docstring's Parameters section, so the keyword form is never
    written out.

    Parameters
    ----------
    cls : type of Settings
        The settings class.
    others : bool
        The function also takes options that are not ``cls``'s (a back end's): keep
        ``**options`` after the generated keywords, and their entries before its entry.

    Returns
    -------
    callable
        The decorator.

    Examples
    --------
    >>> @dataclasses.dataclass(frozen=True)
    ... class Blur(Settings):
    ...     \"\"\"Settings of ``smooth``.\"\"\"
    ...     sigma: float = setting(1.0, 0.0, 8.0, "σ", units="px")
    >>> @keyword_settings(Blur)
    ... def smooth(x: float, settings: Blur | None = None, **options: Any) -> float:
    ...     \"\"\"Smooth.
    ...
    ...     Parameters
    ...     ----------
    ...     x : float
    ...         Data.
    ...
    ...     Returns
    ...     -------
    ...     float
    ...         σ.
    ...     \"\"\"
    ...     return Blur.from_options(settings, **options).sigma
    >>> list(inspect.signature(smooth).parameters), smooth(0.0, sigma=2)
    (['x', 'settings', 'sigma'], 2.0)
    >>> [line.strip() for line in smooth.__doc__.splitlines()][6:8]
    ['sigma : float, default 1', 'σ, px; valid [0, 8].']
    >>> @keyword_settings(Blur, others=True)
    ... def blur(x: float, settings: Blur | None = None, **options: Any) -> tuple:
    ...     cfg, rest = Blur.split_options(settings, options)
    ...     return cfg.sigma, rest
    >>> list(inspect.signature(blur).parameters), blur(0.0, sigma=2, mode="wrap")
    (['x', 'settings', 'sigma', 'options'], (2.0, {'mode': 'wrap'}))
    """
    def wrap(fn: F) -> F:
        sig = inspect.signature(fn)
        params = [p for p in sig.parameters.values() if p.kind is not p.VAR_KEYWORD]
        params += [inspect.Parameter(f.name, inspect.Parameter.KEYWORD_ONLY, default=f.default,
                                     annotation=f.type) for f in dataclasses.fields(cls)]
        var = [p for p in sig.parameters.values() if p.kind is p.VAR_KEYWORD]
        fn.__signature__ = sig.replace(  # type: ignore[attr-defined]
            parameters=params + (var if others else []))
        doc = fn.__doc__ or ""
        entries = parameters_section(
            (f.name, str(f.type), f) for f in dataclasses.fields(cls)).split("\n", 2)[2]
        indent = " " * 4
        block = "".join(indent + line + "\n" for line in entries.splitlines())
        at = doc.find(f"\n{indent}**{var[0].name}\n") + 1 if others and var else 0
        if at <= 0:  # at the end of the section, before its blank line
            at = doc.find(f"\n{indent}Returns\n{indent}-------")
        if at >= 0:
            fn.__doc__ = doc[:at].rstrip("\n") + "\n" + block + doc[at:]
        return fn
    return wrap


@dataclasses.dataclass(frozen=True)
class Settings:
    """Base of the frozen, validated settings of a stage.

    Subclasses are frozen dataclasses whose fields are declared with :func:`setting`;
    every value is checked (and normalised to ``int``/``float``) on construction, so an
    instance is always valid. :meth:`from_options` builds one from keyword options and
    refuses unknown names.
    """

    #: Name used in error messages for unknown options (e.g. ``"describe"``).
    where: ClassVar[str] = "settings"
    #: How an error message names a field (``"{}"``: by its name).
    label: ClassVar[str] = "{}"

    def __init_subclass__(cls, **kwargs: Any) -> None:
        """Append the generated ``Parameters`` section to the subclass's docstring."""
        super().__init_subclass__(**kwargs)
        own = [(name, str(annotation), cls.__dict__[name])
               for name, annotation in cls.__dict__.get("__annotations__", {}).items()
               if isinstance(cls.__dict__.get(name), dataclasses.Field)]
        if own and cls.__doc__ and "\nParameters\n" not in cls.__doc__:
            doc = inspect.cleandoc(cls.__doc__)
            head, sep, examples = doc.partition("\nExamples\n--------\n")  # stays last
            cls.__doc__ = (head.rstrip("\n") + "\n\n" + parameters_section(own)
                           + (f"\nExamples\n--------\n{examples}" if sep else ""))

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            value = check_field(f, getattr(self, f.name), self.label.format(f.name))
            object.__setattr__(self, f.name, value)

    @classmethod
    def names(cls) -> tuple[str, ...]:
        """Field names, in declaration order."""
        return tuple(f.name for f in dataclasses.fields(cls))

    @classmethod
    def flat_names(cls) -> dict[str, tuple[tuple[str, ...], ...]]:
        """Every keyword name of a setting -> the path(s) of the field(s) it sets.

        Generated from the declarations, so a composed class (one with :func:`nested`
        fields) takes the settings of its stages by name: a stage ``describe``'s
        ``sigma`` is ``sigma`` and ``describe_sigma``. A plain name two stages declare
        (``contrast``) sets both; the qualified one sets one.

        Returns
        -------
        dict of str to tuple of tuple of str
            Name -> the attribute paths, in declaration order.

        Examples
        --------
        >>> @dataclasses.dataclass(frozen=True)
        ... class Blur(Settings):
        ...     \"\"\"Settings of ``smooth``.\"\"\"
        ...     sigma: float = setting(1.0, 0.0, 8.0, "σ", units="px")
        >>> Blur.flat_names()
        {'sigma': (('sigma',),)}
        """
        out: dict[str, list[tuple[str, ...]]] = {}

        def add(name: str, path: tuple[str, ...]) -> None:
            paths = out.setdefault(name, [])
            if path not in paths:
                paths.append(path)

        for f in dataclasses.fields(cls):
            inner = f.metadata.get("nested")
            if inner is None:
                add(f.name, (f.name,))
                continue
            for name, paths in inner.flat_names().items():
                for path in paths:
                    add(f"{f.name}_{name}", (f.name, *path))
                    add(name, (f.name, *path))
        return {k: tuple(v) for k, v in out.items()}

    @classmethod
    def from_options(cls, settings: Self | None = None, **options: Any) -> Self:
        """``settings`` (or the defaults) with ``options`` changed; unknown names raise.

        A composed class also takes its stages' settings by their keyword names
        (:meth:`flat_names`) and a whole stage's settings object by the field's name.

        Parameters
        ----------
        settings : Settings, optional
            An instance of this class to start from (default: the defaults).
        **options
            Fields to change, by name.

        Returns
        -------
        Settings
            A validated instance of this class.

        Raises
        ------
        InputError
            An unknown name, an invalid value, or ``settings`` of another class.
        """
        if settings is not None and not isinstance(settings, cls):
            raise InputError(
                f"settings: expected a {cls.__name__}, got {type(settings).__name__}"
            )
        own = cls.names()
        flat = cls.flat_names() if any(
            f.metadata.get("nested") for f in dataclasses.fields(cls)) else {}
        check_options(options, set(own) | set(flat), where=cls.where)
        direct = {k: v for k, v in options.items() if k in own}
        deep = {path: v for k, v in options.items() if k not in own for path in flat[k]}
        if settings is None:
            settings = cls(**direct) if direct or deep else cls()
            direct = {}
        if direct:
            settings = dataclasses.replace(settings, **direct)
        return _set_paths(settings, deep) if deep else settings

    @classmethod
    def split_options(cls, settings: Self | None,
                      options: Mapping[str, Any]) -> tuple[Self, dict[str, Any]]:
        """``settings`` with the ``options`` that are its fields changed, and the others.

        For a stage that also takes options of its back end (:func:`keyword_settings`
        with ``others``).

        Parameters
        ----------
        settings : Settings, optional
            An instance of this class to start from (default: the defaults).
        options : mapping
            Keyword options: this class's fields and others.

        Returns
        -------
        settings : Settings
            A validated instance of this class.
        others : dict
            The options that are not its fields, in their order.
        """
        own = cls.names()
        return (cls.from_options(settings, **{k: v for k, v in options.items() if k in own}),
                {k: v for k, v in options.items() if k not in own})

    def non_defaults(self) -> dict[str, Any]:
        """The settings that differ from the class's defaults, by name.

        Returns
        -------
        dict of str to object
            Name -> value, in declaration order (what a call needs to pass on).
        """
        base = type(self)()
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self)
                if getattr(self, f.name) != getattr(base, f.name)}

    def replace(self, **changes: Any) -> Self:
        """A validated copy with some settings changed.

        Parameters
        ----------
        **changes
            Fields to change, by name.

        Returns
        -------
        Settings
            The copy (of this class).
        """
        return type(self).from_options(self, **changes)

    @property
    def params(self) -> dict[str, Any]:
        """All settings as a plain dict (for provenance)."""
        return dataclasses.asdict(self)

    @classmethod
    def field(cls, name: str) -> dataclasses.Field:
        """The declaration of setting ``name`` (an unknown name raises, naming it).

        Parameters
        ----------
        name : str
            A field of this class.

        Returns
        -------
        dataclasses.Field
            Its field, with the :func:`setting` metadata.
        """
        check_options({name: None}, cls.names(), where=cls.where)
        return cls.__dataclass_fields__[name]

    @classmethod
    def help(cls, name: str, text: str | None = None) -> str:
        """``--help`` of a setting: its meaning, default and valid range (:func:`help_text`).

        Parameters
        ----------
        name : str
            A field of this class.
        text : str, optional
            A different meaning to show (default: the declared doc and units).

        Returns
        -------
        str
            ``"<text> (default: D; valid [lo, hi])"``, percent signs doubled for argparse.
        """
        return help_text(cls.field(name), text)

    @classmethod
    def add_arguments(cls, group: Any, names: Iterable[str] | None = None, *,
                      dests: Mapping[str, str] | None = None,
                      extra: Mapping[str, Mapping[str, Any]] | None = None) -> list[Any]:
        """Add the command-line options of some settings (:func:`add_argument`).

        Parameters
        ----------
        group : argparse parser or argument group
            Where the options go.
        names : iterable of str, optional
            The settings, in order (default: all of them).
        dests : mapping of str to str, optional
            Setting name -> namespace attribute, where it is not the setting's name.
        extra : mapping of str to mapping, optional
            Further ``add_argument`` keywords per setting.

        Returns
        -------
        list of argparse.Action
            The options added (:meth:`options_from` reads their values back).
        """
        return [add_argument(group, cls.field(name), dest=(dests or {}).get(name, name),
                             **(extra or {}).get(name, {}))
                for name in (cls.names() if names is None else names)]

    @classmethod
    def options_from(cls, namespace: Any, names: Iterable[str] | None = None, *,
                     dests: Mapping[str, str] | None = None) -> dict[str, Any]:
        """The settings the user set on the command line (:meth:`add_arguments`), by name.

        Parameters
        ----------
        namespace : argparse.Namespace
            The parsed options.
        names : iterable of str, optional
            The settings to read (default: all of them).
        dests : mapping of str to str, optional
            Namespace attributes other than the setting's name (as given to
            :meth:`add_arguments`).

        Returns
        -------
        dict of str to object
            Setting name -> value, for the options present (the others were not given).
        """
        out = {}
        for name in cls.names() if names is None else names:
            dest = (dests or {}).get(name, name)
            if hasattr(namespace, dest):
                out[name] = getattr(namespace, dest)
        return out

    @classmethod
    def widget(cls, name: str, value: Any = None) -> tuple[str, float, float, float, Any, str]:
        """The notebook slider of a setting (:func:`widget_spec`).

        Parameters
        ----------
        name : str
            A field of this class declared with a ``widget`` range.
        value : float, optional
            Where the slider starts (default: the setting's default).

        Returns
        -------
        tuple
            ``(name, lo, hi, step, start, label)``, what
            :class:`texsketch.widgets.Param` takes.
        """
        return widget_spec(cls.field(name), value)

    @classmethod
    def table(cls) -> list[str]:
        """The Markdown table of every setting (:func:`table_rows`; ``docs/settings.md``).

        Returns
        -------
        list of str
            Header, separator, one row per setting.
        """
        return table_rows(dataclasses.fields(cls))

    @classmethod
    def ranges(cls) -> dict[str, tuple[Any, Any, str]]:
        """``name -> (min, max, doc)`` of every field, for documentation tables."""
        return {f.name: (f.metadata.get("min"), f.metadata.get("max"), field_text(f))
                for f in dataclasses.fields(cls)}


def _set_paths(obj: Any, changes: Mapping[tuple[str, ...], Any]) -> Any:
    """``obj`` with the attributes at ``changes``' paths set (nested settings replaced)."""
    direct = {path[0]: v for path, v in changes.items() if len(path) == 1}
    deeper: dict[str, dict[tuple[str, ...], Any]] = {}
    for path, v in changes.items():
        if len(path) > 1:
            deeper.setdefault(path[0], {})[path[1:]] = v
    for name, sub in deeper.items():
        direct[name] = _set_paths(direct.get(name, getattr(obj, name)), sub)
    return obj.replace(**direct)
