"""``plan_colors``: one entry point for every §3.2 back end, and the CLI spec parser."""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import numpy as np

from .._checks import check_choice, check_options, keyword_names, keyword_settings
from ..errors import InputError
from ..memory import check_memory
from ..seeds import check_seed
from ._heuristic import plan_heuristic
from ._image import SketchSource, as_sketch
from ._plan import ColorPlan
from ._semantic import plan_semantic
from ._settings import PLANNER_NAMES, ColorSettings
from ._user import plan_palette, plan_user
from .vlm import plan_vlm

if TYPE_CHECKING:  # annotations only: the color stage needs no segmenter at run time
    from ..segmentation import Regions

__all__ = ["plan_colors", "parse_colors_option", "PLANNERS", "METHOD_OPTIONS",
           "DEFAULT_METHOD"]

#: Planner back ends: ``plan_colors``'s ``method`` name -> the back-end function.
PLANNERS: dict[str, Callable[..., ColorPlan]] = {
    "semantic": plan_semantic,
    "heuristic": plan_heuristic,
    "vlm": plan_vlm,
    "palette": plan_palette,
    "user": plan_user,
}
assert tuple(PLANNERS) == PLANNER_NAMES  # one list of planners (texsketch.color._settings)
#: The default planner (its one home: :class:`ColorSettings`).
DEFAULT_METHOD: str = ColorSettings.method

#: Arguments ``plan_colors`` passes itself (not user options).
_INTERNAL = ("seed", "exclude")
_HEURISTIC_OPTIONS = tuple(n for n in keyword_names(plan_heuristic) if n not in _INTERNAL)
#: Keyword options each back end accepts (besides ``seed``), read from the back ends'
#: signatures; those taking ``**heuristic_options`` also take the heuristic's.
METHOD_OPTIONS = {
    name: tuple(n for n in keyword_names(fn) if n not in _INTERNAL)
    + (_HEURISTIC_OPTIONS if name in ("semantic", "vlm", "user") else ())
    for name, fn in PLANNERS.items()
}


def _check_inputs(
    sketch: SketchSource | None, regions: Regions, *, need_sketch: bool
) -> np.ndarray | None:
    if not (hasattr(regions, "labels") and hasattr(regions, "adjacency")):
        raise InputError(f"regions: expected a texsketch Regions, got {type(regions).__name__}")
    if sketch is None:
        if need_sketch:
            raise InputError("sketch: the 'vlm' planner needs the sketch image, got None")
        return None
    img = as_sketch(sketch)
    if img.shape != tuple(regions.labels.shape):
        raise InputError(
            f"sketch: shape {img.shape} does not match the regions' label map "
            f"{tuple(regions.labels.shape)}"
        )
    return img


