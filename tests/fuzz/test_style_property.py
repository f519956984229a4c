"""Property test (#12): for any Style inside its declared ranges, ``colorize`` never raises
and every color it computes stays inside [0, 255] (no NaN cast silently to 0).

Styles are drawn from the ranges ``Style`` declares in its field metadata, so a new
parameter is covered as soon as it is declared. The draws come from a fixed NumPy seed,
not Hypothesis: Hypothesis' examples also depend on its cache of constants found in the
source (``.hypothesis/constants``), so a fresh clone and a working copy tested different
styles. The sketch is tiny (64²) and the segmentation and colour plan are computed once,
so each example runs the §3.3 fields, the shader and compositing only.
"""

import dataclasses
import math

import numpy as np
import pytest

from texsketch import colorize, samples
from texsketch.styles import HATCH_MAX, LAYER_TUPLES, Style

#: Tuples that describe the Gabor components: they share one length.


def random_style(rng):
    """A Style with every parameter drawn inside its declared range (choices, bools,
    tuples of the declared length; the Gabor tuples share one length)."""
    n_gabor = int(rng.integers(1, 5))
    n_hatch = int(rng.integers(1, HATCH_MAX + 1))  # hatch_angles and its companions
    values = {}
    for f in dataclasses.fields(Style):
        if f.name in ("name", "description", "describe"):  # describe: DescribeSettings' own
            continue
        choices = f.metadata.get("choices")
        if choices:
            values[f.name] = tuple(choices)[int(rng.integers(len(tuple(choices))))]
        elif isinstance(f.default, bool):
            values[f.name] = bool(rng.integers(2))
        elif isinstance(f.default, tuple):
            if f.name not in LAYER_TUPLES:
                n = len(f.default)
            elif f.name.startswith("gabor_"):
                n = n_gabor
            else:
                n = n_hatch
            integer = bool(f.default) and all(isinstance(x, int) for x in f.default)
            values[f.name] = tuple(_draw(f, rng, integer) for _ in range(n))
        elif isinstance(f.default, int):
            values[f.name] = _draw(f, rng, True)
        else:
            off = f.metadata.get("off")
            if off is not None and rng.random() < 0.2:  # the declared "off" value is valid
                values[f.name] = off
            else:
                values[f.name] = _draw(f, rng, False)
    return Style(name="fuzz", **values)


def _draw(f, rng, integer):
    """One value uniformly inside the declared [min, max] of field ``f``."""
    lo, hi = f.metadata["min"], f.metadata["max"]
    if integer:
        return int(rng.integers(int(lo), int(hi) + 1))
    return float(lo) + (float(hi) - float(lo)) * float(rng.random())


@pytest.fixture(scope="module")
def stages():
    import cv2

    sketch = cv2.resize(samples.load("cat_face"), (64, 64), interpolation=cv2.INTER_AREA)
    first = colorize(sketch, min_area=8, seed=1)
    assert len(first.regions) >= 2
    return sketch, first.regions, first.plan


#: Number of random styles; each is one colorize() of a 64² sketch.
N_STYLES = 25


@pytest.mark.parametrize("k", range(N_STYLES))
def test_colorize_never_raises_and_stays_in_range(stages, k):
    rng = np.random.default_rng([20261215, k])
    style = random_style(rng)
    seed = int(rng.integers(0, 2**31 - 1))
    sketch, regions, plan = stages
    res = colorize(sketch, style=style, seed=seed, regions=regions, plan=plan)
    assert res.image.shape == (*sketch.shape, 3) and res.image.dtype == np.uint8
    rgb = np.asarray(res.layers.rgb)
    assert np.isfinite(rgb).all()  # a NaN would be cast to 0 silently
    assert rgb.min() >= 0.0 and rgb.max() <= 1.0  # 8-bit [0, 255] after scaling
    assert all(math.isfinite(v) for v in res.timings.values())
