"""Pictures for people: contact sheets, labelled panels of intermediates, fields as images."""

from __future__ import annotations

import numpy as np

from .color import hsl_to_rgb
from .errors import InputError

__all__ = ["contact_sheet", "to_rgb8", "style_rows", "png_bytes", "field_image", "direction_image",
           "swatches", "plan_records", "panel_grid", "pipeline_panels", "show",
           "region_overlay"]


def to_rgb8(image) -> np.ndarray:
    """Gray or RGB, float in [0, 1] or uint8 → ``(H, W, 3) uint8``."""
    a = np.asarray(image)
    if a.dtype != np.uint8:
        a = np.clip(np.rint(np.asarray(a, np.float32) * 255), 0, 255).astype(np.uint8)
    if a.ndim == 2:
        a = np.repeat(a[..., None], 3, axis=2)
    return a[..., :3]


def contact_sheet(rows, *, titles=None, tile: int = 256, gap: int = 6) -> np.ndarray:
    """Lay out a grid of images (a list of rows) as one ``uint8`` RGB picture.

    Each image is fitted into a ``tile × tile`` cell (area interpolation, aspect kept,
    centred on white). ``titles`` labels the columns in a header strip.

    >>> sheet = contact_sheet([[np.zeros((8, 8)), np.ones((8, 4, 3))]], tile=16, gap=2)
    >>> sheet.shape
    (20, 38, 3)
    """
    import cv2

    rows = [list(r) for r in rows]
    ncol = max(len(r) for r in rows)
    head = 24 if titles else 0
    H = head + len(rows) * (tile + gap) + gap
    W = ncol * (tile + gap) + gap
    sheet = np.full((H, W, 3), 255, np.uint8)
    for r, row in enumerate(rows):
        for c, img in enumerate(row):
            a = to_rgb8(img)
            h, w = a.shape[:2]
            s = tile / max(h, w)
            nh, nw = max(1, round(h * s)), max(1, round(w * s))
            a = cv2.resize(a, (nw, nh), interpolation=cv2.INTER_AREA if s < 1 else cv2.INTER_LINEAR)
            y = head + gap + r * (tile + gap) + (tile - nh) // 2
            x = gap + c * (tile + gap) + (tile - nw) // 2
            sheet[y : y + nh, x : x + nw] = a
    for c, t in enumerate(titles or []):
        cv2.putText(sheet, str(t), (gap + c * (tile + gap) + 4, 17), cv2.FONT_HERSHEY_SIMPLEX,
                    0.5, (40, 40, 40), 1, cv2.LINE_AA)
    return sheet


def style_rows(sketches, styles, *, seed: int = 0):
    """Colorize each sketch in each style: yields ``(name, sketch, {style: Result})``.

    ``sketches`` maps names to sketches (anything :func:`texsketch.colorize` accepts).
    The name is the sketch's ``input_id``: each sketch gets its own seed derived from
    ``(seed, name)`` (so a sheet of many drawings does not repeat one palette) and its
    name hint; a re-run with the same seed reproduces every image.
    """
    from .pipeline import colorize

    for name, sketch in sketches.items():
        yield name, sketch, {st: colorize(sketch, style=st, seed=seed, input_id=name)
                             for st in styles}


# panels: one labelled picture per intermediate ------------------------------------------
def png_bytes(image) -> bytes:
    """Encode an image (anything :func:`to_rgb8` accepts) as PNG bytes."""
    import cv2

    ok, buf = cv2.imencode(".png", to_rgb8(image)[..., ::-1])
    if not ok:  # pragma: no cover - cv2 encodes any uint8 RGB
        raise RuntimeError("PNG encoding failed")
    return buf.tobytes()


def field_image(values, *, vmin: float = 0.0, vmax: float = 1.0, cmap: str = "viridis",
                mask=None) -> np.ndarray:
    """A scalar field as a colour-mapped ``uint8`` RGB image (OpenCV colormaps); pixels
    outside ``mask`` are white.
    """
    import cv2

    v = np.asarray(values, np.float32)
    t = np.clip((v - vmin) / max(vmax - vmin, 1e-12), 0, 1)
    code = getattr(cv2, f"COLORMAP_{cmap.upper()}")
    rgb = cv2.applyColorMap(np.rint(t * 255).astype(np.uint8), code)[..., ::-1].copy()
    if mask is not None:
        rgb[~np.asarray(mask, bool)] = 255
    return rgb


