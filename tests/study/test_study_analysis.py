"""study.analysis against hand-worked tables and independent reference implementations."""

from __future__ import annotations

import itertools

import numpy as np
import pandas as pd
import pytest
from statsmodels.stats.multitest import multipletests

from study.analysis import (
    analyze,
    balanced_mixed_ci,
    bt500_screen,
    check_responses,
    cluster_bootstrap_ci,
    compare_methods,
    mixedlm_ci,
    mos_table,
    rank_biserial,
    screen_attention,
    t_interval,
)
from study.simulate import simulate_cells, simulate_study
from texsketch.errors import InputError


def _long(table, method="A", criterion="color_consistency"):
    """(participants, samples) ratings -> tidy rows."""
    rows = []
    for p, row in enumerate(table):
        for s, v in enumerate(row):
            rows.append({"participant": f"p{p}", "sample": f"s{s}", "method": method,
                         "criterion": criterion, "rating": int(v)})
    return pd.DataFrame(rows)


# --- t intervals and MOS: hand-worked -------------------------------------------------------
# x, mean, sd (n-1), t_{0.975, n-1} from a t table, half-width = t sd / sqrt(n)
HAND_T = [
    ([1, 2, 3, 4, 5], 3.0, 1.581139, 2.776445, 1.963243),
    ([2, 4, 4, 4, 5, 5, 7, 9], 5.0, 2.138090, 2.364624, 1.787488),
    ([4, 5, 3, 4, 5, 5], 4.333333, 0.816497, 2.570582, 0.856862),
]


@pytest.mark.parametrize(("x", "mean", "sd", "t", "hw"), HAND_T)
def test_t_interval_hand_table(x, mean, sd, t, hw):
    m, lo, hi = t_interval(x)
    assert m == pytest.approx(mean, abs=1e-6)
    assert hi - m == pytest.approx(hw, abs=1e-5)
    assert m - lo == pytest.approx(hw, abs=1e-5)
    assert hw == pytest.approx(t * sd / np.sqrt(len(x)), abs=1e-5)  # the table is consistent


def test_paper_half_width_from_600_ratings():
    # 40 participants x 15 samples, SD 1.25: the paper's +-0.10
    z = np.linspace(-1, 1, 600)
    x = 3.5 + 1.25 * (z - z.mean()) / z.std(ddof=1)
    m, lo, hi = t_interval(x)
    assert hi - m == pytest.approx(1.963939 * 1.25 / np.sqrt(600), abs=1e-6)
    assert round(hi - m, 2) == 0.10


def test_t_interval_needs_two():
    with pytest.raises(InputError, match="at least 2"):
        t_interval([3])


def test_mos_table_hand_cell():
    # participants p0..p2, samples s0, s1: ratings 4 5 / 3 4 / 5 5 (as in HAND_T[2])
    df = _long([[4, 5], [3, 4], [5, 5]])
    (row,) = mos_table(df, ["A"], n_boot=500)
    assert row["mean"] == pytest.approx(26 / 6)
    assert row["sd"] == pytest.approx(0.816497, abs=1e-6)
    assert row["n"] == 6 and row["participants"] == 3 and row["samples"] == 2
    assert row["ci"]["naive"]["hi"] - row["mean"] == pytest.approx(0.856862, abs=1e-5)
    # the bootstrap can only produce means of resampled participant means (4.5, 3.5, 5)
    lo, hi = row["ci"]["bootstrap"]["lo"], row["ci"]["bootstrap"]["hi"]
    assert 3.5 <= lo <= row["mean"] <= hi <= 5.0


# --- clustered bootstrap --------------------------------------------------------------------
def test_cluster_bootstrap_matches_loop_reference():
    rng = np.random.default_rng(5)
    y = rng.integers(1, 6, (30, 12)).astype(float) + rng.normal(0, 1, (30, 1)).round()
    lo, hi = cluster_bootstrap_ci(y.sum(1), np.full(30, 12), n_boot=20000, seed=1, expand=False)
    # independent reference: resample participant indices, mean of all their ratings
    ref_rng = np.random.default_rng(99)
    boots = [y[ref_rng.integers(0, 30, 30)].mean() for _ in range(20000)]
    rlo, rhi = np.quantile(boots, [0.025, 0.975])
    se = y.mean(1).std(ddof=0) / np.sqrt(30)
    # Monte Carlo error of a 2.5 % quantile from 20000 replicates is ~ 0.03 SE; allow 0.25 SE
    assert lo == pytest.approx(rlo, abs=0.25 * se) and hi == pytest.approx(rhi, abs=0.25 * se)
    # and the percentile interval is ~ mean +- 1.96 * (bootstrap SE = sd_pop / sqrt(C))
    assert (hi - lo) / 2 == pytest.approx(1.96 * se, rel=0.06)


