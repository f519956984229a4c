"""Live notebook controls (ipywidgets) with a static fallback.

Every explorer here renders once with its defaults and shows that picture, so a notebook
executed headless (nbval, nbconvert, CI) still produces the figure. With a Jupyter front
end and ipywidgets installed the picture sits in an ``Output`` under sliders grouped by
component and re-renders when a slider is released. Without them (plain Python, or
``TEXSKETCH_WIDGETS=static``) the same picture is displayed with a text line listing the
parameters, and nothing interactive is built.

The module imports without the ``notebooks`` extra on purpose (the static fallback is
the point of it); ipywidgets and IPython are imported through
:func:`texsketch._optional.require` where a live widget or a display needs them.
"""

from __future__ import annotations

import dataclasses
import os
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import cv2
import numpy as np
from numpy.typing import ArrayLike

from ._checks import widget_spec
from ._optional import MissingDependency, require
from .errors import InputError
from .geometry import describe
from .io import load_sketch, write_text
from .pipeline import colorize
from .seeds import check_seed
from .segmentation import Regions
from .settings import DescribeSettings
from .styles import Style, component, load_style, preset_names
from .viz import direction_image, field_image, panel_grid, show

__all__ = ["Param", "interactive", "frontend", "STYLE_GROUPS", "DESCRIPTOR_GROUPS",
           "style_explorer", "descriptor_explorer"]

_PURPOSE = "live notebook widgets"


@dataclass(frozen=True)
class Param:
    """One slider: a keyword of the render function, its range, step and default.

    Parameters
    ----------
    name : str
        The keyword the render function is called with.
    lo, hi : float
        The slider's range.
    step : float
        The slider's step.
    default : float
        The first value (and the static rendering's).
    label : str, optional
        The slider's label; default ``name``.

    Examples
    --------
    >>> Param("levels", 0, 8, 1, 4).is_int, Param("gamma", 0.1, 2, 0.05, 0.5).is_int
    (True, False)
    """

    name: str
    lo: float
    hi: float
    step: float
    default: float
    label: str = ""

    @property
    def is_int(self) -> bool:
        """Whether range, step and default are all integers (an integer slider)."""
        return all(float(v).is_integer() for v in (self.lo, self.hi, self.step, self.default))


def frontend() -> bool:
    """Whether live widgets can be shown.

    True when ipywidgets is importable, the code runs in a Jupyter kernel, and the
    environment variable ``TEXSKETCH_WIDGETS`` is not ``static``.

    Returns
    -------
    bool
        True for live widgets, False for the static fallback.

    Examples
    --------
    Outside a Jupyter kernel (as here) there is no front end:

    >>> frontend()
    False
    """
    if os.environ.get("TEXSKETCH_WIDGETS", "").lower() == "static":
        return False
    try:
        require("ipywidgets", purpose=_PURPOSE)
        shell = require("IPython", purpose=_PURPOSE).get_ipython()
    except MissingDependency:
        return False
    return shell is not None and getattr(shell, "kernel", None) is not None


def _display(obj: object) -> None:
    try:
        display = require("IPython.display", purpose=_PURPOSE)
    except MissingDependency:  # pragma: no cover - IPython comes with the notebooks extra
        return
    display.display(obj)


