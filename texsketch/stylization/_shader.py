"""§3.4.6 HSL composition: the whole shader, one pass over per-pixel input maps.

The inputs are textures — flat base colour (H, S, L), region id and the four
descriptor fields — so the same function runs over the whole image at once, as the
OSL shader does per shading point.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any, cast

import cv2
import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy import ndimage

from .._checks import read_only
from .._regions import Regions
from ..color import ColorPlan, hsl_to_rgb
from ..errors import InputError
from ..geometry import Fields
from ..masks import label_edges, smooth_labels
from ..memory import check_memory, texture_bytes
from ..seeds import check_seed, split_seed
from ..styles import Style, StyleLike, load_style
from ._hash import hash2, to_unit
from ._media import (
    drybrush,
    granulation,
    hatch_layer,
    limit_palette,
    marker_layer,
    screen_dots,
    value_lightness,
)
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

    Returned by :func:`stylize` and :func:`shade` (and by the Blender renderer,
    :func:`texsketch.render.render_layers`); its arrays are read-only.

    Parameters
    ----------
    rgb : (H, W, 3) ndarray of float32
        The stylized colour of every pixel in [0, 1] (before §3.5 compositing).
    labels : (H, W) ndarray of int32
        The region map the shader used (warped for watercolor).
    hsl : tuple of (H, W) ndarray of float32
        Final hue (degrees), saturation and lightness.
    components : dict of str to (H, W) ndarray of float32
        Every factor of L(p) and every primitive layer, by name: ``grain``,
        ``shadow``, ``curv``, ``rim``, ``wash``, ``edge``, ``tooth``, ``strokes``,
        ``dots`` (those the style uses); empty from the Blender renderer.
    seeds : dict of str to int
        The per-component seeds derived from the user seed (:func:`shader_seeds`).

    See Also
    --------
    stylize : Computes it.
    texsketch.compositing.composite : Turns it into the final image (§3.5).
    """

    rgb: np.ndarray
    labels: np.ndarray
    hsl: tuple[np.ndarray, np.ndarray, np.ndarray]
    components: dict[str, np.ndarray] = field(default_factory=dict)
    seeds: dict[str, int] = field(default_factory=dict)

    def __post_init__(self) -> None:
        read_only([self.rgb, self.labels, self.hsl, self.components])


# new components are appended: SeedSequence words are a prefix-stable stream, so the
# earlier components keep their seeds
_COMPONENTS = ("gabor", "warp", "dots", "strokes", "dither", "mask_warp", "wash", "hatch",
               "marker")
#: Keeps the shader's split of its seed apart from colorize's split of the input seed.
SHADER_SALT = 0x5EED


def shader_seeds(seed: int) -> dict[str, int]:
    """Per-component 31-bit seeds ξ from one user seed (numpy SeedSequence).

    Parameters
    ----------
    seed : int
        The user's shader seed.

    Returns
    -------
    dict of str to int
        One seed in [0, 2^31) per component: ``gabor``, ``warp``, ``dots``,
        ``strokes``, ``dither``, ``mask_warp``, ``wash``, ``hatch``, ``marker``.

    Examples
    --------
    >>> sorted(shader_seeds(0))
    ['dither', 'dots', 'gabor', 'hatch', 'marker', 'mask_warp', 'strokes', 'warp', 'wash']
    >>> shader_seeds(0) == shader_seeds(0) and shader_seeds(0) != shader_seeds(1)
    True
    """
    words = split_seed(seed, len(_COMPONENTS), salt=SHADER_SALT)
    return dict(zip(_COMPONENTS, words, strict=True))


