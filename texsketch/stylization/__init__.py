"""§3.4 Procedural stylization: the NumPy mirror of the OSL shader in ``osl/``.

One function per shader component, with the parameter names and defaults of the OSL
source, and 32-bit integer hashing so that noise is reproducible bit for bit.
"""

from ._hash import hash2, hash3, lowbias32, to_unit
from ._media import (
    drybrush,
    granulation,
    hatch_layer,
    limit_palette,
    marker_layer,
    screen_dots,
    value_lightness,
)
from ._noise import fbm, gabor_geometry, gabor_kernel, gabor_noise, multi_gabor, simplex2
from ._primitives import (
    direction_angle,
    direction_vectors,
    dot_layer,
    quantize,
    remap,
    sample_position,
    smooth_quantize,
    stroke_layer,
    warp,
    warp_coords,
)
from ._shader import (
    Layers,
    ShaderInputs,
    bilinear_reflect,
    prepare,
    shade,
    shader_seeds,
    stylize,
    warp_maps,
)

__all__ = [
    "stylize",
    "prepare",
    "shade",
    "ShaderInputs",
    "bilinear_reflect",
    "Layers",
    "direction_angle",
    "gabor_geometry",
    "direction_vectors",
    "sample_position",
    "warp_coords",
    "warp",
    "dot_layer",
    "stroke_layer",
    "quantize",
    "smooth_quantize",
    "remap",
    "simplex2",
    "fbm",
    "gabor_kernel",
    "gabor_noise",
    "multi_gabor",
    "lowbias32",
    "hash2",
    "hash3",
    "to_unit",
    "shader_seeds",
    "warp_maps",
    "hatch_layer",
    "marker_layer",
    "screen_dots",
    "limit_palette",
    "value_lightness",
    "drybrush",
    "granulation",
]
