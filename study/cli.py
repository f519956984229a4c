r"""``python -m study`` / ``texsketch study``: design, serve, export, analyze, simulate.

examples::

    python -m study design --sketches sketches/ --method Ours=out/ours \
        --method SketchDeco=out/deco --method ColorizeDiffusionXL=out/cdxl \
        --samples 15 --participants 42 --seed 1 -o study1
    python -m study serve study1 --port 8000
    python -m study export study1 -o responses.csv
    python -m study analyze responses.csv -o report/
    python -m study simulate --like-paper -o simulated.csv
"""

from __future__ import annotations

import argparse
import sys
from typing import NoReturn

from texsketch.commandline import dispatch
from texsketch.constants import STUDY_PARTICIPANTS, STUDY_SAMPLES
from texsketch.errors import InputError
from texsketch.io import atomic_path

from .analysis import CI_METHODS, DEFAULT_CI, analyze, load_responses
from .collect import MAX_BODY_BYTES, export_responses, serve
from .design import StudySettings, design_study
from .report import write_report
from .simulate import simulate_study

__all__ = ["main", "build_parser"]


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> NoReturn:  # one line on stderr, exit 2
        self.exit(2, f"{self.prog}: error: {message}\n")


def _method(text: str) -> tuple[str, str]:
    name, sep, folder = text.partition("=")
    if not sep or not name or not folder:
        raise argparse.ArgumentTypeError(f"expected NAME=DIR, got {text!r}")
    return name, folder


def build_parser(prog: str = "study") -> argparse.ArgumentParser:
    """The ``study`` argument parser with every sub-command.

    Parameters
    ----------
    prog : str, optional
        The program name shown in help and errors (``texsketch study`` passes its own).

    Returns
    -------
    argparse.ArgumentParser
        Sub-commands ``design, serve, export, analyze, simulate``; each sets ``func``,
        the function :func:`main` runs. A usage error is one line and exit code 2.

    Examples
    --------
    >>> args = build_parser().parse_args(["analyze", "responses.csv", "-o", "report"])
    >>> args.command, args.ci, args.bootstrap, args.level, args.screen_observers
    ('analyze', 'mixed', 2000, 0.95, False)
    """
    p = _Parser(prog=prog, description="User studies of sketch colorization: design, "
                "collect, analyze (MOS with 95 % CIs).", epilog=__doc__.split("examples::")[1],
                formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)

    d = sub.add_parser("design", help="pair outputs, fix orders, write design.json + form")
    d.add_argument("--method", action="append", type=_method, required=True, metavar="NAME=DIR",
                   help="a method's output directory (repeat; report order)")
    d.add_argument("--sketches", required=True, metavar="DIR", help="input sketches")
    d.add_argument("--samples", type=int, default=STUDY_SAMPLES,
                   help=f"sketches to use ({STUDY_SAMPLES})")
    d.add_argument("--participants", type=int, default=STUDY_PARTICIPANTS,
                   help=f"participant slots ({STUDY_PARTICIPANTS})")
    d.add_argument("--seed", type=int, default=0, help="random seed (0)")
    d.add_argument("--attention-checks", type=int, default=StudySettings.attention_checks,
                   help=f"instructed-response items ({StudySettings.attention_checks})")
    d.add_argument("--title", default=StudySettings.title, help="form title")
    d.add_argument("-o", "--out", required=True, metavar="STUDY_DIR")
    d.set_defaults(func=_design)

    s = sub.add_parser("serve", help="serve the form and collect responses into SQLite")
    s.add_argument("study_dir", metavar="STUDY_DIR")
    s.add_argument("--host", default="127.0.0.1", help="bind address (127.0.0.1)")
    s.add_argument("--port", type=int, default=8000, help="port (8000; 0 = any free)")
    s.add_argument("--max-bytes", type=int, default=MAX_BODY_BYTES,
                   help=f"body size limit ({MAX_BODY_BYTES})")
    s.add_argument("--quiet", action="store_true", help="no request log")
    s.set_defaults(func=_serve)

    e = sub.add_parser("export", help="write the stored ratings as tidy long CSV")
    e.add_argument("study_dir", metavar="STUDY_DIR")
    e.add_argument("--include", nargs="+", default=[], metavar="CSV",
                   help="CSV files the form downloaded without a collector (validated, stored)")
    e.add_argument("-o", "--out", required=True, metavar="responses.csv")
    e.set_defaults(func=_export)

    a = sub.add_parser("analyze", help="screening, MOS with three CIs, tests, Table 1, chart")
    a.add_argument("responses", metavar="responses.csv")
    a.add_argument("-o", "--out", required=True, metavar="REPORT_DIR")
    a.add_argument("--ci", choices=CI_METHODS, default=DEFAULT_CI,
                   help=f"interval shown in the table/chart ({DEFAULT_CI})")
    a.add_argument("--methods", nargs="+", metavar="NAME", help="report order of the methods")
    a.add_argument("--screen-observers", action="store_true",
                   help="drop observers rejected by ITU-R BT.500 screening (default: report)")
    a.add_argument("--bootstrap", type=int, default=2000, metavar="B", help="replicates (2000)")
    a.add_argument("--level", type=float, default=0.95, help="confidence level (0.95)")
    a.add_argument("--seed", type=int, default=0, help="bootstrap seed (0)")
    a.set_defaults(func=_analyze)

    m = sub.add_parser("simulate", help="a synthetic study (marked simulated)")
    m.add_argument("--like-paper", action="store_true", required=True,
                   help="expected means = the paper's Table 1 (the only model so far)")
    m.add_argument("--participants", type=int, default=STUDY_PARTICIPANTS)
    m.add_argument("--samples", type=int, default=STUDY_SAMPLES)
    m.add_argument("--inattentive", type=int, default=0,
                   help="extra random raters who fail the attention checks (0)")
    m.add_argument("--seed", type=int, default=0)
    m.add_argument("-o", "--out", required=True, metavar="responses.csv")
    m.set_defaults(func=_simulate)
    return p


