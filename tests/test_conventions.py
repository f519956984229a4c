"""The package's conventions, checked over every module (#10 items 7 and 8).

* Imports sit at the top of each module. Inside a function only the optional back
  ends of :data:`texsketch._optional.EXTRAS` (plus ``bpy`` and Blender's own modules),
  so a missing extra costs nothing until it is used, and ``import texsketch`` stays lazy
  through ``texsketch/__init__.py`` alone.
* Every public module declares ``__all__``; every public function and method is fully
  annotated and has a numpydoc docstring with Parameters, Returns and Examples (checked
  by numpydoc's own validator); public classes document their parameters.
* A module imports another unit's private names only from inside that unit: a private
  module or name (``_x``) belongs to the package or module that holds it, and only
  modules within that one may import it (``texsketch.color._api`` may import
  ``texsketch.color._heuristic``; ``texsketch.cli`` takes the planners from
  ``texsketch.color``, and ``study`` uses only public ``texsketch`` names).
* The functions that implement an equation of the paper cite it in a References section
  (:data:`PAPER_REFERENCES`, read off ``paper/texsketch.tex``: its equations are numbered
  1–17 in order of appearance).
* A function has at most :data:`FUNCTION_LINES` lines of code (docstring, comments and
  blank lines not counted), except the paper's equations written out
  (:data:`PAPER_EQUATIONS`) and the splits still waiting (:data:`SPLIT_PENDING`) (#20).
"""

from __future__ import annotations

import ast
import importlib
import inspect
import io
import pkgutil
import re
import tokenize
from pathlib import Path

import pytest
from numpydoc.validate import validate

import study
import texsketch
from texsketch._optional import EXTRAS

ROOT = Path(__file__).resolve().parents[1]
SOURCES = sorted(
    p.relative_to(ROOT).as_posix()
    for pkg in ("texsketch", "study")
    for p in (ROOT / pkg).rglob("*.py")
)

#: Modules a function may import: the optional extras and Blender's (the render worker
#: runs inside Blender).
OPTIONAL_MODULES = set(EXTRAS) | {"bpy", "_cycles", "cycles", "OpenImageIO", "mathutils"}

#: Public function -> the paper's section and equations its References must cite.
PAPER_REFERENCES = {
    "texsketch.preprocess": ["§3.1"],
    "texsketch.segment": ["§3.1"],
    "texsketch.plan_colors": ["§3.2", "Appendix A"],
    "texsketch.describe": ["§3.3", "Eq. (1)", "Eq. (9)"],
    "texsketch.geometry.falloff": ["§3.3", "Eq. (1)"],
    "texsketch.geometry.nearest_boundary": ["§3.3", "Eq. (2)"],
    "texsketch.geometry.jump_flood": ["§3.3", "Eq. (2)"],
    "texsketch.geometry.boundary_features": ["§3.3.2", "Eq. (5)", "Eq. (6)", "Eq. (7)"],
    "texsketch.geometry.curvature_from_angle": ["§3.3.2", "Eq. (6)"],
    "texsketch.geometry.light_angle_from_seed": ["§3.3.3"],
    "texsketch.stylization.direction_vectors": ["§3.4.1", "Eq. (10)"],
    "texsketch.stylization.sample_position": ["§3.4.1"],
    "texsketch.stylization.warp": ["§3.4.2", "Eq. (11)"],
    "texsketch.stylization.dot_layer": ["§3.4.3", "Eq. (12)"],
    "texsketch.stylization.stroke_layer": ["§3.4.3", "Eq. (13)"],
    "texsketch.stylization.quantize": ["§3.4.4", "Eq. (14)"],
    "texsketch.stylization.remap": ["§3.4.4", "Eq. (15)"],
    "texsketch.stylization.multi_gabor": ["§3.4.5", "Eq. (16)"],
    "texsketch.stylize": ["§3.4", "Eq. (17)"],
    "texsketch.composite": ["§3.5"],
    "texsketch.colorize": ["Algorithm 1"],
}

#: numpydoc checks every public function must pass (numpydoc.validate codes): a
#: docstring, known sections in order, every parameter documented with a type and a
#: description, Returns/Yields, Examples.
FUNCTION_CHECKS = {"GL06", "GL07", "GL08", "PR01", "PR02", "PR03", "PR04", "PR07", "PR10",
                   "RT01", "RT03", "YD01", "EX01"}
