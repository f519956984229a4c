"""``python -m texsketch.render SKETCH FOLDER``: a .blend that renders SKETCH with the OSL shader.

(``python -m texsketch.render --write-params`` regenerates ``osl/lib/style_params.h``.)

Segments, plans colours and describes SKETCH as ``texsketch colorize`` does, bakes the
shader's input textures and writes FOLDER/texsketch.blend (self-contained: the shader
as an internal text, the textures packed, and also written to FOLDER/textures/, which
the shader reads). Open it in Blender (Cycles, Open Shading Language on) and press F12
for the final image: the node tree is Texture Coordinate → Script (texsketch.osl) →
Emission → Output, and the compositor adds the §3.5 masks, outlines and line art.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from ..errors import InputError
from ..pipeline import colorize
from . import export_blend
from ._params import write_param_block


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line.

    Parameters
    ----------
    argv : sequence of str, optional
        The arguments; ``sys.argv[1:]`` by default.

    Returns
    -------
    int
        The exit code: 0, or 2 after a one-line error.
    """
    argv = sys.argv[1:] if argv is None else list(argv)
    if argv == ["--write-params"]:
        print(f"wrote {write_param_block()}")
        return 0
    ap = argparse.ArgumentParser(prog="python -m texsketch.render", description=__doc__)
    ap.add_argument("sketch")
    ap.add_argument("folder")
    ap.add_argument("--style", default="base")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)
    try:
        r = colorize(args.sketch, style=args.style, seed=args.seed)
        blend = export_blend(r.regions, r.plan, r.fields, args.folder, r.style,
                             seed=r.provenance["stage_seeds"]["shader"], sketch=r.sketch)
    except InputError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    print(f"wrote {blend} (open in Blender and press F12)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
