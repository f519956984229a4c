"""The sketch reader of the color planners.

Sketches go through :func:`texsketch.io.load_sketch`; color images (reference and
scribble) through :func:`texsketch.io.read_rgb`.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from ..io import SketchSource, load_sketch

__all__ = ["SketchSource", "as_sketch"]


def as_sketch(sketch: SketchSource) -> NDArray[np.float32]:
    """A ``(H, W) float32`` sketch in [0, 1] from an array or a path.

    Parameters
    ----------
    sketch : str, path-like or array_like
        Anything :func:`texsketch.io.load_sketch` reads.

    Returns
    -------
    (H, W) ndarray of float32
        The sketch, 1 = paper white.
    """
    return load_sketch(sketch)
