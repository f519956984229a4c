"""Property test (#12): for any Style inside its declared ranges, ``colorize`` never raises
and every color it computes stays inside [0, 255] (no NaN cast silently to 0).

The strategy is built from the ranges ``Style`` declares in its field metadata, so a new
parameter is covered as soon as it is declared. The sketch is tiny (64²) and the
segmentation and colour plan are computed once, so each example runs the §3.3 fields,
the shader and compositing only.
"""

import dataclasses
import math

import numpy as np
import pytest

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from texsketch import colorize, samples  # noqa: E402
from texsketch.styles import Style  # noqa: E402

#: Tuples that describe the Gabor components: they share one length.
GABOR_TUPLES = ("gabor_frequencies", "gabor_weights", "gabor_orientations", "gabor_follow")
FIXED_SUFFIXES = ("_range", "_spacing", "_clip")


def _number(f):
    lo, hi = f.metadata.get("min"), f.metadata.get("max")
    if isinstance(f.default, int) or (isinstance(f.default, tuple)
                                      and all(isinstance(x, int) for x in f.default)
                                      and not f.default):
        return st.integers(int(lo), int(hi))
    return st.floats(float(lo), float(hi), allow_nan=False, allow_infinity=False)


@st.composite
def styles(draw):
    n_gabor = draw(st.integers(1, 4))
    values = {}
    for f in dataclasses.fields(Style):
        if f.name in ("name", "description"):
            continue
        choices = f.metadata.get("choices")
        if choices:
            values[f.name] = draw(st.sampled_from(tuple(choices)))
        elif isinstance(f.default, bool):
            values[f.name] = draw(st.booleans())
        elif isinstance(f.default, tuple):
            if f.name.endswith(FIXED_SUFFIXES):
                n = len(f.default)
            elif f.name in GABOR_TUPLES:
                n = n_gabor
            else:
                n = draw(st.integers(1, 4))
            values[f.name] = tuple(draw(st.lists(_number(f), min_size=n, max_size=n)))
        elif isinstance(f.default, int):
            values[f.name] = draw(st.integers(int(f.metadata["min"]), int(f.metadata["max"])))
        else:
            num = _number(f)
            if f.metadata.get("off") is not None:  # the declared "off" value is valid too
                num = st.one_of(st.just(f.metadata["off"]), num)
            values[f.name] = draw(num)
    return Style(name="fuzz", **values)


@pytest.fixture(scope="module")
def stages():
    import cv2

    sketch = cv2.resize(samples.load("cat_face"), (64, 64), interpolation=cv2.INTER_AREA)
    first = colorize(sketch, min_area=8, seed=1)
    assert len(first.regions) >= 2
    return sketch, first.regions, first.plan


@settings(max_examples=25, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(style=styles(), seed=st.integers(0, 2**31 - 1))
def test_colorize_never_raises_and_stays_in_range(stages, style, seed):
    sketch, regions, plan = stages
    res = colorize(sketch, style=style, seed=seed, regions=regions, plan=plan)
    assert res.image.shape == (*sketch.shape, 3) and res.image.dtype == np.uint8
    rgb = np.asarray(res.layers.rgb)
    assert np.isfinite(rgb).all()  # a NaN would be cast to 0 silently
    assert rgb.min() >= 0.0 and rgb.max() <= 1.0  # 8-bit [0, 255] after scaling
    assert all(math.isfinite(v) for v in res.timings.values())
