"""No document or packaged data carries a path of one particular machine (#11)."""

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
MACHINE = re.compile(r"(?<![\w.])/(?:work|home|root|Users|mnt|scratch)/[\w.-]+")


def _files():
    yield from ROOT.glob("*.md")
    for folder in ("docs", "notebooks", "study", "texsketch", "osl", "figures", "benchmarks"):
        for ext in ("*.md", "*.ipynb", "*.json", "*.toml"):
            yield from (ROOT / folder).rglob(ext)


def test_no_machine_specific_paths():
    bad = []
    for f in _files():
        if ".venv" in f.parts or "out" in f.parts:
            continue
        for m in MACHINE.finditer(f.read_text("utf-8", errors="replace")):
            bad.append(f"{f.relative_to(ROOT)}: {m.group(0)}")
    assert not bad, bad
