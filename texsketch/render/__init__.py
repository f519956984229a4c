"""The Blender renderer: §3.4 as the OSL shader of ``osl/`` rendered by Cycles.

Inputs are baked by :func:`texsketch.stylization.prepare` — the same function the NumPy
renderer uses — and rendered by a Blender worker process (:class:`BlenderWorker`, in
``_client``: how it is started, and what happens when it crashes or hangs).
"""

from __future__ import annotations

import tempfile
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ..color import ColorPlan, rgb_to_hsl
from ..compositing import composite_maps
from ..errors import InputError
from ..geometry import Fields
from ..segmentation import Regions
from ..styles import StyleLike, load_style
from ..stylization import Layers, ShaderInputs, prepare
from ._client import MISSING, BlenderError, BlenderWorker, blender_command, default_worker
from ._params import GABOR_MAX, OSL_DIR, flatten_osl, param_block, style_params

__all__ = ["PARITY", "compare_images", "shader_textures", "export_blend", "BlenderError",
           "BlenderWorker", "render_layers", "blender_command", "default_worker",
           "style_params", "param_block", "flatten_osl", "GABOR_MAX", "OSL_DIR", "SHADER",
           "MISSING"]

SHADER = OSL_DIR / "texsketch.osl"
#: The per-component seeds (:func:`texsketch.stylization.shader_seeds`) the shader reads
#: as ``seed_<name>`` parameters; the others seed the baked textures.
SHADER_SEEDS = ("gabor", "dots", "strokes", "dither", "hatch", "marker")


#: Whole-image parity of the two renderers, in the vocabulary of OSL's test suite: a
#: comparison fails if more than ``failpercent`` % of the pixels differ by more than
#: ``failthresh`` (any channel, on the 0–1 scale) or any pixel by more than ``hardfail``.
#: 2/255 is one step of the 8-bit output either way of a rounding boundary; 16/255 allows
#: a rare flip of a quantisation level or of a primitive's region at an exact tie, but no
#: missing stroke or wrong colour. Measured: max 0.002/255 on the bundled samples.
PARITY = {"failthresh": 2 / 255, "failpercent": 1.0, "hardfail": 16 / 255}


def compare_images(a: ArrayLike, b: ArrayLike, *, failthresh: float = PARITY["failthresh"],
                   failpercent: float = PARITY["failpercent"],
                   hardfail: float = PARITY["hardfail"]) -> dict[str, Any]:
    """Per-pixel comparison of two (H, W, 3) float images: max and share over threshold.

    The vocabulary of OSL's test suite (:data:`PARITY` holds the defaults): the images
    match unless more than ``failpercent`` % of the pixels differ by more than
    ``failthresh`` or any pixel by more than ``hardfail``.

    Parameters
    ----------
    a, b : (H, W, 3) array_like
        The images, 0–1 scale.
    failthresh : float
        A pixel differs when a channel differs by more than this.
    failpercent : float
        Largest share of differing pixels, in %.
    hardfail : float
        Largest difference allowed anywhere.

    Returns
    -------
    dict
        ``ok`` (bool), ``max`` (the largest difference), ``percent`` (share of pixels
        over ``failthresh``) and ``diff``, the (H, W) per-pixel maximum absolute channel
        difference.

    Examples
    --------
    >>> a = np.zeros((4, 4, 3)); b = a.copy(); b[0, 0, 0] = 0.5
    >>> r = compare_images(a, b)
    >>> r["ok"], r["max"], r["percent"]
    (False, 0.5, 6.25)
    >>> compare_images(a, b, failpercent=10, hardfail=1.0)["ok"]
    True
    """
    d = np.abs(np.asarray(a, np.float32) - np.asarray(b, np.float32)).max(-1)
    percent = float((d > failthresh).mean() * 100)
    worst = float(d.max()) if d.size else 0.0
    return {"ok": percent <= failpercent and worst <= hardfail, "max": worst,
            "percent": percent, "diff": d}