def interactive(render: Callable[..., ArrayLike], groups: Mapping[str, Sequence[Param]], *,
                title: str = "", extra: Sequence[Any] | None = None,
                live: bool | None = None) -> dict[str, Any]:
    """Sliders for ``render(**values) -> image`` and the rendered image below them.

    The image is rendered once with the defaults and displayed. Live, every slider
    re-renders on release (an :class:`~texsketch.errors.InputError` of ``render`` is
    shown in a status line instead of the image); static, one text line lists the
    parameters.

    Parameters
    ----------
    render : callable
        Called with every parameter as a keyword; returns an image
        (anything :func:`texsketch.viz.to_rgb8` accepts).
    groups : mapping of str to sequence of Param
        Sliders by component (one titled box per group); names must not repeat.
    title : str, optional
        A heading over the sliders (and the start of the static line).
    extra : sequence of ipywidgets widgets, optional
        More controls over the sliders (e.g. a style choice, a save button); live only.
    live : bool, optional
        Force live widgets (True) or the static fallback (False); default :func:`frontend`.

    Returns
    -------
    dict
        ``values`` (the current parameters, updated live), ``image`` (the last render),
        ``widget`` (the ipywidgets box, or None in the static fallback) and, live,
        ``sliders`` (``{name: slider}``), ``status`` (the status line), ``redraw()``
        (render the current values again) and ``set_values(mapping)`` (move several
        sliders, then render once).

    Raises
    ------
    InputError
        Parameter names that repeat across the groups.

    Examples
    --------
    >>> st = interactive(lambda *, a: np.full((4, 4), a), {"g": [Param("a", 0, 1, 0.1, 0.5)]},
    ...                  title="gray", live=False)
    <IPython.core.display.Image object>
    gray — static rendering (no widget front end): g: a=0.5
    >>> st["values"], float(st["image"][0, 0]), st["widget"]
    ({'a': 0.5}, 0.5, None)
    """
    params = [p for ps in groups.values() for p in ps]
    names = [p.name for p in params]
    if len(set(names)) != len(names):
        raise InputError(f"groups: parameter names repeat: {names}")
    values: dict[str, float] = {p.name: p.default for p in params}
    state: dict[str, Any] = {"values": values, "image": render(**values), "widget": None}
    if not (frontend() if live is None else live):
        show(state["image"])
        listing = "; ".join(f"{g}: " + ", ".join(f"{p.name}={p.default:g}" for p in ps)
                            for g, ps in groups.items())
        print(f"{title + ' — ' if title else ''}static rendering (no widget front end): "
              f"{listing}")
        return state

    W = require("ipywidgets", purpose=_PURPOSE)
    out = W.Output()
    sliders = {}
    for p in params:
        cls = W.IntSlider if p.is_int else W.FloatSlider
        sliders[p.name] = cls(value=p.default, min=p.lo, max=p.hi, step=p.step,
                              description=p.label or p.name, continuous_update=False,
                              style={"description_width": "initial"},
                              layout=W.Layout(width="320px"))
    status = W.HTML()
    hold = [False]  # set_values moves several sliders and redraws once

    def redraw(_: object = None) -> None:
        if hold[0]:
            return
        values.update({k: s.value for k, s in sliders.items()})
        t0 = time.perf_counter()
        try:
            state["image"] = render(**values)
        except InputError as e:
            status.value = f"<span style='color:#b00'>{e}</span>"
            return
        status.value = f"rendered in {time.perf_counter() - t0:.2f} s"
        out.clear_output(wait=True)
        with out:
            show(state["image"])

    def set_values(new: Mapping[str, float]) -> None:
        unknown = sorted(set(new) - set(sliders))
        if unknown:
            raise InputError(f"set_values: unknown slider(s) {unknown}")
        hold[0] = True
        try:
            for k, v in new.items():
                sliders[k].value = v
        finally:
            hold[0] = False
        redraw()

    for s in sliders.values():
        s.observe(redraw, names="value")
    boxes = [W.VBox([W.HTML(f"<b>{g}</b>"), *(sliders[p.name] for p in ps)],
                    layout=W.Layout(margin="0 12px 6px 0"))
             for g, ps in groups.items()]
    head = [W.HTML(f"<h4>{title}</h4>")] if title else []
    box = W.VBox([*head, *(extra or []), W.HBox(boxes, layout=W.Layout(flex_flow="row wrap")),
                  status, out])
    with out:
        show(state["image"])
    state.update(widget=box, sliders=sliders, redraw=redraw, set_values=set_values,
                 status=status)
    _display(box)
    return state


