"""Segment Anything's automatic mask generator in NumPy + OpenCV (no torch).

The stages follow segment-anything's ``SamAutomaticMaskGenerator`` one to one, each filter
named after the setting that controls it:

1. crop boxes (``crop_n_layers``, ``crop_overlap_ratio``) and a point grid per crop layer
   (``points_per_side``, ``crop_n_points_downscale_factor`` or explicit ``point_grids``);
2. per crop: one image embedding, then the grid in batches of ``points_per_batch`` single-point
   prompts, multimask output (the single-mask token is dropped);
3. ``pred_iou_thresh``: keep masks whose predicted IoU is strictly greater;
4. ``stability_score_thresh``: keep masks whose stability score — area of logits above
   ``mask_threshold + stability_score_offset`` over area above
   ``mask_threshold - stability_score_offset`` — is at least the threshold;
5. binarise at ``mask_threshold``;
6. drop masks whose box touches a crop edge that is not an image edge (within 20 px);
7. ``box_nms_thresh``: greedy box NMS within the crop, scored by predicted IoU; then, not in
   SAM, an optional disc close and open of each surviving mask (``mask_close_radius``,
   ``mask_open_radius``; the ``drawings`` preset) — after NMS, so only survivors pay for it
   (a close or open never moves a box side outwards);
8. ``crop_nms_thresh``: box NMS across crops, preferring masks from smaller crops;
9. ``min_mask_region_area``: fill holes and remove islands smaller than this, then NMS again
   preferring masks the clean-up did not change.

Boxes are XYXY with inclusive maxima and box IoU is computed from them exactly as
``torchvision.ops.nms`` does; ties in NMS scores keep the earlier mask (stable order).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, fields, replace
from typing import Any

import cv2
import numpy as np

from .._checks import Settings, setting
from ..errors import InputError
from ._sam_models import IMG_SIZE, LOW_RES, SamModels, resized_shape

__all__ = ["SamConfig", "PRESETS", "MAX_POINTS_PER_SIDE", "MAX_CROP_LAYERS", "SamMask", "SamMasks",
           "generate_masks", "build_point_grid"]


#: Largest point grid side: the grid has side² prompts per crop (SAM's default is 32).
MAX_POINTS_PER_SIDE = 256
#: Most extra crop layers: layer i has (2**i)² crops, each one image embedding.
MAX_CROP_LAYERS = 4


@dataclass(frozen=True)
class SamConfig(Settings):
    """Settings of the automatic mask generator; defaults are SAM's (tuned for ViT-H).

    Each numeric setting has a finite valid range (large grids and many crop layers cost
    one prompt per point and one image embedding per crop), checked with the other
    stages' settings (:mod:`texsketch.settings`); :meth:`from_preset` starts from a preset.
    """

    where = "the SAM mask generator"

    points_per_side: int | None = setting(
        32, 1, MAX_POINTS_PER_SIDE,
        "the grid has points_per_side² points over the image (per crop layer, see "
        "crop_n_points_downscale_factor); None requires point_grids", integer=True,
        optional=True)
    points_per_batch: int = setting(
        64, 1, 4096, "prompts processed together (one decoder call when the decoder's batch "
        "axis is dynamic)", integer=True)
    pred_iou_thresh: float = setting(
        0.88, 0.0, 1.0, "keep masks whose predicted IoU is > this; 0 disables the filter")
    stability_score_thresh: float = setting(
        0.95, 0.0, 1.0, "keep masks whose stability score is ≥ this; 0 disables the filter")
    stability_score_offset: float = setting(
        1.0, 0.0, 64.0, "shift of the logit cutoff for the stability score")
    box_nms_thresh: float = setting(
        0.7, 0.0, 1.0, "box IoU above which a lower-scored mask of the same crop is a duplicate")
    crop_n_layers: int = setting(
        0, 0, MAX_CROP_LAYERS, "extra crop layers; layer i has (2**i)**2 crops", integer=True)
    crop_nms_thresh: float = setting(
        0.7, 0.0, 1.0, "box IoU for removing duplicates between crops")
    crop_overlap_ratio: float = setting(
        512 / 1500, 0.0, 0.99,
        "overlap of the first layer's crops as a fraction of the shorter image side")
    crop_n_points_downscale_factor: int = setting(
        1, 1, 16, "points per side in layer i are points_per_side / factor**i", integer=True)
    point_grids: tuple | None = setting(
        None, doc="explicit (x, y) grids in [0, 1], one (N, 2) array per crop layer; "
        "exclusive with points_per_side", optional=True)
    min_mask_region_area: int = setting(
        0, 0, 1 << 24, "if > 0, holes and islands smaller than this many pixels are removed "
        "from every mask", integer=True)
    mask_close_radius: int = setting(
        0, 0, 64, "radius (px) of a disc closing of every binarised mask; 0 = off (SAM does "
        "none; the drawings preset does)", integer=True)
    mask_open_radius: int = setting(
        0, 0, 64, "radius (px) of a disc opening after the closing; 0 = off", integer=True)
    mask_threshold: float = setting(0.0, -64.0, 64.0, "logit cutoff of a mask (SAM: 0)")

    def __post_init__(self) -> None:
        """Check every setting's range, then the settings that depend on each other."""
        super().__post_init__()
        if (self.points_per_side is None) == (self.point_grids is None):
            raise InputError("points_per_side: give exactly one of points_per_side and point_grids")
        if self.point_grids is not None:
            grids = []
            for g in self.point_grids:
                a = np.asarray(g, np.float64)
                if a.ndim != 2 or a.shape[1] != 2 or not np.all((a >= 0) & (a <= 1)):
                    raise InputError(
                        "point_grids: each grid must be an (N, 2) array of (x, y) in [0, 1]"
                    )
                grids.append(tuple(map(tuple, a.tolist())))
            if len(grids) != self.crop_n_layers + 1:
                raise InputError(
                    f"point_grids: need one grid per crop layer ({self.crop_n_layers + 1}), "
                    f"got {len(grids)}"
                )
            object.__setattr__(self, "point_grids", tuple(grids))
        elif self.points_per_side // self.crop_n_points_downscale_factor**self.crop_n_layers < 1:
            raise InputError(
                "crop_n_points_downscale_factor: leaves no grid point in the last crop layer"
            )

    @classmethod
    def from_preset(cls, preset: str = "sam", **settings: Any) -> SamConfig:
        """The named preset (see :data:`PRESETS`) with ``settings`` overriding it.

        Parameters
        ----------
        preset : {"sam", "drawings"}
            A key of :data:`PRESETS`.
        **settings
            Fields of :class:`SamConfig`, by name.

        Returns
        -------
        SamConfig
            The validated settings.

        Raises
        ------
        InputError
            An unknown preset or setting, or a setting out of range.

        Examples
        --------
        >>> SamConfig.from_preset("drawings", points_per_side=16).pred_iou_thresh
        0.8
        """
        if preset not in PRESETS:
            raise InputError(f"preset: unknown SAM preset {preset!r}; valid: {', '.join(PRESETS)}")
        names = {f.name for f in fields(cls)}
        unknown = sorted(set(settings) - names)
        if unknown:
            raise InputError(
                f"{unknown[0]}: unknown SAM setting; valid: {', '.join(sorted(names))}"
            )
        return cls(**{**PRESETS[preset], **settings})

    def grids(self) -> list[np.ndarray]:
        """The point grid of every crop layer.

        Returns
        -------
        list of (N, 2) ndarray of float64
            ``crop_n_layers + 1`` grids of (x, y) in [0, 1]: :attr:`point_grids`, or
            :func:`build_point_grid` of ``points_per_side / crop_n_points_downscale_factor**i``.

        Examples
        --------
        >>> [len(g) for g in SamConfig(points_per_side=8, crop_n_layers=1,
        ...                            crop_n_points_downscale_factor=2).grids()]
        [64, 16]
        """
        if self.point_grids is not None:
            return [np.asarray(g, np.float64).reshape(-1, 2) for g in self.point_grids]
        return [
            build_point_grid(int(self.points_per_side / self.crop_n_points_downscale_factor**i))
            for i in range(self.crop_n_layers + 1)
        ]


