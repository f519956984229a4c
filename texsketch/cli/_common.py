"""Helpers shared by the command modules."""

from __future__ import annotations

import argparse
import importlib.util
import inspect
import sys
from collections.abc import Callable, Iterable, Iterator
from pathlib import Path
from types import ModuleType
from typing import TYPE_CHECKING, Any, TextIO, TypeAlias, TypeVar

from .._checks import format_value
from .._text import printable
from ..errors import InputError

__all__ = ["iter_inputs", "progress", "stem", "for_each_input", "user_options", "shown",
           "library_default", "default_help", "load_later"]


def load_later(*names: str) -> tuple[ModuleType, ...]:
    """The ``texsketch`` modules ``names``, each executed on first use of an attribute.

    A command module takes what it needs only to run this way (``io``, ``viz``, the
    run-wide checks of ``_options``, which import the stages), so ``texsketch COMMAND
    --help`` imports only what builds the parser: its settings classes. Import them under
    ``if TYPE_CHECKING:`` too, so the checker sees the modules themselves. This is the
    standard library's recipe (:class:`importlib.util.LazyLoader`); a module already
    imported is returned as it is.

    Parameters
    ----------
    *names : str
        Module names relative to ``texsketch`` (``"io"``, ``"_options"``).

    Returns
    -------
    tuple of module
        The modules, in order.

    Examples
    --------
    >>> (constants,) = load_later("constants")
    >>> constants.SIGMA
    60.0
    """
    out = []
    for name in names:
        full = f"texsketch.{name}"
        if full not in sys.modules:
            spec = importlib.util.find_spec(full)
            assert spec is not None and spec.loader is not None, full
            spec.loader = importlib.util.LazyLoader(spec.loader)
            module = importlib.util.module_from_spec(spec)
            sys.modules[full] = module
            spec.loader.exec_module(module)
            setattr(sys.modules["texsketch"], name, module)  # as an import would
        out.append(sys.modules[full])
    return tuple(out)


if TYPE_CHECKING:  # see load_later
    from .. import io
else:
    (io,) = load_later("io")


T = TypeVar("T")
#: ``outputs(name)``: the files an output name would produce.
Outputs: TypeAlias = Callable[[str], Iterable[Path]]

def iter_inputs(paths: Iterable[str | Path], problems: list[str] | None = None) -> list[Path]:
    """Expand the INPUT arguments: files as given, folders to their image files.

    A folder without image files, and in a folder an image name that is a FIFO, a
    device, a dangling symlink or a symlink loop, are reported in ``problems`` (one line
    each) and skipped, so the other inputs are still processed; without ``problems`` an
    empty folder raises.
    """
    out: list[Path] = []
    for p in map(Path, paths):
        if p.is_dir():
            named = sorted(q for q in p.iterdir() if q.suffix.lower() in io.IMAGE_EXTS)
            found = [q for q in named if q.is_file()]
            if problems is not None:  # an image name that is no file: say so, not skip quietly
                for q in named:
                    if not q.is_file() and not q.is_dir():
                        why = ("a dangling symlink or a symlink loop" if q.is_symlink()
                               else "not a regular file (a FIFO, socket or device)")
                        problems.append(f"{q}: {why}")
            if not found:
                msg = f"{p}: the folder holds no image files"
                if problems is None:
                    raise InputError(msg)
                problems.append(msg)
            out.extend(found)
        else:
            out.append(p)
    return out


def stem(path: Path, taken: set[Any], outputs: Outputs | None = None) -> str:
    """A unique output name for an input path.

    ``outputs(name)`` lists the files the name would produce; a name is taken when any
    of them is in ``taken`` (which holds the inputs and the earlier outputs, resolved).
    """
    name = path.stem or "sketch"
    base, k = name, 1
    while True:
        files = {name} if outputs is None else {_resolve(p) for p in outputs(name)}
        if not files & taken:
            break
        k += 1
        name = f"{base}_{k}"
    taken |= files
    if outputs is None:
        taken.add(name)
    return name


