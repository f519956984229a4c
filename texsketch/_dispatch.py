"""Run an argparse command line with the project's error conventions.

Shared by ``texsketch`` and ``python -m study`` (neither command-line package imports
the other's): a user mistake (:class:`~texsketch.errors.InputError`) is one line and
exit code 2, warnings print their message only, Ctrl-C is 130, a closed pipe is quiet.
"""

from __future__ import annotations

import os
import sys
import warnings

from .errors import InputError

__all__ = ["dispatch"]


def dispatch(parser, argv, prog: str) -> int:
    """Parse ``argv`` and run the chosen command; user errors → one line, exit code 2."""
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 0

    def show(message, category, filename, lineno, file=None, line=None):
        # the message only: a user needs no Python source path and line number
        print(f"{prog} {args.command}: warning: {message}", file=file or sys.stderr)

    try:
        with warnings.catch_warnings():
            warnings.showwarning = show
            return int(args.func(args) or 0)
    except InputError as e:
        print(f"{prog} {args.command}: error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # e.g. `texsketch colors x.png | head`
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
