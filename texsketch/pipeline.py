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
from ._checks import Settings, keyword_names, nested, read_only, setting
from .color import (
    AUTO,
    METHOD_OPTIONS,
    ColorPlan,
    ColorSettings,
    HeuristicSettings,
    PaletteSettings,
    SemanticSettings,
    VlmSettings,
    note_category_hint,
    parse_colors_option,
    plan_colors,
    resolve_category,
)
from .compositing import composite
from .errors import InputError
from .geometry import Fields, describe
from .io import SketchSource, load_sketch
from .memory import check_memory, texture_bytes
from .render import blender_command, render_layers
from .seeds import check_seed, derive_seed, input_key, split_seed
from .segmentation import (
    SEGMENTERS,
    LineartSettings,
    PreprocessSettings,
    Regions,
    SamConfig,
    SegmentSettings,
    segment,
    segment_sam,
)
from .styles import RENAMED, Style, StyleLike, load_style
from .stylization import Layers, stylize

__all__ = ["colorize", "Result", "RENDERERS", "STAGES", "PipelineSettings", "pipeline_options",
           "SEGMENT_INPUTS", "PLAN_INPUTS", "RENAMED_OPTIONS", "plan_options"]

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
        rgb = self.plan.flat_image(self.regions.labels)  # a new array: worked in place
        rgb *= self.sketch[..., None]
        rgb *= np.float32(255)
        np.rint(rgb, out=rgb)
        return np.clip(rgb, 0, 255, out=rgb).astype(np.uint8)


@dataclass(frozen=True)
class PipelineSettings(Settings):
    """Every setting of :func:`colorize`: its back ends and each stage's settings.

    Composed of the stages' own settings classes, so each setting keeps its one
    declaration (range, doc, paper reference) there. Change settings with
    :meth:`~texsketch.settings.Settings.replace` (or ``dataclasses.replace``), by field
    or by a stage setting's keyword name (:meth:`~texsketch.settings.Settings.flat_names`:
    ``min_area``, ``sigma``, ``stroke_length``, or qualified, ``segment_min_area``); a
    plain name two stages declare (``contrast``, ``gap``) sets both. A stage the run does
    not use (``sam`` with the line-art segmenter) is carried along unread.

    Examples
    --------
    >>> s = PipelineSettings().replace(min_area=10, stroke_length=30.0, sigma=20.0)
    >>> s.segment.min_area, s.style.stroke_length, s.style.describe.sigma, s.style.name
    (10, 30.0, 20.0, 'base')
    >>> PipelineSettings().replace(ring_radius=-1)
    Traceback (most recent call last):
    ...
    texsketch.errors.InputError: ring_radius: must be in [1, 32], got -1
    """

    where = "colorize"

    segmenter: str = setting("lineart", choices=tuple(SEGMENTERS), ref="§3.1",
                             doc="§3.1 back end: 'lineart' (offline trapped-ball filling) or "
                             "'sam' (Segment Anything on user-supplied ONNX models)")
    renderer: str = setting("numpy", choices=RENDERERS, ref="§3.4",
                            doc="stylization back end: 'numpy', the NumPy mirror, or "
                            "'blender', the OSL shader rendered by Cycles (make blender, or "
                            "TEXSKETCH_BLENDER=executable)")
    per_input_seed: bool = setting(True, doc="each input's seed is derive_seed(seed, "
                                   "input_id); false = the seed itself")
    preprocess: PreprocessSettings = nested(PreprocessSettings, "§3.1 preprocessing",
                                            ref="§3.1")
    segment: SegmentSettings = nested(SegmentSettings, "§3.1 filters and smoothing",
                                      ref="§3.1")
    lineart: LineartSettings = nested(LineartSettings, "the line-art segmenter")
    sam: SamConfig = nested(SamConfig, "SAM's automatic mask generator (preset 'sam')")
    planner: ColorSettings = nested(ColorSettings, "which §3.2 planner", ref="§3.2")
    semantic: SemanticSettings = nested(SemanticSettings, "the semantic planner")
    heuristic: HeuristicSettings = nested(
        HeuristicSettings, "the harmony planner (and the others' guarantees); category "
        "'auto' = from the input's name", default=lambda: HeuristicSettings(category=AUTO))
    vlm: VlmSettings = nested(VlmSettings, "the VLM planner", ref="§3.2")
    palette: PaletteSettings = nested(PaletteSettings, "the palette planner")
    style: Style = nested(Style, "the §3.3 fields (its [describe] table), §3.4 shader and "
                          "§3.5 compositing; the 'base' preset", default=lambda: load_style("base"))

    def segment_options(self) -> dict[str, Any]:
        """:func:`~texsketch.segmentation.segment`'s keyword options besides ``self.segment``.

        Returns
        -------
        dict
            The settings of the chosen back end that differ from their defaults, and
            ``preprocess_options``, the preprocessing's, when some do.
        """
        backend = self.lineart if self.segmenter == "lineart" else self.sam
        pre = self.preprocess.non_defaults()
        return {**({"preprocess_options": pre} if pre else {}), **backend.non_defaults()}

    def plan_options(self) -> dict[str, Any]:
        """:func:`~texsketch.color.plan_colors`'s method and keyword settings for this run.

        Returns
        -------
        dict
            ``method`` and the settings of that planner (and of the harmony planner,
            for the planners that take its) that differ from their defaults; the
            ``category`` always (``"auto"``: from the input's name, resolved per input).
        """
        method = self.planner.method
        out: dict[str, Any] = {"method": method}
        if set(HeuristicSettings.names()) <= set(METHOD_OPTIONS[method]):
            out |= self.heuristic.non_defaults() | {"category": self.heuristic.category}
        own = {"semantic": self.semantic, "vlm": self.vlm, "palette": self.palette}.get(method)
        return out | (own.non_defaults() if own is not None else {})