def _design(args: argparse.Namespace) -> int:
    methods = dict(args.method)
    if len(methods) != len(args.method):
        raise InputError("--method: a method name is given twice")
    d = design_study(methods, sketches=args.sketches, out_dir=args.out, samples=args.samples,
                     participants=args.participants, seed=args.seed,
                     attention_checks=args.attention_checks, title=args.title)
    n = len(d["participants"][0]["sequence"])
    print(f"{args.out}: design.json, index.html, {len(d['items'])} outputs of "
          f"{len(d['samples'])} samples, {len(d['participants'])} slots of {n} pages")
    rows = len(d["counterbalancing"]["square"])
    if len(d["participants"]) % rows:
        print(f"note: {len(d['participants'])} slots is not a multiple of the {rows} Williams "
              "rows; positions are balanced to within one row-use per slot", file=sys.stderr)
    return 0


def _serve(args: argparse.Namespace) -> int:
    serve(args.study_dir, host=args.host, port=args.port, max_bytes=args.max_bytes,
          verbose=not args.quiet)
    return 0


def _export(args: argparse.Namespace) -> int:
    n = export_responses(args.study_dir, args.out, include=args.include)
    print(f"{args.out}: {n} ratings")
    return 0


def _analyze(args: argparse.Namespace) -> int:
    df = load_responses(args.responses)
    res = analyze(df, methods=args.methods, level=args.level, n_boot=args.bootstrap,
                  seed=args.seed, screen_observers=args.screen_observers, default_ci=args.ci)
    files = write_report(res, args.out)
    tag = " (SIMULATED data)" if res["simulated"] else ""
    print(f"{args.out}: {', '.join(p.name for p in files.values())}{tag}")
    return 0


def _simulate(args: argparse.Namespace) -> int:
    df = simulate_study(participants=args.participants, samples=args.samples, seed=args.seed,
                        inattentive=args.inattentive)
    with atomic_path(args.out) as tmp:
        df.to_csv(tmp, index=False)
    print(f"{args.out}: {len(df)} simulated ratings ({df['participant'].nunique()} participants)")
    return 0


def main(argv: list[str] | None = None) -> int:
    """Run the study command line: ``python -m study`` and ``texsketch study``.

    Parameters
    ----------
    argv : list of str, optional
        The arguments (default: ``sys.argv[1:]``).

    Returns
    -------
    int
        The exit code: 0, or 2 for a user error (one line on stderr, no traceback).

    Examples
    --------
    >>> import tempfile
    >>> tmp = tempfile.TemporaryDirectory()
    >>> out = f"{tmp.name}/simulated.csv"
    >>> main(["simulate", "--like-paper", "--participants", "2", "--samples", "2",
    ...       "-o", out])  # doctest: +ELLIPSIS
    /.../simulated.csv: 60 simulated ratings (2 participants)
    0
    >>> main(["analyze", f"{tmp.name}/missing.csv", "-o", tmp.name])
    2
    >>> tmp.cleanup()
    """
    argv = list(sys.argv[1:] if argv is None else argv)
    return dispatch(build_parser(), argv, "study")
