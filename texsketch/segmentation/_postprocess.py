"""The paper's post-processing of candidate regions (§3.1), shared by every back end.

"The resulting candidate masks are filtered based on their pixel area and image-border
adjacency, and are subsequently smoothed to remove aliasing artifacts."
"""

from __future__ import annotations

import cv2
import numpy as np
from scipy import ndimage as ndi

from .._checks import check_number
from ._settings import MAX_SMOOTH_SIGMA, SegmentSettings

_D = SegmentSettings

__all__ = ["finalize_labels", "smooth_labels", "soft_masks"]


def soft_masks(labels, *, sigma: float = 0.7):
    """Yield ``(region_id, (ys, xs), mask)``: each region's anti-aliased mask in its
    bounding box (padded by 3σ), a Gaussian-blurred indicator in [0, 1]."""
    sigma = check_number(sigma, "sigma", lo=0.0, hi=MAX_SMOOTH_SIGMA)
    labels = np.asarray(labels)
    h, w = labels.shape
    pad = int(np.ceil(3 * sigma)) + 1
    for i, sl in enumerate(ndi.find_objects(labels), start=1):
        if sl is None:
            continue
        ys = slice(max(sl[0].start - pad, 0), min(sl[0].stop + pad, h))
        xs = slice(max(sl[1].start - pad, 0), min(sl[1].stop + pad, w))
        m = (labels[ys, xs] == i).astype(np.float32)
        if sigma > 0:
            m = cv2.GaussianBlur(m, (0, 0), sigma, borderType=cv2.BORDER_REPLICATE)
        yield i, (ys, xs), m


def smooth_labels(labels: np.ndarray, *, sigma: float = _D.smooth_sigma) -> np.ndarray:
    """Soft-majority smoothing of a label map.

    Every label (background 0 included) is blurred as an indicator image with a
    Gaussian of standard deviation ``sigma``; each pixel takes the label with the
    largest blurred indicator. This removes staircase aliasing and one-pixel spurs
    without moving straight boundaries. ``sigma=0`` returns a copy.

    >>> lab = np.zeros((9, 9), np.int32); lab[2:7, 2:7] = 1; lab[1, 4] = 1  # a spur
    >>> int(smooth_labels(lab, sigma=1.0)[1, 4]), int(smooth_labels(lab, sigma=1.0)[4, 4])
    (0, 1)
    """
    labels = np.asarray(labels)
    sigma = check_number(sigma, "sigma", lo=0.0, hi=MAX_SMOOTH_SIGMA)
    if sigma == 0:
        return labels.copy()
    best = cv2.GaussianBlur((labels == 0).astype(np.float32), (0, 0), sigma,
                            borderType=cv2.BORDER_REPLICATE)
    out = np.zeros_like(labels)
    for i, (ys, xs), soft in soft_masks(labels, sigma=sigma):
        win = soft > best[ys, xs]
        best[ys, xs][win] = soft[win]
        out[ys, xs][win] = i
    return out


def finalize_labels(
    labels: np.ndarray,
    *,
    min_area: int = _D.min_area,
    drop_border: bool = _D.drop_border,
    smooth_sigma: float = _D.smooth_sigma,
) -> np.ndarray:
    """Area filter, border-adjacency filter and smoothing (§3.1), then relabel 1..N.

    Parameters
    ----------
    labels : (H, W) ndarray of int
        Candidate regions, 0 = none.
    min_area : int
        Regions with fewer pixels are removed (set to 0).
    drop_border : bool
        Remove regions that touch the image border: they are background-dominated
        (the paper page around the drawing).
    smooth_sigma : float
        Gaussian σ of :func:`smooth_labels`; 0 disables smoothing.

    Returns
    -------
    (H, W) ndarray of int32
        Consecutive labels 1..N in order of first appearance in raster order.
    """
    cfg = SegmentSettings(min_area=min_area, drop_border=drop_border, smooth_sigma=smooth_sigma)
    min_area = cfg.min_area
    lab = np.asarray(labels).astype(np.int32, copy=True)
    if cfg.drop_border and lab.size:
        border = np.unique(np.concatenate([lab[0], lab[-1], lab[:, 0], lab[:, -1]]))
        lab[np.isin(lab, border[border > 0])] = 0
    lab = smooth_labels(lab, sigma=cfg.smooth_sigma)
    if min_area > 0 and lab.max() > 0:
        areas = np.bincount(lab.ravel())
        lab[areas[lab] < min_area] = 0
    # number labels by first appearance in raster order: the first row of each bounding
    # box, then the first pixel of the label in that row
    firsts = []
    for i, sl in enumerate(ndi.find_objects(lab), start=1):
        if sl is not None:
            y = sl[0].start
            x = sl[1].start + int(np.argmax(lab[y, sl[1]] == i))
            firsts.append((y, x, i))
    lut = np.zeros(int(lab.max()) + 1, np.int32)
    for k, (_, _, i) in enumerate(sorted(firsts), start=1):
        lut[i] = k
    out = lut[lab]
    return out
