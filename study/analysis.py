"""Analysis of rating data: screening, MOS with three 95 % intervals, method comparisons.

Input is tidy long data, one row per rating, with at least the columns
``participant, sample, method, criterion, rating`` (``study export`` and
``study simulate`` write it). The three intervals for a mean opinion score and
what each assumes:

``naive``
    The paper's convention: Student-t over all ratings of a method x criterion
    cell as if they were independent. Ignores that a participant's ratings are
    correlated (rater leniency) and that ratings of one sketch are correlated;
    too narrow when either varies.
``bootstrap``
    Expanded-percentile bootstrap clustered by participant (participants resampled
    with all their ratings). Valid for the mean over *these* sketches in the
    population of raters, whatever the within-participant correlation; treats the
    sketches as fixed.
``mixed``
    Linear mixed model ``rating ~ 1 + (1|participant) + (1|sample)`` fitted by
    REML (statsmodels ``MixedLM``, crossed variance components); Wald interval
    for the intercept with a Satterthwaite t reference. Treats participants and
    sketches as random samples: the interval is for the mean over raters *and*
    sketches like these, and is the widest. This is the default shown in the
    table and chart (``DEFAULT_CI``).

pandas and statsmodels (the ``study`` extra) are imported by the functions that use
them, so the interval functions on arrays (:func:`t_interval`,
:func:`cluster_bootstrap_ci`, :func:`balanced_mixed_ci`, :func:`rank_biserial`) and
``study --help`` work without them.

References
----------
.. [1] TexSketch, §4 "Results and Comparison", Table 1 (tab:comparison) and
   Fig. 4 (fig:mean-rating-bars): the mean opinion scores and their 95 % intervals
   this module recomputes from ratings.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Sequence
from itertools import combinations
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy import stats

from texsketch.errors import InputError
from texsketch.extras import require

from .reference import criterion_keys

if TYPE_CHECKING:  # pandas is an optional extra: annotations only
    import pandas as pd

__all__ = [
    "CI_METHODS",
    "DEFAULT_CI",
    "REQUIRED_COLUMNS",
    "load_responses",
    "check_responses",
    "t_interval",
    "cluster_bootstrap_ci",
    "balanced_mixed_ci",
    "mixedlm_ci",
    "screen_attention",
    "bt500_screen",
    "rank_biserial",
    "compare_methods",
    "mos_table",
    "analyze",
]

CI_METHODS = ("naive", "bootstrap", "mixed")
DEFAULT_CI = "mixed"
REQUIRED_COLUMNS = ("participant", "sample", "method", "criterion", "rating")
#: What reads as missing in the CSV's other (numeric) columns: pandas' default list.
_NA_VALUES = ["", "#N/A", "#N/A N/A", "#NA", "-1.#IND", "-1.#QNAN", "-NaN", "-nan", "1.#IND",
              "1.#QNAN", "<NA>", "N/A", "NA", "NULL", "NaN", "None", "n/a", "nan", "null"]
#: The start of the message when an optional extra (pandas, statsmodels) is missing.
_NEEDS = "the study analysis"
ASSUMPTIONS = {
    "naive": "Student-t over all ratings as if independent (the paper's convention); ignores "
    "participant and sketch correlation.",
    "bootstrap": "expanded-percentile bootstrap resampling participants (clustered); sketches "
    "fixed, any "
    "within-participant correlation allowed.",
    "mixed": "REML mixed model with participant and sketch variance components (crossed random "
    "intercepts, statsmodels MixedLM), Satterthwaite t; generalises over raters and sketches.",
}


def load_responses(path: Path | str) -> pd.DataFrame:
    """Read tidy long ratings from CSV and check them.

    Parameters
    ----------
    path : path-like
        A CSV with at least the columns of :data:`REQUIRED_COLUMNS`, one row per
        rating (``study export`` and ``study simulate`` write it).

    Returns
    -------
    df : pandas.DataFrame
        With ``participant, sample, method, criterion`` as strings and ``rating``
        as int; extra columns are kept.

    Raises
    ------
    InputError
        A missing or unreadable file, or ratings :func:`check_responses` refuses.

    Examples
    --------
    >>> import tempfile
    >>> from study.simulate import simulate_study
    >>> tmp = tempfile.TemporaryDirectory()
    >>> path = Path(tmp.name) / "responses.csv"
    >>> simulate_study(participants=2, samples=2).to_csv(path, index=False)
    >>> df = load_responses(path)
    >>> len(df), df["rating"].dtype.kind, sorted(set(df["method"]))
    (60, 'i', ['ColorizeDiffusionXL', 'Ours', 'SketchDeco'])
    >>> tmp.cleanup()
    """
    pd = require("pandas", purpose=_NEEDS)
    path = Path(path)
    if not path.is_file():
        raise InputError(f"responses: {path} not found")
    try:
        # ids are text: a participant "NA", "null" or "nan" is an id, not a missing value
        ids = REQUIRED_COLUMNS[:4]
        columns = pd.read_csv(path, nrows=0).columns
        df = pd.read_csv(path, dtype={c: str for c in ids}, keep_default_na=False,
                         na_values={c: _NA_VALUES for c in columns if c not in ids})
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as e:
        raise InputError(f"responses: {path} is not a readable CSV ({e})") from None
    return check_responses(df, what=str(path))


def check_responses(df: pd.DataFrame, *, what: str = "responses") -> pd.DataFrame:
    """Validate a ratings DataFrame (see :func:`load_responses`).

    Parameters
    ----------
    df : pandas.DataFrame
        Tidy ratings: the columns of :data:`REQUIRED_COLUMNS` (more are kept).
    what : str, optional
        Names the input in error messages.

    Returns
    -------
    pandas.DataFrame
        A copy with the id columns as strings and ``rating`` as int.

    Raises
    ------
    InputError
        A missing column, no rows, empty ids, a rating that is not an integer 1-5,
        or a participant who rated one sample, method and criterion twice.

    Examples
    --------
    >>> import pandas as pd
    >>> df = pd.DataFrame({"participant": ["p1", "p1"], "sample": ["cat", "cat"],
    ...                    "method": ["A", "B"], "criterion": ["artifact_level"] * 2,
    ...                    "rating": [4.0, 6]})
    >>> check_responses(df)
    Traceback (most recent call last):
    ...
    texsketch.errors.InputError: responses: rating must be an integer 1..5 (row 1)
    >>> check_responses(df.iloc[:1])["rating"].tolist()
    [4]
    """
    pd = require("pandas", purpose=_NEEDS)
    missing = [c for c in REQUIRED_COLUMNS if c not in df.columns]
    if missing:
        raise InputError(f"{what}: missing column(s) {', '.join(missing)}")
    if len(df) == 0:
        raise InputError(f"{what}: no ratings")
    df = df.copy()
    for c in REQUIRED_COLUMNS[:4]:
        if df[c].isna().any() or (df[c].astype(str) == "").any():
            raise InputError(f"{what}: empty values in column {c}")
        df[c] = df[c].astype(str)
    r = pd.to_numeric(df["rating"], errors="coerce")
    bad = r.isna() | (r != np.round(r)) | (r < 1) | (r > 5)
    if bad.any():
        raise InputError(f"{what}: rating must be an integer 1..5 (row {int(np.argmax(bad))})")
    df["rating"] = r.astype(int)
    if df.duplicated(["participant", "sample", "method", "criterion"]).any():
        raise InputError(f"{what}: a participant rated the same sample/method/criterion twice")
    return df


def t_interval(x: ArrayLike, *, level: float = 0.95) -> tuple[float, float, float]:
    """Mean and Student-t interval of ratings taken as independent.

    The ``naive`` interval: ``mean +- t_{(1 + level)/2, N-1} s / sqrt(N)``, the
    paper's convention [1]_ (its 95 % error bars of about +-0.10 are this interval
    over a cell's 600 ratings).

    Parameters
    ----------
    x : (N,) array_like
        Ratings, N >= 2.
    level : float, optional
        Confidence level.

    Returns
    -------
    mean : float
        The mean of ``x``.
    lo, hi : float
        The interval's bounds.

    Raises
    ------
    InputError
        Fewer than 2 ratings.

    References
    ----------
    .. [1] TexSketch, §4 "Results and Comparison", Fig. 4 (fig:mean-rating-bars).

    Examples
    --------
    Hand check: mean 3, ``s = 1.5811``, ``t_{0.975, 4} = 2.7764``, half-width
    ``2.7764 * 1.5811 / sqrt(5) = 1.9632``:

    >>> [round(v, 4) for v in t_interval([1, 2, 3, 4, 5])]
    [3.0, 1.0368, 4.9632]
    """
    x = np.asarray(x, dtype=float)
    if x.size < 2:
        raise InputError("t_interval: need at least 2 ratings")
    m = x.mean()
    hw = stats.t.ppf(0.5 + level / 2, x.size - 1) * x.std(ddof=1) / math.sqrt(x.size)
    return float(m), float(m - hw), float(m + hw)


def cluster_bootstrap_ci(sums: ArrayLike, counts: ArrayLike, *, n_boot: int = 2000,
                         level: float = 0.95, seed: int | np.random.SeedSequence = 0,
                         expand: bool = True,
                         chunk: int = 64) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Percentile bootstrap of a mean, resampling clusters (participants).

    Vectorised over leading axes: each row of ``sums`` is one data set whose
    clusters are resampled with replacement (multinomial weights, independent per
    row); the statistic is ``sum(w * sums) / sum(w * counts)``, the mean of all
    ratings in the resampled clusters.

    Parameters
    ----------
    sums : (..., C) array_like
        Per-cluster sum of ratings.
    counts : (..., C) array_like
        Per-cluster number of ratings (> 0), broadcast against ``sums``.
    n_boot : int, optional
        Bootstrap replicates.
    level : float, optional
        Confidence level.
    seed : int or numpy.random.SeedSequence, optional
        Seed of the resampling.
    expand : bool, optional
        Use Hesterberg's expanded percentile interval [2]_: the tail probability
        ``a = (1 - level) / 2`` is replaced by ``Phi(-sqrt(C / (C - 1)) t_{1-a, C-1})``,
        which corrects the plain percentile interval's known under-coverage with few
        clusters (narrowness bias of the bootstrap SD by ``sqrt((C-1)/C)`` and normal
        instead of t quantiles). With C = 40 this uses the 2.03 % and 97.97 % quantiles.
    chunk : int, optional
        Rows processed at once (memory ~ chunk * n_boot * C).

    Returns
    -------
    lo, hi : (...) ndarray of float
        The interval's bounds per data set (0-d arrays for one data set).

    References
    ----------
    .. [1] A. C. Davison, D. V. Hinkley, "Bootstrap Methods and Their Application",
       Cambridge University Press, 1997, §3.8 (resampling the top level of
       hierarchical data).
    .. [2] T. C. Hesterberg, "What teachers should know about the bootstrap:
       resampling in the undergraduate statistics curriculum", The American
       Statistician 69(4), 371-386, 2015.

    Examples
    --------
    Six participants with four ratings each (overall mean 74 / 24 = 3.083); the
    expanded interval is wider than the plain one, as it should be with six clusters:

    >>> sums, counts = [12, 15, 9, 14, 11, 13], [4] * 6
    >>> [round(float(v), 3) for v in cluster_bootstrap_ci(sums, counts, n_boot=1000)]
    [2.518, 3.565]
    >>> [round(float(v), 3)
    ...  for v in cluster_bootstrap_ci(sums, counts, n_boot=1000, expand=False)]
    [2.667, 3.458]
    """
    sums = np.asarray(sums, dtype=float)
    counts = np.broadcast_to(np.asarray(counts, dtype=float), sums.shape)
    lead, c = sums.shape[:-1], sums.shape[-1]
    s2 = sums.reshape(-1, c)
    n2 = counts.reshape(-1, c)
    rng = np.random.default_rng(seed)
    lo = np.empty(len(s2))
    hi = np.empty(len(s2))
    a = (1 - level) / 2
    if expand and c > 1:
        a = float(stats.norm.cdf(-math.sqrt(c / (c - 1)) * stats.t.ppf(1 - a, c - 1)))
    for i in range(0, len(s2), chunk):
        k = min(chunk, len(s2) - i)
        w = rng.multinomial(c, np.full(c, 1 / c), size=(k, n_boot)).astype(float)
        stat = np.einsum("kbc,kc->kb", w, s2[i : i + k]) / np.einsum("kbc,kc->kb", w, n2[i : i + k])
        q = np.quantile(stat, [a, 1 - a], axis=1)
        lo[i : i + k], hi[i : i + k] = q
    return lo.reshape(lead), hi.reshape(lead)


