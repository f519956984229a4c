"""Every default ``--help`` shows is read from the library, so it cannot drift (#10).

The expected values below are taken from the library here, independently of the
command modules: the functions' signatures, the settings dataclasses, ``SamConfig``
and the module constants. A default written by hand in a help string ("(default 20)")
fails :func:`test_defaults_are_shown_in_one_form`.
"""

import argparse
import dataclasses
import inspect
import re

import pytest

from texsketch import metrics
from texsketch.bench import bench_colorize
from texsketch.cli import COMMANDS, build_parser
from texsketch.cli._demo import DEMO_OUT, DEMO_STYLES
from texsketch.color import AUTO, plan_colors, vlm
from texsketch.color.vlm import _planner
from texsketch.dataset import DatasetSettings, generate, make_cluster
from texsketch.dataset._inputs import QUICKDRAW_SIZE, QUICKDRAW_WIDTH
from texsketch.geometry import describe
from texsketch.pipeline import PipelineSettings, colorize
from texsketch.segmentation import segment
from texsketch.segmentation._sam_amg import SamConfig
from texsketch.settings import (
    DescribeSettings,
    HeuristicSettings,
    SegmentSettings,
    SemanticSettings,
    VlmSettings,
)
from texsketch.viz import style_rows


def sig(fn, name):
    return inspect.signature(fn).parameters[name].default


def field(cls, name):
    return next(f.default for f in dataclasses.fields(cls) if f.name == name)


SEGMENT = {"method": sig(segment, "method"), "min_area": field(SegmentSettings, "min_area"),
           "smooth_sigma": field(SegmentSettings, "smooth_sigma"),
           "points_per_side": field(SamConfig, "points_per_side")}
COLORS = {"colors": PipelineSettings().planner.method, "category": AUTO,
          "contrast": field(HeuristicSettings, "contrast"),
          "knowledge": field(SemanticSettings, "knowledge"),
          "timeout": field(VlmSettings, "timeout"),
          "run_timeout": field(VlmSettings, "run_timeout"),
          "cache_dir": vlm.default_cache_dir(),
          "base_url": "$TEXSKETCH_VLM_BASE_URL", "model": "$TEXSKETCH_VLM_MODEL"}
DESCRIBE = {f.name: f.default for f in dataclasses.fields(DescribeSettings)}
EXPECTED = {
    "demo": {"out": DEMO_OUT, "seed": sig(style_rows, "seed"), "styles": DEMO_STYLES},
    "segment": SEGMENT,
    "colors": {**SEGMENT, **COLORS, "seed": sig(plan_colors, "seed")},
    "describe": {**SEGMENT, **DESCRIBE, "seed": sig(describe, "seed")},
    "colorize": {**SEGMENT, **COLORS, "seed": sig(colorize, "seed"),
                 "style": PipelineSettings().style.name,
                 "renderer": field(PipelineSettings, "renderer")},
    "generate": {**SEGMENT, **COLORS,
                 **{k: sig(generate, k) for k in ("layout", "styles", "variants",
                                                  "style_jitter", "seed", "format",
                                                  "shard_size", "vlm_concurrency")},
                 "cluster_jobs": sig(generate, "jobs"),
                 "cluster_cores": sig(make_cluster, "cores"),
                 "cluster_memory": sig(make_cluster, "memory"),
                 "size": QUICKDRAW_SIZE, "line_width": QUICKDRAW_WIDTH,
                 **{f.name: f.default for f in dataclasses.fields(DatasetSettings)}},
    "evaluate": {**SEGMENT,
                 "seed": sig(metrics.summarize, "seed")},
    "bench": {k: sig(bench_colorize, k) for k in ("sizes", "repeats", "style")},
}
#: Defaults that are a rule, not a value.
DESCRIBED = {"all", "one per core", "= cores", "the folder's name", "the style's"}


def fmt(v):
    if isinstance(v, float):
        return f"{v:g}"
    if isinstance(v, tuple | list):
        return ",".join(fmt(x) for x in v)
    return str(v)


def _parsers():
    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return sub.choices


PARSERS = _parsers()


def _shown(command):
    """``dest -> the default its --help shows`` (the first word after ``default:``)."""
    out = {}
    for action in PARSERS[command]._actions:
        m = re.search(r"\(default: (.+?)(?:;|\)$| px at )", action.help or "")
        if m:
            out[action.dest] = m.group(1)
    return out


@pytest.mark.parametrize("command", list(COMMANDS))
def test_defaults_shown_are_the_librarys(command):
    shown = _shown(command)
    expected = EXPECTED.get(command, {})
    unknown = {d: v for d, v in shown.items() if d not in expected and v not in DESCRIBED}
    assert unknown == {}, "a default in --help with no library source"
    assert {d: v for d, v in shown.items() if d in expected} == \
        {d: fmt(v) for d, v in expected.items() if d in shown}
    options = {a.dest for a in PARSERS[command]._actions}
    assert set(expected) & options <= set(shown), "an option whose default --help omits"


@pytest.mark.parametrize("command", list(COMMANDS))
def test_defaults_are_shown_in_one_form(command):
    """``(default: X)`` only: ``default 20``, ``(default)`` or ``default auto`` would be
    written by hand."""
    for action in PARSERS[command]._actions:
        text = (action.help or "").replace("(default: ", "")
        assert "default" not in text, (command, action.dest, action.help)


def test_values_passed_on_are_the_librarys_too():
    """Options the command always passes (``generate``'s) take their argparse default from
    the library, so what runs is what --help says."""
    p = PARSERS["generate"]
    for dest, value in EXPECTED["generate"].items():
        default = p.get_default(dest)
        if default not in (None, argparse.SUPPRESS):
            assert fmt(default) == fmt(value), dest


def test_environment_defaults_are_the_planners():
    source = inspect.getsource(_planner)
    assert 'os.environ.get("TEXSKETCH_VLM_BASE_URL")' in source
    assert 'os.environ.get("TEXSKETCH_VLM_MODEL")' in source