def test_cluster_bootstrap_unequal_clusters_and_expansion():
    sums = np.array([10.0, 3.0, 20.0, 8.0])
    counts = np.array([4, 1, 5, 2])
    lo, hi = cluster_bootstrap_ci(sums, counts, n_boot=4000, seed=0, expand=False)
    # bounds lie within the range of resampled ratios
    ratios = sums / counts
    assert ratios.min() <= lo <= sums.sum() / counts.sum() <= hi <= ratios.max()
    elo, ehi = cluster_bootstrap_ci(sums, counts, n_boot=4000, seed=0, expand=True)
    assert elo <= lo and ehi >= hi


def test_cluster_bootstrap_vectorised_rows_independent():
    y = np.tile(np.arange(1.0, 21.0), (3, 1))  # three identical data sets
    lo, hi = cluster_bootstrap_ci(y, np.ones(20), n_boot=500, seed=2)
    assert lo.shape == (3,)
    assert len(set(lo.round(12))) > 1  # each row has its own resamples
    assert np.all(lo < 10.5) and np.all(hi > 10.5)


# --- mixed model ----------------------------------------------------------------------------
def _ems_reference(y):
    """Expected-mean-squares estimates by explicit loops (two-way crossed, no interaction)."""
    P, S = len(y), len(y[0])
    gm = sum(sum(r) for r in y) / (P * S)
    rp = [sum(r) / S for r in y]
    cs = [sum(y[p][s] for p in range(P)) / P for s in range(S)]
    ss_p = S * sum((m - gm) ** 2 for m in rp)
    ss_s = P * sum((m - gm) ** 2 for m in cs)
    ss_e = sum((y[p][s] - rp[p] - cs[s] + gm) ** 2 for p in range(P) for s in range(S))
    ms_p, ms_s, ms_e = ss_p / (P - 1), ss_s / (S - 1), ss_e / ((P - 1) * (S - 1))
    return (ms_p - ms_e) / S, (ms_s - ms_e) / P, ms_e, np.sqrt((ms_p + ms_s - ms_e) / (P * S))


def test_balanced_mixed_matches_ems_by_hand():
    y = [[1, 2, 4, 3], [2, 4, 5, 4], [1, 3, 3, 2], [3, 5, 5, 5], [2, 2, 4, 4]]
    vp, vs, ve, se = _ems_reference(y)
    assert vp > 0 and vs > 0
    r = balanced_mixed_ci(np.array(y))
    assert float(r["var_participant"]) == pytest.approx(vp)
    assert float(r["var_sample"]) == pytest.approx(vs)
    assert float(r["var_residual"]) == pytest.approx(ve)
    assert float(r["se"]) == pytest.approx(se)
    assert float(r["mean"]) == pytest.approx(np.mean(y))


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_balanced_mixed_matches_statsmodels_mixedlm(seed):
    ys, _ = simulate_cells(1, participants=25, samples=10, mu=3.2, sd_participant=0.6,
                           sd_sample=0.5, sd_noise=0.9, seed=seed)
    y = ys[0]
    closed = balanced_mixed_ci(y)
    fit = mixedlm_ci(_long(y))
    assert fit["converged"] and fit["warnings"] == []
    assert fit["mean"] == pytest.approx(float(closed["mean"]), abs=1e-9)
    for k in ("var_participant", "var_sample", "var_residual"):
        assert fit[k] == pytest.approx(float(closed[k]), rel=2e-3, abs=2e-4), k
    assert fit["se"] == pytest.approx(float(closed["se"]), rel=2e-3)
    assert fit["lo"] == pytest.approx(float(closed["lo"]), abs=2e-3)
    assert fit["df"] == pytest.approx(float(closed["df"]), rel=1e-2)


def test_balanced_mixed_boundary_no_sample_variance():
    # samples identical in mean: sample component estimate < 0 -> 0, pooled residual
    y = np.array([[1, 2, 3], [3, 2, 1], [4, 5, 3], [5, 3, 4]], dtype=float)
    r = balanced_mixed_ci(y)
    assert float(r["var_sample"]) == 0.0
    assert float(r["df"]) == 3  # participants - 1
    P, S = y.shape
    ms_p = S * ((y.mean(1) - y.mean()) ** 2).sum() / (P - 1)
    assert float(r["se"]) == pytest.approx(np.sqrt(ms_p / (P * S)))
    fit = mixedlm_ci(_long(y))
    assert fit["var_sample"] == pytest.approx(0.0, abs=1e-4)
    assert fit["se"] == pytest.approx(float(r["se"]), rel=1e-2)


# --- comparisons ----------------------------------------------------------------------------
def test_holm_against_hand_and_statsmodels():
    p = [0.01, 0.04, 0.03]
    holm = multipletests(p, method="holm")[1]
    assert holm == pytest.approx([0.03, 0.06, 0.06])
    assert multipletests(p)[1][0] == pytest.approx(1 - 0.99**3)  # default is Holm-Sidak


