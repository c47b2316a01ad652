"""Edge cases against R 4.2.2 (issue 18): tests R refuses, NaN pairs in a correction family,
listwise vs pairwise missing answers, the identification task with an emotion never answered
or never shown.

Every expected number comes from the fixtures written by tests/reference/make_stats_reference.R
(``edge_*.csv``: ``friedman.test``, ``wilcox.test(paired = TRUE)`` with the warnings R gave,
``p.adjust``; ``identification_*.csv``: ``table``, ``binom.test``, Cohen's kappa from the
table).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from evakit.stats import posthoc
from evakit.stats.analysis import analyze_responses
from evakit.stats.identification_accuracy import analyze_identification

REF = Path(__file__).resolve().parents[1] / "reference"
RTOL = 1e-9
CONDS = ["baseline", "eva-o", "eva-g"]
EMOTIONS = ["happy", "angry", "sad", "neutral"]


@pytest.fixture(scope="module")
def edge_responses():
    return pd.read_csv(REF / "edge_responses.csv")


@pytest.fixture(scope="module")
def r_wilcoxon():
    return pd.read_csv(REF / "edge_wilcoxon.csv", keep_default_na=False, na_values=["NA"])


def _analysis(edge_responses, missing):
    return analyze_responses(edge_responses, conditions=CONDS, missing=missing,
                             bootstrap_resamples=100)


@pytest.mark.parametrize("missing", ["pairwise", "listwise"])
def test_wilcoxon_pairs_and_their_family_match_r(edge_responses, r_wilcoxon, missing):
    res = _analysis(edge_responses, missing)
    want = r_wilcoxon[r_wilcoxon["missing"] == missing].reset_index(drop=True)
    got = res.wilcoxon
    assert list(got["item"]) == list(want["item"]) and list(got["b"]) == list(want["b"])
    assert list(got["n"]) == list(want["n"])
    participants = res.methods.loc[res.methods["test"] == "wilcoxon", "participants"]
    assert list(participants) == list(want["pairs"])
    for col_got, col_want in (("p", "p"), ("p_bonferroni", "p_bonferroni")):
        np.testing.assert_allclose(got[col_got], want[col_want], rtol=RTOL, equal_nan=True)
    holm = analyze_responses(edge_responses, conditions=CONDS, missing=missing,
                             correction="holm", bootstrap_resamples=100)
    np.testing.assert_allclose(holm.p_adjusted, want["p_holm"], rtol=RTOL, equal_nan=True)
    tested = want["p"].notna()
    # R's V where R gives a p-value; no statistic (NaN) and a reason where it does not
    np.testing.assert_allclose(got.loc[tested, "statistic"], want.loc[tested, "V"], rtol=RTOL)
    assert got.loc[~tested, "statistic"].isna().all()
    assert (got.loc[~tested, "note"].str.startswith("not tested")).all()
    assert (got.loc[tested, "note"] == "").all()
    # the family: m = the pairs R's p.adjust counts (NA dropped)
    m = want.groupby("item", sort=False)["m"].first()
    assert res.families.set_index("item")["m"].to_dict() == m.to_dict()
    # significant is the adjusted p against alpha, gated by the Friedman test
    expect = (got["p_bonferroni"] < 0.05) & got["omnibus_significant"]
    assert (got["significant"] == expect).all()


def test_why_exact_was_not_possible_repeats_r_warnings(edge_responses, r_wilcoxon):
    res = _analysis(edge_responses, "pairwise")
    want = r_wilcoxon[r_wilcoxon["missing"] == "pairwise"].reset_index(drop=True)
    methods = res.methods[res.methods["test"] == "wilcoxon"].reset_index(drop=True)
    checked = 0
    for (_, w), how in zip(want.iterrows(), methods["method"], strict=True):
        if w["n"] == 0:
            continue
        for warning in filter(None, str(w["r_warning"]).split("; ")):
            assert warning in how
            checked += 1
        if not w["r_warning"]:
            assert "R warns" not in how
    assert checked >= 10
    large = methods[res.wilcoxon["item"] == "large_n"]["method"]
    assert large.str.contains("n = 60 >= 50|n = 58 >= 50").all()


def test_no_pair_and_all_zero_notes_say_what_r_does(edge_responses, r_wilcoxon):
    res = _analysis(edge_responses, "pairwise").wilcoxon.set_index(["item", "a", "b"])
    assert "all 12 differences are zero" in res.loc[("nan_pair", "baseline", "eva-o"), "note"]
    assert "not enough (non-missing) 'x' observations" in res.loc[
        ("no_block", "baseline", "eva-g"), "note"]
    r_err = r_wilcoxon.set_index(["missing", "item", "a", "b"]).loc[
        ("pairwise", "no_block", "baseline", "eva-g"), "r_error"]
    assert r_err == "not enough (non-missing) 'x' observations"


def test_friedman_cells_match_r_and_refused_ones_have_a_note(edge_responses):
    want = pd.read_csv(REF / "edge_friedman.csv", keep_default_na=False, na_values=["NA"])
    got = _analysis(edge_responses, "pairwise").friedman
    assert list(got["item"]) == list(want["item"])
    assert list(got["n"]) == list(want["n"])
    np.testing.assert_allclose(got["chi2"], want["chi2"], rtol=RTOL, equal_nan=True)
    np.testing.assert_allclose(got["p"], want["p"], rtol=RTOL, equal_nan=True)
    g = got.set_index("item")
    # one complete block: R stops, evakit gives no numbers and says why
    assert want.set_index("item").loc["one_block", "r_error"] == (
        "dim(X) must have a positive length")
    assert np.isnan(g.loc["one_block", "kendall_w"])
    assert "1 complete participant(s)" in g.loc["one_block", "note"]
    assert "R's friedman.test stops" in g.loc["one_block", "note"]
    assert "0 complete participant(s)" in g.loc["no_block", "note"]
    assert "same answer in every condition" in g.loc["constant", "note"]
    assert not g.loc[["one_block", "no_block", "constant"], "significant"].any()
    assert (g.loc[["nan_pair", "missing_mix", "large_n"], "note"] == "").all()


def test_listwise_descriptives_use_the_complete_participants(edge_responses):
    pw = _analysis(edge_responses, "pairwise").descriptives.set_index(["item", "condition"])
    lw = _analysis(edge_responses, "listwise").descriptives.set_index(["item", "condition"])
    assert pw.loc[("missing_mix", "baseline"), "n"] == 25
    assert (lw.loc["missing_mix", "n"] == 19).all()  # R: sum(complete.cases(m)) = 19


def test_issue_18_example_one_bonferroni_everywhere(edge_responses):
    """baseline = eva-o, so that pair has p = NaN and the family has m = 2 (R's p.adjust)."""
    cell = edge_responses[edge_responses["item"] == "nan_pair"]
    res = analyze_responses(cell, conditions=CONDS, bootstrap_resamples=100)
    w = res.wilcoxon.set_index(["a", "b"])
    row = w.loc[("baseline", "eva-g")]
    assert row["p"] == pytest.approx(0.023410596161116702, rel=RTOL)  # R wilcox.test
    assert row["p_bonferroni"] == pytest.approx(0.046821192322233404, rel=RTOL)  # R p.adjust
    assert bool(row["significant"])
    np.testing.assert_allclose(res.p_adjusted, res.wilcoxon["p_bonferroni"], equal_nan=True)
    assert int(res.families.loc[0, "m"]) == 2
    assert np.isnan(w.loc[("baseline", "eva-o"), "p_bonferroni"])
    frame = posthoc(cell, dv="response", within="condition", subject="participant",
                    by=["scenario", "item"], levels=CONDS)
    pd.testing.assert_frame_equal(frame, res.wilcoxon)


@pytest.mark.parametrize("dataset", ["never_neutral", "never_shown_sad"])
def test_identification_chance_and_axes_come_from_the_labels(dataset):
    inputs = pd.read_csv(REF / "identification_inputs.csv")
    want = pd.read_csv(REF / "identification_results.csv")
    want = want[want["dataset"] == dataset].set_index("check")["value"]
    df = inputs[inputs["dataset"] == dataset]
    greater = analyze_identification(df, labels=EMOTIONS)
    two = analyze_identification(df, labels=EMOTIONS, alternative="two-sided")
    assert greater.chance == want["chance"] == 0.25
    assert list(greater.counts.index) == EMOTIONS == list(greater.counts.columns)
    counts = [want[f"count_{d}_{r}"] for d in EMOTIONS for r in EMOTIONS]
    assert greater.counts.to_numpy().ravel().tolist() == counts
    assert greater.kappa == pytest.approx(want["kappa"], rel=RTOL)
    assert greater.binomial_p == pytest.approx(want["binom_greater"], rel=RTOL)
    assert two.binomial_p == pytest.approx(want["binom_two.sided"], rel=RTOL)
