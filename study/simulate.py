"""Synthetic rating studies: the paper-like study and the coverage-study generator.

Ratings are drawn from a latent normal model and rounded to the 1-5 scale::

    latent = mu[m, c] + sd_p[m, c] * z_participant + sd_s[m, c] * z_(sample, method)
             + sd_e[m, c] * z_rating,        rating = clip(round(latent), 1, 5)

with one leniency ``z_participant`` per participant (shared by all methods and
criteria: a lenient rater is lenient throughout), one effect per sample and method
(shared by the criteria) and independent noise. All three are normal, so the
latent total is ``N(mu, sd)`` with ``sd**2 = sd_p**2 + sd_s**2 + sd_e**2`` and the
expected rating is exact (:func:`expected_rating`). ``like_paper_parameters``
solves, per cell, for ``mu`` and ``sd`` so that the expected rating equals the
paper's Table 1 mean and its SD equals the SD implied by the bar chart's CI
half-width with 600 ratings (``sd = hw * sqrt(600) / t_{0.975, 599}``).
"""

from __future__ import annotations

import copy
import math
from functools import lru_cache

import numpy as np
from scipy import optimize, stats

from texsketch._optional import require
from texsketch.constants import STUDY_PARTICIPANTS, STUDY_SAMPLES
from texsketch.errors import InputError

from .analysis import balanced_mixed_ci, cluster_bootstrap_ci
from .reference import criterion_keys, load_reference

__all__ = [
    "expected_rating",
    "rating_sd",
    "like_paper_parameters",
    "simulate_study",
    "simulate_cells",
    "coverage",
]

#: Default variance shares of the latent total: participant, sample, residual.
SHARES = (0.20, 0.06, 0.74)


def _bin_probs(mu, sd):
    mu = np.asarray(mu, dtype=float)[..., None]
    sd = np.asarray(sd, dtype=float)[..., None]
    edges = np.array([-np.inf, 1.5, 2.5, 3.5, 4.5, np.inf])
    cdf = stats.norm.cdf((edges - mu) / sd)
    return np.diff(cdf, axis=-1)  # P(rating = 1..5)


def expected_rating(mu, sd):
    """Expected value of ``clip(round(N(mu, sd)), 1, 5)`` (exact).

    >>> round(float(expected_rating(3.0, 1.0)), 6)
    3.0
    >>> float(expected_rating(9.0, 1e-9))
    5.0
    """
    return (_bin_probs(mu, sd) * np.arange(1, 6)).sum(-1)


def rating_sd(mu, sd):
    """Standard deviation of ``clip(round(N(mu, sd)), 1, 5)`` (exact)."""
    p = _bin_probs(mu, sd)
    k = np.arange(1, 6)
    m = (p * k).sum(-1)
    return np.sqrt(np.maximum((p * k**2).sum(-1) - m**2, 0.0))


def like_paper_parameters(*, participants=STUDY_PARTICIPANTS, samples=STUDY_SAMPLES):
    """Latent ``mu`` and ``sd`` per method and criterion matching the paper (Table 1).

    Returns
    -------
    params : dict
        ``{method: {criterion: {"mu", "sd", "target_mean", "target_sd"}}}`` (a fresh
        copy; the solution is computed once per design size).
    """
    return copy.deepcopy(_like_paper(int(participants), int(samples)))


@lru_cache(maxsize=4)
def _like_paper(participants, samples):
    ref = load_reference()
    table = ref[ref["reference_source"]]["means"]
    bars = ref["bar_chart"]
    n = participants * samples
    tq = stats.t.ppf(0.975, n - 1)
    out = {}
    for m, row in table.items():
        out[m] = {}
        for c, target in row.items():
            hw = (bars["plus"][m][c] + bars["minus"][m][c]) / 2
            target_sd = hw * math.sqrt(n) / tq

            def resid(v, target=target, target_sd=target_sd):
                mu, log_sd = v
                sd = math.exp(log_sd)
                return [float(expected_rating(mu, sd)) - target,
                        float(rating_sd(mu, sd)) - target_sd]

            sol = optimize.fsolve(resid, [target, math.log(target_sd)], full_output=True)
            mu, log_sd = sol[0]
            if sol[2] != 1 or max(abs(r) for r in resid(sol[0])) > 1e-8:
                raise RuntimeError(f"like_paper_parameters: no solution for {m}/{c}")
            out[m][c] = {"mu": float(mu), "sd": float(math.exp(log_sd)),
                         "target_mean": target, "target_sd": float(target_sd)}
    return out


