"""Coverage of the three MOS intervals over simulated studies with known true means.

Each scenario runs 1000 full-size studies (40 participants x 15 sketches, the paper's
size) of one method x criterion cell. The clustered bootstrap is vectorised and the
mixed model uses the closed-form balanced REML path (``balanced_mixed_ci``), which
``test_study_analysis`` shows to agree with statsmodels MixedLM. A nominal 95 %
interval's coverage count is Binomial(1000, 0.95); the tolerance is that law's central
99.9 % region, [0.926, 0.971].
"""

from __future__ import annotations

import pytest
from scipy.stats import binom

from study.simulate import ci_coverage, like_paper_parameters

pytestmark = pytest.mark.slow

N = 1000


#: The central 99.9 % region of Binomial(1000, 0.95) / 1000 (module docstring).
LO, HI = 0.926, 0.971


def test_tolerance_is_the_central_99_9_percent_of_the_binomial():
    """Exact binomial sums (math.comb, not scipy): at most 0.05 % of the mass lies below
    LO and at most 0.05 % above HI, and the region is the narrowest such one."""
    from math import comb

    def pmf(k):
        return comb(N, k) * 0.95**k * 0.05 ** (N - k)

    lo, hi = round(LO * N), round(HI * N)
    below, above = sum(pmf(k) for k in range(lo)), sum(pmf(k) for k in range(hi + 1, N + 1))
    assert below <= 0.0005 and above <= 0.0005
    assert below + pmf(lo) > 0.0005 and above + pmf(hi) > 0.0005


def test_participant_bias_only():
    # rater leniency (sd 0.6) + noise (sd 1.0), no sketch effect: both honest intervals ~95 %,
    # the naive one (ratings as independent) far below
    c = ci_coverage(N, sd_participant=0.6, sd_sample=0.0, sd_noise=1.0, fixed_samples=True, seed=11)
    assert LO <= c["bootstrap"] <= HI, c
    assert LO <= c["mixed"] <= HI, c
    assert c["naive"] < 0.80, c
    assert binom.cdf(round(c["naive"] * N), N, 0.95) < 1e-6  # under-coverage, not chance


def test_random_sketch_effects():
    # sketches drawn afresh per study (sd 0.4): the estimand is the mean over sketches in
    # general. The mixed model covers it; the participant bootstrap treats the sketches as
    # fixed and under-covers; the naive interval more so.
    c = ci_coverage(N, sd_participant=0.6, sd_sample=0.4, sd_noise=1.0, fixed_samples=False,
                    seed=12)
    assert LO <= c["mixed"] <= HI, c
    assert c["bootstrap"] < LO, c
    assert c["naive"] < c["bootstrap"], c


def test_fixed_sketch_effects():
    # the same 15 sketches in every replication: the estimand is the mean over these
    # sketches. The bootstrap covers it; the mixed model is conservative (it also allows
    # for sketch-to-sketch variation that cannot occur here).
    c = ci_coverage(N, sd_participant=0.6, sd_sample=0.4, sd_noise=1.0, fixed_samples=True, seed=13)
    assert LO <= c["bootstrap"] <= HI, c
    assert c["mixed"] >= 0.95, c
    assert c["naive"] < 0.85, c


def test_paper_like_cell():
    # the simulator's paper-like parameters for one cell (Ours, sketch fidelity): there the
    # naive interval has the paper's +-0.10 half-width yet covers far less than 95 %
    p = like_paper_parameters()["Ours"]["sketch_fidelity"]
    sd = p["sd"]
    c = ci_coverage(N, mu=p["mu"], sd_participant=sd * 0.20**0.5, sd_sample=sd * 0.06**0.5,
                 sd_noise=sd * 0.74**0.5, fixed_samples=False, seed=14)
    assert c["truth"] == pytest.approx(3.70, abs=1e-6)
    assert LO <= c["mixed"] <= HI, c
    assert c["naive"] < 0.75, c
