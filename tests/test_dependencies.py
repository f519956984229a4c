"""Every third-party module that texsketch or study imports is declared (#19 item 1).

The imports of every module are read from its syntax tree (``import x``, ``from x import
y`` and the optional back ends loaded with ``texsketch._optional.require("x", ...)``).
Each top-level name that is neither the standard library nor ours must come from a
distribution declared in ``pyproject.toml``: in the core ``dependencies`` or, for the
optional back ends listed in :data:`texsketch._optional.EXTRAS`, in the extra named
there. Installed distributions say which import names they provide
(``importlib.metadata.packages_distributions``), so a module imported through another
package's dependency (httpcore through openai, distributed through ``dask[...]``) fails
here instead of on the next fresh machine.
"""

from __future__ import annotations

import ast
import re
import sys
import tomllib
from functools import cache
from importlib import metadata
from pathlib import Path

import pytest

from texsketch._optional import EXTRAS

ROOT = Path(__file__).resolve().parents[1]
OURS = {"texsketch", "study"}
#: Blender's own modules: the render worker runs inside Blender (``make blender``), whose
#: environment is its own and installs bpy by name.
BLENDER = {"bpy", "_cycles", "cycles", "OpenImageIO", "mathutils"}


def _name(requirement: str) -> str:
    m = re.match(r"\s*([A-Za-z0-9][A-Za-z0-9._-]*)", requirement)
    assert m, requirement
    return re.sub(r"[-_.]+", "-", m.group(1)).lower()


@cache
def declared() -> dict[str, set[str]]:
    """``"core"`` and each extra -> the normalised distribution names it installs."""
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    raw = project["optional-dependencies"]
    out = {"core": {_name(r) for r in project["dependencies"]}}

    def resolve(extra: str) -> set[str]:
        names = set()
        for req in raw[extra]:
            self_ref = re.fullmatch(r"texsketch\[(.+)\]", req.strip())
            if self_ref:
                for e in self_ref.group(1).split(","):
                    names |= resolve(e.strip())
            else:
                names.add(_name(req))
        return names

    out.update({extra: resolve(extra) for extra in raw})
    return out


@cache
def providers() -> dict[str, set[str]]:
    return {top: {_name(d) for d in dists}
            for top, dists in metadata.packages_distributions().items()}


def imports(path: Path) -> set[str]:
    """Top-level module names ``path`` imports or loads with ``require``."""
    tree = ast.parse(path.read_text(encoding="utf-8"), str(path))
    names = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names |= {a.name.split(".")[0] for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names.add(node.module.split(".")[0])
        elif (isinstance(node, ast.Call) and getattr(node.func, "id", None) == "require"
              and node.args and isinstance(node.args[0], ast.Constant)
              and isinstance(node.args[0].value, str)):
            names.add(node.args[0].value.split(".")[0])
    return names - set(sys.stdlib_module_names) - OURS - {"__future__"} - BLENDER


MODULES = sorted(p for pkg in OURS for p in (ROOT / pkg).rglob("*.py"))


@pytest.mark.parametrize("path", MODULES, ids=lambda p: str(p.relative_to(ROOT)))
def test_every_import_is_declared(path):
    problems = []
    for top in sorted(imports(path)):
        where = EXTRAS.get(top, "core")
        allowed = declared()["core"] | declared().get(where, set())
        dists = providers().get(top)
        if not dists:
            problems.append(f"{top}: no installed distribution provides it")
        elif not dists & allowed:
            problems.append(f"{top} (from {', '.join(sorted(dists))}) is not declared in "
                            f"{'the core dependencies' if where == 'core' else f'[{where}]'}")
    assert problems == []


def test_every_extra_of_the_hints_exists():
    assert set(EXTRAS.values()) <= set(declared()) - {"core"}


def test_the_checker_sees_an_undeclared_import(tmp_path):
    bad = tmp_path / "bad.py"
    bad.write_text("import numpy\nimport httpcore\nfrom texsketch._optional import require\n"
                   "require('pandas.io', purpose='x')\nimport json\n")
    assert imports(bad) == {"numpy", "httpcore", "pandas"}
    assert providers()["httpcore"] & declared()["vlm"]
    assert not providers()["httpcore"] & declared()["core"]


def _locked(path: Path) -> dict[str, list[tuple[str, str]]]:
    """``name -> [(version, marker), ...]`` of a compiled requirements file."""
    out: dict[str, list[tuple[str, str]]] = {}
    for line in path.read_text().splitlines():
        m = re.match(r"([A-Za-z0-9][A-Za-z0-9._-]*)==([^\s;\\]+)\s*(?:;\s*([^\\]+))?", line)
        if m:
            out.setdefault(_name(m.group(1)), []).append((m.group(2), (m.group(3) or "").strip()))
    return out


@pytest.mark.parametrize("lock, extras", [("demo.txt", ()), ("test.txt", ("all",))])
def test_the_lock_holds_what_pyproject_asks(lock, extras):
    # pyproject changed without `make lock`: the fresh machine would install something else
    from packaging.markers import Marker
    from packaging.requirements import Requirement

    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    wanted = list(project["dependencies"])
    pending = list(extras)
    while pending:
        for req in project["optional-dependencies"][pending.pop()]:
            self_ref = re.fullmatch(r"texsketch\[(.+)\]", req.strip())
            if self_ref:
                pending += [e.strip() for e in self_ref.group(1).split(",")]
            else:
                wanted.append(req)
    locked = _locked(ROOT / "requirements" / lock)
    here = {"python_full_version": "3.11.7", "python_version": "3.11"}
    problems = []
    for req in map(Requirement, wanted):
        pins = [v for v, marker in locked.get(_name(req.name), [])
                if not marker or Marker(marker).evaluate(here)]
        if not pins:
            problems.append(f"{req.name}: not in requirements/{lock}")
        elif not all(req.specifier.contains(v, prereleases=True) for v in pins):
            problems.append(f"{req}: requirements/{lock} pins {', '.join(pins)}")
    assert problems == [], "run make lock: " + "; ".join(problems)