#: Named settings. ``"sam"``: SAM's own defaults. ``"drawings"``: for line art, where SAM
#: under-covers regions bounded by thin strokes: lower IoU and stability thresholds (the
#: direction of SAM's own "more masks" example, 0.86/0.92, taken further), removal of holes
#: and islands under 100 px (as in that example), and a close (r = 2) then open (r = 1) of every
#: mask to bridge stroke-wide gaps and cut one-pixel leaks along lines.
PRESETS: dict[str, dict] = {
    "sam": {},
    "drawings": {
        "pred_iou_thresh": 0.80,
        "stability_score_thresh": 0.85,
        "min_mask_region_area": 100,
        "mask_close_radius": 2,
        "mask_open_radius": 1,
    },
}


def build_point_grid(n_per_side: int) -> np.ndarray:
    """SAM's prompt grid: (x, y) points at the cell centres of [0, 1]², rows of constant y.

    Parameters
    ----------
    n_per_side : int
        Points per side.

    Returns
    -------
    (n_per_side**2, 2) ndarray of float64
        The points, row by row.

    Examples
    --------
    >>> build_point_grid(2)
    array([[0.25, 0.25],
           [0.75, 0.25],
           [0.25, 0.75],
           [0.75, 0.75]])
    """
    offset = 1 / (2 * n_per_side)
    side = np.linspace(offset, 1 - offset, n_per_side)
    xs, ys = np.meshgrid(side, side)
    return np.stack([xs.ravel(), ys.ravel()], axis=-1)


