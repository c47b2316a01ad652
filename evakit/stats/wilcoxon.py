"""Wilcoxon signed-rank test for paired samples, reproducing R 4.2's ``wilcox.test``.

See ``docs/statistics.md`` for the rules; in short, with ``d = x - y``:

* pairs with a missing value are dropped, then zero differences are dropped;
* ``V`` = sum of the ranks of ``|d|`` (average ranks for ties) over positive ``d``;
* ``p_method="r"`` (default): exact p (R's ``psignrank``) when ``n < 50`` and there are no ties
  and no zeros; otherwise the normal approximation with tie correction and continuity
  correction, exactly R's ``wilcox.test(x, y, paired = TRUE)``;
* ``p_method="spss"``: the normal approximation with tie correction, no continuity correction;
* ``p_method="scipy"``: ``scipy.stats.wilcoxon(x, y)`` with its defaults.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np

from evakit.errors import AnalysisError
from evakit.stats.ranks import average_ranks, tie_term
from evakit.stats.signrank import exact_two_sided_p

WILCOXON_METHODS = ("r", "scipy", "spss")
EXACT_MAX_N = 49
"""R uses the exact distribution when ``n < 50`` (n = non-zero differences)."""


@dataclass(frozen=True)
class WilcoxonResult:
    """Result of :func:`wilcoxon_signed_rank`.

    Attributes
    ----------
    statistic : float
        R's ``V``: the sum of the ranks of the positive differences ``x - y``.
    z : float
        Standardised statistic, signed (positive when ``x`` tends to exceed ``y``): the
        normal-approximation z of the method (R: tie- and continuity-corrected; SPSS and
        SciPy: tie-corrected, no continuity correction), also when ``p`` is exact.
    p : float
        Two-sided p-value.
    n : int
        Number of non-zero differences (the ``n`` of the test).
    n_zero : int
        Number of zero differences dropped.
    effect_size_r : float
        ``z / sqrt(n)``.
    rank_biserial : float
        Matched-pairs rank-biserial correlation ``(T+ - T-) / (T+ + T-)``.
    exact : bool
        True when ``p`` comes from the exact null distribution.
    method : str
        How ``p`` was computed, in words.
    """

    statistic: float
    z: float
    p: float
    n: int
    n_zero: int
    effect_size_r: float
    rank_biserial: float
    exact: bool
    method: str


def wilcoxon_signed_rank(x, y, method: str = "r") -> WilcoxonResult:
    """Two-sided Wilcoxon signed-rank test of paired samples ``x`` and ``y``.

    Parameters
    ----------
    x, y : array_like, shape (m,)
        Paired observations; a pair with a NaN in either is dropped (as R does).
    method : {"r", "scipy", "spss"}, default "r"
        How the p-value is computed (see the module docstring).

    Returns
    -------
    WilcoxonResult
        With no non-zero difference, ``statistic`` is 0 and ``z``, ``p`` and the effect
        sizes are NaN (R returns ``NA`` for ``p``).

    Examples
    --------
    >>> r = wilcoxon_signed_rank([1.83, 0.50, 1.62, 2.48, 1.68, 1.88, 1.55, 3.06, 1.30],
    ...                          [0.878, 0.647, 0.598, 2.05, 1.06, 1.29, 1.06, 3.14, 1.29])
    >>> r.statistic, round(r.p, 6), r.exact
    (40.0, 0.039062, True)
    """
    if method not in WILCOXON_METHODS:
        raise AnalysisError(
            f"The 'method' parameter of wilcoxon_signed_rank must be one of "
            f"{WILCOXON_METHODS}. Got {method!r} instead.",
            bad_input=True,
        )
    xa = np.asarray(x, dtype=float).ravel()
    ya = np.asarray(y, dtype=float).ravel()
    if xa.shape != ya.shape:
        raise AnalysisError(
            f"wilcoxon_signed_rank needs paired samples of equal length; got {xa.size} and "
            f"{ya.size}."
        )
    ok = ~(np.isnan(xa) | np.isnan(ya))
    d = xa[ok] - ya[ok]
    nonzero = d != 0
    n_zero = int(np.count_nonzero(~nonzero))
    d = d[nonzero]
    n = int(d.size)
    if n == 0:
        return WilcoxonResult(0.0, math.nan, math.nan, 0, n_zero, math.nan, math.nan, False,
                              "no non-zero differences")
    r = average_ranks(np.abs(d))
    v = float(r[d > 0].sum())
    ties = tie_term(r)
    has_ties = ties > 0
    total = n * (n + 1) / 2.0
    rank_biserial = (v - (total - v)) / total
    if method == "r":
        z = normal_z(v, n, ties, continuity=True)
        if n <= EXACT_MAX_N and not has_ties and n_zero == 0:
            p = exact_two_sided_p(v, n)
            exact, how = True, "exact (R psignrank)"
        else:
            p = _two_sided_normal_p(z)
            exact = False
            how = "normal approximation, tie and continuity corrected (R)"
            if n_zero:
                how += f", {n_zero} zero difference(s) dropped"
    elif method == "spss":
        z = normal_z(v, n, ties, continuity=False)
        p = _two_sided_normal_p(z)
        exact, how = False, "normal approximation, tie corrected, no continuity correction (SPSS)"
    else:
        z = normal_z(v, n, ties, continuity=False)
        p, exact, how = _scipy_p(xa[ok], ya[ok])
    er = z / math.sqrt(n) if math.isfinite(z) else math.nan
    return WilcoxonResult(v, z, p, n, n_zero, er, rank_biserial, exact, how)


def normal_z(v: float, n: int, ties: float, *, continuity: bool) -> float:
    """R's standardised ``V``: ``(V - n(n+1)/4 - c) / sigma``.

    ``sigma = sqrt(n (n + 1) (2 n + 1) / 24 - sum(t^3 - t) / 48)`` and ``c = sign(V - n(n+1)/4)
    * 0.5`` with the continuity correction, else 0. NaN when ``sigma`` is 0.
    """
    centred = v - n * (n + 1) / 4.0
    var = n * (n + 1) * (2 * n + 1) / 24.0 - ties / 48.0
    if var <= 0:
        return math.nan
    corr = math.copysign(0.5, centred) if (continuity and centred != 0) else 0.0
    return (centred - corr) / math.sqrt(var)


def _two_sided_normal_p(z: float) -> float:
    if not math.isfinite(z):
        return math.nan
    from scipy.special import ndtr

    return float(2.0 * ndtr(-abs(z)))


def _scipy_p(x: np.ndarray, y: np.ndarray) -> tuple[float, bool, str]:
    """``scipy.stats.wilcoxon(x, y)`` with its defaults and a description of its choice.

    SciPy 1.17 ``method="auto"`` (``m`` = pairs including zero differences): ``m > 50`` ->
    normal approximation without continuity correction; otherwise no ties and no zeros ->
    exact; ties or zeros with ``m <= 13`` -> exact permutation distribution; else normal.
    """
    from scipy import stats

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = stats.wilcoxon(x, y)
    d = x - y
    m = d.size
    nz = d[d != 0]
    clean = np.unique(np.abs(nz)).size == nz.size and nz.size == m
    if m > 50:
        exact, how = False, "normal, no continuity correction"
    elif clean:
        exact, how = True, "exact"
    elif m <= 13:
        exact, how = True, "permutation distribution of the tied ranks"
    else:
        exact, how = False, "normal, no continuity correction"
    return float(res.pvalue), exact, f"scipy.stats.wilcoxon defaults ({how})"
