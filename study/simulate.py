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

pandas (the ``study`` extra) is needed by :func:`simulate_study` only.

References
----------
.. [1] TexSketch, §4 "Results and Comparison", Table 1 (tab:comparison) and
   Fig. 4 (fig:mean-rating-bars): the means and 95 % intervals simulated here.
"""

from __future__ import annotations

import copy
import math
from collections.abc import Sequence
from functools import lru_cache
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy import optimize, stats

from texsketch.constants import STUDY_PARTICIPANTS, STUDY_SAMPLES
from texsketch.errors import InputError
from texsketch.extras import require

from .analysis import balanced_mixed_ci, cluster_bootstrap_ci
from .reference import criterion_keys, load_reference

if TYPE_CHECKING:  # pandas is an optional extra: annotations only
    import pandas as pd

__all__ = [
    "expected_rating",
    "rating_sd",
    "like_paper_parameters",
    "simulate_study",
    "simulate_cells",
    "ci_coverage",
]

#: Default variance shares of the latent total: participant, sample, residual.
SHARES = (0.20, 0.06, 0.74)


#: Latent parameters per method, criterion: ``{"mu", "sd", "target_mean", "target_sd"}``.
Parameters = dict[str, dict[str, dict[str, float]]]


def _bin_probs(mu: ArrayLike, sd: ArrayLike) -> NDArray[np.float64]:
    m = np.asarray(mu, dtype=float)[..., None]
    s = np.asarray(sd, dtype=float)[..., None]
    edges = np.array([-np.inf, 1.5, 2.5, 3.5, 4.5, np.inf])
    cdf = stats.norm.cdf((edges - m) / s)
    return np.diff(cdf, axis=-1)  # P(rating = 1..5)


def expected_rating(mu: ArrayLike, sd: ArrayLike) -> NDArray[np.float64]:
    """Expected value of ``clip(round(N(mu, sd)), 1, 5)`` (exact).

    ``sum_k k P(rating = k)`` with the bin probabilities of the normal CDF at the
    rounding edges 1.5, 2.5, 3.5 and 4.5.

    Parameters
    ----------
    mu : array_like
        Latent mean(s).
    sd : array_like
        Latent standard deviation(s) (> 0), broadcast against ``mu``.

    Returns
    -------
    ndarray of float
        The expected rating, of the broadcast shape (0-d for scalars).

    Examples
    --------
    Symmetric about the scale's middle; the clipping pulls the tails in:

    >>> round(float(expected_rating(3.0, 1.0)), 6)
    3.0
    >>> float(expected_rating(9.0, 1e-9))
    5.0
    >>> expected_rating([2.0, 3.0], 1.0).round(4)
    array([2.073, 3.   ])
    """
    return (_bin_probs(mu, sd) * np.arange(1, 6)).sum(-1)


def rating_sd(mu: ArrayLike, sd: ArrayLike) -> NDArray[np.float64]:
    """Standard deviation of ``clip(round(N(mu, sd)), 1, 5)`` (exact).

    Parameters
    ----------
    mu : array_like
        Latent mean(s).
    sd : array_like
        Latent standard deviation(s) (> 0), broadcast against ``mu``.

    Returns
    -------
    ndarray of float
        The rating's standard deviation, of the broadcast shape (0-d for scalars).

    Examples
    --------
    Rounding adds about ``1/12`` to the variance; a latent value far above the scale
    always gives 5:

    >>> round(float(rating_sd(3.0, 1.0)), 4)
    1.0089
    >>> float(rating_sd(9.0, 1e-9))
    0.0
    """
    p = _bin_probs(mu, sd)
    k = np.arange(1, 6)
    m = (p * k).sum(-1)
    return np.sqrt(np.maximum((p * k**2).sum(-1) - m**2, 0.0))


def like_paper_parameters(*, participants: int = STUDY_PARTICIPANTS,
                          samples: int = STUDY_SAMPLES) -> Parameters:
    """Latent ``mu`` and ``sd`` per method and criterion matching the paper (Table 1).

    Per cell, ``mu`` and ``sd`` solve ``expected_rating(mu, sd) = Table 1's mean`` and
    ``rating_sd(mu, sd) = hw sqrt(n) / t_{0.975, n-1}``, the SD that the bar chart's
    mean CI half-width ``hw`` implies for ``n = participants * samples`` independent
    ratings [1]_.

    Parameters
    ----------
    participants : int, optional
        Participants of the paper's study.
    samples : int, optional
        Sketches of the paper's study.

    Returns
    -------
    params : dict
        ``{method: {criterion: {"mu", "sd", "target_mean", "target_sd"}}}`` (a fresh
        copy; the solution is computed once per design size).

    Raises
    ------
    RuntimeError
        If a cell has no solution (not for the paper's numbers).

    References
    ----------
    .. [1] TexSketch, §4 "Results and Comparison", Table 1 (tab:comparison) and
       Fig. 4 (fig:mean-rating-bars).

    Examples
    --------
    >>> p = like_paper_parameters()["Ours"]["sketch_fidelity"]
    >>> {k: round(v, 3) for k, v in p.items()}
    {'mu': 4.056, 'sd': 2.012, 'target_mean': 3.7, 'target_sd': 1.372}
    >>> round(float(expected_rating(p["mu"], p["sd"])), 6)
    3.7
    """
    return copy.deepcopy(_like_paper(int(participants), int(samples)))


@lru_cache(maxsize=4)
def _like_paper(participants: int, samples: int) -> Parameters:
    ref = load_reference()
    table = ref[ref["reference_source"]]["means"]
    bars = ref["bar_chart"]
    n = participants * samples
    tq = stats.t.ppf(0.975, n - 1)
    out: Parameters = {}
    for m, row in table.items():
        out[m] = {}
        for c, target in row.items():
            hw = (bars["plus"][m][c] + bars["minus"][m][c]) / 2
            target_sd = hw * math.sqrt(n) / tq

            def resid(v: Sequence[float], target: float = target,
                      target_sd: float = target_sd) -> list[float]:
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


def simulate_study(*, participants: int = STUDY_PARTICIPANTS, samples: int = STUDY_SAMPLES,
                   seed: int = 0, shares: Sequence[float] = SHARES,
                   inattentive: int = 0) -> pd.DataFrame:
    """A synthetic study shaped like the paper's (3 methods x 5 criteria, 1-5 ratings).

    Ratings of the module docstring's latent model with
    :func:`like_paper_parameters` (the paper's study [1]_ by default size).

    Parameters
    ----------
    participants : int, optional
        Attentive participants.
    samples : int, optional
        Sketches.
    seed : int, optional
        Seed of all draws.
    shares : (3,) sequence of float, optional
        Shares of the latent variance due to participant leniency, sample effect and
        noise (:data:`SHARES`); they must sum to 1.
    inattentive : int, optional
        Extra participants who answer at random and fail the attention checks.

    Returns
    -------
    df : pandas.DataFrame
        Tidy long ratings with the ``study export`` columns; ``source`` is
        ``"simulated"``. Expected cell means are Table 1's (for attentive raters).

    Raises
    ------
    InputError
        Fewer than 2 participants or samples, negative ``inattentive``, or invalid
        ``shares``.
    MissingDependency
        Without pandas.

    References
    ----------
    .. [1] TexSketch, §4 "Results and Comparison", Table 1 (tab:comparison).

    Examples
    --------
    >>> df = simulate_study(participants=2, samples=2, inattentive=1)
    >>> len(df), df["participant"].unique().tolist()  # 3 x 2 x 3 methods x 5 criteria
    (90, ['sim001', 'sim002', 'sim-x001'])
    >>> print(df.iloc[0][["participant", "sample", "method", "criterion", "rating"]].to_dict())
    {'participant': 'sim001', 'sample': 'sample01', 'method': 'ColorizeDiffusionXL', \
'criterion': 'color_consistency', 'rating': 3}
    >>> simulate_study(participants=1)
    Traceback (most recent call last):
    ...
    texsketch.errors.InputError: simulate: need >= 2 participants and >= 2 samples, inattentive >= 0
    """
    pd = require("pandas", purpose="the study simulation")
    participants, samples, inattentive = int(participants), int(samples), int(inattentive)
    if participants < 2 or samples < 2 or inattentive < 0:
        raise InputError("simulate: need >= 2 participants and >= 2 samples, inattentive >= 0")
    share = np.asarray(shares, dtype=float)
    if share.shape != (3,) or np.any(share < 0) or not math.isclose(share.sum(), 1):
        raise InputError(f"simulate: shares must be 3 non-negative numbers summing to 1: {share}")
    params = like_paper_parameters()
    methods = list(params)
    crits = list(criterion_keys())
    mu = np.array([[params[m][c]["mu"] for c in crits] for m in methods])  # (M, C)
    sd = np.array([[params[m][c]["sd"] for c in crits] for m in methods])
    sp, ss_, se = (np.sqrt(share[i]) * sd for i in range(3))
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


def simulate_cells(n_studies: int, *, participants: int, samples: int, mu: float,
                   sd_participant: float, sd_sample: float, sd_noise: float,
                   sample_effects: ArrayLike | None = None,
                   seed: int = 0) -> tuple[NDArray[np.float64], float]:
    """Many independent one-cell studies (participants x samples ratings each).

    Parameters
    ----------
    n_studies : int
        Number of studies.
    participants : int
        Participants per study.
    samples : int
        Sketches per study.
    mu : float
        Latent mean of the module docstring's model for one method x criterion cell.
    sd_participant : float
        SD of the participant leniency.
    sd_sample : float
        SD of the sample effect.
    sd_noise : float
        SD of the residual noise.
    sample_effects : (samples,) array_like, optional
        Fixed sample effects used by every study (the sketches are the same in every
        replication); by default they are drawn afresh per study from
        ``N(0, sd_sample)``.
    seed : int, optional
        Seed of all draws.

    Returns
    -------
    ratings : (n_studies, participants, samples) ndarray of float
        Ratings 1-5.
    truth : float
        The estimand: the expected rating over raters (and, with random sample
        effects, over sketches; with fixed ones, averaged over those sketches).

    Examples
    --------
    >>> y, truth = simulate_cells(3, participants=4, samples=2, mu=3.4, sd_participant=0.6,
    ...                           sd_sample=0.0, sd_noise=1.0)
    >>> y.shape, y[0].tolist(), round(truth, 4)
    ((3, 4, 2), [[1.0, 3.0], [2.0, 3.0], [3.0, 3.0], [4.0, 5.0]], 3.3668)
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


def ci_coverage(n_studies: int = 500, *, participants: int = STUDY_PARTICIPANTS,
                samples: int = STUDY_SAMPLES, mu: float = 3.4, sd_participant: float = 0.6,
                sd_sample: float = 0.0, sd_noise: float = 1.0, fixed_samples: bool = False,
                level: float = 0.95, n_boot: int = 1000, seed: int = 0) -> dict[str, float]:
    """Coverage of the naive, clustered-bootstrap and mixed intervals over simulated studies.

    Each of ``n_studies`` studies is one method x criterion cell of ``participants x
    samples`` ratings from :func:`simulate_cells`; with ``fixed_samples`` the sketch
    effects are drawn once and shared by every study (the estimand is the mean over
    those sketches), otherwise they are redrawn per study (the estimand is the mean
    over sketches in general). The intervals are :func:`study.analysis.t_interval`'s
    (vectorised), :func:`study.analysis.cluster_bootstrap_ci` and
    :func:`study.analysis.balanced_mixed_ci`.

    Parameters
    ----------
    n_studies : int, optional
        Number of simulated studies.
    participants : int, optional
        Participants per study.
    samples : int, optional
        Sketches per study.
    mu : float, optional
        Latent mean of the cell.
    sd_participant : float, optional
        SD of the participant leniency.
    sd_sample : float, optional
        SD of the sample effect.
    sd_noise : float, optional
        SD of the residual noise.
    fixed_samples : bool, optional
        Draw the sample effects once for all studies.
    level : float, optional
        Confidence level of the intervals.
    n_boot : int, optional
        Bootstrap replicates per study.
    seed : int, optional
        Seed of all draws.

    Returns
    -------
    out : dict
        ``{"naive", "bootstrap", "mixed"}`` coverage rates, ``truth`` and ``n_studies``.

    Examples
    --------
    With rater leniency the naive interval covers the true mean far less often than
    the nominal 95 % (``tests/study/test_study_coverage.py`` runs 1000 full-size
    studies):

    >>> out = ci_coverage(200, participants=10, samples=5, n_boot=200)
    >>> {k: round(v, 3) for k, v in out.items()}
    {'naive': 0.86, 'bootstrap': 0.96, 'mixed': 0.98, 'truth': 3.367, 'n_studies': 200}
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
