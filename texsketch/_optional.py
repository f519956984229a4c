"""The optional back ends: one import helper and one message when one is missing.

The core pipeline needs only NumPy, SciPy, scikit-image, OpenCV and Pillow (the
``dependencies`` of ``pyproject.toml``). Everything else is an extra, imported where it
is used through :func:`require`, so that a missing extra costs nothing until it is
needed and then gives one line naming the package and the ``pip install`` that adds it.
Every other import sits at the top of its module (``tests/test_conventions.py`` checks
both).

>>> require("numpy", purpose="this example").__name__
'numpy'
>>> require("no_such_module", purpose="it")
Traceback (most recent call last):
...
texsketch._optional.MissingDependency: it needs no_such_module: pip install 'no_such_module'
"""

from __future__ import annotations

import importlib
from types import ModuleType

from .errors import InputError

__all__ = ["EXTRAS", "MissingDependency", "require"]

#: Top-level module of each optional dependency -> the ``pyproject`` extra that installs it.
#: ``bpy`` lives in its own environment (``make blender``), not in an extra.
EXTRAS = {
    "onnxruntime": "sam",
    "onnx": "sam",
    "httpcore": "vlm",
    "dask": "dist",
    "distributed": "dist",
    "dask_jobqueue": "dist",
    "pyarrow": "dist",
    "webdataset": "dist",
    "datasets": "notebooks",
    "matplotlib": "notebooks",
    "pandas": "notebooks",
    "ipywidgets": "notebooks",
    "IPython": "notebooks",
    "statsmodels": "study",
    "playwright": "study",
}


class MissingDependency(InputError):
    """An optional dependency is not installed; the message says how to install it."""


def install_hint(module: str) -> str:
    """The ``pip install`` command that provides ``module``.

    Parameters
    ----------
    module : str
        A module name, dotted or not.

    Returns
    -------
    str
        ``pip install 'texsketch[EXTRA]'`` for the extras of :data:`EXTRAS`, else
        ``pip install 'PACKAGE'``.

    Examples
    --------
    >>> install_hint("dask.distributed")
    "pip install 'texsketch[dist]'"
    """
    top = module.split(".")[0]
    extra = EXTRAS.get(top)
    return f"pip install 'texsketch[{extra}]'" if extra else f"pip install '{top}'"


def require(module: str, *, purpose: str) -> ModuleType:
    """Import an optional dependency, or fail with one line saying how to install it.

    Parameters
    ----------
    module : str
        The module to import, e.g. ``"dask.distributed"``.
    purpose : str
        What needs it, the start of the message, e.g. ``"texsketch generate"``.

    Returns
    -------
    module
        The imported module.

    Raises
    ------
    MissingDependency
        ``"<purpose> needs <package>: pip install 'texsketch[<extra>]'"`` when the
        module (or one it needs) cannot be imported.

    Examples
    --------
    >>> require("json", purpose="an example").dumps([1])
    '[1]'
    """
    try:
        return importlib.import_module(module)
    except ImportError:
        top = module.split(".")[0]
        raise MissingDependency(f"{purpose} needs {top}: {install_hint(module)}") from None
