"""The one mapping from a :class:`~texsketch.styles.Style` to the OSL shader's parameters.

Parameter names are the ``Style`` field names; a choice (a string such as
``quantize_mode``) becomes the index of its value among the choices; a tuple field becomes
one scalar per element (``grain_range_0``, ``grain_range_1``; Blender's script node has no array
sockets), and the Gabor components are padded to :data:`GABOR_MAX` with zero weights.
Each component's derived constants (a, cell, ⌊r²⌋, scale, and the weight norm) are
computed in the shader from ``gabor_frequencies_k``, ``gabor_bandwidth`` and
``gabor_impulses`` (``osl/lib/gabor.h`` ``gabor_geometry``, the formulas of
:func:`texsketch.stylization.gabor_geometry`), so editing a frequency in Blender keeps
the envelope consistent. The parameter block of ``osl/texsketch.osl``
(``osl/lib/style_params.h``) is generated from the same fields, defaults and ranges:
``python -m texsketch.render --write-params`` rewrites it, and a test checks it is current.
"""

from __future__ import annotations

import dataclasses
import re
from pathlib import Path
from typing import Any

from .._checks import field_text
from ..errors import InputError
from ..styles import COMPONENTS, HATCH_MAX, NESTED, Style, StyleLike, load_style

__all__ = ["GABOR_MAX", "BAKED", "style_params", "param_block", "write_param_block", "OSL_DIR",
           "flatten_osl"]

#: Gabor components the shader has parameters for.
GABOR_MAX = 4
#: Tuples padded to a fixed number of shader parameters: (count, value of an unused slot);
#: an unused hatch layer has the threshold 1, which no tone passes.
_PADDED = {"gabor_frequencies": (GABOR_MAX, 0.1), "gabor_weights": (GABOR_MAX, 0.0),
           "gabor_orientations": (GABOR_MAX, 0.0), "gabor_follow": (GABOR_MAX, 0.0),
           "hatch_angles": (HATCH_MAX, 0.0), "hatch_follow": (HATCH_MAX, 0.0),
           "hatch_thresholds": (HATCH_MAX, 1.0)}
#: Style fields used only by the Python baking (texsketch.stylization.prepare) or by §3.5
#: compositing: they are not shader parameters.
BAKED = ("mask_warp", "mask_warp_scale", "field_blur", "wash_scale", "mask_sigma",
         "boundary_strength", "line_blend")
#: The shader folder: package data (``texsketch/osl``, in the source tree a link to the
#: top-level ``osl/`` that Blender users open), so an installed wheel renders too.
OSL_DIR = (Path(__file__).resolve().parents[1] / "osl").resolve()


#: Per-element flags (any non-zero value is on): ints with Cycles' ``checkBox`` widget,
#: so the Script node shows a tick box.
_FLAGS = ("gabor_follow", "hatch_follow")

def _group(name: str) -> tuple[int, str, str]:
    """(group index, group label, the rest of the name) of a shader parameter.

    Cycles' Script node has no panels, so the group (:data:`texsketch.styles.COMPONENTS`)
    leads each socket's label and the declarations are ordered by group.
    """
    for i, (prefix, label) in enumerate(COMPONENTS):
        if name.startswith(prefix):  # a group of one prefix drops it from the label
            alone = sum(g == label for _, g in COMPONENTS) == 1
            return i, label, name[len(prefix):] if alone else name
    return len(COMPONENTS), "", name


def _label(name: str) -> str:
    """The socket label: ``"Hatching: spacing"``, ``"Grain: gabor weights 2"``."""
    _, group, rest = _group(name)
    words = rest.replace("_", " ").strip()
    return f"{group}: {words}" if group else words


def _fields() -> list[dataclasses.Field[Any]]:
    return [f for f in dataclasses.fields(Style)
            if f.name not in ("name", "description") and f.name not in BAKED
            and f.name not in NESTED]  # §3.3 settings: they shape the baked fields


def style_params(style: StyleLike) -> dict[str, int | float]:
    """Shader parameters (name → int or float) of a style; the one mapping of both renderers.

    Parameters
    ----------
    style : str, path, Style or dict
        Anything :func:`texsketch.styles.load_style` accepts.

    Returns
    -------
    dict of str to int or float
        One entry per parameter of ``osl/texsketch.osl`` (the seeds excepted): the
        style's shader fields (a tuple as ``name_0``, ``name_1``, ...; a choice as the
        index of its value).

    Raises
    ------
    InputError
        More Gabor components than the shader has parameters for (:data:`GABOR_MAX`).

    Examples
    --------
    >>> p = style_params("base")
    >>> p["quantize_mode"], p["grain_range_0"], p["gabor_weights_3"], p["gabor_follow_0"]
    (1, 0.88, 0.0, 1)
    """
    st = load_style(style)
    out: dict[str, int | float] = {}
    n = len(st.gabor_frequencies)
    if n > GABOR_MAX:
        raise InputError(f"style {st.name!r}: the OSL shader takes at most {GABOR_MAX} Gabor "
                         f"components, the style has {n}")
    for f in _fields():
        v = getattr(st, f.name)
        if f.name in _PADDED:
            size, pad = _PADDED[f.name]
            vals = list(v) + [pad] * (size - len(v))
            for k, x in enumerate(vals):
                out[f"{f.name}_{k}"] = int(x != 0) if f.name in _FLAGS else float(x)
        elif isinstance(v, str):  # a choice: its index (quantize_mode "paper" 0, "all" 1)
            out[f.name] = int(f.metadata["choices"].index(v))
        elif isinstance(v, tuple):
            for k, x in enumerate(v):
                out[f"{f.name}_{k}"] = float(x)
        elif isinstance(v, int):
            out[f.name] = int(v)
        else:
            out[f.name] = float(v)
    return out