def direction_image(angle, *, mask=None) -> np.ndarray:
    """A direction field (radians) as hue, full saturation; white outside ``mask``."""
    import cv2

    hue = ((np.asarray(angle, np.float32) + np.pi) / (2 * np.pi) * 179).astype(np.uint8)
    hsv = np.dstack([hue, np.full_like(hue, 200), np.full_like(hue, 230)])
    rgb = cv2.cvtColor(hsv, cv2.COLOR_HSV2RGB)
    if mask is not None:
        rgb[~np.asarray(mask, bool)] = 255
    return rgb


def swatches(plan, *, size: int = 40, width: int = 420) -> np.ndarray:
    """The colour plan as rows of swatches: ``#id  hex  object  (source)``."""
    import cv2

    rows = list(plan)
    sheet = np.full((max(1, len(rows)) * (size + 4) + 4, width, 3), 255, np.uint8)
    for k, c in enumerate(rows):
        y = 4 + k * (size + 4)
        sheet[y : y + size, 4 : 4 + size] = np.rint(np.array(c.rgb) * 255).astype(np.uint8)
        text = f"#{c.region_id} {c.hex} {c.identified_object or '-'} ({c.source})"
        cv2.putText(sheet, text[:48], (size + 12, y + size // 2 + 5), cv2.FONT_HERSHEY_SIMPLEX,
                    0.45, (30, 30, 30), 1, cv2.LINE_AA)
    return sheet


def plan_records(plan) -> list[dict]:
    """The colour plan as one dict per region (for tables): id, hex, HSL, identified
    object, palette concept, rationale, source.
    """
    return [{"region": c.region_id, "hex": c.hex, "H": round(c.h, 1), "S": round(c.s, 3),
             "L": round(c.l, 3), "object": c.identified_object, "palette": c.palette_concept,
             "rationale": c.rationale, "source": c.source} for c in plan]


def panel_grid(panels, *, ncol: int = 4, tile: int = 220, gap: int = 6,
               caption: int = 20) -> np.ndarray:
    """Lay out ``[(caption, image), ...]`` in a grid, each caption under its tile."""
    import cv2

    panels = list(panels)
    nrow = max(1, -(-len(panels) // ncol))
    cell_h = tile + caption
    sheet = np.full((nrow * (cell_h + gap) + gap, ncol * (tile + gap) + gap, 3), 255, np.uint8)
    for k, (title, img) in enumerate(panels):
        r, c = divmod(k, ncol)
        tile_img = contact_sheet([[img]], tile=tile, gap=0)
        y, x = gap + r * (cell_h + gap), gap + c * (tile + gap)
        sheet[y : y + tile, x : x + tile] = tile_img
        cv2.putText(sheet, str(title)[:34], (x + 2, y + tile + 14), cv2.FONT_HERSHEY_SIMPLEX,
                    0.42, (30, 30, 30), 1, cv2.LINE_AA)
    return sheet


def pipeline_panels(result) -> list[tuple[str, np.ndarray]]:
    """Every intermediate of a :class:`~texsketch.pipeline.Result`, in pipeline order
    (Fig. ``fig:pipeline``): input, regions, colour plan, the §3.3 fields, the §3.4 shader
    components, the stylized layer and the §3.5 composite.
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
            lo, hi = float(v[inside].min()), float(v[inside].max()) if inside.any() else (0, 1)
            out.append((f"§3.4 {key} factor", field_image(v, vmin=lo, vmax=max(hi, lo + 1e-3),
                                                          cmap="bone", mask=inside)))
    for key in ("strokes", "dots"):
        v = comp.get(key)
        if v is not None:
            out.append((f"§3.4 {key}", 1.0 - np.clip(v, 0, 1)))
    out.append((f"§3.4 stylized ({result.style.name})", lay.rgb))
    out.append(("§3.5 composite", result.image))
    return out


def show(image, *, width: int | None = None):
    """Display an image in a notebook (PNG); outside IPython, return it unchanged."""
    try:
        from IPython.display import Image, display
    except ImportError:  # pragma: no cover - IPython comes with the notebooks extra
        return image
    display(Image(data=png_bytes(image), width=width))
    return None


def region_overlay(regions, sketch=None, *, alpha: float = 0.55, seed: int = 0) -> np.ndarray:
    """An RGB ``(H, W, 3) uint8`` picture of a partition: each region in its own color
    over the sketch, region outlines darkened.

    Colors are distinct hues spaced by the golden angle (in region order), so the same
    partition always gives the same picture; ``seed`` rotates the hues.

    >>> from texsketch.segmentation import Regions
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
