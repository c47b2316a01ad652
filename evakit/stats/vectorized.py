"""Friedman and Wilcoxon tests over a replicate axis (for power analysis by simulation).

The same numbers as :func:`evakit.stats.friedman_matrix` and
:func:`evakit.stats.wilcoxon_signed_rank` (methods ``"r"`` and ``"spss"``) on every
replicate, computed for all replicates at once: ranks with ties by sorting along the last
axis, R's exact p by look-up in a table of ``psignrank`` per ``n`` (built once), the normal
approximation with array arithmetic. Missing values (NaN) are allowed: a block with a NaN is
dropped from that replicate's Friedman test, a pair with a NaN from that Wilcoxon test.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from evakit.errors import AnalysisError
from evakit.stats._friedman import MIN_BLOCKS
from evakit.stats._wilcoxon import EXACT_MAX_N
from evakit.stats.signrank import signrank_cdf_counts

VECTOR_METHODS = ("r", "spss")
PAIRWISE_MAX_K = 8
"""Up to this many treatments, within-row ranks come from pairwise comparisons (no sort)."""
COUNTING_MAX_VALUE = 64
"""Integer differences up to this size are ranked by counting (no sort)."""


@dataclass(frozen=True)
class FriedmanBatch:
    """Friedman tests of ``R`` replicates (arrays of shape ``(R,)``)."""

    statistic: np.ndarray
    p: np.ndarray
    n: np.ndarray
    kendall_w: np.ndarray


@dataclass(frozen=True)
class WilcoxonBatch:
    """Wilcoxon signed-rank tests of ``R`` replicates (arrays of shape ``(R,)``)."""

    statistic: np.ndarray
    z: np.ndarray
    p: np.ndarray
    n: np.ndarray
    exact: np.ndarray


def sorted_runs(a: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Sort along the last axis and find the runs of equal values.

    Returns
    -------
    order : ndarray of int
        ``argsort`` (stable) along the last axis.
    ranks : ndarray of float
        Average ranks (1-based) in the original order.
    run_length : ndarray of float
        Length of the run of ties each element belongs to, in the original order.
    """
    n = a.shape[-1]
    order = np.argsort(a, axis=-1, kind="stable")
    s = np.take_along_axis(a, order, axis=-1)
    new_run = np.ones(s.shape, dtype=bool)
    new_run[..., 1:] = s[..., 1:] != s[..., :-1]
    pos = np.broadcast_to(np.arange(n), s.shape)
    start = np.maximum.accumulate(np.where(new_run, pos, 0), axis=-1)
    end_flag = np.ones(s.shape, dtype=bool)
    end_flag[..., :-1] = new_run[..., 1:]
    end = np.minimum.accumulate(np.where(end_flag, pos, n - 1)[..., ::-1], axis=-1)[..., ::-1]
    ranks = np.empty(s.shape)
    np.put_along_axis(ranks, order, (start + end) / 2.0 + 1.0, axis=-1)
    runs = np.empty(s.shape)
    np.put_along_axis(runs, order, (end - start + 1).astype(float), axis=-1)
    return order, ranks, runs


