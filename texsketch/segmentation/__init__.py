"""§3.1 Sketch segmentation.

``segment(sketch, method=...)`` runs the paper's steps for every back end:
preprocess (contrast normalisation + bilateral filter) → candidate regions from the
back end → area and image-border filters → smoothing → :class:`Regions`.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable
from typing import Any

import numpy as np

from .._checks import check_choice, check_options, keyword_names, keyword_settings
from .._regions import Region, Regions
from ..io import SketchSource, load_sketch
from ..masks import smooth_labels
from ..memory import check_memory
from ._lineart import segment_lineart
from ._postprocess import finalize_labels
from ._preprocess import preprocess
from ._sam import segment_sam
from ._sam_amg import PRESETS as SAM_PRESETS
from ._sam_amg import SamConfig
from ._sam_models import SamModels, load_sam_models
from ._settings import LineartSettings, PreprocessSettings, SegmentSettings

__all__ = [
    "segment",
    "preprocess",
    "Regions",
    "Region",
    "segment_lineart",
    "segment_sam",
    "SEGMENTERS",
    "finalize_labels",
    "smooth_labels",
    "SegmentSettings",
    "LineartSettings",
    "PreprocessSettings",
    "SamConfig",
    "SAM_PRESETS",
    "SamModels",
    "load_sam_models",
]

#: Back ends: name -> the function returning a candidate label map. The SAM back end
#: imports onnxruntime only when it loads a model.
SEGMENTERS: dict[str, Callable[..., np.ndarray]] = {
    "lineart": segment_lineart,
    "sam": segment_sam,
}


@keyword_settings(SegmentSettings, others=True)
def segment(
    sketch: SketchSource,
    settings: SegmentSettings | None = None,
    *,
    method: str = "lineart",
    preprocess_options: dict[str, Any] | None = None,
    **options: Any,
) -> Regions:
    """Partition a sketch into closed regions (§3.1).

    The ``margin`` of white paper is added around the sketch before segmenting and
    removed after, so that clip art cropped tightly to its outline keeps its outer
    regions: the border filter (``drop_border``, the paper's border-adjacency filter:
    such regions are the page around the drawing) then removes only what touches the
    page edge through paper.

    Parameters
    ----------
    sketch : (H, W) array_like or path
        Grayscale sketch in [0, 1], 1 = paper white (anything :func:`texsketch.io.load_sketch`
        accepts).
    settings : SegmentSettings, optional
        The filters, smoothing and margin at once (default: the defaults); the keywords
        below change single ones (``segment(sketch, settings, min_area=100)``).
    method : {"lineart", "sam"}
        ``"lineart"`` (default, offline): trapped-ball filling + flood fill.
        ``"sam"``: Segment Anything automatic mask generation on user-supplied ONNX models.
    preprocess_options : dict, optional
        Keyword arguments for :func:`preprocess` (:class:`PreprocessSettings`).
    **options
        Back-end options: the keyword parameters of :func:`segment_lineart` or
        :func:`segment_sam` (SAM's models and :class:`SamConfig` fields).

    Returns
    -------
    Regions
        Possibly empty (with a :class:`UserWarning`) when the sketch has no closed region.

    Raises
    ------
    InputError
        An unknown method or option, a setting out of range, an unreadable sketch, or an
        image too large for the memory budget; before any work is done.

    See Also
    --------
    preprocess : The first step.
    segment_lineart, segment_sam : The back ends' candidate regions.
    finalize_labels : The area and border filters and the smoothing.

    References
    ----------
    .. [1] TexSketch, §3.1 "Sketch Segmentation": preprocessing, SAM's automatic mask
       generation, candidate masks filtered by pixel area and image-border adjacency, then
       smoothed.

    Examples
    --------
    A 48-pixel sketch of a ring: the inside is a region, the page around it touches the
    border and is dropped.

    >>> yy, xx = np.mgrid[:48, :48]
    >>> ring = np.where(np.abs(np.hypot(yy - 24, xx - 24) - 14) < 1.5, 0.0, 1.0)
    >>> regions = segment(ring)
    >>> [(r.id, r.area, r.touches_border) for r in regions]
    [(1, 611, False)]
    >>> [r.area for r in segment(ring, SegmentSettings(drop_border=False), margin=0)]
    [1693, 611]
    >>> with warnings.catch_warnings(record=True) as caught:
    ...     warnings.simplefilter("always")
    ...     len(segment(ring, min_area=1000))
    0
    >>> str(caught[0].message)
    'segment: the sketch has no closed region'
    """
    check_choice(method, "method", SEGMENTERS, "segmenter")
    cfg, options = SegmentSettings.split_options(settings, options)
    margin = cfg.margin
    pre_options = dict(preprocess_options or {})
    check_options(pre_options, PreprocessSettings.names(), where="preprocess")
    backend = SEGMENTERS[method]
    if method == "lineart":
        LineartSettings.from_options(**options)  # checked before the work starts
    else:
        check_options(options, keyword_names(backend) + tuple(SamConfig.__dataclass_fields__),
                      where=f"the {method!r} segmenter")
    img = load_sketch(sketch)
    check_memory("segment", (img.shape[0] + 2 * margin, img.shape[1] + 2 * margin))
    pre = preprocess(img, **pre_options)
    pre = np.pad(pre, margin, mode="constant", constant_values=1.0)
    candidates = backend(pre, **options)
    labels = finalize_labels(candidates, min_area=cfg.min_area, drop_border=cfg.drop_border,
                             smooth_sigma=cfg.smooth_sigma)
    if margin:  # the margin is paper, so cropping it never removes a region
        labels = np.ascontiguousarray(labels[margin:-margin, margin:-margin])
    params = {
        "method": method,
        **cfg.params,
        "preprocess_options": dict(preprocess_options or {}),
        **{k: v for k, v in options.items() if isinstance(v, int | float | str | bool | None)},
    }
    regions = Regions.from_labels(labels, method=method, params=params)
    if len(regions) == 0:
        warnings.warn("segment: the sketch has no closed region", UserWarning, stacklevel=2)
    return regions


