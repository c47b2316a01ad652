"""The paper's tables must hold every row the paper printed before any comparison is built.

Found in a walkthrough: a ``table4_confusion_percent.csv`` without its ``happy`` row gave a
report "beside the paper" with `–` for the paper's happy row and an agreement count over 12
cells instead of 16, exit 0, although the comparison is documented never to be built on part
of a table.
"""

from __future__ import annotations

import shutil

import pytest

from evakit.errors import AnalysisError
from evakit.report.paper import check_complete, load_paper_tables


def _copy(src, tmp_path):
    dst = tmp_path / "paper_tables"
    shutil.copytree(src, dst)
    return dst


def _drop_line(path, number):
    lines = path.read_text().splitlines()
    path.write_text("\n".join(lines[:number - 1] + lines[number:]) + "\n")


@pytest.mark.parametrize(("name", "line", "pattern"), [
    ("table4_confusion_percent.csv", 2, r"1 row\(s\) missing \(happy\)"),
    ("table3_friedman.csv", 2, r"1 row\(s\) missing \(crossing/Q1\)"),
    ("table5_wilcoxon.csv", 61, r"1 row\(s\) missing \(scifi/Q5/baseline/eva-g\)"),
])
def test_a_missing_row_is_refused(paper_tables_dir, tmp_path, name, line, pattern):
    directory = _copy(paper_tables_dir, tmp_path)
    _drop_line(directory / name, line)
    with pytest.raises(AnalysisError, match=pattern) as info:
        check_complete(load_paper_tables(directory))
    assert str(directory / name) in info.value.message and info.value.exit_code == 2


def test_a_row_the_paper_did_not_print_is_refused(paper_tables_dir, tmp_path):
    directory = _copy(paper_tables_dir, tmp_path)
    path = directory / "table3_friedman.csv"
    path.write_text(path.read_text().replace("scifi,Q1,", "scifi,Q6,", 1))
    with pytest.raises(AnalysisError, match=r"1 row\(s\) missing \(scifi/Q1\) and 1 row\(s\) "
                                            r"the paper did not print \(scifi/Q6\)"):
        check_complete(load_paper_tables(directory))


def test_the_paper_s_own_tables_are_complete(paper_tables_dir):
    tables = check_complete(load_paper_tables(paper_tables_dir))
    assert (len(tables.table3), len(tables.table4), len(tables.table5)) == (20, 4, 60)