def _lowres_noise(shape: tuple[int, int], fn: Callable[[np.ndarray, np.ndarray], np.ndarray],
                  scale: float) -> np.ndarray:
    """A low-frequency noise field evaluated on a coarse grid and bilinearly upsampled.

    The grid is 4× coarser than ``scale`` allows: indistinguishable for features
    ≥ 16 px, and ~10× faster.
    """
    h, w = shape
    step = max(1, min(8, int(scale // 4)))
    gy, gx = np.mgrid[0 : h + step : step, 0 : w + step : step].astype(np.float32)
    small = fn(gx, gy).astype(np.float32)
    big = cv2.resize(small, (small.shape[1] * step, small.shape[0] * step),
                     interpolation=cv2.INTER_LINEAR)
    off = step // 2  # cv2 aligns pixel centres; undo its half-cell shift
    return np.ascontiguousarray(big[off : off + h, off : off + w])


def warp_maps(labels: np.ndarray, maps: Mapping[str, ArrayLike], *, amplitude: float,
              scale: float, seed: int) -> tuple[NDArray[np.int32], dict[str, np.ndarray]]:
    """Warp the region map and the descriptor maps by a smooth noise displacement.

    The watercolor "segment mask is spatially warped to allow colors to diffuse both
    inward and outward from the original region boundaries" (§5): every input map is
    looked up at p + A·(fbm_x(p/scale), fbm_y(p/scale)) (nearest neighbour for labels).

    Parameters
    ----------
    labels : (H, W) ndarray of int
        The region map.
    maps : dict of str to (H, W) array_like
        Float maps warped with the labels (bilinear, edges replicated).
    amplitude : float
        A, the largest displacement, px.
    scale : float
        Feature size of the displacement noise, px.
    seed : int
        Seed of the two fBm fields (``seed``, ``seed + 1``).

    Returns
    -------
    labels : (H, W) ndarray of int32
        The warped region map: regions bleed outward, never open holes inside a region,
        and lone specks are removed by the soft-majority filter of §3.1.
    maps : dict of str to (H, W) ndarray of float32
        The warped maps, same keys.

    Examples
    --------
    >>> lab = np.zeros((32, 32), np.int32); lab[8:24, 8:24] = 1
    >>> w, m = warp_maps(lab, {"v": lab.astype(np.float32)}, amplitude=3.0, scale=8.0,
    ...                  seed=1)
    >>> w.dtype.name, sorted(m), int((lab == 1).sum()), int((w == 1).sum())
    ('int32', ['v'], 256, 277)
    """
    h, w = labels.shape
    dx = _lowres_noise((h, w), lambda x, y: fbm(x / scale, y / scale, seed, octaves=2), scale)
    dy = _lowres_noise((h, w), lambda x, y: fbm(x / scale, y / scale, seed + 1, octaves=2),
                       scale)
    # p + A·(dx, dy), the pixel coordinates broadcast from one row and one column
    mx = np.arange(w, dtype=np.float32)[None, :] + np.float32(amplitude) * dx
    del dx
    my = np.arange(h, dtype=np.float32)[:, None] + np.float32(amplitude) * dy
    del dy
    lab = cv2.remap(labels.astype(np.float32), mx, my, cv2.INTER_NEAREST,
                    borderMode=cv2.BORDER_CONSTANT, borderValue=0).astype(np.int32)
    # pigment bleeds out over the paper and into neighbours, but the paper never opens
    # holes inside a region; then the soft-majority filter of §3.1 removes lone specks
    lab = np.where((lab == 0) & (labels > 0), labels, lab)
    lab = smooth_labels(lab, sigma=1.0)
    out = {k: cv2.remap(np.asarray(v, np.float32), mx, my, cv2.INTER_LINEAR,
                        borderMode=cv2.BORDER_REPLICATE) for k, v in maps.items()}
    return lab, out


def _edge_distance(labels: np.ndarray) -> np.ndarray:
    """Distance (px) from each pixel to the nearest edge of its own region."""
    edge = label_edges(labels)
    return cv2.distanceTransform((~edge).astype(np.uint8), cv2.DIST_L2, 3)


def _contour_distance(labels: np.ndarray) -> np.ndarray:
    """Exact Euclidean distance (px) from each pixel to the nearest edge of its region.

    SciPy's exact EDT (OpenCV's DIST_MASK_PRECISE differs by ulps between runs).
    """
    edge = label_edges(labels)
    if not edge.any():
        return np.zeros(labels.shape, np.float32)
    return ndimage.distance_transform_edt(~edge).astype(np.float32)


def _uses_contour(st: Style) -> bool:
    """Whether a style reads ShaderInputs.contour_dist (contour hatching, dry brush)."""
    hatch = st.hatch_strength > 0 and any(f != 0 for f in st.hatch_follow)
    return hatch or st.drybrush_strength > 0


def _region_blur(values: ArrayLike, labels: np.ndarray, sigma: float) -> NDArray[np.float32]:
    """Gaussian blur that does not mix regions: blur(v·m) / blur(m) per label set."""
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
    by Blender (:mod:`texsketch.render`) read identical inputs. Built by :func:`prepare`.

    Parameters
    ----------
    labels : (H, W) ndarray of int32
        Region id per pixel (warped for watercolor).
    dist : (H, W) ndarray of float32
        M_dist in [0, 1] (§3.3.1).
    shadow : (H, W) ndarray of float32
        M_shadow, after the region-restricted blur of ``Style.field_blur``.
    curv : (H, W) ndarray of float32
        M_curv, after the same blur.
    edge_dist : (H, W) ndarray of float32
        Distance to the region's own edge, px (0 unless ``Style.edge_darkening``).
    warp_noise : (H, W) ndarray of float32
        s of warp(I, s, u, α) (Eq. 11; 1 where the warp is uniform).
    wash : (H, W) ndarray of float32
        The raw low-frequency fBm of the wash (0 unless ``Style.wash_octaves``).
    contour_dist : (H, W) ndarray of float32
        Exact Euclidean distance to the region's own edge, px: the iso-lines the
        contour hatching follows and the dry-brush border (0 unless a style uses them).
    seeds : dict of str to int
        The per-component seeds (:func:`shader_seeds`).
    base_lut : (max label + 1, 3) ndarray of float32
        H (degrees), S and L of every label (:meth:`ColorPlan.hsl_lut`): the textures
        ``hue``, ``sat`` and ``light`` are ``base_lut[:, c][labels]``.
    dir_angle : (H, W) ndarray, optional
        The direction field φ that ``dir_unit`` is decoded from (unwarped styles).
    dir_map : (H, W) ndarray of float32, optional
        ``dir_unit`` itself, when the mask warp made it (watercolor).

    Notes
    -----
    ``hue``, ``sat``, ``light`` (the base colour 𝓛_0 of §3.2 per pixel) and ``dir_unit``
    (a(p) = M_dir / 255 in [0, 1], §3.4.1) are textures too, made from ``base_lut`` and
    the direction field when read: :meth:`texture` gives any texture's rows, so the
    shader's row bands never hold a whole-image copy of what is constant per region.
    """

    labels: np.ndarray
    dist: np.ndarray
    shadow: np.ndarray
    curv: np.ndarray
    edge_dist: np.ndarray
    warp_noise: np.ndarray
    wash: np.ndarray
    contour_dist: np.ndarray
    seeds: dict[str, int]
    base_lut: np.ndarray
    dir_angle: np.ndarray | None = None
    dir_map: np.ndarray | None = None

    @property
    def hue(self) -> NDArray[np.float32]:
        """The base hue H (degrees) per pixel, ``(H, W) float32``."""
        return self.texture("hue")

    @property
    def sat(self) -> NDArray[np.float32]:
        """The base saturation S per pixel, ``(H, W) float32``."""
        return self.texture("sat")

    @property
    def light(self) -> NDArray[np.float32]:
        """The base lightness L = 𝓛_0 per pixel, ``(H, W) float32``."""
        return self.texture("light")

    @property
    def dir_unit(self) -> NDArray[np.float32]:
        """a(p) = M_dir / 255 in [0, 1] per pixel (§3.4.1), ``(H, W) float32``."""
        return self.texture("dir_unit")

    def texture(self, name: str, rows: slice = slice(None)) -> np.ndarray:
        """Rows ``rows`` of the texture ``name`` (any field, or hue/sat/light/dir_unit).

        Parameters
        ----------
        name : str
            ``hue``, ``sat``, ``light``, ``dir_unit`` or a field's name.
        rows : slice
            The rows (all by default).

        Returns
        -------
        ndarray
            The texture's rows (a view for the stored fields).
        """
        if name in _BASE:
            return np.ascontiguousarray(self.base_lut[:, _BASE[name]])[self.labels[rows]]
        if name != "dir_unit":
            return np.asarray(getattr(self, name))[rows]
        if self.dir_map is not None:
            return self.dir_map[rows]
        if self.dir_angle is None:
            raise InputError("ShaderInputs: no direction field")
        d = self.dir_angle[rows]
        if d.shape[0] * max(d.shape[1], 1) <= BAND_PIXELS:
            return _decode_angle(d)
        out = np.empty(d.shape, np.float32)  # band by band: no whole-image temporaries
        for y0, y1 in _bands(*d.shape):
            out[y0:y1] = _decode_angle(d[y0:y1])
        return out


#: The columns of :attr:`ShaderInputs.base_lut`.
_BASE = {"hue": 0, "sat": 1, "light": 2}


def _decode_angle(d: np.ndarray) -> NDArray[np.float32]:
    """A = (atan2(sin φ, cos φ) + π) / 2π: the direction angle φ as M_dir / 255."""
    phi = np.arctan2(np.sin(d), np.cos(d)).astype(np.float32)
    out: NDArray[np.float32] = (phi + np.float32(math.pi)) / np.float32(2 * math.pi)
    return out


def prepare(regions: Regions, plan: ColorPlan, fields: Fields, style: StyleLike = "base", *,
            seed: int = 0) -> ShaderInputs:
    """Bake the shader's input textures (everything of §3.4 that is not per pixel).

    Parameters
    ----------
    regions : Regions
        The partition (§3.1).
    plan : ColorPlan
        A base colour for every region (§3.2).
    fields : Fields
        Descriptor fields of the same shape (§3.3).
    style : str, path, Style or dict
        Anything :func:`texsketch.styles.load_style` accepts.
    seed : int
        The shader seed (:func:`shader_seeds`).

    Returns
    -------
    ShaderInputs
        The textures both renderers read.

    Raises
    ------
    InputError
        A bad seed or style, fields of another shape, or an image too large for memory.

    References
    ----------
    .. [1] TexSketch, §3.4.1 "Direction-Field Sampling" (a(p), Eq. (10)), §3.4.2 (s of
       Eq. (11)) and §5 (the watercolor mask warp).

    Examples
    --------
    >>> from skimage.draw import disk
    >>> from texsketch.color import plan_colors
    >>> from texsketch.geometry import describe
    >>> from texsketch.segmentation import Regions
    >>> lab = np.zeros((32, 32), np.int32); lab[disk((16, 16), 12)] = 1
    >>> regions = Regions.from_labels(lab)
    >>> plan = plan_colors(None, regions, method="user", colors={1: "#cc4444"})
    >>> fields = describe(regions, light_angle=0.0)
    >>> inp = prepare(regions, plan, fields, "watercolor")
    >>> inp.labels.shape, float(inp.hue[16, 16]), bool((inp.labels != lab).any())
    ((32, 32), 0.0, True)
    """
    seed = check_seed(seed)
    st = load_style(style)
    labels = np.asarray(regions.labels)
    check_memory("stylize", labels.shape, extra_bytes=texture_bytes(st, labels.shape))
    if fields.shape != labels.shape:
        raise InputError(f"fields: shape {fields.shape} does not match regions {labels.shape}")
    h, w = labels.shape
    seeds = shader_seeds(seed)
    maps: dict[str, np.ndarray] = {"dist": fields.dist, "curv": fields.curv,
                                   "shadow": fields.shadow}
    pi, two_pi = np.float32(math.pi), np.float32(2 * math.pi)
    if st.mask_warp > 0:
        # the direction field travels as unit vectors so warping never blends across ±π
        maps.update(ux=np.cos(fields.dir), uy=np.sin(fields.dir))
        lab, maps = warp_maps(labels, maps, amplitude=st.mask_warp, scale=st.mask_warp_scale,
                              seed=seeds["mask_warp"])
        norm = np.maximum(np.hypot(maps["ux"], maps["uy"]), 1e-6)
        ux, uy = maps.pop("ux") / norm, maps.pop("uy") / norm
        del norm
        phi = np.arctan2(uy, ux).astype(np.float32)
        del ux, uy
        a = ((phi + pi) / two_pi).astype(np.float32)  # M_dir/255
        del phi
    else:
        lab = labels
        a = None  # decoded from φ where it is read (ShaderInputs.texture)
    lut = plan.hsl_lut(lab)
    shadow, curv = maps["shadow"], maps["curv"]
    if st.field_blur > 0:  # smooth band edges (cel): blur within each region only
        shadow, curv = (_region_blur(v, lab, st.field_blur) for v in (shadow, curv))
    zeros = np.zeros((h, w), np.float32)
    if st.warp_noise_scale > 0:
        sc = st.warp_noise_scale
        s = _lowres_noise((h, w), lambda x, y: simplex2(x / sc, y / sc, seeds["warp"]), sc)
    else:
        s = np.broadcast_to(np.float32(1.0), (h, w))  # unread: no memory per pixel
    wash = zeros
    if st.wash_octaves > 0:
        sc = st.wash_scale
        wash = _lowres_noise(
            (h, w), lambda x, y: fbm(x / sc, y / sc, seeds["wash"], octaves=st.wash_octaves), sc
        )
    edge = _edge_distance(lab) if st.edge_darkening > 0 else zeros
    contour = _contour_distance(lab) if _uses_contour(st) else zeros
    f32 = np.float32
    return ShaderInputs(
        labels=np.asarray(lab, np.int32), base_lut=lut, dir_map=a,
        dir_angle=None if a is not None else np.asarray(fields.dir),
        dist=np.asarray(maps["dist"], f32),
        shadow=np.asarray(shadow, f32), curv=np.asarray(curv, f32),
        edge_dist=np.asarray(edge, f32), warp_noise=np.asarray(s, f32),
        wash=np.asarray(wash, f32), contour_dist=np.asarray(contour, f32), seeds=seeds,
    )


def bilinear_reflect(image: ArrayLike, x: ArrayLike, y: ArrayLike) -> NDArray[np.float32]:
    """Bilinear lookup of ``image`` at (x, y) (column, row), edges mirrored.

    The edges are mirrored once as ``cba|abc`` (OpenCV's BORDER_REFLECT) and clamped
    beyond, in plain float32 arithmetic: the same per-pixel formula as the OSL shader
    (``cv2.remap`` quantises the weights to 1/32).

    Parameters
    ----------
    image : (H, W) array_like
        The texture.
    x, y : array_like
        Lookup positions (column, row), broadcast together.

    Returns
    -------
    ndarray of float32
        The interpolated values, shape of ``x``.

    Examples
    --------
    >>> img = np.array([[0.0, 1.0, 2.0]])
    >>> bilinear_reflect(img, np.array([0.5, 2.5, -1.0]), np.zeros(3)).tolist()  # cba|abc
    [0.5, 2.0, 0.0]
    """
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


def stylize(regions: Regions, plan: ColorPlan, fields: Fields, style: StyleLike = "base", *,
            seed: int = 0) -> Layers:
    """Run the procedural shader over the whole image (§3.4).

    L(p) = L_0 · 𝒢(p) · M_shadow(p) · M_curv(p) (§3.4.6, Eq. 17), each factor a field
    remapped (Eq. 15) to the range the style sets and quantised by Q(v, L) (Eq. 14) with
    dithering; the contour emphasis of M_dist (Algorithm 1 passes M_dist to Color) and,
    for watercolor, a low-frequency wash and edge pooling join the product. Stroke and
    dot layers (Eqs. 12–13) then darken L where they lie, and S is raised with the
    primitive density. HSL → RGB once, at the end. This is :func:`shade` over
    :func:`prepare`'s inputs.

    Parameters
    ----------
    regions : Regions
        The partition (§3.1).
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
        The colour, the final HSL and every factor of L(p).

    Raises
    ------
    InputError
        A bad seed or style, fields of another shape, or an image too large for memory.

    See Also
    --------
    texsketch.render.render_layers : The same shader in OSL, rendered by Blender.

    Notes
    -----
    Deviations from Eq. (17), each switched off by the ``paper`` preset: the factor
    ``rim`` = remap(Q(M_dist)) (Algorithm 1 hands M_dist to Color, Eq. (17) has no
    M_dist term), the watercolor ``wash`` and ``edge`` factors, the crayon ``tooth``
    (paper showing through where 𝒢 is high) and a global ``lightness_scale``. 𝒢 is
    read at the direction-biased, warped position p' (§3.4.1–3.4.2), and the primitive
    layers darken L multiplicatively, 𝓛 · (1 − strength · coverage) (the paper says
    only that they are "composited onto the lightness channel").

    References
    ----------
    .. [1] TexSketch, §3.4 "Procedural Stylization", §3.4.6 "HSL Composition",
       Eq. (17).

    Examples
    --------
    >>> from skimage.draw import disk
    >>> from texsketch.color import plan_colors
    >>> from texsketch.geometry import describe
    >>> from texsketch.segmentation import Regions
    >>> lab = np.zeros((32, 32), np.int32); lab[disk((16, 16), 12)] = 1
    >>> regions = Regions.from_labels(lab)
    >>> plan = plan_colors(None, regions, method="user", colors={1: "#cc4444"})
    >>> fields = describe(regions, light_angle=0.0)
    >>> layers = stylize(regions, plan, fields, "base", seed=0)
    >>> layers.rgb.shape, layers.rgb.dtype.name, sorted(layers.components)[:4]
    ((32, 32, 3), 'float32', ['curv', 'dots', 'grain', 'rim'])
    >>> bool((layers.rgb[lab == 0] == 1).all())   # outside every region: white
    True
    """
    st = load_style(style)
    return shade(prepare(regions, plan, fields, st, seed=seed), st)


def _chroma_cap(L0: NDArray[np.float32], L: NDArray[np.float32], k: float) -> NDArray[np.float32]:
    """The factor on S that takes away a share ``k`` of the HSL chroma (1 - |2L - 1|)·S
    gained at lightness ``L`` over the base lightness ``L0`` (darkening a light colour at a
    fixed S makes it more vivid); lightening, which loses chroma, is left alone.
    """
    c0 = 1 - np.abs(2 * L0 - 1)
    c = np.maximum(1 - np.abs(2 * L - 1), np.float32(1e-3))
    return (1 - np.float32(k) * (1 - np.minimum(c0 / c, np.float32(1)))).astype(np.float32)


def shade(inputs: ShaderInputs, style: StyleLike = "base") -> Layers:
    """The per-pixel shader (the NumPy mirror of ``osl/texsketch.osl``) over baked inputs.

    Parameters
    ----------
    inputs : ShaderInputs
        From :func:`prepare` with the same style.
    style : str, path, Style or dict
        Anything :func:`texsketch.styles.load_style` accepts.

    Returns
    -------
    Layers
        As :func:`stylize` (which is ``shade(prepare(...))``).

    Notes
    -----
    The whole-image layers (the Gabor texture, strokes and dots) are computed first;
    everything else is per pixel and runs in row bands of about :data:`BAND_PIXELS`
    pixels, so its temporaries take a few MB whatever the image size. The bands give the
    same bytes as one pass over the image. A component with one value at every pixel (a
    layer the style switches off, a factor whose range is a point) is a read-only
    broadcast of that value, without memory per pixel.

    References
    ----------
    .. [1] TexSketch, §3.4.6 "HSL Composition", Eq. (17).

    Examples
    --------
    >>> from skimage.draw import disk
    >>> from texsketch.color import plan_colors
    >>> from texsketch.geometry import describe
    >>> from texsketch.segmentation import Regions
    >>> lab = np.zeros((32, 32), np.int32); lab[disk((16, 16), 12)] = 1
    >>> regions = Regions.from_labels(lab)
    >>> plan = plan_colors(None, regions, method="user", colors={1: "#cc4444"})
    >>> fields = describe(regions, light_angle=0.0)
    >>> a = shade(prepare(regions, plan, fields, "cel", seed=4), "cel")
    >>> b = stylize(regions, plan, fields, "cel", seed=4)
    >>> bool((a.rgb == b.rgb).all())
    True
    """
    st = load_style(style)
    inp = inputs
    lab = inp.labels
    h, w = lab.shape
    whole = _whole_image_layers(inp, st)
    out: dict[str, np.ndarray | _Rows] = {}
    for y0, y1 in _bands(h, w):
        for name, v in _shade_band(inp, st, y0, y1, whole).items():
            if name in whole:  # a whole-image layer, finished in place band by band
                out[name] = whole[name]
            elif name in out:
                cast(_Rows, out[name]).put(y0, y1, v)
            else:
                out[name] = _Rows(h, v, share=name not in ("rgb", "H", "S", "L"))
    done = {k: v.array() if isinstance(v, _Rows) else v for k, v in out.items()}
    rgb, S, L = done.pop("rgb"), done.pop("S"), done.pop("L")
    H = done.pop("H")
    return Layers(rgb=rgb, labels=lab, hsl=(H, S, L), components=done, seeds=inp.seeds)


class _Rows:
    """One output of :func:`shade`, filled band by band.

    While every band has had one value at every pixel (the same bytes: a layer the
    style switches off, a factor whose range is a point), only that value is kept, and
    :meth:`array` is a read-only broadcast of it (no memory per pixel); the first band
    that differs makes the full array, the rows before it filled with the value.
    """

    def __init__(self, h: int, v: np.ndarray, share: bool = True) -> None:
        self.shape = (h, *v.shape[1:])
        self.value: np.ndarray | None = None
        self.full: np.ndarray | None = None
        if share and _uniform(v):
            self.value = v[0, 0].copy()
        else:
            self.full = np.empty(self.shape, v.dtype)
            self.full[: v.shape[0]] = v

    def put(self, y0: int, y1: int, v: np.ndarray) -> None:
        """Rows ``y0:y1`` (the bands come in order, from row 0)."""
        if self.full is None:
            value = cast(np.ndarray, self.value)
            if v.dtype == value.dtype and _uniform(v) and v[0, 0].tobytes() == value.tobytes():
                return
            self.full = np.empty(self.shape, v.dtype)
            self.full[:y0] = value
        self.full[y0:y1] = v

    def array(self) -> np.ndarray:
        """The output: the full array, or a broadcast of the one value."""
        if self.full is not None:
            return self.full
        return np.broadcast_to(cast(np.ndarray, self.value), self.shape)


def _uniform(v: np.ndarray) -> bool:
    """Whether every pixel of ``v`` (H, W, ...) has the same bytes as the first."""
    if v.size == 0:
        return False
    b = np.ascontiguousarray(v).reshape(v.shape[0] * v.shape[1], -1)
    b = b.view({1: np.uint8, 2: np.uint16, 4: np.uint32, 8: np.uint64}[b.itemsize])
    row = v.shape[1]  # most layers differ within the first row: that is checked first
    return bool((b[:row] == b[0]).all() and (b == b[0]).all())


#: Pixels per row band of :func:`shade` (a few hundred kB per float32 temporary).
BAND_PIXELS = 1 << 15


def _bands(h: int, w: int) -> list[tuple[int, int]]:
    """Row bands ``[(y0, y1), ...]`` of about :data:`BAND_PIXELS` each covering ``h`` rows.

    Each band has at least ``BAND_PIXELS // 2`` pixels (one band for a small image), so
    that every per-pixel function takes the code path it takes on the whole image.
    """
    n = max(1, min(h, (h * w) // BAND_PIXELS))
    edges = [round(i * h / n) for i in range(n + 1)]
    return list(zip(edges[:-1], edges[1:], strict=True))


class _Reflect:
    """:func:`bilinear_reflect` of one texture at many positions, padded once."""

    def __init__(self, image: np.ndarray, reach: float) -> None:
        img = np.asarray(image, np.float32)
        self.h, self.w = img.shape
        self.pad = 0
        self.padded = img
        self._pad(min(int(math.ceil(reach)) + 2, self.h, self.w))

    def _pad(self, pad: int) -> None:
        """Pad the texture by ``pad`` (mirrored), from the padding it has."""
        p = self.pad
        img = self.padded[p : p + self.h, p : p + self.w]
        self.padded = np.pad(img, pad, mode="symmetric") if pad else img
        self.pad = pad

    def __call__(self, x: np.ndarray, y: np.ndarray) -> NDArray[np.float32]:
        h, w = self.h, self.w
        x = np.asarray(x, np.float32)
        y = np.asarray(y, np.float32)
        x0f, y0f = np.floor(x), np.floor(y)
        fx, fy = x - x0f, y - y0f
        x0, y0 = x0f.astype(np.intp), y0f.astype(np.intp)
        need = int(max(0, -x0.min(), x0.max() + 2 - w, -y0.min(), y0.max() + 2 - h))
        if need > self.pad and self.pad < min(h, w):
            self._pad(min(need, h, w))  # the lookups reach further than estimated
        pad = self.pad
        row, rows = w + 2 * pad, h + 2 * pad
        xa, ya = x0 + pad, y0 + pad
        if need > pad:  # beyond one reflection: clamp the pair and its weight to the edge
            fx = np.where(xa < 0, np.float32(0.0), np.where(xa > row - 2, np.float32(1.0), fx))
            fy = np.where(ya < 0, np.float32(0.0), np.where(ya > rows - 2, np.float32(1.0), fy))
            xa, ya = np.clip(xa, 0, row - 2), np.clip(ya, 0, rows - 2)
        flat = self.padded.ravel()
        idx = ya * row + xa
        if flat.size < 2**31 - 1:
            idx = idx.astype(np.int32)
        one = np.float32(1.0)
        gx = one - fx
        # (1 - fx)·v00 + fx·v01 and the row below, then (1 - fy)·top + fy·bot, in place
        top = np.take(flat, idx)
        top *= gx
        top += np.take(flat, idx + 1) * fx
        idx += row
        bot = np.take(flat, idx)
        bot *= gx
        idx += 1
        bot += np.take(flat, idx) * fx
        top *= one - fy
        bot *= fy
        top += bot
        return top


def _whole_image_layers(inp: ShaderInputs, st: Style) -> dict[str, Any]:
    """The parts of :func:`shade` computed over the whole image before the row bands.

    The Gabor grain texture (a convolution; the bands read it bilinearly around each
    pixel) and the stroke and dot layers (primitives splatted over several rows).
    """
    lab, seeds = inp.labels, inp.seeds
    h, w = lab.shape
    strokes = st.stroke_tau > 0 and st.stroke_length > 0 and st.stroke_width > 0
    follows = any(wk != 0 and f for wk, f in zip(st.gabor_weights, st.gabor_follow, strict=True))
    a = inp.dir_unit if strokes or follows else np.zeros((0, 0), np.float32)  # unread
    # the bands decode their own rows of dir_unit (the same bands, so the same values):
    # the whole-image decode lives only while the layers below need it
    whole: dict[str, Any] = {}
    # §3.4.1–2, §3.4.5: Gabor grain, read in the bands at the direction-biased, warped
    # position
    if any(wk != 0 for wk in st.gabor_weights) and (
            st.grain_range[0] != st.grain_range[1] or st.drybrush_strength > 0
            or st.granulation_strength > 0):
        grain = multi_gabor(
            (h, w), frequencies=st.gabor_frequencies, weights=st.gabor_weights,
            orientations=st.gabor_orientations, bandwidth=st.gabor_bandwidth,
            impulses_per_cell=st.gabor_impulses, seed=seeds["gabor"],
            direction=direction_angle(a) if follows else None, follow=st.gabor_follow,
            n_orientations=st.gabor_orientation_bins,
        )
        s_max = float(np.abs(inp.warp_noise).max()) if st.warp_noise_scale > 0 else 1.0
        whole["grain_texture"] = _Reflect(grain, abs(st.dir_offset) + abs(st.warp_alpha) * s_max)
        del grain  # the texture keeps its padded copy
    # §3.4.3 stochastic primitives (a layer the style switches off is made in the bands,
    # as zeros: shade keeps one value for it)
    if strokes:
        whole["strokes"] = stroke_layer(
            lab, a, spacing=st.stroke_spacing, tau_p=st.stroke_tau, length=st.stroke_length,
            width=st.stroke_width, eta=st.stroke_eta, min_length=st.stroke_min_length,
            taper=st.stroke_taper, strength_min=st.stroke_strength_min,
            seed=seeds["strokes"],
        )
    if st.dot_tau > 0 and st.dot_r0 > 0:
        whole["dots"] = dot_layer(
            lab, spacing=st.dot_spacing, tau_p=st.dot_tau, eta=st.dot_eta, r0=st.dot_r0,
            noise_scale=st.dot_noise_scale, r_min=st.dot_r_min, seed=seeds["dots"],
        )
    return whole


def _shade_band(inp: ShaderInputs, st: Style, y0: int, y1: int,
                whole: Mapping[str, Any]) -> dict[str, np.ndarray]:
    """:func:`shade` on the rows ``y0:y1``: every component, ``S``, ``L`` and ``rgb``.

    Per pixel (the brief of :func:`shade`): every value is a function of the pixel's
    position and of the inputs at (or, by bilinear lookup, around) it, so the bands
    together equal one pass over the whole image, byte for byte.
    """
    h, w = inp.labels.shape
    rows_ = slice(y0, y1)
    seeds = inp.seeds
    lab = inp.labels[rows_]
    a = inp.texture("dir_unit", rows_)
    region = lab > 0
    H0, S0, L0 = (inp.texture(k, rows_) for k in ("hue", "sat", "light"))
    if st.palette_hues or st.palette_sats or st.palette_lights:
        H0, S0, L0 = limit_palette(H0, S0, L0, hues=st.palette_hues, sats=st.palette_sats,
                                   lights=st.palette_lights)
    extra = {"H": H0}  # the palette's hue (limit_palette), else the base hue
    if st.value_mix > 0:
        L0 = value_lightness(H0, S0, L0, st.value_mix, st.value_range)
    dist = inp.dist[rows_]
    yy, xx = np.mgrid[y0:y1, 0:w].astype(np.float32)
    ux, uy = direction_vectors(a)
    comp = {}

    # §3.4.1–2, §3.4.5: Gabor grain at the direction-biased, warped position
    if "grain_texture" in whole:
        px, py = sample_position(xx, yy, ux, uy, st.dir_offset)
        s = inp.warp_noise[rows_] if st.warp_noise_scale > 0 else np.float32(1.0)
        px, py = warp_coords(px, py, ux, uy, s, st.warp_alpha)
        grain = whole["grain_texture"](px, py)
        del px, py
        comp["grain"] = remap(grain, -1, 1, *st.grain_range)
    else:
        grain = None
        comp["grain"] = np.ones((y1 - y0, w), np.float32)

    # §3.4.4 quantised, dithered shading from the fields; the gradient of the smooth
    # quantiser reads one row above and below the band
    lo, hi = max(y0 - 1, 0), min(y1 + 1, h)
    # per-pixel hash h(x, y): the row part broadcasts, so only the last round is per pixel
    cols, rows = np.arange(w)[None, :], np.arange(lo, hi)[:, None]
    dith = to_unit(hash2(cols, rows, seeds["dither"])) - np.float32(0.5)

    def q(field, levels):
        v = field[lo:hi]
        if levels < 2:
            return np.asarray(v[y0 - lo : y1 - lo], np.float32)
        step = 1.0 / (levels - 1)
        if st.dither > 0:
            v = np.clip(v + np.float32(st.dither * step) * dith, 0, 1)
        return smooth_quantize(v, levels, st.band_edge, mode=st.quantize_mode)[y0 - lo : y1 - lo]

    comp["shadow"] = remap(q(inp.shadow, st.shadow_levels), 0, 1, *st.shadow_range)
    comp["curv"] = remap(q(inp.curv, st.curv_levels), 0, 1, *st.curv_range)
    comp["rim"] = remap(q(inp.dist, st.dist_levels), 0, 1, *st.rim_range)

    L = L0 * comp["grain"] * comp["shadow"] * comp["curv"] * comp["rim"]
    if st.wash_octaves > 0:
        comp["wash"] = remap(np.clip(inp.wash[rows_] * np.float32(st.wash_gain), -1, 1), -1, 1,
                             *st.wash_range)
        L = L * comp["wash"]
    if st.edge_darkening > 0:
        comp["edge"] = 1 - np.float32(st.edge_darkening) * np.exp(
            -inp.edge_dist[rows_] / np.float32(st.edge_width)
        ).astype(np.float32)
        L = L * comp["edge"]
    L = L * np.float32(st.lightness_scale)

    # §3.4.3 stochastic primitives (splatted over the whole image)
    strokes, dots = (whole[k][rows_] if k in whole else np.zeros((y1 - y0, w), np.float32)
                     for k in ("strokes", "dots"))
    strokes *= 1 - np.float32(st.stroke_edge_bias) * np.clip(dist, 0, 1)
    comp["strokes"], comp["dots"] = strokes, dots
    L = L * (1 - np.float32(st.stroke_strength) * strokes)
    L = L * (1 - np.float32(st.dot_strength) * dots)
    density = np.maximum(strokes, dots)
    S = S0 * np.float32(st.sat_scale) * remap(density, 0, 1, *st.sat_range)
    L, S = _media(st, inp, rows_, comp, xx, yy, L0, L, S)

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
    if st.drybrush_strength > 0 and grain is not None:
        t = drybrush(grain, inp.contour_dist[rows_], dist, strength=st.drybrush_strength,
                     width=st.drybrush_width, threshold=st.drybrush_threshold,
                     reach=st.drybrush_reach)
        comp["drybrush"] = t
        L = L + (1 - L) * t
        S = S * (1 - t)
    if st.granulation_strength > 0 and grain is not None:
        t = granulation(grain, strength=st.granulation_strength,
                        threshold=st.granulation_threshold)
        comp["granulation"] = t
        L = L * (1 - t)
    if st.shade_chroma > 0:
        S = S * _chroma_cap(L0, L, st.shade_chroma)
    L = np.where(region, np.clip(L, *st.lightness_clip), 1.0).astype(np.float32)
    S = np.where(region, np.clip(S, 0, 1), 0.0).astype(np.float32)
    return {**comp, **extra, "S": S, "L": L, "rgb": hsl_to_rgb(H0, S, L)}


def _media(st: Style, inp: ShaderInputs, rows_: slice, comp: dict[str, np.ndarray],
           xx: np.ndarray, yy: np.ndarray, L0: np.ndarray, L: np.ndarray,
           S: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The further media's layers on L and S of one band: hatching, marker, dot screens.

    Per pixel like the rest of :func:`_shade_band`: the inputs are read at the band's
    rows ``rows_``, whose pixel coordinates are ``xx``, ``yy``.
    """
    lab, shadow = inp.labels[rows_], inp.shadow[rows_]
    f32 = np.float32
    one = f32(1.0)
    if st.hatch_strength > 0:
        tone = np.clip(remap(shadow, 0, 1, *st.hatch_tone)
                       + f32(st.hatch_dark) * (one - L0), 0, 1)
        c = hatch_layer(
            xx, yy, lab, inp.contour_dist[rows_], tone, angles=st.hatch_angles,
            follow=st.hatch_follow, thresholds=st.hatch_thresholds, softness=st.hatch_softness,
            spacing=st.hatch_spacing, width=st.hatch_width, jitter=st.hatch_jitter,
            wobble=st.hatch_wobble, wobble_scale=st.hatch_wobble_scale,
            pressure=st.hatch_pressure, pressure_scale=st.hatch_pressure_scale,
            angle_jitter=st.hatch_angle_jitter, seed=inp.seeds["hatch"],
        )
        comp["hatch"] = c
        if st.hatch_paper > 0:
            L = L + (one - L) * f32(st.hatch_paper) * (one - c)
        k = f32(st.hatch_strength) * c
        L = L + (f32(st.hatch_ink) - L) * k
        S = S * (one + f32(st.hatch_sat - 1.0) * k)
    if st.marker_strength > 0:
        n, across, along = marker_layer(
            xx, yy, lab, width=st.marker_width, overlap=st.marker_overlap,
            angle=st.marker_angle, angle_jitter=st.marker_angle_jitter,
            jitter=st.marker_jitter, seed=inp.seeds["marker"],
        )
        comp["marker"] = n
        L = L * np.power(f32(1.0 - st.marker_strength), np.clip(n - one, 0, 3))
        L = L + (one - L) * f32(st.marker_gap) * (one - np.clip(n, 0, 1))
        if st.marker_streak > 0:
            fib = simplex2(across / f32(st.marker_streak_width),
                           along / f32(st.marker_streak_length), inp.seeds["marker"] + 2)
            L = L * (one - f32(st.marker_streak) * (f32(0.5) + f32(0.5) * fib))
    if st.halftone_strength > 0:
        share = remap(shadow, 0, 1, *st.halftone_tone)
        d = screen_dots(xx, yy, share, spacing=st.halftone_spacing, angle=st.halftone_angle)
        comp["halftone"] = d
        L = L * (one - f32(st.halftone_strength) * d)
    if st.benday_strength > 0:
        d = screen_dots(xx, yy, f32(st.benday_fill), spacing=st.benday_spacing,
                        angle=st.benday_angle)
        comp["benday"] = d
        t = f32(st.benday_strength) * (one - d)
        L = L + (one - L) * t
        S = S * (one - t)
    return L.astype(f32), S.astype(f32)
