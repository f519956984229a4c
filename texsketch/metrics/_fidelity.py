"""Sketch fidelity (§4): how much of the input's lines the output keeps."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike
from scipy import ndimage as ndi
from skimage.feature import canny

from ..errors import InputError
from ._common import _gray01, _luma, _rgb01

__all__ = ["ink_kept", "edge_f_measure"]


def ink_kept(sketch: ArrayLike, image: ArrayLike, *, ink: float = 0.5) -> float:
    """Fraction of the input's ink pixels whose output luma is still dark.

    A pixel is ink where the sketch is below ``ink``; it is kept where the output's
    Rec. 601 luma is below ``ink`` too. 1.0 when every line survives (the §3.5
    compositing multiplies the lines back), 0.0 when the output paints over all of them.

    Parameters
    ----------
    sketch : (H, W) array_like
        The input sketch, float in [0, 1] (1 = paper) or ``uint8``.
    image : (H, W, 3) array_like
        The output, ``uint8`` RGB or float in [0, 1].
    ink : float, optional
        The ink threshold on both sides.

    Returns
    -------
    float
        The kept fraction in [0, 1]; NaN for a sketch without ink.

    References
    ----------
    .. [1] TexSketch, §3.5 "Compositing and Post-Processing" (the lines overlaid on
       the composite) and §4 (the sketch-fidelity criterion of the user study).

    Examples
    --------
    >>> sk = np.ones((8, 8)); sk[4, :] = 0
    >>> out = np.full((8, 8, 3), 255, np.uint8); out[4, :4] = 0
    >>> ink_kept(sk, out)
    0.5
    """
    rgb = _rgb01(image)
    s = _gray01(sketch, rgb.shape[:2])
    m = s < ink
    if not m.any():
        return math.nan
    return float(np.mean(_luma(rgb)[m] < ink))


def edge_f_measure(sketch: ArrayLike, image: ArrayLike, *, tolerance: float = 2.0,
                   sigma: float = 1.0) -> dict[str, float]:
    """Edge F-measure between the input's lines and the output's edges.

    Canny edges (σ = ``sigma``) of the sketch and of the output's luma are matched with a
    distance ``tolerance`` in px (the usual boundary-benchmark relaxation [2]_):
    precision = output edges within the tolerance of an input edge, recall = input edges
    within the tolerance of an output edge, F = 2PR / (P + R). Recall is the fidelity of
    the lines; precision falls with edges the input does not have (texture, bleeding).

    Parameters
    ----------
    sketch : (H, W) array_like
        The input sketch, float in [0, 1] (1 = paper) or ``uint8``.
    image : (H, W, 3) array_like
        The output, ``uint8`` RGB or float in [0, 1].
    tolerance : float, optional
        Largest distance in px between matched edge pixels (finite, ≥ 0).
    sigma : float, optional
        Gaussian σ of the Canny detector [1]_, in px.

    Returns
    -------
    dict of str to float
        ``{"f": F, "precision": P, "recall": R}``; all NaN when the sketch has no edges,
        P = 1 when the output has none.

    Raises
    ------
    InputError
        A negative or non-finite ``tolerance``, or images of different sizes.

    References
    ----------
    .. [1] J. Canny, "A computational approach to edge detection", IEEE TPAMI 8(6),
       679–698, 1986.
    .. [2] D. R. Martin, C. C. Fowlkes and J. Malik, "Learning to detect natural image
       boundaries using local brightness, color, and texture cues", IEEE TPAMI 26(5),
       530–549, 2004 (the BSDS boundary benchmark).

    Examples
    --------
    A square drawn in ink, reproduced exactly, then not at all:

    >>> sk = np.ones((32, 32)); sk[8:24, 8:24] = 0
    >>> same = np.repeat((sk * 255).astype(np.uint8)[..., None], 3, axis=2)
    >>> edge_f_measure(sk, same)
    {'f': 1.0, 'precision': 1.0, 'recall': 1.0}
    >>> edge_f_measure(sk, np.full((32, 32, 3), 255, np.uint8))
    {'f': 0.0, 'precision': 1.0, 'recall': 0.0}
    """
    if not (tolerance >= 0 and math.isfinite(tolerance)):
        raise InputError(f"tolerance: expected a finite number ≥ 0, got {tolerance!r}")
    rgb = _rgb01(image)
    s = _gray01(sketch, rgb.shape[:2])
    e_in = canny(s, sigma=sigma)
    e_out = canny(_luma(rgb), sigma=sigma)
    if not e_in.any():
        return {"f": math.nan, "precision": math.nan, "recall": math.nan}
    d_in = ndi.distance_transform_edt(~e_in)
    d_out = ndi.distance_transform_edt(~e_out) if e_out.any() else np.full(s.shape, np.inf)
    p = float(np.mean(d_in[e_out] <= tolerance)) if e_out.any() else 1.0
    r = float(np.mean(d_out[e_in] <= tolerance))
    f = 0.0 if p + r == 0 else 2 * p * r / (p + r)
    return {"f": f, "precision": p, "recall": r}