def _satterthwaite(vp: float, vs: float, ve: float, n_p: float, n_s: float, *,
                   level: float) -> tuple[float, float, float]:
    """Variance of the grand mean and its Satterthwaite t quantile (balanced crossed design).

    ``Var = vp/P + vs/S + ve/(P S)``; in mean-square terms ``P S Var`` is the linear
    combination ``MS_P + MS_S - MS_E`` (both components > 0), ``MS_S`` (vp = 0),
    ``MS_P`` (vs = 0) or the pooled ``MS_T`` (both 0), whose df follows.
    """
    ms_p, ms_s, ms_e = ve + n_s * vp, ve + n_p * vs, ve
    df_p, df_s, df_e = n_p - 1, n_s - 1, (n_p - 1) * (n_s - 1)
    if vp > 0 and vs > 0:
        num = ms_p + ms_s - ms_e
        den = ms_p**2 / df_p + ms_s**2 / df_s + ms_e**2 / df_e
        df = num**2 / den
    elif vs > 0:
        df = df_s
    elif vp > 0:
        df = df_p
    else:
        df = n_p * n_s - 1
    var = vp / n_p + vs / n_s + ve / (n_p * n_s)
    return var, float(df), float(stats.t.ppf(0.5 + level / 2, df))


def balanced_mixed_ci(y: ArrayLike, *, level: float = 0.95) -> dict[str, NDArray[np.float64]]:
    """Mixed-model interval for a balanced participants x samples table, in closed form.

    For a balanced crossed design with one rating per participant and sample, the
    REML estimates of ``rating ~ 1 + (1|participant) + (1|sample)`` are the ANOVA
    (expected-mean-square) estimates whenever those are positive; a negative one is
    set to 0 and the others re-estimated with its mean square pooled into the
    residual (the REML boundary solution). Agrees with :func:`mixedlm_ci` and is
    vectorised over leading axes, which makes coverage studies cheap.

    Parameters
    ----------
    y : (..., P, S) array_like
        Ratings, P >= 2 participants by S >= 2 samples.
    level : float, optional
        Confidence level.

    Returns
    -------
    out : dict of (...) ndarrays
        ``mean, lo, hi, se, df, var_participant, var_sample, var_residual``: the
        grand mean, its interval ``mean +- t_df se`` with ``se**2 = vp/P + vs/S +
        ve/(P S)`` and Satterthwaite's ``df`` [2]_, and the variance components.

    Raises
    ------
    InputError
        Fewer than 2 participants or 2 samples.

    References
    ----------
    .. [1] S. R. Searle, G. Casella, C. E. McCulloch, "Variance Components", Wiley,
       1992, §4 (balanced data: ANOVA and REML estimates).
    .. [2] F. E. Satterthwaite, "An approximate distribution of estimates of variance
       components", Biometrics Bulletin 2(6), 110-114, 1946.

    Examples
    --------
    Four participants by three sketches; the participant means are 11/3, 8/3, 13/3
    and 8/3, so most of the spread is rater leniency:

    >>> y = [[3, 4, 4], [2, 3, 3], [4, 5, 4], [3, 3, 2]]
    >>> out = balanced_mixed_ci(y)
    >>> {k: round(float(v), 4) for k, v in out.items()}  # doctest: +NORMALIZE_WHITESPACE
    {'mean': 3.3333, 'lo': 2.0529, 'hi': 4.6138, 'se': 0.441, 'df': 3.5963,
     'var_participant': 0.5833, 'var_sample': 0.0833, 'var_residual': 0.25}
    """
    y = np.asarray(y, dtype=float)
    n_p, n_s = y.shape[-2:]
    if n_p < 2 or n_s < 2:
        raise InputError("balanced_mixed_ci: need at least 2 participants and 2 samples")
    gm = y.mean(axis=(-2, -1))
    rp = y.mean(axis=-1)
    cs = y.mean(axis=-2)
    df_p, df_s, df_e = n_p - 1, n_s - 1, (n_p - 1) * (n_s - 1)
    ss_p = n_s * ((rp - gm[..., None]) ** 2).sum(-1)
    ss_s = n_p * ((cs - gm[..., None]) ** 2).sum(-1)
    res = y - rp[..., :, None] - cs[..., None, :] + gm[..., None, None]
    ss_e = (res**2).sum(axis=(-2, -1))
    ms_p, ms_s, ms_e = ss_p / df_p, ss_s / df_s, ss_e / df_e
    vp = (ms_p - ms_e) / n_s
    vs = (ms_s - ms_e) / n_p
    ve = ms_e.copy()
    # boundary cases: pool the zero component's sum of squares into the residual
    only_p = (vs <= 0) & (vp > 0)
    only_s = (vp <= 0) & (vs > 0)
    none = (vp <= 0) & (vs <= 0)
    ve_p = (ss_s + ss_e) / (df_s + df_e)
    ve_s = (ss_p + ss_e) / (df_p + df_e)
    ve_0 = (ss_p + ss_s + ss_e) / (n_p * n_s - 1)
    ve = np.where(only_p, ve_p, np.where(only_s, ve_s, np.where(none, ve_0, ve)))
    vp = np.where(only_p, (ms_p - ve_p) / n_s, np.where(only_s | none, 0.0, vp))
    vs = np.where(only_s, (ms_s - ve_s) / n_p, np.where(only_p | none, 0.0, vs))
    vp, vs = np.maximum(vp, 0.0), np.maximum(vs, 0.0)
    shape = gm.shape
    var, df, tq = (np.empty(shape) for _ in range(3))
    for idx in np.ndindex(shape):
        var[idx], df[idx], tq[idx] = _satterthwaite(
            float(vp[idx]), float(vs[idx]), float(ve[idx]), n_p, n_s, level=level
        )
    se = np.sqrt(var)
    return {
        "mean": gm, "lo": gm - tq * se, "hi": gm + tq * se, "se": se, "df": df,
        "var_participant": vp, "var_sample": vs, "var_residual": ve,
    }


