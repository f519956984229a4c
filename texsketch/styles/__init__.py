"""§5 styles: every shader parameter in one frozen, self-validating dataclass.

A style is data, not code: presets are TOML files next to this module
(``base``, ``cel``, ``watercolor``, ...). A user's own TOML file works wherever a
preset name does; it may start with ``extends = "base"`` and change only a few keys.
TOML sections flatten into parameter prefixes: ``[gabor] frequencies = [...]`` sets
``gabor_frequencies``. :func:`sample_style` draws new styles inside a preset's plausible
ranges (the ``spread`` of each sampled field).

The package: the model (:class:`Style`, ``_model``), TOML syntax (``_toml``), presets
and files (:func:`load_style`, ``_presets``), tables (``_tables``) and the sampler
(``_sampler``).
"""

from ._model import (
    COMPONENTS,
    HATCH_MAX,
    LAYER_TUPLES,
    NESTED,
    QUANTIZE_MODES,
    RENAMED,
    Style,
    StyleLike,
    component,
)
from ._presets import load_style, preset_names, preset_notes
from ._sampler import (
    FAMILIES_ANY,
    plausible_range,
    sample_style,
    sampled_parameters,
    sampler_table,
)
from ._tables import list_styles, parameter_source, parameter_table

__all__ = ["Style", "StyleLike", "load_style", "preset_names", "list_styles", "QUANTIZE_MODES",
           "RENAMED", "NESTED", "HATCH_MAX", "LAYER_TUPLES", "parameter_table", "parameter_source",
           "preset_notes",
           "sample_style", "plausible_range", "sampled_parameters", "sampler_table",
           "FAMILIES_ANY", "COMPONENTS", "component"]