def crop_boxes(
    shape: tuple[int, int], n_layers: int, overlap_ratio: float
) -> tuple[list[tuple[int, int, int, int]], list[int]]:
    """SAM's crop boxes (x0, y0, x1, y1), half-open, and their layer index.

    >>> boxes, layers = crop_boxes((100, 200), 1, 0.2)
    >>> boxes[:3]
    [(0, 0, 200, 100), (0, 0, 110, 60), (0, 40, 110, 100)]
    >>> boxes[3:], layers
    ([(90, 0, 200, 60), (90, 40, 200, 100)], [0, 1, 1, 1, 1])
    """
    h, w = shape
    boxes, layers = [(0, 0, w, h)], [0]
    short = min(h, w)
    for i in range(n_layers):
        n = 2 ** (i + 1)
        overlap = int(overlap_ratio * short * (2 / n))
        cw = int(math.ceil((overlap * (n - 1) + w) / n))
        ch = int(math.ceil((overlap * (n - 1) + h) / n))
        x0s = [int((cw - overlap) * k) for k in range(n)]
        y0s = [int((ch - overlap) * k) for k in range(n)]
        for x0 in x0s:
            for y0 in y0s:
                boxes.append((x0, y0, min(x0 + cw, w), min(y0 + ch, h)))
                layers.append(i + 1)
    return boxes, layers


