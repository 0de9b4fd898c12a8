"""The paper's tests, from scipy: two-sided Mann-Whitney U, Holm's correction, Vargha-Delaney A12."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import stats


@dataclass
class Comparison:
    """A sample against the reference: Mann-Whitney U of the sample, its p-value, and A12."""

    u: float
    p: float
    a12: float


def describe(values) -> dict:
    """n, median and the 25th/75th percentiles (numpy's default linear interpolation)."""
    x = np.asarray(values, dtype=float)
    if x.size == 0:
        return {"n": 0, "median": np.nan, "q25": np.nan, "q75": np.nan}
    q25, median, q75 = np.percentile(x, [25, 50, 75])
    return {"n": int(x.size), "median": float(median), "q25": float(q25), "q75": float(q75)}


def compare(sample, reference) -> Comparison:
    """Two-sided Mann-Whitney U of ``sample`` against ``reference`` (scipy's default method).

    Vargha-Delaney A12 = U1 / (n1 * n2), with U1 scipy's statistic for ``sample``: the
    probability that a random run of ``sample`` beats a random reference run, ties counted
    half (0.5: no effect; > 0.5: ``sample`` is better).
    """
    x, y = np.asarray(sample, dtype=float), np.asarray(reference, dtype=float)
    if x.size == 0 or y.size == 0:
        return Comparison(np.nan, np.nan, np.nan)
    result = stats.mannwhitneyu(x, y, alternative="two-sided")
    return Comparison(float(result.statistic), float(result.pvalue), float(result.statistic) / (x.size * y.size))


def smallest_p(n1: int, n2: int) -> float:
    """The smallest p-value :func:`compare` can give for samples of ``n1`` and ``n2`` runs.

    It is the p of two samples that do not overlap at all, from the same scipy call as the
    real test (its exact distribution for small samples): with n = 2 per group it is 1/3,
    with 3 per group 0.1, so no result of such a design can be significant at 0.05. NaN
    without runs in either group.
    """
    if n1 < 1 or n2 < 1:
        return np.nan
    return float(stats.mannwhitneyu(np.arange(n1) + n2, np.arange(n2), alternative="two-sided").pvalue)


def holm(pvalues) -> np.ndarray:
    """Holm-Bonferroni adjusted p-values (NaN entries are left out and stay NaN).

    Written here because scipy has no Holm: ``scipy.stats.false_discovery_control`` offers
    only Benjamini-Hochberg/-Yekutieli (false discovery rate, not family-wise error), and
    statsmodels' ``multipletests`` is not a dependency. Holm: sort ascending, multiply the
    i-th smallest (0-based) by (m - i), keep the running maximum, cap at 1.
    """
    p = np.asarray(pvalues, dtype=float)
    out = np.full(p.shape, np.nan)
    ok = ~np.isnan(p)
    m = int(ok.sum())
    if m == 0:
        return out
    order = np.argsort(p[ok])
    adjusted = np.minimum(1.0, np.maximum.accumulate((m - np.arange(m)) * p[ok][order]))
    values = np.empty(m)
    values[order] = adjusted
    out[ok] = values
    return out


def spearman(x, y) -> tuple[float, float]:
    """Spearman's rank correlation and its p-value (NaN for fewer than 3 points)."""
    if len(x) < 3:
        return np.nan, np.nan
    result = stats.spearmanr(x, y)
    return float(result.statistic), float(result.pvalue)
