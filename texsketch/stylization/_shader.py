"""§3.4.6 HSL composition: the whole shader, one pass over per-pixel input maps.

The inputs are textures — flat base colour (H, S, L), region id and the four
descriptor fields — so the same function runs over the whole image at once, as the
OSL shader does per shading point.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .._checks import check_seed, read_only
from ..color import hsl_to_rgb
from ..errors import InputError
from ..masks import label_edges, smooth_labels
from ..memory import check_memory
from ._hash import hash2, to_unit
from ._noise import fbm, multi_gabor, simplex2
from ._primitives import (
    direction_angle,
    direction_vectors,
    dot_layer,
    remap,
    sample_position,
    smooth_quantize,
    stroke_layer,
    warp_coords,
)

__all__ = ["stylize", "shade", "prepare", "ShaderInputs", "Layers", "shader_seeds", "warp_maps",
           "bilinear_reflect"]


@dataclass(frozen=True)
class Layers:
    """What the shader produced, for compositing and for ablations.

    Attributes
    ----------
    rgb : (H, W, 3) float32
        The stylized colour of every pixel (before §3.5 compositing).
    labels : (H, W) int32
        The region map the shader used (warped for watercolor).
    hsl : tuple of (H, W) float32
        Final hue (degrees), saturation and lightness.
    components : dict of (H, W) float32
        Every factor of L(p) and every primitive layer, by name: ``grain``,
        ``shadow``, ``curv``, ``rim``, ``wash``, ``edge``, ``strokes``, ``dots``.
    seeds : dict
        The per-component seeds derived from the user seed.
    """

    rgb: np.ndarray
    labels: np.ndarray
    hsl: tuple
    components: dict = field(default_factory=dict)
    seeds: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        read_only([self.rgb, self.labels, self.hsl, self.components])


_COMPONENTS = ("gabor", "warp", "dots", "strokes", "dither", "mask_warp", "wash")


def shader_seeds(seed: int) -> dict[str, int]:
    """Per-component 31-bit seeds ξ from one user seed (numpy SeedSequence).

    >>> shader_seeds(0) == shader_seeds(0) and shader_seeds(0) != shader_seeds(1)
    True
    """
    words = np.random.SeedSequence([int(seed), 0x5EED]).generate_state(len(_COMPONENTS))
    return {k: int(w) & 0x7FFFFFFF for k, w in zip(_COMPONENTS, words, strict=True)}


def _lowres_noise(shape, fn, scale: float):
    """A low-frequency noise field evaluated on a grid 4× coarser than ``scale`` allows
    and bilinearly upsampled — indistinguishable for features ≥ 16 px, and ~10× faster."""
    import cv2

    h, w = shape
    step = max(1, min(8, int(scale // 4)))
    gy, gx = np.mgrid[0 : h + step : step, 0 : w + step : step].astype(np.float32)
    small = fn(gx, gy).astype(np.float32)
    big = cv2.resize(small, (small.shape[1] * step, small.shape[0] * step),
                     interpolation=cv2.INTER_LINEAR)
    off = step // 2  # cv2 aligns pixel centres; undo its half-cell shift
    return np.ascontiguousarray(big[off : off + h, off : off + w])


def warp_maps(labels, maps: dict, *, amplitude: float, scale: float, seed: int):
    """Warp the region map and the descriptor maps by a smooth noise displacement.

    The watercolor "segment mask is spatially warped to allow colors to diffuse both
    inward and outward from the original region boundaries" (§5): every input map is
    looked up at p + A·(fbm_x(p/scale), fbm_y(p/scale)) (nearest neighbour for labels).
    """
    import cv2

    h, w = labels.shape
    dx = _lowres_noise((h, w), lambda x, y: fbm(x / scale, y / scale, seed, octaves=2), scale)
    dy = _lowres_noise((h, w), lambda x, y: fbm(x / scale, y / scale, seed + 1, octaves=2),
                       scale)
    yy, xx = np.mgrid[0:h, 0:w].astype(np.float32)
    mx = xx + np.float32(amplitude) * dx
    my = yy + np.float32(amplitude) * dy
    lab = cv2.remap(labels.astype(np.float32), mx, my, cv2.INTER_NEAREST,
                    borderMode=cv2.BORDER_CONSTANT, borderValue=0).astype(np.int32)
    # pigment bleeds out over the paper and into neighbours, but the paper never opens
    # holes inside a region; then the soft-majority filter of §3.1 removes lone specks
    lab = np.where((lab == 0) & (labels > 0), labels, lab)
    lab = smooth_labels(lab, sigma=1.0)
    out = {k: cv2.remap(np.asarray(v, np.float32), mx, my, cv2.INTER_LINEAR,
                        borderMode=cv2.BORDER_REPLICATE) for k, v in maps.items()}
    return lab, out


def _edge_distance(labels):
    """Distance (px) from each pixel to the nearest edge of its own region."""
    import cv2

    edge = label_edges(labels)
    return cv2.distanceTransform((~edge).astype(np.uint8), cv2.DIST_L2, 3)


def _region_blur(values, labels, sigma: float):
    """Gaussian blur that does not mix regions: blur(v·m) / blur(m) per label set."""
    import cv2

    inside = (labels > 0).astype(np.float32)
    # neighbouring regions are separated by their shared boundary, where the fields are
    # ~equal anyway; normalising by the blurred mask keeps the paper from darkening edges
    num = cv2.GaussianBlur(np.asarray(values, np.float32) * inside, (0, 0), sigma)
    den = cv2.GaussianBlur(inside, (0, 0), sigma)
    return np.where(inside > 0, num / np.maximum(den, 1e-6), 0).astype(np.float32)


@dataclass(frozen=True)
class ShaderInputs:
    """Everything the per-pixel shader reads: the baked input textures of §3.4.

    All the work that is not per pixel is done here, once, in Python — the watercolor
    mask warp, region-restricted blurs, the edge distance transform, the low-resolution
    noise fields — so that the NumPy mirror (:func:`shade`) and the OSL shader rendered
    by Blender (:mod:`texsketch.render`) read identical inputs. Maps are (H, W) float32.
    """

    labels: np.ndarray  # region id per pixel (int32; warped for watercolor)
    hue: np.ndarray  # base H (degrees), S and L per pixel
    sat: np.ndarray
    light: np.ndarray
    dir_unit: np.ndarray  # a(p) = M_dir / 255 in [0, 1]
    dist: np.ndarray
    shadow: np.ndarray  # after the region-restricted blur of cel
    curv: np.ndarray
    edge_dist: np.ndarray  # distance to the region's own edge (0 unless edge pooling)
    warp_noise: np.ndarray  # s of warp(I, s, u, α) (1 where uniform)
    wash: np.ndarray  # raw low-frequency fBm (0 unless washes)
    seeds: dict


def prepare(regions, plan, fields, style="base", *, seed: int = 0) -> ShaderInputs:
    """Bake the shader's input textures (everything of §3.4 that is not per pixel)."""
    from ..styles import load_style

    seed = check_seed(seed)
    st = load_style(style)
    labels = np.asarray(regions.labels)
    check_memory("stylize", labels.shape)
    if fields.shape != labels.shape:
        raise InputError(f"fields: shape {fields.shape} does not match regions {labels.shape}")
    h, w = labels.shape
    seeds = shader_seeds(seed)
    maps = {"dist": fields.dist, "curv": fields.curv, "shadow": fields.shadow}
    # the direction field travels as unit vectors so warping never blends across ±π
    ux0, uy0 = np.cos(fields.dir), np.sin(fields.dir)
    maps.update(ux=ux0, uy=uy0)
    if st.mask_warp > 0:
        lab, maps = warp_maps(labels, maps, amplitude=st.mask_warp, scale=st.mask_warp_scale,
                              seed=seeds["mask_warp"])
        norm = np.maximum(np.hypot(maps["ux"], maps["uy"]), 1e-6)
        maps["ux"], maps["uy"] = maps["ux"] / norm, maps["uy"] / norm
    else:
        lab = labels
    phi = np.arctan2(maps["uy"], maps["ux"]).astype(np.float32)
    a = ((phi + np.float32(math.pi)) / np.float32(2 * math.pi)).astype(np.float32)  # M_dir/255
    H0, S0, L0 = plan.hsl_maps(lab)
    shadow, curv = maps["shadow"], maps["curv"]
    if st.field_blur > 0:  # smooth band edges (cel): blur within each region only
        shadow, curv = (_region_blur(v, lab, st.field_blur) for v in (shadow, curv))
    zeros = np.zeros((h, w), np.float32)
    if st.warp_noise_scale > 0:
        sc = st.warp_noise_scale
        s = _lowres_noise((h, w), lambda x, y: simplex2(x / sc, y / sc, seeds["warp"]), sc)
    else:
        s = np.ones((h, w), np.float32)
    wash = zeros
    if st.wash_octaves > 0:
        sc = st.wash_scale
        wash = _lowres_noise(
            (h, w), lambda x, y: fbm(x / sc, y / sc, seeds["wash"], octaves=st.wash_octaves), sc
        )
    edge = _edge_distance(lab) if st.edge_darkening > 0 else zeros
    f32 = np.float32
    return ShaderInputs(
        labels=np.asarray(lab, np.int32), hue=H0.astype(f32), sat=S0.astype(f32),
        light=L0.astype(f32), dir_unit=a, dist=np.asarray(maps["dist"], f32),
        shadow=np.asarray(shadow, f32), curv=np.asarray(curv, f32),
        edge_dist=np.asarray(edge, f32), warp_noise=np.asarray(s, f32),
        wash=np.asarray(wash, f32), seeds=seeds,
    )