def simulate_study(*, participants=STUDY_PARTICIPANTS, samples=STUDY_SAMPLES, seed=0,
                   shares=SHARES, inattentive=0):
    """A synthetic study shaped like the paper's (3 methods x 5 criteria, 1-5 ratings).

    Parameters
    ----------
    participants : int, optional
        Attentive participants (40).
    samples : int, optional
        Sketches (15).
    seed : int, optional
        Seed of all draws.
    shares : (3,) tuple of float, optional
        Shares of the latent variance due to participant leniency, sample effect and
        noise (:data:`SHARES`); they must sum to 1.
    inattentive : int, optional
        Extra participants who answer at random and fail the attention checks (0).

    Returns
    -------
    df : pandas.DataFrame
        Tidy long ratings with the ``study export`` columns; ``source`` is
        ``"simulated"``. Expected cell means are Table 1's (for attentive raters).
    """
    pd = require("pandas", purpose="the study simulation")
    participants, samples, inattentive = int(participants), int(samples), int(inattentive)
    if participants < 2 or samples < 2 or inattentive < 0:
        raise InputError("simulate: need >= 2 participants and >= 2 samples, inattentive >= 0")
    shares = np.asarray(shares, dtype=float)
    if shares.shape != (3,) or np.any(shares < 0) or not math.isclose(shares.sum(), 1):
        raise InputError(f"simulate: shares must be 3 non-negative numbers summing to 1: {shares}")
    params = like_paper_parameters()
    methods = list(params)
    crits = list(criterion_keys())
    mu = np.array([[params[m][c]["mu"] for c in crits] for m in methods])  # (M, C)
    sd = np.array([[params[m][c]["sd"] for c in crits] for m in methods])
    sp, ss_, se = (np.sqrt(shares[i]) * sd for i in range(3))
    rng = np.random.default_rng(np.random.SeedSequence(int(seed)))
    n_m, n_c = len(methods), len(crits)
    zp = rng.standard_normal(participants)
    zs = rng.standard_normal((samples, n_m))
    ze = rng.standard_normal((participants, samples, n_m, n_c))
    latent = (mu + sp * zp[:, None, None, None] + ss_ * zs[None, :, :, None] + se * ze)
    ratings = np.clip(np.rint(latent), 1, 5).astype(int)
    pids = [f"sim{p + 1:03d}" for p in range(participants)]
    snames = [f"sample{s + 1:02d}" for s in range(samples)]
    P, S, M, C = np.meshgrid(np.arange(participants), np.arange(samples), np.arange(n_m),
                             np.arange(n_c), indexing="ij")
    pos = ((P + S + M) % n_m + 1).ravel()  # Latin rotation: each method in each position
    df = pd.DataFrame({
        "participant": np.array(pids)[P.ravel()],
        "sample": np.array(snames)[S.ravel()],
        "method": np.array(methods)[M.ravel()],
        "criterion": np.array(crits)[C.ravel()],
        "rating": ratings.ravel(),
        "rt": np.round(rng.lognormal(np.log(6.0), 0.4, ratings.size), 3),
        "position": pos,
        "timestamp": "",
        "trial": S.ravel() * n_m + pos,
        "attention_ok": 1,
        "source": "simulated",
    })
    if inattentive:
        q = inattentive * samples * n_m * n_c
        P2, S2, M2, C2 = np.meshgrid(np.arange(inattentive), np.arange(samples), np.arange(n_m),
                                     np.arange(n_c), indexing="ij")
        bad = pd.DataFrame({
            "participant": np.array([f"sim-x{p + 1:03d}" for p in range(inattentive)])[P2.ravel()],
            "sample": np.array(snames)[S2.ravel()],
            "method": np.array(methods)[M2.ravel()],
            "criterion": np.array(crits)[C2.ravel()],
            "rating": rng.integers(1, 6, q),
            "rt": np.round(rng.lognormal(np.log(1.0), 0.4, q), 3),
            "position": M2.ravel() + 1,
            "timestamp": "",
            "trial": S2.ravel() * n_m + M2.ravel() + 1,
            "attention_ok": 0,
            "source": "simulated",
        })
        df = pd.concat([df, bad], ignore_index=True)
    return df


