"""The public API: exported names, one set of input checks, one home for every default."""

from __future__ import annotations

import dataclasses
import inspect
import math
import pkgutil
import subprocess
import sys
import types

import numpy as np
import pytest

import texsketch
from texsketch import InputError, Style, composite, plan_colors, segment, stylize
from texsketch.color import METHOD_OPTIONS
from texsketch.segmentation import Regions
from texsketch.stylization import dot_layer, stroke_layer

# a closed square on white paper: one region after the border filter
SQUARE = np.ones((48, 48), np.float32)
SQUARE[10:38, 10] = SQUARE[10:38, 37] = SQUARE[10, 10:38] = SQUARE[37, 10:38] = 0.0


def test_no_submodule_shadows_an_exported_name():
    """A submodule named like an export would replace the function once imported."""
    modules = {m.name for m in pkgutil.iter_modules(texsketch.__path__)}
    assert not modules & set(texsketch.__all__)


@pytest.mark.slow
def test_exports_are_the_functions_after_colorize_in_a_fresh_interpreter():
    code = """
import types
import numpy as np
import texsketch
from texsketch import colorize
img = np.ones((40, 40), np.float32); img[8:32, 8] = img[8:32, 31] = 0
img[8, 8:32] = img[31, 8:32] = 0
colorize(img, seed=0)
import texsketch.segmentation, texsketch.stylization, texsketch.compositing  # noqa: E401
from texsketch import *  # noqa: F403
bad = [n for n in texsketch.__all__ if isinstance(getattr(texsketch, n), types.ModuleType)]
assert not bad, bad
from texsketch import segment, stylize, composite, describe, plan_colors
assert all(callable(f) and not isinstance(f, types.ModuleType)
           for f in (segment, stylize, composite, describe, plan_colors))
print("ok")
"""
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=300)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "ok"


def test_every_export_resolves_and_none_is_a_module():
    for name in texsketch.__all__:
        assert not isinstance(getattr(texsketch, name), types.ModuleType), name
    assert set(texsketch.__all__) <= set(dir(texsketch))
    with pytest.raises(AttributeError, match="no attribute 'nope'"):
        texsketch.nope  # noqa: B018


# --- one set of checks ----------------------------------------------------------------------
@pytest.mark.parametrize("seed", [3.7, "3", True, -1, None, 2**64, np.float64(1.0)])
def test_every_entry_point_refuses_the_same_bad_seeds(seed):
    regions = segment(SQUARE)
    plan = plan_colors(None, regions, seed=0)
    fields = texsketch.describe(regions, seed=0)
    calls = [
        lambda: plan_colors(None, regions, seed=seed),
        lambda: texsketch.describe(regions, seed=seed),
        lambda: stylize(regions, plan, fields, seed=seed),
        lambda: texsketch.colorize(SQUARE, seed=seed),
    ]
    for call in calls:
        with pytest.raises(InputError, match=r"^seed: expected a non-negative integer"):
            call()


def test_numpy_integer_seeds_are_accepted():
    assert texsketch.colorize(SQUARE, seed=np.int64(2)).seed == 2


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"bogus": 1}, r"^bogus: not an option of the 'lineart' segmenter; valid: "),
        ({"min_area": "x"}, r"^min_area: expected an integer, got 'x'"),
        ({"min_area": 2.5}, r"^min_area: expected an integer, got 2.5"),
        ({"smooth_sigma": 1e6}, r"^smooth_sigma: must be in \[0, 16\], got 1000000.0"),
        ({"smooth_sigma": math.inf}, r"^smooth_sigma: expected a finite number, got inf"),
        ({"smooth_sigma": math.nan}, r"^smooth_sigma: expected a finite number, got nan"),
        ({"margin": -1}, r"^margin: must be in \[0, 256\], got -1"),
        ({"drop_border": "no"}, r"^drop_border: expected True or False, got 'no'"),
        ({"method": "magic"}, r"^method: unknown segmenter 'magic'; valid: lineart, sam"),
        ({"radii": (6, 0)}, r"^radii: must be in \[1, 64\], got 0"),
        ({"ink_threshold": math.nan}, r"^ink_threshold: expected a finite number, got nan"),
        ({"preprocess_options": {"sigma_space": math.inf}}, r"^sigma_space: expected a finite"),
        ({"preprocess_options": {"sigma": 1}}, r"^sigma: not an option of preprocess"),
    ],
)
def test_segment_refuses_bad_options_by_name(kwargs, match):
    with pytest.raises(InputError, match=match):
        segment(SQUARE, **kwargs)


