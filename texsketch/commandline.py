"""Run an argparse command line with the project's error conventions.

Shared by ``texsketch`` and ``python -m study`` (neither command-line package imports
the other's): a user mistake (:class:`~texsketch.errors.InputError`) is one line and
exit code 2, warnings print their message only (control characters
escaped), Ctrl-C is 130, a closed pipe is quiet.
"""

from __future__ import annotations

import argparse
import io
import os
import sys
import warnings
from collections.abc import Sequence
from typing import TextIO

from ._text import printable
from .errors import InputError

__all__ = ["dispatch"]


def _check_paths(args: argparse.Namespace) -> None:
    """No argument may hold a NUL byte (no file name can), and ``-o`` may not be empty."""
    for key, value in vars(args).items():
        for v in value if isinstance(value, list | tuple) else [value]:
            if isinstance(v, str) and "\0" in v:
                raise InputError(f"{key}: {printable(v)!r} contains a NUL byte")
    if getattr(args, "out", None) == "":
        raise InputError("-o: the output path is empty")


def dispatch(parser: argparse.ArgumentParser, argv: Sequence[str] | None, prog: str) -> int:
    """Parse ``argv`` and run the chosen command; user errors → one line, exit code 2.

    Parameters
    ----------
    parser : argparse.ArgumentParser
        Its subcommands set ``func`` (called with the parsed arguments, returning an exit
        code or None) and ``command`` (the name shown in messages).
    argv : sequence of str or None
        The arguments (None: ``sys.argv[1:]``).
    prog : str
        The program's name in messages.

    Returns
    -------
    int
        The command's exit code (0 for None); 0 after printing the help when no command
        is given; 2 after one line ``"<prog> <command>: error: <message>"`` on stderr for
        an :class:`~texsketch.errors.InputError`; 130 on Ctrl-C; 0 on a closed pipe.

    Examples
    --------
    >>> import contextlib, io
    >>> parser = argparse.ArgumentParser(prog="demo")
    >>> sub = parser.add_subparsers()
    >>> def fail(args):
    ...     raise InputError("sketch.png: no such file")
    >>> sub.add_parser("run").set_defaults(func=fail, command="run")
    >>> err = io.StringIO()
    >>> with contextlib.redirect_stderr(err):
    ...     dispatch(parser, ["run"], "demo")
    2
    >>> print(err.getvalue(), end="")
    demo run: error: sketch.png: no such file
    """
    for stream in (sys.stdout, sys.stderr):
        # a file name that is not UTF-8 (surrogate-escaped) prints as \udce9, not a crash
        if isinstance(stream, io.TextIOWrapper):
            stream.reconfigure(errors="backslashreplace")
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 0

    def show(message: Warning | str, category: type[Warning], filename: str, lineno: int,
             file: TextIO | None = None, line: str | None = None) -> None:
        # the message only: a user needs no Python source path and line number
        print(f"{prog} {args.command}: warning: {printable(message)}", file=file or sys.stderr)

    try:
        _check_paths(args)
        with warnings.catch_warnings():
            warnings.showwarning = show
            return int(args.func(args) or 0)
    except InputError as e:
        print(f"{prog} {args.command}: error: {printable(e)}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # e.g. `texsketch colors x.png | head`
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
