"""User control of the colors: palettes, reference images, explicit colors, scribbles.

``palette``
    A list of colors (hex ``"#e63946"``, CSS ``"hsl(210, 50%, 40%)"`` or ``(h, s, l)`` with
    S, L in [0, 1]), or a file of them (JSON list, text with one color per line, or a GIMP
    ``.gpl`` palette). With ``reference=IMAGE`` instead, the palette is the ``k`` dominant
    colors of the image (k-means in CIE Lab), most frequent first.
    Assignment: regions in area order (largest first) take the palette colors in order —
    palette order (``order="area"``, i.e. a reference image's most frequent color on the
    largest region) or lightest first (``order="lightness"``). When there are more regions
    than colors, each remaining region takes the palette color with the largest CIEDE2000
    difference to its already-colored neighbours (the least-used one among equals).
``user``
    ``colors={region_id: color}`` (dict or a JSON file: ``{"3": "#ffcc99", ...}``, or a saved
    :class:`ColorPlan` JSON); regions left out take heuristic colors that contrast with the
    given ones. Or ``scribble=IMAGE``: an RGB(A) image of the sketch's size; scribble pixels
    are the opaque pixels of an RGBA image, otherwise the chromatic ones (HSL saturation ≥
    0.25 and lightness in [0.08, 0.95] — gray lines and white paper are not scribbles). A
    region takes the most common scribble color inside it (colors quantised to 5 bits per
    channel for the vote, then the median of the winning pixels); an unscribbled region takes
    the color of the nearest scribbled region over the adjacency graph (fewest hops, then
    nearest centroid, then smaller id); regions with no scribbled region in their connected
    component take heuristic colors.
"""

from __future__ import annotations

import os
import re
from collections import deque
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, TypeAlias

import numpy as np
from scipy.cluster.vq import kmeans2
from skimage.color import rgb2lab

from ..errors import InputError
from ..io import ImageSource, parse_json, read_rgb, read_text
from ..seeds import check_seed
from ._contrast import hsl_to_lab, min_delta_e
from ._convert import hex_to_rgb, rgb_to_hsl
from ._heuristic import plan_heuristic, processing_order
from ._plan import ColorPlan, RegionColor
from ._settings import REFERENCE_COLORS, HeuristicSettings, PaletteSettings

if TYPE_CHECKING:  # annotations only: the color stage needs no segmenter at run time
    from ..segmentation import Regions

__all__ = ["parse_color", "read_palette", "reference_palette", "plan_palette", "plan_user"]

_CSS_HSL = re.compile(
    r"^hsla?\(\s*([-+\d.]+)(?:deg)?\s*[, ]\s*([\d.]+)%\s*[, ]\s*([\d.]+)%"
    r"\s*(?:[,/]\s*[\d.]+%?\s*)?\)$"
)
_HEX_LINE = re.compile(r"#[0-9a-fA-F]{3}(?:[0-9a-fA-F]{3})?\b.*")
_P = PaletteSettings

#: ``(h, s, l)``: hue in degrees, saturation and lightness in [0, 1].
HSL: TypeAlias = tuple[float, float, float]
#: A palette: colors (see :func:`parse_color`), a palette file or an inline list.
PaletteSource: TypeAlias = str | os.PathLike[str] | Sequence[Any]


def parse_color(value: Any, *, name: str = "color") -> HSL:
    """One color → ``(h, s, l)``, hue in degrees, S and L in [0, 1].

    Accepts ``"#rrggbb"``/``"#rgb"``, CSS ``"hsl(h, s%, l%)"``, a ``(h, s, l)`` sequence with
    S, L in [0, 1], or a mapping with keys ``h, s, l`` (S, L in [0, 1]).

    >>> parse_color("#ff0000")
    (0.0, 1.0, 0.5)
    >>> parse_color("hsl(210, 50%, 40%)")
    (210.0, 0.5, 0.4)
    >>> parse_color({"h": 30, "s": 0.2, "l": 0.9})
    (30.0, 0.2, 0.9)
    """
    if isinstance(value, str):
        v = value.strip()
        m = _CSS_HSL.match(v.lower())
        if m:
            h, s, l = float(m[1]), float(m[2]) / 100.0, float(m[3]) / 100.0
        else:
            try:
                rgb = hex_to_rgb(v)
            except InputError:
                raise InputError(
                    f"{name}: {value!r} is not a color ('#rrggbb', 'hsl(h, s%, l%)' or [h, s, l])"
                ) from None
            hh, ss, ll = rgb_to_hsl(rgb)
            h, s, l = float(hh), float(ss), float(ll)
    elif isinstance(value, dict):
        try:
            h, s, l = (float(value[k]) for k in ("h", "s", "l"))
        except (KeyError, TypeError, ValueError):
            raise InputError(f"{name}: expected keys h, s, l with numbers, got {value!r}") from None
    else:
        try:
            h, s, l = (float(v) for v in value)
        except (TypeError, ValueError):
            raise InputError(f"{name}: {value!r} is not a color") from None
    if not (np.isfinite([h, s, l]).all() and 0.0 <= s <= 1.0 and 0.0 <= l <= 1.0):
        raise InputError(f"{name}: {value!r} has S or L outside [0, 1]")
    h = h % 360.0
    return (h, s, l)


