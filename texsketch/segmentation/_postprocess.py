"""The paper's post-processing of candidate regions (§3.1), shared by every back end.

"The resulting candidate masks are filtered based on their pixel area and image-border
adjacency, and are subsequently smoothed to remove aliasing artifacts."
"""

from __future__ import annotations

import numpy as np
from scipy import ndimage as ndi

from ..masks import smooth_labels
from ._settings import SegmentSettings

_D = SegmentSettings

__all__ = ["finalize_labels"]


def finalize_labels(
    labels: np.ndarray,
    *,
    min_area: int = _D.min_area,
    drop_border: bool = _D.drop_border,
    smooth_sigma: float = _D.smooth_sigma,
) -> np.ndarray:
    """Area filter, border-adjacency filter and smoothing (§3.1), then relabel 1..N.

    Parameters
    ----------
    labels : (H, W) ndarray of int
        Candidate regions, 0 = none.
    min_area : int
        Regions with fewer pixels are removed (set to 0).
    drop_border : bool
        Remove regions that touch the image border: they are background-dominated
        (the paper page around the drawing).
    smooth_sigma : float
        Gaussian σ of :func:`smooth_labels`; 0 disables smoothing.

    Returns
    -------
    (H, W) ndarray of int32
        Consecutive labels 1..N in order of first appearance in raster order.

    References
    ----------
    .. [1] TexSketch, §3.1 "Sketch Segmentation": "The resulting candidate masks are
       filtered based on their pixel area and image-border adjacency, and are subsequently
       smoothed to remove aliasing artifacts."

    Examples
    --------
    The page (label 5, on the border) and a 2-pixel speck (label 9) go, the square stays
    and becomes label 1:

    >>> lab = np.full((8, 8), 5, np.int32); lab[2:6, 2:6] = 3; lab[0, 7] = lab[7, 7] = 9
    >>> lab[1, 1:3] = 9
    >>> out = finalize_labels(lab, min_area=4, smooth_sigma=0)
    >>> np.unique(out).tolist(), int((out == 1).sum())
    ([0, 1], 16)
    """
    cfg = SegmentSettings(min_area=min_area, drop_border=drop_border, smooth_sigma=smooth_sigma)
    min_area = cfg.min_area
    lab = np.asarray(labels).astype(np.int32, copy=True)
    if cfg.drop_border and lab.size:
        border = np.unique(np.concatenate([lab[0], lab[-1], lab[:, 0], lab[:, -1]]))
        lab[np.isin(lab, border[border > 0])] = 0
    lab = smooth_labels(lab, sigma=cfg.smooth_sigma)
    if min_area > 0 and lab.max() > 0:
        areas = np.bincount(lab.ravel())
        lab[areas[lab] < min_area] = 0
    # number labels by first appearance in raster order: the first row of each bounding
    # box, then the first pixel of the label in that row
    firsts = []
    for i, sl in enumerate(ndi.find_objects(lab), start=1):
        if sl is not None:
            y = sl[0].start
            x = sl[1].start + int(np.argmax(lab[y, sl[1]] == i))
            firsts.append((y, x, i))
    lut = np.zeros(int(lab.max()) + 1, np.int32)
    for k, (_, _, i) in enumerate(sorted(firsts), start=1):
        lut[i] = k
    out = lut[lab]
    return out
