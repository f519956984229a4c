"""§3.5 Compositing and post-processing (the last lines of Algorithm 1).

Algorithm 1 ends with::

    s_c ← s_c ⊙ s                            each region layer × its anti-aliased mask
    I_c ← ScreenBlend({s_c})                 layers combined
    I_c ← ReplaceBlack(I_c)                  where no layer covers: paper white
    I_c ← I_c − MergedBoundary(S)            region outlines darkened
    I_c ← Composite(I_c, ForegroundMask ⊙ I)  the original line art blended back
"""

from __future__ import annotations

import bisect
from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._checks import check_field
from .errors import InputError
from .masks import mask_windows, soft_mask
from .memory import check_memory
from .styles import Style

__all__ = ["composite", "composite_maps", "apply_composite_maps", "screen"]


def screen(a: np.ndarray | float, b: np.ndarray | float) -> np.ndarray | float:
    """Screen blend 1 − (1 − a)(1 − b).

    Parameters
    ----------
    a, b : ndarray or float
        Values in [0, 1], broadcast together.

    Returns
    -------
    ndarray or float
        The blend: never darker than either input; screening with 0 changes nothing.

    References
    ----------
    .. [1] TexSketch, §3.5 "Compositing and Post-Processing", Algorithm 1 (ScreenBlend).

    Examples
    --------
    >>> float(screen(np.float32(0.5), np.float32(0.5)))
    0.75
    """
    return 1.0 - (1.0 - a) * (1.0 - b)


def _settings(mask_sigma: float, boundary_strength: float,
              line_blend: float) -> tuple[float, float, float]:
    """The three §3.5 settings, checked against the style's valid ranges."""
    ranges = Style.__dataclass_fields__
    return (check_field(ranges["mask_sigma"], mask_sigma),
            check_field(ranges["boundary_strength"], boundary_strength),
            check_field(ranges["line_blend"], line_blend))