#: ... every public method (Examples optional: the class shows its use).
METHOD_CHECKS = FUNCTION_CHECKS - {"EX01"}
#: ... and every public class: its constructor's parameters documented.
CLASS_CHECKS = {"GL06", "GL07", "GL08", "PR01", "PR02", "PR04", "PR07", "PR10"}


def _source(obj) -> str:
    """The repository path of the file that defines ``obj``."""
    return Path(inspect.getsourcefile(inspect.unwrap(obj))).resolve().relative_to(ROOT).as_posix()


def _public_modules() -> list[str]:
    names = ["texsketch", "study"]
    for pkg in (texsketch, study):
        for m in pkgutil.walk_packages(pkg.__path__, pkg.__name__ + "."):
            parts = m.name.split(".")[1:]
            if not any(p.startswith("_") for p in parts):
                names.append(m.name)
    return names


PUBLIC_MODULES = _public_modules()


def _public_objects():
    """(public name, object) for every function and class a public module exports."""
    seen = {}
    for name in PUBLIC_MODULES:
        mod = importlib.import_module(name)
        for attr in getattr(mod, "__all__", ()):
            obj = getattr(mod, attr)
            if not (inspect.isfunction(obj) or inspect.isclass(obj)):
                continue
            if obj.__module__.split(".")[0] not in ("texsketch", "study"):
                continue
            seen.setdefault((obj.__module__, obj.__qualname__), (f"{name}.{attr}", obj))
    return sorted(seen.values(), key=lambda t: t[0])


PUBLIC = _public_objects()


def _methods(cls):
    for attr, value in vars(cls).items():
        if attr.startswith("_") or not inspect.isfunction(
                getattr(value, "__func__", value)):
            continue
        yield attr, getattr(value, "__func__", value)


def _inner_imports(path: str) -> list[str]:
    tree = ast.parse((ROOT / path).read_text(encoding="utf-8"))
    found = []
    for fn in ast.walk(tree):
        if not isinstance(fn, ast.FunctionDef | ast.AsyncFunctionDef):
            continue
        for node in ast.walk(fn):
            if isinstance(node, ast.Import):
                mods = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                mods = ["." * node.level + (node.module or "")]
            else:
                continue
            for m in mods:
                if m.split(".")[0] not in OPTIONAL_MODULES:
                    found.append(f"{path}:{node.lineno} {m} (in {fn.name})")
    return found


@pytest.mark.parametrize("path", SOURCES)
def test_imports_at_top(path):
    assert _inner_imports(path) == []


#: Most lines of code a function may have (#20 item 4: "about 80").
FUNCTION_LINES = 80
#: Functions that may be longer: the paper's equations written out, term by term, so the
#: code reads like the paper. ``"path::function": reason``.
PAPER_EQUATIONS: dict[str, str] = {
    # §3.4.6 Eq. 17, L(p) = L_0·𝒢·M_shadow·M_curv, then each medium's term on L and S, one
    # after the other in the order osl/texsketch.osl applies them (read side by side for
    # the NumPy/OSL parity)
    "texsketch/stylization/_shader.py::_shade_band": "§3.4.6 Eq. 17 and the media terms",
}
#: Longer functions whose split is still to do, each with its owner and its length now,
#: the most it may have until then: an entry that has grown fails, and one that fits in
#: FUNCTION_LINES must be removed (test_split_pending_entries_are_still_needed).
SPLIT_PENDING: dict[str, int] = {}  # none left (#20); a new entry needs its issue and reason


def code_lines(source: str, node: ast.AST) -> int:
    """Lines of ``node`` that hold code: not blank, not a comment, not its docstring."""
    body = getattr(node, "body", [])
    doc = range(0)
    if (body and isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant)
            and isinstance(body[0].value.value, str)):
        doc = range(body[0].lineno, body[0].end_lineno + 1)
    skip = {tokenize.COMMENT, tokenize.NL, tokenize.NEWLINE, tokenize.INDENT,
            tokenize.DEDENT, tokenize.ENDMARKER}
    lines = set()
    for tok in tokenize.generate_tokens(io.StringIO(source).readline):
        if tok.type in skip:
            continue
        lines.update(n for n in range(tok.start[0], tok.end[0] + 1)
                     if node.lineno <= n <= node.end_lineno and n not in doc)
    return len(lines)


