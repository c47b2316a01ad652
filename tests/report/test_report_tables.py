"""Paper-layout tables: number formatting, Table 3 / 5 layouts (NA cells), Table 4 reproduction."""

from __future__ import annotations

import pandas as pd
import pytest
from report_data import EMOTIONS, TABLE4_COUNTS

from evakit.report.spec import ReportSpec
from evakit.report.tables import (
    NA,
    confusion_table,
    format_p,
    friedman_table,
    overall_accuracy_text,
    pair_order,
    percent_text,
    round_half_up,
    wilcoxon_table,
)

CONDS = ("baseline", "eva-o", "eva-g")
NAMES = {"baseline": "Baseline", "eva-o": "EVA-O", "eva-g": "EVA-G", "crossing": "Crossing",
         "garden": "Garden", **{e: e.capitalize() for e in EMOTIONS}}


def _spec(**kw) -> ReportSpec:
    base = dict(title="t", scenarios=("crossing", "garden"), conditions=CONDS,
                items=("Q1", "Q2"), emotions=EMOTIONS, names=NAMES)
    base.update(kw)
    return ReportSpec(**base)


def _counts() -> pd.DataFrame:
    return pd.DataFrame([TABLE4_COUNTS[e] for e in EMOTIONS], index=list(EMOTIONS),
                        columns=list(EMOTIONS))


@pytest.mark.parametrize(
    ("p", "text"),
    [(0.01234, "0.012"), (0.0175, "0.018"), (0.001, "0.001"), (0.000999, "<.001"),
     (0.0, "<.001"), (1.0, "1.000"), (float("nan"), "–"), (None, "–")],
)
def test_format_p(p, text):
    assert format_p(p) == text


def test_percent_is_rounded_half_up_from_the_exact_fraction():
    # 1/32 = 3.125 %: binary floating point with round-half-even would print 3.12.
    assert f"{100 / 32:.2f}" == "3.12"
    assert percent_text(1, 32) == "3.13"
    assert percent_text(29, 48) == "60.42"  # 60.41666...
    assert percent_text(2, 48) == "4.17"  # 4.1666...
    assert percent_text(0, 48) == "0.00"
    assert percent_text(1, 0) == "–"
    assert round_half_up(2.5, 0) == "3"


def test_pair_order_is_the_papers():
    # Table 5 of the paper: Baseline vs EVA-O, EVA-O vs EVA-G, Baseline vs EVA-G.
    assert pair_order(CONDS) == [("baseline", "eva-o"), ("eva-o", "eva-g"),
                                 ("baseline", "eva-g")]
    assert len(pair_order(("a", "b", "c", "d"))) == 6


def _friedman_frame():
    return pd.DataFrame(
        [("crossing", "Q1", 30, 9.75, 2, 0.0076, 0.16, True),
         ("crossing", "Q2", 30, 19.58, 2, 0.00006, 0.33, True),
         ("garden", "Q1", 30, 4.67, 2, 0.0968, 0.08, False),
         ("garden", "Q2", 30, 26.45, 2, 0.0000018, 0.44, True)],
        columns=["scenario", "item", "n", "chi2", "df", "p", "kendall_w", "significant"],
    )


def _wilcoxon_frame():
    rows = []
    fr = _friedman_frame().set_index(["scenario", "item"])
    p_of = {("baseline", "eva-o"): 0.018, ("baseline", "eva-g"): 0.005, ("eva-o", "eva-g"): 0.323}
    for (s, q), r in fr.iterrows():
        for (a, b), p in p_of.items():  # combinations order, as evakit.stats writes it
            rows.append(dict(scenario=s, item=q, a=a, b=b, n=30, statistic=100.0, z=-2.0, p=p,
                             p_bonferroni=min(1, 3 * p), effect_size_r=-0.3, rank_biserial=-0.4,
                             omnibus_significant=bool(r["significant"]),
                             significant=bool(r["significant"]) and p < 0.05 / 3))
    return pd.DataFrame(rows)


def test_friedman_table_layout():
    t = friedman_table(_friedman_frame(), _spec())
    assert t.groups == (("Crossing", 2), ("Garden", 2))
    assert t.columns == ("χ²", "p", "χ²", "p")
    assert t.rows == ("Q1", "Q2")
    assert t.cell("Q1", "χ²", "Crossing") == "9.75"
    assert t.cell("Q1", "p", "Crossing") == "0.008"
    assert t.cell("Q2", "p", "Garden") == "<.001"
    assert t.mark("Q1", "p", "Crossing") == "sig"
    assert t.mark("Q1", "p", "Garden") == ""
    frame = t.to_frame()
    assert frame.loc["Q1", ("Garden", "χ²")] == "4.67"


