"""Automatic metrics: offline proxies of the user study's five criteria (§4).

The study rates color consistency, aesthetics, semantic correctness, sketch fidelity and
artifact level. Without raters, ablations still need numbers; these are measurable
stand-ins, each computed from the input sketch, an output image and the sketch's regions
(segment the *input*, so other methods' outputs are measured on the same partition):

=====================  ===================================================  ============
metric                 what it measures                                     better
=====================  ===================================================  ============
``ink_kept``           fraction of input ink pixels still dark              higher
``edge_f``             edge F-measure, input lines vs output edges (±tol)   higher
``bleeding``           boundary-band pixels coloured like the neighbour     lower*
``holes``              region area in paper-white holes (≥ ``min_hole``)    lower
``coverage``           fraction of region area coloured (not paper)         higher
``colorfulness``       Hasler & Süsstrunk (2003) M3                         (style)
``contrast``           median CIEDE2000 between adjacent regions            higher
``texture_grain``      within-region luminance energy, fine scale           (style)
``texture_stroke``     within-region luminance energy, stroke scale         (style)
=====================  ===================================================  ============

\\* watercolor bleeds on purpose: compare bleeding within a style, not across styles.
``style_diversity`` compares the style variants of one sketch (Gram matrices of Gabor
responses). ``summarize`` gives a mean and a 95 % bootstrap interval per group.

Images are ``(H, W, 3) uint8`` RGB (or float in [0, 1]); sketches ``(H, W)`` float in
[0, 1] with 1 = paper white; a pixel is ink where the sketch is below ``ink`` (0.5).
"""

from __future__ import annotations

import math

import numpy as np
from scipy import ndimage as ndi

from .errors import InputError

__all__ = [
    "METRICS",
    "HIGHER_IS_BETTER",
    "ink_kept",
    "edge_f_measure",
    "bleeding",
    "white_holes",
    "coverage",
    "colorfulness",
    "adjacent_contrast",
    "texture_energy",
    "texture_statistics",
    "gram_distance",
    "style_diversity",
    "evaluate",
    "summarize",
    "bootstrap_ci",
    "summary_table",
    "load_output",
]

#: The per-image metrics :func:`evaluate` returns, in report order.
METRICS = ("ink_kept", "edge_f", "edge_precision", "edge_recall", "bleeding", "holes",
           "coverage", "colorfulness", "contrast", "texture_grain", "texture_stroke")
#: Direction of each metric (None: a property of the style, neither better nor worse).
HIGHER_IS_BETTER = {"ink_kept": True, "edge_f": True, "edge_precision": True,
                    "edge_recall": True, "bleeding": False, "holes": False, "coverage": True,
                    "colorfulness": None, "contrast": True, "texture_grain": None,
                    "texture_stroke": None}
#: Band-pass scales (σ_fine, σ_coarse) in px of the texture energies: paper grain / tooth
#: (periods ≈ 3–8 px) and strokes / stipples (≈ 8–25 px).
TEXTURE_SCALES = {"grain": (0.7, 2.0), "stroke": (2.0, 6.0)}
#: CIELAB of paper white, the reference of uncoloured pixels.
_WHITE_LAB = np.array([100.0, 0.0, 0.0])


# inputs ----------------------------------------------------------------------------------
def _rgb01(image, name="image") -> np.ndarray:
    a = np.asarray(image)
    if a.ndim != 3 or a.shape[2] not in (3, 4):
        raise InputError(f"{name}: expected an (H, W, 3) RGB image, got shape {a.shape}")
    a = a[..., :3]
    if a.dtype == np.uint8:
        return a.astype(np.float64) / 255.0
    if a.dtype == np.uint16:
        return a.astype(np.float64) / 65535.0
    a = np.asarray(a, np.float64)
    if not np.isfinite(a).all():
        raise InputError(f"{name}: contains NaN or infinite values")
    return np.clip(a, 0.0, 1.0)


def _gray01(sketch, shape, name="sketch") -> np.ndarray:
    s = np.asarray(sketch, np.float64)
    if s.ndim == 3:  # an RGB sketch: its luminance
        s = s[..., :3] @ np.array([0.299, 0.587, 0.114])
    if s.shape != tuple(shape):
        raise InputError(f"{name}: shape {s.shape} does not match the image {tuple(shape)}")
    if np.asarray(sketch).dtype == np.uint8:
        s = s / 255.0
    return s


