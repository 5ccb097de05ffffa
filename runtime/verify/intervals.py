"""Exact (Clopper-Pearson) binomial intervals: how often a property fails, from k failures in n trials.

The interval at confidence C holds every p whose binomial test at level 1 - C does not reject k
(Clopper & Pearson 1934): its ends are Beta quantiles, `Beta(a/2; k, n - k + 1)` and
`Beta(1 - a/2; k + 1, n - k)` with a = 1 - C, and 0 or 1 where k is 0 or n. It covers the true p
with probability at least C for every p and n (it is conservative, never short), which is what a
safety claim needs: "fails in at most 3.3 % of trials, 95 % confidence".
"""

from __future__ import annotations

# The Beta quantile as scipy.special has it (scipy.stats.beta.ppf gives the same bits, and costs a
# second of import in every process that estimates: the CLI and each worker).
from scipy.special import betaincinv


def clopper_pearson(k: int, n: int, confidence: float) -> tuple[float, float]:
    """The exact two-sided interval of a binomial proportion; (0, 1) with no trials."""
    if not 0 < confidence < 1:
        raise ValueError(f"confidence must be in (0, 1), got {confidence}")
    if not 0 <= k <= n:
        raise ValueError(f"need 0 <= k <= n, got k = {k}, n = {n}")
    if n == 0:
        return 0.0, 1.0
    alpha = 1.0 - confidence
    lo = 0.0 if k == 0 else float(betaincinv(k, n - k + 1, alpha / 2))
    hi = 1.0 if k == n else float(betaincinv(k + 1, n - k, 1 - alpha / 2))
    return lo, hi
