"""Average ranks with ties (R's ``rank(ties.method = "average")``) and tie counts."""

from __future__ import annotations

import numpy as np


def average_ranks(values: np.ndarray, axis: int = -1) -> np.ndarray:
    """Ranks 1..n along ``axis``, tied values sharing the mean of their ranks.

    Parameters
    ----------
    values : ndarray
        Finite numbers (no NaN: remove missing values first).
    axis : int, default -1
        Axis along which to rank.

    Returns
    -------
    ndarray of float64
        Same shape as ``values``.

    Examples
    --------
    >>> average_ranks(np.array([3.0, 1.0, 3.0, 2.0]))
    array([3.5, 1. , 3.5, 2. ])
    """
    a = np.moveaxis(np.asarray(values, dtype=float), axis, -1)
    n = a.shape[-1]
    if n == 0:
        return np.moveaxis(a.copy(), -1, axis)
    order = np.argsort(a, axis=-1, kind="stable")
    s = np.take_along_axis(a, order, axis=-1)
    # start of each run of equal values in the sorted order
    new_run = np.ones(s.shape, dtype=bool)
    new_run[..., 1:] = s[..., 1:] != s[..., :-1]
    pos = np.broadcast_to(np.arange(n), s.shape)
    run_start = np.maximum.accumulate(np.where(new_run, pos, 0), axis=-1)
    # end of each run: reverse accumulate of run ends
    run_end_flag = np.ones(s.shape, dtype=bool)
    run_end_flag[..., :-1] = new_run[..., 1:]
    rev = np.where(run_end_flag, pos, n - 1)[..., ::-1]
    run_end = np.minimum.accumulate(rev, axis=-1)[..., ::-1]
    sorted_ranks = (run_start + run_end) / 2.0 + 1.0
    ranks = np.empty_like(sorted_ranks)
    np.put_along_axis(ranks, order, sorted_ranks, axis=-1)
    return np.moveaxis(ranks, -1, axis)


def tie_term(values: np.ndarray) -> float:
    """Sum of ``t**3 - t`` over the groups of tied values of a 1-D array.

    This is R's ``sum(NTIES^3 - NTIES)`` with ``NTIES <- table(x)``.
    """
    _, counts = np.unique(np.asarray(values), return_counts=True)
    counts = counts.astype(float)
    return float(np.sum(counts**3 - counts))
