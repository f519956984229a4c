"""§3.3 Geometric feature extraction: nearest boundary (JFA / EDT) and descriptor fields.

``describe(regions)`` computes every field of §3.3 for every region and returns
:class:`Fields`; the building blocks are public for ablations and checks.
"""

from ._boundary import BoundaryFeatures, boundary_features, curvature_from_angle
from ._describe import describe, falloff, fill_small_holes, light_angle_from_seed
from ._fields import Fields
from ._nearest import JFA_PASSES, NEAREST_METHODS, inner_boundary, jump_flood, nearest_boundary
from ._settings import KMEANS, MAX_RADIUS, DescribeSettings

__all__ = [
    "describe",
    "DescribeSettings",
    "NEAREST_METHODS",
    "JFA_PASSES",
    "KMEANS",
    "MAX_RADIUS",
    "Fields",
    "jump_flood",
    "nearest_boundary",
    "inner_boundary",
    "boundary_features",
    "BoundaryFeatures",
    "curvature_from_angle",
    "falloff",
    "light_angle_from_seed",
    "fill_small_holes",
]
