"""Issue 18 in the report: one Bonferroni everywhere, the notes R would give, the participants
of each test, the binomial test's alternative. Expected numbers: R 4.2.2 (the fixtures of
tests/reference/, made by make_stats_reference.R)."""

from __future__ import annotations

import json
from pathlib import Path

import pandas as pd
import pytest
from report_data import table4_identification

from evakit.report.build import build_report
from evakit.report.spec import spec_from_data

REF = Path(__file__).resolve().parents[1] / "reference"


def _report(tmp_path, cells, identification=None, **settings):
    responses = pd.read_csv(REF / "edge_responses.csv")
    responses = responses[responses["item"].isin(cells)].reset_index(drop=True)
    spec = spec_from_data(responses, identification).with_settings(
        bootstrap_resamples=100, **settings)
    build_report(responses, identification, spec=spec, out_dir=tmp_path)
    md = (tmp_path / "report.md").read_text()
    return md, json.loads((tmp_path / "report.json").read_text())


def test_issue_18_example_one_bonferroni_in_every_file(tmp_path):
    md, js = _report(tmp_path, ["nan_pair"])
    wx = pd.read_csv(tmp_path / "wilcoxon.csv", keep_default_na=False, na_values=[""])
    row = wx.set_index(["a", "b"]).loc[("baseline", "eva-g")]
    assert row["p"] == pytest.approx(0.023410596161116702, rel=1e-9)  # R wilcox.test
    assert row["p_bonferroni"] == pytest.approx(0.046821192322233404, rel=1e-9)  # R p.adjust
    assert bool(row["significant"])
    untested = wx.set_index(["a", "b"]).loc[("baseline", "eva-o")]
    assert pd.isna(untested["p"]) and pd.isna(untested["statistic"])
    assert untested["note"].startswith("not tested: all 12 differences are zero")
    # report.md: the details table's adjusted p is the CSV's; Table 5 bolds the raw p and its
    # caption says m = 2 for this cell
    assert "| 0.023 | 0.047 |" in md
    t5 = md[md.index("**Table 5."):md.index("## Emotion") if "## Emotion" in md else None]
    assert "| nan_pair | – | **0.023** | **0.023** |" in t5
    assert "p < 0.05/2 = 0.025 (m = 2)" in t5
    assert "m = 2 in every cell" in md
    assert js["correction_families"] == [{"scenario": "edge", "item": "nan_pair", "pairs": 3,
                                          "m": 2}]
    assert any("all 12 differences are zero" in line for line in js["not_computed"])
    html = (tmp_path / "report.html").read_text()
    assert "p &lt; 0.05/2 = 0.025 (m = 2)" in html and "m = 2 in every cell" in html


def test_refused_tests_and_why_exact_was_not_possible(tmp_path):
    md, js = _report(tmp_path, ["one_block", "large_n", "missing_mix"])
    fr = pd.read_csv(tmp_path / "friedman.csv", keep_default_na=False, na_values=[""])
    one = fr.set_index("item").loc["one_block"]
    assert pd.isna(one["chi2"]) and pd.isna(one["p"]) and pd.isna(one["kendall_w"])
    assert "R's friedman.test stops" in one["note"]
    assert "Friedman edge one_block: not tested: 1 complete participant(s)" in md
    assert 'R warns: "cannot compute exact p-value with ties"' in md
    assert "Exact was not used in 3 pairs with 50 or more non-zero differences" in md
    methods = pd.read_csv(tmp_path / "p_methods.csv", keep_default_na=False)
    assert list(methods.columns) == ["scenario", "item", "test", "a", "b", "method",
                                     "participants", "computed", "exact", "ties", "zeros"]
    large = methods[(methods["item"] == "large_n") & (methods["test"] == "wilcoxon")]
    assert large["method"].str.contains(">= 50").all()
    assert any("Participants per test" in line for line in js["method_notes"])


@pytest.mark.parametrize("missing", ["pairwise", "listwise"])
def test_missing_answers_setting_and_participants_per_test(tmp_path, missing):
    md, js = _report(tmp_path, ["missing_mix"], missing=missing)
    want = pd.read_csv(REF / "edge_wilcoxon.csv", keep_default_na=False, na_values=["NA"])
    want = want[(want["item"] == "missing_mix") & (want["missing"] == missing)]
    wx = pd.read_csv(tmp_path / "wilcoxon.csv")
    assert wx["p"].to_numpy() == pytest.approx(want["p"].to_numpy(), rel=1e-9)
    assert js["settings"]["missing"] == missing
    assert f"Missing answers: {missing}" in md
    line = ("edge missing_mix: 30 participants answered; the Friedman test used 19 (an answer "
            "in every condition); the Wilcoxon pairs used ")
    assert line in md
    counts = "baseline-eva-o 23, baseline-eva-g 21, eva-o-eva-g 23" if missing == "pairwise" \
        else "baseline-eva-o 19, baseline-eva-g 19, eva-o-eva-g 19"
    assert counts in md


@pytest.mark.parametrize("alternative,r_call", [
    ("greater", 'alternative = "greater"'), ("two-sided", 'alternative = "two.sided"')])
def test_binomial_alternative_is_stated(tmp_path, alternative, r_call):
    ident = table4_identification()
    md, js = _report(tmp_path, ["nan_pair"], ident, binomial_alternative=alternative)
    misc = pd.read_csv(REF / "misc_results.csv").set_index("check")["value"]
    r_key = "greater" if alternative == "greater" else "two.sided"
    assert js["identification"]["binomial_test"]["p"] == pytest.approx(
        misc[f"binom_136_192_0.25_{r_key}"], rel=1e-9)
    assert f"R binom.test(136, 192, 0.25, {r_call})" in md
    side = "one-sided, H1: accuracy greater" if alternative == "greater" else "two-sided, H1"
    assert side in md
    assert "k = 4 emotions from evakit's emotion list" in md
