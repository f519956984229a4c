"""The command-line tests share the fake OpenAI-compatible server of ``tests/color``.

The suite runs with ``--import-mode=importlib``, which does not put test folders on
``sys.path``.
"""

import sys
from pathlib import Path

_COLOR = str(Path(__file__).resolve().parents[1] / "color")
if _COLOR not in sys.path:
    sys.path.insert(0, _COLOR)
