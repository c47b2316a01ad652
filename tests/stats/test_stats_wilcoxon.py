"""Scalar Wilcoxon and Friedman: exact distribution, SciPy agreement, edge cases, errors."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from scipy import stats

from evakit.errors import AnalysisError
from evakit.stats import friedman_matrix as friedman
from evakit.stats import wilcoxon_signed_rank
from evakit.stats.signrank import psignrank, signrank_counts

REF = Path(__file__).resolve().parents[1] / "reference"


def test_psignrank_matches_r():
    # R: psignrank(q, n) and psignrank(q, n, lower.tail = FALSE) (misc_results.csv)
    misc = pd.read_csv(REF / "misc_results.csv")
    rows = misc[misc["check"].str.startswith("psignrank")]
    assert len(rows) > 20
    for check, value in zip(rows["check"], rows["value"], strict=True):
        m = re.fullmatch(r"psignrank_(upper_)?(\d+)_(\d+)", check)
        q, n = int(m.group(2)), int(m.group(3))
        got = psignrank(q, n, lower_tail=m.group(1) is None)
        assert got == pytest.approx(value, rel=1e-9, abs=1e-300), check


def test_signrank_counts_are_a_distribution():
    c = signrank_counts(10)
    assert c.sum() == 2**10
    assert np.array_equal(c, c[::-1])  # symmetric
    assert c[0] == 1 and c[3] == 2  # {3}, {1, 2}


@pytest.mark.parametrize("n", [3, 9, 20, 35, 49])
def test_exact_p_agrees_with_scipy_exact(n):
    rng = np.random.default_rng(n)
    x, y = rng.normal(size=n), rng.normal(0.3, size=n)
    ours = wilcoxon_signed_rank(x, y)
    theirs = stats.wilcoxon(x, y, method="exact")
    assert ours.exact
    assert ours.p == pytest.approx(theirs.pvalue, rel=1e-9)
    assert min(ours.statistic, n * (n + 1) / 2 - ours.statistic) == theirs.statistic


def test_normal_z_agrees_with_scipy_approx_on_ties():
    rng = np.random.default_rng(3)
    x, y = rng.integers(1, 8, size=40), rng.integers(1, 8, size=40)
    ours = wilcoxon_signed_rank(x, y, "spss")
    theirs = stats.wilcoxon(x, y, method="approx", correction=False)
    assert ours.p == pytest.approx(theirs.pvalue, rel=1e-9)
    assert abs(ours.z) == pytest.approx(abs(theirs.zstatistic), rel=1e-9)
    corr = stats.wilcoxon(x, y, method="approx", correction=True)
    assert wilcoxon_signed_rank(x, y, "r").p == pytest.approx(corr.pvalue, rel=1e-9)


def test_scipy_method_is_scipys_default():
    rng = np.random.default_rng(5)
    for x, y in [(rng.normal(size=12), rng.normal(size=12)),
                 (rng.integers(1, 6, 30), rng.integers(1, 6, 30))]:
        assert wilcoxon_signed_rank(x, y, "scipy").p == pytest.approx(stats.wilcoxon(x, y).pvalue)


def test_sign_conventions():
    x = np.array([5.0, 6, 7, 8, 9])
    y = np.array([1.1, 2, 3.5, 2.6, 0])  # differences 3.9, 4, 3.5, 5.4, 9: untied
    r = wilcoxon_signed_rank(x, y)
    assert r.statistic == 15 and r.rank_biserial == 1.0 and r.z > 0
    r2 = wilcoxon_signed_rank(y, x)
    assert r2.statistic == 0 and r2.rank_biserial == -1.0 and r2.z == pytest.approx(-r.z)
    assert r2.p == r.p == pytest.approx(2 / 32)


def test_all_zero_differences_give_nan():
    r = wilcoxon_signed_rank([1, 2, 3], [1, 2, 3])
    assert r.n == 0 and r.n_zero == 3 and np.isnan(r.p) and np.isnan(r.z)


def test_wilcoxon_errors():
    with pytest.raises(AnalysisError, match="equal length"):
        wilcoxon_signed_rank([1, 2], [1, 2, 3])
    with pytest.raises(AnalysisError, match="'method' parameter") as e:
        wilcoxon_signed_rank([1, 2], [2, 1], "sas")
    assert e.value.exit_code == 2


def test_friedman_agrees_with_scipy_and_edge_cases():
    rng = np.random.default_rng(11)
    m = rng.integers(1, 8, size=(25, 4)).astype(float)
    ours = friedman(m)
    theirs = stats.friedmanchisquare(*m.T)
    assert ours.statistic == pytest.approx(theirs.statistic, rel=1e-12)
    assert ours.p == pytest.approx(theirs.pvalue, rel=1e-12)
    const = friedman(np.ones((5, 3)))
    assert np.isnan(const.statistic) and np.isnan(const.p)
    with pytest.raises(AnalysisError, match="missing values"):
        friedman([[1, np.nan, 2]])
    with pytest.raises(AnalysisError, match="2-D"):
        friedman([1, 2, 3])
    with pytest.raises(AnalysisError, match="'method' parameter"):
        friedman(m, method="sas")
