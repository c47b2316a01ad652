"""analyze_responses: R agreement on a whole small study, layouts, gating, errors."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from evakit.errors import AnalysisError
from evakit.stats.analysis import (
    DESCRIPTIVES_COLUMNS,
    FRIEDMAN_COLUMNS,
    WILCOXON_COLUMNS,
    analyze_responses,
)

REF = Path(__file__).resolve().parents[1] / "reference"
CONDS = ["baseline", "eva-o", "eva-g"]


@pytest.fixture(scope="module")
def study_responses() -> pd.DataFrame:
    # 30 participants x 2 scenarios x 2 items x 3 conditions, 12 missing answers, made in R
    return pd.read_csv(REF / "analysis_responses.csv")


@pytest.fixture(scope="module")
def result(study_responses):
    return analyze_responses(study_responses, conditions=CONDS, bootstrap_resamples=500)


def test_layouts_are_the_design_briefs(result):
    assert tuple(result.friedman.columns) == FRIEDMAN_COLUMNS
    assert tuple(result.wilcoxon.columns) == WILCOXON_COLUMNS
    assert tuple(result.descriptives.columns) == DESCRIPTIVES_COLUMNS
    # the design brief's columns, then the appended 'note' (why a test was not computed)
    assert FRIEDMAN_COLUMNS == ("scenario", "item", "n", "chi2", "df", "p", "kendall_w",
                                "significant", "note")
    assert WILCOXON_COLUMNS[-1] == "note" and len(WILCOXON_COLUMNS) == 14
    assert (result.friedman["note"] == "").all() and (result.wilcoxon["note"] == "").all()
    assert len(result.friedman) == 4 and len(result.wilcoxon) == 12
    assert len(result.descriptives) == 12
    assert len(result.methods) == 16


def test_friedman_cells_match_r(result):
    # R: friedman.test on each cell's participant x condition matrix (complete cases)
    want = pd.read_csv(REF / "analysis_friedman.csv")
    got = result.friedman
    assert got[["scenario", "item"]].values.tolist() == want[["scenario", "item"]].values.tolist()
    np.testing.assert_array_equal(got["n"], want["n"])
    np.testing.assert_allclose(got["chi2"], want["chi2"], rtol=1e-9)
    np.testing.assert_allclose(got["p"], want["p"], rtol=1e-9)
    np.testing.assert_allclose(got["kendall_w"], want["chi2"] / (want["n"] * 2), rtol=1e-9)
    assert (got["significant"] == (want["p"] < 0.05)).all()


def test_wilcoxon_pairs_match_r(result):
    # R: wilcox.test(m[, a], m[, b], paired = TRUE) and p.adjust(., "bonferroni"/"holm")
    want = pd.read_csv(REF / "analysis_wilcoxon.csv")
    got = result.wilcoxon
    keys = ["scenario", "item", "a", "b"]
    assert got[keys].values.tolist() == want[keys].values.tolist()
    np.testing.assert_allclose(got["statistic"], want["statistic"], rtol=1e-9)
    np.testing.assert_allclose(got["p"], want["p"], rtol=1e-9)
    np.testing.assert_allclose(got["p_bonferroni"], want["p_bonferroni"], rtol=1e-9)
    holm = analyze_responses(pd.read_csv(REF / "analysis_responses.csv"), conditions=CONDS,
                             correction="holm", bootstrap_resamples=100)
    np.testing.assert_allclose(holm.p_adjusted, want["p_holm"], rtol=1e-9)
    np.testing.assert_allclose(holm.wilcoxon["p_bonferroni"], want["p_bonferroni"], rtol=1e-9)


def test_significance_is_gated_by_the_omnibus_test(result, study_responses):
    w = result.wilcoxon
    omnibus = result.friedman.set_index(["scenario", "item"])["significant"]
    for _, row in w.iterrows():
        assert row["omnibus_significant"] == omnibus[(row["scenario"], row["item"])]
        assert row["significant"] == (row["omnibus_significant"] and row["p_bonferroni"] < 0.05)
    assert not omnibus.all()  # the fixture has a non-significant cell (crossing Q1)
    ungated = analyze_responses(study_responses, conditions=CONDS, bootstrap_resamples=100,
                                posthoc_requires_omnibus=False)
    assert (ungated.wilcoxon["significant"] == (w["p_bonferroni"] < 0.05)).all()
    assert result.pairs_per_cell == 3 and (result.families["m"] == 3).all()


def test_effect_sizes(result):
    w = result.wilcoxon
    np.testing.assert_allclose(w["effect_size_r"], w["z"] / np.sqrt(w["n"]))
    total = w["n"] * (w["n"] + 1) / 2
    np.testing.assert_allclose(w["rank_biserial"], (2 * w["statistic"] - total) / total)
    assert ((w["rank_biserial"] >= -1) & (w["rank_biserial"] <= 1)).all()


def test_descriptives(result, study_responses):
    d = result.descriptives.set_index(["scenario", "item", "condition"])
    x = study_responses.query("scenario == 'garden' and item == 'Q2' and condition == 'eva-g'")
    x = x["response"].dropna().to_numpy()
    row = d.loc[("garden", "Q2", "eva-g")]
    assert row["n"] == x.size
    assert row["mean"] == pytest.approx(x.mean())
    assert row["sd"] == pytest.approx(x.std(ddof=1))
    assert row["median"] == pytest.approx(np.median(x))
    assert (row["q1"], row["q3"]) == pytest.approx(tuple(np.quantile(x, [0.25, 0.75])))
    assert row["ci_low"] < row["mean"] < row["ci_high"]
    # the percentile bootstrap of the mean is close to the t interval at n = 30
    half = 2.05 * x.std(ddof=1) / np.sqrt(x.size)
    assert row["ci_high"] - row["ci_low"] == pytest.approx(2 * half, rel=0.25)


def test_bootstrap_is_seeded(study_responses):
    a = analyze_responses(study_responses, bootstrap_resamples=300, seed=7).descriptives
    b = analyze_responses(study_responses, bootstrap_resamples=300, seed=7).descriptives
    c = analyze_responses(study_responses, bootstrap_resamples=300, seed=8).descriptives
    pd.testing.assert_frame_equal(a, b)
    assert not np.allclose(a["ci_low"], c["ci_low"])


def test_listwise_deletion_within_a_cell():
    df = pd.DataFrame({
        "participant": np.repeat(np.arange(6), 3),
        "scenario": "s", "item": "Q1",
        "condition": CONDS * 6,
        "response": [1, 2, 3, 2, 3, 4, 1, 1, 5, 3, 4, 6, np.nan, 2, 3, 2, 5, 7.0],
    })
    res = analyze_responses(df, conditions=CONDS, bootstrap_resamples=100)
    assert res.friedman.loc[0, "n"] == 5
    assert res.notes == (res.notes[0],)
    assert "6 participants answered; the Friedman test used 5" in res.notes[0]
    assert "baseline-eva-o 5, baseline-eva-g 5, eva-o-eva-g 6" in res.notes[0]
    w = res.wilcoxon.set_index(["a", "b"])
    # baseline-eva-o pairs: participant 4 lacks baseline; participant 2 has a zero difference
    assert w.loc[("baseline", "eva-o"), "n"] == 4
    assert w.loc[("eva-o", "eva-g"), "n"] == 6
    d = res.descriptives.set_index("condition")
    assert d.loc["baseline", "n"] == 5 and d.loc["eva-o", "n"] == 6


def test_order_from_data_and_absent_listed_values():
    df = pd.DataFrame({
        "participant": [1, 1, 2, 2], "scenario": "s", "item": "Q9",
        "condition": ["y", "x", "y", "x"], "response": [1, 2, 3, 5],
    })
    res = analyze_responses(df, bootstrap_resamples=100)
    assert res.conditions == ("y", "x")
    res = analyze_responses(df, conditions=["x", "y", "z"], items=["Q9", "Q10"],
                            bootstrap_resamples=100)
    f = res.friedman.set_index("item")
    assert f.loc["Q10", "n"] == 0 and np.isnan(f.loc["Q10", "p"])
    assert not f.loc["Q10", "significant"]
    assert len(res.wilcoxon) == 2 * 3


def test_p_methods_differ_where_they_should(study_responses):
    r = analyze_responses(study_responses, bootstrap_resamples=100).wilcoxon
    s = analyze_responses(study_responses, p_method="spss", bootstrap_resamples=100).wilcoxon
    sp = analyze_responses(study_responses, p_method="scipy", bootstrap_resamples=100).wilcoxon
    assert (s["p"] < r["p"]).all()  # no continuity correction -> smaller p
    np.testing.assert_allclose(sp["p"], s["p"], rtol=1e-12)  # ties -> SciPy's normal, no corr.


def test_text_answers_are_parsed_and_blanks_are_missing():
    df = pd.DataFrame({
        "participant": [1, 1, 2, 2, 3, 3], "scenario": "s", "item": "Q1",
        "condition": ["a", "b"] * 3, "response": ["1", "3", " ", "5", "2", "6"],
    })
    res = analyze_responses(df, bootstrap_resamples=100)
    assert res.wilcoxon.loc[0, "n"] == 2


@pytest.mark.parametrize(
    "change,match",
    [
        (lambda d: d.drop(columns="item"), "lack the column"),
        (lambda d: d.assign(response=["x", *d["response"][1:]]), r"row 1, column 'response'"),
        (lambda d: pd.concat([d, d.iloc[[3]]]), r"row 7: a second answer"),
        (lambda d: d.assign(scenario=[None, *d["scenario"][1:]]), r"row 1: column 'scenario'"),
        (lambda d: d[d["condition"] == "a"], "at least 2 conditions"),
        (lambda d: d.assign(response=[np.inf, *d["response"][1:]]), "infinite"),
    ],
)
def test_bad_input(change, match):
    df = pd.DataFrame({
        "participant": [1, 1, 2, 2, 3, 3], "scenario": "s", "item": "Q1",
        "condition": ["a", "b"] * 3, "response": [1.0, 3, 2, 5, 2, 6],
    })
    with pytest.raises(AnalysisError, match=match) as e:
        analyze_responses(change(df), bootstrap_resamples=100)
    assert e.value.exit_code == 2


@pytest.mark.parametrize(
    "kwargs,match",
    [
        (dict(alpha=1.5), "'alpha' parameter"),
        (dict(correction="fdr"), "'correction' parameter"),
        (dict(p_method="sas"), "'p_method' parameter"),
        (dict(bootstrap_resamples=0), "'bootstrap_resamples' parameter"),
        (dict(conditions=["a"]), r"conditions b that are not among"),
    ],
)
def test_bad_options(kwargs, match):
    df = pd.DataFrame({
        "participant": [1, 1], "scenario": "s", "item": "Q1",
        "condition": ["a", "b"], "response": [1, 2],
    })
    with pytest.raises(AnalysisError, match=match):
        analyze_responses(df, **kwargs)
    with pytest.raises(AnalysisError, match="pandas DataFrame"):
        analyze_responses([1, 2])