def _labels(regions, shape) -> np.ndarray:
    lab = np.asarray(getattr(regions, "labels", regions))
    if lab.shape != tuple(shape):
        raise InputError(f"regions: shape {lab.shape} does not match the image {tuple(shape)}")
    if not np.issubdtype(lab.dtype, np.integer):
        raise InputError(f"regions: expected an integer label map, got dtype {lab.dtype}")
    return lab.astype(np.int32)


_LAB_CACHE: dict = {}


def _lab(rgb01) -> np.ndarray:
    """CIELAB of an RGB image; the last image's result is kept (``evaluate`` asks for the
    same image's Lab in several metrics)."""
    import hashlib

    from skimage.color import rgb2lab

    key = (rgb01.shape, hashlib.blake2b(np.ascontiguousarray(rgb01).tobytes(),
                                        digest_size=16).digest())
    if key not in _LAB_CACHE:
        _LAB_CACHE.clear()
        _LAB_CACHE[key] = rgb2lab(rgb01)
        _LAB_CACHE[key].setflags(write=False)
    return _LAB_CACHE[key]


def _ink(sketch, ink: float, grow: int = 0) -> np.ndarray:
    m = sketch < ink
    if grow:
        m = ndi.binary_dilation(m, iterations=grow)
    return m


def _luma(rgb01) -> np.ndarray:
    """Rec. 601 luma in [0, 1]."""
    return rgb01 @ np.array([0.299, 0.587, 0.114])


def _region_refs(lab, labels, keep) -> dict[int, np.ndarray]:
    """Median CIELAB colour of each region over its ``keep`` pixels (all pixels if none)."""
    refs = {}
    for i, sl in enumerate(ndi.find_objects(labels), start=1):
        if sl is None:
            continue
        own = labels[sl] == i
        sel = own & keep[sl]
        if not sel.any():
            sel = own
        refs[i] = np.median(lab[sl][sel], axis=0)
    return refs


def _de(a, b) -> np.ndarray:
    from skimage.color import deltaE_ciede2000

    return deltaE_ciede2000(a, b)


# sketch fidelity -----------------------------------------------------------------------
def ink_kept(sketch, image, *, ink: float = 0.5) -> float:
    """Fraction of the input's ink pixels (sketch < ``ink``) whose output luma is < ``ink``.

    1.0 when every line survives (the §3.5 compositing multiplies the lines back), 0.0 when
    the output paints over all of them. NaN for a sketch without ink.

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


def _canny(gray, sigma):
    from skimage.feature import canny

    return canny(gray, sigma=sigma)


def edge_f_measure(sketch, image, *, tolerance: float = 2.0, sigma: float = 1.0) -> dict:
    """Edge F-measure between the input's lines and the output's edges.

    Canny edges (σ = ``sigma``) of the sketch and of the output's luma are matched with a
    distance ``tolerance`` in px (the usual boundary-benchmark relaxation): precision =
    output edges within the tolerance of an input edge, recall = input edges within the
    tolerance of an output edge, F = 2PR / (P + R). Recall is the fidelity of the lines;
    precision falls with edges the input does not have (texture, bleeding).

    Returns ``{"f": F, "precision": P, "recall": R}`` (NaN when the sketch has no edges;
    P = 1 when the output has none).
    """
    if not (tolerance >= 0 and math.isfinite(tolerance)):
        raise InputError(f"tolerance: expected a finite number ≥ 0, got {tolerance!r}")
    rgb = _rgb01(image)
    s = _gray01(sketch, rgb.shape[:2])
    e_in = _canny(s, sigma)
    e_out = _canny(_luma(rgb), sigma)
    if not e_in.any():
        return {"f": math.nan, "precision": math.nan, "recall": math.nan}
    d_in = ndi.distance_transform_edt(~e_in)
    d_out = ndi.distance_transform_edt(~e_out) if e_out.any() else np.full(s.shape, np.inf)
    p = float(np.mean(d_in[e_out] <= tolerance)) if e_out.any() else 1.0
    r = float(np.mean(d_out[e_in] <= tolerance))
    f = 0.0 if p + r == 0 else 2 * p * r / (p + r)
    return {"f": f, "precision": p, "recall": r}


# bleeding and artifacts ----------------------------------------------------------------
def _other_side(labels):
    """For every pixel, the label across the nearest region boundary (4-neighbour edges)
    and the distance to that boundary in px."""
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


def bleeding(sketch, image, regions, *, reach: float = 6.0, tolerance: float = 10.0,
             ink: float = 0.5) -> float:
    """Fraction of the pixels near region boundaries coloured like the region across.

    Every region's reference colour is its median CIELAB colour away from the boundaries
    (paper white for pixels outside every region). A pixel within ``reach`` px of a
    boundary (ink pixels excluded) *bleeds* when its CIEDE2000 difference to its own
    reference exceeds ``tolerance`` and it is closer to the reference of the region on the
    other side of the nearest boundary. 0 for a clean fill; watercolor bleeds on purpose.

    NaN when there are no boundary pixels to test.
    """
    rgb = _rgb01(image)
    s = _gray01(sketch, rgb.shape[:2])
    labels = _labels(regions, rgb.shape[:2])
    across, dist = _other_side(labels)
    if across is None:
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


def _paper_like(lab, tolerance):
    """CIEDE2000 to paper white ≤ ``tolerance``; only light pixels can be that close
    (ΔE00 ≥ |ΔL*| / S_L with S_L ≤ 1.7 near L* = 100), so only they are measured."""
    out = np.zeros(lab.shape[:-1], bool)
    light = lab[..., 0] >= 100.0 - 1.8 * tolerance
    if light.any():
        sub = lab[light]
        out[light] = _de(sub, np.broadcast_to(_WHITE_LAB, sub.shape)) <= tolerance
    return out


def white_holes(sketch, image, regions, *, min_hole: int = 9, tolerance: float = 5.0,
                ink: float = 0.5) -> float:
    """Fraction of the area of coloured regions lying in paper-white holes.

    A hole is a connected set (8-connectivity) of at least ``min_hole`` non-ink pixels of a
    region whose colour is within ``tolerance`` (CIEDE2000) of paper white, in a region
    whose own reference colour is not. Isolated light specks (grain) are not holes.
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


