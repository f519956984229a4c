"""The paper's constants, in one place, named as the paper names them.

Every stage takes these as keyword defaults; change them per call, never here.
Section numbers refer to ``paper/texsketch.tex``.
"""

from __future__ import annotations

import math

__all__ = ["GAMMA", "SIGMA", "ALPHA_RANGE", "KMEANS_K", "TAU_P", "DIR_SAMPLE_OFFSET",
           "STUDY_PARTICIPANTS", "STUDY_SAMPLES", "STUDY_SCALE", "RING_RADIUS",
           "CURV_FALLBACK", "CURV_SMOOTH", "SPAN_RADIUS", "BOX_BLUR", "SHADOW_MODES",
           "HOLE_FRACTION"]

# §3.3 Geometric feature extraction ------------------------------------------------
#: Power-law contrast of the distance fields M_global and M_interior (§3.3.1).
GAMMA = 0.5
#: Structural decay σ of the falloff w(d) = exp(-d/σ) (§3.3, §3.3.3: σ = 60.0).
SIGMA = 60.0
#: Range of the random light orientation α ~ U(0, 2π) (§3.3.3).
ALPHA_RANGE = (0.0, 2.0 * math.pi)
#: Number of k-means branches of the ring intersection (§3.3.2: k = 2).
KMEANS_K = 2

# §3.4 Procedural stylization ------------------------------------------------------
#: Primitive spawning threshold τ_p: a lattice cell spawns when h(x_ij) < τ_p (§3.4.3).
TAU_P = 0.8
#: Offset of the direction-field sample position p' = p - ½·u(p) (§3.4.1).
DIR_SAMPLE_OFFSET = 0.5

# §4 User study ----------------------------------------------------------------------
#: Participants C and sketches per participant of the paper's study (§4).
STUDY_PARTICIPANTS = 40
STUDY_SAMPLES = 15
#: The five-point rating scale of §4.
STUDY_SCALE = {1: "poor", 2: "fair", 3: "average", 4: "good", 5: "excellent"}

# §3.3 choices where the paper gives no value (documented in docs/geometry.md) -------
#: Ring radius R of the ring-intersection curvature (§3.3.2), in pixels.
RING_RADIUS = 6.0
#: Curvature given to boundary pixels whose ring meets the contour in fewer than two
#: branches (line ends, regions smaller than the ring): that of a cusp, θ = 0.
CURV_FALLBACK = 1.0
#: Radius over which the boundary curvature is averaged along the contour before it is
#: propagated (0 = the per-pixel ring-intersection values).
CURV_SMOOTH = 2.0
#: L_e of M_interior (§3.3.1) is pooled (max) over the boundary pixels within this radius.
SPAN_RADIUS = 3.0
#: Side of the "small box blur" applied to the propagated fields (§3.3), in pixels.
BOX_BLUR = 5

# §3.3 deviations from the paper, each with an off switch (docs/geometry.md) ----------
#: The paper's shadow proxy s_e = |n·L| (Eq. 7); ``"signed"`` is the half-Lambert
#: s_e = (1 + n·L) / 2 with n the inward normal, so one side of a region is lit.
SHADOW_MODES = ("abs", "signed")
#: Enclosed holes (seeds, eyes, buttons) smaller than this fraction of the enclosing
#: region's area are not boundaries of that region for its fields (0 = the paper: every
#: hole's outline is part of E).
HOLE_FRACTION = 0.05