def test_planner_options_are_the_back_ends_keyword_parameters():
    from texsketch.color import plan_heuristic, plan_palette, plan_semantic, plan_user, plan_vlm

    def kw(f):
        return {p.name for p in inspect.signature(f).parameters.values()
                if p.kind is p.KEYWORD_ONLY} - {"seed", "exclude"}

    assert set(METHOD_OPTIONS["heuristic"]) == kw(plan_heuristic)
    assert set(METHOD_OPTIONS["palette"]) == kw(plan_palette)
    assert set(METHOD_OPTIONS["vlm"]) == kw(plan_vlm) | kw(plan_heuristic)
    assert set(METHOD_OPTIONS["user"]) == kw(plan_user) | kw(plan_heuristic)
    assert set(METHOD_OPTIONS["semantic"]) == kw(plan_semantic) | kw(plan_heuristic)
    regions = Regions.from_labels(np.ones((4, 4), np.int32))
    with pytest.raises(InputError, match=r"^bogus: not an option of the 'semantic' planner"):
        plan_colors(None, regions, bogus=1)


# --- one home for every default ---------------------------------------------------------
def _defaults(f):
    return {p.name: p.default for p in inspect.signature(f).parameters.values()
            if p.default is not p.empty}


@pytest.mark.parametrize(
    ("function", "prefix", "rename"),
    [
        (dot_layer, "dot_", {"tau_p": "dot_tau"}),
        (stroke_layer, "stroke_", {"tau_p": "stroke_tau"}),
        (composite, "", {}),
    ],
)
def test_component_defaults_are_the_style_defaults(function, prefix, rename):
    style = Style()
    claimed = 0
    for name, default in _defaults(function).items():
        field = rename.get(name, prefix + name)
        if hasattr(style, field):
            assert default == getattr(style, field), (function.__name__, name)
            claimed += 1
    assert claimed >= 3


def test_paper_constants_are_all_used():
    """constants.py holds only values something uses (no dead constants)."""
    import pathlib

    from texsketch import constants

    root = pathlib.Path(texsketch.__file__).parent
    sources = [p.read_text("utf-8") for p in [*root.rglob("*.py"),
                                               *(root.parent / "study").rglob("*.py")]
               if p.name != "constants.py"]
    unused = [n for n in dir(constants) if n.isupper()
              and not any(n in s for s in sources)]
    assert not unused, unused


def test_stage_settings_defaults_are_the_functions_defaults():
    from texsketch.segmentation import (
        LineartSettings,
        PreprocessSettings,
        SegmentSettings,
        segment_lineart,
    )
    from texsketch.segmentation._postprocess import finalize_labels
    from texsketch.segmentation._preprocess import preprocess

    for settings, functions in [
        (SegmentSettings, [segment, finalize_labels]),
        (LineartSettings, [segment_lineart]),
        (PreprocessSettings, [preprocess]),
    ]:
        fields = {f.name: f.default for f in dataclasses.fields(settings)}
        for f in functions:
            for name, default in _defaults(f).items():
                if name in fields:
                    assert default == fields[name], (f.__name__, name)


# --- every numeric setting has a finite range, NaN/inf refused by name (#12 item 2) -------
@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"ring_radius": 10000}, r"^ring_radius: must be in \[1, 32\], got 10000"),
        ({"pca_radius": 3000}, r"^pca_radius: must be in \[1, 32\], got 3000"),
        ({"span_radius": 10000}, r"^span_radius: must be in \[0, 64\], got 10000"),
        ({"blur": 1000000001}, r"^blur: must be in \[1, 255\], got 1000000001"),
        ({"blur": 4}, r"^blur: must be odd, got 4"),
        ({"sigma": math.nan}, r"^sigma: expected a finite number, got nan"),
        ({"sigma": 0}, r"^sigma: must be in \(0, 100000\], got 0"),
        ({"gamma": math.inf}, r"^gamma: expected a finite number, got inf"),
        ({"light_angle": math.inf}, r"^light_angle: expected a finite number, got inf"),
        ({"d_max": -1.0}, r"^d_max: must be in \(0, 1e\+06\], got -1.0"),
        ({"curv_smooth": math.nan}, r"^curv_smooth: expected a finite number, got nan"),
        ({"nearest": "fast"}, r"^nearest: unknown 'fast'; valid: edt, jfa"),
        ({"kmeans": "sklearn"}, r"^kmeans: unknown 'sklearn'; valid: batched, opencv"),
    ],
)
def test_describe_refuses_out_of_range_settings_by_name(kwargs, match):
    regions = segment(SQUARE)
    with pytest.raises(InputError, match=match):
        texsketch.describe(regions, **kwargs)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"timeout": math.inf}, r"^timeout: expected a finite number, got inf"),
        ({"timeout": 0}, r"^timeout: must be in \(0, 3600\], got 0"),
        ({"max_side": 10**9}, r"^max_side: must be in \[32, 4096\]"),
        ({"max_retries": -1}, r"^max_retries: must be in \[0, 20\], got -1"),
        ({"temperature": math.nan}, r"^temperature: expected a finite number, got nan"),
        ({"backoff": math.inf}, r"^backoff: expected a finite number, got inf"),
        ({"response_format": "xml"}, r"^response_format: unknown 'xml'; valid: auto, "),
    ],
)
def test_vlm_refuses_out_of_range_settings_before_any_request(kwargs, match):
    regions = segment(SQUARE)

    class NoClient:  # any request would fail the test
        def __getattr__(self, name):
            raise AssertionError("the client was used")

    with pytest.raises(InputError, match=match):
        plan_colors(SQUARE, regions, method="vlm", model="m", client=NoClient(), **kwargs)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"mask_sigma": math.inf}, r"^mask_sigma: expected a finite number, got inf"),
        ({"mask_sigma": 100.0}, r"^mask_sigma: must be in \[0, 8\], got 100.0"),
        ({"boundary_strength": math.nan}, r"^boundary_strength: expected a finite number"),
        ({"line_blend": 2}, r"^line_blend: must be in \[0, 1\], got 2"),
    ],
)
def test_composite_refuses_settings_outside_the_style_ranges(kwargs, match):
    lab = np.zeros(SQUARE.shape, np.int32)
    with pytest.raises(InputError, match=match):
        composite(SQUARE, lab, np.zeros((*SQUARE.shape, 3), np.float32), **kwargs)