def coverage(sketch, image, regions, *, tolerance: float = 5.0, ink: float = 0.5) -> float:
    """Fraction of the region area (ink excluded) whose colour is not paper white
    (CIEDE2000 to white above ``tolerance``). 1.0 = every region pixel coloured."""
    rgb = _rgb01(image)
    s = _gray01(sketch, rgb.shape[:2])
    labels = _labels(regions, rgb.shape[:2])
    inside = (labels > 0) & ~_ink(s, ink, grow=1)
    if not inside.any():
        return math.nan
    return float(1.0 - np.mean(_paper_like(_lab(rgb[inside][None]), tolerance)))


# color -----------------------------------------------------------------------------------
def colorfulness(image) -> float:
    """Hasler & Süsstrunk (2003) colourfulness M3 on the 0–255 scale.

    rg = R − G, yb = ½(R + G) − B; M = √(σ_rg² + σ_yb²) + 0.3·√(μ_rg² + μ_yb²).
    0 for any gray image; ≈ 85.5 for flat pure red.

    >>> round(colorfulness(np.dstack([np.full((4, 4), 255), np.zeros((4, 4)),
    ...                                np.zeros((4, 4))]).astype(np.uint8)), 2)
    85.53
    """
    rgb = _rgb01(image) * 255.0
    r, g, b = rgb[..., 0], rgb[..., 1], rgb[..., 2]
    rg = r - g
    yb = 0.5 * (r + g) - b
    return float(np.hypot(rg.std(), yb.std()) + 0.3 * np.hypot(rg.mean(), yb.mean()))


def adjacent_contrast(sketch, image, regions, *, ink: float = 0.5) -> float:
    """Median CIEDE2000 difference between the colours of adjacent regions.

    Each region's colour is its median CIELAB colour (ink excluded); adjacency is that of
    :meth:`texsketch.segmentation.Regions.adjacency` (regions that touch or face each
    other across a line). NaN with fewer than two adjacent regions.
    """
    from .segmentation import Regions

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


# texture -----------------------------------------------------------------------------------
def _residual(sketch, image, regions, ink):
    """Luma with each region's mean removed, 0 on ink and outside regions, and the region
    pixels at least 2 px from ink (where texture is measured)."""
    rgb = _rgb01(image)
    s = _gray01(sketch, rgb.shape[:2])
    labels = _labels(regions, rgb.shape[:2])
    y = _luma(rgb)
    inside = (labels > 0) & ~_ink(s, ink, grow=1)
    n = int(labels.max()) + 1
    cnt = np.bincount(labels[inside], minlength=n)
    mean = np.bincount(labels[inside], weights=y[inside], minlength=n) / np.maximum(cnt, 1)
    z = np.where(inside, y - mean[labels], 0.0).astype(np.float32)
    core = ndi.binary_erosion(inside, iterations=2)
    return z, (core if core.any() else inside)


