"""``python -m texsketch``: the command line (same as ``texsketch``)."""

import sys

from .cli import main

sys.exit(main())
