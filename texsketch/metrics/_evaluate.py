"""Every metric of one output at once (:func:`evaluate`), and output files read for it."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import InputError
from ..io import load_sketch, read_image
from ..segmentation import segment
from ._artifacts import bleeding, blotches, color_noise, coverage, white_holes
from ._color import adjacent_contrast, colorfulness
from ._common import RegionsLike
from ._fidelity import line_fidelity
from ._texture import texture_energy

__all__ = ["METRICS", "HIGHER_IS_BETTER", "evaluate", "load_output"]

#: The per-image metrics :func:`evaluate` returns, in report order.
#: Each is validated on graded degradations (:func:`texsketch.metrics.validate`,
#: docs/metrics.md); ``ink_kept`` and the Canny edge F-measure failed that and are retired.
METRICS = ("line_fidelity", "bleeding", "blotches", "color_noise", "holes", "coverage",
           "colorfulness", "contrast", "texture_grain", "texture_stroke")
#: Direction of each metric (None: a property of the style, neither better nor worse).
HIGHER_IS_BETTER = {"line_fidelity": True, "bleeding": False, "blotches": False,
                    "color_noise": False, "holes": False, "coverage": True,
                    "colorfulness": None, "contrast": True, "texture_grain": None,
                    "texture_stroke": None}


def evaluate(sketch: ArrayLike | str | Path, image: ArrayLike,
             regions: RegionsLike | None = None, *, ink: float = 0.5) -> dict[str, float]:
    """Every per-image metric of :data:`METRICS` for one output of one sketch.

    ``regions`` is the segmentation of the *input*, so outputs of any method are measured
    on the same partition. An output of another size is resized to the sketch's (area
    interpolation) first; a gray output is taken as RGB.

    Parameters
    ----------
    sketch : (H, W) array_like, str or path-like
        The input sketch, anything :func:`texsketch.load_sketch` accepts.
    image : (H', W', 3) or (H', W') array_like
        The output, ``uint8`` or float in [0, 1].
    regions : Regions or (H, W) array_like of int, optional
        The segmentation of the input; default ``texsketch.segment(sketch)``.
    ink : float, optional
        The ink threshold of every metric.

    Returns
    -------
    dict of str to float
        ``{metric: value}`` for every name of :data:`METRICS`, in that order.

    Raises
    ------
    InputError
        An image that is not gray or RGB(A), or a bad sketch.

    References
    ----------
    .. [1] TexSketch, §4 "Results and Comparison": the five criteria of the user study
       (colour consistency, aesthetics, semantic correctness, sketch fidelity, artifact
       level) these metrics stand in for.

    Examples
    --------
    A square outlined in ink and filled red, the lines kept:

    >>> sk = np.ones((32, 32), np.float32); sk[8:24, 8:24] = 0; sk[10:22, 10:22] = 1
    >>> lab = np.zeros((32, 32), np.int32); lab[10:22, 10:22] = 1
    >>> img = np.repeat((sk * 255).astype(np.uint8)[..., None], 3, axis=2)
    >>> img[10:22, 10:22] = (220, 40, 40)
    >>> m = evaluate(sk, img, lab)
    >>> list(m) == list(METRICS)
    True
    >>> m["line_fidelity"], m["coverage"], m["holes"], m["bleeding"], m["blotches"]
    (1.0, 1.0, 0.0, 0.0, 0.0)
    """
    s = load_sketch(sketch)
    img = np.asarray(image)
    if img.ndim == 2:
        img = np.repeat(img[..., None], 3, axis=2)
    if img.ndim != 3 or img.shape[2] not in (3, 4):
        raise InputError(f"image: expected an (H, W, 3) RGB image, got shape {img.shape}")
    img = img[..., :3]
    if img.shape[:2] != s.shape:
        img = cv2.resize(np.ascontiguousarray(img), (s.shape[1], s.shape[0]),
                         interpolation=cv2.INTER_AREA)
    if regions is None:
        regions = segment(s)
    tex = texture_energy(s, img, regions, ink=ink)
    return {
        "line_fidelity": line_fidelity(s, img, ink=ink),
        "bleeding": bleeding(s, img, regions, ink=ink),
        "blotches": blotches(s, img, regions, ink=ink),
        "color_noise": color_noise(s, img, regions, ink=ink),
        "holes": white_holes(s, img, regions, ink=ink),
        "coverage": coverage(s, img, regions, ink=ink),
        "colorfulness": colorfulness(img, sketch=s, regions=regions, ink=ink),
        "contrast": adjacent_contrast(s, img, regions, ink=ink),
        "texture_grain": tex["grain"],
        "texture_stroke": tex["stroke"],
    }


def load_output(path: str | Path, *, shape: tuple[int, int] | None = None
                ) -> NDArray[np.uint8]:
    """An output image file as ``(H, W, 3) uint8`` RGB, transparency composited on white.

    Parameters
    ----------
    path : str or path-like
        An image file (PNG, JPEG, TIFF, BMP, WebP; gray, gray + alpha, palette, RGB or
        RGBA; 8 or 16 bit; EXIF orientation applied), read in colour.
    shape : (int, int), optional
        ``(H, W)`` to resize to (area interpolation) when the image has another size.

    Returns
    -------
    (H, W, 3) ndarray of uint8
        The RGB image.

    Raises
    ------
    InputError
        A missing, unreadable or too large file.

    Examples
    --------
    Half-transparent red over white paper is pink:

    >>> import tempfile
    >>> from texsketch.io import save_image
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     p = save_image(f"{tmp}/out.png", np.array([[[255, 0, 0, 128]]] * 2, np.uint8))
    ...     load_output(p).tolist(), load_output(p, shape=(4, 2)).shape
    ([[[255, 127, 127]], [[255, 127, 127]]], (4, 2, 3))
    """
    a = read_image(path)
    if a.ndim == 2:
        a = np.repeat(a[..., None], 3, axis=2)
    if a.shape[2] == 2:  # gray + alpha
        a = np.concatenate([np.repeat(a[..., :1], 3, axis=2), a[..., 1:]], axis=2)
    if a.shape[2] == 4:
        a = a[..., :3] * a[..., 3:] + (1 - a[..., 3:])
    img = np.clip(np.rint(a[..., :3] * 255), 0, 255).astype(np.uint8)
    if shape is not None and img.shape[:2] != tuple(shape):
        return np.asarray(cv2.resize(img, (shape[1], shape[0]), interpolation=cv2.INTER_AREA),
                          np.uint8)
    return img