def texture_energy(sketch, image, regions, *, scales=None, ink: float = 0.5) -> dict:
    """Within-region luminance energy per scale (RMS of a band-pass, luma in [0, 1]).

    Each region's mean luma is removed first (so the steps between regions and the lines
    do not count), ink and the pixels outside regions are set to 0, and the result is
    filtered by a difference of Gaussians G(σ_fine) − G(σ_coarse) for each
    ``scales[name] = (σ_fine, σ_coarse)`` (default :data:`TEXTURE_SCALES`: ``grain`` and
    ``stroke``). The energy is the RMS over region pixels at least 2 px from ink.
    A flat fill gives 0; a grating of amplitude A gives ∝ A at its scale.
    """
    import cv2

    scales = dict(TEXTURE_SCALES if scales is None else scales)
    z, core = _residual(sketch, image, regions, ink)
    if not core.any():
        return {k: math.nan for k in scales}
    out = {}
    for name, (s1, s2) in scales.items():
        if not 0 < s1 < s2:
            raise InputError(f"scales[{name!r}]: expected 0 < σ_fine < σ_coarse, got {(s1, s2)}")
        band = cv2.GaussianBlur(z, (0, 0), s1) - cv2.GaussianBlur(z, (0, 0), s2)
        out[name] = float(np.sqrt(np.mean(band[core].astype(np.float64) ** 2)))
    return out


#: Gabor bank of :func:`texture_statistics`: frequencies (cycles/px) × orientations.
GABOR_FREQUENCIES = (0.25, 0.125, 0.0625)
GABOR_ORIENTATIONS = 4


def texture_statistics(image, *, sketch=None, regions=None, ink: float = 0.5) -> np.ndarray:
    """Gram matrix of Gabor response magnitudes of the luma, ``(K, K)`` float64.

    A zero-mean complex Gabor bank (:data:`GABOR_FREQUENCIES` × :data:`GABOR_ORIENTATIONS`
    orientations, ``skimage.filters.gabor_kernel``) filters the luma; the K response
    magnitudes form F (K × N) and G = F Fᵀ / N — the texture statistics of Gatys et al.,
    on a fixed filter bank instead of a network. With ``sketch`` and ``regions`` the luma
    is that of :func:`texture_energy` (region means removed, lines blanked) and only the
    region pixels count, so the statistics describe the texture, not the drawing.
    """
    import cv2
    from skimage.filters import gabor_kernel

    if (sketch is None) != (regions is None):
        raise InputError("texture_statistics: give both sketch and regions, or neither")
    if sketch is None:
        y = _luma(_rgb01(image)).astype(np.float32)
        m = np.ones(y.shape, bool)
    else:
        y, m = _residual(sketch, image, regions, ink)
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


def gram_distance(g1, g2) -> float:
    """Normalised distance ‖G₁ − G₂‖_F / (‖G₁‖_F + ‖G₂‖_F) in [0, 1]; 0 for equal
    statistics (and for two textureless images), 1 between texture and a flat fill."""
    g1, g2 = np.asarray(g1, np.float64), np.asarray(g2, np.float64)
    den = np.linalg.norm(g1) + np.linalg.norm(g2)
    return 0.0 if den == 0 else float(np.linalg.norm(g1 - g2) / den)


def style_diversity(images, *, sketch=None, regions=None) -> float:
    """Mean pairwise :func:`gram_distance` between the style variants of one sketch.

    ``images`` are two or more outputs of the *same* sketch (e.g. base, cel, watercolor);
    with its ``sketch`` and ``regions`` the statistics are those of the region interiors
    (see :func:`texture_statistics`), which is what a style changes.
    """
    images = list(images.values() if isinstance(images, dict) else images)
    if len(images) < 2:
        raise InputError(f"images: style diversity needs at least 2 variants, got {len(images)}")
    grams = [texture_statistics(im, sketch=sketch, regions=regions) for im in images]
    d = [gram_distance(grams[i], grams[j])
         for i in range(len(grams)) for j in range(i + 1, len(grams))]
    return float(np.mean(d))


# one image, many images ------------------------------------------------------------------
def evaluate(sketch, image, regions=None, *, ink: float = 0.5, tolerance: float = 2.0) -> dict:
    """Every per-image metric of :data:`METRICS` for one output of one sketch.

    ``regions`` is the segmentation of the *input* (default: ``texsketch.segment(sketch)``),
    so outputs of any method are measured on the same partition. An output of another size
    is resized to the sketch's (area interpolation) first.
    """
    import cv2

    from .io import load_sketch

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
        from .segmentation import segment

        regions = segment(s)
    e = edge_f_measure(s, img, tolerance=tolerance)
    tex = texture_energy(s, img, regions, ink=ink)
    return {
        "ink_kept": ink_kept(s, img, ink=ink),
        "edge_f": e["f"], "edge_precision": e["precision"], "edge_recall": e["recall"],
        "bleeding": bleeding(s, img, regions, ink=ink),
        "holes": white_holes(s, img, regions, ink=ink),
        "coverage": coverage(s, img, regions, ink=ink),
        "colorfulness": colorfulness(img),
        "contrast": adjacent_contrast(s, img, regions, ink=ink),
        "texture_grain": tex["grain"],
        "texture_stroke": tex["stroke"],
    }


