"""§5 styles: every shader parameter in one frozen, self-validating dataclass.

A style is data, not code: presets are TOML files next to this module
(``base``, ``cel``, ``watercolor``, ...). A user's own TOML file works wherever a
preset name does; it may start with ``extends = "base"`` and change only a few keys.
TOML sections flatten into parameter prefixes: ``[gabor] frequencies = [...]`` sets
``gabor_frequencies``.
"""

from __future__ import annotations

import dataclasses
import math
import tomllib
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

from ..constants import DIR_SAMPLE_OFFSET, TAU_P
from ..errors import InputError

__all__ = ["Style", "load_style", "preset_names", "list_styles"]


def _p(default, lo=None, hi=None, doc=""):
    return field(default=default, metadata={"min": lo, "max": hi, "doc": doc})


@dataclass(frozen=True)
class Style:
    """Every parameter of the procedural shader (§3.4) and of compositing (§3.5).

    Ranges ``[a, b]`` are the targets of ``remap(field, 0, 1, a, b)`` (a lightness
    multiplier at field value 0 and at 1). ``*_levels`` are the L of Q(v, L); below 2
    means no quantisation.
    """

    name: str = "custom"
    description: str = ""

    # §3.4.1 direction-field sampling and §3.4.2 warping
    dir_offset: float = _p(DIR_SAMPLE_OFFSET, 0.0, 4.0, "p' = p − offset·u(p)")
    warp_alpha: float = _p(2.0, 0.0, 32.0, "α of warp(I, s, u, α)")
    warp_noise_scale: float = _p(24.0, 0.0, 1024.0, "scale of the noise s; 0 = uniform s = 1")

    # §3.4.5 multi-frequency Gabor noise (paper grain / charcoal tooth)
    gabor_frequencies: tuple = _p((0.32, 0.16, 0.06), 0.001, 0.5, "F_k = 1/λ_k, cycles/px")
    gabor_weights: tuple = _p((0.5, 0.3, 0.2), -10.0, 10.0, "w_k")
    gabor_orientations: tuple = _p((0.0, 1.1, 2.3), -2 * math.pi, 2 * math.pi, "θ_k, rad")
    gabor_bandwidth: float = _p(0.7, 0.05, 4.0, "Gaussian width a relative to F")
    gabor_impulses: int = _p(6, 1, 64, "impulses per cell")
    gabor_follow: tuple = _p((1.0, 0.0, 0.0), 0.0, 1.0,
                             "per component: 1 = θ_k relative to the direction field")
    gabor_orientation_bins: int = _p(6, 2, 32, "orientations interpolated when following")
    grain_range: tuple = _p((0.86, 1.12), 0.0, 2.0, "remap of 𝒢 from [−1, 1]")
    tooth_strength: float = _p(0.0, 0.0, 1.0, "paper showing through where 𝒢 is high")
    tooth_threshold: float = _p(0.25, -1.0, 1.0, "𝒢 above which the paper shows")
    tooth_edge_pressure: float = _p(0.6, 0.0, 1.0, "less paper near edges (more pressure)")

    # shading from the descriptor fields (§3.4.6), quantised (§3.4.4)
    shadow_range: tuple = _p((1.0, 0.62), 0.0, 2.0, "multiplier at M_shadow = 0 and 1")
    shadow_levels: int = _p(4, 0, 64)
    curv_range: tuple = _p((1.0, 0.78), 0.0, 2.0, "multiplier at M_curv = 0 and 1")
    curv_levels: int = _p(4, 0, 64)
    rim_range: tuple = _p((0.82, 1.0), 0.0, 2.0, "multiplier at M_dist = 0 (edge) and 1")
    dist_levels: int = _p(5, 0, 64)
    dither: float = _p(0.6, 0.0, 4.0, "dither amplitude before Q, in quantisation steps")
    field_blur: float = _p(0.0, 0.0, 32.0, "Gaussian σ (px) on shadow/curv before Q")

    # §3.4.3 stochastic dots
    dot_tau: float = _p(TAU_P, 0.0, 1.0, "τ_p of the dot lattice")
    dot_spacing: float = _p(8.0, 2.0, 256.0, "Δ, px")
    dot_eta: float = _p(3.0, 0.0, 64.0, "η, px")
    dot_r0: float = _p(1.2, 0.0, 32.0, "r_0, px")
    dot_noise_scale: float = _p(40.0, 0.1, 4096.0, "s, px")
    dot_strength: float = _p(0.22, 0.0, 1.0, "darkening at full coverage")

    # §3.4.3 contour-aligned strokes
    stroke_tau: float = _p(TAU_P, 0.0, 1.0, "τ_p of the stroke lattice")
    stroke_spacing: tuple = _p((11.0, 11.0), 2.0, 512.0, "(Δx, Δy), px")
    stroke_length: float = _p(18.0, 0.0, 512.0, "ℓ, px")
    stroke_width: float = _p(1.6, 0.0, 32.0, "px")
    stroke_eta: float = _p(4.0, 0.0, 64.0, "jitter of x_0, px")
    stroke_min_length: float = _p(0.45, 0.0, 1.0, "N(x_0, ξ) remapped to [this, 1]")
    stroke_taper: float = _p(0.6, 0.0, 1.0, "pressure falloff toward the ends")
    stroke_strength: float = _p(0.3, 0.0, 1.0, "darkening at full coverage")
    stroke_edge_bias: float = _p(0.5, 0.0, 1.0, "strokes fade toward the interior (M_dist)")

    # saturation and lightness
    sat_range: tuple = _p((1.0, 1.25), 0.0, 4.0, "S multiplier at primitive density 0, 1")
    sat_scale: float = _p(1.0, 0.0, 4.0)
    lightness_scale: float = _p(1.0, 0.0, 4.0)
    lightness_clip: tuple = _p((0.04, 0.97), 0.0, 1.0)

    # watercolor: warped masks, washes, pigment pooling at edges
    mask_warp: float = _p(0.0, 0.0, 64.0, "amplitude of the region-mask warp, px")
    mask_warp_scale: float = _p(36.0, 1.0, 4096.0, "feature size of the warp noise, px")
    wash_octaves: int = _p(0, 0, 8, "fBm octaves of the low-frequency wash; 0 = off")
    wash_scale: float = _p(90.0, 1.0, 4096.0, "px")
    wash_range: tuple = _p((0.85, 1.12), 0.0, 2.0, "remap of the wash from [−1, 1]")
    edge_darkening: float = _p(0.0, 0.0, 1.0, "pigment pooling along the warped edge")
    edge_width: float = _p(3.0, 0.1, 64.0, "px")

    # §3.5 compositing
    mask_sigma: float = _p(0.7, 0.0, 8.0, "anti-aliasing σ of the region masks, px")
    boundary_strength: float = _p(0.25, 0.0, 1.0, "MergedBoundary subtracted")
    line_blend: float = _p(1.0, 0.0, 1.0, "original line art multiplied back")

    def __post_init__(self):
        for f in dataclasses.fields(self):
            v = getattr(self, f.name)
            if f.name in ("name", "description"):
                if not isinstance(v, str):
                    raise InputError(f"style parameter {f.name!r}: expected a string, got {v!r}")
                continue
            _check(f, v)

    @property
    def params(self) -> dict:
        """All parameters as a plain dict (for provenance and TOML)."""
        return dataclasses.asdict(self)

    def replace(self, **changes) -> Style:
        """A copy with some parameters changed (validated); unknown names raise."""
        unknown = sorted(set(changes) - {f.name for f in dataclasses.fields(self)})
        if unknown:
            raise InputError(f"style parameter {unknown[0]!r}: unknown; see `texsketch styles`")
        return dataclasses.replace(self, **{k: _coerce(self, k, v) for k, v in changes.items()})

    def to_toml(self) -> str:
        lines = []
        for k, v in self.params.items():
            if isinstance(v, str):
                lines.append(f'{k} = "{v}"')
            elif isinstance(v, bool):
                lines.append(f"{k} = {'true' if v else 'false'}")
            elif isinstance(v, tuple):
                lines.append(f"{k} = [{', '.join(repr(float(x)) for x in v)}]")
            else:
                lines.append(f"{k} = {v!r}")
        return "\n".join(lines) + "\n"