# -- mask records ----------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class SamMask:
    """One generated mask (SAM's output record), stored cropped to its box.

    Built by :func:`generate_masks`; :attr:`cropped` and :attr:`segmentation` unpack it.

    Parameters
    ----------
    bbox : (y0, x0, y1, x1)
        Half-open box in image pixels (texsketch's convention; SAM's XYWH is
        ``(x0, y0, x1 - x0, y1 - y0)``).
    area : int
        Pixels in the mask.
    predicted_iou : float
        The decoder's IoU prediction.
    stability_score : float
        Area above ``mask_threshold + offset`` over area above ``mask_threshold - offset``.
    point : (x, y)
        The prompt, in image pixels.
    crop_box : (y0, x0, y1, x1)
        The crop the mask was generated in.
    image_shape : (H, W)
        The image's shape.
    _packed : ndarray of uint8
        The mask inside ``bbox``, bit-packed (private).
    """

    bbox: tuple[int, int, int, int]
    area: int
    predicted_iou: float
    stability_score: float
    point: tuple[float, float]
    crop_box: tuple[int, int, int, int]
    image_shape: tuple[int, int]
    _packed: np.ndarray = field(repr=False)

    @property
    def cropped(self) -> np.ndarray:
        """The mask inside :attr:`bbox`, (y1 - y0, x1 - x0) bool."""
        y0, x0, y1, x1 = self.bbox
        n = (y1 - y0) * (x1 - x0)
        return np.unpackbits(self._packed, count=n).astype(bool).reshape(y1 - y0, x1 - x0)

    @property
    def segmentation(self) -> np.ndarray:
        """The full (H, W) bool mask."""
        out = np.zeros(self.image_shape, bool)
        y0, x0, y1, x1 = self.bbox
        out[y0:y1, x0:x1] = self.cropped
        return out

    @classmethod
    def _from_crop(cls, sub: np.ndarray, y0: int, x0: int, **meta: Any) -> SamMask:
        return cls(
            bbox=(int(y0), int(x0), int(y0 + sub.shape[0]), int(x0 + sub.shape[1])),
            area=int(np.count_nonzero(sub)),
            _packed=np.packbits(sub.ravel()),
            **meta,
        )

    @property
    def _xyxy(self) -> tuple[int, int, int, int]:
        y0, x0, y1, x1 = self.bbox
        return x0, y0, x1 - 1, y1 - 1


@dataclass(frozen=True)
class SamMasks:
    """Output of :func:`generate_masks`: the masks in SAM's order and counters.

    Parameters
    ----------
    masks : tuple of SamMask
        In SAM's output order (decreasing predicted IoU per crop).
    image_shape : (H, W)
        The image's shape.
    config : SamConfig
        The settings used.
    stats : dict of str to float
        ``points``, ``encoder_calls``, ``decoder_calls``, mask counts after each filter
        (``predicted``, ``after_iou``, ``after_stability``, ``after_crop_edge``,
        ``after_nms``, ``after_crop_nms``, ``after_small_regions``) and seconds
        (``seconds_total``, ``seconds_encoder``, ``seconds_decoder``,
        ``seconds_generator`` = total − inference).
    """

    masks: tuple[SamMask, ...]
    image_shape: tuple[int, int]
    config: SamConfig
    stats: dict[str, float]

    def __len__(self) -> int:
        return len(self.masks)


# -- stages ----------------------------------------------------------------------------


def _upscale_logits(low: np.ndarray, size: tuple[int, int]) -> np.ndarray:
    """SAM's mask post-processing: bilinear 256 → 1024, crop the padding, bilinear → size."""
    h, w = size
    nh, nw = resized_shape(h, w)
    up = cv2.resize(low, (IMG_SIZE, IMG_SIZE), interpolation=cv2.INTER_LINEAR)[:nh, :nw]
    if (nh, nw) != (h, w):
        up = cv2.resize(up, (w, h), interpolation=cv2.INTER_LINEAR)
    return up