def bootstrap_ci(values, *, level: float = 0.95, n_boot: int = 2000, seed: int = 0):
    """Mean and percentile-bootstrap interval ``(mean, lo, hi)`` of finite ``values``
    (``scipy.stats.bootstrap``); the interval is NaN with fewer than two values."""
    from scipy.stats import bootstrap

    v = np.asarray([x for x in values if x is not None and np.isfinite(x)], np.float64)
    if v.size == 0:
        return math.nan, math.nan, math.nan
    mean = float(v.mean())
    if v.size < 2 or np.all(v == v[0]):
        return (mean, mean, mean) if v.size >= 2 else (mean, math.nan, math.nan)
    res = bootstrap((v,), np.mean, confidence_level=level, n_resamples=n_boot,
                    method="percentile", random_state=np.random.default_rng(seed))
    return mean, float(res.confidence_interval.low), float(res.confidence_interval.high)


def summarize(rows, *, by=("method",), metrics=None, level: float = 0.95,
              n_boot: int = 2000, seed: int = 0) -> list[dict]:
    """Mean and bootstrap CI over images of each metric, per group of ``by`` keys.

    ``rows`` are dicts (one per image, e.g. :func:`evaluate` plus ``method``/``style``
    keys). Returns one dict per group and metric: the group keys, ``metric``, ``n``,
    ``mean``, ``lo``, ``hi``.
    """
    metrics = list(METRICS if metrics is None else metrics)
    groups: dict[tuple, list[dict]] = {}
    for r in rows:
        groups.setdefault(tuple(r.get(k) for k in by), []).append(r)
    out = []
    for key, rs in groups.items():
        for m in metrics:
            vals = [r.get(m) for r in rs]
            vals = [float(v) for v in vals if v is not None and np.isfinite(float(v))]
            mean, lo, hi = bootstrap_ci(vals, level=level, n_boot=n_boot, seed=seed)
            out.append({**dict(zip(by, key, strict=True)), "metric": m, "n": len(vals),
                        "mean": mean, "lo": lo, "hi": hi})
    return out


def load_output(path, *, shape=None) -> np.ndarray:
    """An output image file as ``(H, W, 3) uint8`` RGB (transparency composited on white),
    resized to ``shape`` (area interpolation) when given and different."""
    from pathlib import Path

    import cv2

    from .io import _read_file

    a = np.asarray(_read_file(Path(path), None), np.float32)
    if a.ndim == 2:
        a = np.repeat(a[..., None], 3, axis=2)
    if a.shape[2] == 2:  # gray + alpha
        a = np.concatenate([np.repeat(a[..., :1], 3, axis=2), a[..., 1:]], axis=2)
    if a.shape[2] == 4:
        a = a[..., :3] * a[..., 3:] + (1 - a[..., 3:])
    img = np.clip(np.rint(a[..., :3] * 255), 0, 255).astype(np.uint8)
    if shape is not None and img.shape[:2] != tuple(shape):
        img = cv2.resize(img, (shape[1], shape[0]), interpolation=cv2.INTER_AREA)
    return img


def summary_table(summary, *, metrics=None) -> str:
    """A plain-text table of :func:`summarize` output: one row per group, the mean of
    each metric (``[lo, hi]`` omitted; they are in the CSV)."""
    keys = [k for k in ("method", "style") if summary and k in summary[0]]
    groups: dict[tuple, dict] = {}
    for r in summary:
        groups.setdefault(tuple(r.get(k) for k in keys), {})[r["metric"]] = r["mean"]
    cols = list(metrics) if metrics else list(dict.fromkeys(r["metric"] for r in summary))
    head = [*keys, *cols]
    body = [[*map(str, g), *(f"{v[c]:.3f}" if c in v and np.isfinite(v[c]) else "-"
                             for c in cols)] for g, v in groups.items()]
    width = [max(len(str(x)) for x in col) for col in zip(head, *body, strict=True)]
    lines = ["  ".join(str(x).ljust(w) for x, w in zip(row, width, strict=True)).rstrip()
             for row in [head, *body]]
    return "\n".join(lines)
