"""§3.1 with Segment Anything: automatic mask generation on user-supplied ONNX exports.

"The preprocessed grayscale sketch is subsequently converted into a three-channel RGB image and
passed to the Segment Anything Model (SAM) operating in automatic mask generation mode."

:func:`candidate_labels` is the ``"sam"`` back end of
:func:`texsketch.segmentation.segment`: it runs SAM's automatic mask generator
(:mod:`._sam_amg`) through onnxruntime (:mod:`._sam_models`)
and resolves the overlapping masks into one label map — larger masks first, smaller ones on
top — so the shared area/border filters and smoothing (``finalize_labels``) and every later
stage see a partition. Masks of the page around the drawing are kept here; they touch the image
border and the border filter removes them. How to export the models: ``docs/sam.md``.
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError
from ._sam_amg import PRESETS, SamConfig, SamMask, SamMasks, build_point_grid, generate_masks
from ._sam_models import SamModels, encoder_input, load_sam_models

__all__ = [
    "candidate_labels",
    "resolve_overlaps",
    "generate_masks",
    "load_sam_models",
    "SamConfig",
    "SamModels",
    "SamMask",
    "SamMasks",
    "PRESETS",
    "build_point_grid",
    "encoder_input",
]


def resolve_overlaps(masks, shape: tuple[int, int] | None = None) -> np.ndarray:
    """Paint masks into one label map: larger first, smaller on top.

    Masks are sorted by decreasing area (stable: equal areas keep their order) and painted
    with labels 1, 2, ... in that order, so every pixel takes the label of the smallest mask
    covering it (ties: the later one in the input). A mask hidden entirely by smaller ones
    leaves no pixel.

    Parameters
    ----------
    masks : SamMasks, sequence of SamMask, or sequence of (H, W) bool arrays
    shape : (H, W), optional
        Needed only for an empty sequence of arrays/records.

    Returns
    -------
    (H, W) ndarray of int32
        0 where no mask covers the pixel.

    >>> a = np.zeros((3, 4), bool); a[:, :3] = True
    >>> b = np.zeros((3, 4), bool); b[1, 1:] = True
    >>> resolve_overlaps([b, a])
    array([[1, 1, 1, 0],
           [1, 2, 2, 2],
           [1, 1, 1, 0]], dtype=int32)
    """
    if isinstance(masks, SamMasks):
        shape, masks = masks.image_shape, masks.masks
    masks = list(masks)
    if not masks:
        if shape is None:
            raise InputError("shape: needed to paint an empty list of masks")
        return np.zeros(shape, np.int32)
    records = isinstance(masks[0], SamMask)
    if records:
        shape = masks[0].image_shape
        areas = [m.area for m in masks]
    else:
        masks = [np.asarray(m, bool) for m in masks]
        shape = masks[0].shape
        if any(m.shape != shape for m in masks):
            raise InputError("masks: all masks must have the same shape")
        areas = [int(np.count_nonzero(m)) for m in masks]
    out = np.zeros(shape, np.int32)
    order = np.argsort(-np.asarray(areas), kind="stable")
    for label, i in enumerate(order, start=1):
        m = masks[i]
        if records:
            y0, x0, y1, x1 = m.bbox
            out[y0:y1, x0:x1][m.cropped] = label
        else:
            out[m] = label
    return out


def candidate_labels(
    image,
    *,
    encoder=None,
    decoder=None,
    preset: str = "sam",
    threads: int | None = None,
    **settings,
) -> np.ndarray:
    """Candidate regions of a sketch from SAM's automatic mask generator.

    Parameters
    ----------
    image : (H, W) or (H, W, 3) ndarray
        The preprocessed sketch, float in [0, 1] (1 = paper white) or uint8; grayscale is
        replicated into three RGB channels.
    encoder, decoder : path, bytes, onnx.ModelProto, onnxruntime.InferenceSession or SamModels
        Exported SAM / MobileSAM models (required; see ``docs/sam.md``). ``encoder`` may also
        be a :class:`SamModels` pair, in which case ``decoder`` may be omitted.
    preset : {"sam", "drawings"}
        Base settings: SAM's defaults, or the line-art preset (:data:`PRESETS`).
    threads : int, optional
        onnxruntime intra-op threads (default: all cores).
    **settings
        Any :class:`SamConfig` field, overriding the preset: ``points_per_side=32``,
        ``points_per_batch=64``, ``pred_iou_thresh=0.88``, ``stability_score_thresh=0.95``,
        ``stability_score_offset=1.0``, ``box_nms_thresh=0.7``, ``crop_n_layers=0``,
        ``crop_nms_thresh=0.7``, ``crop_overlap_ratio=512/1500``,
        ``crop_n_points_downscale_factor=1``, ``point_grids=None``,
        ``min_mask_region_area=0``, ``mask_close_radius=0``, ``mask_open_radius=0``,
        ``mask_threshold=0.0``.

    Returns
    -------
    (H, W) ndarray of int32
        Overlaps resolved by :func:`resolve_overlaps`; 0 = no mask.

    Raises
    ------
    InputError
        Missing onnxruntime (``pip install texsketch[sam]``), missing or invalid models,
        unknown preset or setting, or a setting out of range.
    """
    config = SamConfig.from_preset(preset, **settings)
    if isinstance(encoder, SamModels) and decoder is None:
        models = encoder
    else:
        models = load_sam_models(encoder, decoder, threads=threads)
    result = generate_masks(image, models, config)
    return resolve_overlaps(result)