def shader_textures(inputs: ShaderInputs) -> dict[str, np.ndarray]:
    """The four float textures of ``osl/texsketch.osl`` from baked :class:`ShaderInputs`.

    Parameters
    ----------
    inputs : ShaderInputs
        From :func:`texsketch.stylization.prepare`.

    Returns
    -------
    dict of str to (H, W, 3) ndarray of float32
        ``base_tex`` (H, S, L), ``fields_tex`` (label, a(p), M_dist), ``maps_tex``
        (M_shadow, M_curv, edge distance) and ``baked_tex`` (warp noise s, wash,
        exact contour distance).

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
    >>> tex = shader_textures(prepare(regions, plan, fields))
    >>> sorted(tex), tex["fields_tex"].shape, float(tex["fields_tex"][16, 16, 0])
    (['baked_tex', 'base_tex', 'fields_tex', 'maps_tex'], (32, 32, 3), 1.0)
    """
    st = np.stack
    return {
        "base_tex": st([inputs.hue, inputs.sat, inputs.light], -1),
        "fields_tex": st([inputs.labels.astype(np.float32), inputs.dir_unit, inputs.dist], -1),
        "maps_tex": st([inputs.shadow, inputs.curv, inputs.edge_dist], -1),
        "baked_tex": st([inputs.warp_noise, inputs.wash, inputs.contour_dist], -1),
    }


def render_layers(regions: Regions, plan: ColorPlan, fields: Fields, style: StyleLike = "base",
                  *, seed: int = 0, worker: BlenderWorker | None = None,
                  name: str = "image") -> Layers:
    """§3.4 with the OSL shader of ``osl/`` rendered by Blender's Cycles.

    The inputs are baked by :func:`texsketch.stylization.prepare`, the function the NumPy
    renderer uses, so the two renderers agree within :data:`PARITY`.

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
        The shader seed, as for :func:`texsketch.stylization.stylize`.
    worker : BlenderWorker, optional
        The worker to use; :func:`default_worker` by default.
    name : str
        The image's name, for error messages.

    Returns
    -------
    Layers
        As :func:`texsketch.stylization.stylize` returns, ``rgb`` rendered by Cycles
        (``hsl`` converted back from it; ``components`` stay empty: the shader returns
        only the colour).

    Raises
    ------
    BlenderError
        No Blender environment or a failed render.
    InputError
        A style the shader cannot take (refused before any work).

    References
    ----------
    .. [1] TexSketch, §3.4 "Procedural Stylization" (the OSL shader), Eq. (17).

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
    >>> from texsketch.styles import load_style
    >>> five = load_style("base", gabor_frequencies=(0.3,) * 5, gabor_weights=(0.2,) * 5,
    ...                   gabor_orientations=(0.0,) * 5, gabor_follow=(0.0,) * 5)
    >>> render_layers(regions, plan, fields, five)
    Traceback (most recent call last):
    ...
    texsketch.errors.InputError: style 'base': the OSL shader takes at most 4 Gabor components, ...

    With ``make blender`` done, the same call renders (a few seconds per image) what
    the NumPy renderer draws:

    >>> from texsketch.stylization import stylize
    >>> layers = render_layers(regions, plan, fields, "base")  # doctest: +SKIP
    >>> compare_images(layers.rgb, stylize(regions, plan, fields).rgb)["ok"]  # doctest: +SKIP
    True
    """
    st = load_style(style)
    params = style_params(st)  # before any work: refuses what the shader cannot take
    inputs = prepare(regions, plan, fields, st, seed=seed)
    if int(inputs.labels.max(initial=0)) >= 1 << 24:
        raise BlenderError(f"{name}: more than 2^24 regions cannot travel as float labels")
    params.update({f"seed_{k}": inputs.seeds[k] for k in SHADER_SEEDS})
    h, w = inputs.labels.shape
    wk = worker or default_worker()
    rgb = wk.render(SHADER, w, h, params, shader_textures(inputs), name=name)
    if rgb.shape != (h, w, 3) or not np.isfinite(rgb).all():
        raise BlenderError(f"{name}: Blender returned an image of shape {rgb.shape} "
                           "or with non-finite values")
    rgb = np.clip(rgb, 0.0, 1.0).astype(np.float32)
    h_, s_, l_ = rgb_to_hsl(rgb)
    hsl = (np.asarray(h_, np.float32), np.asarray(s_, np.float32), np.asarray(l_, np.float32))
    return Layers(rgb=rgb, labels=inputs.labels, hsl=hsl, components={}, seeds=inputs.seeds)