def simulate_cells(n_studies, *, participants, samples, mu, sd_participant, sd_sample,
                   sd_noise, sample_effects=None, seed=0):
    """Many independent one-cell studies (participants x samples ratings each).

    Parameters
    ----------
    n_studies : int
    participants, samples : int
    mu, sd_participant, sd_sample, sd_noise : float
        Latent model of the module docstring for one method x criterion cell.
    sample_effects : (samples,) array_like, optional
        Fixed sample effects used by every study (the sketches are the same in every
        replication); by default they are drawn afresh per study from
        ``N(0, sd_sample)``.
    seed : int, optional

    Returns
    -------
    ratings : (n_studies, participants, samples) ndarray of float
    truth : float
        The estimand: the expected rating over raters (and, with random sample
        effects, over sketches; with fixed ones, averaged over those sketches).
    """
    rng = np.random.default_rng(np.random.SeedSequence(int(seed)))
    zp = rng.standard_normal((n_studies, participants, 1)) * sd_participant
    ze = rng.standard_normal((n_studies, participants, samples)) * sd_noise
    if sample_effects is None:
        s = rng.standard_normal((n_studies, 1, samples)) * sd_sample
        truth = float(expected_rating(mu, math.sqrt(sd_participant**2 + sd_sample**2
                                                    + sd_noise**2)))
    else:
        s = np.asarray(sample_effects, dtype=float)[None, None, :]
        within = math.sqrt(sd_participant**2 + sd_noise**2)
        truth = float(np.mean(expected_rating(mu + s.ravel(), within)))
    y = np.clip(np.rint(mu + zp + s + ze), 1, 5)
    return y, truth


def coverage(n_studies=500, *, participants=STUDY_PARTICIPANTS, samples=STUDY_SAMPLES, mu=3.4,
             sd_participant=0.6,
             sd_sample=0.0, sd_noise=1.0, fixed_samples=False, level=0.95, n_boot=1000,
             seed=0):
    """Coverage of the naive, clustered-bootstrap and mixed intervals over simulated studies.

    Each of ``n_studies`` studies is one method x criterion cell of ``participants x
    samples`` ratings from :func:`simulate_cells`; with ``fixed_samples`` the sketch
    effects are drawn once and shared by every study (the estimand is the mean over
    those sketches), otherwise they are redrawn per study (the estimand is the mean
    over sketches in general).

    Returns
    -------
    out : dict
        ``{"naive", "bootstrap", "mixed"}`` coverage rates, ``truth`` and ``n_studies``.
    """
    ss = np.random.SeedSequence(int(seed))
    fx_ss, data_ss, boot_ss = ss.spawn(3)
    effects = None
    if fixed_samples:
        effects = np.random.default_rng(fx_ss).standard_normal(samples) * sd_sample
    y, truth = simulate_cells(n_studies, participants=participants, samples=samples, mu=mu,
                              sd_participant=sd_participant, sd_sample=sd_sample,
                              sd_noise=sd_noise, sample_effects=effects,
                              seed=int(data_ss.generate_state(1)[0]))
    n = participants * samples
    flat = y.reshape(n_studies, n)
    m = flat.mean(1)
    hw = stats.t.ppf(0.5 + level / 2, n - 1) * flat.std(1, ddof=1) / math.sqrt(n)
    lo, hi = cluster_bootstrap_ci(y.sum(2), np.full((n_studies, participants), samples),
                                  n_boot=n_boot, level=level, seed=boot_ss)
    mixed = balanced_mixed_ci(y, level=level)
    return {
        "naive": float(np.mean(np.abs(m - truth) <= hw)),
        "bootstrap": float(np.mean((lo <= truth) & (truth <= hi))),
        "mixed": float(np.mean((mixed["lo"] <= truth) & (truth <= mixed["hi"]))),
        "truth": truth,
        "n_studies": int(n_studies),
    }
