"""The README's pipeline diagram and Layout section, checked against the package (#20 item 6)."""

from __future__ import annotations

import ast
import inspect
import pkgutil
import re
import subprocess
from pathlib import Path

import pytest

import texsketch
from texsketch import pipeline

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text("utf-8")


def _diagram() -> list[str]:
    """The stage names of the README's first code block (``a ─► b ─► ... ─► RGB``)."""
    block = README.split("```\n", 2)[1]
    line = next(x for x in block.splitlines() if "─►" in x)
    return [s.strip() for s in line.split("─►")][:-1]  # the last is the output, RGB


def _layout() -> tuple[list[str], list[str]]:
    """(the modules listed under texsketch/, packages with their slash; the folders)."""
    body = README.split("## Layout\n", 1)[1]
    block = body.split("```\n", 2)[1]
    modules, folders = [], []
    for line in block.splitlines():
        if line.startswith("   "):  # a description going on under the one above
            continue
        if line.startswith("  "):  # "  a, b/  what they are"
            names = re.match(r"  (\S.*?)(?:\s{2,}|$)", line)
            assert names, line
            modules += [n.strip() for n in names.group(1).split(",")]
        else:
            folders.append(line.split()[0].rstrip("/"))
    return modules, folders


def _calls(fn) -> list[str]:
    """The names of the functions ``fn`` calls, in source order."""
    tree = ast.parse(inspect.getsource(inspect.unwrap(fn)).lstrip())
    calls = [n for n in ast.walk(tree) if isinstance(n, ast.Call) and isinstance(n.func, ast.Name)]
    return [c.func.id for c in sorted(calls, key=lambda c: (c.lineno, c.col_offset))]


def test_the_diagram_is_the_chain_colorize_runs():
    stages = _diagram()
    assert stages[0] == "load_sketch"
    for name in stages:
        assert name in texsketch.__all__, f"{name}: not a public texsketch function"
    called = _calls(pipeline.colorize)
    first = [called.index(s) for s in stages]  # each stage is called by colorize ...
    assert first == sorted(first), f"colorize calls them in another order: {called}"


@pytest.mark.parametrize("name", _diagram())
def test_no_diagram_stage_runs_another(name):
    """A stage that calls another would run it twice (the old ``preprocess ─► segment``).

    ``load_sketch`` is left out: every stage takes a path or an array and checks it with
    the reader, which returns a checked array as it is.
    """
    others = set(_diagram()) - {name, "load_sketch"}
    inside = others & set(_calls(getattr(texsketch, name)))
    assert not inside, f"{name} calls {sorted(inside)} itself: drop them from the diagram"


def test_segment_preprocesses_itself():
    assert "preprocess" in _calls(texsketch.segment)
    assert "preprocess" not in _diagram()


def test_the_layout_lists_every_module_of_the_package():
    listed = _layout()[0]
    modules = [n.rstrip("/") for n in listed]
    assert len(modules) == len(set(modules)), "a module is listed twice"
    found = {m.name: m.ispkg for m in pkgutil.iter_modules(texsketch.__path__)
             if not m.name.startswith("_")}
    assert set(modules) == set(found), (f"missing: {sorted(set(found) - set(modules))}; "
                                        f"not in the package: {sorted(set(modules) - set(found))}")
    for name in listed:  # a package is written with its slash, a module without
        assert name.endswith("/") == found[name.rstrip("/")], name


def test_the_layout_lists_every_top_level_folder():
    _, folders = _layout()
    tracked = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True,
                             check=True).stdout.splitlines()
    dirs = {p.split("/")[0] for p in tracked if "/" in p and not p.startswith(".")}
    if not dirs:
        pytest.skip("not a git checkout")
    assert set(folders) == dirs, (f"missing: {sorted(dirs - set(folders))}; "
                                  f"no such folder: {sorted(set(folders) - dirs)}")