def mixedlm_ci(df: pd.DataFrame, *, level: float = 0.95) -> dict[str, Any]:
    """Mixed-model MOS interval for one method x criterion cell with statsmodels MixedLM.

    Fits ``rating ~ 1`` with crossed variance components for participant and
    sample (one all-encompassing group, ``vc_formula``) by REML, optimised with
    Powell's method (then Nelder-Mead): the default gradient optimisers stop early
    on this model and return visibly wrong variance components. The interval is
    ``mean +- t_df se`` with Satterthwaite's ``df`` [1]_.

    Parameters
    ----------
    df : pandas.DataFrame
        The cell's ratings (columns ``participant, sample, rating``).
    level : float, optional
        Confidence level.

    Returns
    -------
    out : dict
        ``mean, lo, hi, se, df, var_participant, var_sample, var_residual,
        converged, warnings`` (statsmodels' warnings, recorded not raised).

    Raises
    ------
    InputError
        Fewer than 2 participants or 2 samples in the cell.
    MissingDependency
        Without statsmodels (the ``study`` extra).

    See Also
    --------
    balanced_mixed_ci : The same estimate in closed form for balanced tables.

    References
    ----------
    .. [1] F. E. Satterthwaite, "An approximate distribution of estimates of variance
       components", Biometrics Bulletin 2(6), 110-114, 1946.

    Examples
    --------
    The table of :func:`balanced_mixed_ci`'s example gives the same interval:

    >>> import pandas as pd
    >>> y = [[3, 4, 4], [2, 3, 3], [4, 5, 4], [3, 3, 2]]
    >>> cell = pd.DataFrame([{"participant": f"p{i}", "sample": f"s{j}", "rating": r}
    ...                      for i, row in enumerate(y) for j, r in enumerate(row)])
    >>> out = mixedlm_ci(cell)
    >>> [round(float(out[k]), 4) for k in ("mean", "lo", "hi", "df")], out["converged"]
    ([3.3333, 2.0529, 4.6138, 3.5963], True)
    """
    smf = require("statsmodels.formula.api", purpose=_NEEDS)
    d = df[["participant", "sample", "rating"]].copy()
    d["rating"] = d["rating"].astype(float)
    d["_g"] = 1
    n_p, n_s = d["participant"].nunique(), d["sample"].nunique()
    if n_p < 2 or n_s < 2:
        raise InputError("mixed model: need at least 2 participants and 2 samples per cell")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        model = smf.mixedlm(
            "rating ~ 1", d, groups="_g", re_formula="0",
            vc_formula={"participant": "0 + C(participant)", "sample": "0 + C(sample)"},
        )
        # statsmodels' default gradient optimisers (bfgs, lbfgs, cg) often stop short on
        # crossed variance components; Powell's derivative-free search converges here
        fit = model.fit(reml=True, method=["powell", "nm"])
    names = list(model.exog_vc.names)
    vc = dict(zip(names, np.asarray(fit.vcomp, dtype=float), strict=True))
    vp, vs, ve = max(vc["participant"], 0.0), max(vc["sample"], 0.0), float(fit.scale)
    tiny = 1e-6 * ve
    vp, vs = (vp if vp > tiny else 0.0), (vs if vs > tiny else 0.0)
    # per-participant / per-sample counts (harmonic mean if unbalanced)
    n_pp = len(d) / n_p  # ratings per participant
    n_ss = len(d) / n_s
    _, dof, tq = _satterthwaite(vp, vs, ve, n_ss, n_pp, level=level)
    mean = float(fit.fe_params.iloc[0])
    se = float(fit.bse_fe.iloc[0])
    return {
        "mean": mean, "lo": mean - tq * se, "hi": mean + tq * se, "se": se, "df": dof,
        "var_participant": vp, "var_sample": vs, "var_residual": ve,
        "converged": bool(fit.converged),
        "warnings": sorted({f"{w.category.__name__}: {w.message}" for w in caught}),
    }