# §3.4 shader parameters, grouped by component (preview re-rendering) -------------------
#: Style parameters of :func:`style_explorer` by component
#: (:func:`texsketch.styles.component`): every parameter that declares a slider
#: (``setting(..., widget=(lo, hi, step))``), in declaration order.
def _style_groups() -> dict[str, list[str]]:
    groups: dict[str, list[str]] = {}
    for f in dataclasses.fields(Style):
        if f.metadata.get("widget"):
            groups.setdefault(component(f.name) or "compositing", []).append(f.name)
    return groups


STYLE_GROUPS: dict[str, list[str]] = _style_groups()


def _style_param(style: Style, name: str) -> Param:
    """The slider of one style parameter, from its declaration, starting at its value."""
    f = Style.__dataclass_fields__[name]
    return Param(*widget_spec(f, float(getattr(style, name))))


def _shrunk(img: np.ndarray, preview: int) -> np.ndarray:
    """``img`` with its longer side at most ``preview`` px (never enlarged)."""
    s = preview / max(img.shape)
    if s >= 1:
        return img
    return cv2.resize(img, (max(1, round(img.shape[1] * s)), max(1, round(img.shape[0] * s))),
                      interpolation=cv2.INTER_AREA)


def _explorer_controls(controls: dict[str, Any], cur: dict[str, Any], start: str | Style, *,
                       save: Callable[[], Path], choose: Callable[[str | Style], Style],
                       reseed: Callable[[int], int]) -> list[Any]:
    """:func:`style_explorer`'s style dropdown, seed box and save button, put in
    ``controls`` (the explorer's ``cur`` state: the style and seed they start from);
    returns the row that holds them.
    """
    W = require("ipywidgets", purpose=_PURPOSE)
    presets = preset_names()
    options = presets if cur["base"].name in presets else [cur["base"].name, *presets]
    controls["style"] = W.Dropdown(options=options, value=cur["base"].name,
                                   description="style")
    controls["seed"] = W.BoundedIntText(value=cur["seed"], min=0, max=2**31 - 1,
                                        description="seed", layout=W.Layout(width="180px"))
    controls["save"] = W.Button(description="save style TOML", icon="save")
    controls["saved"] = W.HTML()

    def on_click(_: object) -> None:
        try:
            save()
        except InputError as e:
            controls["saved"].value = f"<span style='color:#b00'>not saved: {e}</span>"

    controls["save"].on_click(on_click)

    def on_style(ch: Mapping[str, Any]) -> None:
        if ch["new"] != cur["base"].name:
            choose(ch["new"] if ch["new"] in presets else start)

    def on_seed(ch: Mapping[str, Any]) -> None:
        if ch["new"] != cur["seed"]:
            reseed(ch["new"])

    controls["style"].observe(on_style, names="value")
    controls["seed"].observe(on_seed, names="value")
    return [W.HBox([controls["style"], controls["seed"], controls["save"],
                    controls["saved"]], layout=W.Layout(flex_flow="row wrap"))]


