"""TexSketch: texture-aware procedural colorization of line sketches.

The pipeline (Algorithm 1 of the paper), one public function per stage:

>>> from texsketch import (colorize, composite, describe, load_sketch, plan_colors,
...                        samples, segment, stylize)
>>> sketch = load_sketch(samples.load("house"))      # §3   texsketch.io (or a path)
>>> regions = segment(sketch)                        # §3.1 texsketch.segmentation
>>> plan = plan_colors(sketch, regions, seed=0)      # §3.2 texsketch.color
>>> fields = describe(regions, seed=0)               # §3.3 texsketch.geometry
>>> layers = stylize(regions, plan, fields, "base", seed=0)  # §3.4 texsketch.stylization
>>> image = composite(sketch, layers.labels, layers.rgb)     # §3.5 texsketch.compositing
>>> image.shape, image.dtype
((512, 512, 3), dtype('uint8'))

or all at once, with every intermediate kept:

>>> result = colorize(sketch, style="base", seed=0)
>>> result.image.shape, len(result.regions) == len(result.plan)
((512, 512, 3), True)
"""

from __future__ import annotations

import importlib

# typing is not imported at run time: it would double the cost of ``import texsketch``
# (mypy treats a name TYPE_CHECKING as typing.TYPE_CHECKING)
TYPE_CHECKING = False
if TYPE_CHECKING:
    from typing import Any

__version__ = "0.1.0"

# name -> module, in pipeline order; imported on first use so that optional back
# ends and heavy dependencies cost nothing until they are needed.
_EXPORTS = {
    "load_sketch": "io",
    "save_image": "io",
    "preprocess": "segmentation",
    "segment": "segmentation",
    "Regions": "segmentation",
    "plan_colors": "color",
    "ColorPlan": "color",
    "RegionColor": "color",
    "describe": "geometry",
    "Fields": "geometry",
    "Style": "styles",
    "load_style": "styles",
    "stylize": "stylization",
    "composite": "compositing",
    "colorize": "pipeline",
    "Result": "pipeline",
    "PipelineSettings": "pipeline",
    "InputError": "errors",
}

__all__ = list(_EXPORTS)


def __getattr__(name: str) -> Any:
    if name in _EXPORTS:
        mod = importlib.import_module(f".{_EXPORTS[name]}", __name__)
        value = getattr(mod, name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'texsketch' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