def screen_attention(df: pd.DataFrame) -> tuple[pd.DataFrame, dict[str, Any]]:
    """Drop participants who failed an attention check (column ``attention_ok``).

    Parameters
    ----------
    df : pandas.DataFrame
        Tidy ratings; without an ``attention_ok`` column nobody is dropped.

    Returns
    -------
    kept : pandas.DataFrame
        The ratings of the participants whose every ``attention_ok`` is 1.
    report : dict
        ``available`` (whether there was attention data), ``participants``,
        ``failed`` and ``failed_ids``.

    Examples
    --------
    >>> from study.simulate import simulate_study
    >>> kept, report = screen_attention(simulate_study(participants=3, samples=2,
    ...                                                inattentive=1))
    >>> report
    {'available': True, 'participants': 4, 'failed': 1, 'failed_ids': ['sim-x001']}
    >>> sorted(set(kept["participant"]))
    ['sim001', 'sim002', 'sim003']
    """
    parts = df["participant"].unique()
    if "attention_ok" not in df.columns:
        return df, {"available": False, "participants": int(len(parts)), "failed": 0,
                    "failed_ids": []}
    ok = df.groupby("participant", sort=False)["attention_ok"].min()
    failed = sorted(ok.index[ok.astype(float) < 1].tolist())
    kept = df[~df["participant"].isin(failed)]
    return kept, {"available": True, "participants": int(len(parts)), "failed": len(failed),
                  "failed_ids": failed}