def bilinear_reflect(image, x, y):
    """Bilinear lookup of ``image`` at (x, y) (column, row), edges mirrored once as
    ``cba|abc`` (OpenCV's BORDER_REFLECT) and clamped beyond, in plain float32
    arithmetic: the same per-pixel formula as the OSL shader (``cv2.remap`` quantises the
    weights to 1/32)."""
    img = np.asarray(image, np.float32)
    h, w = img.shape
    x = np.asarray(x, np.float32)
    y = np.asarray(y, np.float32)
    x0f, y0f = np.floor(x), np.floor(y)
    fx, fy = x - x0f, y - y0f
    x0, y0 = x0f.astype(np.intp), y0f.astype(np.intp)
    # mirror by padding (one reflection of up to min(h, w) pixels), clamp beyond it
    need = int(max(0, -x0.min(), x0.max() + 2 - w, -y0.min(), y0.max() + 2 - h))
    pad = min(need, h, w)
    padded = np.pad(img, pad, mode="symmetric") if pad else img
    row, rows = w + 2 * pad, h + 2 * pad
    xa, ya = x0 + pad, y0 + pad
    if need > pad:  # beyond one reflection: clamp the pair and its weight to the edge
        fx = np.where(xa < 0, np.float32(0.0), np.where(xa > row - 2, np.float32(1.0), fx))
        fy = np.where(ya < 0, np.float32(0.0), np.where(ya > rows - 2, np.float32(1.0), fy))
        xa, ya = np.clip(xa, 0, row - 2), np.clip(ya, 0, rows - 2)
    flat = padded.ravel()
    idx = ya * row + xa
    one = np.float32(1.0)
    top = (one - fx) * flat[idx] + fx * flat[idx + 1]
    bot = (one - fx) * flat[idx + row] + fx * flat[idx + row + 1]
    return ((one - fy) * top + fy * bot).astype(np.float32)


