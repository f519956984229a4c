"""Label maps for the color tests: drawn partitions with known adjacency."""

from __future__ import annotations

import colorsys

import numpy as np
from skimage.color import deltaE_ciede2000, rgb2lab

from texsketch.segmentation import Regions


def voronoi(n, size=160, seed=0, line=2):
    """A Voronoi partition of ``n`` cells separated by unassigned lines ``line`` px wide."""
    rng = np.random.default_rng(seed)
    pts = rng.uniform(0, size, (n, 2))
    yy, xx = np.mgrid[:size, :size]
    d = (yy[..., None] - pts[:, 0]) ** 2 + (xx[..., None] - pts[:, 1]) ** 2
    lab = (d.argmin(-1) + 1).astype(np.int32)
    if line:
        edge = np.zeros_like(lab, bool)
        edge[:-1] |= lab[:-1] != lab[1:]
        edge[:, :-1] |= lab[:, :-1] != lab[:, 1:]
        for _ in range(line - 1):
            edge[1:] |= edge[:-1].copy()
        lab[edge] = 0
    return Regions.from_labels(lab)


def grid(rows, cols, cell=12, line=1):
    """A ``rows × cols`` grid of equal square cells (many similar, adjacent regions)."""
    lab = np.zeros((rows * cell, cols * cell), np.int32)
    k = 1
    for i in range(rows):
        for j in range(cols):
            lab[i * cell + line : (i + 1) * cell, j * cell + line : (j + 1) * cell] = k
            k += 1
    return Regions.from_labels(lab)


def disk(lab, cy, cx, r, value):
    yy, xx = np.mgrid[: lab.shape[0], : lab.shape[1]]
    lab[(yy - cy) ** 2 + (xx - cx) ** 2 <= r * r] = value


def face():
    """A face (1) with two equal eyes (2, 3), a nose (4) on a background (5)."""
    lab = np.full((120, 120), 5, np.int32)
    disk(lab, 60, 60, 50, 1)
    disk(lab, 45, 40, 8, 2)
    disk(lab, 45, 80, 8, 3)
    lab[60:75, 55:65] = 4
    return Regions.from_labels(lab)


def hsl_lab(c):
    """Lab of a RegionColor through colorsys (an HSL→RGB independent of texsketch)."""
    rgb = colorsys.hls_to_rgb(c.h / 360.0, c.l, c.s)
    return rgb2lab(np.array(rgb, float).reshape(1, 1, 3)).reshape(3)


def ciede(c1, c2):
    return float(deltaE_ciede2000(hsl_lab(c1), hsl_lab(c2)))
