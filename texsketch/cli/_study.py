"""``texsketch study ...``: the user-study commands of the ``study`` package."""

from __future__ import annotations

import argparse

from study.cli import main as study_main

from . import COMMANDS, SubParsers


def register(subparsers: SubParsers) -> None:
    p = subparsers.add_parser(
        "study",
        help=COMMANDS["study"],
        description="User-study tools (same as `python -m study`); "
        "`texsketch study --help` lists the sub-commands.",
        add_help=False,
        # no options of its own: every argument, "--help" included, goes to `rest`
        prefix_chars="\x01",
    )
    p.add_argument("rest", nargs=argparse.REMAINDER)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    return study_main(args.rest)
