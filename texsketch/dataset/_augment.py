"""Deterministic sketch augmentations of a dataset sample, each draw recorded.

Two kinds, by where they act (the amounts are :class:`DatasetSettings` fields):

- **Aligned** (:func:`augment_sketch`: line width, wobble, rotation/scale/shear) change
  the sketch *before* colorization. The colored output, the flat colours and the label
  map are all computed from the augmented sketch, so the pair stays pixel-aligned.
- **Model input only** (:func:`degrade_input`: stroke dropout, gaps, paper noise, scan
  blur, JPEG) make a degraded copy of the (aligned) sketch for the model's input side;
  the target is still the clean sketch's colorization. Dropout and gaps would open
  regions and change the segmentation if they came first.

Each augmentation draws from its own seed, ``derive_seed(seed, name)``, so switching
one on or off never changes another's draw. Every function is pure: same sketch, same
settings, same seed, same bytes.
"""

from __future__ import annotations

import math
from typing import Any

import cv2
import numpy as np
from scipy.spatial import cKDTree

from ..seeds import derive_seed
from ._settings import DatasetSettings

__all__ = ["augment_sketch", "degrade_input", "line_width", "wobble", "affine",
           "dropout", "gaps", "paper_noise", "scan_blur", "jpeg"]

#: Wavelength of the wobble's displacement field, px (cells of its coarse noise).
WOBBLE_CELL = 24
#: Mean side of the Voronoi cells that cut the lines into pieces for dropout, px.
DROPOUT_CELL = 20
#: Radius range of one gap, px.
GAP_RADIUS = (1.5, 3.5)
#: Ink threshold: pixels darker than this are line pixels.
INK = 0.5


def _rng(seed: int, name: str) -> np.random.Generator:
    return np.random.default_rng(derive_seed(seed, name))


def line_width(img: np.ndarray, delta: float) -> np.ndarray:
    """Lines thickened (``delta > 0``) or thinned (``delta < 0``) by ``|delta|`` px.

    Grey-level erosion (thicker ink) or dilation (thinner) with a disk of radius
    ``|delta| / 2`` per side; a fractional radius blends the two nearest integer disks.

    Parameters
    ----------
    img : (H, W) ndarray of float32
        The sketch, 1 = paper.
    delta : float
        Change of the line width, px.

    Returns
    -------
    (H, W) ndarray of float32
        The sketch with the new line width.

    Examples
    --------
    >>> img = np.ones((9, 9), np.float32); img[:, 4] = 0.0   # a 1 px vertical line
    >>> int((line_width(img, 2.0) < 0.5).sum(axis=1)[4])      # now 3 px wide
    3
    """
    r = abs(float(delta)) / 2.0
    if r == 0.0:
        return img
    op = cv2.erode if delta > 0 else cv2.dilate

    def morph(k: int) -> np.ndarray:
        if k == 0:
            return img
        kernel = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * k + 1, 2 * k + 1))
        return op(img, kernel, borderType=cv2.BORDER_REPLICATE)

    lo, t = math.floor(r), r - math.floor(r)
    out = morph(lo)
    if t > 0:
        out = (1.0 - t) * out + t * morph(lo + 1)
    return out.astype(np.float32)


def wobble(img: np.ndarray, amplitude: float, rng: np.random.Generator) -> np.ndarray:
    """Strokes displaced by a smooth random warp of at most ``amplitude`` px.

    The displacement is bicubically interpolated Gaussian noise on a grid of
    :data:`WOBBLE_CELL` px, scaled so its largest magnitude is ``amplitude``; the sketch
    is resampled bilinearly, paper white outside.

    Parameters
    ----------
    img : (H, W) ndarray of float32
        The sketch, 1 = paper.
    amplitude : float
        Largest displacement, px.
    rng : numpy.random.Generator
        The draw.

    Returns
    -------
    (H, W) ndarray of float32
        The warped sketch.
    """
    h, w = img.shape
    gh, gw = h // WOBBLE_CELL + 2, w // WOBBLE_CELL + 2
    coarse = rng.standard_normal((2, gh, gw)).astype(np.float32)
    d = np.stack([cv2.resize(c, (w, h), interpolation=cv2.INTER_CUBIC) for c in coarse])
    peak = float(np.sqrt((d ** 2).sum(axis=0)).max())
    if amplitude <= 0 or peak == 0:
        return img
    d *= amplitude / peak
    yy, xx = np.mgrid[0:h, 0:w].astype(np.float32)
    return cv2.remap(img, xx + d[0], yy + d[1], cv2.INTER_LINEAR,
                     borderMode=cv2.BORDER_CONSTANT, borderValue=1.0)