def _read_text_palette(text: str, name: str) -> list[str]:
    lines = text.splitlines()
    gimp = bool(lines) and lines[0].strip().lower() == "gimp palette"
    out = []
    for i, raw in enumerate(lines[1:] if gimp else lines, start=2 if gimp else 1):
        line = raw.strip()
        if not line or line.startswith("//") or line.startswith(";"):
            continue
        if gimp:
            if line.startswith("#") or ":" in line.split()[0]:
                continue  # comments and Name:/Columns: headers
            parts = line.split()
            try:
                r, g, b = (int(p) for p in parts[:3])
            except ValueError:
                raise InputError(
                    f"{name}: line {i}: expected 'R G B [name]', got {line!r}"
                ) from None
            out.append(f"#{r:02x}{g:02x}{b:02x}")
            continue
        if line.startswith("#") and not _HEX_LINE.fullmatch(line):
            continue  # a comment
        out.append(line.split()[0] if line.startswith("#") else line)
    return out


def read_palette(palette: PaletteSource, *, name: str = "palette") -> list[HSL]:
    """A palette (list of colors, a file, or an inline comma-separated string) → HSL list.

    Parameters
    ----------
    palette : list, str or path-like
        Colors (anything :func:`parse_color` reads), a palette file (JSON list, a saved
        :class:`~texsketch.color.ColorPlan`, text with one color per line or a GIMP
        ``.gpl`` palette) or an inline ``"#e63946, hsl(210, 50%, 40%)"`` string.
    name : str, optional
        The parameter name used in error messages.

    Returns
    -------
    list of (float, float, float)
        ``(h, s, l)`` per color: hue in degrees, saturation and lightness in [0, 1].

    Raises
    ------
    InputError
        A missing or unreadable file, an empty palette or a value that is not a color.

    Examples
    --------
    >>> read_palette("#ff0000, hsl(210, 50%, 40%)")
    [(0.0, 1.0, 0.5), (210.0, 0.5, 0.4)]
    """
    items: Any = palette
    if isinstance(palette, str | os.PathLike):
        p = Path(palette)
        if p.is_file():
            text = read_text(p, name=name)
            if text.lstrip()[:1] not in ("[", "{"):
                items = _read_text_palette(text, f"{name} {str(p)!r}")
            else:
                data = parse_json(text, name=f"{name} {str(p)!r}")
                items = data.get("colors", data) if isinstance(data, dict) else data
                if isinstance(items, dict):
                    raise InputError(f"{name} {str(p)!r}: expected a list of colors or a saved "
                                     "color plan ({\"colors\": [...]})")
                if isinstance(items, list) and any(isinstance(c, dict) and "hex" in c
                                                   for c in items):
                    bad = [i for i, c in enumerate(items)
                           if not (isinstance(c, dict) and "hex" in c)]
                    if bad:
                        raise InputError(f"{name} {str(p)!r}: colors[{bad[0]}] has no 'hex' "
                                         "(a saved color plan lists one per region)")
                    items = [c["hex"] for c in items]  # a saved ColorPlan
        elif isinstance(palette, str) and ("," in palette or palette.strip().startswith("#")):
            items = [c for c in re.split(r",(?![^()]*\))", palette) if c.strip()]
        else:
            raise InputError(f"{name}: no such file {str(p)!r}")
    if not isinstance(items, (list, tuple)) or not items:
        raise InputError(f"{name}: expected a non-empty list of colors")
    return [parse_color(c, name=f"{name}[{i}]") for i, c in enumerate(items)]