def composite(
    sketch: ArrayLike,
    labels: ArrayLike,
    rgb: ArrayLike,
    *,
    mask_sigma: float = Style.mask_sigma,
    boundary_strength: float = Style.boundary_strength,
    line_blend: float = Style.line_blend,
    paper: Sequence[float] = (1.0, 1.0, 1.0),
) -> NDArray[np.uint8]:
    """Composite the stylized colour into the final image (§3.5).

    Each region's layer is multiplied by its anti-aliased mask, the layers are screened
    together, paper replaces what no layer covers, the merged region boundary is
    darkened and the original line art is multiplied back: the last lines of
    Algorithm 1 (see the module docstring).

    Parameters
    ----------
    sketch : (H, W) array_like
        The input line art in [0, 1], 1 = paper.
    labels : (H, W) array_like of int
        The region map the shader used (warped for watercolor).
    rgb : (H, W, 3) array_like
        The shader's colour for every pixel (:attr:`Layers.rgb`).
    mask_sigma : float
        σ of the anti-aliased region masks (``Style.mask_sigma``; the same valid range).
    boundary_strength : float
        How much the merged region boundary (the anti-aliased edges of all masks)
        is subtracted: outlines of the colour regions darken like pigment edges.
    line_blend : float
        Strength of the multiply blend of the original sketch over the result: 1 keeps
        every line exactly as dark as in the input.
    paper : sequence of float
        The paper colour (RGB in [0, 1]) that replaces black (uncovered) pixels.

    Returns
    -------
    (H, W, 3) ndarray of uint8
        The final image.

    Raises
    ------
    InputError
        Shapes that differ, a setting out of its range, or an image too large for memory.

    Notes
    -----
    §3.5's text speaks of "alpha-blended over-compositing" over a white canvas, while
    Algorithm 1 screens the layers together (ScreenBlend) and then replaces black;
    this follows Algorithm 1. ReplaceBlack adds paper in proportion to what the masks
    leave uncovered (a half-covered edge pixel is half paper). MergedBoundary, which
    the paper does not define, is 4·m·(1 − m) of every anti-aliased mask m (1 on the
    mask's edge, 0 away from it), subtracted with weight ``boundary_strength``;
    Composite(I_c, ForegroundMask ⊙ I) is a multiply blend of the sketch with weight
    ``line_blend``.

    References
    ----------
    .. [1] TexSketch, §3.5 "Compositing and Post-Processing", Algorithm 1 (lines 9–14).

    Examples
    --------
    >>> lab = np.zeros((16, 16), np.int32); lab[4:12, 4:12] = 1
    >>> rgb = np.zeros((16, 16, 3), np.float32); rgb[..., 0] = 1.0     # red everywhere
    >>> sketch = np.ones((16, 16), np.float32); sketch[3, :] = 0.0      # one black line
    >>> out = composite(sketch, lab, rgb)
    >>> out[8, 8].tolist(), out[0, 0].tolist(), out[3, 0].tolist()
    ([255, 0, 0], [255, 255, 255], [0, 0, 0])
    """
    mask_sigma, boundary_strength, line_blend = _settings(mask_sigma, boundary_strength,
                                                          line_blend)
    sketch = np.asarray(sketch, np.float32)
    labels = np.asarray(labels)
    rgb = np.asarray(rgb, np.float32)
    if sketch.shape != labels.shape or rgb.shape != (*labels.shape, 3):
        raise InputError(
            f"composite: shapes differ (sketch {sketch.shape}, labels {labels.shape}, "
            f"rgb {rgb.shape})"
        )
    check_memory("composite", labels.shape)
    h, w = labels.shape
    windows = mask_windows(labels, sigma=mask_sigma)
    out = np.empty((h, w, 3), np.uint8)
    ink = np.asarray(paper, np.float32)
    masks: dict[int, np.ndarray] = {}  # the masks of the windows the bands are inside
    # every step is per pixel and each pixel sees the regions in ascending order, as in
    # one pass over the image: the image goes in row bands, each region's mask is made
    # once, when the first band reaches its window, and dropped after its last row
    bands = _bands(h, w)
    starts = [r0 for r0, _ in bands]
    todo: list[list[tuple[int, tuple[slice, slice]]]] = [[] for _ in bands]
    for i, (ys, xs) in windows:  # ascending ids in every band's list
        for k in range(bisect.bisect_right(starts, ys.start) - 1,
                       bisect.bisect_left(starts, ys.stop)):
            todo[k].append((i, (ys, xs)))
    for (r0, r1), here in zip(bands, todo, strict=True):
        canvas = np.zeros((r1 - r0, w, 3), np.float32)
        cover = np.zeros((r1 - r0, w), np.float32)
        edges = np.zeros((r1 - r0, w), np.float32)
        for i, (ys, xs) in here:
            if i not in masks:
                masks[i] = soft_mask(labels, i, (ys, xs), sigma=mask_sigma)
            a, b = max(ys.start, r0), min(ys.stop, r1)
            m = masks[i][a - ys.start : b - ys.start]
            if ys.stop <= r1:
                del masks[i]
            rows = slice(a - r0, b - r0)
            # the operations of screen(canvas, rgb ⊙ m) and of 4·m·(1 − m), in place
            layer = rgb[a:b, xs] * m[..., None]  # s_c ⊙ s
            np.subtract(1.0, layer, out=layer)
            c = canvas[rows, xs]
            t = 1.0 - c
            t *= layer
            np.subtract(1.0, t, out=c)  # ScreenBlend
            cover[rows, xs] += m
            # MergedBoundary: 4·m·(1 − m) peaks (= 1) on the anti-aliased edge of every mask
            e = 4.0 * m
            e *= 1.0 - m
            np.maximum(edges[rows, xs], e, out=edges[rows, xs])
        np.clip(cover, 0.0, 1.0, out=cover)
        canvas += (1.0 - cover)[..., None] * ink  # ReplaceBlack
        edges *= cover
        canvas -= np.float32(boundary_strength) * edges[..., None] * canvas
        lines = 1.0 - np.float32(line_blend) * (1.0 - sketch[r0:r1])
        np.clip(canvas, 0.0, 1.0, out=canvas)
        canvas *= lines[..., None]
        canvas *= 255.0
        np.rint(canvas, out=canvas)
        out[r0:r1] = np.clip(canvas, 0, 255, out=canvas).astype(np.uint8)
    return out


