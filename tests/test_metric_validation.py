"""The metrics measure what they claim: graded degradations of good outputs (issue #25).

The degradations are checked against what they are defined to do; the suite itself runs
every metric of :data:`texsketch.metrics.METRICS` on every degradation at five strengths of
20 good outputs and fails when a metric does not track its degradation (mean Spearman
ρ < 0.9) or moves with one it is not about (docs/metrics.md).
"""

import numpy as np
import pytest
from scipy import ndimage as ndi
from skimage.color import rgb2lab

from texsketch import InputError, metrics, samples
from texsketch.metrics import DEGRADATIONS, LEVELS, degrade


@pytest.fixture(scope="module")
def item():
    return metrics.validation_set(side=96, styles=("base",), names=("teapot",))[0]


def run(item, kind, level, seed=0):
    return degrade(item.image, kind, level, sketch=item.sketch, regions=item.labels, seed=seed)


@pytest.mark.parametrize("kind", list(DEGRADATIONS))
def test_each_degradation_grows_with_strength_and_is_seeded(item, kind):
    before = item.image.copy()
    assert np.array_equal(run(item, kind, 0), item.image)
    change = [np.abs(run(item, kind, k).astype(int) - item.image).mean() for k in LEVELS]
    assert all(a < b for a, b in zip(change, change[1:], strict=False)), change
    assert np.array_equal(run(item, kind, 3), run(item, kind, 3))
    assert np.array_equal(item.image, before)  # the input is not modified


def test_degradations_do_what_they_say(item):
    ink = item.sketch < 0.5
    interior = (item.labels > 0) & ~ndi.binary_dilation(ink)
    # bleeding never paints over a line; colour only moves across boundaries
    bled = run(item, "bleeding", 5)
    assert np.array_equal(bled[ink], item.image[ink])
    far = ndi.distance_transform_edt(np.ones_like(ink) & ~(
        ndi.binary_dilation(item.labels, structure=np.ones((3, 3))) != item.labels)) > 6
    assert np.array_equal(bled[far], item.image[far])
    # holes are paper white and inside the regions; more of them at each level
    holes = [(run(item, "holes", k) != item.image).any(axis=2) for k in LEVELS]
    assert all((run(item, "holes", 5)[h] == 255).all() for h in holes)
    assert not (holes[-1] & ~interior).any()
    assert all((a & ~b).sum() == 0 for a, b in zip(holes, holes[1:], strict=False))  # nested
    # desaturation removes the chroma and keeps the lightness; a hue shift keeps both
    lab0 = rgb2lab(item.image)
    gray = rgb2lab(run(item, "desaturation", 5))
    assert np.abs(gray[..., 1:]).max() < 1.5 and np.abs(gray[..., 0] - lab0[..., 0]).max() < 1
    rot = rgb2lab(run(item, "hue shift", 5))
    assert np.median(np.abs(rot[..., 0] - lab0[..., 0])) < 1
    # flattening at full strength leaves one colour per region (off the ink)
    flat = run(item, "texture flattening", 5)
    for i in np.unique(item.labels[interior]):
        px = flat[(item.labels == i) & ~ink]
        assert np.ptp(px.astype(int), axis=0).max() <= 1
    # line erosion and blur touch only the lines and their surroundings
    for kind, grow in (("line erosion", 1), ("line blur", 2)):
        near = ndi.binary_dilation(ink, iterations=grow)
        assert np.array_equal(run(item, kind, 5)[~near], item.image[~near])
    # the random ones follow the seed
    assert not np.array_equal(run(item, "colour noise", 2, seed=0),
                              run(item, "colour noise", 2, seed=1))


def test_degrade_refuses_bad_input(item):
    with pytest.raises(InputError, match="kind: unknown degradation 'smudge'"):
        run(item, "smudge", 1)
    for bad in (6, -1, 2.5, True):
        with pytest.raises(InputError, match="level"):
            run(item, "holes", bad)
    with pytest.raises(InputError, match="uint8 RGB"):
        degrade(item.image / 255.0, "holes", 1, sketch=item.sketch, regions=item.labels)