def reference_palette(
    reference: ImageSource, k: int, *, seed: int = 0, max_pixels: int = 40000
) -> list[tuple[HSL, float]]:
    """The ``k`` dominant colors of an image by k-means in CIE Lab.

    Returns a list of ``(hsl, share)``, most frequent first (ties: lighter first). Each
    color is the per-channel median of the pixels of its cluster, so a flat-colored image
    gives its colors exactly.
    """
    rgb, alpha = read_rgb(reference, name="reference")
    px = rgb.reshape(-1, 3)
    if alpha is not None:
        px = px[alpha.reshape(-1) >= 0.5]
    if px.shape[0] == 0:
        raise InputError("reference: the image has no opaque pixel")
    rng = np.random.default_rng(np.random.SeedSequence(int(seed)))
    if px.shape[0] > max_pixels:
        px = px[rng.choice(px.shape[0], max_pixels, replace=False)]
    uniq = np.unique(px, axis=0)
    k = int(min(k, uniq.shape[0]))
    lab = rgb2lab(px.reshape(-1, 1, 3)).reshape(-1, 3)
    if k == uniq.shape[0]:
        # no more distinct colors than clusters: the colors themselves
        ulab = rgb2lab(uniq.reshape(-1, 1, 3)).reshape(-1, 3)
        d = ((lab[:, None, :] - ulab[None]) ** 2).sum(-1)
        assign = d.argmin(1)
    else:
        _, assign = kmeans2(lab, k, minit="++", seed=rng, iter=30)
    out = []
    for c in range(k):
        sel = assign == c
        if not sel.any():
            continue
        med = np.median(px[sel], axis=0)
        h, s, l = (float(v) for v in rgb_to_hsl(med))
        out.append(((h, s, l), float(sel.mean())))
    out.sort(key=lambda t: (-t[1], -t[0][2]))
    return out


def _check_ids(regions: Regions, ids: Mapping[int, Any], name: str) -> None:
    known = set(regions.ids)
    for i in ids:
        if i not in known:
            raise InputError(f"{name}: {i} is not a region id of this partition")


def _fill_rest(regions: Regions, fixed: dict[int, RegionColor], *, seed: int, method: str,
               params: dict[str, Any], heuristic_options: Mapping[str, Any]) -> ColorPlan:
    """Heuristic colors for the regions not in ``fixed``; one plan in processing order."""
    if len(fixed) < len(regions):
        plan = plan_heuristic(regions, seed=seed, exclude=fixed, **heuristic_options)
        colors = plan.colors
        params = params | {"fill": plan.params}
    else:
        colors = tuple(fixed[r] for r in processing_order(regions))
    return ColorPlan(colors=colors, method=method, params=params)