def style_explorer(sketch: Any, *, style: str | Style = "base", seed: int = 0,
                   preview: int = 256, toml_path: str | Path = "my_style.toml",
                   category: str | None = None, live: bool | None = None) -> dict[str, Any]:
    """Sliders for the main shader parameters of a style, re-rendering at preview size.

    Segmentation is computed once and held fixed, colours and fields per seed; only the
    §3.4 shader parameters of :data:`STYLE_GROUPS` change with the sliders. Live, a
    dropdown picks any preset (:func:`texsketch.styles.preset_names`: the sliders jump to
    its values and its own §3.3 field settings apply), a seed box re-plans colours and
    light, and a button writes the current parameters as a style TOML (``toml_path``)
    that :func:`texsketch.load_style` reads; the line next to the button changes only
    once a file is written (a failed write is shown there in red, nothing is written).

    Parameters
    ----------
    sketch : str, path-like or array_like
        Anything :func:`texsketch.load_sketch` accepts.
    style : str or Style, optional
        The style whose parameters start the sliders.
    seed : int, optional
        The seed of the first render (live: the seed box's start).
    preview : int, optional
        The longer side of the preview in px (the sketch is shrunk, never enlarged).
    toml_path : str or path-like, optional
        Where ``save()`` writes the style.
    category : str, optional
        What the sketch shows (the colour planner's ``category``; a bundled sample's name
        is its category). An array carries no file name to take it from.
    live : bool, optional
        Force live widgets (True) or the static fallback (False); default :func:`frontend`.

    Returns
    -------
    dict
        The :func:`interactive` state plus ``save()`` (writes the TOML, returns the
        path), ``style()`` (the current :class:`~texsketch.styles.Style`),
        ``choose(style)`` and ``reseed(seed)`` (what the dropdown and the seed box do)
        and, live, ``controls`` (``{"style", "seed", "save", "saved"}`` widgets).

    Raises
    ------
    InputError
        An unknown style or a bad seed.

    References
    ----------
    .. [1] TexSketch, §3.4 "Procedural Stylization" (§3.4.3 primitives, §3.4.4
       quantization, §3.4.5 Gabor noise) and §5 "Style Controllability".

    Examples
    --------
    >>> import tempfile
    >>> from texsketch import samples
    >>> tmp = tempfile.TemporaryDirectory()
    >>> ex = style_explorer(samples.load("house"), preview=96, live=False,
    ...                     toml_path=f"{tmp.name}/mine.toml")  # doctest: +ELLIPSIS
    <IPython.core.display.Image object>
    style 'base' (preview 96 px) — static rendering (no widget front end): ... stroke_length=...
    >>> ex["image"].shape, ex["style"]().name
    ((96, 96, 3), 'base-custom')
    >>> load_style(ex["save"]()).name
    'base-custom'
    >>> tmp.cleanup()
    """
    img = _shrunk(load_sketch(sketch), preview)
    kw: dict[str, Any] = {} if category is None else {"category": category}
    cur: dict[str, Any] = {"base": load_style(style), "seed": check_seed(seed)}
    first = colorize(img, style=cur["base"], seed=cur["seed"], **kw)
    cur.update(regions=first.regions, plan=first.plan, fields=first.fields)
    groups = {g: [_style_param(cur["base"], name) for name in names]
              for g, names in STYLE_GROUPS.items()}
    names = [p.name for ps in groups.values() for p in ps]

    def current(**values: float) -> Style:
        base = cur["base"]
        typed = {k: int(v) if isinstance(getattr(base, k), int) else float(v)
                 for k, v in values.items()}
        return base.replace(name=f"{base.name}-custom", **typed)

    def render(**values: float) -> np.ndarray:
        return colorize(img, style=current(**values), seed=cur["seed"], regions=cur["regions"],
                        plan=cur["plan"], fields=cur["fields"]).image

    def restart(res: Any) -> None:
        cur.update(plan=res.plan, fields=res.fields)
        start = {n: getattr(cur["base"], n) for n in names}
        if "set_values" in state:
            state["set_values"](start)
        else:  # static: no sliders, the values and picture follow directly
            state["values"].update(start)
            state["image"] = render(**state["values"])

    def choose(new: str | Style) -> Style:
        """Start again from ``new``'s parameters and fields; colours stay."""
        cur["base"] = load_style(new)
        restart(colorize(img, style=cur["base"], seed=cur["seed"], regions=cur["regions"],
                         plan=cur["plan"]))
        if "style" in controls and controls["style"].value != cur["base"].name:
            controls["style"].value = cur["base"].name  # its observer sees the name: no rerun
        return cur["base"]

    def reseed(new: int) -> int:
        """Plan colours and light again with seed ``new``; segmentation stays."""
        cur["seed"] = check_seed(new)
        restart(colorize(img, style=cur["base"], seed=cur["seed"], regions=cur["regions"],
                         **kw))
        if "seed" in controls and controls["seed"].value != cur["seed"]:
            controls["seed"].value = cur["seed"]
        return cur["seed"]

    extra: list[Any] = []
    controls: dict[str, Any] = {}

    def save(_: object = None) -> Path:
        path = write_text(toml_path, current(**state["values"]).to_toml())
        if "saved" in controls:
            controls["saved"].value = (f"wrote <code>{path}</code> "
                                       f"({current(**state['values']).name}, "
                                       f"{time.strftime('%H:%M:%S')})")
        return path

    is_live = frontend() if live is None else live
    if is_live:
        extra = _explorer_controls(controls, cur, style, save=save, choose=choose,
                                   reseed=reseed)
    title = (f"shader parameters (preview {preview} px)" if is_live  # the dropdown names it
             else f"style {cur['base'].name!r} (preview {preview} px)")
    state = interactive(render, groups, title=title, extra=extra, live=is_live)
    state.update(save=save, style=lambda: current(**state["values"]), choose=choose,
                 reseed=reseed)
    if controls:
        state["controls"] = controls
    return state


