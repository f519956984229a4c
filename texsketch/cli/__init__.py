"""The ``texsketch`` command line: a thin layer over the library.

Each command lives in its own module ``texsketch.cli._<name>`` exposing
``register(subparsers)``; library parameters are declared with
``default=argparse.SUPPRESS`` so only options the user set are passed on and the
library's defaults stay the single source of truth (``--help`` shows them, read from
the library).

Start-up is lazy by command: ``texsketch COMMAND ...`` imports the module of
``COMMAND`` only (and through it the library it needs), the other commands appear in
the listing by name and summary (:data:`COMMANDS`). With every module importing what it
needs at the top, registering all commands would cost about 1.5 s at every start-up;
lazily ``texsketch --help`` takes 0.05 s and ``texsketch styles`` 0.1 s (medians, 2 cores).
A command module also takes what only its run needs through
:func:`~texsketch.cli._common.load_later` (``io``, ``viz``, the run-wide checks of
``_options``, which import every stage), so ``texsketch segment --help`` imports the
segmentation package and not the planners or the pipeline: 0.53 s of CPU instead of
1.09 s (median of 3, a loaded 2-core machine).

>>> parser = build_parser("styles")
>>> parser.parse_args(["styles", "cel"]).name
'cel'
"""

from __future__ import annotations

import argparse
import functools
import importlib
import sys
from collections.abc import Callable, Mapping
from typing import TypeAlias

from .. import __version__
from ..commandline import dispatch
from ..errors import InputError

__all__ = ["main", "build_parser", "COMMANDS", "SubParsers"]

#: What ``register(sub)`` of a command module receives (``add_subparsers()``'s result).
SubParsers: TypeAlias = "argparse._SubParsersAction[argparse.ArgumentParser]"

#: Command -> its one-line summary in ``texsketch --help``, in pipeline order. The
#: command's module ``texsketch.cli._<command>`` registers its parser with this summary.
COMMANDS = {
    "demo": "colorize every bundled sample in the demo styles, with a contact sheet",
    "samples": "write the bundled sample sketches as PNGs",
    "segment": "segment sketches into regions (16-bit label PNG + overlay PNG)",
    "colors": "plan region colors and print them as a table",
    "describe": "compute the §3.3 descriptor fields (distance, curvature, shadow, direction)",
    "colorize": "colorize sketches (segment, plan colours, describe, stylize, composite)",
    "generate": "generate a paired sketch→color dataset (inputs × styles × variants) on Dask",
    "styles": "list style presets (or print one as TOML)",
    "evaluate": "automatic metrics (fidelity, bleeding, holes, colourfulness, contrast, "
                "texture)",
    "bench": "time every stage of colorize() on the bundled samples",
    "others": "prepare SketchDeco / ColorizeDiffusionXL runs and arrange their outputs",
    "study": "user study: design, serve, export, analyze, simulate",
}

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


def _option_flags(parser: argparse.ArgumentParser) -> dict[str, str]:
    """``dest -> --flag`` of a parser's options (the long spelling when there is one)."""
    flags: dict[str, str] = {}
    for action in parser._actions:  # argparse has no public listing of its actions
        if action.option_strings and action.dest not in ("help", argparse.SUPPRESS):
            longest = max(action.option_strings, key=len)
            flags.setdefault(action.dest, longest)
    return flags


def _naming_options(func: Callable[[argparse.Namespace], int],
                    flags: Mapping[str, str]) -> Callable[[argparse.Namespace], int]:
    """``func`` whose user errors name the command-line option, not the library keyword.

    The library's messages start with the parameter's name (``min_area: must be ...``);
    the user typed ``--min-area``, so that is what the one-line error shows.
    """

    @functools.wraps(func)
    def run(args: argparse.Namespace) -> int:
        try:
            return func(args)
        except InputError as e:
            name, sep, rest = str(e).partition(":")
            if sep and name in flags and len(e.args) == 1:
                e.args = (f"{flags[name]}:{rest}",)
            raise

    return run


def build_parser(command: str | None = None) -> argparse.ArgumentParser:
    """The ``texsketch`` argument parser.

    Parameters
    ----------
    command : str, optional
        Register the options of this command only, importing only its module; the
        other commands are listed by name and summary. ``None`` registers every
        command; a name that is not a command registers none (the parser then reports
        the invalid choice, or prints the listing for ``--help``).

    Returns
    -------
    argparse.ArgumentParser
        Parsing sets ``func`` (the command's ``run(args) -> exit code``) and the
        options the user gave.

    Examples
    --------
    Only the options the user set reach the library (its defaults stay its own):

    >>> args = build_parser().parse_args(["segment", "a.png", "-o", "out", "--min-area", "5"])
    >>> args.min_area, hasattr(args, "smooth_sigma")
    (5, False)
    >>> build_parser("").parse_args([]).command is None
    True
    """
    parser = argparse.ArgumentParser(
        prog="texsketch",
        description="Texture-aware procedural colorization of line sketches (TexSketch).",
        epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--version", action="version", version=f"texsketch {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name, summary in COMMANDS.items():
        if command is not None and name != command:
            sub.add_parser(name, help=summary)  # listed; its options are not needed
            continue
        # the command registry: one module per command, imported when it is run
        module = importlib.import_module(f"._{name}", __name__)
        module.register(sub)
        p = sub.choices[name]
        p.set_defaults(func=_naming_options(p.get_default("func"), _option_flags(p)))
    return parser


def _command(argv: list[str]) -> str:
    """The command of a ``texsketch`` command line (its only top-level options,
    ``--help`` and ``--version``, take no value): the first word not an option.
    """
    return next((a for a in argv if not a.startswith("-")), "")


def main(argv: list[str] | None = None) -> int:
    """Run the command line.

    Parameters
    ----------
    argv : list of str, optional
        The arguments after ``texsketch`` (default ``sys.argv[1:]``).

    Returns
    -------
    int
        The exit code: 0 on success, 2 for user errors (one line on stderr, no
        traceback), 130 when interrupted.

    Examples
    --------
    >>> main(["styles"])  # doctest: +ELLIPSIS
    base         crayon (the paper's default): ...
    ...
    0
    >>> main(["styles", "no-such-style"])
    2
    """
    argv = list(sys.argv[1:] if argv is None else argv)
    command = _command(argv)
    parser = build_parser(command)
    if command in _sub_parsers(parser):
        module = importlib.import_module(f"._{command}", __name__)
        join = getattr(module, "join_dash_values", None)  # values that start with dashes
        if join is not None:
            argv = join(argv, set(_sub_parsers(parser)[command]._option_string_actions))
    return dispatch(parser, argv, "texsketch")


def _sub_parsers(parser: argparse.ArgumentParser) -> dict[str, argparse.ArgumentParser]:
    """The command parsers of :func:`build_parser`'s result, by command name."""
    for action in parser._actions:  # argparse has no public listing of its actions
        if isinstance(action, argparse._SubParsersAction):
            return dict(action.choices)
    return {}