def composite_maps(
    sketch: ArrayLike,
    labels: ArrayLike,
    *,
    mask_sigma: float = Style.mask_sigma,
    boundary_strength: float = Style.boundary_strength,
    line_blend: float = Style.line_blend,
    paper: Sequence[float] = (1.0, 1.0, 1.0),
) -> dict[str, NDArray[np.float32]]:
    """:func:`composite` as per-pixel maps, for a compositor that sees only the colour c.

    Every step of §3.5 after the shader depends on the colour c only through the screen
    of its masked copies, 1 − Π(1 − c·mᵢ) = e₁c − e₂c² + e₃c³ − …, where eₖ are the
    elementary symmetric polynomials of the masks mᵢ covering the pixel. The maps keep
    e₁..e₃ (a fourth overlapping mask adds at most e₄ ≤ (Σmᵢ/4)⁴ c⁴, negligible at a
    junction of soft masks), the paper added where the masks leave it uncovered, the
    share left after the boundary darkening and the line-art multiplier, so that
    ``clip((e₁ + (−e₂ + e₃c)c)c + paper, 0, 1) · keep · lines`` is the final colour
    (:func:`apply_composite_maps`; Blender's compositor evaluates the same nodes).

    Parameters
    ----------
    sketch : (H, W) array_like
        The input line art in [0, 1], 1 = paper.
    labels : (H, W) array_like of int
        The region map the shader used.
    mask_sigma : float
        σ of the anti-aliased region masks, as for :func:`composite`.
    boundary_strength : float
        Weight of the merged region boundary, as for :func:`composite`.
    line_blend : float
        Strength of the line art's multiply blend, as for :func:`composite`.
    paper : sequence of float
        The paper colour (RGB in [0, 1]).

    Returns
    -------
    dict of str to (H, W, 3) ndarray of float32
        ``masks`` (e₁, −e₂, e₃), ``paper`` ((1 − cover)·paper, RGB) and ``post``
        (1 − boundary_strength·edges·cover, the line-art multiplier, 0).

    Raises
    ------
    InputError
        As :func:`composite`.

    Examples
    --------
    >>> lab = np.zeros((16, 16), np.int32); lab[4:12, 4:12] = 1; lab[4:12, 8:12] = 2
    >>> rgb = np.full((16, 16, 3), 0.6, np.float32)
    >>> sketch = np.ones((16, 16), np.float32); sketch[3, :] = 0.0
    >>> maps = composite_maps(sketch, lab)
    >>> ref = composite(sketch, lab, rgb)
    >>> int(np.abs(apply_composite_maps(maps, rgb).astype(int) - ref).max())
    0
    """
    mask_sigma, boundary_strength, line_blend = _settings(mask_sigma, boundary_strength,
                                                          line_blend)
    sketch = np.asarray(sketch, np.float32)
    labels = np.asarray(labels)
    if sketch.shape != labels.shape:
        raise InputError(f"composite_maps: shapes differ (sketch {sketch.shape}, "
                         f"labels {labels.shape})")
    check_memory("composite", labels.shape)
    h, w = labels.shape
    e = np.zeros((3, h, w), np.float32)  # e1, e2, e3, updated highest degree first
    edges = np.zeros((h, w), np.float32)
    for i, (ys, xs) in mask_windows(labels, sigma=mask_sigma):
        m = soft_mask(labels, i, (ys, xs), sigma=mask_sigma)
        e1, e2, e3 = e[0, ys, xs], e[1, ys, xs], e[2, ys, xs]
        e3 += e2 * m
        e2 += e1 * m
        e1 += m
        edges[ys, xs] = np.maximum(edges[ys, xs], 4.0 * m * (1.0 - m))
    cover = np.clip(e[0], 0.0, 1.0)
    zero = np.zeros((h, w), np.float32)
    return {
        "masks": np.stack([e[0], -e[1], e[2]], -1),
        "paper": ((1.0 - cover)[..., None] * np.asarray(paper, np.float32)).astype(np.float32),
        "post": np.stack([1.0 - np.float32(boundary_strength) * edges * cover,
                          1.0 - np.float32(line_blend) * (1.0 - sketch), zero], -1),
    }


def apply_composite_maps(maps: dict[str, np.ndarray], rgb: ArrayLike) -> NDArray[np.uint8]:
    """The final image from :func:`composite_maps` and the shader's colour (the nodes of
    the exported ``.blend``'s compositor, in NumPy).

    Parameters
    ----------
    maps : dict
        From :func:`composite_maps`.
    rgb : (H, W, 3) array_like
        The shader's colour.

    Returns
    -------
    (H, W, 3) ndarray of uint8
        The image; equal to :func:`composite`'s but where four or more masks overlap.

    Examples
    --------
    One region, no lines: the colour inside, paper outside.

    >>> lab = np.zeros((12, 12), np.int32); lab[2:10, 2:10] = 1
    >>> maps = composite_maps(np.ones((12, 12)), lab)
    >>> out = apply_composite_maps(maps, np.full((12, 12, 3), 0.2, np.float32))
    >>> out[6, 6].tolist(), out[0, 0].tolist()
    ([51, 51, 51], [255, 255, 255])
    """
    c = np.asarray(rgb, np.float32)
    m, post = maps["masks"], maps["post"]
    canvas = ((m[..., 2:3] * c + m[..., 1:2]) * c + m[..., 0:1]) * c + maps["paper"]
    o = np.clip(canvas * post[..., 0:1], 0.0, 1.0) * post[..., 1:2]
    return np.clip(np.rint(o * 255.0), 0, 255).astype(np.uint8)


#: Pixels per row band of the per-pixel steps of :func:`composite`.
_BAND_PIXELS = 1 << 16


def _bands(h: int, w: int) -> list[tuple[int, int]]:
    """Row bands ``[(y0, y1), ...]`` of about :data:`_BAND_PIXELS` each covering ``h`` rows."""
    n = max(1, min(h, (h * w) // _BAND_PIXELS))
    edges = [round(i * h / n) for i in range(n + 1)]
    return list(zip(edges[:-1], edges[1:], strict=True))