def plan_palette(
    regions: Regions,
    *,
    seed: int = 0,
    palette: PaletteSource | None = None,
    reference: ImageSource | None = None,
    k: int | None = _P.k,
    order: str = _P.order,
    contrast: float = _P.contrast,
    gap: int = _P.gap,
) -> ColorPlan:
    """User palette planner, ``plan_colors(method="palette")``.

    The palette is the user's colors (``palette=``) or the ``k`` dominant colors of a
    reference image (``reference=``; k-means in CIE Lab, most frequent first). Regions
    in area order (largest first) take the colors in palette order (``order="area"``)
    or lightest first (``order="lightness"``); with more regions than colors, each
    remaining region takes the color with the largest CIEDE2000 difference to its
    colored neighbours (the least used among equals). Colors are never altered; each
    rationale reports the contrast reached.

    Parameters
    ----------
    regions : Regions
        The partition to color.
    seed : int
        Seeds the k-means initialisation of ``reference``.
    palette : list, str or path, optional
        Colors or a palette file; exactly one of ``palette`` and ``reference``.
    reference : str, path or (H, W, 3) array, optional
        A color image whose dominant colors form the palette.
    k : int, optional
        Colors taken from ``reference`` (default: up to 8, no more than the regions).
    order : {"area", "lightness"}
        The order in which regions take the palette colors.
    contrast : float
        The CIEDE2000 difference to neighbours the rationale reports as met or not.
    gap : int
        Adjacency gap passed to :meth:`Regions.adjacency`.

    Returns
    -------
    ColorPlan
        ``method="palette"``, every color ``source="palette"``.

    Raises
    ------
    InputError
        Neither or both of ``palette`` and ``reference``, an unreadable palette or
        image, or a setting out of its range (:class:`PaletteSettings`).

    Examples
    --------
    Three strips and two colors: the third region takes the color that contrasts most
    with its neighbour.

    >>> from texsketch.segmentation import Regions
    >>> lab = np.zeros((8, 12), np.int32); lab[:, :4] = 1; lab[:, 4:8] = 2; lab[:, 8:] = 3
    >>> plan = plan_palette(Regions.from_labels(lab), palette=["#e63946", "#457b9d"])
    >>> [c.hex for c in plan]
    ['#e63946', '#457b9d', '#e63946']
    """
    cfg = PaletteSettings(k=k, order=order, contrast=contrast, gap=gap)
    seed = check_seed(seed)
    ids = processing_order(regions)
    # 1. the palette: the user's colors, or the k dominant colors of the reference
    shares: list[float | None]
    if palette is not None and reference is None:
        cols = read_palette(palette)
        shares = [None] * len(cols)
        concept = f"user palette of {len(cols)} colors"
        src = str(palette) if isinstance(palette, str | os.PathLike) else None
        extra = {}
    elif reference is not None and palette is None:
        n_colors = max(1, min(len(ids), REFERENCE_COLORS)) if cfg.k is None else cfg.k
        found = reference_palette(reference, n_colors, seed=seed)
        cols = [c for c, _ in found]
        shares = [s for _, s in found]
        concept = f"{len(cols)} dominant colors of the reference image"
        src = str(reference) if isinstance(reference, str | os.PathLike) else "<array>"
        extra = {"k": n_colors, "shares": shares}
    else:
        raise InputError("palette: give exactly one of palette= and reference=")
    # 2. its order, matched to the regions' area order
    rank = list(range(len(cols)))
    if cfg.order == "lightness":
        rank.sort(key=lambda i: (-cols[i][2], i))
    # 3. regions largest first take the colors in that order; the rest, the color that
    # contrasts most with their colored neighbours (the least used among equals)
    labs = hsl_to_lab(np.array(cols))
    graph = regions.adjacency(gap=cfg.gap)
    usage = np.zeros(len(cols), int)
    assigned: dict[int, int] = {}
    out = {}
    for n, rid in enumerate(ids):
        neigh = [m for m in sorted(graph[rid]) if m in assigned]
        nlab = labs[[assigned[m] for m in neigh]].reshape(-1, 3)
        if n < len(cols):
            i = rank[n]
            why = f"region {n + 1} by area takes palette color {i + 1}"
            if cfg.order == "lightness":
                why += " (lightest first)"
        else:
            d = np.minimum(min_delta_e(labs, nlab), 1e6)
            best = np.flatnonzero(d >= d.max() - 1e-9)
            i = int(best[np.argmin(usage[best])])
            why = f"more regions than colors: palette color {i + 1} contrasts most with neighbours"
        usage[i] += 1
        assigned[rid] = i
        # 4. the rationale reports the contrast reached (the colors are never altered)
        if neigh:
            dmin = float(min_delta_e(labs[i][None], nlab)[0])
            ok = "meets" if dmin >= cfg.contrast else "below"
            why += f"; ΔE00 {dmin:.1f} to neighbour(s) {neigh} ({ok} {cfg.contrast:g})"
        share = shares[i]
        if share is not None:
            why += f"; {100 * share:.1f}% of the reference"
        h, s, l = cols[i]
        out[rid] = RegionColor(
            region_id=rid, h=h, s=s, l=l, identified_object=f"region {rid}",
            palette_concept=concept, rationale=why, source="palette",
        )
    params = {
        "seed": seed, "order": cfg.order, "contrast": cfg.contrast,
        "palette": [list(c) for c in cols], "source": src, **extra,
    }
    colors = tuple(out[r] for r in ids)
    return ColorPlan(colors=colors, method="palette", params=params)


#: The user's colors: ``{region_id: color}``, a JSON file of it or of a saved plan.
UserColors: TypeAlias = Mapping[Any, Any] | str | os.PathLike[str]