#: Descriptor parameters of :func:`descriptor_explorer` by component; the sliders (range,
#: step, label, start) are declared with the settings
#: (:class:`~texsketch.settings.DescribeSettings`), the light angle starting at a fixed
#: value (``describe`` derives it from the seed by default).
DESCRIPTOR_GROUPS = {
    group: [Param(*DescribeSettings.widget(name)) for name in names]
    for group, names in {"falloff and contrast (§3.3)": ["sigma", "gamma"],
                         "curvature (§3.3.2)": ["ring_radius", "curv_smooth"],
                         "distance span / light": ["span_radius", "light_angle"]}.items()
}


def descriptor_explorer(regions: Regions, *, live: bool | None = None,
                        tile: int = 200) -> dict[str, Any]:
    """Sliders for the §3.3 descriptor parameters and the fields they give.

    σ and γ of the falloff, the curvature ring radius R, span and curvature smoothing
    and the light angle (:data:`DESCRIPTOR_GROUPS`); the picture shows M_dist, M_curv,
    M_shadow and M_dir of ``regions`` for the current values.

    Parameters
    ----------
    regions : Regions
        The §3.1 partition to describe.
    live : bool, optional
        Force live widgets (True) or the static fallback (False); default :func:`frontend`.
    tile : int, optional
        The size of each field's tile in px.

    Returns
    -------
    dict
        The :func:`interactive` state.

    References
    ----------
    .. [1] TexSketch, §3.3 "Geometric Feature Extraction", Eq. (1) (falloff σ, γ),
       Eq. (6) (curvature), Eq. (8) (M_shadow), Eq. (9) (M_dir).

    Examples
    --------
    >>> lab = np.zeros((32, 32), np.int32); lab[4:28, 4:28] = 1
    >>> st = descriptor_explorer(Regions.from_labels(lab), live=False, tile=48)
    ... # doctest: +ELLIPSIS
    <IPython.core.display.Image object>
    §3.3 descriptor fields — static rendering (no widget front end): ... light_angle=0.8
    >>> st["image"].shape
    (80, 222, 3)
    """
    inside = np.asarray(regions.labels) > 0

    def render(**kw: float) -> np.ndarray:
        f = describe(regions, **kw)  # type: ignore[arg-type]  # the keywords of DESCRIPTOR_GROUPS
        return panel_grid([("M_dist", field_image(f.dist, mask=inside)),
                           ("M_curv", field_image(f.curv, mask=inside)),
                           ("M_shadow", field_image(f.shadow, mask=inside)),
                           ("M_dir", direction_image(f.dir, mask=inside))], ncol=4, tile=tile)

    return interactive(render, DESCRIPTOR_GROUPS, title="§3.3 descriptor fields", live=live)
