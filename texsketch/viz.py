"""Pictures for people: contact sheets, labelled panels of intermediates, fields as images.

Everything here returns ``(H, W, 3) uint8`` RGB arrays drawn with OpenCV (a core
dependency), so figures and notebooks need no plotting library; only :func:`show`, which
hands a picture to a notebook front end, uses the optional IPython (``notebooks`` extra).
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator, Mapping, Sequence
from typing import Any

import cv2
import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._optional import MissingDependency, require
from .color import ColorPlan, RegionColor, hsl_to_rgb
from .errors import InputError
from .pipeline import Result, colorize
from .segmentation import Regions
from .styles import Style

__all__ = ["difference_image", "contact_sheet", "to_rgb8", "style_rows", "png_bytes",
           "field_image", "direction_image",
           "swatches", "plan_records", "panel_grid", "pipeline_panels", "show",
           "region_overlay"]

RGB8 = NDArray[np.uint8]


def to_rgb8(image: ArrayLike) -> RGB8:
    """Gray or RGB(A), float in [0, 1] or ``uint8``, as an ``(H, W, 3) uint8`` picture.

    Parameters
    ----------
    image : (H, W), (H, W, 3) or (H, W, 4) array_like
        Floats are scaled by 255 and rounded (clipped to [0, 255]); alpha is dropped.

    Returns
    -------
    (H, W, 3) ndarray of uint8
        The RGB picture (the input itself when it is already ``(H, W, 3) uint8``).

    Examples
    --------
    >>> to_rgb8(np.array([[0.0, 0.5, 1.0]])).tolist()
    [[[0, 0, 0], [128, 128, 128], [255, 255, 255]]]
    """
    a = np.asarray(image)
    if a.dtype != np.uint8:
        a = np.clip(np.rint(np.asarray(a, np.float32) * 255), 0, 255).astype(np.uint8)
    if a.ndim == 2:
        a = np.repeat(a[..., None], 3, axis=2)
    return a[..., :3]


def contact_sheet(rows: Iterable[Iterable[ArrayLike | None]], *,
                  titles: Sequence[str] | None = None,
                  tile: int = 256, gap: int = 6) -> RGB8:
    """Lay out a grid of images (a list of rows) as one ``uint8`` RGB picture.

    Each image is fitted into a ``tile × tile`` cell (area interpolation when shrunk,
    bilinear when enlarged, aspect kept, centred on white); ``None`` is a missing image,
    drawn as a gray cell saying "missing".

    Parameters
    ----------
    rows : iterable of iterable of array_like or None
        The rows of images (anything :func:`to_rgb8` accepts, or None for a missing
        one); rows may differ in length.
    titles : sequence of str, optional
        Column labels, drawn in a 24-px header strip.
    tile : int, optional
        The cell size in px.
    gap : int, optional
        White space between and around the cells, in px.

    Returns
    -------
    (H, W, 3) ndarray of uint8
        H = header + rows·(tile + gap) + gap, W = columns·(tile + gap) + gap.

    Examples
    --------
    >>> sheet = contact_sheet([[np.zeros((8, 8)), np.ones((8, 4, 3))]], tile=16, gap=2)
    >>> sheet.shape
    (20, 38, 3)
    >>> int(contact_sheet([[None]], tile=16, gap=2)[10, 10, 0])  # the missing cell
    220
    """
    grid = [list(r) for r in rows]
    ncol = max(len(r) for r in grid)
    head = 24 if titles else 0
    H = head + len(grid) * (tile + gap) + gap
    W = ncol * (tile + gap) + gap
    sheet = np.full((H, W, 3), 255, np.uint8)
    for r, row in enumerate(grid):
        for c, img in enumerate(row):
            if img is None:
                y, x = head + gap + r * (tile + gap), gap + c * (tile + gap)
                sheet[y : y + tile, x : x + tile] = 220
                cv2.putText(sheet, "missing", (x + 6, y + tile // 2), cv2.FONT_HERSHEY_SIMPLEX,
                            0.5, (90, 90, 90), 1, cv2.LINE_AA)
                continue
            a = to_rgb8(img)
            h, w = a.shape[:2]
            s = tile / max(h, w)
            nh, nw = max(1, round(h * s)), max(1, round(w * s))
            fitted = cv2.resize(a, (nw, nh),
                                interpolation=cv2.INTER_AREA if s < 1 else cv2.INTER_LINEAR)
            y = head + gap + r * (tile + gap) + (tile - nh) // 2
            x = gap + c * (tile + gap) + (tile - nw) // 2
            sheet[y : y + nh, x : x + nw] = fitted
    for c, t in enumerate(titles or []):
        cv2.putText(sheet, str(t), (gap + c * (tile + gap) + 4, 17), cv2.FONT_HERSHEY_SIMPLEX,
                    0.5, (40, 40, 40), 1, cv2.LINE_AA)
    return sheet


def style_rows(sketches: Mapping[str, Any], styles: Iterable[str | Style], *,
               seed: int = 0) -> Iterator[tuple[str, Any, dict[str | Style, Result]]]:
    """Colorize each sketch in each style, one sketch at a time.

    The name is the sketch's ``input_id``: each sketch gets its own seed derived from
    ``(seed, name)`` (so a sheet of many drawings does not repeat one palette) and its
    name hint; a re-run with the same seed reproduces every image.

    Parameters
    ----------
    sketches : mapping of str to sketch
        Names to sketches (anything :func:`texsketch.colorize` accepts).
    styles : iterable of str or Style
        The styles, each by name or as a :class:`~texsketch.styles.Style`.
    seed : int, optional
        The base seed.

    Yields
    ------
    tuple
        ``(name, sketch, {style: Result})`` per sketch, in the mapping's order.

    Examples
    --------
    >>> from texsketch import load_sketch, samples
    >>> sk = load_sketch(samples.load("house"), max_side=96)
    >>> for name, _, res in style_rows({"house": sk}, ["base", "cel"]):
    ...     print(name, list(res), res["cel"].image.shape)
    house ['base', 'cel'] (96, 96, 3)
    """
    styles = list(styles)
    for name, sketch in sketches.items():
        yield name, sketch, {st: colorize(sketch, style=st, seed=seed, input_id=name)
                             for st in styles}


# panels: one labelled picture per intermediate ------------------------------------------
def png_bytes(image: ArrayLike) -> bytes:
    """Encode an image as PNG bytes.

    Parameters
    ----------
    image : array_like
        Anything :func:`to_rgb8` accepts.

    Returns
    -------
    bytes
        The PNG file's content (8-bit RGB).

    Examples
    --------
    >>> data = png_bytes(np.zeros((2, 2)))
    >>> data[1:4], len(data) > 8
    (b'PNG', True)
    """
    ok, buf = cv2.imencode(".png", to_rgb8(image)[..., ::-1])
    if not ok:  # pragma: no cover - cv2 encodes any uint8 RGB
        raise RuntimeError("PNG encoding failed")
    return buf.tobytes()


def field_image(values: ArrayLike, *, vmin: float = 0.0, vmax: float = 1.0,
                cmap: str = "viridis", mask: ArrayLike | None = None) -> RGB8:
    """A scalar field as a colour-mapped ``uint8`` RGB image; pixels outside ``mask`` white.

    Parameters
    ----------
    values : (H, W) array_like
        The field, e.g. a descriptor of §3.3.
    vmin, vmax : float, optional
        The values mapped to the two ends of the colour map (clipped outside).
    cmap : str, optional
        An OpenCV colour map, by its ``COLORMAP_*`` name in any case (``"viridis"``,
        ``"bone"``, ``"jet"``, ...).
    mask : (H, W) array_like of bool, optional
        Where the field is shown; white elsewhere.

    Returns
    -------
    (H, W, 3) ndarray of uint8
        The picture.

    Examples
    --------
    >>> field_image(np.array([[0.0, 0.5, 1.0]])).tolist()  # viridis: purple to yellow
    [[[68, 1, 84], [33, 145, 140], [253, 231, 37]]]
    >>> field_image(np.array([[0.0, 1.0]]), mask=np.array([[True, False]])).tolist()
    [[[68, 1, 84], [255, 255, 255]]]
    """
    v = np.asarray(values, np.float32)
    t = np.clip((v - vmin) / max(vmax - vmin, 1e-12), 0, 1)
    code = getattr(cv2, f"COLORMAP_{cmap.upper()}")
    rgb = cv2.applyColorMap(np.rint(t * 255).astype(np.uint8), code)[..., ::-1].copy()
    if mask is not None:
        rgb[~np.asarray(mask, bool)] = 255
    return rgb


def difference_image(image: ArrayLike, reference: ArrayLike, *, gain: float = 4.0,
                     cmap: str = "inferno") -> RGB8:
    """Where two images differ: the per-pixel colour difference, amplified and colour-mapped.

    The difference is the largest absolute channel difference (0–255), times ``gain``,
    shown with ``cmap`` (black = equal). Ablations that are invisible at thumbnail size
    show up here.

    Parameters
    ----------
    image, reference : (H, W, 3) array_like
        The two images (``uint8`` or float in [0, 1]); same size.
    gain : float, optional
        The amplification (> 0); 4 maps a difference of 64/255 to the top of the map.
    cmap : str, optional
        An OpenCV colour map name (see :func:`field_image`).

    Returns
    -------
    (H, W, 3) ndarray of uint8
        The picture.

    Raises
    ------
    InputError
        Images of different sizes or a ``gain`` ≤ 0.

    Examples
    --------
    >>> a = np.zeros((1, 3, 3), np.uint8); b = a.copy(); b[0, 1] = 16; b[0, 2] = 255
    >>> d = difference_image(a, b)
    >>> d[0, 0].tolist(), bool(d[0, 1].sum() > d[0, 0].sum()), d[0, 2].tolist()
    ([0, 0, 4], True, [252, 255, 164])
    """
    if not gain > 0:
        raise InputError(f"gain: expected a number > 0, got {gain!r}")
    a, b = to_rgb8(image).astype(np.int16), to_rgb8(reference).astype(np.int16)
    if a.shape != b.shape:
        raise InputError(f"image: shape {a.shape} differs from the reference's {b.shape}")
    d = np.abs(a - b).max(axis=2) * float(gain) / 255.0
    return field_image(d, vmin=0.0, vmax=1.0, cmap=cmap)


def direction_image(angle: ArrayLike, *, mask: ArrayLike | None = None) -> RGB8:
    """A direction field (radians) as hue at fixed saturation and value; white outside ``mask``.

    Parameters
    ----------
    angle : (H, W) array_like
        Angles in radians in [−π, π], e.g. the §3.3.4 direction field M_dir.
    mask : (H, W) array_like of bool, optional
        Where the field is shown; white elsewhere.

    Returns
    -------
    (H, W, 3) ndarray of uint8
        The picture; opposite directions have opposite hues.

    References
    ----------
    .. [1] TexSketch, §3.3.4 "Direction Field", Eq. (9).

    Examples
    --------
    >>> direction_image(np.array([[0.0, np.pi / 2]])).tolist()
    [[[50, 230, 224], [134, 50, 230]]]
    """
    hue = ((np.asarray(angle, np.float32) + np.pi) / (2 * np.pi) * 179).astype(np.uint8)
    hsv = np.dstack([hue, np.full_like(hue, 200), np.full_like(hue, 230)])
    rgb = np.asarray(cv2.cvtColor(hsv, cv2.COLOR_HSV2RGB), np.uint8)
    if mask is not None:
        rgb[~np.asarray(mask, bool)] = 255
    return rgb


def swatches(plan: ColorPlan | Iterable[RegionColor], *, size: int = 40,
             width: int = 420) -> RGB8:
    """The colour plan as rows of swatches: ``#id  hex  object  (source)``.

    Parameters
    ----------
    plan : ColorPlan or iterable of RegionColor
        The §3.2 colour plan.
    size : int, optional
        The swatch size in px (rows are ``size + 4`` px apart).
    width : int, optional
        The picture's width in px.

    Returns
    -------
    (H, W, 3) ndarray of uint8
        One row per region colour, H = rows·(size + 4) + 4.

    Examples
    --------
    >>> from texsketch import colorize, load_sketch, samples
    >>> res = colorize(load_sketch(samples.load("house"), max_side=96))
    >>> len(res.plan), swatches(res.plan).shape
    (4, (180, 420, 3))
    """
    rows = list(plan)
    sheet = np.full((max(1, len(rows)) * (size + 4) + 4, width, 3), 255, np.uint8)
    for k, c in enumerate(rows):
        y = 4 + k * (size + 4)
        sheet[y : y + size, 4 : 4 + size] = np.rint(np.array(c.rgb) * 255).astype(np.uint8)
        text = f"#{c.region_id} {c.hex} {c.identified_object or '-'} ({c.source})"
        cv2.putText(sheet, text[:48], (size + 12, y + size // 2 + 5), cv2.FONT_HERSHEY_SIMPLEX,
                    0.45, (30, 30, 30), 1, cv2.LINE_AA)
    return sheet


def plan_records(plan: ColorPlan | Iterable[RegionColor]) -> list[dict[str, Any]]:
    """The colour plan as one dict per region, for tables.

    Parameters
    ----------
    plan : ColorPlan or iterable of RegionColor
        The §3.2 colour plan.

    Returns
    -------
    list of dict
        Per region colour: ``region`` (id), ``hex``, ``H`` / ``S`` / ``L`` (rounded to
        0.1°, 0.001, 0.001), ``object`` (identified object), ``palette`` (palette
        concept), ``rationale`` and ``source``.

    Examples
    --------
    >>> from texsketch import colorize, load_sketch, samples
    >>> res = colorize(load_sketch(samples.load("house"), max_side=96), category="house")
    >>> plan_records(res.plan)[0]  # doctest: +NORMALIZE_WHITESPACE
    {'region': 3, 'hex': '#96bed9', 'H': 204.0, 'S': 0.472, 'L': 0.72, 'object': 'house wall',
     'palette': 'knowledge: light blue', 'rationale': "role main (1.00); 'object' = the
     object's 'light blue' (#b4d8f0, weight 1 of 1); a shade of it (the drawn colour was
     too close to the paper or a neighbour); ΔE00 21.3 to the paper", 'source': 'semantic'}
    """
    return [{"region": c.region_id, "hex": c.hex, "H": round(c.h, 1), "S": round(c.s, 3),
             "L": round(c.l, 3), "object": c.identified_object, "palette": c.palette_concept,
             "rationale": c.rationale, "source": c.source} for c in plan]


def panel_grid(panels: Iterable[tuple[str, ArrayLike]], *, ncol: int = 4, tile: int = 220,
               gap: int = 6, caption: int = 20) -> RGB8:
    """Lay out captioned images in a grid, each caption under its tile.

    Parameters
    ----------
    panels : iterable of (str, array_like)
        ``(caption, image)`` pairs, in reading order; captions are cut at 34 characters.
    ncol : int, optional
        Tiles per row.
    tile : int, optional
        The tile size in px (images fitted as by :func:`contact_sheet`).
    gap : int, optional
        White space between and around the cells, in px.
    caption : int, optional
        The height of the caption strip under each tile, in px.

    Returns
    -------
    (H, W, 3) ndarray of uint8
        H = rows·(tile + caption + gap) + gap, W = ncol·(tile + gap) + gap.

    Examples
    --------
    >>> grid = panel_grid([("black", np.zeros((8, 8))), ("white", np.ones((8, 8)))],
    ...                   ncol=2, tile=32, gap=4, caption=16)
    >>> grid.shape, grid[4, 4].tolist(), grid[4, 40].tolist()
    ((56, 76, 3), [0, 0, 0], [255, 255, 255])
    """
    items = list(panels)
    nrow = max(1, -(-len(items) // ncol))
    cell_h = tile + caption
    sheet = np.full((nrow * (cell_h + gap) + gap, ncol * (tile + gap) + gap, 3), 255, np.uint8)
    for k, (title, img) in enumerate(items):
        r, c = divmod(k, ncol)
        tile_img = contact_sheet([[img]], tile=tile, gap=0)
        y, x = gap + r * (cell_h + gap), gap + c * (tile + gap)
        sheet[y : y + tile, x : x + tile] = tile_img
        cv2.putText(sheet, str(title)[:34], (x + 2, y + tile + 14), cv2.FONT_HERSHEY_SIMPLEX,
                    0.42, (30, 30, 30), 1, cv2.LINE_AA)
    return sheet


def pipeline_panels(result: Result) -> list[tuple[str, np.ndarray]]:
    """Every intermediate of one run of :func:`texsketch.colorize`, in pipeline order.

    Input, regions (§3.1), colour plan (§3.2), the §3.3 fields M_dist, M_curv,
    M_shadow and M_dir, the §3.4 shader components (grain, shadow, curvature and rim
    factors, strokes, dots — those the style has), the stylized layer and the §3.5
    composite: the panels of the paper's pipeline figure, as real data of one run.

    Parameters
    ----------
    result : Result
        A :class:`~texsketch.pipeline.Result` of :func:`texsketch.colorize`.

    Returns
    -------
    list of (str, ndarray)
        ``(caption, image)`` pairs for :func:`panel_grid`.

    References
    ----------
    .. [1] TexSketch, Fig. ``fig:pipeline`` (overview of the pipeline); §3.1–§3.5 and
       Algorithm 1.

    Examples
    --------
    >>> from texsketch import colorize, load_sketch, samples
    >>> res = colorize(load_sketch(samples.load("house"), max_side=96))
    >>> panels = pipeline_panels(res)
    >>> [name for name, _ in panels]  # doctest: +NORMALIZE_WHITESPACE
    ['input sketch', '§3.1 regions (4)', '§3.2 colour plan (semantic)', '§3.3 M_dist',
     '§3.3 M_curv', '§3.3 M_shadow (light 1.61 rad)', '§3.3 M_dir', '§3.4 grain factor',
     '§3.4 shadow factor', '§3.4 curv factor', '§3.4 rim factor', '§3.4 strokes',
     '§3.4 dots', '§3.4 stylized (base)', '§3.5 composite']
    >>> panel_grid(panels, ncol=5, tile=48).shape
    (228, 276, 3)
    """
    f, lay = result.fields, result.layers
    inside = result.regions.labels > 0
    comp = lay.components
    out = [("input sketch", result.sketch),
           (f"§3.1 regions ({len(result.regions)})", region_overlay(result.regions, result.sketch)),
           (f"§3.2 colour plan ({result.plan.method})", result.flat),
           ("§3.3 M_dist", field_image(f.dist, mask=inside)),
           ("§3.3 M_curv", field_image(f.curv, vmax=max(float(f.curv.max()), 1e-6),
                                       mask=inside)),
           (f"§3.3 M_shadow (light {f.light_angle:.2f} rad)", field_image(f.shadow, mask=inside)),
           ("§3.3 M_dir", direction_image(f.dir, mask=inside))]
    for key in ("grain", "shadow", "curv", "rim"):
        v = comp.get(key)
        if v is not None:
            lo, hi = ((float(v[inside].min()), float(v[inside].max())) if inside.any()
                      else (0.0, 1.0))
            out.append((f"§3.4 {key} factor", field_image(v, vmin=lo, vmax=max(hi, lo + 1e-3),
                                                          cmap="bone", mask=inside)))
    for key in ("strokes", "dots"):
        v = comp.get(key)
        if v is not None:
            out.append((f"§3.4 {key}", 1.0 - np.clip(v, 0, 1)))
    out.append((f"§3.4 stylized ({result.style.name})", lay.rgb))
    out.append(("§3.5 composite", result.image))
    return out


def show(image: ArrayLike, *, width: int | None = None) -> ArrayLike | None:
    """Display an image in a notebook, as PNG.

    Without IPython (the ``notebooks`` extra) nothing is displayed and the image is
    returned, so a script calling it still has the picture.

    Parameters
    ----------
    image : array_like
        Anything :func:`to_rgb8` accepts.
    width : int, optional
        The displayed width in px (the front end scales the picture).

    Returns
    -------
    array_like or None
        None once displayed; ``image`` itself when IPython is not installed.

    Examples
    --------
    Outside a notebook IPython's ``display`` prints the object's text form:

    >>> show(np.zeros((4, 4)), width=64)
    <IPython.core.display.Image object>
    """
    try:
        display = require("IPython.display", purpose="texsketch.viz.show")
    except MissingDependency:  # pragma: no cover - IPython comes with the notebooks extra
        return image
    display.display(display.Image(data=png_bytes(image), width=width))
    return None


def region_overlay(regions: Regions, sketch: ArrayLike | None = None, *, alpha: float = 0.55,
                   seed: int = 0) -> RGB8:
    """A picture of a partition: each region in its own colour over the sketch.

    Colours are distinct hues spaced by the golden angle (in region order), so the same
    partition always gives the same picture; region outlines are darkened.

    Parameters
    ----------
    regions : Regions
        The §3.1 partition.
    sketch : (H, W) array_like, optional
        The sketch to multiply the tints with (float in [0, 1]); default white paper.
    alpha : float, optional
        The opacity of the region tints.
    seed : int, optional
        Rotates the hues (by 47° per unit).

    Returns
    -------
    (H, W, 3) ndarray of uint8
        The overlay.

    Raises
    ------
    InputError
        A sketch of another shape than the label map.

    References
    ----------
    .. [1] TexSketch, §3.1 "Sketch Segmentation" (the regions R_i).

    Examples
    --------
    >>> lab = np.zeros((4, 6), np.int32); lab[:, 3:] = 1
    >>> ov = region_overlay(Regions.from_labels(lab))
    >>> ov.shape, ov[0, 0].tolist()
    ((4, 6, 3), [255, 255, 255])
    """
    labels = regions.labels
    h, w = labels.shape
    if sketch is None:
        base = np.ones((h, w), np.float32)
    else:
        base = np.asarray(sketch, np.float32)
        if base.shape != (h, w):
            raise InputError(f"sketch: shape {base.shape} does not match labels {(h, w)}")
    lut = np.ones((int(labels.max()) + 1, 3), np.float32)
    for k, r in enumerate(regions.regions):
        hue = (seed * 47.0 + k * 137.50776) % 360.0
        lut[r.id] = hsl_to_rgb(hue, 0.75, 0.55 if k % 2 else 0.65)
    colors = lut[labels]
    a = np.where(labels > 0, alpha, 0.0)[..., None]
    out = base[..., None] * ((1 - a) + a * colors)
    out[regions.boundaries(mode="inner")] *= 0.6
    return np.clip(np.rint(out * 255), 0, 255).astype(np.uint8)
