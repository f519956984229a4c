"""Live notebook controls (ipywidgets) with a static fallback.

Every explorer here renders once with its defaults and shows that picture, so a notebook
executed headless (nbval, nbconvert, CI) still produces the figure. With a Jupyter front
end and ipywidgets installed the picture sits in an ``Output`` under sliders grouped by
component and re-renders when a slider is released. Without them (plain Python, or
``TEXSKETCH_WIDGETS=static``) the same picture is displayed with a text line listing the
parameters, and nothing interactive is built.
"""

from __future__ import annotations

import os
from dataclasses import dataclass

import numpy as np

from .errors import InputError

__all__ = ["Param", "interactive", "frontend", "STYLE_GROUPS", "DESCRIBE_PARAMS",
           "style_explorer", "descriptor_explorer"]


@dataclass(frozen=True)
class Param:
    """One slider: ``name`` (a keyword of the render function), range, step, default."""

    name: str
    lo: float
    hi: float
    step: float
    default: float
    label: str = ""

    @property
    def is_int(self) -> bool:
        return all(float(v).is_integer() for v in (self.lo, self.hi, self.step, self.default))


def frontend() -> bool:
    """True when live widgets can be shown: ipywidgets importable, running in a Jupyter
    kernel, and ``TEXSKETCH_WIDGETS`` is not ``static``."""
    if os.environ.get("TEXSKETCH_WIDGETS", "").lower() == "static":
        return False
    try:
        import ipywidgets  # noqa: F401
        from IPython import get_ipython
    except ImportError:
        return False
    shell = get_ipython()
    return shell is not None and getattr(shell, "kernel", None) is not None


def _display(obj):
    try:
        from IPython.display import display
    except ImportError:  # pragma: no cover
        return
    display(obj)


def _show_image(img):
    from .viz import show

    show(img)


def interactive(render, groups: dict, *, title: str = "", extra=None, live=None):
    """Sliders for ``render(**values) -> image`` and the rendered image below them.

    Parameters
    ----------
    render : callable
        Called with every parameter as a keyword; returns an image
        (anything :func:`texsketch.viz.to_rgb8` accepts).
    groups : dict of str -> list of Param
        Sliders by component (one titled box per group).
    title : str
    extra : list of ipywidgets, optional
        More controls under the sliders (e.g. a save button).
    live : bool, optional
        Force live widgets (True) or the static fallback (False); default :func:`frontend`.

    Returns
    -------
    dict
        ``values`` (the current parameters, updated live), ``image`` (the last render),
        ``widget`` (the ipywidgets box, or None in the static fallback).
    """
    params = [p for ps in groups.values() for p in ps]
    names = [p.name for p in params]
    if len(set(names)) != len(names):
        raise InputError(f"groups: parameter names repeat: {names}")
    state = {"values": {p.name: p.default for p in params}, "image": None, "widget": None}
    state["image"] = render(**state["values"])
    if not (frontend() if live is None else live):
        _show_image(state["image"])
        listing = "; ".join(f"{g}: " + ", ".join(f"{p.name}={p.default:g}" for p in ps)
                            for g, ps in groups.items())
        print(f"{title + ' — ' if title else ''}static rendering (no widget front end): "
              f"{listing}")
        return state

    import ipywidgets as W

    out = W.Output()
    sliders = {}
    for p in params:
        cls = W.IntSlider if p.is_int else W.FloatSlider
        sliders[p.name] = cls(value=p.default, min=p.lo, max=p.hi, step=p.step,
                              description=p.label or p.name, continuous_update=False,
                              style={"description_width": "initial"},
                              layout=W.Layout(width="320px"))
    status = W.HTML()

    def redraw(_=None):
        import time

        state["values"].update({k: s.value for k, s in sliders.items()})
        t0 = time.perf_counter()
        try:
            state["image"] = render(**state["values"])
        except InputError as e:
            status.value = f"<span style='color:#b00'>{e}</span>"
            return
        status.value = f"rendered in {time.perf_counter() - t0:.2f} s"
        out.clear_output(wait=True)
        with out:
            _show_image(state["image"])

    for s in sliders.values():
        s.observe(redraw, names="value")
    boxes = [W.VBox([W.HTML(f"<b>{g}</b>"), *(sliders[p.name] for p in ps)],
                    layout=W.Layout(margin="0 12px 6px 0"))
             for g, ps in groups.items()]
    head = [W.HTML(f"<h4>{title}</h4>")] if title else []
    box = W.VBox([*head, W.HBox(boxes, layout=W.Layout(flex_flow="row wrap")),
                  *(extra or []), status, out])
    with out:
        _show_image(state["image"])
    state["widget"] = box
    state["sliders"] = sliders
    _display(box)
    return state


# §3.4 shader parameters, grouped by component (preview re-rendering) -------------------
def _style_param(style, name, lo, hi, step, label=""):
    return Param(name, lo, hi, step, float(getattr(style, name)), label)