def _window(low: np.ndarray, cut: float,
            size: tuple[int, int]) -> tuple[int, int, int, int] | None:
    """Pixels of the crop that can exceed ``cut`` after upscaling, as a (y0, y1, x0, x1) box.

    Bilinear interpolation is a convex combination of neighbouring low-res cells, so a pixel
    whose neighbouring cells are all ≤ ``cut`` cannot exceed it. Returns None when no cell
    of the image (as opposed to the frame's padding) can exceed ``cut``.
    """
    rows = np.flatnonzero((low > cut).any(axis=1))
    if rows.size == 0:
        return None
    cols = np.flatnonzero((low > cut).any(axis=0))
    h, w = size
    nh, nw = resized_shape(h, w)
    # low-res cell c covers frame pixels [4c, 4c + 4); its influence reaches 2 px further
    f = IMG_SIZE / LOW_RES
    fy0, fy1 = (rows[0] - 1) * f, (rows[-1] + 2) * f
    fx0, fx1 = (cols[0] - 1) * f, (cols[-1] + 2) * f
    sy, sx = h / nh, w / nw  # frame → crop pixels
    y0 = max(int(math.floor(fy0 * sy)) - 2, 0)
    y1 = min(int(math.ceil(fy1 * sy)) + 2, h)
    x0 = max(int(math.floor(fx0 * sx)) - 2, 0)
    x1 = min(int(math.ceil(fx1 * sx)) + 2, w)
    if y0 >= y1 or x0 >= x1:  # only in the padding of the frame
        return None
    return y0, y1, x0, x1


def _stability(logits: np.ndarray, threshold: float, offset: float) -> np.float32:
    """IoU of the masks at ``threshold ± offset``; float32 like SAM's (0 for no pixel).

    >>> float(_stability(np.array([[3.0, 0.5, -0.5, -3.0]], np.float32), 0.0, 1.0))
    0.3333333432674408
    """
    inter = np.count_nonzero(logits > threshold + offset)
    union = np.count_nonzero(logits > threshold - offset)
    return np.float32(inter) / np.float32(union) if union else np.float32(0.0)


def _disc(r: int) -> np.ndarray:
    return cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * r + 1, 2 * r + 1))


def _morph(rec: SamMask, close_r: int, open_r: int) -> SamMask | None:
    """Disc close then open of one mask record; None if nothing is left.

    Equal to OpenCV's ``morphologyEx`` on the full-size mask (whose default border lets
    masks touching the image border keep it), computed on the mask's box padded with
    background on its sides inside the image.
    """
    y0, x0, y1, x1 = rec.bbox
    ih, iw = rec.image_shape
    m: np.ndarray = rec.cropped.view(np.uint8)
    for op, r, margin in (
        (cv2.MORPH_CLOSE, close_r, 2 * close_r + 1),
        (cv2.MORPH_OPEN, open_r, open_r + 1),
    ):
        if not r:
            continue
        t, b = (0 if y0 == 0 else margin), (0 if y1 == ih else margin)
        lf, rt = (0 if x0 == 0 else margin), (0 if x1 == iw else margin)
        m = cv2.copyMakeBorder(m, t, b, lf, rt, cv2.BORDER_CONSTANT, value=0)
        m = cv2.morphologyEx(m, op, _disc(r))[t : m.shape[0] - b, lf : m.shape[1] - rt]
    m = m.astype(bool)
    rows = np.flatnonzero(m.any(axis=1))
    if rows.size == 0:
        return None
    cols = np.flatnonzero(m.any(axis=0))
    sub = np.ascontiguousarray(m[rows[0] : rows[-1] + 1, cols[0] : cols[-1] + 1])
    return replace(
        rec,
        bbox=(y0 + int(rows[0]), x0 + int(cols[0]), y0 + int(rows[-1]) + 1, x0 + int(cols[-1]) + 1),
        area=int(np.count_nonzero(sub)),
        _packed=np.packbits(sub.ravel()),
    )


def _box_iou_matrix_row(box: np.ndarray, boxes: np.ndarray) -> np.ndarray:
    ix0 = np.maximum(box[0], boxes[:, 0])
    iy0 = np.maximum(box[1], boxes[:, 1])
    ix1 = np.minimum(box[2], boxes[:, 2])
    iy1 = np.minimum(box[3], boxes[:, 3])
    inter = np.clip(ix1 - ix0, 0, None) * np.clip(iy1 - iy0, 0, None)
    a = (box[2] - box[0]) * (box[3] - box[1])
    b = (boxes[:, 2] - boxes[:, 0]) * (boxes[:, 3] - boxes[:, 1])
    union = a + b - inter
    return np.divide(inter, union, out=np.zeros_like(inter), where=union > 0)


