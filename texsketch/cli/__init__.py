"""The ``texsketch`` command line: a thin layer over the library.

Each command lives in its own module ``texsketch.cli._<name>`` exposing
``register(subparsers)``; library parameters are declared with
``default=argparse.SUPPRESS`` so only options the user set are passed on and the
library's defaults stay the single source of truth.
"""

from __future__ import annotations

import argparse
import importlib
import sys

__all__ = ["main", "build_parser"]

#: Command modules, in the order ``texsketch --help`` lists them (pipeline order).
COMMANDS = (
    "demo",
    "samples",
    "segment",
    "colors",
    "describe",
    "colorize",
    "generate",
    "styles",
    "evaluate",
    "bench",
    "study",
)

EPILOG = """examples:
  texsketch demo -o out/demo
  texsketch samples -o sketches/
  texsketch segment sketches/*.png -o out/seg
  texsketch colorize sketches/house.png -o out/color --style cel --seed 3
  texsketch generate sketches/ -o data/pairs --styles base,cel,watercolor --variants 4
  texsketch styles
  texsketch evaluate sketches/ out/demo -o out/eval
  texsketch bench
"""


def build_parser() -> argparse.ArgumentParser:
    """The ``texsketch`` argument parser with every registered command."""
    from .. import __version__

    parser = argparse.ArgumentParser(
        prog="texsketch",
        description="Texture-aware procedural colorization of line sketches (TexSketch).",
        epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--version", action="version", version=f"texsketch {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in COMMANDS:
        try:
            mod = importlib.import_module(f"._{name}", __name__)
        except ModuleNotFoundError as e:  # a command whose module is not written yet
            if e.name == f"{__name__}._{name}":
                continue
            raise
        mod.register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Run the command line; returns the exit code (2 for user errors)."""
    from .._dispatch import dispatch

    argv = list(sys.argv[1:] if argv is None else argv)
    return dispatch(build_parser(), argv, "texsketch")


def user_options(args: argparse.Namespace, names) -> dict:
    """The library keyword arguments the user actually set on the command line."""
    return {n: getattr(args, n) for n in names if hasattr(args, n)}