def _read_user_colors(
    colors: UserColors,
) -> tuple[dict[int, tuple[HSL, dict[str, Any] | None]], str | None]:
    data: Any = colors
    src = None
    if isinstance(colors, str | os.PathLike):
        p = Path(colors)
        if not p.is_file():
            raise InputError(f"colors: no such file {str(p)!r}")
        data = parse_json(read_text(p, name="colors"), name=f"colors {str(p)!r}")
        src = str(p)
    where = f"colors {src!r}" if src else "colors"
    if isinstance(data, dict) and isinstance(data.get("colors"), list):  # a saved ColorPlan
        for i, c in enumerate(data["colors"]):
            if not isinstance(c, dict) or "region_id" not in c:
                raise InputError(f"{where}: colors[{i}] is not an entry of a saved color plan "
                                 "(an object with 'region_id' and 'h', 's', 'l')")
        data = {c["region_id"]: c for c in data["colors"]}
    if not isinstance(data, dict):
        raise InputError("colors: expected a mapping {region_id: color}")
    out: dict[int, tuple[HSL, dict[str, Any] | None]] = {}
    for key, val in data.items():
        try:
            rid = int(key)
        except (TypeError, ValueError):
            raise InputError(f"colors: region id {key!r} is not an integer") from None
        if isinstance(val, dict) and "region_id" in val:
            missing = [k for k in "hsl" if k not in val]
            if missing:
                raise InputError(f"{where}: colors[{rid}]: the saved color has no "
                                 f"{missing[0]!r}")
            out[rid] = (parse_color({k: val[k] for k in "hsl"}, name=f"colors[{rid}]"), val)
        else:
            out[rid] = (parse_color(val, name=f"colors[{rid}]"), None)
    return out, src


def _scribble_colors(
    regions: Regions, scribble: ImageSource
) -> tuple[dict[int, tuple[HSL, int, float]], str]:
    rgb, alpha = read_rgb(scribble, name="scribble")
    if rgb.shape[:2] != tuple(regions.shape):
        raise InputError(
            f"scribble: image size {rgb.shape[1]}x{rgb.shape[0]} does not match the sketch "
            f"{regions.shape[1]}x{regions.shape[0]}"
        )
    if alpha is not None and (alpha < 1.0).any():
        mark = alpha >= 0.5
        rule = "opaque pixels"
    else:
        h, s, l = rgb_to_hsl(rgb)
        mark = (s >= 0.25) & (l >= 0.08) & (l <= 0.95)
        rule = "chromatic pixels"
    labels = np.asarray(regions.labels)
    q = np.rint(rgb * 31).astype(np.int32)
    code = (q[..., 0] << 10) | (q[..., 1] << 5) | q[..., 2]
    found: dict[int, tuple[HSL, int, float]] = {}
    for r in regions:
        sl = r.slices
        sel = (labels[sl] == r.id) & mark[sl]
        n = int(sel.sum())
        if not n:
            continue
        codes = code[sl][sel]
        vals, counts = np.unique(codes, return_counts=True)
        win = vals[np.argmax(counts)]  # ties: the smaller code (np.unique sorts)
        px = rgb[sl][sel][codes == win]
        med = np.median(px, axis=0)
        hh, ss, ll = (float(v) for v in rgb_to_hsl(med))
        found[r.id] = ((hh, ss, ll), n, float(counts.max() / n))
    return found, rule


