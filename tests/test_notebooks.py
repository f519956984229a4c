"""The notebooks stay thin and are committed with their outputs stripped.

``make test`` executes them with nbval; this checks what nbval does not: no outputs or
execution counts in the committed files, no functions or classes defined in a notebook
(anything more than a few lines belongs in the library), every notebook listed in
``notebooks/README.md``, and imports only from the library, ``study`` and a few display
helpers.
"""

import ast
import json
from pathlib import Path

import pytest

NOTEBOOKS = Path(__file__).resolve().parents[1] / "notebooks"
PAPER_NOTEBOOKS = ("01_pipeline", "02_descriptors", "03_style_variants", "04_results",
                   "05_comparison", "06_user_study", "07_ablations")
ALLOWED_IMPORTS = {"texsketch", "study", "pandas", "IPython", "pathlib"}


def notebooks():
    return sorted(NOTEBOOKS.glob("*.ipynb"))


def code_cells(path):
    nb = json.loads(path.read_text())
    return [c for c in nb["cells"] if c["cell_type"] == "code"]


def test_every_paper_notebook_exists_and_is_listed():
    names = [p.stem for p in notebooks()]
    assert set(PAPER_NOTEBOOKS) <= set(names)
    readme = (NOTEBOOKS / "README.md").read_text()
    for n in names:
        assert f"{n}.ipynb" in readme


@pytest.mark.parametrize("path", notebooks(), ids=lambda p: p.name)
def test_outputs_stripped(path):
    nb = json.loads(path.read_text())
    for cell in nb["cells"]:
        if cell["cell_type"] == "code":
            assert cell["outputs"] == [], f"{path.name}: a code cell has outputs"
            assert cell["execution_count"] is None, f"{path.name}: execution count kept"
        assert "attachments" not in cell or not cell["attachments"]
    assert nb["metadata"].get("kernelspec", {}).get("name") == "python3"
    assert "widgets" not in nb["metadata"], f"{path.name}: widget state saved"


@pytest.mark.parametrize("path", notebooks(), ids=lambda p: p.name)
def test_thin_no_definitions_library_imports_only(path):
    for cell in code_cells(path):
        tree = ast.parse("".join(cell["source"]))
        for node in ast.walk(tree):
            defines = ast.FunctionDef | ast.AsyncFunctionDef | ast.ClassDef | ast.Lambda
            assert not isinstance(node, defines), f"{path.name}: defines code; use the library"
            if isinstance(node, ast.Import):
                roots = {a.name.split(".")[0] for a in node.names}
            elif isinstance(node, ast.ImportFrom):
                roots = {(node.module or "").split(".")[0]}
            else:
                continue
            assert roots <= ALLOWED_IMPORTS, f"{path.name}: imports {roots - ALLOWED_IMPORTS}"