def _osl_number(v: float, kind: str) -> str:
    if kind == "int":
        return str(int(v))
    r = repr(float(v))
    return r if ("." in r or "e" in r or "inf" in r) else r + ".0"


def param_block() -> str:
    """The OSL parameter declarations of every style parameter (``osl/lib/style_params.h``).

    Returns
    -------
    str
        One declaration per line, with the default, ``help`` and ``min``/``max``
        metadata of the :class:`~texsketch.styles.Style` field.

    Notes
    -----
    Each declaration carries the metadata Cycles' Script node reads (its
    ``cycles/osl.py``): ``label`` (the socket's name: group and parameter, the
    declarations ordered by group, as the node has no panels) and ``widget`` —
    ``checkBox`` for the flags (a tick box) and ``mapper`` with ``options`` for a choice.
    ``help`` and ``min``/``max`` are written too: Cycles 5.0 applies them to OSL camera
    properties, not to Script node sockets (other OSL hosts read them). (``widget
    "null"`` hides a socket's value, and Cycles then renders the ``.oso`` default
    instead of the value set: no parameter uses it.)

    Examples
    --------
    >>> decl, meta = param_block().splitlines()[5].split(" [[ ")
    >>> decl, meta.split(", ")[0], meta.split(", ")[2:]
    ('    float dir_offset = 0.5', 'string label = "Direction: offset"', \
['float min = 0.0', 'float max = 4.0 ]],'])
    """
    defaults = style_params(Style())
    meta = {f.name: f.metadata for f in _fields()}
    text = {f.name: field_text(f) for f in _fields()}
    lines = ["// GENERATED by `python -m texsketch.render --write-params` from",
             "// texsketch.styles.Style: every shader parameter with its default, help and",
             "// range. Do not edit.",
             "// (one declaration per line, each ending with a comma: included inside the",
             "// shader's parameter list)"]
    for name, v in sorted(defaults.items(), key=lambda kv: _group(kv[0])[0]):
        kind = "int" if isinstance(v, int) else "float"
        base = name if name in meta else name.rsplit("_", 1)[0]
        m = meta[base]
        doc = (text[base] or base.replace("_", " ")).replace('"', "'")
        lo, hi = m.get("min"), m.get("max")
        if m.get("choices"):
            doc = f"{doc}; " + ", ".join(f"{i} = {c}" for i, c in enumerate(m["choices"]))
            lo, hi = 0, len(m["choices"]) - 1
        if name != base:
            doc = f"{doc} [{name.rsplit('_', 1)[1]}]"
        items = [f'string label = "{_label(name)}"', f'string help = "{doc}"']
        widget = ""
        if base in _FLAGS:
            widget, lo, hi = "checkBox", None, None
        elif m.get("choices"):
            widget = "mapper"
            items.append('string options = "' + "|".join(
                f"{c}:{i}" for i, c in enumerate(meta[base]["choices"])) + '"')
        if widget:
            items.append(f'string widget = "{widget}"')
        if lo is not None:
            items.append(f"{kind} min = {_osl_number(lo, kind)}")
        if hi is not None:
            items.append(f"{kind} max = {_osl_number(hi, kind)}")
        lines.append(f"    {kind} {name} = {_osl_number(v, kind)} [[ {', '.join(items)} ]],")
    return "\n".join(lines) + "\n"


def write_param_block() -> Path:
    """Rewrite ``osl/lib/style_params.h`` from :class:`~texsketch.styles.Style`.

    Returns
    -------
    Path
        The file written.
    """
    path = OSL_DIR / "lib" / "style_params.h"
    path.write_text(param_block(), encoding="utf-8")
    return path


_INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"\s*$')


def flatten_osl(source: Path | str) -> str:
    """The shader's source with every ``#include "..."`` replaced by the file's text.

    Blender compiles an internal (text datablock) Script node from a temporary file, where
    ``lib/*.h`` cannot be found: the exported ``.blend`` holds this one-file source. Each
    header is inlined once (they have include guards), relative to the file including it.

    Parameters
    ----------
    source : path-like
        The ``.osl`` file.

    Returns
    -------
    str
        The source without local includes.

    Raises
    ------
    InputError
        A missing shader or header (one line naming it).

    Examples
    --------
    >>> text = flatten_osl(OSL_DIR / "texsketch.osl")
    >>> '#include "' in text, "int lowbias32(int v)" in text, text.count("#define TEXSKETCH_HASH_H")
    (False, True, 1)
    """
    done: set[Path] = set()

    def inline(path: Path, chain: tuple[str, ...]) -> list[str]:
        if not path.is_file():
            raise InputError(f"{path}: no such OSL file (included from "
                             f"{' -> '.join(chain) or 'the command'})")
        done.add(path)
        out = [f"// ---- {path.name} ----"] if chain else []
        for line in path.read_text("utf-8").splitlines():
            m = _INCLUDE.match(line)
            if m is None:
                out.append(line)
                continue
            inc = (path.parent / m.group(1)).resolve()
            if inc not in done:
                out.extend(inline(inc, (*chain, path.name)))
        return out

    return "\n".join(inline(Path(source).resolve(), ())) + "\n"