def _pairwise_rank_sums(x: np.ndarray, valid: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Column rank sums and the tie term of ``x[R, n, k]`` by comparing column pairs, no sort.

    Within a row, ``rank_j = 1 + #{l : x_l < x_j} + (e_j - 1) / 2`` with ``e_j = #{l : x_l ==
    x_j}`` (the size of ``x_j``'s tie group, itself included), and the row's ``sum(t^3 - t)``
    over tie groups equals ``sum_j (e_j^2 - 1)``. Rows with ``valid`` False count nowhere.
    Exact: every sum is of small integers and halves.
    """
    k = x.shape[-1]
    cols = [x[..., j] for j in range(k)]
    w = valid.astype(np.int64)
    less = [np.zeros(valid.shape, dtype=np.int64) for _ in range(k)]
    equal = [w.copy() for _ in range(k)]
    for j in range(k):
        for l in range(j + 1, k):
            lt = cols[j] < cols[l]
            gt = cols[j] > cols[l]
            eq = ~(lt | gt)
            less[l] += lt * w
            less[j] += gt * w
            e = eq * w
            equal[j] += e
            equal[l] += e
    nvalid = w.sum(axis=-1)
    rank_sums = np.stack(
        [nvalid + less[j].sum(axis=-1) + (equal[j].sum(axis=-1) - nvalid) / 2.0
         for j in range(k)], axis=-1)
    ties = sum((equal[j] ** 2 - w).sum(axis=-1) for j in range(k)).astype(float)
    return rank_sums.astype(float), ties


def _counting_signed_ranks(d: np.ndarray, nonzero: np.ndarray, top: int):
    """V and the tie term of integer differences ``|d| <= top`` by counting, no sort.

    The values ``1..top`` of ``|d|`` are counted per replicate; a value with ``c_v``
    occurrences and ``c_<`` smaller ones has average rank ``c_< + (c_v + 1) / 2``.
    """
    reps = d.shape[0]
    a = np.where(nonzero, np.abs(d), 0).astype(np.int64)
    offset = (np.arange(reps, dtype=np.int64) * (top + 1))[:, None]
    size = reps * (top + 1)
    counts = np.bincount((a + offset).ravel(), minlength=size).reshape(reps, top + 1)
    pos = np.where(nonzero & (d > 0), a, 0)
    pos_counts = np.bincount((pos + offset).ravel(), minlength=size).reshape(reps, top + 1)
    counts = counts[:, 1:].astype(float)  # value 0 holds the dropped pairs
    pos_counts = pos_counts[:, 1:].astype(float)
    below = np.cumsum(counts, axis=-1) - counts
    avg = below + (counts + 1.0) / 2.0
    v = (pos_counts * avg).sum(axis=-1)
    ties = (counts**3 - counts).sum(axis=-1)
    return v, ties


def friedman_batch(x: np.ndarray) -> FriedmanBatch:
    """Friedman tests of ``x[r]`` (``n`` blocks x ``k`` treatments) for every replicate ``r``.

    Parameters
    ----------
    x : ndarray, shape (R, n, k)
        NaN allowed: a block with any NaN is left out of its replicate's test.

    Returns
    -------
    FriedmanBatch
        NaN statistic and p where fewer than 2 blocks are left (R's ``friedman.test`` stops;
        :data:`evakit.stats._friedman.MIN_BLOCKS`) or every block is constant.
    """
    from scipy.special import chdtrc

    x = np.asarray(x, dtype=float)
    if x.ndim != 3 or x.shape[-1] < 2:
        raise AnalysisError(f"friedman_batch needs shape (R, n, k >= 2); got {x.shape}.")
    k = x.shape[-1]
    valid = ~np.isnan(x).any(axis=-1)  # (R, n)
    filled = np.where(valid[..., None], x, 0.0)
    n = valid.sum(axis=-1).astype(float)
    if k <= PAIRWISE_MAX_K:
        rank_sums, ties = _pairwise_rank_sums(filled, valid)
    else:
        _, ranks, runs = sorted_runs(filled)
        rank_sums = np.where(valid[..., None], ranks, 0.0).sum(axis=-2)  # (R, k)
        ties = np.where(valid[..., None], runs**2 - 1.0, 0.0).sum(axis=(-2, -1))
    num = 12.0 * np.sum((rank_sums - n[:, None] * (k + 1) / 2.0) ** 2, axis=-1)
    den = n * k * (k + 1) - ties / (k - 1)
    ok = (den > 0) & (n >= MIN_BLOCKS)
    stat = np.full(n.shape, np.nan)
    stat[ok] = num[ok] / den[ok]
    p = np.full(n.shape, np.nan)
    p[ok] = chdtrc(k - 1, stat[ok])
    w = np.full(n.shape, np.nan)
    w[ok] = stat[ok] / (n[ok] * (k - 1))
    return FriedmanBatch(stat, p, n.astype(np.int64), w)


@lru_cache(maxsize=1)
def exact_p_table() -> np.ndarray:
    """``T[n, x] = min(1, 2 P(V <= x))`` for ``n = 0..49``, ``x = 0..1225`` (R's psignrank).

    Entries beyond ``n (n + 1) / 2`` are 1. Built with the same float operations as
    :func:`evakit.stats.signrank.exact_two_sided_p`, so look-ups are bit-identical.
    """
    top_max = EXACT_MAX_N * (EXACT_MAX_N + 1) // 2
    table = np.ones((EXACT_MAX_N + 1, top_max + 1))
    for n in range(1, EXACT_MAX_N + 1):
        top = n * (n + 1) // 2
        cum = signrank_cdf_counts(n)
        total = 2.0**n
        lower = cum[:top] / total  # x = 0..top-1; x >= top gives p = 1
        table[n, :top] = np.minimum(2.0 * lower, 1.0)
    table.flags.writeable = False
    return table


def wilcoxon_batch(x: np.ndarray, y: np.ndarray, method: str = "r") -> WilcoxonBatch:
    """Paired Wilcoxon signed-rank tests of ``x[r]`` vs ``y[r]`` for every replicate ``r``.

    Parameters
    ----------
    x, y : ndarray, shape (R, m)
        Paired samples; NaN pairs are dropped, zero differences dropped (as R does).
    method : {"r", "spss"}, default "r"
        ``"r"``: R 4.2's ``wilcox.test(paired = TRUE)`` rules (exact when n < 50 without
        ties or zeros, else normal with tie and continuity correction). ``"spss"``: normal
        with tie correction, no continuity correction.

    Returns
    -------
    WilcoxonBatch
        ``statistic`` = V (NaN, like ``z`` and ``p``, where no non-zero difference is left);
        ``z`` as in :class:`evakit.stats.WilcoxonResult`.
    """
    if method not in VECTOR_METHODS:
        raise AnalysisError(
            f"The 'method' parameter of wilcoxon_batch must be one of {VECTOR_METHODS}. "
            f"Got {method!r} instead.",
            bad_input=True,
        )
    from scipy.special import ndtr

    d = np.asarray(x, dtype=float) - np.asarray(y, dtype=float)
    if d.ndim != 2:
        raise AnalysisError(f"wilcoxon_batch needs shape (R, m); got {d.shape}.")
    present = ~np.isnan(d)
    nonzero = present & (d != 0)
    n_zero = (present & (d == 0)).sum(axis=-1)
    n = nonzero.sum(axis=-1)
    nf = n.astype(float)
    finite = np.where(nonzero, d, 0.0)
    top = int(np.max(np.abs(finite))) if finite.size else 0
    if top <= COUNTING_MAX_VALUE and np.array_equal(finite, np.round(finite)):
        v, ties = _counting_signed_ranks(finite, nonzero, max(top, 1))
    else:
        a = np.where(nonzero, np.abs(d), np.inf)
        _, ranks, runs = sorted_runs(a)
        v = np.where(nonzero & (d > 0), ranks, 0.0).sum(axis=-1)
        ties = np.where(nonzero, runs**2 - 1.0, 0.0).sum(axis=-1)
    centred = v - nf * (nf + 1) / 4.0
    var = nf * (nf + 1) * (2 * nf + 1) / 24.0 - ties / 48.0
    # R's continuity correction sign(centred) * 0.5; none for SPSS
    corr = np.sign(centred) * 0.5 if method == "r" else np.zeros_like(centred)
    ok = var > 0
    z = np.full(nf.shape, np.nan)
    z[ok] = (centred[ok] - corr[ok]) / np.sqrt(var[ok])
    p = np.full(nf.shape, np.nan)
    p[ok] = 2.0 * ndtr(-np.abs(z[ok]))
    exact = np.zeros(nf.shape, dtype=bool)
    if method == "r":
        exact = (n >= 1) & (n <= EXACT_MAX_N) & (ties == 0) & (n_zero == 0)
        if exact.any():
            ne = n[exact]
            ve = v[exact]
            top = ne * (ne + 1) // 2
            upper = ve > ne * (ne + 1) / 4
            q = np.floor(np.where(upper, top - ve, ve) + 1e-7).astype(np.int64)
            p[exact] = exact_p_table()[ne, np.clip(q, 0, exact_p_table().shape[1] - 1)]
    v = np.where(n > 0, v, np.nan)  # no non-zero difference: no test (as the scalar function)
    return WilcoxonBatch(v, z, p, n.astype(np.int64), exact)
