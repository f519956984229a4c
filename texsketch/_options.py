"""Every stage setting of a run checked once, before any input is read.

A batch (``generate``, or a command over many inputs) would otherwise meet a bad setting
in every input and report it once per input. The checks are the stages' own: their
settings dataclasses (:mod:`texsketch.settings`), the SAM presets, the style's ranges
and the planners' option lists, so nothing here restates a range or a default.
"""

from __future__ import annotations

import os
import urllib.parse
from collections.abc import Iterable, Mapping
from typing import Any

from . import settings as stages  # the module, read at call time: it imports the dataset
from ._checks import Settings, check_choice, check_number, check_options
from ._text import printable
from .color import AUTO, DEFAULT_METHOD, METHOD_OPTIONS, PLANNERS, read_palette
from .errors import InputError
from .io import read_rgb
from .pipeline import pipeline_options
from .seeds import check_seed
from .segmentation import (  # the dataset package's generate imports this module
    SEGMENTERS,
    LineartSettings,
    PreprocessSettings,
    SamConfig,
    SegmentSettings,
)
from .styles import Style

__all__ = ["check_run_options", "check_segment_options", "check_plan_options"]


def _take(options: dict[str, Any], cls: type[Settings]) -> Settings:
    """Check and remove from ``options`` the settings of ``cls``."""
    return cls.from_options(**{k: options.pop(k) for k in cls.names() if k in options})


def check_segment_options(method: str, options: Mapping[str, Any]) -> None:
    """Check ``segment(method=method, **options)``'s settings without a sketch.

    Parameters
    ----------
    method : str
        The back end, one of :data:`texsketch.segmentation.SEGMENTERS`.
    options : mapping
        The other keyword arguments of :func:`texsketch.segmentation.segment`.

    Raises
    ------
    InputError
        The first unknown option or bad value, naming it.
    """
    check_choice(method, "method", SEGMENTERS, "segmenter")
    rest = dict(options)
    _take(rest, SegmentSettings)
    PreprocessSettings.from_options(**(rest.pop("preprocess_options", None) or {}))
    if method == "lineart":
        LineartSettings.from_options(**rest)
        return
    models = {k: rest.pop(k) for k in ("encoder", "decoder", "threads") if k in rest}
    if models.get("threads") is not None:  # the models themselves are read when used
        check_number(models["threads"], "threads", lo=1, hi=os.cpu_count() or 1, integer=True)
    for what in ("encoder", "decoder"):  # ... but a missing file is refused before any work
        src = models.get(what)
        if isinstance(src, str | os.PathLike) and not os.path.isfile(src):
            raise InputError(f"{what}: ONNX file {os.fspath(src)!r} does not exist")
    SamConfig.from_preset(rest.pop("preset", "sam"), **rest)


def _check_url(url: object, name: str) -> str:
    """An ``http(s)://host[:port]/path`` URL without control characters, or one line."""
    bad = InputError(f"{name}: {printable(url)!r} is not an http(s) URL "
                     "(like http://localhost:8000/v1)")
    if not isinstance(url, str) or any(c.isspace() or ord(c) < 32 or ord(c) == 127
                                       for c in url):
        raise bad
    try:
        parts = urllib.parse.urlsplit(url)
        parts.port  # noqa: B018 - raises ValueError for a port that is not a number
    except ValueError:
        raise bad from None
    if parts.scheme not in ("http", "https") or not parts.hostname:
        raise bad
    return url


def check_plan_options(options: Mapping[str, Any]) -> None:
    """Check ``plan_colors(**options)``'s settings without a sketch.

    Parameters
    ----------
    options : mapping
        ``method`` and the planner's options (``seed`` is checked as a seed).

    Raises
    ------
    InputError
        An unknown planner or option, or a bad value, naming it.
    """
    kw = dict(options)
    method = kw.pop("method", DEFAULT_METHOD)
    check_choice(method, "method", PLANNERS, "color planner")
    if "seed" in kw:
        check_seed(kw.pop("seed"))
    kw = {k: v for k, v in kw.items() if v is not None or k in METHOD_OPTIONS[method]}
    check_options(kw, METHOD_OPTIONS[method], where=f"the {method!r} planner")
    if kw.get("category") == AUTO:  # resolved per input, from its name
        kw.pop("category")
    own = stages.SETTINGS.get(f"plan_colors ({method})")
    if own is not None:
        _take(kw, own)
    if set(stages.HeuristicSettings.names()) <= set(METHOD_OPTIONS[method]):  # vlm, user
        _take(kw, stages.HeuristicSettings)
    if kw.get("base_url") is not None:
        _check_url(kw["base_url"], "base_url")
    # the files every input would read: a missing or unreadable one is one error
    if kw.get("palette") is not None:
        read_palette(kw["palette"])
    for name in ("reference", "scribble"):
        if isinstance(kw.get(name), str):
            read_rgb(kw[name], name=name)


def check_run_options(*, segmenter: str = "lineart", colors: Mapping[str, Any] | None = None,
                      styles: Iterable[Style] = (), seed: int = 0,
                      overrides: Mapping[str, Any] | None = None) -> None:
    """Check the settings of a batch of :func:`texsketch.colorize` calls, once.

    Parameters
    ----------
    segmenter : str
        ``colorize(segmenter=...)``.
    colors : mapping, optional
        The ``plan_colors`` keyword arguments (``method`` and options).
    styles : iterable of Style
        The styles of the run; the style ``overrides`` are applied to each.
    seed : int
        The run's seed.
    overrides : mapping, optional
        ``colorize(**options)``: settings of any stage by name, and the back ends'
        inputs (:func:`texsketch.pipeline.pipeline_options`).

    Raises
    ------
    InputError
        The first unknown name or bad value, naming it.

    Examples
    --------
    >>> check_run_options(overrides={"min_area": 10, "sigma": 30.0})
    >>> check_run_options(overrides={"sigma": -1})
    Traceback (most recent call last):
    ...
    texsketch.errors.InputError: sigma: must be in (0, 100000], got -1
    """
    check_seed(seed)
    runs: list[Style | None] = [*styles] or [None]
    for style in runs:  # the style overrides on each style of the run
        cfg, seg, col = pipeline_options(style=style, colors=colors,
                                         **{"segmenter": segmenter, **(overrides or {})})
    check_segment_options(cfg.segmenter, cfg.segment_options() | seg)
    check_plan_options(cfg.plan_options() | col)