def function_lengths(path: str) -> dict[str, int]:
    """``"path::name" -> lines of code`` of every function (and method) in a source file."""
    source = (ROOT / path).read_text(encoding="utf-8")
    return {f"{path}::{node.name}": code_lines(source, node)
            for node in ast.walk(ast.parse(source))
            if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef)}


def test_code_lines_counts_code_only():
    src = ('def f(x):\n    """Doc.\n\n    More doc.\n    """\n    # a comment\n\n'
           '    y = (x +\n         1)\n    return y\n')
    assert code_lines(src, ast.parse(src).body[0]) == 4


@pytest.mark.parametrize("path", SOURCES)
def test_functions_are_short(path):
    long = {name: n for name, n in function_lengths(path).items()
            if n > FUNCTION_LINES and name not in PAPER_EQUATIONS}
    grown = {name: n for name, n in long.items() if n > SPLIT_PENDING.get(name, FUNCTION_LINES)}
    assert grown == {}, f"more than {FUNCTION_LINES} lines of code: split them"


def test_split_pending_entries_are_still_needed():
    lengths = {k: v for p in SOURCES for k, v in function_lengths(p).items()}
    assert {k for k in SPLIT_PENDING if lengths.get(k, 0) <= FUNCTION_LINES} == set()
    assert {k for k in PAPER_EQUATIONS if lengths.get(k, 0) <= FUNCTION_LINES} == set()



def _module_parts(path: str) -> tuple[list[str], list[str]]:
    """A source file's dotted name and the package its relative imports start from."""
    parts = list(Path(path).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
        return parts, parts
    return parts, parts[:-1]


def private_imports(path: str, source: str) -> list[str]:
    """Imports in ``source`` (the file ``path``) of another unit's private names.

    Each dotted name imported (``from a.b import c`` imports ``a.b.c``) is cut at its
    first private component; what precedes it is the owner, which must contain the
    importing module. Only ``texsketch`` and ``study`` names are looked at.
    """
    me, package = _module_parts(path)
    found = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.ImportFrom):
            base = (package[: len(package) - node.level + 1] if node.level else [])
            target = base + (node.module.split(".") if node.module else [])
            names = [target + [a.name] for a in node.names]
        elif isinstance(node, ast.Import):
            names = [a.name.split(".") for a in node.names]
        else:
            continue
        for full in names:
            if full[0] not in ("texsketch", "study"):
                continue
            for i, part in enumerate(full):
                if part.startswith("_") and not part.startswith("__"):
                    if me[:i] != full[:i]:
                        found.append(f"{path}:{node.lineno} {'.'.join(full)}")
                    break
    return found


#: Private imports still waiting for their fix, each with the reason; every entry must
#: still occur (test_known_private_imports_still_exist), so a fixed one is removed here.
KNOWN_PRIVATE_IMPORTS = {
    # a cycle: the dataset face imports _generate -> _options -> settings, so settings
    # cannot take DatasetSettings from the half-imported face
    "texsketch/settings.py texsketch.dataset._settings.DatasetSettings",
}


def _known(entry: str) -> str:
    where, name = entry.split(" ")
    return f"{where.split(':')[0]} {name}"


def test_private_imports_checker_on_known_cases():
    src = ("from ._heuristic import plan_heuristic\n"
           "from .._checks import setting\n"
           "from ..color._table import format_plan\n"
           "from ..color import _table\n"
           "import texsketch.geometry._nearest\n"
           "from texsketch.pipeline import _route\n"
           "from numpy import _core\n")

    def flagged(path):
        return [f.split(" ")[1] for f in private_imports(path, src)]

    # inside texsketch.color: its own privates and the root package's are fine
    assert flagged("texsketch/color/_api.py") == [
        "texsketch.geometry._nearest", "texsketch.pipeline._route"]
    # texsketch.cli: ._heuristic would be cli's own; color's privates are not
    assert flagged("texsketch/cli/_colors.py") == [
        "texsketch.color._table.format_plan", "texsketch.color._table",
        "texsketch.geometry._nearest", "texsketch.pipeline._route"]
    # study is outside texsketch: even the root package's privates are refused
    study_src = ("from texsketch._checks import setting\n"
                 "from texsketch.settings import Settings\n"
                 "from ._helpers import table\n")
    assert private_imports("study/design.py", study_src) == [
        "study/design.py:1 texsketch._checks.setting"]