def test_the_suite_can_fail():
    """A metric that ignores what it claims, or follows everything, is caught."""
    items = metrics.validation_set(side=64, styles=("cel",), names=("fish", "house", "tree"))

    def fake(sketch, image, labels):  # coverage measured as the mean brightness
        return {"coverage": float(image.mean()), "holes": 0.0}

    v = metrics.validate(items, metrics=["coverage", "holes"], metric_fn=fake)
    fails = v.failures()
    assert "coverage on holes: mean rho +1.00, expected falling (|rho| >= 0.9)" in fails
    assert "holes on holes: mean rho +0.00, expected rising (|rho| >= 0.9)" in fails
    assert any(f.startswith("coverage on bleeding: moves by") for f in fails)


@pytest.mark.slow
def test_every_metric_tracks_its_degradation_and_ignores_the_others():
    items = metrics.validation_set(side=128, names=samples.names()[:10])
    assert len(items) >= 20
    v = metrics.validate(items)
    assert set(v.metrics) == set(metrics.METRICS)
    assert v.failures() == []


def test_implausible_hues_changes_the_smallest_regions_first(item):
    ink = item.sketch < 0.5
    ids, area = np.unique(item.labels[item.labels > 0], return_counts=True)
    order = ids[np.lexsort((ids, area))]
    lab0 = rgb2lab(item.image)
    changed_before = set()
    for k in LEVELS:
        img = run(item, "implausible hues", k)
        assert np.array_equal(img[ink], item.image[ink])  # the lines stay
        diff = (img != item.image).any(axis=2) & ~ink
        changed = {int(i) for i in np.unique(item.labels[diff]) if i > 0}
        want = set(order[:int(np.ceil(k / 5 * ids.size))].tolist())
        assert changed <= want and len(changed) >= 0.8 * len(want)
        assert changed_before <= changed  # nested
        changed_before = changed
        lab = rgb2lab(img)
        assert np.median(np.abs(lab[..., 0] - lab0[..., 0])[diff]) < 2  # lightness kept
        hue0 = np.degrees(np.arctan2(lab0[..., 2], lab0[..., 1]))[diff]
        hue = np.degrees(np.arctan2(lab[..., 2], lab[..., 1]))[diff]
        coloured = np.hypot(lab0[..., 1], lab0[..., 2])[diff] > 20
        turned = np.abs((hue - hue0 + 180) % 360 - 180)[coloured]
        assert np.median(turned) > 150  # coloured pixels turn to the opposite hue


@pytest.mark.slow
def test_semantic_plausibility_tracks_implausible_hues_on_hand_labels():
    """The semantic row (#25): hand-labelled drawings colorized with their category,
    damaged by 'implausible hues'; semantic_plausibility falls with mean rho <= -0.9 and
    ignores the degradations it is not about (desaturation and the global hue shift are
    listed couplings)."""
    names = [d.name for d in metrics.labelled_set()][::3]
    items = metrics.semantic_validation_set(side=96, names=names)
    assert len(items) >= 10 and all(it.families for it in items)
    v = metrics.validate(items, metrics=[metrics.SEMANTIC_METRIC])
    assert v.rho[(metrics.SEMANTIC_METRIC, "implausible hues")] <= -0.9
    assert v.failures() == []
    assert abs(v.shift[(metrics.SEMANTIC_METRIC, "line blur")]) < 0.1


def test_semantic_validation_set_keeps_good_constrained_outputs():
    items = metrics.semantic_validation_set(side=64, names=("teapot", "mug", "tree", "carrot"))
    # a teapot or a mug may be any colour: no hue is implausible for them
    assert [it.name for it in items] == ["tree", "carrot"]
    for it in items:
        assert metrics.semantic_plausibility(it.image, it.labels, it.families) >= 0.75
    with pytest.raises(InputError, match="not in the labelled set: nope"):
        metrics.semantic_validation_set(names=("nope",))
