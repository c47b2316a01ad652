"""Descriptive statistics with a seeded percentile-bootstrap CI of the mean."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Descriptives:
    """Summary of one sample (NaN-free); see :func:`describe`."""

    n: int
    mean: float
    sd: float
    median: float
    q1: float
    q3: float
    ci_low: float
    ci_high: float


def describe(
    values, *, rng: np.random.Generator, resamples: int = 2000, level: float = 0.95
) -> Descriptives:
    """n, mean, sd (n - 1), median, quartiles and a bootstrap CI of the mean.

    Quartiles use numpy's default ``linear`` interpolation, identical to R's
    ``quantile(type = 7)``. The CI is the percentile bootstrap: ``resamples`` means of
    samples of size n drawn with replacement by ``rng``, and their ``(1 - level) / 2`` and
    ``(1 + level) / 2`` quantiles (type 7).

    Parameters
    ----------
    values : array_like
        Observations; NaN values are ignored.
    rng : numpy.random.Generator
        Source of the bootstrap draws.
    resamples : int, default 2000
    level : float, default 0.95

    Returns
    -------
    Descriptives
        With ``n == 0`` every number is NaN; with ``n == 1`` sd and the CI are NaN.
    """
    x = np.asarray(values, dtype=float).ravel()
    x = x[~np.isnan(x)]
    n = int(x.size)
    nan = float("nan")
    if n == 0:
        return Descriptives(0, nan, nan, nan, nan, nan, nan, nan)
    q1, med, q3 = np.quantile(x, [0.25, 0.5, 0.75])
    sd = float(np.std(x, ddof=1)) if n > 1 else nan
    lo = hi = nan
    if n > 1:
        idx = rng.integers(0, n, size=(resamples, n))
        means = x[idx].mean(axis=1)
        lo, hi = np.quantile(means, [(1 - level) / 2, (1 + level) / 2])
    return Descriptives(n, float(x.mean()), sd, float(med), float(q1), float(q3), float(lo),
                        float(hi))
