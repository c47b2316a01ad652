"""The identification task on the answers behind the paper's Table 4.

Counts from ../shared/data/paper_tables/README.md (48 answers per desired emotion):
happy 29/2/2/15, angry 9/25/0/14, sad 0/0/48/0, neutral 4/2/8/34, overall 136/192 = 70.83 %.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from evakit.errors import AnalysisError
from evakit.stats.identification_accuracy import (
    analyze_identification,
    cohen_kappa,
    display_percent,
)

LABELS = ("happy", "angry", "sad", "neutral")
TABLE4_COUNTS = {
    "happy": (29, 2, 2, 15),
    "angry": (9, 25, 0, 14),
    "sad": (0, 0, 48, 0),
    "neutral": (4, 2, 8, 34),
}
# Table 4 of the paper as printed (row percentages).
TABLE4_PRINTED = [
    ["60.41", "4.17", "4.17", "31.25"],
    ["18.75", "52.08", "0.00", "29.17"],
    ["0.00", "0.00", "100.00", "0.00"],
    ["8.33", "4.17", "16.67", "70.83"],
]
REF = Path(__file__).resolve().parents[1] / "reference"


def table4_answers(shuffle_seed: int = 0) -> pd.DataFrame:
    rows = []
    for desired, counts in TABLE4_COUNTS.items():
        for response, c in zip(LABELS, counts, strict=True):
            rows += [(desired, response)] * c
    df = pd.DataFrame(rows, columns=["emotion", "response"])
    df = df.sample(frac=1.0, random_state=shuffle_seed).reset_index(drop=True)
    df.insert(0, "participant", [f"P{i // 8 + 1:02d}" for i in range(len(df))])
    df.insert(1, "agent", [f"id{i % 8 + 1:02d}" for i in range(len(df))])
    return df


def test_counts_and_order_follow_labels():
    res = analyze_identification(table4_answers(), labels=LABELS)
    assert list(res.counts.index) == list(LABELS)
    assert list(res.counts.columns) == list(LABELS)
    np.testing.assert_array_equal(res.counts.to_numpy(), np.array(list(TABLE4_COUNTS.values())))


def test_paper_percentages_printed_exactly():
    res = analyze_identification(table4_answers(), labels=LABELS)
    assert res.display_percent().to_numpy().tolist() == TABLE4_PRINTED


def test_plain_rounding_differs_only_in_happy_happy():
    res = analyze_identification(table4_answers(), labels=LABELS)
    plain = res.display_percent(rule="half_up").to_numpy()
    diff = np.argwhere(plain != np.array(TABLE4_PRINTED))
    assert diff.tolist() == [[0, 0]]
    assert plain[0, 0] == "60.42"
    assert res.percent.loc["happy", "happy"] == pytest.approx(100 * 29 / 48)


def test_paper_table_file_agrees(paper_tables_dir):
    paper = pd.read_csv(paper_tables_dir / "table4_confusion_percent.csv", index_col="desired")
    res = analyze_identification(table4_answers(), labels=LABELS)
    shown = res.display_percent().astype(float)
    np.testing.assert_allclose(shown.to_numpy(), paper.loc[list(LABELS), list(LABELS)].to_numpy())


def test_accuracy_and_overall():
    res = analyze_identification(table4_answers(), labels=LABELS)
    acc = res.accuracy.set_index("emotion")
    assert list(acc.index) == [*LABELS, "overall"]
    assert acc.loc["overall", "n"] == 192 and acc.loc["overall", "correct"] == 136
    assert f"{acc.loc['overall', 'accuracy']:.2f}" == "70.83"
    assert acc.loc["sad", "accuracy"] == 100.0
    assert res.chance == 0.25


def test_binomial_against_r():
    # R: binom.test(136, 192, 0.25, alternative = "greater") (tests/reference/misc_results.csv)
    misc = pd.read_csv(REF / "misc_results.csv").set_index("check")["value"]
    res = analyze_identification(table4_answers(), labels=LABELS)
    assert res.binomial_p == pytest.approx(misc["binom_136_192_0.25_greater"], rel=1e-9)
    two = analyze_identification(table4_answers(), labels=LABELS, alternative="two-sided")
    assert two.binomial_p == pytest.approx(misc["binom_136_192_0.25_two.sided"], rel=1e-9)


def test_kappa_matches_sklearn():
    from sklearn.metrics import cohen_kappa_score

    df = table4_answers()
    res = analyze_identification(df, labels=LABELS)
    want = cohen_kappa_score(df["emotion"], df["response"], labels=list(LABELS))
    assert res.kappa == pytest.approx(want, rel=1e-12)
    # by hand: p_o = 136/192, p_e = sum(row * col) / 192^2
    assert cohen_kappa(np.eye(3) * 5) == 1.0


def test_empty_classes_are_kept():
    df = pd.DataFrame({"emotion": ["happy", "happy", "sad"], "response": ["happy", "sad", "sad"]})
    res = analyze_identification(df, labels=LABELS)
    assert res.counts.shape == (4, 4)
    assert res.counts.loc["angry"].sum() == 0
    assert res.percent.loc["angry"].isna().all()
    acc = res.accuracy.set_index("emotion")
    assert acc.loc["angry", "n"] == 0 and np.isnan(acc.loc["angry", "accuracy"])
    assert (res.display_percent().loc["angry"] == "").all()


def test_unknown_label_names_row_and_column():
    df = pd.DataFrame({"emotion": ["happy", "happy"], "response": ["happy", "joyful"]})
    with pytest.raises(AnalysisError, match=r"row 2, column 'response': 'joyful'") as e:
        analyze_identification(df, labels=LABELS)
    assert e.value.exit_code == 2


def test_missing_values_and_columns_are_errors():
    df = pd.DataFrame({"emotion": ["happy", None], "response": ["happy", "sad"]})
    with pytest.raises(AnalysisError, match=r"row 2, column 'emotion': empty"):
        analyze_identification(df, labels=LABELS)
    with pytest.raises(AnalysisError, match="lack the column"):
        analyze_identification(pd.DataFrame({"emotion": ["happy"]}), labels=LABELS)
    with pytest.raises(AnalysisError, match="'labels' parameter"):
        analyze_identification(df, labels=["happy"])
    with pytest.raises(AnalysisError, match="'alternative' parameter"):
        analyze_identification(df, labels=LABELS, alternative="bigger")


def test_display_percent_rules_and_errors():
    c = pd.DataFrame([[1, 1, 1]])
    assert display_percent(c, rule="half_up").iloc[0].tolist() == ["33.33"] * 3
    assert display_percent(c).iloc[0].tolist() == ["33.34", "33.33", "33.33"]
    # half-up on exact halves (12.5 -> 13, 87.5 -> 88), in integers; then the excess of 1 comes
    # off the largest entry
    assert display_percent(pd.DataFrame([[1, 7]]), decimals=0).iloc[0].tolist() == ["13", "87"]
    assert display_percent(pd.DataFrame([[1, 7]]), decimals=0, rule="half_up").iloc[0].tolist() \
        == ["13", "88"]
    with pytest.raises(AnalysisError, match="'rule' parameter"):
        display_percent(c, rule="floor")