#: ``colorize`` keywords that were renamed (issue #20: one name per setting), old -> new;
#: an old one is a one-line error naming the new one.
RENAMED_OPTIONS = {"describe_method": "nearest",
                   "preprocess_options": "preprocess_<name> (e.g. preprocess_sigma_color)"}

#: What the back ends take besides their settings (model files, a server, a palette),
#: read from their signatures: ``colorize`` passes these on by name.
SEGMENT_INPUTS = tuple(n for n in keyword_names(segment_sam)
                       if n not in PipelineSettings.flat_names())
PLAN_INPUTS = tuple(dict.fromkeys(n for names in METHOD_OPTIONS.values() for n in names
                                  if n not in PipelineSettings.flat_names()))


def pipeline_options(
    settings: PipelineSettings | None = None,
    *,
    style: StyleLike | None = None,
    colors: str | Mapping[str, Any] | None = None,
    **options: Any,
) -> tuple[PipelineSettings, dict[str, Any], dict[str, Any]]:
    """``colorize``'s settings and the back ends' inputs from its arguments.

    Parameters
    ----------
    settings : PipelineSettings, optional
        Where to start (default: the defaults).
    style : str, path, Style or dict, optional
        Replaces ``settings.style`` (:func:`~texsketch.styles.load_style`).
    colors : str or dict, optional
        ``colorize(colors=...)``: a planner, a CLI spec or ``plan_colors`` keywords.
    **options
        Settings by keyword name (:meth:`PipelineSettings.flat_names`), or back-end
        inputs (:data:`SEGMENT_INPUTS`, :data:`PLAN_INPUTS`).

    Returns
    -------
    settings : PipelineSettings
        With the settings among ``options`` changed (validated).
    segment_inputs, plan_inputs : dict
        The back ends' inputs, by name.

    Raises
    ------
    InputError
        An unknown or renamed name, or an invalid value.

    Examples
    --------
    >>> s, seg, col = pipeline_options(open_width=9.0, span_radius=0, tones=3,
    ...                                encoder="enc.onnx", base_url="http://h/v1")
    >>> s.lineart.open_width, s.style.describe.span_radius, s.heuristic.tones, seg, col
    (9.0, 0.0, 3, {'encoder': 'enc.onnx'}, {'base_url': 'http://h/v1'})
    >>> pipeline_options(color_tones=3)
    Traceback (most recent call last):
    ...
    texsketch.errors.InputError: colorize: 'color_tones' is now 'tones'
    """
    if colors is not None:
        spec = plan_options(colors)
        options = {k: v for k, v in spec.items() if k != "method"} | options
        if "method" in spec:
            options["planner_method"] = spec["method"]
    if style is not None:
        options["style"] = load_style(style)
    flat = PipelineSettings.flat_names()
    seg = {k: options.pop(k) for k in SEGMENT_INPUTS if k in options}
    col = {k: options.pop(k) for k in PLAN_INPUTS if k in options}
    old = {k: v for k, v in options.items() if k in RENAMED or k in RENAMED_OPTIONS
           or (k.startswith("color_") and k.removeprefix("color_") in flat)}
    for k in old:
        if k in RENAMED:  # the style's old keys: its own message, naming the [describe] key
            load_style(Style(), **{k: old[k]})
        new = RENAMED_OPTIONS.get(k, k.removeprefix("color_"))
        raise InputError(f"colorize: {k!r} is now {new!r}")
    unknown = sorted(k for k in options if k not in flat and k not in PipelineSettings.names())
    if unknown:
        raise InputError(f"colorize: unknown parameter {unknown[0]!r}")
    return PipelineSettings.from_options(settings, **options), seg, col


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
    settings: PipelineSettings | None = None,
    *,
    style: StyleLike | None = None,
    seed: int = 0,
    colors: str | Mapping[str, Any] | None = None,
    regions: Regions | None = None,
    plan: ColorPlan | None = None,
    fields: Fields | None = None,
    input_id: str | None = None,
    **options: Any,
) -> Result:
    """Colorize a line sketch: §3.1 segment → §3.2 colours → §3.3 fields → §3.4 shader → §3.5.

    Parameters
    ----------
    sketch : path or array_like
        Anything :func:`texsketch.io.load_sketch` accepts.
    settings : PipelineSettings, optional
        Every setting of the run (default: the defaults, the ``base`` style).
    style : str, path, Style or dict, optional
        A preset (``base``, ``cel``, ``watercolor``, ...), a TOML file, a :class:`Style`
        or a dict of its parameters (:func:`texsketch.styles.load_style`); replaces
        ``settings.style``.
    seed : int
        One seed for everything random: colours, light direction, primitives, noise.
        Same seed → byte-identical image. Each input gets its own seed
        ``derive_seed(seed, input_id)`` (:mod:`texsketch.seeds`), so one seed over a folder
        gives every sketch its own palette and light; the provenance records it.
    colors : str or dict, optional
        A ``plan_colors`` method (``"semantic"``, the default, ``"heuristic"``, ``"vlm"``,
        ``"palette"``, ``"user"``; sets ``settings.planner.method``), a CLI spec such as
        ``"palette:colors.txt"``, or a dict of ``plan_colors`` keyword arguments (the
        method, the planner's inputs such as ``palette``, and settings).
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
    **options
        Settings of :class:`PipelineSettings` by keyword name (generated from the
        declarations, :meth:`~texsketch.settings.Settings.flat_names`;
        ``docs/settings.md``): the back ends (``segmenter``, ``renderer`` = ``"numpy"`` or
        ``"blender"``, the OSL shader in Blender, ``per_input_seed``), segmentation
        (``min_area``, ``radii``, ...), colours (``category``, ``contrast``, ...),
        descriptors (``sigma``, ``gamma``, ``light_angle``, ``ring_radius``, ...) or style
        (``stroke_length``, ...); and the back ends' inputs (:data:`SEGMENT_INPUTS`:
        SAM's ``encoder``, ``decoder``, ...; :data:`PLAN_INPUTS`: ``palette``,
        ``base_url``, ...).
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
    >>> settings = PipelineSettings().replace(style=load_style("cel"), min_area=100)
    >>> bool((colorize(sketch, settings, seed=3).image
    ...       == colorize(sketch, style="cel", min_area=100, seed=3).image).all())
    True
    >>> colorize(sketch, ring_raduis=6)
    Traceback (most recent call last):
    ...
    texsketch.errors.InputError: colorize: unknown parameter 'ring_raduis'
    """
    seed = check_seed(seed)
    cfg, seg_inputs, plan_inputs = pipeline_options(settings, style=style, colors=colors,
                                                    **options)
    if cfg.renderer == "blender":
        blender_command()  # no Blender: one line saying how to get it, before any work
    st = cfg.style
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
    input_seed = derive_seed(seed, input_id) if cfg.per_input_seed else seed
    s_color, s_light, s_shader = split_seed(input_seed, 3)
    t = {}
    t0 = time.perf_counter()
    if regions is None:
        regions = segment(img, cfg.segment, method=cfg.segmenter, **cfg.segment_options(),
                          **seg_inputs)
    elif regions.shape != img.shape:
        raise InputError(f"regions: shape {regions.shape} does not match the sketch {img.shape}")
    t["segment"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    if plan is None:
        ckw, hint = resolve_category(cfg.plan_options() | plan_inputs,
                                     input_id if named else None)
        del ckw["method"]  # cfg.planner's
        plan = note_category_hint(plan_colors(img, regions, cfg.planner, seed=s_color, **ckw),
                                  hint)
    t["colors"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    if fields is None:
        # the style fixes the fields it is shaded from (shadow proxy, holes, ...)
        fields = describe(regions, st.describe, seed=s_light)
    t["describe"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    if cfg.renderer == "blender":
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
        "segmenter": cfg.segmenter,
        "renderer": cfg.renderer,
        "segment": dict(regions.params),
        "colors": plan.method,
        "describe": dict(getattr(fields, "params", {})),
        "light_angle": float(fields.light_angle),
        "style": st.params,
    }
    return Result(image=image, sketch=img, regions=regions, plan=plan, fields=fields,
                  layers=layers, style=st, seed=int(seed), timings=t, provenance=provenance)

