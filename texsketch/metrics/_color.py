"""Colour consistency (§4): colourfulness and the contrast between adjacent regions."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from ..errors import InputError
from ..segmentation import Regions
from ._common import RegionsLike, _de, _gray01, _ink, _lab, _labels, _region_refs, _rgb01

__all__ = ["colorfulness", "adjacent_contrast"]


def colorfulness(image: ArrayLike, *, sketch: ArrayLike | None = None,
                 regions: RegionsLike | None = None, ink: float = 0.5) -> float:
    """Hasler & Süsstrunk's colourfulness M3 on the 0–255 scale.

    rg = R − G, yb = ½(R + G) − B; M = √(σ_rg² + σ_yb²) + 0.3·√(μ_rg² + μ_yb²) [1]_.
    0 for any gray image; 0.3·√(255² + 127.5²) ≈ 85.5 for flat pure red. With ``sketch``
    and ``regions`` it is the colourfulness of the colouring: M3 over the region pixels
    (ink and its 1-px neighbours excluded), each taken at its region's median colour, so
    noise, grain and texture inside a region do not add to it (that is what
    :func:`texsketch.metrics.evaluate` reports).

    Parameters
    ----------
    image : (H, W, 3) array_like
        An RGB image, ``uint8`` or float in [0, 1].
    sketch : (H, W) array_like, optional
        The input sketch; give it together with ``regions``.
    regions : Regions or (H, W) array_like of int, optional
        The segmentation of the input (0 = no region).
    ink : float, optional
        The ink threshold (with ``sketch``).

    Returns
    -------
    float
        The colourfulness M3, ≥ 0; NaN with ``regions`` but no region pixels.

    Raises
    ------
    InputError
        Only one of ``sketch`` and ``regions``.

    References
    ----------
    .. [1] D. Hasler and S. Süsstrunk, "Measuring colourfulness in natural images",
       Proc. SPIE 5007, Human Vision and Electronic Imaging VIII, 87–95, 2003 (metric M3).

    Examples
    --------
    >>> red = np.zeros((4, 4, 3), np.uint8); red[..., 0] = 255
    >>> round(colorfulness(red), 2)
    85.53
    >>> colorfulness(np.full((4, 4, 3), 90, np.uint8))
    0.0

    Noise inside a region is not colour of the colouring:

    >>> rng = np.random.default_rng(0)
    >>> noisy = np.clip(red + rng.normal(0, 30, red.shape), 0, 255).astype(np.uint8)
    >>> lab = np.ones((4, 4), np.int32)
    >>> colorfulness(noisy) > colorfulness(red)
    True
    >>> abs(colorfulness(noisy, sketch=np.ones((4, 4)), regions=lab) - 85.5) < 10
    True
    """
    if (sketch is None) != (regions is None):
        raise InputError("colorfulness: give both sketch and regions, or neither")
    rgb = _rgb01(image) * 255.0
    if sketch is not None and regions is not None:
        s = _gray01(sketch, rgb.shape[:2])
        labels = _labels(regions, rgb.shape[:2])
        inside = (labels > 0) & ~_ink(s, ink, grow=1)
        if not inside.any():
            return math.nan
        lab = labels[inside]
        px = rgb[inside]
        med = np.zeros((int(labels.max()) + 1, 3))
        for i in np.unique(lab):
            med[i] = np.median(px[lab == i], axis=0)
        rgb = med[lab][None]
    r, g, b = rgb[..., 0], rgb[..., 1], rgb[..., 2]
    rg = r - g
    yb = 0.5 * (r + g) - b
    return float(np.hypot(rg.std(), yb.std()) + 0.3 * np.hypot(rg.mean(), yb.mean()))


def adjacent_contrast(sketch: ArrayLike, image: ArrayLike, regions: RegionsLike, *,
                      ink: float = 0.5) -> float:
    """Median CIEDE2000 difference between the colours of adjacent regions.

    Each region's colour is its median CIELAB colour (ink excluded); adjacency is that of
    :meth:`texsketch.segmentation.Regions.adjacency` (regions that touch or face each
    other across a line). The colour difference is CIEDE2000 [1]_.

    Parameters
    ----------
    sketch : (H, W) array_like
        The input sketch, float in [0, 1] (1 = paper) or ``uint8``.
    image : (H, W, 3) array_like
        The output, ``uint8`` RGB or float in [0, 1].
    regions : Regions or (H, W) array_like of int
        The segmentation of the input (0 = no region).
    ink : float, optional
        The ink threshold; ink pixels and their 1-px neighbours do not count.

    Returns
    -------
    float
        The median ΔE00 over adjacent pairs; NaN with fewer than two adjacent regions.

    References
    ----------
    .. [1] G. Sharma, W. Wu and E. N. Dalal, "The CIEDE2000 color-difference formula:
       implementation notes, supplementary test data, and mathematical observations",
       Color Research & Application 30(1), 21–30, 2005.
    .. [2] TexSketch, §3.2 "Semantic Color Assignment" (perceptually distinct colours
       across adjacent boundaries).

    Examples
    --------
    White next to black differ by ΔE00 = 100:

    >>> lab = np.ones((16, 32), np.int32); lab[:, 16:] = 2
    >>> img = np.full((16, 32, 3), 255, np.uint8); img[:, 16:] = 0
    >>> round(adjacent_contrast(np.ones((16, 32)), img, lab), 2)
    100.0
    """
    rgb = _rgb01(image)
    s = _gray01(sketch, rgb.shape[:2])
    labels = _labels(regions, rgb.shape[:2])
    reg = regions if isinstance(regions, Regions) else Regions.from_labels(labels)
    refs = _region_refs(_lab(rgb), labels, ~_ink(s, ink, grow=1))
    pairs = sorted({(min(a, b), max(a, b)) for a, nb in reg.adjacency().items() for b in nb
                    if a in refs and b in refs and a != b})
    if not pairs:
        return math.nan
    a = np.array([refs[i] for i, _ in pairs])
    b = np.array([refs[j] for _, j in pairs])
    return float(np.median(_de(a, b)))