#: Style parameters of :func:`style_explorer`: ``{group: [(name, lo, hi, step), ...]}``.
STYLE_GROUPS = {
    "Gabor grain (§3.4.5)": [("warp_alpha", 0, 8, 0.25), ("tooth_strength", 0, 1, 0.05)],
    "shadow / curvature (§3.4.6)": [("shadow_levels", 0, 8, 1), ("curv_levels", 0, 8, 1),
                                    ("dither", 0, 2, 0.1), ("field_blur", 0, 12, 0.5)],
    "strokes (§3.4.3)": [("stroke_tau", 0, 1, 0.05), ("stroke_length", 2, 60, 1),
                         ("stroke_width", 0.5, 4, 0.1), ("stroke_strength", 0, 1, 0.05)],
    "dots (§3.4.3)": [("dot_tau", 0, 1, 0.05), ("dot_spacing", 3, 32, 1),
                      ("dot_r0", 0.2, 4, 0.1), ("dot_strength", 0, 1, 0.05)],
    "watercolor (§5)": [("mask_warp", 0, 12, 0.5), ("edge_darkening", 0, 1, 0.05)],
}


def style_explorer(sketch, *, style="base", seed: int = 0, preview: int = 256,
                   toml_path="my_style.toml", live=None):
    """Sliders for the main shader parameters of ``style``, re-rendering live at preview
    size with segmentation, colours and fields held fixed; a button writes the current
    parameters as a style TOML (``toml_path``) that :func:`texsketch.load_style` reads.

    Returns the :func:`interactive` state plus ``save()`` (writes the TOML, returns the
    path) and ``style()`` (the current :class:`~texsketch.styles.Style`).
    """
    import cv2

    from .io import load_sketch, write_text
    from .pipeline import colorize
    from .styles import load_style

    base = load_style(style)
    img = load_sketch(sketch)
    s = preview / max(img.shape)
    if s < 1:
        img = cv2.resize(img, (max(1, round(img.shape[1] * s)), max(1, round(img.shape[0] * s))),
                         interpolation=cv2.INTER_AREA)
    first = colorize(img, style=base, seed=seed)
    fixed = {"regions": first.regions, "plan": first.plan, "fields": first.fields}
    groups = {g: [_style_param(base, *spec) for spec in specs if hasattr(base, spec[0])]
              for g, specs in STYLE_GROUPS.items()}

    def current(**values):
        ints = {k: int(v) if isinstance(getattr(base, k), int) else float(v)
                for k, v in values.items()}
        return base.replace(name=f"{base.name}-custom", **ints)

    def render(**values):
        return colorize(img, style=current(**values), seed=seed, **fixed).image

    extra, label = [], None

    def save(_=None):
        st = current(**state["values"])
        path = write_text(toml_path, st.to_toml())
        if label is not None:
            label.value = f"wrote {path}"
        return path

    if frontend() if live is None else live:
        import ipywidgets as W

        button = W.Button(description="save style TOML", icon="save")
        label = W.HTML()
        button.on_click(save)
        extra = [W.HBox([button, label])]
    state = interactive(render, groups, title=f"style {base.name!r} (preview {preview} px)",
                        extra=extra, live=live)
    state["save"] = save
    state["style"] = lambda: current(**state["values"])
    return state


#: Descriptor parameters of :func:`descriptor_explorer`.
DESCRIBE_PARAMS = {
    "falloff and contrast (§3.3)": [Param("sigma", 5, 200, 5, 60.0, "σ"),
                                    Param("gamma", 0.1, 2, 0.05, 0.5, "γ")],
    "curvature (§3.3.2)": [Param("ring_radius", 2, 16, 0.5, 6.0, "R"),
                           Param("curv_smooth", 0, 8, 0.5, 2.0, "curv smooth")],
    "distance span / light": [Param("span_radius", 0, 10, 0.5, 3.0, "span radius"),
                              Param("light_angle", 0, 6.28, 0.05, 0.8, "light α")],
}


def descriptor_explorer(regions, *, live=None, tile: int = 200):
    """Sliders for σ, γ, R, span/curvature smoothing and the light angle; shows the
    §3.3 fields (M_dist, M_curv, M_shadow, M_dir) of ``regions`` for the current values."""
    from .geometry import describe
    from .viz import direction_image, field_image, panel_grid

    inside = np.asarray(regions.labels) > 0

    def render(**kw):
        f = describe(regions, **kw)
        return panel_grid([("M_dist", field_image(f.dist, mask=inside)),
                           ("M_curv", field_image(f.curv, mask=inside)),
                           ("M_shadow", field_image(f.shadow, mask=inside)),
                           ("M_dir", direction_image(f.dir, mask=inside))], ncol=4, tile=tile)

    return interactive(render, DESCRIBE_PARAMS, title="§3.3 descriptor fields", live=live)
