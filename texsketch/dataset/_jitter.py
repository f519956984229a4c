"""Style jitter: shader parameters sampled around a preset, per output.

Each jittered parameter has a documented spread. ``scale`` parameters are multiplied
by one factor drawn uniformly from ``[1 − a·s, 1 + a·s]`` (every element of a tuple by
the same factor, so e.g. the stroke lattice keeps its aspect); ``shift`` parameters get
one offset drawn from ``[−a·s, a·s]`` added. ``a`` is the jitter amount (1 = the table's
spreads). Values are clipped to the parameter's valid range, integers rounded.
Multiplying keeps a component a preset switched off (``mask_warp = 0`` in ``base``)
off, so a jittered ``cel`` is still cel shading.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np

from ..errors import InputError
from ..styles import Style

__all__ = ["JITTER", "jitter_style", "jitter_table"]

#: ``(parameter, kind, spread, what it changes)``; see the module docstring.
JITTER = (
    ("warp_alpha", "scale", 0.40, "warp strength of the texture coordinates"),
    ("gabor_orientations", "shift", 0.60, "orientation of the paper grain, rad"),
    ("gabor_bandwidth", "scale", 0.20, "grain anisotropy"),
    ("tooth_strength", "scale", 0.30, "paper showing through the pigment"),
    ("dot_spacing", "scale", 0.25, "stipple density"),
    ("dot_strength", "scale", 0.30, "stipple darkness"),
    ("stroke_spacing", "scale", 0.20, "stroke density"),
    ("stroke_length", "scale", 0.30, "stroke length"),
    ("stroke_width", "scale", 0.25, "stroke width"),
    ("stroke_strength", "scale", 0.30, "stroke darkness"),
    ("sat_scale", "scale", 0.15, "saturation"),
    ("lightness_scale", "scale", 0.06, "overall lightness"),
    ("mask_warp", "scale", 0.30, "watercolor bleed across the lines"),
    ("wash_scale", "scale", 0.30, "size of the watercolor washes"),
    ("edge_darkening", "scale", 0.30, "pigment pooling at edges"),
)


def _fields() -> dict[str, dataclasses.Field]:
    return {f.name: f for f in dataclasses.fields(Style)}


def jitter_table() -> list[dict[str, Any]]:
    """The jittered parameters with their spreads (for docs and the dataset card).

    Returns
    -------
    list of dict
        One ``{"parameter", "kind", "spread", "changes"}`` per entry of :data:`JITTER`.

    Examples
    --------
    >>> row = jitter_table()[0]
    >>> row["parameter"], row["kind"], row["spread"], row["changes"]
    ('warp_alpha', 'scale', 0.4, 'warp strength of the texture coordinates')
    """
    return [{"parameter": n, "kind": k, "spread": s, "changes": d} for n, k, s, d in JITTER]


def jitter_style(style: Style, seed: int, amount: float = 1.0) -> Style:
    """A copy of ``style`` with the :data:`JITTER` parameters sampled around it.

    Parameters
    ----------
    style : Style
        The preset (or any style) to sample around.
    seed : int
        Seed of the draw (derive it from the output's seed).
    amount : float
        Multiplies every spread; 0 returns ``style`` unchanged. At most 2.

    Returns
    -------
    Style
        The sampled style (validated: every value inside its declared range); the
        same seed gives the same style.

    Raises
    ------
    InputError
        ``amount`` outside [0, 2].

    Examples
    --------
    >>> from texsketch.styles import load_style
    >>> base = load_style("base")
    >>> a = jitter_style(base, 1)
    >>> base.stroke_length, round(a.stroke_length, 2), base.dot_spacing, round(a.dot_spacing, 2)
    (18.0, 17.02, 8.0, 7.25)
    >>> a == jitter_style(base, 1), a == jitter_style(base, 2), jitter_style(base, 1, 0.0) is base
    (True, False, True)
    """
    if isinstance(amount, bool) or not isinstance(amount, int | float) or not 0 <= amount <= 2:
        raise InputError(f"style jitter: expected an amount in [0, 2], got {amount!r}")
    if amount == 0:
        return style
    fields = _fields()
    rng = np.random.default_rng(int(seed))
    changes: dict[str, Any] = {}
    for name, kind, spread, _ in JITTER:
        f = fields[name]
        lo, hi = f.metadata.get("min"), f.metadata.get("max")
        u = float(rng.uniform(-1.0, 1.0)) * spread * amount  # drawn for every entry: stable
        value = getattr(style, name)
        values = value if isinstance(value, tuple) else (value,)
        new = [x * (1.0 + u) if kind == "scale" else x + u for x in values]
        new = [float(np.clip(x, -np.inf if lo is None else lo, np.inf if hi is None else hi))
               for x in new]
        if isinstance(f.default, int) and not isinstance(f.default, bool):
            new = [round(x) for x in new]
        changes[name] = tuple(new) if isinstance(value, tuple) else new[0]
    return style.replace(**changes)
