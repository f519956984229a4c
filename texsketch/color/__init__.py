"""§3.2 Semantic color assignment.

``plan_colors(sketch, regions, method=...)`` gives every region an explainable base
color (:class:`ColorPlan`): the paper's vision-language model (``"vlm"``), the offline
planners (``"semantic"``, default: a category knowledge base matched to part roles;
``"heuristic"``: colour harmony), or user control (``"palette"``, ``"user"``).
See ``docs/color.md``.
"""

from ._api import DEFAULT_METHOD, METHOD_OPTIONS, PLANNERS, parse_colors_option, plan_colors
from ._convert import hex_to_rgb, hsl_to_rgb, rgb_to_hex, rgb_to_hsl
from ._heuristic import DELTA_E_MIN, SCHEMES, plan_heuristic
from ._hint import AUTO, note_category_hint, resolve_category
from ._knowledge import OBJECT, Category, KnowledgeBase, Part, load_knowledge
from ._lexicon import category_hint
from ._plan import SOURCES, ColorPlan, RegionColor
from ._roles import PartMatch, Unit, infer_units, match_parts
from ._semantic import plan_semantic
from ._settings import (
    PALETTE_ORDERS,
    RESPONSE_FORMATS,
    ColorSettings,
    HeuristicSettings,
    PaletteSettings,
    SemanticSettings,
    VlmSettings,
)
from ._table import format_plan
from ._user import plan_palette, plan_user, read_palette
from .vlm import plan_vlm

__all__ = [
    "plan_colors",
    "plan_semantic",
    "plan_heuristic",
    "plan_vlm",
    "plan_palette",
    "plan_user",
    "PLANNERS",
    "METHOD_OPTIONS",
    "ColorSettings",
    "SemanticSettings",
    "HeuristicSettings",
    "VlmSettings",
    "PaletteSettings",
    "RESPONSE_FORMATS",
    "PALETTE_ORDERS",
    "parse_colors_option",
    "read_palette",
    "DEFAULT_METHOD",
    "ColorPlan",
    "RegionColor",
    "SOURCES",
    "format_plan",
    "category_hint",
    "load_knowledge",
    "OBJECT",
    "infer_units",
    "match_parts",
    "Unit",
    "PartMatch",
    "KnowledgeBase",
    "Category",
    "Part",
    "AUTO",
    "resolve_category",
    "note_category_hint",
    "DELTA_E_MIN",
    "SCHEMES",
    "hsl_to_rgb",
    "rgb_to_hsl",
    "hex_to_rgb",
    "rgb_to_hex",
]