def bt500_screen(df: pd.DataFrame) -> dict[str, Any]:
    """Observer screening of ITU-R BT.500 (Annex 2, §2.3.1), one presentation per rating.

    Presentations are the (sample, method, criterion) triples. For each, the mean,
    the standard deviation ``S`` (N - 1) and the kurtosis ``beta2 = m4 / m2**2`` of
    the observers' scores are computed; the score distribution counts as normal if
    ``2 <= beta2 <= 4`` and the limits are then ``mean +- 2 S``, otherwise
    ``mean +- sqrt(20) S``. For each observer ``P`` counts scores at or above the
    upper limit and ``Q`` at or below the lower one; an observer is rejected when
    ``(P + Q) / N > 0.05`` and ``|P - Q| / (P + Q) < 0.3`` (N = presentations the
    observer scored). Presentations with zero spread count no outliers.

    Parameters
    ----------
    df : pandas.DataFrame
        Tidy ratings (see :func:`load_responses`).

    Returns
    -------
    out : dict
        ``observers`` (list of ``{participant, P, Q, N, ratio, asymmetry, rejected}``),
        ``rejected`` (ids), ``presentations`` and ``normal_presentations`` (those
        judged normal, with the ``2 S`` limits).

    References
    ----------
    .. [1] Recommendation ITU-R BT.500-13, "Methodology for the subjective assessment
       of the quality of television pictures", ITU, 2012, Annex 2, §2.3.1.

    Examples
    --------
    Nineteen consistent observers and one who alternates between the scale's ends,
    over four presentations: only the erratic one is rejected (P = Q = 2 of N = 4).

    >>> import pandas as pd
    >>> pattern = [2] * 5 + [3] * 9 + [4] * 5
    >>> rows = [(f"o{i:02d}", f"s{j}", pattern[(i + j) % 19]) for i in range(19)
    ...         for j in range(4)]
    >>> rows += [("erratic", f"s{j}", (1, 5)[j % 2]) for j in range(4)]
    >>> df = pd.DataFrame(rows, columns=["participant", "sample", "rating"])
    >>> out = bt500_screen(df.assign(method="A", criterion="artifact_level"))
    >>> out["rejected"], out["observers"][0]
    (['erratic'], {'participant': 'erratic', 'P': 2, 'Q': 2, 'N': 4, 'ratio': 1.0, \
'asymmetry': 0.0, 'rejected': True})
    """
    wide = df.pivot_table(index="participant", columns=["sample", "method", "criterion"],
                          values="rating", aggfunc="first", sort=True)
    u = wide.to_numpy(dtype=float)  # observers x presentations, NaN = not scored
    n = np.sum(~np.isnan(u), axis=0)
    mean = np.nanmean(u, axis=0)
    dev = u - mean
    m2 = np.nansum(dev**2, axis=0) / n
    m4 = np.nansum(dev**4, axis=0) / n
    with np.errstate(invalid="ignore", divide="ignore"):
        beta2 = np.where(m2 > 0, m4 / m2**2, np.nan)
        s = np.sqrt(np.nansum(dev**2, axis=0) / np.maximum(n - 1, 1))
    k = np.where((beta2 >= 2) & (beta2 <= 4), 2.0, math.sqrt(20))
    spread = s > 0
    with np.errstate(invalid="ignore"):
        p_hit = (u >= mean + k * s) & spread
        q_hit = (u <= mean - k * s) & spread
    P = p_hit.sum(axis=1)
    Q = q_hit.sum(axis=1)
    N = np.sum(~np.isnan(u), axis=1)
    obs, rejected = [], []
    for pid, p, q, nn in zip(wide.index, P, Q, N, strict=True):
        ratio = (p + q) / nn if nn else 0.0
        asym = abs(p - q) / (p + q) if p + q else 0.0
        rej = bool(ratio > 0.05 and p + q > 0 and asym < 0.3)
        obs.append({"participant": str(pid), "P": int(p), "Q": int(q), "N": int(nn),
                    "ratio": float(ratio), "asymmetry": float(asym), "rejected": rej})
        if rej:
            rejected.append(str(pid))
    return {"observers": obs, "rejected": rejected, "presentations": int(u.shape[1]),
            "normal_presentations": int(np.sum(k == 2.0))}


