"""The report's numbers are the CSV tables' values rounded half up, as a spreadsheet rounds them.

Found in a walkthrough: with 8 participants, ``descriptives.csv`` held means of 6.125 and
4.375 and ``report.md`` printed them as 6.12 and 4.38 (binary round-half-even), so half of the
ties disagreed with the CSV rounded by hand or in a spreadsheet (6.13).
"""

from __future__ import annotations

import csv
from decimal import ROUND_HALF_UP, Decimal

import pytest
from click.testing import CliRunner

from evakit.cli import cli
from evakit.report.tables import format_number, format_p


@pytest.mark.parametrize(("x", "decimals", "text"), [
    (6.125, 2, "6.13"), (5.625, 2, "5.63"), (4.375, 2, "4.38"), (-2.125, 2, "-2.13"),
    (4.025, 2, "4.03"),      # binary 4.02499...; the CSV cell says 4.025
    (2.0, 2, "2.00"), (0.6255, 3, "0.626"), (1e20, 2, "100000000000000000000.00"),
])
def test_format_number_rounds_the_decimal_half_up(x, decimals, text):
    assert format_number(x, decimals) == text


def test_format_p_rounds_the_decimal_half_up():
    assert format_p(0.0125) == "0.013"
    assert format_p(0.0445) == "0.045"   # binary 0.04449999...; f"{:.3f}" gave 0.044
    assert format_p(0.0004) == "<.001"


def _half_up(value: str, decimals: int = 2) -> str:
    return str(Decimal(value).quantize(Decimal(1).scaleb(-decimals), rounding=ROUND_HALF_UP))


def test_report_means_agree_with_descriptives_csv(tmp_path):
    # 8 participants, one scenario x item, three conditions: means 49/8, 35/8 and 4
    answers = {"a": [7, 6, 6, 6, 6, 6, 6, 6], "b": [5, 4, 4, 4, 5, 4, 5, 4],
               "c": [4, 4, 4, 4, 4, 4, 4, 4]}
    path = tmp_path / "answers.csv"
    with path.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["participant", "scenario", "condition", "item", "response"])
        for cond, values in answers.items():
            for p, v in enumerate(values, 1):
                w.writerow([f"P{p}", "room", cond, "Q1", v])
    out = tmp_path / "rep"
    result = CliRunner().invoke(cli, ["analyze", str(path), "-o", str(out)])
    assert result.exit_code == 0, result.output
    with (out / "descriptives.csv").open() as f:
        means = {row["condition"]: row["mean"] for row in csv.DictReader(f)}
    assert means["a"] == "6.125" and means["b"] == "4.375"
    report = (out / "report.md").read_text()
    row = next(line for line in report.splitlines()
               if line.startswith("| Q1 |") and "[" in line)
    printed = [cell.split(" [")[0].strip() for cell in row.strip("|").split("|")[1:]]
    assert printed == [_half_up(means[c]) for c in ("a", "b", "c")] == ["6.13", "4.38", "4.00"]