def box_nms(boxes: np.ndarray, scores: np.ndarray, thresh: float) -> np.ndarray:
    """Greedy NMS like ``torchvision.ops.nms``; indices kept, by decreasing score.

    Ties keep the earlier box. Boxes are XYXY; areas are ``(x1 - x0) * (y1 - y0)``.

    >>> b = np.array([[0, 0, 10, 10], [1, 1, 10, 10], [20, 20, 30, 30]], float)
    >>> box_nms(b, np.array([0.5, 0.9, 0.7]), 0.7).tolist()
    [1, 2]
    """
    boxes = np.asarray(boxes, np.float64).reshape(-1, 4)
    order = np.argsort(-np.asarray(scores, np.float64), kind="stable")
    suppressed = np.zeros(len(boxes), bool)
    keep = []
    for i in order:
        if suppressed[i]:
            continue
        keep.append(i)
        suppressed |= _box_iou_matrix_row(boxes[i], boxes) > thresh
    return np.array(keep, dtype=np.intp)


def remove_small_regions(mask: np.ndarray, area_thresh: int,
                         mode: str) -> tuple[np.ndarray, bool]:
    """Fill holes (``mode="holes"``) or drop islands (``"islands"``) smaller than
    ``area_thresh`` pixels, 8-connected; returns ``(mask, changed)`` (SAM's helper).

    >>> m = np.ones((5, 5), bool); m[2, 2] = False
    >>> out, changed = remove_small_regions(m, 2, "holes"); bool(out.all()), changed
    (True, True)
    """
    if mode not in ("holes", "islands"):
        raise InputError(f"mode: unknown mode {mode!r}; valid: holes, islands")
    holes = mode == "holes"
    work = (mask ^ holes).astype(np.uint8)
    n, regions, stats, _ = cv2.connectedComponentsWithStats(work, connectivity=8)
    sizes = stats[1:, cv2.CC_STAT_AREA]
    small = [i + 1 for i, s in enumerate(sizes) if s < area_thresh]
    if not small:
        return mask, False
    fill = [0, *small]
    if not holes:
        fill = [i for i in range(n) if i not in fill]
        if not fill:  # every island is small: keep the largest
            fill = [int(np.argmax(sizes)) + 1]
    return np.isin(regions, fill), True