def test_wilcoxon_table_na_where_the_omnibus_is_not_significant():
    t = wilcoxon_table(_wilcoxon_frame(), _spec())
    assert t.columns[:3] == ("Baseline vs EVA-O", "EVA-O vs EVA-G", "Baseline vs EVA-G")
    # garden Q1: Friedman p = 0.097 -> every pair NA (the paper's Table 5, garden Q1).
    for col in t.columns[:3]:
        assert t.cell("Q1", col, "Garden") == NA
        assert t.mark("Q1", col, "Garden") == "na"
    assert t.cell("Q1", "Baseline vs EVA-O", "Crossing") == "0.018"
    assert t.mark("Q1", "Baseline vs EVA-O", "Crossing") == ""  # 0.018 > 0.05 / 3
    assert t.cell("Q1", "Baseline vs EVA-G", "Crossing") == "0.005"
    assert t.mark("Q1", "Baseline vs EVA-G", "Crossing") == "sig"
    assert "0.05/3 = 0.017" in t.caption
    md = t.markdown()
    assert "| Q1 | 0.018 | 0.323 | **0.005** | NA | NA | NA |" in md
    html = t.html()
    assert '<th colspan="3" class="group">Garden</th>' in html
    assert '<td class="na gs">NA</td>' in html


def test_wilcoxon_table_without_the_omnibus_gate_shows_every_p():
    t = wilcoxon_table(_wilcoxon_frame(), _spec(posthoc_requires_omnibus=False))
    assert t.cell("Q1", "Baseline vs EVA-G", "Garden") == "0.005"


def test_table4_reproduces_the_paper_digit_for_digit(paper_tables_or_none):
    t = confusion_table(_counts(), _spec())
    # The paper's Table 4 (../shared/data/paper_tables/table4_confusion_percent.csv).
    paper = {
        "happy": ("60.41", "4.17", "4.17", "31.25"),
        "angry": ("18.75", "52.08", "0.00", "29.17"),
        "sad": ("0.00", "0.00", "100.00", "0.00"),
        "neutral": ("8.33", "4.17", "16.67", "70.83"),
    }
    if paper_tables_or_none is not None:
        csv = pd.read_csv(paper_tables_or_none / "table4_confusion_percent.csv", dtype=str)
        assert {r["desired"]: tuple(r[list(EMOTIONS)]) for _, r in csv.iterrows()} == paper
    for d in EMOTIONS:
        for r, text in zip(EMOTIONS, paper[d], strict=True):
            # 29/48 = 60.41666...% prints 60.41: the row is made to sum to 100.00.
            assert t.cell(d.capitalize(), r.capitalize()) == text, (d, r)
        assert t.cell(d.capitalize(), "n") == "48"
    assert overall_accuracy_text(_counts(), _spec()) == "70.83"  # 136/192, Section 5.5


def test_table4_rounding_matches_the_stats_display_rules():
    from evakit.stats.identification_accuracy import display_percent

    t = confusion_table(_counts(), _spec())
    half_up = display_percent(_counts(), rule="half_up")
    paper_rule = display_percent(_counts(), rule="sum_to_100")
    for d in EMOTIONS:
        for r in EMOTIONS:
            assert t.cell(d.capitalize(), r.capitalize()) == paper_rule.loc[d, r]
    # Plain half-up rounding would print 60.42; the paper's 60.41 is the row summing to 100.00.
    assert half_up.loc["happy", "happy"] == "60.42"
    assert paper_rule.loc["happy", "happy"] == "60.41"


def test_empty_classes_are_kept_in_the_confusion_table():
    counts = pd.DataFrame([[3, 1], [0, 2]], index=["happy", "sad"], columns=["happy", "sad"])
    t = confusion_table(counts, _spec())
    assert t.rows == ("Happy", "Angry", "Sad", "Neutral")
    assert t.cell("Angry", "Happy") == "–"  # never shown: no answers, no percentage
    assert t.cell("Angry", "n") == "0"
    assert t.cell("Happy", "Happy") == "75.00"
