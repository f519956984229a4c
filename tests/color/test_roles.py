"""Geometric roles of the semantic planner (texsketch.color._roles) on drawn geometry."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from texsketch.color import infer_units
from texsketch.color._roles import MAX_RING
from texsketch.segmentation import Regions


def _flower(petals: int, *, radius: float = 200.0, petal_r: float = 5.0) -> Regions:
    """``petals`` discs evenly round a bigger central disc, each region on the paper."""
    side = int(2 * radius + 4 * petal_r + 20)
    yy, xx = np.mgrid[:side, :side]
    c = side / 2
    lab = np.zeros((side, side), np.int32)
    lab[np.hypot(yy - c, xx - c) <= 3 * petal_r] = 1  # the heart
    for k in range(petals):
        t = 2 * np.pi * k / petals
        py, px = c + radius * np.sin(t), c + radius * np.cos(t)
        lab[np.hypot(yy - py, xx - px) <= petal_r] = 2 + k
    return Regions.from_labels(lab)


def _tags(regions: Regions) -> dict[int, set[str]]:
    units = infer_units(regions, regions.adjacency())
    return {i: set(u.tags) for u in units for i in u.ids}


@pytest.mark.parametrize("petals", [6, 13, MAX_RING])
def test_a_ring_of_petals_and_its_heart(petals):
    tags = _tags(_flower(petals))
    assert all("ring" in tags[2 + k] for k in range(petals))
    assert "ring_center" in tags[1] and "ring" not in tags[1]


def test_more_similar_units_than_a_ring_holds_are_no_ring():
    """A circle of MAX_RING + 1 similar shapes is a texture: no ring, no heart (the test
    of such a selection cost O(n) per unit, O(n^2) on a mesh of thousands of cells)."""
    tags = _tags(_flower(MAX_RING + 1))
    assert not any("ring" in t or "ring_center" in t for t in tags.values())


def test_a_plan_does_not_depend_on_the_hash_seed():
    """The same seed gives the same plan in every process: the roles a part's rationale
    names came in the order of a set of strings, which Python's hash seed changes."""
    code = ("import hashlib; from color_shapes import voronoi; "
            "from texsketch.color import plan_colors; "
            "print(hashlib.sha256(plan_colors(None, voronoi(60, size=240), seed=0, "
            "category='flower').to_json().encode()).hexdigest())")
    here = Path(__file__).parent
    outs = set()
    for hash_seed in ("0", "1", "2"):
        env = {**os.environ, "PYTHONHASHSEED": hash_seed,
               "PYTHONPATH": os.pathsep.join([str(here), *sys.path])}
        run = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                             text=True, check=True)
        outs.add(run.stdout.strip())
    assert len(outs) == 1