def _process_crop(
    image: np.ndarray, crop: tuple[int, int, int, int], layer_grid: np.ndarray,
    models: SamModels, cfg: SamConfig, image_shape: tuple[int, int], stats: dict[str, float],
) -> list[SamMask]:
    x0, y0, x1, y1 = crop
    sub = image[y0:y1, x0:x1]
    h, w = sub.shape[:2]
    nh, nw = resized_shape(h, w)
    emb = models.embed(sub)
    points = layer_grid * np.array([w, h], np.float64)
    full = crop == (0, 0, image_shape[1], image_shape[0])
    ih, iw = image_shape
    thr, off = cfg.mask_threshold, cfg.stability_score_offset
    cut = min(thr, thr - off)
    out: list[SamMask] = []
    for b in range(0, len(points), cfg.points_per_batch):
        pts = points[b : b + cfg.points_per_batch]
        coords = pts * np.array([nw / w, nh / h])
        low, iou = models.decode(emb, coords, (h, w))
        if low.shape[1] == 4:  # multimask export: drop the single-mask token
            low, iou = low[:, 1:], iou[:, 1:]
        stats["predicted"] += low.shape[0] * low.shape[1]
        for p in range(low.shape[0]):
            for k in range(low.shape[1]):
                score = float(iou[p, k])
                # compared in float32, as SAM's torch tensors are
                if cfg.pred_iou_thresh > 0 and not iou[p, k] > np.float32(cfg.pred_iou_thresh):
                    continue
                stats["after_iou"] += 1
                win = _window(low[p, k], cut, (h, w))
                if win is None:  # nothing can exceed any cutoff: empty mask, stability 0
                    if cfg.stability_score_thresh > 0:
                        continue
                    stats["after_stability"] += 1
                    continue
                logits = _upscale_logits(low[p, k], (h, w))
                wy0, wy1, wx0, wx1 = win
                lw = logits[wy0:wy1, wx0:wx1]
                stab = _stability(lw, thr, off)
                if cfg.stability_score_thresh > 0 and not stab >= np.float32(
                    cfg.stability_score_thresh
                ):
                    continue
                stats["after_stability"] += 1
                m = lw > thr
                rows = np.flatnonzero(m.any(axis=1))
                if rows.size == 0:
                    continue  # empty mask
                cols = np.flatnonzero(m.any(axis=0))
                by0, by1 = rows[0], rows[-1] + 1
                bx0, bx1 = cols[0], cols[-1] + 1
                # box in image pixels, half-open
                gy0, gy1 = y0 + wy0 + by0, y0 + wy0 + by1
                gx0, gx1 = x0 + wx0 + bx0, x0 + wx0 + bx1
                if not full and _near_crop_edge((gx0, gy0, gx1 - 1, gy1 - 1), crop, (iw, ih)):
                    continue
                stats["after_crop_edge"] += 1
                out.append(
                    SamMask._from_crop(
                        np.ascontiguousarray(m[by0:by1, bx0:bx1]),
                        gy0,
                        gx0,
                        predicted_iou=score,
                        stability_score=float(stab),
                        point=(float(pts[p, 0] + x0), float(pts[p, 1] + y0)),
                        crop_box=(y0, x0, y1, x1),
                        image_shape=image_shape,
                    )
                )
    if not out:
        return out
    keep = box_nms(
        np.array([m._xyxy for m in out], np.float64),
        np.array([m.predicted_iou for m in out]),
        cfg.box_nms_thresh,
    )
    out = [out[i] for i in keep]
    if cfg.mask_close_radius or cfg.mask_open_radius:
        morphed = (_morph(m, cfg.mask_close_radius, cfg.mask_open_radius) for m in out)
        out = [m for m in morphed if m is not None]
    return out


def _near_crop_edge(box: tuple[float, ...], crop: tuple[int, int, int, int],
                    image_wh: tuple[int, int], atol: float = 20.0) -> bool:
    """SAM's ``is_box_near_crop_edge``: a side near the crop's side but not the image's."""
    iw, ih = image_wh
    orig = (0, 0, iw, ih)
    for b, c, o in zip(box, crop, orig, strict=True):
        if abs(b - c) <= atol and not abs(b - o) <= atol:
            return True
    return False


def _postprocess_small_regions(masks: list[SamMask], min_area: int,
                               nms_thresh: float) -> list[SamMask]:
    if not masks:
        return masks
    new: list[SamMask | None] = []
    scores, boxes = [], []
    for m in masks:
        seg = m.segmentation
        seg, c1 = remove_small_regions(seg, min_area, "holes")
        seg, c2 = remove_small_regions(seg, min_area, "islands")
        changed = c1 or c2
        scores.append(0.0 if changed else 1.0)
        if changed:
            rows = np.flatnonzero(seg.any(axis=1))
            if rows.size == 0:
                new.append(None)
                boxes.append((0, 0, 0, 0))
                continue
            cols = np.flatnonzero(seg.any(axis=0))
            y0, y1, x0, x1 = rows[0], rows[-1] + 1, cols[0], cols[-1] + 1
            m = replace(
                m,
                bbox=(int(y0), int(x0), int(y1), int(x1)),
                area=int(np.count_nonzero(seg)),
                _packed=np.packbits(np.ascontiguousarray(seg[y0:y1, x0:x1]).ravel()),
            )
        new.append(m)
        boxes.append(m._xyxy)
    keep = box_nms(np.array(boxes, np.float64), np.array(scores), nms_thresh)
    return [kept for i in keep if (kept := new[i]) is not None]