def _resolve(p: str | Path) -> Path:
    try:
        return Path(p).resolve()
    except (OSError, RuntimeError):
        return Path(p).absolute()


def progress(items: Iterable[T], *, label: str = "", stream: TextIO | None = None,
             total: int | None = None) -> Iterator[T]:
    """Yield items while drawing a one-line progress bar on stderr (when it is a terminal).

    ``total`` lets a lazy iterator be wrapped without consuming it first.
    """
    stream = stream or sys.stderr
    if total is None:
        items = list(items)
        total = len(items)
    n = total
    tty = stream.isatty()
    for i, item in enumerate(items, 1):
        if tty and n > 1:
            done = int(30 * (i - 1) / n)
            stream.write(f"\r{label} [{'#' * done}{'.' * (30 - done)}] {i - 1}/{n}")
            stream.flush()
        yield item
    if tty and n > 1:
        stream.write(f"\r{label} [{'#' * 30}] {n}/{n}\n")
        stream.flush()


def for_each_input(inputs: Iterable[str | Path], command: str, work: Callable[[Path, str], None],
                   *, out: Path | None = None, outputs: Outputs | None = None) -> int:
    """Run ``work(path, name)`` for every INPUT; a bad input is reported and skipped.

    ``name`` is a unique output stem per input: with ``outputs(name)`` (the files a
    name produces) no output of one input lands on another input or on another
    input's output. ``out`` (the output folder) is created first, so an unusable
    folder is one error for the whole run. Each input's outputs are written all or
    nothing (:func:`texsketch.io.output_set`) and never over an input
    (:func:`texsketch.io.protect`). User errors (:class:`InputError`) of one input do
    not stop the others; the return value is the exit code: 2 if any input failed,
    else 0.
    """
    if out is not None:
        io.prepare_folder(out)
    problems: list[str] = []
    inputs = iter_inputs(inputs, problems)
    for msg in problems:
        print(f"texsketch {command}: skipped: {msg}", file=sys.stderr)
    failed, taken = len(problems), {_resolve(p) for p in inputs}
    with io.protect(inputs):
        for path in progress(inputs, label=command):
            name = stem(path, taken, outputs)
            try:
                with io.output_set():
                    work(path, name)
            except InputError as e:
                msg = printable(str(e) if str(path) in str(e) else f"{path}: {e}")
                print(f"texsketch {command}: skipped: {msg}", file=sys.stderr)
                failed += 1
    if failed:
        total = len(inputs) + len(problems)
        print(f"texsketch {command}: {failed} of {total} input(s) failed", file=sys.stderr)
    return 2 if failed else 0


def user_options(args: argparse.Namespace, names: Iterable[str]) -> dict[str, Any]:
    """The library keyword arguments the user actually set on the command line."""
    return {n: getattr(args, n) for n in names if hasattr(args, n)}


def shown(value: Any) -> str:
    """A default as ``--help`` shows it: ``0.5``, ``base``, ``512,1024``, ``None``."""
    if isinstance(value, tuple | list):
        return ",".join(shown(v) for v in value)
    return format_value(value)


def library_default(fn: Callable[..., Any], name: str) -> Any:
    """The default of keyword ``name`` in the signature of the library function ``fn``."""
    default = inspect.signature(fn).parameters[name].default
    if default is inspect.Parameter.empty:
        raise TypeError(f"{fn.__qualname__}({name}) has no default")
    return default


def default_help(text: str, value: Any) -> str:
    """``text (default: VALUE)`` for ``--help`` (``%`` doubled for argparse).

    ``value`` comes from the library (:func:`library_default`, a settings class or a
    constant), never written by hand, so the help cannot drift from the code.
    """
    return f"{text} (default: {shown(value)})".replace("%", "%%")