def _check(f: dataclasses.Field, v) -> None:
    lo, hi = f.metadata.get("min"), f.metadata.get("max")
    kind = type(f.default)
    name = f.name
    if kind is bool:
        if not isinstance(v, bool):
            raise InputError(f"style parameter {name!r}: expected true or false, got {v!r}")
        return
    values = v if kind is tuple else (v,)
    if kind is tuple:
        if not isinstance(v, tuple) or not v:
            raise InputError(f"style parameter {name!r}: expected a list of numbers, got {v!r}")
        fixed = len(f.default) if name.endswith(("_range", "_spacing", "_clip")) else None
        if fixed and len(v) != fixed:
            raise InputError(f"style parameter {name!r}: expected {fixed} numbers, got {len(v)}")
    for x in values:
        if isinstance(x, bool) or not isinstance(x, int | float):
            raise InputError(f"style parameter {name!r}: expected a number, got {x!r}")
        if kind is int and not isinstance(x, int):
            raise InputError(f"style parameter {name!r}: expected an integer, got {x!r}")
        if not math.isfinite(x) or (lo is not None and x < lo) or (hi is not None and x > hi):
            raise InputError(f"style parameter {name!r}: {x!r} is outside [{lo}, {hi}]")


def _coerce(style: Style, name: str, v):
    f = {x.name: x for x in dataclasses.fields(style)}[name]
    if isinstance(f.default, tuple) and isinstance(v, list):
        return tuple(v)
    if isinstance(f.default, float) and isinstance(v, int) and not isinstance(v, bool):
        return float(v)
    return v