def _hand_holm(p):
    order = np.argsort(p)
    m = len(p)
    adj = np.empty(m)
    run = 0.0
    for k, i in enumerate(order):
        run = max(run, min(1.0, (m - k) * p[i]))
        adj[i] = run
    return adj


def _three_methods(means):
    """Per-participant means (participants x 3) -> tidy rows with 2 samples each."""
    rows = []
    for p, row in enumerate(means):
        for m, v in zip("ABC", row, strict=True):
            for s in range(2):
                rows.append({"participant": f"p{p}", "sample": f"s{s}", "method": m,
                             "criterion": "overall_aesthetics", "rating": int(v)})
    return pd.DataFrame(rows)


def test_friedman_kendall_w_hand():
    # ranks per participant: 123, 123, 132, 123 -> R = 4, 9, 11; chi2 = 6.5; W = 0.8125
    df = _three_methods([[1, 2, 3], [2, 3, 4], [1, 5, 4], [2, 4, 5]])
    res = compare_methods(df, list("ABC"))["overall_aesthetics"]
    assert res["friedman"]["statistic"] == pytest.approx(6.5)
    assert res["friedman"]["kendall_w"] == pytest.approx(0.8125)
    assert res["friedman"]["p"] == pytest.approx(np.exp(-6.5 / 2))  # chi2(2) survival


def test_pairwise_wilcoxon_holm_and_effect_sizes():
    rng = np.random.default_rng(3)
    means = np.clip(np.rint(rng.normal([3, 3.6, 4.1], 0.9, (24, 3))), 1, 5)
    df = _three_methods(means)
    res = compare_methods(df, list("ABC"))["overall_aesthetics"]
    from scipy.stats import wilcoxon

    raw = []
    for (a, b), pair in zip(itertools.combinations(range(3), 2), res["pairwise"], strict=True):
        d = means[:, a] - means[:, b]
        has_ties = len(np.unique(np.abs(d[d != 0]))) < np.count_nonzero(d) or np.any(d == 0)
        w = wilcoxon(means[:, a], means[:, b], method="approx" if has_ties else "exact")
        assert pair["p"] == pytest.approx(w.pvalue)
        assert pair["rank_biserial"] == pytest.approx(rank_biserial(means[:, a], means[:, b]))
        raw.append(w.pvalue)
    assert [r["p_holm"] for r in res["pairwise"]] == pytest.approx(_hand_holm(np.array(raw)))


def test_rank_biserial_hand():
    # differences 1, 2, -3, 4, 5: R+ = 12, R- = 3 -> r = 9/15
    assert rank_biserial([2, 3, 1, 5, 6], [1, 1, 4, 1, 1]) == pytest.approx(0.6)
    assert rank_biserial([1, 2], [1, 2]) == 0.0
    assert rank_biserial([5, 5, 5], [1, 2, 3]) == 1.0


# --- BT.500 screening -----------------------------------------------------------------------
def _observers(extra):
    """19 consistent observers + extra ones, over 20 presentations (2x2x5)."""
    pattern = [2] * 5 + [3] * 9 + [4] * 5  # per presentation, spread but near-normal
    pres = [(s, m, c) for s in ("s0", "s1") for m in ("A", "B") for c in
            ("color_consistency", "overall_aesthetics", "semantic_correctness",
             "sketch_fidelity", "artifact_level")]
    rows = []
    for j, (s, m, c) in enumerate(pres):
        for i in range(19):
            rows.append({"participant": f"o{i:02d}", "sample": s, "method": m, "criterion": c,
                         "rating": pattern[(i + j) % 19]})
        for name, fn in extra.items():
            rows.append({"participant": name, "sample": s, "method": m, "criterion": c,
                         "rating": fn(j)})
    return pd.DataFrame(rows)


def test_bt500_rejects_the_inconsistent_observer_only():
    df = _observers({"erratic": lambda j: 5 if j % 2 else 1})
    out = bt500_screen(df)
    assert out["presentations"] == 20
    assert out["normal_presentations"] == 20  # beta2 = 2.48 or so: the 2-sigma rule
    obs = {o["participant"]: o for o in out["observers"]}
    assert obs["erratic"]["P"] == 10 and obs["erratic"]["Q"] == 10 and obs["erratic"]["N"] == 20
    assert out["rejected"] == ["erratic"]
    assert all(o["P"] == o["Q"] == 0 for k, o in obs.items() if k != "erratic")