def export_blend(regions: Regions, plan: ColorPlan, fields: Fields, folder: Path | str,
                 style: StyleLike = "base", *, seed: int = 0, sketch: ArrayLike | None = None,
                 worker: BlenderWorker | None = None) -> Path:
    """Write a self-contained ``.blend`` that renders the final image (open it, press F12).

    The ``.blend`` holds the shader as an internal text datablock (``texsketch.osl``, its
    headers inlined by :func:`flatten_osl`; the Script node keeps the compiled bytecode),
    the shader's four input textures and the three §3.5 compositing maps as packed
    images, and a compositor node group that composites the colour into the final image
    — region masks, paper, outlines and the line art (:func:`texsketch.compositing.
    composite_maps`) — so F12 gives what ``texsketch colorize`` writes. OSL's
    ``texture()`` reads files by name, so the shader's texture parameters name the EXR
    files written to ``textures/`` beside the ``.blend``, blend-relative (``//textures/
    base.exr``): the folder can be moved or copied anywhere. Without the folder, ``File ▸
    External Data ▸ Unpack Resources ▸ Write Files to Current Directory`` (or *to Original
    Location*) writes them again from the packed images.

    Parameters
    ----------
    regions : Regions
        The partition (§3.1).
    plan : ColorPlan
        A base colour for every region (§3.2).
    fields : Fields
        Descriptor fields of the same shape (§3.3).
    folder : path-like
        Receives ``texsketch.blend`` and ``textures/``; created if needed.
    style : str, path, Style or dict
        Anything :func:`texsketch.styles.load_style` accepts.
    seed : int
        The shader seed.
    sketch : (H, W) array_like, optional
        The line art in [0, 1] (1 = paper), composited over the colour; without it the
        compositor leaves the lines out.
    worker : BlenderWorker, optional
        The worker to use; :func:`default_worker` by default.

    Returns
    -------
    Path
        The ``.blend`` file.

    Raises
    ------
    BlenderError
        No Blender environment or a failed save.
    InputError
        A sketch of another shape, or a style the shader cannot take.

    Examples
    --------
    With ``make blender`` done (``python -m texsketch.render SKETCH FOLDER`` does the
    same from the command line):

    >>> from skimage.draw import disk
    >>> from texsketch.color import plan_colors
    >>> from texsketch.geometry import describe
    >>> from texsketch.segmentation import Regions
    >>> lab = np.zeros((32, 32), np.int32); lab[disk((16, 16), 12)] = 1
    >>> regions = Regions.from_labels(lab)
    >>> plan = plan_colors(None, regions, method="user", colors={1: "#cc4444"})
    >>> fields = describe(regions, light_angle=0.0)
    >>> import tempfile
    >>> out = Path(tempfile.mkdtemp())
    >>> export_blend(regions, plan, fields, out).name  # doctest: +SKIP
    'texsketch.blend'
    >>> sorted(p.name for p in (out / "textures").iterdir())  # doctest: +SKIP
    ['baked.exr', 'base.exr', 'fields.exr', 'maps.exr', 'masks.exr', 'paper.exr', 'post.exr']
    """
    st = load_style(style)
    folder = Path(folder).resolve()
    params = style_params(st)
    inputs = prepare(regions, plan, fields, st, seed=seed)
    params.update({f"seed_{k}": inputs.seeds[k] for k in SHADER_SEEDS})
    h, w = inputs.labels.shape
    lines = np.ones((h, w), np.float32) if sketch is None else np.asarray(sketch, np.float32)
    if lines.shape != (h, w):
        raise InputError(f"sketch: shape {lines.shape} does not match the regions {(h, w)}")
    maps = composite_maps(lines, inputs.labels, mask_sigma=st.mask_sigma,
                          boundary_strength=st.boundary_strength, line_blend=st.line_blend)
    source = flatten_osl(SHADER)
    folder.mkdir(parents=True, exist_ok=True)
    wk = worker or default_worker()
    arrays = {**shader_textures(inputs), **maps}
    with tempfile.TemporaryDirectory(prefix="texsketch-export-") as tmp:
        paths = {}
        for k, arr in arrays.items():
            p = Path(tmp) / f"{k}.npy"
            np.save(p, np.ascontiguousarray(arr, np.float32))
            paths[k] = str(p)
        blend = folder / "texsketch.blend"
        wk.request(str(blend), op="save", source=source, width=w, height=h, params=params,
                   textures={k: paths[k] for k in paths if k.endswith("_tex")},
                   composite={k: paths[k] for k in maps}, blend=str(blend))
    return blend