def test_every_settings_field_has_a_finite_range_or_is_not_numeric():
    """The one place ranges live: every numeric settings field declares both bounds."""
    from texsketch.color import HeuristicSettings, VlmSettings
    from texsketch.geometry import DescribeSettings
    from texsketch.segmentation import LineartSettings, PreprocessSettings, SegmentSettings

    for cls in (SegmentSettings, LineartSettings, PreprocessSettings, DescribeSettings,
                HeuristicSettings, VlmSettings):
        for f in dataclasses.fields(cls):
            numeric = isinstance(f.default, int | float) and not isinstance(f.default, bool)
            if numeric or f.metadata.get("min") is not None:
                lo, hi = f.metadata["min"], f.metadata["max"]
                assert lo is not None and hi is not None, (cls.__name__, f.name)
                assert math.isfinite(lo) and math.isfinite(hi) and lo <= hi
                if f.default is not None and numeric:
                    assert lo <= f.default <= hi, (cls.__name__, f.name)
            assert f.metadata.get("doc"), (cls.__name__, f.name)
        cls()  # the defaults are valid


# --- code in its room ---------------------------------------------------------------------
@pytest.mark.slow
@pytest.mark.parametrize(
    ("module", "must_not_import"),
    [
        # §3.1 draws no colors and needs no later stage
        ("texsketch.segmentation", ("texsketch.color", "texsketch.stylization",
                                    "texsketch.compositing", "texsketch.viz")),
        # the shader and the compositor share mask helpers, not the segmenter's privates
        ("texsketch.stylization", ("texsketch.segmentation",)),
        ("texsketch.compositing", ("texsketch.segmentation", "texsketch.stylization")),
        # the two command lines do not import each other; the form does not need the design
        ("study.cli", ("texsketch.cli",)),
        ("study.form", ("study.design",)),
        # test fixtures are not part of the library
        ("texsketch.pipeline", ("texsketch.testing", "onnx", "onnxruntime", "openai")),
    ],
)
def test_module_dependencies_point_one_way(module, must_not_import):
    code = (f"import sys, {module}; "
            f"print([m for m in {must_not_import!r} if m in sys.modules])")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "[]"


def test_import_texsketch_is_fast_and_loads_no_stage():
    """``import texsketch`` stays lazy (budget 0.3 s, measured ~0.2 ms): the stages and
    their dependencies (NumPy, SciPy, OpenCV) load with the first exported name used."""
    code = ("import sys, time; t = time.perf_counter(); import texsketch; "
            "dt = time.perf_counter() - t; "
            "print(dt, [m for m in ('numpy', 'cv2', 'scipy', 'texsketch.pipeline') "
            "if m in sys.modules])")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=120)
    dt, loaded = out.stdout.split(" ", 1)
    assert loaded.strip() == "[]"
    assert float(dt) < 0.3


def test_stage_outputs_are_read_only():
    r = texsketch.colorize(SQUARE, seed=1)
    arrays = [r.image, r.sketch, r.regions.labels, r.fields.dist, r.fields.nearest,
              r.layers.rgb, r.layers.labels, *r.layers.hsl, *r.layers.components.values()]
    for a in arrays:
        with pytest.raises(ValueError, match="read-only"):
            a[(0,) * a.ndim] = 0


def test_settings_doc_is_current():
    import pathlib

    from texsketch.settings import settings_table

    doc = pathlib.Path(__file__).parents[1] / "docs" / "settings.md"
    assert doc.read_text("utf-8") == settings_table() + "\n", (
        "docs/settings.md is stale: python -m texsketch.settings > docs/settings.md")
