"""The paper's reference data (Table 1, bar chart) and the paper-like simulator."""

from __future__ import annotations

import numpy as np
import pytest

from study.reference import CRITERIA, criterion_keys, load_reference, reference_means
from study.simulate import expected_rating, like_paper_parameters, rating_sd, simulate_study
from texsketch.errors import InputError

# Table 1 of the paper, copied by hand (rows ColorizeDiffusionXL, SketchDeco, Ours)
TABLE1 = {
    "ColorizeDiffusionXL": [3.59, 3.45, 3.17, 3.37, 3.34],
    "SketchDeco": [3.23, 3.20, 2.78, 2.96, 2.99],
    "Ours": [3.66, 3.55, 3.47, 3.70, 3.66],
}
# the bar chart: means, then (+, -) error bar lengths
BARS_OURS = [3.66, 3.55, 3.47, 3.69, 3.61]
PLUS_MINUS_SKETCHDECO = [(0.12, 0.12), (0.12, 0.12), (0.13, 0.12), (0.13, 0.13), (0.13, 0.13)]


def test_table1_is_the_reference():
    ref = load_reference()
    assert ref["reference_source"] == "table1"
    means = reference_means()
    for m, row in TABLE1.items():
        assert [means[m][c] for c in criterion_keys()] == row
    assert "Table 1" in ref["citation"] and "tab:comparison" in ref["citation"]
    # the paper by name, never a file on some machine
    assert "TexSketch: Bringing Texture-Aware Colorization to Sketches" in ref["citation"]
    assert "/" not in ref["citation"] and ".tex" not in ref["citation"]


def test_bar_chart_kept_with_bounds():
    ref = load_reference()["bar_chart"]
    assert [ref["means"]["Ours"][c] for c in criterion_keys()] == BARS_OURS
    pm = [(ref["plus"]["SketchDeco"][c], ref["minus"]["SketchDeco"][c]) for c in criterion_keys()]
    assert pm == PLUS_MINUS_SKETCHDECO
    assert ref["minus"]["ColorizeDiffusionXL"]["color_consistency"] == 0.11  # asymmetric bar
    assert ref["plus"]["ColorizeDiffusionXL"]["color_consistency"] == 0.10


def test_exactly_the_two_disagreements_are_flagged():
    ref = load_reference()
    found = [(m, c) for m in TABLE1 for c in criterion_keys()
             if ref["table1"]["means"][m][c] != ref["bar_chart"]["means"][m][c]]
    assert found == [("Ours", "sketch_fidelity"), ("Ours", "artifact_level")]
    flagged = [(d["method"], d["criterion"], d["table1"], d["bar_chart"], d["use"])
               for d in ref["disagreements"]]
    assert flagged == [("Ours", "sketch_fidelity", 3.70, 3.69, "table1"),
                       ("Ours", "artifact_level", 3.66, 3.61, "table1")]


def test_criteria_order_and_short_labels():
    assert [c.short for c in CRITERIA] == ["Color cons.", "Aesthetics", "Semantic corr.",
                                           "Sketch fid.", "Artifacts"]
    assert [c.label for c in CRITERIA][0] == "Color consistency"


def test_expected_rating_against_direct_sum():
    from scipy.stats import norm

    for mu, sd in [(3.2, 1.1), (1.0, 0.5), (4.8, 2.0)]:
        p = [norm.cdf(1.5, mu, sd)] + [norm.cdf(k + 0.5, mu, sd) - norm.cdf(k - 0.5, mu, sd)
                                        for k in (2, 3, 4)] + [norm.sf(4.5, mu, sd)]
        m = sum(k * pk for k, pk in zip(range(1, 6), p, strict=True))
        assert float(expected_rating(mu, sd)) == pytest.approx(m)
        v = sum(k * k * pk for k, pk in zip(range(1, 6), p, strict=True)) - m * m
        assert float(rating_sd(mu, sd)) == pytest.approx(np.sqrt(v))


def test_like_paper_parameters_hit_table1_means():
    params = like_paper_parameters()
    for m, row in TABLE1.items():
        for c, target in zip(criterion_keys(), row, strict=True):
            p = params[m][c]
            assert float(expected_rating(p["mu"], p["sd"])) == pytest.approx(target, abs=1e-9)
            # SD such that 600 independent ratings give the bar chart's mean half-width
            assert 1.1 < float(rating_sd(p["mu"], p["sd"])) < 1.7


def test_simulated_means_match_in_expectation():
    # average of many simulated studies -> Table 1 (tolerance: 4 standard errors)
    sims = [simulate_study(participants=40, samples=15, seed=s) for s in range(12)]
    grand = sum(d.groupby(["method", "criterion"])["rating"].mean() for d in sims) / len(sims)
    per = np.array([d.groupby(["method", "criterion"])["rating"].mean().to_numpy() for d in sims])
    se = per.std(axis=0, ddof=1) / np.sqrt(len(sims))
    for (m, c), g, s in zip(grand.index, grand.to_numpy(), se, strict=True):
        target = reference_means()[m][c]
        assert abs(g - target) < 4 * s + 1e-9, (m, c, g, target)
    assert set(sims[0]["source"]) == {"simulated"}


def test_simulate_is_seeded_and_validates():
    a = simulate_study(participants=4, samples=3, seed=9)
    b = simulate_study(participants=4, samples=3, seed=9)
    assert a.equals(b)
    assert len(a) == 4 * 3 * 3 * 5
    assert a.groupby(["participant", "sample", "method"])["position"].nunique().max() == 1
    with pytest.raises(InputError, match="shares"):
        simulate_study(shares=(0.5, 0.5, 0.5))
    with pytest.raises(InputError, match="participants"):
        simulate_study(participants=1)
