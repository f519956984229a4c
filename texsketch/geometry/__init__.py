"""§3.3 Geometric feature extraction: nearest boundary (JFA / EDT) and descriptor fields.

``describe(regions)`` computes every field of §3.3 for every region and returns
:class:`Fields`; the building blocks are public for ablations and checks.

The submodules load on first use (``lazy_loader``, as scikit-image does; the names and
their types are in ``__init__.pyi``), so a module that needs only
:class:`DescribeSettings` (the style presets, ``texsketch styles``) does not pay for
NumPy, SciPy and OpenCV.
"""

import lazy_loader

__getattr__, __dir__, __all__ = lazy_loader.attach_stub(__name__, __file__)
