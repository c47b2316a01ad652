"""Agreement with R 4.2 on the fixtures made by tests/reference/make_stats_reference.R.

Every expected number in this file comes from those CSV fixtures (R's ``wilcox.test``,
``friedman.test``, ``p.adjust``, ``binom.test``, ``quantile(type = 7)``).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from evakit.stats import friedman_matrix as friedman
from evakit.stats import wilcoxon_signed_rank
from evakit.stats.multiple import holm

REF = Path(__file__).resolve().parents[1] / "reference"
RTOL = 1e-9


def _wilcoxon_sets():
    inputs = pd.read_csv(REF / "wilcoxon_inputs.csv")
    results = pd.read_csv(REF / "wilcoxon_results.csv").set_index("dataset")
    return [(name, g, results.loc[name]) for name, g in inputs.groupby("dataset", sort=False)]


WILCOXON_SETS = _wilcoxon_sets()


@pytest.mark.parametrize("name,data,expected", WILCOXON_SETS, ids=[s[0] for s in WILCOXON_SETS])
def test_wilcoxon_matches_r(name, data, expected):
    res = wilcoxon_signed_rank(data["x"].to_numpy(), data["y"].to_numpy(), "r")
    assert res.n == expected["n"]
    assert res.statistic == pytest.approx(expected["V"], rel=RTOL, abs=0)
    assert res.exact == bool(expected["exact"])
    assert res.p == pytest.approx(expected["p"], rel=RTOL, abs=0)


@pytest.mark.parametrize("name,data,expected", WILCOXON_SETS, ids=[s[0] for s in WILCOXON_SETS])
def test_wilcoxon_spss_matches_r_uncorrected_normal(name, data, expected):
    # R: wilcox.test(x, y, paired = TRUE, exact = FALSE, correct = FALSE)
    res = wilcoxon_signed_rank(data["x"].to_numpy(), data["y"].to_numpy(), "spss")
    assert res.p == pytest.approx(expected["p_nocorrect"], rel=RTOL, abs=0)


def test_fixtures_cover_both_paths_ties_zeros_and_missing():
    res = pd.read_csv(REF / "wilcoxon_results.csv")
    assert res["exact"].any() and (~res["exact"]).any()
    assert (res.loc[res["exact"], "n"] < 50).all()
    assert (res.loc[~res["exact"], "n"] >= 50).any()
    inputs = pd.read_csv(REF / "wilcoxon_inputs.csv")
    assert inputs["x"].isna().any()
    assert ((inputs["x"] - inputs["y"]) == 0).sum() > 20


def _friedman_sets():
    inputs = pd.read_csv(REF / "friedman_inputs.csv")
    results = pd.read_csv(REF / "friedman_results.csv").set_index("dataset")
    out = []
    for name, g in inputs.groupby("dataset", sort=False):
        m = g.pivot(index="block", columns="treatment", values="value").to_numpy(dtype=float)
        out.append((name, m, results.loc[name]))
    return out


FRIEDMAN_SETS = _friedman_sets()


@pytest.mark.parametrize("name,matrix,expected", FRIEDMAN_SETS, ids=[s[0] for s in FRIEDMAN_SETS])
def test_friedman_matches_r(name, matrix, expected):
    complete = matrix[~np.isnan(matrix).any(axis=1)]  # R: complete.cases
    res = friedman(complete)
    assert res.n == expected["n"]
    assert res.df == expected["df"]
    assert res.statistic == pytest.approx(expected["statistic"], rel=RTOL, abs=0)
    assert res.p == pytest.approx(expected["p"], rel=RTOL, abs=0)
    assert res.kendall_w == pytest.approx(expected["statistic"] / (res.n * (res.k - 1)))


def test_holm_matches_r_p_adjust():
    misc = pd.read_csv(REF / "misc_results.csv").set_index("check")["value"]
    got = holm([0.01, 0.04, 0.03, 0.005, np.nan, 0.2])
    want = misc[[f"holm_{i}" for i in range(1, 7)]].to_numpy(dtype=float)
    np.testing.assert_allclose(got, want, rtol=RTOL, equal_nan=True)


def test_quartiles_are_r_type_7():
    misc = pd.read_csv(REF / "misc_results.csv").set_index("check")["value"]
    got = np.quantile([1, 2, 2, 3, 5, 7, 7, 4], [0.25, 0.5, 0.75])
    np.testing.assert_allclose(got, misc[["q7_25", "q7_50", "q7_75"]].to_numpy(), rtol=RTOL)