def stylize(regions, plan, fields, style="base", *, seed: int = 0) -> Layers:
    """Run the procedural shader over the whole image (§3.4).

    L(p) = L_0 · 𝒢(p) · M_shadow(p) · M_curv(p) (§3.4.6), each factor a field remapped to
    the range the style sets and quantised by Q(v, L) with dithering; the contour
    emphasis of M_dist (Algorithm 1 passes M_dist to Color) and, for watercolor, a
    low-frequency wash and edge pooling join the product. Stroke and dot layers
    then darken L where they lie, and S is raised with the primitive density.
    HSL → RGB once, at the end. This is :func:`shade` over :func:`prepare`'s inputs.

    Parameters
    ----------
    regions : Regions
    plan : ColorPlan
        A base colour for every region.
    fields : Fields
        Descriptor fields of the same shape (§3.3).
    style : str, path, Style or dict
        Anything :func:`texsketch.styles.load_style` accepts.
    seed : int
        Seed of all shader randomness (primitives, noise, dithering).

    Returns
    -------
    Layers
    """
    from ..styles import load_style

    st = load_style(style)
    return shade(prepare(regions, plan, fields, st, seed=seed), st)


def shade(inputs: ShaderInputs, style="base") -> Layers:
    """The per-pixel shader (the NumPy mirror of ``osl/texsketch.osl``) over baked inputs."""
    from ..styles import load_style

    st = load_style(style)
    inp = inputs
    lab = inp.labels
    h, w = lab.shape
    seeds = inp.seeds
    a = inp.dir_unit
    region = lab > 0
    H0, S0, L0 = inp.hue, inp.sat, inp.light
    dist = inp.dist
    yy, xx = np.mgrid[0:h, 0:w].astype(np.float32)
    theta = direction_angle(a)
    ux, uy = direction_vectors(a)
    comp = {}

    # §3.4.1–2, §3.4.5: Gabor grain at the direction-biased, warped position
    if any(wk != 0 for wk in st.gabor_weights) and st.grain_range[0] != st.grain_range[1]:
        grain = multi_gabor(
            (h, w), frequencies=st.gabor_frequencies, weights=st.gabor_weights,
            orientations=st.gabor_orientations, bandwidth=st.gabor_bandwidth,
            impulses_per_cell=st.gabor_impulses, seed=seeds["gabor"],
            direction=theta, follow=st.gabor_follow, n_orientations=st.gabor_orientation_bins,
        )
        px, py = sample_position(xx, yy, ux, uy, st.dir_offset)
        s = inp.warp_noise if st.warp_noise_scale > 0 else np.float32(1.0)
        px, py = warp_coords(px, py, ux, uy, s, st.warp_alpha)
        grain = bilinear_reflect(grain, px, py)
        comp["grain"] = remap(grain, -1, 1, *st.grain_range)
    else:
        grain = None
        comp["grain"] = np.ones((h, w), np.float32)

    # §3.4.4 quantised, dithered shading from the fields
    # per-pixel hash h(x, y): the row part broadcasts, so only the last round is per pixel
    cols, rows = np.arange(w)[None, :], np.arange(h)[:, None]
    dith = to_unit(hash2(cols, rows, seeds["dither"])) - np.float32(0.5)

    def q(v, levels):
        if levels < 2:
            return np.asarray(v, np.float32)
        step = 1.0 / (levels - 1)
        if st.dither > 0:
            v = np.clip(v + np.float32(st.dither * step) * dith, 0, 1)
        return smooth_quantize(v, levels, st.band_edge, mode=st.quantize_mode)

    comp["shadow"] = remap(q(inp.shadow, st.shadow_levels), 0, 1, *st.shadow_range)
    comp["curv"] = remap(q(inp.curv, st.curv_levels), 0, 1, *st.curv_range)
    comp["rim"] = remap(q(dist, st.dist_levels), 0, 1, *st.rim_range)

    L = L0 * comp["grain"] * comp["shadow"] * comp["curv"] * comp["rim"]
    if st.wash_octaves > 0:
        comp["wash"] = remap(np.clip(inp.wash * np.float32(1.6), -1, 1), -1, 1, *st.wash_range)
        L = L * comp["wash"]
    if st.edge_darkening > 0:
        comp["edge"] = 1 - np.float32(st.edge_darkening) * np.exp(
            -inp.edge_dist / np.float32(st.edge_width)
        ).astype(np.float32)
        L = L * comp["edge"]
    L = L * np.float32(st.lightness_scale)

    # §3.4.3 stochastic primitives
    strokes = stroke_layer(
        lab, a, spacing=st.stroke_spacing, tau_p=st.stroke_tau, length=st.stroke_length,
        width=st.stroke_width, eta=st.stroke_eta, min_length=st.stroke_min_length,
        taper=st.stroke_taper, seed=seeds["strokes"],
    )
    strokes *= 1 - np.float32(st.stroke_edge_bias) * np.clip(dist, 0, 1)
    dots = dot_layer(
        lab, spacing=st.dot_spacing, tau_p=st.dot_tau, eta=st.dot_eta, r0=st.dot_r0,
        noise_scale=st.dot_noise_scale, seed=seeds["dots"],
    )
    comp["strokes"], comp["dots"] = strokes, dots
    L = L * (1 - np.float32(st.stroke_strength) * strokes)
    L = L * (1 - np.float32(st.dot_strength) * dots)
    density = np.maximum(strokes, dots)
    S = S0 * np.float32(st.sat_scale) * remap(density, 0, 1, *st.sat_range)

    if st.tooth_strength > 0 and grain is not None:
        # crayon on toothy paper: wax misses the valleys of the grain, less so where
        # the artist presses harder (near the contours)
        t = np.clip((grain - np.float32(st.tooth_threshold)) / np.float32(1 - st.tooth_threshold),
                    0, 1)
        t *= np.float32(st.tooth_strength)
        t *= 1 - np.float32(st.tooth_edge_pressure) * (1 - np.clip(dist, 0, 1))
        t *= 1 - density  # primitives are pigment
        comp["tooth"] = t
        L = L + (1 - L) * t
        S = S * (1 - t)
    L = np.where(region, np.clip(L, *st.lightness_clip), 1.0).astype(np.float32)
    S = np.where(region, np.clip(S, 0, 1), 0.0).astype(np.float32)
    rgb = hsl_to_rgb(H0, S, L)
    return Layers(rgb=rgb, labels=lab, hsl=(H0, S, L), components=comp, seeds=seeds)