def plan_user(
    regions: Regions,
    *,
    seed: int = 0,
    colors: UserColors | None = None,
    scribble: ImageSource | None = None,
    **heuristic_options: Any,
) -> ColorPlan:
    """User colors planner, ``plan_colors(method="user")``: explicit colors or a scribble.

    ``colors={region_id: color}`` (or a JSON file of it, or a saved :class:`ColorPlan`)
    fixes those regions; with ``scribble=IMAGE`` (RGB(A) of the sketch's size) a region
    takes the most common scribble color inside it (the opaque pixels of an RGBA image,
    else the chromatic ones), and an unscribbled region the color of the nearest
    scribbled region over the adjacency graph. Regions left take heuristic colors that
    contrast with the fixed ones.

    Parameters
    ----------
    regions : Regions
        The partition to color.
    seed : int
        Seeds the heuristic colors of regions the user left out.
    colors : dict, str or path, optional
        ``{region_id: color}`` or a JSON file of it (or of a saved :class:`ColorPlan`).
    scribble : str, path or (H, W, 3|4) array, optional
        A color scribble image of the sketch's size.
    **heuristic_options
        Options of :func:`plan_heuristic` for the regions left out
        (:class:`HeuristicSettings`).

    Returns
    -------
    ColorPlan
        ``method="user"``: the given or scribbled colors ``source="user"``, the rest
        ``source="heuristic"``.

    Raises
    ------
    InputError
        Neither or both of ``colors`` and ``scribble``, an unknown region id, an
        unreadable file, a scribble of another size or a bad heuristic option.

    Examples
    --------
    >>> from texsketch.segmentation import Regions
    >>> lab = np.zeros((8, 12), np.int32); lab[:, :4] = 1; lab[:, 4:8] = 2; lab[:, 8:] = 3
    >>> plan = plan_user(Regions.from_labels(lab), colors={2: "#ffcc00"}, seed=1)
    >>> [(c.region_id, c.hex, c.source) for c in plan]
    [(1, '#8ab96b', 'heuristic'), (2, '#ffcc00', 'user'), (3, '#8ab96b', 'heuristic')]
    """
    # the heuristic's options for the regions left out, refused before any work
    fill = HeuristicSettings.from_options(**heuristic_options)
    seed = check_seed(seed)
    fixed: dict[int, RegionColor] = {}
    if colors is not None and scribble is None:
        table, src = _read_user_colors(colors)
        _check_ids(regions, table, "colors")
        for rid, ((h, s, l), rec) in table.items():
            fixed[rid] = RegionColor(
                region_id=rid, h=h, s=s, l=l,
                identified_object=(rec or {}).get("identified_object", "") or f"region {rid}",
                palette_concept=(rec or {}).get("palette_concept", "") or "user colors",
                rationale=(rec or {}).get("rationale", "") or "color given by the user",
                source="user",
            )
        params: dict[str, Any] = {"seed": seed, "colors": src or "<dict>",
                                  "given": sorted(fixed)}
    elif scribble is not None and colors is None:
        found, rule = _scribble_colors(regions, scribble)
        for rid, ((h, s, l), n, frac) in found.items():
            fixed[rid] = RegionColor(
                region_id=rid, h=h, s=s, l=l, identified_object=f"region {rid}",
                palette_concept="user scribble",
                rationale=f"scribble inside the region ({n} px, {100 * frac:.0f}% this color)",
                source="user",
            )
        inherited = _inherit(regions, found, fill.gap)
        for rid, (donor, hops) in inherited.items():
            d = fixed[donor]
            fixed[rid] = RegionColor(
                region_id=rid, h=d.h, s=d.s, l=d.l, identified_object=f"region {rid}",
                palette_concept="user scribble",
                rationale=f"no scribble; takes the scribble color of region {donor} "
                f"({hops} hop{'s' if hops > 1 else ''} over the adjacency graph)",
                source="user",
            )
        params = {
            "seed": seed,
            "scribble": str(scribble) if isinstance(scribble, str | os.PathLike) else "<array>",
            "scribble_pixels": rule, "scribbled": sorted(found), "inherited": sorted(inherited),
        }
    else:
        raise InputError("user: give exactly one of colors= and scribble=")
    return _fill_rest(regions, fixed, seed=seed, method="user", params=params,
                      heuristic_options=heuristic_options)


def _inherit(regions: Regions, found: Mapping[int, Any],
             gap: int) -> dict[int, tuple[int, int]]:
    """Nearest scribbled region over the adjacency graph for every unscribbled one."""
    graph = regions.adjacency(gap=gap)
    cent = {r.id: np.array(r.centroid) for r in regions}
    hops = {rid: 0 for rid in found}
    frontier = deque(sorted(found))
    while frontier:
        u = frontier.popleft()
        for v in sorted(graph[u]):
            if v not in hops:
                hops[v] = hops[u] + 1
                frontier.append(v)
    out = {}
    for rid in regions.ids:
        if rid in found or rid not in hops:
            continue
        # donors: scribbled regions at the minimal hop distance, reached via neighbours
        best: tuple[float, int] | None = None
        level = {rid}
        seen = {rid}
        for _ in range(hops[rid]):
            level = {v for u in level for v in graph[u] if v not in seen}
            seen |= level
        for donor in sorted(level & set(found)):
            key = (float(np.linalg.norm(cent[donor] - cent[rid])), donor)
            if best is None or key < best:
                best = key
        assert best is not None  # a region at hop distance h has a donor h hops away
        out[rid] = (best[1], hops[rid])
    return out
