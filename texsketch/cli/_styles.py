"""``texsketch styles``: list the style presets, or print one as TOML."""

from __future__ import annotations

import argparse

from .._text import printable
from ..styles import list_styles, load_style, parameter_table
from . import COMMANDS, SubParsers


def register(sub: SubParsers) -> None:
    p = sub.add_parser("styles", help=COMMANDS["styles"],
                       description="List the style presets with one-line descriptions. "
                       "With NAME, print every parameter of that style as TOML — a "
                       "starting point for your own style file.")
    p.add_argument("name", nargs="?", help="a preset name or .toml file to print")
    p.add_argument("--table", action="store_true",
                   help="print, for every parameter of every preset, whether its value is "
                   "the paper's or chosen and why (Markdown; docs/style_parameters.md)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    if args.table:
        print(parameter_table([args.name] if args.name else None))
        return 0
    if args.name:
        print(load_style(args.name).to_toml(), end="")
        return 0
    for name, desc in list_styles():
        print(f"{name:12s} {printable(desc)}")
    return 0