def affine(img: np.ndarray, rotate: float, scale: float, shear: float) -> np.ndarray:
    """Rotation (degrees, counter-clockwise), scale and horizontal shear about the centre.

    Parameters
    ----------
    img : (H, W) ndarray of float32
        The sketch, 1 = paper.
    rotate : float
        Degrees.
    scale : float
        Scale factor (1 = none).
    shear : float
        Horizontal shear, x += shear · y.

    Returns
    -------
    (H, W) ndarray of float32
        The transformed sketch (bilinear), paper white where it uncovers the canvas.
    """
    if rotate == 0 and scale == 1 and shear == 0:
        return img
    h, w = img.shape
    c = np.array([(w - 1) / 2.0, (h - 1) / 2.0])
    a = math.radians(rotate)
    rot = np.array([[math.cos(a), math.sin(a)], [-math.sin(a), math.cos(a)]])
    m = scale * rot @ np.array([[1.0, shear], [0.0, 1.0]])
    t = c - m @ c
    return cv2.warpAffine(img, np.hstack([m, t[:, None]]), (w, h), flags=cv2.INTER_LINEAR,
                          borderMode=cv2.BORDER_CONSTANT, borderValue=1.0)


def dropout(img: np.ndarray, p: float, rng: np.random.Generator) -> np.ndarray:
    """Stroke pieces removed: the canvas is cut into random Voronoi cells (about
    :data:`DROPOUT_CELL` px), and the ink of each cell is erased with probability ``p``.

    Parameters
    ----------
    img : (H, W) ndarray of float32
        The sketch, 1 = paper.
    p : float
        Probability per cell.
    rng : numpy.random.Generator
        The draw.

    Returns
    -------
    (H, W) ndarray of float32
        The sketch with pieces of line missing.
    """
    h, w = img.shape
    n = max(1, round(h * w / DROPOUT_CELL ** 2))
    sites = rng.uniform((0, 0), (h, w), size=(n, 2))
    drop = rng.random(n) < p
    if p <= 0 or not drop.any():
        return img
    ink = np.argwhere(img < 1.0)
    if len(ink) == 0:
        return img
    _, cell = cKDTree(sites).query(ink)
    gone = ink[drop[cell]]
    out = img.copy()
    out[gone[:, 0], gone[:, 1]] = 1.0
    return out


def gaps(img: np.ndarray, count: int, rng: np.random.Generator) -> np.ndarray:
    """``count`` small gaps cut into the lines: discs of paper (radius in
    :data:`GAP_RADIUS`, soft edged) centred on random line pixels.

    Parameters
    ----------
    img : (H, W) ndarray of float32
        The sketch, 1 = paper.
    count : int
        Number of gaps.
    rng : numpy.random.Generator
        The draw.

    Returns
    -------
    (H, W) ndarray of float32
        The sketch with gaps.
    """
    ink = np.argwhere(img < INK)
    centres = ink[rng.integers(0, len(ink), count)] if len(ink) and count else ink[:0]
    radii = rng.uniform(*GAP_RADIUS, size=len(centres))
    if not len(centres):
        return img
    h, w = img.shape
    yy, xx = np.mgrid[0:h, 0:w]
    cover = np.zeros((h, w), np.float32)
    for (y, x), r in zip(centres, radii, strict=True):
        y0, y1, x0, x1 = max(0, y - 5), min(h, y + 6), max(0, x - 5), min(w, x + 6)
        d = np.hypot(yy[y0:y1, x0:x1] - y, xx[y0:y1, x0:x1] - x)
        cover[y0:y1, x0:x1] = np.maximum(cover[y0:y1, x0:x1], np.clip(r + 0.5 - d, 0, 1))
    return (img + (1.0 - img) * cover).astype(np.float32)


def paper_noise(img: np.ndarray, std: float, rng: np.random.Generator) -> np.ndarray:
    """Scanned-paper grain: Gaussian noise of ``std``, lightly smoothed (σ 0.7 px), added.

    Parameters
    ----------
    img : (H, W) ndarray of float32
        The sketch, 1 = paper.
    std : float
        Standard deviation of the added noise (intensity units).
    rng : numpy.random.Generator
        The draw.

    Returns
    -------
    (H, W) ndarray of float32
        The noisy sketch, clipped to [0, 1].
    """
    grain = cv2.GaussianBlur(rng.standard_normal(img.shape).astype(np.float32), (0, 0), 0.7)
    noise = grain * (std / max(float(grain.std()), 1e-6))
    return np.clip(img + noise, 0.0, 1.0).astype(np.float32)


def scan_blur(img: np.ndarray, sigma: float) -> np.ndarray:
    """Gaussian blur of ``sigma`` px (a soft scan), the border replicated."""
    if sigma <= 0:
        return img
    return cv2.GaussianBlur(img, (0, 0), sigma, borderType=cv2.BORDER_REPLICATE)


def jpeg(img: np.ndarray, quality: int) -> np.ndarray:
    """The sketch re-encoded as an 8-bit JPEG of ``quality`` and decoded again."""
    q = np.clip(np.rint(img * 255.0), 0, 255).astype(np.uint8)
    ok, data = cv2.imencode(".jpg", q, [cv2.IMWRITE_JPEG_QUALITY, int(quality)])
    back = cv2.imdecode(data, cv2.IMREAD_GRAYSCALE) if ok else None
    if back is None:  # pragma: no cover - OpenCV encodes any 8-bit gray image
        raise RuntimeError("JPEG encoding failed")
    return back.astype(np.float32) / 255.0


