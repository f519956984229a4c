"""Mask helpers on label maps, shared by §3.1 segmentation, the §3.4 shader and §3.5.

A label map is an ``(H, W)`` integer array, 0 = no region. These helpers belong to no
single stage: the segmenter smooths its labels with :func:`smooth_labels`, the shader
needs :func:`label_edges` (watercolor edge pooling) and :func:`smooth_labels` (warped
masks), and compositing blends :func:`soft_masks`.
"""

from __future__ import annotations

from collections.abc import Iterator

import cv2
import numpy as np
from numpy.typing import ArrayLike
from scipy import ndimage as ndi

from ._checks import check_number

__all__ = ["label_edges", "soft_masks", "mask_windows", "soft_mask", "smooth_labels",
           "MAX_SMOOTH_SIGMA"]

#: Largest σ (px) of the soft-majority label smoothing and of the anti-aliased masks: the
#: smoothing removes aliasing, a few pixels wide; every region is blurred in its bounding
#: box padded by 3σ, so σ bounds the work per region.
MAX_SMOOTH_SIGMA = 16.0


def label_edges(labels: ArrayLike) -> np.ndarray:
    """Pixels with a 4-neighbour of another label; the canvas edge counts as label 0.

    Parameters
    ----------
    labels : (H, W) array_like of int
        A label map, 0 = no region.

    Returns
    -------
    (H, W) ndarray of bool
        True where the pixel above, below, left or right holds another label (or lies
        outside the canvas while the pixel's label is not 0).

    Examples
    --------
    >>> label_edges(np.array([[1, 1, 1], [1, 2, 1], [1, 1, 1]])).astype(int).tolist()
    [[1, 1, 1], [1, 1, 1], [1, 1, 1]]
    >>> bool(label_edges(np.array([[0, 0, 0], [0, 0, 0]])).any())
    False
    >>> label_edges(np.array([[0, 1, 1], [0, 1, 1]])).astype(int).tolist()
    [[1, 1, 1], [1, 1, 1]]
    """
    labels = np.asarray(labels)
    lab = np.pad(labels, 1, mode="constant")
    edge = (labels != lab[:-2, 1:-1]) | (labels != lab[2:, 1:-1])
    edge |= (labels != lab[1:-1, :-2]) | (labels != lab[1:-1, 2:])
    return edge


def soft_masks(
    labels: ArrayLike, *, sigma: float = 0.7
) -> Iterator[tuple[int, tuple[slice, slice], np.ndarray]]:
    """Each region's anti-aliased mask in its bounding box: a Gaussian-blurred indicator.

    Parameters
    ----------
    labels : (H, W) array_like of int
        A label map, 0 = no region.
    sigma : float
        σ (px) of the Gaussian, in [0, :data:`MAX_SMOOTH_SIGMA`]; 0 gives the hard masks.

    Yields
    ------
    region_id : int
        Each label present, in ascending order.
    window : (slice, slice)
        ``(ys, xs)``: the region's bounding box padded by 3σ + 1 px, clipped to the image.
    mask : (h, w) ndarray of float32
        The blurred indicator of the region in ``labels[ys, xs]``, in [0, 1].

    Examples
    --------
    >>> lab = np.zeros((8, 8), np.int32); lab[3:5, 3:5] = 1; lab[0, 7] = 3
    >>> [(i, ys, xs) for i, (ys, xs), _ in soft_masks(lab, sigma=0)]
    [(1, slice(2, 6, None), slice(2, 6, None)), (3, slice(0, 2, None), slice(6, 8, None))]
    >>> _, _, m = next(soft_masks(lab, sigma=0.7))
    >>> m.shape, round(float(m.max()), 2), bool(m[0, 0] < 0.01)
    ((8, 8), 0.6, True)
    """
    sigma = check_number(sigma, "sigma", lo=0.0, hi=MAX_SMOOTH_SIGMA)
    labels = np.asarray(labels)
    for i, (ys, xs) in mask_windows(labels, sigma=sigma):
        yield i, (ys, xs), soft_mask(labels, i, (ys, xs), sigma=sigma)


def mask_windows(labels: np.ndarray, *, sigma: float) -> list[tuple[int, tuple[slice, slice]]]:
    """The windows of :func:`soft_masks`: each label's bounding box padded by 3σ + 1 px.

    Parameters
    ----------
    labels : (H, W) ndarray of int
        A label map, 0 = no region.
    sigma : float
        σ (px) of the masks' Gaussian (checked by the caller).

    Returns
    -------
    list of (int, (slice, slice))
        Each label present, ascending, with its window clipped to the image.

    Examples
    --------
    >>> lab = np.zeros((8, 8), np.int32); lab[3:5, 3:5] = 2
    >>> mask_windows(lab, sigma=0)
    [(2, (slice(2, 6, None), slice(2, 6, None)))]
    """
    h, w = labels.shape
    pad = int(np.ceil(3 * sigma)) + 1
    out = []
    for i, sl in enumerate(ndi.find_objects(labels), start=1):
        if sl is None:
            continue
        ys = slice(max(sl[0].start - pad, 0), min(sl[0].stop + pad, h))
        xs = slice(max(sl[1].start - pad, 0), min(sl[1].stop + pad, w))
        out.append((i, (ys, xs)))
    return out


def soft_mask(labels: np.ndarray, region_id: int, window: tuple[slice, slice], *,
              sigma: float) -> np.ndarray:
    """One mask of :func:`soft_masks`: the blurred indicator of a label in its window.

    Parameters
    ----------
    labels : (H, W) ndarray of int
        A label map.
    region_id : int
        The label.
    window : (slice, slice)
        Its window (:func:`mask_windows`).
    sigma : float
        σ (px) of the Gaussian; 0 gives the hard mask.

    Returns
    -------
    (h, w) ndarray of float32
        The mask in [0, 1], the shape of the window.

    Examples
    --------
    >>> lab = np.zeros((8, 8), np.int32); lab[3:5, 3:5] = 2
    >>> soft_mask(lab, 2, (slice(2, 6), slice(2, 6)), sigma=0).sum()
    np.float32(4.0)
    """
    ys, xs = window
    m = (labels[ys, xs] == region_id).astype(np.float32)
    if sigma > 0:  # in place: one window-sized array (the same values as a new one)
        cv2.GaussianBlur(m, (0, 0), sigma, dst=m, borderType=cv2.BORDER_REPLICATE)
    return m


def smooth_labels(labels: np.ndarray, *, sigma: float) -> np.ndarray:
    """Soft-majority smoothing of a label map.

    Every label (background 0 included) is blurred as an indicator image with a
    Gaussian of standard deviation ``sigma``; each pixel takes the label with the
    largest blurred indicator. This removes staircase aliasing and one-pixel spurs
    without moving straight boundaries.

    Parameters
    ----------
    labels : (H, W) ndarray of int
        A label map, 0 = no region.
    sigma : float
        σ (px) of the Gaussian, in [0, :data:`MAX_SMOOTH_SIGMA`]; 0 returns a copy.

    Returns
    -------
    (H, W) ndarray
        The smoothed labels, of the dtype of ``labels``.

    Examples
    --------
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