def rank_biserial(x: ArrayLike, y: ArrayLike) -> float:
    """Matched-pairs rank-biserial correlation of ``x - y`` (zero differences dropped).

    ``r = (R+ - R-) / (R+ + R-)`` with R+/R- the rank sums of the positive and
    negative differences (ranks of ``|d|``, ties averaged): Kerby's simple difference
    formula [1]_, the effect size of the Wilcoxon signed-rank test.

    Parameters
    ----------
    x, y : (N,) array_like
        Paired scores (e.g. per-participant means of two methods).

    Returns
    -------
    float
        ``r`` in [-1, 1], positive when ``x`` tends to exceed ``y``; 0 when every
        difference is 0.

    References
    ----------
    .. [1] D. S. Kerby, "The simple difference formula: an approach to teaching
       nonparametric correlation", Comprehensive Psychology 3, 11.IT.3.1, 2014.

    Examples
    --------
    ``d = 1, 2, -3, 4, 5``: ranks 1, 2, 3, 4, 5, so ``R+ = 12``, ``R- = 3`` and
    ``r = (12 - 3) / 15``:

    >>> rank_biserial([2, 3, 1, 5, 6], [1, 1, 4, 1, 1])
    0.6
    >>> rank_biserial([3, 3], [3, 3])
    0.0
    """
    d = np.asarray(x, dtype=float) - np.asarray(y, dtype=float)
    d = d[d != 0]
    if d.size == 0:
        return 0.0
    r = stats.rankdata(np.abs(d))
    rp, rm = r[d > 0].sum(), r[d < 0].sum()
    return float((rp - rm) / (rp + rm))


def _wilcoxon_method(d: ArrayLike) -> str:
    """``"exact"`` for n <= 50 differences without zeros or ties, else ``"approx"``.

    The normal approximation (with tie correction) is what the exact null cannot
    handle; scipy's ``"auto"`` would fall back to a permutation test, which costs
    seconds per call.
    """
    d = np.asarray(d, dtype=float)
    a = np.abs(d[d != 0])
    if d.size <= 50 and a.size == d.size and np.unique(a).size == a.size:
        return "exact"
    return "approx"


def compare_methods(df: pd.DataFrame, methods: Sequence[str], *,
                    criteria: Sequence[str] | None = None) -> dict[str, dict[str, Any]]:
    """Friedman test with Kendall's W, pairwise Wilcoxon signed-rank with Holm correction.

    All on per-participant means (each participant's mean over samples), per
    criterion: Friedman's test [1]_ with Kendall's ``W = chi2 / (n (k - 1))`` [2]_; the
    Wilcoxon [3]_ p value is exact for up to 50 pairs without zero or tied differences
    and otherwise the tie-corrected normal approximation; Holm's step-down correction
    [4]_
    (``multipletests(method="holm")``) over the method pairs of one criterion; the
    effect size is :func:`rank_biserial`.

    Parameters
    ----------
    df : pandas.DataFrame
        Tidy ratings (see :func:`load_responses`).
    methods : sequence of str
        The methods to compare (Friedman needs three or more).
    criteria : sequence of str, optional
        The criteria (default: those of the paper present in ``df``, in its order).

    Returns
    -------
    out : dict
        ``{criterion: {"friedman": {statistic, p, kendall_w, n, k} | None,
        "pairwise": [{a, b, n, statistic, p, p_holm, reject, rank_biserial,
        mean_difference}]}}``.

    Raises
    ------
    MissingDependency
        Without statsmodels (the ``study`` extra).

    References
    ----------
    .. [1] M. Friedman, "The use of ranks to avoid the assumption of normality implicit
       in the analysis of variance", Journal of the American Statistical Association
       32(200), 675-701, 1937.
    .. [2] M. G. Kendall, B. Babington Smith, "The problem of m rankings", The Annals
       of Mathematical Statistics 10(3), 275-287, 1939.
    .. [3] F. Wilcoxon, "Individual comparisons by ranking methods", Biometrics
       Bulletin 1(6), 80-83, 1945.
    .. [4] S. Holm, "A simple sequentially rejective multiple test procedure",
       Scandinavian Journal of Statistics 6(2), 65-70, 1979.

    Examples
    --------
    >>> from study.simulate import simulate_study
    >>> df = simulate_study(participants=6, samples=4, seed=1)
    >>> res = compare_methods(df, ["Ours", "SketchDeco", "ColorizeDiffusionXL"],
    ...                       criteria=["sketch_fidelity"])["sketch_fidelity"]
    >>> f = res["friedman"]
    >>> round(f["statistic"], 3), round(f["p"], 3), round(f["kendall_w"], 3)
    (4.105, 0.128, 0.342)
    >>> [(p["a"], p["b"], round(p["p_holm"], 3), round(p["rank_biserial"], 2))
    ...  for p in res["pairwise"]]  # doctest: +NORMALIZE_WHITESPACE
    [('Ours', 'SketchDeco', 0.204, 1.0), ('Ours', 'ColorizeDiffusionXL', 0.496, 0.33),
     ('SketchDeco', 'ColorizeDiffusionXL', 0.258, -0.73)]
    """
    multitest = require("statsmodels.stats.multitest", purpose=_NEEDS)
    criteria = list(criteria or [c for c in criterion_keys() if c in set(df["criterion"])])
    out: dict[str, dict[str, Any]] = {}
    for crit in criteria:
        cell = df[df["criterion"] == crit]
        pm = cell.pivot_table(index="participant", columns="method", values="rating",
                              aggfunc="mean")[list(methods)].dropna()
        n, k = pm.shape
        friedman = None
        if k >= 3 and n >= 2:
            chi2, p = stats.friedmanchisquare(*[pm[m].to_numpy() for m in methods])
            friedman = {"statistic": float(chi2), "p": float(p),
                        "kendall_w": float(chi2 / (n * (k - 1))), "n": int(n), "k": int(k)}
        pairwise: list[dict[str, Any]] = []
        res = {"friedman": friedman, "pairwise": pairwise}
        pairs = list(combinations(methods, 2))
        raw: list[tuple[float | None, float]] = []
        for a, b in pairs:
            x, y = pm[a].to_numpy(), pm[b].to_numpy()
            if np.all(x == y):
                raw.append((None, 1.0))  # no differences at all: nothing to test
            else:
                w = stats.wilcoxon(x, y, method=_wilcoxon_method(x - y))
                raw.append((float(w.statistic), float(w.pvalue)))
        reject: list[bool] = []
        p_holm: list[float] = []
        if raw:  # one method: no pairs (this raised UnboundLocalError)
            reject, p_holm, _, _ = multitest.multipletests([p for _, p in raw], alpha=0.05,
                                                           method="holm")
        for (a, b), (st, p), ph, rj in zip(pairs, raw, p_holm, reject, strict=True):
            pairwise.append({
                "a": a, "b": b, "n": int(n), "statistic": st, "p": p, "p_holm": float(ph),
                "reject": bool(rj), "rank_biserial": rank_biserial(pm[a], pm[b]),
                "mean_difference": float((pm[a] - pm[b]).mean()),
            })
        out[crit] = res
    return out


