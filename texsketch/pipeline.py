"""``colorize()``: Algorithm 1 end to end, returning the image and every intermediate."""

from __future__ import annotations

import os
import platform
import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from . import __version__
from ._checks import check_choice, keyword_names, read_only
from .color import (
    DEFAULT_METHOD,
    METHOD_OPTIONS,
    ColorPlan,
    note_category_hint,
    parse_colors_option,
    plan_colors,
    resolve_category,
)
from .compositing import composite
from .errors import InputError
from .geometry import DescribeSettings, Fields, describe
from .io import SketchSource, load_sketch
from .memory import check_memory, texture_bytes
from .render import blender_command, render_layers
from .seeds import check_seed, derive_seed, input_key, split_seed
from .segmentation import Regions, SamConfig, segment, segment_lineart, segment_sam
from .styles import RENAMED, Style, load_style
from .stylization import Layers, stylize

__all__ = ["colorize", "Result", "RENDERERS", "STAGES"]

#: The stages :func:`colorize` times: the keys of :attr:`Result.timings`, in pipeline order.
STAGES = ("segment", "colors", "describe", "stylize", "composite", "total")

#: Stylization back ends: ``numpy`` is the mirror in ``texsketch.stylization``,
#: ``blender`` the canonical OSL shader of ``osl/`` rendered by Cycles
#: (:mod:`texsketch.render`). Both read the same baked inputs; §3.5 is shared.
RENDERERS = ("numpy", "blender")


@dataclass(frozen=True)
class Result:
    """The output of :func:`colorize` with every intermediate, for display and ablations.

    Frozen, and its arrays are read-only; pass ``regions``, ``plan`` or ``fields`` back to
    :func:`colorize` to re-run the other stages.

    Parameters
    ----------
    image : (H, W, 3) ndarray of uint8
        The colored sketch.
    sketch : (H, W) ndarray of float32
        The input as loaded, in [0, 1], 1 = paper white.
    regions : Regions
        The §3.1 partition.
    plan : ColorPlan
        The §3.2 base colour of every region.
    fields : Fields
        The §3.3 descriptor fields.
    layers : Layers
        The §3.4 shader's output before compositing (colour, used labels, components).
    style : Style
        The style the image was shaded with (overrides applied).
    seed : int
        The user seed.
    timings : dict of str to float
        Seconds per stage and in total.
    provenance : dict
        Versions, seeds, every parameter: enough to reproduce the image.

    Examples
    --------
    >>> from texsketch import load_sketch, samples
    >>> r = colorize(load_sketch(samples.load("house"), max_side=64), seed=1)
    >>> r.image.shape, r.flat.shape, r.provenance["stage_seeds"]["light"] > 0
    ((64, 64, 3), (64, 64, 3), True)
    >>> list(r.timings)
    ['segment', 'colors', 'describe', 'stylize', 'composite', 'total']
    """

    image: np.ndarray
    sketch: np.ndarray
    regions: Regions
    plan: ColorPlan
    fields: Fields
    layers: Layers
    style: Style
    seed: int
    timings: dict[str, float] = field(default_factory=dict)
    provenance: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        read_only([self.image, self.sketch])

    @property
    def flat(self) -> np.ndarray:
        """The flat-colored sketch (base colours, no texture), ``(H, W, 3) uint8``."""
        rgb = self.plan.flat_image(self.regions.labels) * self.sketch[..., None]
        return np.clip(np.rint(rgb * 255), 0, 255).astype(np.uint8)


#: ``colorize`` keywords that were renamed (issue #20: one name per setting), old -> new;
#: an old one is a one-line error naming the new one.
RENAMED_OPTIONS = {"describe_method": "nearest"}


def _split_overrides(
    overrides: Mapping[str, Any],
) -> tuple[dict[str, Any], dict[str, Any], dict[str, Any], dict[str, Any]]:
    """Route ``colorize(**overrides)`` to the stage whose function takes each name."""
    seg_keys = (set(keyword_names(segment, segment_lineart, segment_sam))
                | set(SamConfig.__dataclass_fields__)) - {"method"}
    desc_keys = set(DescribeSettings.names())
    style_keys = set(Style.flat_fields()) | set(RENAMED)
    color_keys = set().union(*METHOD_OPTIONS.values())
    seg: dict[str, Any] = {}
    desc: dict[str, Any] = {}
    sty: dict[str, Any] = {}
    col: dict[str, Any] = {}
    for k, v in overrides.items():
        if k in seg_keys:
            seg[k] = v
        elif k in desc_keys:
            desc[k] = v
        elif k in style_keys:
            sty[k] = v
        elif k in RENAMED_OPTIONS:
            raise InputError(f"colorize: {k!r} is now {RENAMED_OPTIONS[k]!r}")
        elif k.startswith("color_") or k in color_keys:
            col[k.removeprefix("color_")] = v
        else:
            raise InputError(f"colorize: unknown parameter {k!r}")
    return seg, desc, sty, col