@keyword_settings(ColorSettings, others=True)
def plan_colors(
    sketch: SketchSource | None,
    regions: Regions,
    settings: ColorSettings | None = None,
    *,
    seed: int = 0,
    **options: Any,
) -> ColorPlan:
    """Choose a base color for every region (§3.2).

    Every planner colors the regions in processing order (largest first) and explains
    each choice (:class:`RegionColor`). The paper's planner is the vision-language model,
    conditioned on the sketch with the region highlighted and on the history of earlier
    choices, with the prompts of its Appendix A; the others run offline. The planners
    (``method``):

    - ``"semantic"`` (default, offline): the ``category``'s object and part colours
      from the knowledge base (``knowledge=`` merges a user file over it), matched to
      part roles inferred from the region tree and shapes, drawn by weight from the
      seed; contrast and lightness guarantees of ``"heuristic"``; what it knows nothing
      about is coloured by ``"heuristic"``.
    - ``"heuristic"`` (offline): harmonious palette per seed, adjacent regions
      contrasting (CIEDE2000), similar regions sharing, optional ``category`` hint.
    - ``"vlm"``: the paper's vision-language model over an OpenAI-compatible server
      (``base_url``, ``model``, ``api_key``, ``timeout``, ``cache_dir``, ...); regions the
      model fails on take the heuristic color with ``source="fallback"``.
    - ``"palette"``: a user palette (``palette=`` list or file) or the ``k`` dominant
      colors of a ``reference=`` image.
    - ``"user"``: explicit ``colors=`` per region id (dict or JSON file), or a
      ``scribble=`` color image.

    Parameters
    ----------
    sketch : (H, W) ndarray of float32, str, path-like or None
        The sketch in [0, 1], 1 = paper white (a path is loaded as a sketch). Only the
        ``"vlm"`` planner looks at it; the others accept None.
    regions : Regions
        The partition from :func:`texsketch.segmentation.segment`.
    settings : ColorSettings, optional
        The stage's settings (which planner; default: the defaults); the ``method``
        keyword below changes it (``plan_colors(sketch, regions, method="palette")``).
    seed : int
        Seed of every random choice; the same seed gives the same plan.
    **options
        Back-end options, listed in :data:`METHOD_OPTIONS`. An option of another back
        end is accepted when its value is None (so a pipeline can pass
        ``category=None`` whatever the method); any other option the chosen back end
        does not take raises :class:`InputError`. The back ends document them:
        :func:`plan_semantic`, :func:`plan_heuristic`, :func:`plan_vlm`,
        :func:`plan_palette` and :func:`plan_user`.

    Returns
    -------
    ColorPlan
        One :class:`RegionColor` per region, in processing order (largest first).

    Raises
    ------
    InputError
        One line naming the input: an unknown method or option, an option value out of
        its range, a sketch whose shape differs from the label map, no sketch for
        ``"vlm"``, an unreachable or rejecting VLM server.

    See Also
    --------
    format_plan : The plan as a table.
    ColorPlan.flat_image : The regions filled with their colors.

    References
    ----------
    .. [1] TexSketch, §3.2 "Semantic Color Assignment".
    .. [2] TexSketch, Appendix A "Prompts": the system and user prompts of the ``"vlm"``
       planner, verbatim (``texsketch/data/prompts/``).

    Examples
    --------
    >>> import numpy as np
    >>> from texsketch.segmentation import Regions
    >>> lab = np.zeros((8, 8), np.int32); lab[:, :4] = 1; lab[:, 4:] = 2
    >>> plan = plan_colors(None, Regions.from_labels(lab), seed=1)
    >>> [c.region_id for c in plan], plan[1].source  # no category: harmony fallback
    ([1, 2], 'heuristic')
    >>> plan = plan_colors(None, Regions.from_labels(lab), category="sun", seed=1)
    >>> plan[1].identified_object, plan[1].source
    ('sun body', 'semantic')
    >>> plan_colors(None, Regions.from_labels(lab), method="palette",
    ...             palette=["#e63946", "#457b9d"])[2].hex
    '#457b9d'
    >>> plan_colors(None, Regions.from_labels(lab), ColorSettings(method="palette"),
    ...             palette=["#e63946", "#457b9d"])[1].hex
    '#e63946'
    """
    if "method" in options:  # named as a planner, not as a setting
        check_choice(options["method"], "method", PLANNERS, "color planner")
    cfg, options = ColorSettings.split_options(settings, options)
    method = cfg.method
    # None means "not given": pipelines can pass e.g. category=None to every planner
    known = {n for names in METHOD_OPTIONS.values() for n in names}
    options = {
        k: v for k, v in options.items()
        if not (v is None and k in known and k not in METHOD_OPTIONS[method])
    }
    check_options(options, METHOD_OPTIONS[method], where=f"the {method!r} planner")
    seed = check_seed(seed)
    img = _check_inputs(sketch, regions, need_sketch=(method == "vlm"))
    check_memory("plan_colors", regions.shape, regions=len(regions))
    if method == "vlm":
        assert img is not None  # _check_inputs refused a missing sketch
        return plan_vlm(img, regions, seed=seed, **options)
    return PLANNERS[method](regions, seed=seed, **options)


#: ``--colors`` spec prefix → (method, keyword of the argument).
_SPECS = {
    "semantic": ("semantic", None),
    "heuristic": ("heuristic", None),
    "vlm": ("vlm", None),
    "palette": ("palette", "palette"),
    "reference": ("palette", "reference"),
    "user": ("user", "colors"),
    "scribble": ("user", "scribble"),
}


def parse_colors_option(spec: str) -> dict[str, str]:
    """Turn a CLI ``--colors`` spec into :func:`plan_colors` keyword arguments.

    Parameters
    ----------
    spec : str
        ``semantic | heuristic | vlm | palette:FILE | reference:IMAGE | user:FILE |
        scribble:IMAGE``;
        ``palette:`` also takes an inline comma-separated list
        (``palette:#e63946,#457b9d``).

    Returns
    -------
    dict
        ``method`` and, for the specs with an argument, the keyword it goes to
        (``palette``, ``reference``, ``colors`` or ``scribble``).

    Raises
    ------
    InputError
        An unknown planner, a missing argument or an argument where none is taken.

    Examples
    --------
    >>> parse_colors_option("heuristic")
    {'method': 'heuristic'}
    >>> parse_colors_option("reference:photo.jpg")
    {'method': 'palette', 'reference': 'photo.jpg'}
    >>> parse_colors_option("scribble:hints.png")
    {'method': 'user', 'scribble': 'hints.png'}
    """
    if not isinstance(spec, str) or not spec.strip():
        raise InputError(f"--colors: expected {_spec_help()}, got {spec!r}")
    head, sep, arg = spec.strip().partition(":")
    head = head.strip().lower()
    if head not in _SPECS:
        raise InputError(f"--colors: unknown planner {head!r} in {spec!r}; expected {_spec_help()}")
    method, key = _SPECS[head]
    if key is None:
        if sep:
            raise InputError(f"--colors: {head!r} takes no argument, got {spec!r}")
        return {"method": method}
    if not arg.strip():
        raise InputError(f"--colors: {head!r} needs an argument, e.g. '{head}:{_ARG[head]}'")
    return {"method": method, key: arg.strip()}


_ARG = {"palette": "FILE", "reference": "IMAGE", "user": "FILE", "scribble": "IMAGE"}


def _spec_help() -> str:
    return ("semantic, heuristic, vlm, palette:FILE, reference:IMAGE, user:FILE or "
            "scribble:IMAGE")
