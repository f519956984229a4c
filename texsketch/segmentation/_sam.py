"""§3.1 with Segment Anything: automatic mask generation on user-supplied ONNX exports.

"The preprocessed grayscale sketch is subsequently converted into a three-channel RGB image and
passed to the Segment Anything Model (SAM) operating in automatic mask generation mode."

:func:`segment_sam` is the ``"sam"`` back end of
:func:`texsketch.segmentation.segment`: it runs SAM's automatic mask generator
(:mod:`._sam_amg`) through onnxruntime (:mod:`._sam_models`)
and resolves the overlapping masks into one label map — larger masks first, smaller ones on
top — so the shared area/border filters and smoothing (``finalize_labels``) and every later
stage see a partition. Masks of the page around the drawing are kept here; they touch the image
border and the border filter removes them. How to export the models: ``docs/sam.md``.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, cast

import numpy as np

from ..errors import InputError
from ._sam_amg import PRESETS, SamConfig, SamMask, SamMasks, build_point_grid, generate_masks
from ._sam_models import ModelSource, SamModels, encoder_input, load_sam_models

__all__ = [
    "segment_sam",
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


def resolve_overlaps(masks: SamMasks | Sequence[SamMask] | Sequence[np.ndarray],
                     shape: tuple[int, int] | None = None) -> np.ndarray:
    """Paint masks into one label map: larger first, smaller on top.

    Masks are sorted by decreasing area (stable: equal areas keep their order) and painted
    with labels 1, 2, ... in that order, so every pixel takes the label of the smallest mask
    covering it (ties: the later one in the input). A mask hidden entirely by smaller ones
    leaves no pixel.

    Parameters
    ----------
    masks : SamMasks, sequence of SamMask, or sequence of (H, W) bool arrays
        The masks, in any order.
    shape : (H, W), optional
        Needed only for an empty sequence of arrays/records.

    Returns
    -------
    (H, W) ndarray of int32
        0 where no mask covers the pixel.

    Raises
    ------
    InputError
        Masks of different shapes, or an empty sequence without ``shape``.

    Examples
    --------
    >>> a = np.zeros((3, 4), bool); a[:, :3] = True
    >>> b = np.zeros((3, 4), bool); b[1, 1:] = True
    >>> resolve_overlaps([b, a])
    array([[1, 1, 1, 0],
           [1, 2, 2, 2],
           [1, 1, 1, 0]], dtype=int32)
    """
    if isinstance(masks, SamMasks):
        shape, masks = masks.image_shape, masks.masks
    items = list(masks)
    if not items:
        if shape is None:
            raise InputError("shape: needed to paint an empty list of masks")
        return np.zeros(shape, np.int32)
    if isinstance(items[0], SamMask):  # records: painted through their boxes
        records = cast("list[SamMask]", items)
        out = np.zeros(records[0].image_shape, np.int32)
        order = np.argsort(-np.asarray([m.area for m in records]), kind="stable")
        for label, i in enumerate(order, start=1):
            y0, x0, y1, x1 = records[i].bbox
            out[y0:y1, x0:x1][records[i].cropped] = label
        return out
    arrays = [np.asarray(m, bool) for m in items]
    if any(m.shape != arrays[0].shape for m in arrays):
        raise InputError("masks: all masks must have the same shape")
    painted = np.zeros(arrays[0].shape, np.int32)
    order = np.argsort(-np.asarray([int(np.count_nonzero(m)) for m in arrays]), kind="stable")
    for label, i in enumerate(order, start=1):
        painted[arrays[i]] = label
    return painted


def segment_sam(
    image: np.ndarray,
    *,
    encoder: ModelSource | SamModels | None = None,
    decoder: ModelSource | None = None,
    preset: str = "sam",
    threads: int | None = None,
    **settings: Any,
) -> np.ndarray:
    """Candidate regions of a sketch from SAM's automatic mask generator.

    The ``"sam"`` back end of :func:`~texsketch.segmentation.segment`:
    ``segment(sketch, method="sam", **options)`` preprocesses the sketch, calls this
    function with ``options`` and filters and smooths its candidates.

    Parameters
    ----------
    image : (H, W) or (H, W, 3) ndarray
        The preprocessed sketch, float in [0, 1] (1 = paper white) or uint8; grayscale is
        replicated into three RGB channels.
    encoder : path, bytes, onnx.ModelProto, onnxruntime.InferenceSession or SamModels
        The exported SAM / MobileSAM image encoder (required; see ``docs/sam.md``), or a
        :class:`SamModels` pair, in which case ``decoder`` may be omitted.
    decoder : path, bytes, onnx.ModelProto or onnxruntime.InferenceSession
        The exported mask decoder.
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
        Missing onnxruntime (``pip install 'texsketch[sam]'``), missing or invalid models,
        unknown preset or setting, or a setting out of range.

    References
    ----------
    .. [1] TexSketch, §3.1 "Sketch Segmentation": the sketch "converted into a
       three-channel RGB image and passed to the Segment Anything Model (SAM) operating
       in automatic mask generation mode".

    Examples
    --------
    On the tiny stand-in models of :mod:`texsketch.testing`, a prompt on region A and one
    on region E of the test scene (region B, inside A, is not prompted):

    >>> from texsketch.testing import make_decoder, make_encoder, scene
    >>> sc = scene()
    >>> models = load_sam_models(make_encoder(), make_decoder(sc.shades))
    >>> labels = segment_sam(sc.gray, encoder=models, points_per_side=None,
    ...                           point_grids=[[(0.2, 0.2), (0.2, 0.85)]])
    >>> [(int(i), int(n)) for i, n in zip(*np.unique(labels, return_counts=True))]
    [(0, 555592), (1, 193980), (2, 36860)]
    >>> segment_sam(sc.gray)
    Traceback (most recent call last):
    ...
    texsketch.errors.InputError: encoder: the 'sam' segmenter needs exported ONNX models: \
pass encoder=E.onnx and decoder=D.onnx (CLI: --sam-encoder/--sam-decoder); see docs/sam.md
    """
    config = SamConfig.from_preset(preset, **settings)
    if isinstance(encoder, SamModels) and decoder is None:
        models = encoder
    else:
        models = load_sam_models(encoder, decoder, threads=threads)
    result = generate_masks(image, models, config)
    return resolve_overlaps(result)