@pytest.mark.parametrize("path", SOURCES)
def test_no_private_imports_across_units(path):
    found = private_imports(path, (ROOT / path).read_text(encoding="utf-8"))
    assert [f for f in found if _known(f) not in KNOWN_PRIVATE_IMPORTS] == []


def test_known_private_imports_still_exist():
    found = {_known(f) for p in SOURCES
             for f in private_imports(p, (ROOT / p).read_text(encoding="utf-8"))}
    assert KNOWN_PRIVATE_IMPORTS <= found, KNOWN_PRIVATE_IMPORTS - found


@pytest.mark.parametrize("module", PUBLIC_MODULES)
def test_public_modules_declare_all(module):
    mod = importlib.import_module(module)
    assert hasattr(mod, "__all__"), f"{module} has no __all__"
    for name in mod.__all__:
        assert hasattr(mod, name), f"{module}.__all__ lists a missing {name}"


def _annotation_gaps(fn) -> list[str]:
    sig = inspect.signature(fn)
    gaps = [p for p, v in sig.parameters.items()
            if v.annotation is inspect.Parameter.empty and p not in ("self", "cls")]
    if sig.return_annotation is inspect.Signature.empty:
        gaps.append("return")
    return gaps


def _numpydoc_errors(qualified: str, checks: set[str]) -> list[str]:
    return [f"{code} {msg}" for code, msg in validate(qualified)["errors"] if code in checks]


@pytest.mark.parametrize("name,obj", PUBLIC, ids=[n for n, _ in PUBLIC])
def test_public_api_typed_and_documented(name, obj):
    qualified = f"{obj.__module__}.{obj.__qualname__}"
    problems = []
    if inspect.isfunction(obj):
        problems += [f"unannotated: {g}" for g in _annotation_gaps(obj)]
        problems += _numpydoc_errors(qualified, FUNCTION_CHECKS)
    else:
        checks = {"GL08"} if issubclass(obj, BaseException) else CLASS_CHECKS
        problems += _numpydoc_errors(qualified, checks)
        for attr, fn in _methods(obj):
            problems += [f"{attr}: unannotated {g}" for g in _annotation_gaps(fn)]
            problems += [f"{attr}: {e}"
                         for e in _numpydoc_errors(f"{qualified}.{attr}", METHOD_CHECKS)]
    assert problems == []


def _references(obj) -> str:
    doc = inspect.getdoc(obj) or ""
    m = re.search(r"^References\n-+\n(.*?)(?=^\w[\w ]*\n-+\n|\Z)", doc, re.M | re.S)
    return m.group(1) if m else ""


@pytest.mark.parametrize("name", sorted(PAPER_REFERENCES))
def test_paper_functions_cite_the_paper(name):
    module, _, attr = name.rpartition(".")
    obj = getattr(importlib.import_module(module), attr)
    refs = _references(obj)
    missing = [c for c in PAPER_REFERENCES[name] if c not in refs]
    assert not missing, f"References of {name} should cite {missing}"


_PRIVATE_REF = re.compile(r"\btexsketch(?:\.[a-z]\w*)*\._[a-z]\w*")


@pytest.mark.parametrize("name,obj", PUBLIC, ids=[n for n, _ in PUBLIC])
def test_public_docstrings_point_to_public_names(name, obj):
    """Users are sent to public functions and classes, never into a private module.

    A doctest's exception line shows where the class is defined, as Python prints it.
    """
    lines = [x for x in (inspect.getdoc(obj) or "").splitlines()
             if not re.match(r"\s*texsketch[\w.]*\.[A-Z]\w*: ", x)]
    assert _PRIVATE_REF.findall("\n".join(lines)) == []
