"""Artifact level (§4): colour bled across boundaries, paper-white holes, coverage."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy import ndimage as ndi

from ._common import (
    _WHITE_LAB,
    FloatArray,
    RegionsLike,
    _de,
    _gray01,
    _ink,
    _lab,
    _labels,
    _region_refs,
    _rgb01,
)

__all__ = ["bleeding", "white_holes", "coverage"]


def _other_side(labels: NDArray[np.int32]
                ) -> tuple[NDArray[np.int64], FloatArray] | tuple[None, None]:
    """For every pixel, the label across the nearest region boundary and its distance.

    Boundaries are the 4-neighbour label changes; the distance is in px.
    """
    lab = labels
    other = np.full(lab.shape, -1, np.int64)
    edge = np.zeros(lab.shape, bool)
    for axis in (0, 1):
        for shift in (1, -1):
            nb = np.roll(lab, shift, axis=axis)
            # no wrap-around across the image border
            idx = [slice(None)] * 2
            idx[axis] = slice(0, 1) if shift == 1 else slice(-1, None)
            nb[tuple(idx)] = lab[tuple(idx)]
            diff = nb != lab
            edge |= diff
            other = np.where(diff, np.maximum(other, nb), other)
    if not edge.any():
        return None, None
    dist, (iy, ix) = ndi.distance_transform_edt(~edge, return_indices=True)
    lab_b, oth_b = lab[iy, ix], other[iy, ix]
    across = np.where(lab_b != lab, lab_b, oth_b)
    return across, dist


def bleeding(sketch: ArrayLike, image: ArrayLike, regions: RegionsLike, *,
             reach: float = 6.0, tolerance: float = 10.0, ink: float = 0.5) -> float:
    """Fraction of the pixels near region boundaries coloured like the region across.

    Every region's reference colour is its median CIELAB colour away from the boundaries
    (paper white for pixels outside every region). A pixel within ``reach`` px of a
    boundary (ink pixels excluded) *bleeds* when its CIEDE2000 difference [1]_ to its own
    reference exceeds ``tolerance`` and it is closer to the reference of the region on the
    other side of the nearest boundary. 0 for a clean fill; watercolor bleeds on purpose.

    Parameters
    ----------
    sketch : (H, W) array_like
        The input sketch, float in [0, 1] (1 = paper) or ``uint8``.
    image : (H, W, 3) array_like
        The output, ``uint8`` RGB or float in [0, 1].
    regions : Regions or (H, W) array_like of int
        The segmentation of the input (0 = no region).
    reach : float, optional
        Width in px of the band on either side of a boundary that is tested.
    tolerance : float, optional
        CIEDE2000 difference to the own reference below which a pixel never bleeds.
    ink : float, optional
        The ink threshold; ink pixels and their 1-px neighbours are not tested.

    Returns
    -------
    float
        The bled fraction of the band in [0, 1]; NaN when there are no boundary pixels.

    References
    ----------
    .. [1] G. Sharma, W. Wu and E. N. Dalal, "The CIEDE2000 color-difference formula:
       implementation notes, supplementary test data, and mathematical observations",
       Color Research & Application 30(1), 21–30, 2005.
    .. [2] TexSketch, §4: the artifact-level criterion of the user study (colour
       bleeding).

    Examples
    --------
    Red and blue halves; the red runs 4 columns into the blue. The band is the 14
    columns within 6 px of the two boundary columns, 4 of them bleed:

    >>> lab = np.ones((32, 32), np.int32); lab[:, 16:] = 2
    >>> img = np.zeros((32, 32, 3), np.uint8); img[:, :16, 0] = 255; img[:, 16:, 2] = 255
    >>> bleeding(np.ones((32, 32)), img, lab)
    0.0
    >>> img[:, 16:20] = (255, 0, 0)
    >>> round(bleeding(np.ones((32, 32)), img, lab), 4), round(4 / 14, 4)
    (0.2857, 0.2857)
    """
    rgb = _rgb01(image)
    s = _gray01(sketch, rgb.shape[:2])
    labels = _labels(regions, rgb.shape[:2])
    across, dist = _other_side(labels)
    if across is None or dist is None:
        return math.nan
    lab = _lab(rgb)
    line = _ink(s, ink, grow=1)
    refs = _region_refs(lab, labels, (dist > reach) & ~line)
    band = (dist <= reach) & ~line & (across >= 0)
    if not band.any():
        return math.nan
    table = np.zeros((int(labels.max()) + 1, 3))
    table[0] = _WHITE_LAB
    for i, v in refs.items():
        table[i] = v
    px = lab[band]
    own = table[labels[band]]
    oth = table[across[band]]
    d_own, d_oth = _de(px, own), _de(px, oth)
    return float(np.mean((d_own > tolerance) & (d_oth < d_own)))


def _paper_like(lab: FloatArray, tolerance: float) -> NDArray[np.bool_]:
    """CIEDE2000 to paper white ≤ ``tolerance``.

    Only light pixels can be that close (ΔE00 ≥ |ΔL*| / S_L with S_L ≤ 1.7 near
    L* = 100), so only they are measured.
    """
    out = np.zeros(lab.shape[:-1], bool)
    light = lab[..., 0] >= 100.0 - 1.8 * tolerance
    if light.any():
        sub = lab[light]
        out[light] = _de(sub, np.broadcast_to(_WHITE_LAB, sub.shape)) <= tolerance
    return out


def white_holes(sketch: ArrayLike, image: ArrayLike, regions: RegionsLike, *,
                min_hole: int = 9, tolerance: float = 5.0, ink: float = 0.5) -> float:
    """Fraction of the area of coloured regions lying in paper-white holes.

    A hole is a connected set (8-connectivity) of at least ``min_hole`` non-ink pixels of a
    region whose colour is within ``tolerance`` (CIEDE2000 [1]_) of paper white, in a
    region whose own reference colour is not. Isolated light specks (grain) are not holes.

    Parameters
    ----------
    sketch : (H, W) array_like
        The input sketch, float in [0, 1] (1 = paper) or ``uint8``.
    image : (H, W, 3) array_like
        The output, ``uint8`` RGB or float in [0, 1].
    regions : Regions or (H, W) array_like of int
        The segmentation of the input (0 = no region).
    min_hole : int, optional
        Smallest hole in px.
    tolerance : float, optional
        CIEDE2000 difference to paper white below which a pixel counts as paper.
    ink : float, optional
        The ink threshold; ink pixels and their 1-px neighbours are not measured.

    Returns
    -------
    float
        The hole fraction in [0, 1]; NaN when no region is coloured.

    References
    ----------
    .. [1] G. Sharma, W. Wu and E. N. Dalal, "The CIEDE2000 color-difference formula:
       implementation notes, supplementary test data, and mathematical observations",
       Color Research & Application 30(1), 21–30, 2005.
    .. [2] TexSketch, §4: the artifact-level criterion of the user study.

    Examples
    --------
    A red region with a 10 × 10 white hole and a 2 × 2 white speck (grain, not a hole):

    >>> img = np.zeros((32, 32, 3), np.uint8); img[..., 0] = 255
    >>> img[4:14, 4:14] = 255; img[20:22, 20:22] = 255
    >>> white_holes(np.ones((32, 32)), img, np.ones((32, 32), np.int32)), 100 / 32**2
    (0.09765625, 0.09765625)
    """
    rgb = _rgb01(image)
    s = _gray01(sketch, rgb.shape[:2])
    labels = _labels(regions, rgb.shape[:2])
    lab = _lab(rgb)
    line = _ink(s, ink, grow=1)
    inside = (labels > 0) & ~line
    refs = _region_refs(lab, labels, inside)
    colored = [i for i, v in refs.items() if _de(v, _WHITE_LAB) > tolerance]
    area = inside & np.isin(labels, colored)
    if not area.any():
        return math.nan
    white = area & _paper_like(lab, tolerance)
    comp, n = ndi.label(white, structure=np.ones((3, 3)))
    if n == 0:
        return 0.0
    sizes = np.bincount(comp.ravel())
    sizes[0] = 0
    return float(sizes[sizes >= min_hole].sum() / area.sum())


def coverage(sketch: ArrayLike, image: ArrayLike, regions: RegionsLike, *,
             tolerance: float = 5.0, ink: float = 0.5) -> float:
    """Fraction of the region area (ink excluded) whose colour is not paper white.

    A pixel is coloured when its CIEDE2000 difference [1]_ to paper white exceeds
    ``tolerance``. 1.0 = every region pixel coloured.

    Parameters
    ----------
    sketch : (H, W) array_like
        The input sketch, float in [0, 1] (1 = paper) or ``uint8``.
    image : (H, W, 3) array_like
        The output, ``uint8`` RGB or float in [0, 1].
    regions : Regions or (H, W) array_like of int
        The segmentation of the input (0 = no region).
    tolerance : float, optional
        CIEDE2000 difference to paper white below which a pixel counts as paper.
    ink : float, optional
        The ink threshold; ink pixels and their 1-px neighbours are not measured.

    Returns
    -------
    float
        The coloured fraction in [0, 1]; NaN without region pixels.

    References
    ----------
    .. [1] G. Sharma, W. Wu and E. N. Dalal, "The CIEDE2000 color-difference formula:
       implementation notes, supplementary test data, and mathematical observations",
       Color Research & Application 30(1), 21–30, 2005.

    Examples
    --------
    Two regions, one green, one left white:

    >>> lab = np.ones((16, 16), np.int32); lab[:, 8:] = 2
    >>> img = np.full((16, 16, 3), 255, np.uint8); img[:, :8] = (0, 255, 0)
    >>> coverage(np.ones((16, 16)), img, lab)
    0.5
    """
    rgb = _rgb01(image)
    s = _gray01(sketch, rgb.shape[:2])
    labels = _labels(regions, rgb.shape[:2])
    inside = (labels > 0) & ~_ink(s, ink, grow=1)
    if not inside.any():
        return math.nan
    return float(1.0 - np.mean(_paper_like(_lab(rgb[inside][None]), tolerance)))