def plan_options(colors: str | Mapping[str, Any]) -> dict[str, Any]:
    """``plan_colors`` keyword arguments from ``colorize(colors=...)``.

    Parameters
    ----------
    colors : str or mapping
        A method name, a CLI spec such as ``"palette:colors.txt"``, or a mapping of
        ``plan_colors`` keyword arguments.

    Returns
    -------
    dict
        The keyword arguments (a new dict).

    Examples
    --------
    >>> plan_options("reference:photo.jpg")
    {'method': 'palette', 'reference': 'photo.jpg'}
    >>> plan_options("vlm"), plan_options({"method": "user", "colors": {1: "red"}})
    ({'method': 'vlm'}, {'method': 'user', 'colors': {1: 'red'}})
    """
    if isinstance(colors, Mapping):
        return dict(colors)
    if isinstance(colors, str) and ":" in colors:
        return parse_colors_option(colors)
    return {"method": colors}


def colorize(
    sketch: SketchSource,
    *,
    style: str | os.PathLike[str] | Style | Mapping[str, Any] = "base",
    seed: int = 0,
    segmenter: str = "lineart",
    colors: str | Mapping[str, Any] = DEFAULT_METHOD,
    renderer: str = "numpy",
    regions: Regions | None = None,
    plan: ColorPlan | None = None,
    fields: Fields | None = None,
    input_id: str | None = None,
    per_input_seed: bool = True,
    **overrides: Any,
) -> Result:
    """Colorize a line sketch: §3.1 segment → §3.2 colours → §3.3 fields → §3.4 shader → §3.5.

    Parameters
    ----------
    sketch : path or array_like
        Anything :func:`texsketch.io.load_sketch` accepts.
    style : str, path, Style or dict
        A preset (``base``, ``cel``, ``watercolor``, ...), a TOML file, a :class:`Style`
        or a dict of its parameters (:func:`texsketch.styles.load_style`).
    seed : int
        One seed for everything random: colours, light direction, primitives, noise.
        Same seed → byte-identical image. Each input gets its own seed
        ``derive_seed(seed, input_id)`` (:mod:`texsketch.seeds`), so one seed over a folder
        gives every sketch its own palette and light; the provenance records it.
    segmenter : {"lineart", "sam"}
        The §3.1 back end (:func:`texsketch.segment`'s ``method``).
    colors : str or dict
        A ``plan_colors`` method (``"semantic"``, the default, ``"heuristic"``, ``"vlm"``,
        ``"palette"``, ``"user"``),
        a CLI spec such as ``"palette:colors.txt"``, or a dict of ``plan_colors``
        keyword arguments.
    renderer : {"numpy", "blender"}
        Stylization back end: the NumPy mirror, or the OSL shader in Blender (needs
        ``make blender`` or ``TEXSKETCH_BLENDER``; see ``osl/README.md``).
    regions : Regions, optional
        A precomputed §3.1 partition to reuse (ablations: swap one stage, re-run the
        rest); its shape must be the sketch's.
    plan : ColorPlan, optional
        Precomputed §3.2 colours to reuse.
    fields : Fields, optional
        Precomputed §3.3 fields to reuse.
    input_id : str, optional
        The input's identity for its seed and its name hint: by default
        :func:`~texsketch.seeds.input_key` of ``sketch`` (``"folder/stem"`` for a path,
        a content hash for an array). Give the path's key when passing a loaded array.
    per_input_seed : bool
        ``False`` uses ``seed`` itself for this input (no derivation).
    **overrides
        Parameters of any stage by name: segmentation (``min_area``, ``radii``, ...),
        descriptors (``sigma``, ``gamma``, ``light_angle``, ``ring_radius``, ...), colours
        (``palette``, ``category``, ...) or style (``stroke_length``, ...).
        ``category="auto"`` (the default for a path or a given ``input_id``) takes the
        category from the input's file stem and folder: a category of the knowledge base
        for the semantic planner (``cat_face.png`` → cat), a colour word of the lexicon
        for the heuristic one (:func:`texsketch.color.resolve_category`); an explicit
        ``category`` wins, no match changes nothing.

    Returns
    -------
    Result
        The image and every intermediate, timings and provenance.

    Raises
    ------
    InputError
        An unknown style, segmenter, renderer, colour method or parameter, a value out of
        range or an unreadable sketch: one line naming it, before the work starts where it
        can be checked up front.

    See Also
    --------
    segment, plan_colors, describe, stylize, composite : The stages, one by one.

    References
    ----------
    .. [1] TexSketch, Algorithm 1 "Procedural Sketch Colorization Approach": §3.1
       segmentation, §3.2 colours, §3.3 descriptors, §3.4 stylization, §3.5 compositing.

    Examples
    --------
    >>> from texsketch import load_sketch, samples
    >>> sketch = load_sketch(samples.load("house"), max_side=96)
    >>> r = colorize(sketch, style="cel", seed=3)
    >>> r.image.shape, r.image.dtype, len(r.regions), r.style.name
    ((96, 96, 3), dtype('uint8'), 4, 'cel')
    >>> again = colorize(sketch, style="cel", seed=3, regions=r.regions)
    >>> bool((again.image == r.image).all())
    True
    >>> colorize(sketch, ring_radius=-1)
    Traceback (most recent call last):
    ...
    texsketch.errors.InputError: ring_radius: must be in [1, 32], got -1
    >>> colorize(sketch, ring_raduis=6)
    Traceback (most recent call last):
    ...
    texsketch.errors.InputError: colorize: unknown parameter 'ring_raduis'
    """
    check_choice(renderer, "renderer", RENDERERS)
    seed = check_seed(seed)
    if renderer == "blender":
        blender_command()  # no Blender: one line saying how to get it, before any work
    seg_kw, desc_kw, sty_kw, col_kw = _split_overrides(overrides)
    st = load_style(style, **sty_kw)
    img = load_sketch(sketch)
    # the whole run's peak (every stage's output is kept in the Result), before any stage
    check_memory("colorize", img.shape,
                 name=str(sketch) if isinstance(sketch, str | os.PathLike) else None,
                 extra_bytes=texture_bytes(st, img.shape))
    named = input_id is not None or isinstance(sketch, str | Path)
    if input_id is None:
        input_id = input_key(sketch if isinstance(sketch, str | Path) else img)
    elif not isinstance(input_id, str):
        raise InputError(f"input_id: expected a string, got {input_id!r}")
    # one user seed → this input's seed → independent stage seeds
    input_seed = derive_seed(seed, input_id) if per_input_seed else seed
    s_color, s_light, s_shader = split_seed(input_seed, 3)
    t = {}
    t0 = time.perf_counter()
    if regions is None:
        regions = segment(img, method=segmenter, **seg_kw)
    elif regions.shape != img.shape:
        raise InputError(f"regions: shape {regions.shape} does not match the sketch {img.shape}")
    t["segment"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    if plan is None:
        ckw = plan_options(colors)
        ckw.update(col_kw)
        ckw, hint = resolve_category(ckw, input_id if named else None)
        plan = note_category_hint(plan_colors(img, regions, seed=s_color, **ckw), hint)
    t["colors"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    if fields is None:
        # the style fixes the fields it is shaded from (shadow proxy, holes, ...);
        # describe() keywords given by name win
        fields = describe(regions, st.describe, seed=s_light, **desc_kw)
    t["describe"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    if renderer == "blender":
        name = str(sketch) if isinstance(sketch, str | os.PathLike) else "sketch"
        layers = render_layers(regions, plan, fields, st, seed=s_shader, name=name)
    else:
        layers = stylize(regions, plan, fields, st, seed=s_shader)
    t["stylize"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    image = composite(img, layers.labels, layers.rgb, mask_sigma=st.mask_sigma,
                      boundary_strength=st.boundary_strength, line_blend=st.line_blend)
    t["composite"] = time.perf_counter() - t0
    t["total"] = sum(t.values())
    provenance = {
        "texsketch": __version__,
        "numpy": np.__version__,
        "python": platform.python_version(),
        "seed": int(seed),
        "input_id": input_id,
        "input_seed": int(input_seed),
        "stage_seeds": {"colors": s_color, "light": s_light, "shader": s_shader},
        "segmenter": segmenter,
        "renderer": renderer,
        "segment": dict(regions.params),
        "colors": plan.method,
        "describe": dict(getattr(fields, "params", {})),
        "light_angle": float(fields.light_angle),
        "style": st.params,
    }
    return Result(image=image, sketch=img, regions=regions, plan=plan, fields=fields,
                  layers=layers, style=st, seed=int(seed), timings=t, provenance=provenance)
