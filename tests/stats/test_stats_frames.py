"""The notebook entry points evakit.stats.friedman / wilcoxon / posthoc (pingouin's style).

They must give exactly the rows of the report's tables (same code path), R's numbers on R's
fixtures (tests/reference/, made by make_stats_reference.R), and scikit-learn style errors.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import evakit.stats as es
from evakit.errors import AnalysisError
from evakit.stats.analysis import FRIEDMAN_COLUMNS, WILCOXON_COLUMNS, analyze_responses

REF = Path(__file__).resolve().parents[1] / "reference"
CONDS = ["baseline", "eva-o", "eva-g"]
KW = dict(dv="response", within="condition", subject="participant")


@pytest.fixture(scope="module")
def study():
    return pd.read_csv(REF / "analysis_responses.csv")


def test_by_cells_give_the_report_tables(study):
    ra = analyze_responses(study, conditions=CONDS, bootstrap_resamples=100)
    fr = es.friedman(study, **KW, by=["scenario", "item"], levels=CONDS)
    assert tuple(fr.columns) == FRIEDMAN_COLUMNS
    pd.testing.assert_frame_equal(fr, ra.friedman)
    ph = es.posthoc(study, **KW, by=["scenario", "item"], levels=CONDS)
    assert tuple(ph.columns) == WILCOXON_COLUMNS
    pd.testing.assert_frame_equal(ph, ra.wilcoxon)


def test_friedman_and_posthoc_match_r(study):
    want_f = pd.read_csv(REF / "analysis_friedman.csv")
    fr = es.friedman(study, **KW, by=["scenario", "item"], levels=CONDS)
    np.testing.assert_allclose(fr["chi2"], want_f["chi2"], rtol=1e-9)
    assert list(fr["n"]) == list(want_f["n"])
    want_w = pd.read_csv(REF / "analysis_wilcoxon.csv")
    ph = es.posthoc(study, **KW, by=["scenario", "item"], levels=CONDS, correction="holm")
    np.testing.assert_allclose(ph["p"], want_w["p"], rtol=1e-9)
    np.testing.assert_allclose(ph["p_bonferroni"], want_w["p_bonferroni"], rtol=1e-9)


def test_wilcoxon_of_two_levels_matches_r():
    inputs = pd.read_csv(REF / "wilcoxon_inputs.csv")
    want = pd.read_csv(REF / "wilcoxon_results.csv").set_index("dataset")
    d = inputs[inputs["dataset"] == "likert_na_n40"]
    long = pd.concat([d.assign(cond="x", v=d["x"]), d.assign(cond="y", v=d["y"])])
    res = es.wilcoxon(long, dv="v", within="cond", subject="i")
    assert list(res.columns) == ["a", "b", "n", "statistic", "z", "p", "effect_size_r",
                                 "rank_biserial", "note"]
    assert res.loc[0, "n"] == want.loc["likert_na_n40", "n"]
    assert res.loc[0, "statistic"] == pytest.approx(want.loc["likert_na_n40", "V"], rel=1e-9)
    assert res.loc[0, "p"] == pytest.approx(want.loc["likert_na_n40", "p"], rel=1e-9)
    flipped = es.wilcoxon(long, dv="v", within="cond", subject="i", levels=["y", "x"])
    assert flipped.loc[0, "z"] == pytest.approx(-res.loc[0, "z"])


def test_options_are_keyword_only(study):
    with pytest.raises(TypeError):
        es.friedman(study, "response", "condition", "participant")  # type: ignore[misc]


@pytest.mark.parametrize("call,match", [
    (lambda d: es.friedman(d.to_dict(), **KW),
     r"The 'data' parameter of friedman must be a pandas DataFrame\. Got 'dict' instead\."),
    (lambda d: es.friedman(d, dv="score", within="condition", subject="participant"),
     r"The 'dv' parameter of friedman must be a column of data .* Got 'score' instead\."),
    (lambda d: es.posthoc(d, **KW, correction="sidak"),
     r"The 'correction' parameter of posthoc must be one of .* Got 'sidak' instead\."),
    (lambda d: es.posthoc(d, **KW, missing="drop"),
     r"The 'missing' parameter of posthoc must be one of \('pairwise', 'listwise'\)\. "
     r"Got 'drop' instead\."),
    (lambda d: es.posthoc(d, **KW, posthoc_requires_omnibus="yes"),
     r"The 'posthoc_requires_omnibus' parameter of posthoc must be a bool"),
    (lambda d: es.posthoc(d, **KW, alpha=5),
     r"The 'alpha' parameter of posthoc must be a float in the open interval \(0, 1\)"),
    (lambda d: es.wilcoxon(d, **KW, by=["scenario", "item"]),
     r"The 'within' parameter of wilcoxon must name a column with exactly 2 levels"),
    (lambda d: es.friedman(d, **KW, by="group"),
     r"The 'by' parameter of friedman must be a column of data"),
    (lambda d: es.friedman(d, **KW, by=["scenario", "item"], levels=["baseline", "eva-o"]),
     r"data row \d+, column 'condition': 'eva-g' is not among the levels"),
])
def test_parameter_errors(study, call, match):
    with pytest.raises(AnalysisError, match=match) as info:
        call(study)
    assert info.value.bad_input


def test_data_errors_name_the_row(study):
    bad = study.astype({"response": object})
    bad.loc[7, "response"] = "seven"
    with pytest.raises(AnalysisError, match=r"data row 8, column 'response': 'seven'"):
        es.friedman(bad, **KW, by=["scenario", "item"])
    with pytest.raises(AnalysisError, match=r"data rows 1 and \d+: two answers"):
        es.friedman(pd.concat([study, study.iloc[[0]]], ignore_index=True), **KW,
                    by=["scenario", "item"])
