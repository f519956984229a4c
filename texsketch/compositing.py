"""§3.5 Compositing and post-processing (the last lines of Algorithm 1).

Algorithm 1 ends with::

    s_c ← s_c ⊙ s                            each region layer × its anti-aliased mask
    I_c ← ScreenBlend({s_c})                 layers combined
    I_c ← ReplaceBlack(I_c)                  where no layer covers: paper white
    I_c ← I_c − MergedBoundary(S)            region outlines darkened
    I_c ← Composite(I_c, ForegroundMask ⊙ I)  the original line art blended back
"""

from __future__ import annotations

import numpy as np

from ._checks import check_field
from .errors import InputError
from .masks import soft_masks
from .memory import check_memory
from .styles import Style

__all__ = ["composite", "screen"]


def screen(a, b):
    """Screen blend 1 − (1 − a)(1 − b).

    >>> float(screen(np.float32(0.5), np.float32(0.5)))
    0.75
    """
    return 1.0 - (1.0 - a) * (1.0 - b)


def composite(
    sketch,
    labels,
    rgb,
    *,
    mask_sigma: float = Style.mask_sigma,
    boundary_strength: float = Style.boundary_strength,
    line_blend: float = Style.line_blend,
    paper=(1.0, 1.0, 1.0),
) -> np.ndarray:
    """Composite the stylized colour into the final image (§3.5).

    Parameters
    ----------
    sketch : (H, W) ndarray
        The input line art in [0, 1], 1 = paper.
    labels : (H, W) ndarray of int
        The region map the shader used (warped for watercolor).
    rgb : (H, W, 3) ndarray
        The shader's colour for every pixel (:attr:`Layers.rgb`).
    mask_sigma : float
        σ of the anti-aliased region masks.
    boundary_strength : float
        How much the merged region boundary (the anti-aliased edges of all masks)
        is subtracted: outlines of the colour regions darken like pigment edges.
    line_blend : float
        Strength of the multiply blend of the original sketch over the result: 1 keeps
        every line exactly as dark as in the input.
    paper : RGB triple
        The paper colour that replaces black (uncovered) pixels.

    Returns
    -------
    (H, W, 3) ndarray of uint8
    """
    ranges = Style.__dataclass_fields__  # the same valid ranges as the style's
    mask_sigma = check_field(ranges["mask_sigma"], mask_sigma)
    boundary_strength = check_field(ranges["boundary_strength"], boundary_strength)
    line_blend = check_field(ranges["line_blend"], line_blend)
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
    canvas = np.zeros((h, w, 3), np.float32)
    cover = np.zeros((h, w), np.float32)
    edges = np.zeros((h, w), np.float32)
    for _, (ys, xs), m in soft_masks(labels, sigma=mask_sigma):
        layer = rgb[ys, xs] * m[..., None]  # s_c ⊙ s
        canvas[ys, xs] = screen(canvas[ys, xs], layer)
        cover[ys, xs] += m
        # MergedBoundary: 4·m·(1 − m) peaks (= 1) on the anti-aliased edge of every mask
        edges[ys, xs] = np.maximum(edges[ys, xs], 4.0 * m * (1.0 - m))
    cover = np.clip(cover, 0.0, 1.0)
    canvas += (1.0 - cover)[..., None] * np.asarray(paper, np.float32)  # ReplaceBlack
    canvas -= np.float32(boundary_strength) * (edges * cover)[..., None] * canvas
    lines = 1.0 - np.float32(line_blend) * (1.0 - sketch)
    out = np.clip(canvas, 0.0, 1.0) * lines[..., None]
    return np.clip(np.rint(out * 255.0), 0, 255).astype(np.uint8)