def mos_table(df: pd.DataFrame, methods: Sequence[str], *,
              criteria: Sequence[str] | None = None, level: float = 0.95, n_boot: int = 2000,
              seed: int = 0) -> list[dict[str, Any]]:
    """MOS per method x criterion with the naive, clustered-bootstrap and mixed intervals.

    The numbers of the paper's Table 1 and Fig. 4 [1]_, each with the three intervals
    of the module docstring (:func:`t_interval`, :func:`cluster_bootstrap_ci`,
    :func:`mixedlm_ci`).

    Parameters
    ----------
    df : pandas.DataFrame
        Tidy ratings (see :func:`load_responses`), already screened.
    methods : sequence of str
        The methods, in the table's row order.
    criteria : sequence of str, optional
        The criteria (default: those of the paper present in ``df``, in its order).
    level : float, optional
        Confidence level of all three intervals.
    n_boot : int, optional
        Bootstrap replicates.
    seed : int, optional
        Seed of the bootstrap (one independent stream per cell).

    Returns
    -------
    rows : list of dict
        One per cell: ``method, criterion, mean, sd, n, participants, samples`` and
        ``ci = {"naive": {lo, hi}, "bootstrap": {lo, hi, n_boot}, "mixed": {lo, hi, se,
        df, var_participant, var_sample, var_residual, converged, warnings}}``; where
        the mixed model cannot be fitted (a singular fit on a small pilot) ``mixed`` is
        the bootstrap interval with ``fallback: "bootstrap"`` and a ``reason``, and one
        warning says so.

    Raises
    ------
    InputError
        A cell with fewer than 2 ratings.

    References
    ----------
    .. [1] TexSketch, §4 "Results and Comparison", Table 1 (tab:comparison) and
       Fig. 4 (fig:mean-rating-bars).

    Examples
    --------
    Six participants by four sketches: the naive interval is the narrowest, the
    mixed one (raters and sketches random) the widest.

    >>> from study.simulate import simulate_study
    >>> df = simulate_study(participants=6, samples=4, seed=1)
    >>> (row,) = mos_table(df, ["Ours"], criteria=["sketch_fidelity"], n_boot=500)
    >>> round(row["mean"], 3), row["n"], row["participants"], row["samples"]
    (3.833, 24, 6, 4)
    >>> {k: [round(ci["lo"], 3), round(ci["hi"], 3)] for k, ci in row["ci"].items()}
    {'naive': [3.241, 4.426], 'bootstrap': [2.467, 4.741], 'mixed': [2.552, 5.115]}
    """
    criteria = list(criteria or [c for c in criterion_keys() if c in set(df["criterion"])])
    seeds = np.random.SeedSequence(int(seed)).spawn(len(methods) * len(criteria))
    rows = []
    fell: list[str] = []
    for i, (m, crit) in enumerate((m, c) for m in methods for c in criteria):
        cell = df[(df["method"] == m) & (df["criterion"] == crit)]
        if len(cell) < 2:
            raise InputError(f"responses: fewer than 2 ratings for {m} / {crit}")
        x = cell["rating"].to_numpy(dtype=float)
        mean, nlo, nhi = t_interval(x, level=level)
        g = cell.groupby("participant")["rating"].agg(["sum", "count"])
        blo, bhi = cluster_bootstrap_ci(g["sum"].to_numpy(), g["count"].to_numpy(),
                                        n_boot=n_boot, level=level, seed=seeds[i])
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("error", RuntimeWarning)  # e.g. sqrt of a negative SE²
                mixed = mixedlm_ci(cell, level=level)
        except (np.linalg.LinAlgError, InputError, ValueError, RuntimeWarning) as e:
            # a small pilot (3 participants, 2 sketches) can make the REML fit singular
            mixed = {"lo": float(blo), "hi": float(bhi), "fallback": "bootstrap",
                     "reason": " ".join(str(e).split())[:120] or type(e).__name__}
            fell.append(f"{m} / {crit}")
        rows.append({
            "method": m, "criterion": crit, "mean": mean, "sd": float(x.std(ddof=1)),
            "n": int(x.size), "participants": int(cell["participant"].nunique()),
            "samples": int(cell["sample"].nunique()),
            "ci": {
                "naive": {"lo": nlo, "hi": nhi},
                "bootstrap": {"lo": float(blo), "hi": float(bhi), "n_boot": int(n_boot)},
                "mixed": {k: v for k, v in mixed.items() if k != "mean"},
            },
        })
    if fell:
        warnings.warn(f"mixed model: cannot be fitted for {len(fell)} of {len(rows)} cells "
                      f"(e.g. {fell[0]}; too few participants or sketches); their 'mixed' "
                      "interval is the clustered bootstrap's", stacklevel=2)
    return rows