def _flatten(d: dict, prefix: str = "") -> dict:
    out = {}
    for k, v in d.items():
        key = f"{prefix}{k}"
        if isinstance(v, dict):
            out.update(_flatten(v, f"{key}_"))
        else:
            out[key] = v
    return out


def preset_names() -> list[str]:
    """Names of the bundled presets."""
    root = resources.files(__name__)
    return sorted(p.name[:-5] for p in root.iterdir() if p.name.endswith(".toml"))


def _read_toml(text: str, origin: str) -> dict:
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise InputError(f"{origin}: invalid TOML ({e})") from None


def load_style(style="base", **overrides) -> Style:
    """A :class:`Style` from a preset name, a TOML path, a ``Style`` or a dict.

    Parameters
    ----------
    style : str, path-like, Style or dict
        A preset name (see :func:`preset_names`), a path to a ``.toml`` file, an
        existing ``Style``, or a mapping of parameters.
    **overrides
        Parameters to change (validated like the file's).

    Raises
    ------
    InputError
        Unknown preset or parameter, or an out-of-range value, naming it.

    >>> load_style("cel").name
    'cel'
    >>> load_style("base", stroke_length=30.0).stroke_length
    30.0
    """
    return _load(style, overrides, depth=0)


def _read_style_file(path: Path) -> str:
    if not path.is_file():
        raise InputError(f"{path}: no such style file")
    try:
        raw = path.read_bytes()
    except OSError as e:
        raise InputError(f"{path}: cannot read the style file ({e.strerror})") from None
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as e:
        raise InputError(f"{path}: not UTF-8 text (byte {e.start}); TOML files are UTF-8") from None


def _load(style, overrides, depth, folder: Path | None = None) -> Style:
    """``folder``: where a relative ``extends`` path of the including file is resolved."""
    if depth > 8:
        raise InputError("style: 'extends' chain is too deep (a cycle?)")
    if isinstance(style, Style):
        return style.replace(**overrides) if overrides else style
    here = None
    if isinstance(style, dict):
        data, origin = dict(style), "style"
    elif isinstance(style, str | Path) or hasattr(style, "__fspath__"):
        text_path = Path(style)
        if folder is not None and not text_path.is_absolute():
            text_path = folder / text_path
        if isinstance(style, str) and style in preset_names():
            origin = f"preset {style!r}"
            text = resources.files(__name__).joinpath(f"{style}.toml").read_text("utf-8")
        elif text_path.suffix == ".toml" or text_path.exists():
            origin = str(text_path)
            text = _read_style_file(text_path)
            here = text_path.parent
        else:
            raise InputError(
                f"style {style!r}: unknown; presets: {', '.join(preset_names())} "
                "(or give a .toml file)"
            )
        data = _read_toml(text, origin)
    else:
        raise InputError(
            f"style: expected a preset name, a .toml path, a Style or a dict, got {style!r}"
        )
    data = _flatten(data)
    parent = data.pop("extends", None)
    if parent is not None and not (isinstance(parent, str) and parent):
        raise InputError(
            f"{origin}: 'extends' must be a preset name or a .toml path, got {parent!r}"
        )
    try:
        base = _load(parent, {}, depth + 1, here) if parent else Style()
    except InputError as e:
        msg = str(e)
        raise InputError(msg if msg.startswith(origin) else f"{origin}: {msg}") from None
    fields = {f.name for f in dataclasses.fields(Style)}
    for k in data:
        if k not in fields:
            raise InputError(f"{origin}: unknown style parameter {k!r}")
    if "name" not in data and not isinstance(style, Style | dict):
        data["name"] = Path(str(style)).stem
    try:
        return base.replace(**(data | overrides))
    except InputError as e:
        if origin == "style" or str(e).startswith(origin):
            raise
        raise InputError(f"{origin}: {e}") from None


def list_styles() -> list[tuple[str, str]]:
    """``(name, one-line description)`` of every preset."""
    return [(n, load_style(n).description) for n in preset_names()]
