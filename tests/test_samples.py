"""Bundled sample sketches."""

import hashlib
import subprocess
import sys

import numpy as np
import pytest

from texsketch import samples
from texsketch.errors import InputError


def test_names_and_shapes():
    names = samples.names()
    assert len(names) >= 10 and len(set(names)) == len(names)
    assert sum(n.endswith("_freehand") for n in names) >= 3
    for n in names:
        s = samples.load(n)
        assert s.shape == (512, 512) and s.dtype == np.float32
        assert 0.0 <= s.min() < 0.2 and s.max() == 1.0  # dark ink on white paper
        assert 0.02 < (s < 0.5).mean() < 0.2
        assert samples.describe_sample(n)


def test_deterministic_and_independent_copies():
    a = samples.load("house_freehand")
    a[:] = 0
    b = samples.load("house_freehand")
    assert b.max() == 1.0
    # drawing is deterministic: a fresh interpreter draws the same bytes
    code = ("import hashlib; from texsketch import samples; "
            "print(hashlib.sha256(samples.load('house_freehand').tobytes()).hexdigest())")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=120, check=True)
    assert out.stdout.strip() == hashlib.sha256(b.tobytes()).hexdigest()


def test_freehand_differs_from_clean():
    clean, free = samples.load("house"), samples.load("house_freehand")
    assert np.abs(clean - free).mean() > 0.01


def test_unknown_sample():
    with pytest.raises(InputError, match="unknown; available: house"):
        samples.load("unicorn")