def test_bt500_keeps_a_consistently_biased_observer():
    # always at the top: P/N = 1 > 0.05 but |P-Q|/(P+Q) = 1 >= 0.3 -> kept (bias, not noise)
    out = bt500_screen(_observers({"lenient": lambda j: 5}))
    obs = {o["participant"]: o for o in out["observers"]}
    assert obs["lenient"]["P"] == 20 and obs["lenient"]["Q"] == 0
    assert out["rejected"] == []


def test_bt500_uses_sqrt20_rule_for_peaked_scores():
    # 19 identical scores + 1 outlier: kurtosis > 4 -> sqrt(20) S limits, nobody flagged
    pattern = {i: 3 for i in range(19)}
    rows = [{"participant": f"o{i}", "sample": "s", "method": "A", "criterion": "artifact_level",
             "rating": pattern[i]} for i in range(19)]
    rows.append({"participant": "x", "sample": "s", "method": "A", "criterion": "artifact_level",
                 "rating": 5})
    out = bt500_screen(pd.DataFrame(rows))
    assert out["normal_presentations"] == 0
    assert {o["participant"]: o["P"] for o in out["observers"]}["x"] == 0


# --- screening, checks, end to end ----------------------------------------------------------
def test_screen_attention():
    df = simulate_study(participants=6, samples=3, inattentive=2, seed=1)
    kept, rep = screen_attention(df)
    assert rep == {"available": True, "participants": 8, "failed": 2,
                   "failed_ids": ["sim-x001", "sim-x002"]}
    assert kept["participant"].nunique() == 6
    _, rep2 = screen_attention(df.drop(columns="attention_ok"))
    assert rep2["available"] is False and rep2["failed"] == 0


@pytest.mark.parametrize(
    ("mutate", "match"),
    [
        (lambda d: d.drop(columns="rating"), "missing column"),
        (lambda d: d.assign(rating=d["rating"].where(d.index != 3, 7)), "integer 1..5"),
        (lambda d: d.assign(rating=d["rating"].astype(float).where(d.index != 3, 2.5)),
         "integer 1..5"),
        (lambda d: pd.concat([d, d.iloc[:1]]), "twice"),
        (lambda d: d.iloc[:0], "no ratings"),
    ],
)
def test_check_responses_rejects(mutate, match):
    df = simulate_study(participants=3, samples=2, seed=0)
    with pytest.raises(InputError, match=match):
        check_responses(mutate(df))


@pytest.mark.slow
def test_analyze_end_to_end_simulated():
    df = simulate_study(participants=12, samples=4, seed=3, inattentive=1)
    res = analyze(df, n_boot=300)
    assert res["simulated"] is True
    assert res["participants_in"] == 13 and res["participants_analysed"] == 12
    assert res["methods"] == ["ColorizeDiffusionXL", "SketchDeco", "Ours"]
    assert len(res["mos"]) == 15
    for r in res["mos"]:
        cell = df[(df.method == r["method"]) & (df.criterion == r["criterion"])
                  & (df.attention_ok == 1)]
        assert r["mean"] == pytest.approx(cell["rating"].mean())
        y = cell.pivot_table(index="participant", columns="sample", values="rating").to_numpy()
        closed = balanced_mixed_ci(y)
        assert r["ci"]["mixed"]["se"] == pytest.approx(float(closed["se"]), rel=5e-3)
        for k in ("naive", "bootstrap", "mixed"):
            assert r["ci"][k]["lo"] < r["mean"] < r["ci"][k]["hi"]
    with pytest.raises(InputError, match="--ci"):
        analyze(df, default_ci="wide")
    with pytest.raises(InputError, match="--methods"):
        analyze(df, methods=["Nope"])


def test_wilcoxon_exact_hand_two_methods():
    # differences 1, 2, -3, 4, 5: T = min(R+, R-) = 3; P(T <= 3) = 5/32 -> two-sided 0.3125
    a, b = [2, 3, 1, 5, 6], [1, 1, 4, 1, 1]
    rows = [{"participant": f"p{i}", "sample": "s0", "method": m, "criterion": "artifact_level",
             "rating": v} for i in range(5) for m, v in (("A", a[i]), ("B", b[i]))]
    res = compare_methods(pd.DataFrame(rows), ["A", "B"])["artifact_level"]
    assert res["friedman"] is None  # needs three methods
    (pair,) = res["pairwise"]
    assert pair["statistic"] == 3 and pair["p"] == pytest.approx(0.3125)
    assert pair["p_holm"] == pytest.approx(0.3125) and pair["rank_biserial"] == pytest.approx(0.6)


def test_one_method_has_no_comparisons():
    # analyze --methods Ours: no pairs to test (this raised UnboundLocalError)
    rows = [{"participant": f"p{i}", "sample": "s0", "method": "A", "criterion": "artifact_level",
             "rating": 1 + i % 5} for i in range(5)]
    assert compare_methods(pd.DataFrame(rows), ["A"]) == {
        "artifact_level": {"friedman": None, "pairwise": []}}