def generate_masks(image: np.ndarray, models: SamModels,
                   config: SamConfig | None = None) -> SamMasks:
    """Run SAM's automatic mask generation on one image.

    Parameters
    ----------
    image : (H, W) or (H, W, 3) ndarray
        Float in [0, 1] (a grayscale sketch is replicated to RGB) or uint8 RGB.
    models : SamModels
        From :func:`~texsketch.segmentation.load_sam_models`.
    config : SamConfig, optional
        Default: SAM's settings.

    Returns
    -------
    SamMasks
        Masks in SAM's output order (decreasing predicted IoU per crop) with counters.

    Raises
    ------
    InputError
        An empty image or one of the wrong dimensions, or models that return outputs of
        the wrong shape.

    References
    ----------
    .. [1] TexSketch, §3.1 "Sketch Segmentation": SAM "operating in automatic mask
       generation mode".

    Examples
    --------
    On the tiny stand-in models of :mod:`texsketch.testing`, one prompt on region A of
    the test scene (as uint8 gray, which skips the float conversion):

    >>> from texsketch.testing import make_decoder, make_encoder, scene
    >>> from texsketch.segmentation._sam_models import load_sam_models
    >>> sc = scene()
    >>> models = load_sam_models(make_encoder(), make_decoder(sc.shades))
    >>> config = SamConfig(points_per_side=None, point_grids=[[(0.2, 0.2)]])
    >>> out = generate_masks(sc.gray, models, config)
    >>> [(m.bbox, m.area, round(m.predicted_iou, 2)) for m in out.masks]
    [((96, 96, 480, 608), 193980, 0.97)]
    """
    cfg = config or SamConfig()
    img = np.asarray(image)
    if img.ndim not in (2, 3) or img.shape[0] < 1 or img.shape[1] < 1:
        raise InputError(f"image: expected a non-empty (H, W) or (H, W, 3) array, got {img.shape}")
    shape = (int(img.shape[0]), int(img.shape[1]))
    t0 = time.perf_counter()
    e0, d0 = models.encoder_seconds, models.decoder_seconds
    ec0, dc0 = models.encoder_calls, models.decoder_calls
    stats: dict[str, float] = dict.fromkeys(
        ("predicted", "after_iou", "after_stability", "after_crop_edge"), 0)
    grids = cfg.grids()
    crops, layers = crop_boxes(shape, cfg.crop_n_layers, cfg.crop_overlap_ratio)
    stats["points"] = int(sum(len(grids[i]) for i in layers))
    masks: list[SamMask] = []
    crop_of: list[tuple] = []
    for crop, layer in zip(crops, layers, strict=True):
        got = _process_crop(img, crop, grids[layer], models, cfg, shape, stats)
        masks += got
        crop_of += [crop] * len(got)
    stats["after_nms"] = len(masks)
    if len(crops) > 1 and masks:
        area = np.array([(c[2] - c[0]) * (c[3] - c[1]) for c in crop_of], np.float64)
        keep = box_nms(
            np.array([m._xyxy for m in masks], np.float64), 1.0 / area, cfg.crop_nms_thresh
        )
        masks = [masks[i] for i in keep]
    stats["after_crop_nms"] = len(masks)
    if cfg.min_mask_region_area > 0:
        masks = _postprocess_small_regions(
            masks, cfg.min_mask_region_area, max(cfg.box_nms_thresh, cfg.crop_nms_thresh)
        )
    stats["after_small_regions"] = len(masks)
    total = time.perf_counter() - t0
    enc = models.encoder_seconds - e0
    dec = models.decoder_seconds - d0
    stats.update(
        encoder_calls=models.encoder_calls - ec0,
        decoder_calls=models.decoder_calls - dc0,
        seconds_total=total,
        seconds_encoder=enc,
        seconds_decoder=dec,
        seconds_generator=total - enc - dec,
    )
    return SamMasks(masks=tuple(masks), image_shape=shape, config=cfg, stats=stats)
