"""The optional back ends: which extra installs each, and the one check for a missing one.

The core pipeline needs only NumPy, SciPy, scikit-image, OpenCV and Pillow; everything
else (onnxruntime for SAM, Dask for ``generate``, statsmodels for the study's mixed
model, ...) is an extra of ``pyproject.toml``, imported where it is used through
:func:`require`, which gives one line naming the package and the ``pip install`` that
adds it (:class:`MissingDependency`, an :class:`~texsketch.errors.InputError`).

>>> EXTRAS["onnxruntime"]
'sam'
>>> require("numpy", purpose="this example").__name__
'numpy'
"""

from __future__ import annotations

from ._optional import EXTRAS, MissingDependency, require

__all__ = ["EXTRAS", "MissingDependency", "require"]
