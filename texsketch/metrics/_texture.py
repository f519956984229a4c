"""Texture (the style side of aesthetics): band-pass energies, Gabor Grams, diversity."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import cv2
import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy import ndimage as ndi
from skimage.filters import gabor_kernel

from ..errors import InputError
from ._artifacts import _artifact_pixels
from ._common import FloatArray, RegionsLike, _gray01, _ink, _labels, _luma, _rgb01

__all__ = ["TEXTURE_SCALES", "GABOR_FREQUENCIES", "GABOR_ORIENTATIONS", "texture_energy",
           "texture_statistics", "gram_distance", "style_diversity"]

#: Band-pass scales (σ_fine, σ_coarse) in px of the texture energies: paper grain / tooth
#: (periods ≈ 3–8 px) and strokes / stipples (≈ 8–25 px).
TEXTURE_SCALES = {"grain": (0.7, 2.0), "stroke": (2.0, 6.0)}


def _residual(sketch: ArrayLike, image: ArrayLike, regions: RegionsLike,
              ink: float
              ) -> tuple[NDArray[np.float32], NDArray[np.bool_], NDArray[np.bool_]]:
    """Luma with each region's median removed, and the pixels where texture is measured.

    The residual is 0 on ink, outside regions and on the pixels the artifact metrics
    flag (bled colour, blotches, paper-white holes: artifacts are not texture). The
    masks are the pixels measured (the clean region pixels at least 2 px from ink) and
    the clean pixels (the weights of the normalised convolution).
    """
    rgb = _rgb01(image)
    s = _gray01(sketch, rgb.shape[:2])
    labels = _labels(regions, rgb.shape[:2])
    y = _luma(rgb)
    inside = (labels > 0) & ~_ink(s, ink, grow=1)
    clean = inside & ~_artifact_pixels(s, rgb, labels, ink)
    n = int(labels.max()) + 1
    cnt = np.bincount(labels[clean], minlength=n)
    mean = np.bincount(labels[clean], weights=y[clean], minlength=n) / np.maximum(cnt, 1)
    z = np.where(clean, y - mean[labels], 0.0).astype(np.float32)
    core = ndi.binary_erosion(inside, iterations=2) & clean
    return z, (core if core.any() else clean), clean


def texture_energy(sketch: ArrayLike, image: ArrayLike, regions: RegionsLike, *,
                   scales: Mapping[str, tuple[float, float]] | None = None,
                   ink: float = 0.5) -> dict[str, float]:
    """Within-region luminance energy per scale (robust RMS of a band-pass, luma in [0, 1]).

    Each region's mean luma is removed first (so the steps between regions and the lines
    do not count), ink and the pixels outside regions are set to 0, and the result is
    filtered by a difference of Gaussians G(σ_fine) − G(σ_coarse) for each
    ``scales[name] = (σ_fine, σ_coarse)`` as a normalised convolution [2]_ (the pixels
    left out are missing data, not edges). The energy is a robust RMS, 1.4826 × the
    median absolute response (the RMS of Gaussian texture; sparse blotches and holes move
    it little), over region pixels at least 2 px from ink. A flat fill gives 0; a grating
    of amplitude A gives ∝ A at its scale.

    Parameters
    ----------
    sketch : (H, W) array_like
        The input sketch, float in [0, 1] (1 = paper) or ``uint8``.
    image : (H, W, 3) array_like
        The output, ``uint8`` RGB or float in [0, 1].
    regions : Regions or (H, W) array_like of int
        The segmentation of the input (0 = no region).
    scales : mapping of str to (float, float), optional
        Band-pass scales ``{name: (σ_fine, σ_coarse)}`` in px, 0 < σ_fine < σ_coarse;
        default :data:`TEXTURE_SCALES` (``grain`` and ``stroke``).
    ink : float, optional
        The ink threshold.

    Returns
    -------
    dict of str to float
        The energy per scale name; NaN for every scale without region pixels.

    Raises
    ------
    InputError
        A scale pair that is not 0 < σ_fine < σ_coarse.

    References
    ----------
    .. [1] TexSketch, §3.4.5 "Gabor Noise" (the paper-grain scale) and §3.4.3
       "Stochastic Primitives" (the stroke scale).
    .. [2] H. Knutsson and C.-F. Westin, "Normalized and differential convolution",
       Proc. CVPR 1993, 515–523.

    Examples
    --------
    A vertical grating of period 4 px is grain, not strokes; a flat fill has neither:

    >>> x = 0.5 + 0.1 * np.sin(np.pi / 2 * np.arange(48))
    >>> img = np.repeat(np.broadcast_to(x, (48, 48))[..., None], 3, axis=2)
    >>> e = texture_energy(np.ones((48, 48)), img, np.ones((48, 48), np.int32))
    >>> e["grain"] > 3 * e["stroke"] > 0
    True
    >>> flat = texture_energy(np.ones((48, 48)), np.full((48, 48, 3), 0.5),
    ...                       np.ones((48, 48), np.int32))
    >>> {k: round(v, 9) for k, v in flat.items()}
    {'grain': 0.0, 'stroke': 0.0}
    """
    scales = dict(TEXTURE_SCALES if scales is None else scales)
    z, core, clean = _residual(sketch, image, regions, ink)
    if not core.any():
        return {k: math.nan for k in scales}
    w = clean.astype(np.float32)
    out = {}
    for name, (s1, s2) in scales.items():
        if not 0 < s1 < s2:
            raise InputError(f"scales[{name!r}]: expected 0 < σ_fine < σ_coarse, got {(s1, s2)}")
        # normalised convolution: the ink, the paper and the artifacts left out are
        # missing data, not zero-valued pixels with edges around them
        g1, g2 = (cv2.GaussianBlur(z, (0, 0), s) / np.maximum(cv2.GaussianBlur(w, (0, 0), s),
                                                              1e-6) for s in (s1, s2))
        band = g1 - g2
        # a robust RMS (σ of a Gaussian = 1.4826 · median absolute value): sparse
        # blotches and holes are artifacts, not the style's texture
        out[name] = float(1.4826 * np.median(np.abs(band[core].astype(np.float64))))
    return out


#: Gabor bank of :func:`texture_statistics`: frequencies (cycles/px) × orientations.
GABOR_FREQUENCIES = (0.25, 0.125, 0.0625)
GABOR_ORIENTATIONS = 4


def texture_statistics(image: ArrayLike, *, sketch: ArrayLike | None = None,
                       regions: RegionsLike | None = None, ink: float = 0.5) -> FloatArray:
    """Gram matrix of Gabor response magnitudes of the luma, ``(K, K)`` float64.

    A zero-mean complex Gabor bank (:data:`GABOR_FREQUENCIES` × :data:`GABOR_ORIENTATIONS`
    orientations, ``skimage.filters.gabor_kernel``) filters the luma; the K response
    magnitudes form F (K × N) and G = F Fᵀ / N — the texture statistics of Gatys et al.
    [1]_, on a fixed filter bank instead of a network. With ``sketch`` and ``regions``
    the luma is that of :func:`texture_energy` (region means removed, lines blanked) and
    only the region pixels count, so the statistics describe the texture, not the drawing.

    Parameters
    ----------
    image : (H, W, 3) array_like
        An RGB image, ``uint8`` or float in [0, 1].
    sketch : (H, W) array_like, optional
        The input sketch; give it together with ``regions``.
    regions : Regions or (H, W) array_like of int, optional
        The segmentation of the input; give it together with ``sketch``.
    ink : float, optional
        The ink threshold (with ``sketch``).

    Returns
    -------
    (K, K) ndarray of float64
        The Gram matrix, K = 12 (3 frequencies × 4 orientations); symmetric, ≥ 0.

    Raises
    ------
    InputError
        Only one of ``sketch`` and ``regions``, or no region pixels.

    References
    ----------
    .. [1] L. A. Gatys, A. S. Ecker and M. Bethge, "Texture synthesis using
       convolutional neural networks", NeurIPS 28, 262–270, 2015.

    Examples
    --------
    A flat image has no texture at any frequency or orientation:

    >>> g = texture_statistics(np.full((16, 16, 3), 0.5))
    >>> g.shape, bool(np.abs(g).max() < 1e-9)
    ((12, 12), True)
    """
    if (sketch is None) != (regions is None):
        raise InputError("texture_statistics: give both sketch and regions, or neither")
    if sketch is None or regions is None:
        y = _luma(_rgb01(image)).astype(np.float32)
        m = np.ones(y.shape, bool)
    else:
        y, m, _ = _residual(sketch, image, regions, ink)
    if not m.any():
        raise InputError("regions: no region pixels to measure texture on")
    feats = []
    for f in GABOR_FREQUENCIES:
        for k in range(GABOR_ORIENTATIONS):
            ker = gabor_kernel(f, theta=math.pi * k / GABOR_ORIENTATIONS)
            re = (ker.real - ker.real.mean()).astype(np.float32)
            im = ker.imag.astype(np.float32)
            a = cv2.filter2D(y, -1, re, borderType=cv2.BORDER_REFLECT)
            b = cv2.filter2D(y, -1, im, borderType=cv2.BORDER_REFLECT)
            feats.append(np.hypot(a, b)[m])
    F = np.array(feats, np.float64)
    return F @ F.T / F.shape[1]


def gram_distance(g1: ArrayLike, g2: ArrayLike) -> float:
    """Normalised distance ‖G₁ − G₂‖_F / (‖G₁‖_F + ‖G₂‖_F) between two Gram matrices.

    0 for equal statistics (and for two textureless images), 1 between texture and a
    flat fill (whose Gram matrix is 0).

    Parameters
    ----------
    g1, g2 : (K, K) array_like
        Gram matrices, e.g. of :func:`texture_statistics`.

    Returns
    -------
    float
        The distance in [0, 1].

    References
    ----------
    .. [1] L. A. Gatys, A. S. Ecker and M. Bethge, "Texture synthesis using
       convolutional neural networks", NeurIPS 28, 262–270, 2015.

    Examples
    --------
    >>> gram_distance(np.eye(2), np.eye(2)), gram_distance(np.eye(2), np.zeros((2, 2)))
    (0.0, 1.0)
    >>> round(gram_distance(np.eye(2), 3 * np.eye(2)), 12)  # ‖2I‖ / (‖I‖ + ‖3I‖)
    0.5
    """
    a, b = np.asarray(g1, np.float64), np.asarray(g2, np.float64)
    den = np.linalg.norm(a) + np.linalg.norm(b)
    return 0.0 if den == 0 else float(np.linalg.norm(a - b) / den)


def style_diversity(images: Sequence[ArrayLike] | Mapping[str, ArrayLike], *,
                    sketch: ArrayLike | None = None,
                    regions: RegionsLike | None = None) -> float:
    """Mean pairwise :func:`gram_distance` between the style variants of one sketch.

    ``images`` are two or more outputs of the *same* sketch (e.g. base, cel, watercolor);
    with its ``sketch`` and ``regions`` the statistics are those of the region interiors
    (see :func:`texture_statistics`), which is what a style changes.

    Parameters
    ----------
    images : sequence or mapping of (H, W, 3) array_like
        The variants (a mapping's values, e.g. ``{style: image}``).
    sketch : (H, W) array_like, optional
        The input sketch; give it together with ``regions``.
    regions : Regions or (H, W) array_like of int, optional
        The segmentation of the input.

    Returns
    -------
    float
        The mean Gram distance over pairs, in [0, 1].

    Raises
    ------
    InputError
        Fewer than two images.

    References
    ----------
    .. [1] L. A. Gatys, A. S. Ecker and M. Bethge, "Texture synthesis using
       convolutional neural networks", NeurIPS 28, 262–270, 2015.
    .. [2] TexSketch, §5 "Style Controllability".

    Examples
    --------
    A textured image against itself and against a flat fill:

    >>> x = 0.5 + 0.2 * np.sin(np.pi / 4 * np.arange(32))
    >>> tex = np.repeat(np.broadcast_to(x, (32, 32))[..., None], 3, axis=2)
    >>> flat = np.full((32, 32, 3), 0.5)
    >>> style_diversity([tex, tex]), round(style_diversity({"tex": tex, "flat": flat}), 9)
    (0.0, 1.0)
    """
    imgs = list(images.values() if isinstance(images, Mapping) else images)
    if len(imgs) < 2:
        raise InputError(f"images: style diversity needs at least 2 variants, got {len(imgs)}")
    grams = [texture_statistics(im, sketch=sketch, regions=regions) for im in imgs]
    d = [gram_distance(grams[i], grams[j])
         for i in range(len(grams)) for j in range(i + 1, len(grams))]
    return float(np.mean(d))
