"""Exact null distribution of the Wilcoxon signed-rank statistic (R's ``psignrank``).

Under H0 with ``n`` non-zero, untied differences, ``V`` (the sum of the ranks of the positive
differences) has the distribution of the sum of a random subset of ``{1, ..., n}``; the number
of subsets with sum ``v`` is found by dynamic programming (adding one rank at a time). The
counts stay below ``2**53`` for ``n < 50`` (at most ``2**49``), so float64 holds them exactly.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

MAX_EXACT_N = 1074
"""Largest ``n`` for which float64 cumulative counts do not overflow (2**n finite)."""


@lru_cache(maxsize=128)
def signrank_counts(n: int) -> np.ndarray:
    """Number of subsets of ``{1..n}`` with each sum ``0..n(n+1)/2`` (read-only array)."""
    if n < 0 or n > MAX_EXACT_N:
        raise ValueError(f"n must be in 0..{MAX_EXACT_N}, got {n}")
    top = n * (n + 1) // 2
    c = np.zeros(top + 1)
    c[0] = 1.0
    for i in range(1, n + 1):
        # c_new[v] = c[v] + c[v - i]  (rank i absent or present)
        c[i : i * (i + 1) // 2 + 1] += c[: i * (i + 1) // 2 + 1 - i].copy()
    c.flags.writeable = False
    return c


@lru_cache(maxsize=128)
def signrank_cdf_counts(n: int) -> np.ndarray:
    """Cumulative counts: entry ``v`` = number of subsets with sum ``<= v``."""
    c = np.cumsum(signrank_counts(n))
    c.flags.writeable = False
    return c


def psignrank(q: float, n: int, lower_tail: bool = True) -> float:
    """``P(V <= q)`` (or ``P(V > q)`` with ``lower_tail=False``), as R's ``psignrank``."""
    top = n * (n + 1) // 2
    x = int(np.floor(q + 1e-7))
    total = 2.0**n
    cum = signrank_cdf_counts(n)
    if x < 0:
        lower = 0.0
    elif x >= top:
        lower = total
    else:
        lower = cum[x]
    return float(lower / total) if lower_tail else float((total - lower) / total)


def exact_two_sided_p(v: float, n: int) -> float:
    """Two-sided exact p of R's ``wilcox.test`` for statistic ``v`` and ``n`` differences.

    R: ``p <- if (V > n(n+1)/4) psignrank(V - 1, n, lower.tail = FALSE) else psignrank(V, n)``,
    then ``min(2 p, 1)``. The upper tail is taken as ``P(V' <= n(n+1)/2 - V)`` (symmetry), which
    is what R sums, so no cancellation occurs.
    """
    top = n * (n + 1) // 2
    cum = signrank_cdf_counts(n)
    total = 2.0**n
    # lower tail P(V' <= v), or the upper tail P(V' >= v) as P(V' <= top - v) by symmetry
    x = int(np.floor((top - v if v > n * (n + 1) / 4 else v) + 1e-7))
    p = 0.0 if x < 0 else (1.0 if x >= top else cum[x] / total)
    return float(min(2.0 * p, 1.0))
