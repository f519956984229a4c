"""Frozen, validated settings of §3.3 :func:`~texsketch.geometry.describe`.

Each field carries its finite valid range in the metadata (checked in one place,
:class:`texsketch._checks.Settings`; NaN and ±inf are refused by name). Radii are in
pixels; their upper bounds keep the per-boundary-pixel neighbourhoods small (the PCA
disk has π·r² samples per boundary pixel), far above what any region needs.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .._checks import Settings, setting
from ..constants import (
    BOX_BLUR,
    CURV_FALLBACK,
    CURV_SMOOTH,
    GAMMA,
    HOLE_FRACTION,
    RING_RADIUS,
    SHADOW_MODES,
    SIGMA,
    SPAN_RADIUS,
)

__all__ = ["DescribeSettings", "MAX_RADIUS", "KMEANS", "NEAREST_METHODS", "JFA_PASSES"]

#: Nearest-seed back ends of :func:`nearest_boundary` and :func:`texsketch.geometry.describe`.
NEAREST_METHODS = ("edt", "jfa")

#: Pass schedules of :func:`jump_flood`: extra steps before / after the halving sequence
#: N/2, N/4, ..., 1 (Rong & Tan 2006; "1+JFA" and "JFA+2" are the usual error-reducing variants).
JFA_PASSES = {
    "jfa": ((), ()),
    "1+jfa": ((1,), ()),
    "jfa+1": ((), (1,)),
    "jfa+2": ((), (2, 1)),
    "1+jfa+2": ((1,), (2, 1)),
}

#: k-means back ends for the ring-intersection branches.
KMEANS = ("batched", "opencv")

#: Largest ring and PCA radius (px): the ring has ⌈4πR⌉ and the PCA disk about π·r²
#: samples per boundary pixel (the PCA radius defaults to the ring radius).
MAX_RADIUS = 32.0


@dataclass(frozen=True)
class DescribeSettings(Settings):
    """Every setting of :func:`~texsketch.geometry.describe` (§3.3) with its valid range."""

    where = "describe"

    light_angle: float | None = setting(
        None, -4 * math.pi, 4 * math.pi, "light angle α; None = drawn from the seed",
        units="rad", symbol="light α", ref="§3.3.3", optional=True, widget=(0, 6.28, 0.05, 0.8),
        why="§3.3.3 draws α ~ U(0, 2π): None draws it from the seed")
    sigma: float = setting(SIGMA, 0.0, 1e5, "falloff σ of w(d) = exp(−d/σ)", units="px",
                           symbol="σ", ref="§3.3 Eq. 1", paper=SIGMA, lo_open=True,
                           widget=(5, 200, 5))
    gamma: float = setting(GAMMA, 0.0, 16.0, "distance contrast γ of M_global and M_interior",
                           symbol="γ", ref="§3.3.1 Eq. 3–4", paper=GAMMA, lo_open=True,
                           widget=(0.1, 2, 0.05))
    ring_radius: float = setting(RING_RADIUS, 1.0, MAX_RADIUS,
                                 "ring radius R of the curvature's ring intersection",
                                 units="px", symbol="R", ref="§3.3.2", widget=(2, 16, 0.5),
                                 why="§3.3.2 gives no R; 6 px: small enough for the regions "
                                 "of a 512² sketch, large enough that the ring's digitisation "
                                 "error stays at ±0.05 (docs/geometry.md)")
    pca_radius: float | None = setting(None, 1.0, MAX_RADIUS,
                                       "local PCA radius; None = ring_radius", units="px",
                                       ref="§3.3.2", optional=True,
                                       why="§3.3.2 gives no radius; the ring's")
    nearest: str = setting("edt", choices=NEAREST_METHODS, ref="§3.3 (JFA)", paper="jfa",
                           doc="nearest-boundary back end: 'edt' SciPy's exact Euclidean "
                           "distance transform (exactly Eq. 2), 'jfa' the paper's Jump "
                           "Flooding (a GPU-friendly approximation)",
                           why="exact Eq. 2 and 2–3× faster than JFA on a CPU")
    passes: str = setting("jfa+2", choices=tuple(JFA_PASSES), doc="JFA pass schedule",
                          ref="§3.3", why="JFA+2 (Rong & Tan 2006) removes most of plain "
                          "JFA's errors; used only with nearest = 'jfa'")
    blur: int = setting(BOX_BLUR, 1, 255, "side of the box blur; odd, 1 = off", units="px",
                        ref="§3.3", integer=True, odd=True,
                        why="§3.3's 'small box blur' has no size; 5 px removes the Voronoi "
                        "seams")
    span_radius: float = setting(SPAN_RADIUS, 0.0, 64.0, "L_e pooled (max) over the boundary "
                                 "pixels within this radius; 0 = the literal Eq. 4",
                                 units="px", symbol="span radius", ref="§3.3.1 Eq. 4",
                                 paper=0.0, widget=(0, 10, 0.5),
                                 why="the literal L_e draws bright radial streaks")
    d_max: float | None = setting(None, 0.0, 1e6, "normaliser of M_global; None = the canvas "
                                  "diagonal", units="px", ref="§3.3.1 Eq. 3", lo_open=True,
                                  optional=True, why="§3.3.1: 'the maximum possible distance "
                                  "within the image canvas', its diagonal")
    curv_fallback: float = setting(CURV_FALLBACK, 0.0, 1.0,
                                   "curvature where the ring meets < 2 branches", ref="§3.3.2",
                                   why="§3.3.2 does not say; line ends and regions smaller "
                                   "than the ring get a cusp's value, θ = 0")
    curv_smooth: float = setting(CURV_SMOOTH, 0.0, 32.0,
                                 "radius of the curvature mean along the contour; 0 = the "
                                 "per-pixel values", units="px", symbol="curv smooth",
                                 ref="§3.3.2", paper=0.0, widget=(0, 8, 0.5),
                                 why="halves the ring's pixel-grid noise (radial streaks)")
    kmeans: str = setting("batched", choices=KMEANS,
                          doc="k-means back end of the ring intersection", ref="§3.3.2",
                          why="k-means (k = 2) of §3.3.2 batched over all boundary pixels; "
                          "'opencv' runs cv2.kmeans per pixel, slower, same branches")
    shadow: str = setting("abs", choices=SHADOW_MODES, ref="§3.3.3 Eq. 7", paper="abs",
                          doc="shadow proxy: 'abs' |n·L| (Eq. 7) or 'signed' half-Lambert "
                          "(1 + n·L)/2",
                          why="|n·L| darkens opposite sides alike; signed lights one side")
    hole_fraction: float = setting(HOLE_FRACTION, 0.0, 1.0,
                                   "holes below this fraction of a region are not its "
                                   "boundary; 0 = the paper",
                                   ref="§3.3 (E = the region's boundary)", paper=0.0,
                                   why="seeds, eyes and buttons would ring their region "
                                   "with shading")
