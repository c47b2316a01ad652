"""The vectorised tests equal the scalar tests on every replicate (ties, zeros, NaN)."""

from __future__ import annotations

import numpy as np
import pytest

from evakit.errors import AnalysisError
from evakit.stats import friedman_matrix as friedman
from evakit.stats import wilcoxon_signed_rank
from evakit.stats.vectorized import exact_p_table, friedman_batch, wilcoxon_batch


def _random_cells(rng, reps, n, k):
    """Likert cells with many ties and zeros, continuous cells (exact path), some NaN."""
    kinds = rng.integers(0, 4, size=reps)
    likert = rng.integers(1, 8, size=(reps, n, k)).astype(float)
    narrow = rng.integers(3, 6, size=(reps, n, k)).astype(float)  # heavy ties and zeros
    cont = np.round(rng.normal(size=(reps, n, k)), 4)
    cont[:, :, 1:] += rng.normal(0.4, 0.1, size=(reps, 1, 1))
    x = np.where((kinds == 0)[:, None, None], narrow,
                 np.where((kinds == 1)[:, None, None], cont, likert))
    holes = (kinds == 3)[:, None, None] & (rng.random((reps, n, k)) < 0.1)
    x[holes] = np.nan
    return x


@pytest.mark.parametrize("n,k", [(6, 3), (30, 3), (55, 3), (12, 4)])
def test_friedman_batch_equals_scalar(n, k):
    rng = np.random.default_rng(100 + n + k)
    x = _random_cells(rng, 600, n, k)
    batch = friedman_batch(x)
    for r in range(x.shape[0]):
        m = x[r][~np.isnan(x[r]).any(axis=1)]
        res = friedman(m) if m.shape[0] else None
        assert batch.n[r] == (res.n if res else 0)
        if res is None or np.isnan(res.statistic):
            assert np.isnan(batch.statistic[r]) and np.isnan(batch.p[r])
            continue
        assert batch.statistic[r] == pytest.approx(res.statistic, rel=1e-13)
        assert batch.p[r] == pytest.approx(res.p, rel=1e-12)
        assert batch.kendall_w[r] == pytest.approx(res.kendall_w, rel=1e-13)


@pytest.mark.parametrize("method", ["r", "spss"])
@pytest.mark.parametrize("n", [1, 5, 30, 49, 50, 70])
def test_wilcoxon_batch_equals_scalar(n, method):
    rng = np.random.default_rng(7 * n)
    cells = _random_cells(rng, 700, n, 2)
    x, y = cells[..., 0], cells[..., 1]
    batch = wilcoxon_batch(x, y, method)
    n_exact = 0
    for r in range(x.shape[0]):
        res = wilcoxon_signed_rank(x[r], y[r], method)
        assert batch.n[r] == res.n
        # no non-zero difference: no statistic in either (NaN)
        np.testing.assert_equal(batch.statistic[r], res.statistic)
        assert batch.exact[r] == res.exact
        n_exact += res.exact
        if np.isnan(res.p):
            assert np.isnan(batch.p[r])
        else:
            assert batch.p[r] == pytest.approx(res.p, rel=1e-12)
            assert batch.z[r] == pytest.approx(res.z, rel=1e-12, abs=1e-15)
    if method == "r" and 1 < n < 50:
        assert n_exact > 50  # the exact path was exercised


def test_exact_table_edges():
    t = exact_p_table()
    assert t.shape == (50, 1226)
    assert t[10, 0] == pytest.approx(2 / 2**10)
    assert t[1, 0] == 1.0


def test_batch_errors():
    with pytest.raises(AnalysisError, match="'method' parameter"):
        wilcoxon_batch(np.ones((2, 3)), np.ones((2, 3)), "scipy")
    with pytest.raises(AnalysisError, match="shape"):
        wilcoxon_batch(np.ones(3), np.ones(3))
    with pytest.raises(AnalysisError, match="shape"):
        friedman_batch(np.ones((3, 4)))