def augment_sketch(img: np.ndarray, settings: DatasetSettings,
                   seed: int) -> tuple[np.ndarray, dict[str, Any]]:
    """The aligned augmentations (applied before colorization), drawn from ``seed``.

    In this order: line width (Δ ∈ ±``aug_line_width``), wobble (amplitude ∈
    [0, ``aug_wobble``]), then one affine map (rotation ∈ ±``aug_rotate``°, scale ∈
    1 ± ``aug_scale``, shear ∈ ±``aug_shear``). Augmentations set to 0 are skipped
    and not recorded.

    Parameters
    ----------
    img : (H, W) ndarray of float32
        The (fitted) sketch, 1 = paper.
    settings : DatasetSettings
        The amounts.
    seed : int
        The sample's augmentation seed.

    Returns
    -------
    sketch : (H, W) ndarray of float32
        The augmented sketch (``img`` itself when nothing is on).
    record : dict
        The values drawn, by augmentation name (``line_width``, ``wobble``,
        ``rotate``, ``scale``, ``shear``).

    Examples
    --------
    >>> img = np.ones((64, 64), np.float32); img[20:44, 30:34] = 0.0
    >>> s = DatasetSettings(aug_rotate=10.0, aug_line_width=2.0)
    >>> out, rec = augment_sketch(img, s, seed=3)
    >>> sorted(rec), out.shape
    (['line_width', 'rotate', 'scale', 'shear'], (64, 64))
    >>> bool((augment_sketch(img, s, seed=3)[0] == out).all())
    True
    """
    rec: dict[str, Any] = {}
    if settings.aug_line_width:
        rec["line_width"] = float(_rng(seed, "line_width").uniform(-1, 1)
                                  * settings.aug_line_width)
        img = line_width(img, rec["line_width"])
    if settings.aug_wobble:
        rng = _rng(seed, "wobble")
        rec["wobble"] = float(rng.uniform(0, 1) * settings.aug_wobble)
        img = wobble(img, rec["wobble"], rng)
    if settings.aug_rotate or settings.aug_scale or settings.aug_shear:
        rng = _rng(seed, "affine")
        u = rng.uniform(-1, 1, size=3)
        rec["rotate"] = float(u[0] * settings.aug_rotate)
        rec["scale"] = float(1.0 + u[1] * settings.aug_scale)
        rec["shear"] = float(u[2] * settings.aug_shear)
        img = affine(img, rec["rotate"], rec["scale"], rec["shear"])
    return np.asarray(img, np.float32), rec


def degrade_input(img: np.ndarray, settings: DatasetSettings,
                  seed: int) -> tuple[np.ndarray, dict[str, Any]]:
    """The model-input augmentations, drawn from ``seed``: a degraded copy of the sketch.

    In this order: stroke dropout (p ∈ [0, ``aug_dropout``]), gaps (0 …
    ``aug_gaps``), scan blur (σ ∈ [0, ``aug_blur``]), paper noise (std ∈ [0,
    ``aug_noise``]), JPEG (quality ∈ [``aug_jpeg``, 95]). Augmentations set to 0 are
    skipped and not recorded.

    Parameters
    ----------
    img : (H, W) ndarray of float32
        The sketch the sample's outputs were computed from, 1 = paper.
    settings : DatasetSettings
        The amounts.
    seed : int
        The sample's augmentation seed.

    Returns
    -------
    input : (H, W) ndarray of float32
        The degraded sketch.
    record : dict
        The values drawn (``dropout``, ``gaps``, ``blur``, ``noise``, ``jpeg``).

    Examples
    --------
    >>> img = np.ones((64, 64), np.float32); img[10:54, 30:33] = 0.0
    >>> out, rec = degrade_input(img, DatasetSettings(aug_gaps=3, aug_jpeg=30), seed=1)
    >>> sorted(rec), bool((out > img).any())
    (['gaps', 'jpeg'], True)
    """
    rec: dict[str, Any] = {}
    if settings.aug_dropout:
        rng = _rng(seed, "dropout")
        rec["dropout"] = float(rng.uniform(0, 1) * settings.aug_dropout)
        img = dropout(img, rec["dropout"], rng)
    if settings.aug_gaps:
        rng = _rng(seed, "gaps")
        rec["gaps"] = int(rng.integers(0, settings.aug_gaps, endpoint=True))
        img = gaps(img, rec["gaps"], rng)
    if settings.aug_blur:
        rec["blur"] = float(_rng(seed, "blur").uniform(0, 1) * settings.aug_blur)
        img = scan_blur(img, rec["blur"])
    if settings.aug_noise:
        rng = _rng(seed, "noise")
        rec["noise"] = float(rng.uniform(0, 1) * settings.aug_noise)
        img = paper_noise(img, rec["noise"], rng)
    if settings.aug_jpeg:
        rec["jpeg"] = int(_rng(seed, "jpeg").integers(settings.aug_jpeg, 95, endpoint=True))
        img = jpeg(img, rec["jpeg"])
    return np.asarray(img, np.float32), rec
