"""Effect sizes: Wilcoxon r, matched-pairs rank-biserial correlation, Kendall's W."""

from __future__ import annotations

import math


def wilcoxon_r(z: float, n: int) -> float:
    """``r = z / sqrt(n)`` with ``n`` the number of non-zero differences (Rosenthal's r)."""
    return z / math.sqrt(n) if n > 0 and math.isfinite(z) else math.nan


def rank_biserial(v: float, n: int) -> float:
    """Matched-pairs rank-biserial correlation ``(T+ - T-) / (T+ + T-)`` (Kerby 2014).

    ``T+ = v`` is the sum of positive ranks and ``T+ + T- = n (n + 1) / 2``; in ``[-1, 1]``,
    positive when the first sample tends to exceed the second.
    """
    if n <= 0:
        return math.nan
    total = n * (n + 1) / 2.0
    return (2.0 * v - total) / total


def kendall_w(chi2: float, n: int, k: int) -> float:
    """Kendall's W from the (tie-corrected) Friedman statistic: ``chi2 / (n (k - 1))``."""
    if n <= 0 or k < 2 or not math.isfinite(chi2):
        return math.nan
    return chi2 / (n * (k - 1))