def analyze(df: pd.DataFrame, *, methods: Sequence[str] | None = None, level: float = 0.95,
            n_boot: int = 2000, seed: int = 0, screen_observers: bool = False,
            default_ci: str = DEFAULT_CI) -> dict[str, Any]:
    """The whole analysis of a ratings table; returns every number as a JSON-able dict.

    Checks the ratings, drops participants who failed an attention check, screens
    observers (:func:`bt500_screen`), and computes :func:`mos_table` and
    :func:`compare_methods`: what ``study analyze`` reports, for the paper's Table 1
    and Fig. 4 [1]_.

    Parameters
    ----------
    df : pandas.DataFrame
        Tidy ratings (see :func:`load_responses`).
    methods : sequence of str, optional
        Report order of the methods (default: order of first appearance).
    level : float, optional
        Confidence level.
    n_boot : int, optional
        Bootstrap replicates.
    seed : int, optional
        Seed of the bootstrap.
    screen_observers : bool, optional
        Drop the observers that ITU-R BT.500 screening rejects (otherwise they are
        only reported).
    default_ci : {"naive", "bootstrap", "mixed"}, optional
        The interval the table and chart show (:data:`DEFAULT_CI`).

    Returns
    -------
    results : dict
        ``simulated, level, methods, criteria, default_ci, ci_assumptions,
        participants_in, participants_analysed, samples, ratings, attention``
        (:func:`screen_attention`'s report), ``bt500`` (:func:`bt500_screen`'s, with
        ``applied``), ``mos`` (:func:`mos_table`) and ``comparisons``
        (:func:`compare_methods`); :func:`study.report.write_report` writes them.

    Raises
    ------
    InputError
        Invalid ratings or options, unknown methods or criteria, or no participant
        left after the attention checks.

    References
    ----------
    .. [1] TexSketch, §4 "Results and Comparison", Table 1 (tab:comparison) and
       Fig. 4 (fig:mean-rating-bars).

    Examples
    --------
    >>> from study.simulate import simulate_study
    >>> df = simulate_study(participants=6, samples=4, seed=1)
    >>> res = analyze(df[df["criterion"] == "sketch_fidelity"], methods=["Ours", "SketchDeco"],
    ...               n_boot=500)
    >>> res["simulated"], res["participants_analysed"], res["ratings"], res["bt500"]["rejected"]
    (True, 6, 48, [])
    >>> [(r["method"], round(r["mean"], 3), round(r["ci"]["mixed"]["lo"], 3))
    ...  for r in res["mos"]]
    [('Ours', 3.833, 2.552), ('SketchDeco', 3.125, 2.251)]
    >>> round(res["comparisons"]["sketch_fidelity"]["pairwise"][0]["p_holm"], 4)
    0.0679
    """
    if default_ci not in CI_METHODS:
        raise InputError(f"--ci: expected one of {', '.join(CI_METHODS)}, got {default_ci!r}")
    if not 0 < level < 1:
        raise InputError(f"--level: expected a number in (0, 1), got {level}")
    df = check_responses(df)
    present = list(dict.fromkeys(df["method"]))
    if methods is None:
        methods = present
    else:
        methods = list(methods)
        unknown = sorted(set(methods) - set(present))
        if unknown:
            raise InputError(f"--methods: no ratings for {', '.join(unknown)}")
    unknown_c = sorted(set(df["criterion"]) - set(criterion_keys()))
    if unknown_c:
        raise InputError(f"responses: unknown criterion {unknown_c[0]!r}")
    simulated = bool("source" in df.columns and (df["source"] == "simulated").any())
    kept, attention = screen_attention(df)
    if kept.empty:
        raise InputError("responses: every participant failed an attention check")
    bt500 = bt500_screen(kept)
    if screen_observers and bt500["rejected"]:
        kept = kept[~kept["participant"].isin(bt500["rejected"])]
    kept = kept[kept["method"].isin(methods)]
    criteria = [c for c in criterion_keys() if c in set(kept["criterion"])]
    return {
        "simulated": simulated,
        "level": level,
        "methods": methods,
        "criteria": criteria,
        "default_ci": default_ci,
        "ci_assumptions": ASSUMPTIONS,
        "participants_in": int(df["participant"].nunique()),
        "participants_analysed": int(kept["participant"].nunique()),
        "samples": int(kept["sample"].nunique()),
        "ratings": int(len(kept)),
        "attention": attention,
        "bt500": {**bt500, "applied": bool(screen_observers)},
        "mos": mos_table(kept, methods, criteria=criteria, level=level, n_boot=n_boot, seed=seed),
        "comparisons": compare_methods(kept, methods, criteria=criteria),
    }
