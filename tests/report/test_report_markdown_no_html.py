"""report.md carries no raw HTML from the data: ids that look like tags are escaped.

Found in a walkthrough: ``evakit analyze`` on a CSV whose scenario was
``<img src=x onerror=alert(1)>`` wrote that tag verbatim into report.md's tables (report.html
escaped it), and Markdown viewers render raw HTML.
"""

from __future__ import annotations

import csv

from click.testing import CliRunner

from evakit.cli import cli
from evakit.report.tables import md_text

TAG = "<img src=x onerror=alert(1)>"


def test_md_text_escapes_tag_starts_only():
    assert md_text(TAG) == "&lt;img src=x onerror=alert(1)>"
    assert md_text("</b><!-- x --><?php") == "&lt;/b>&lt;!-- x -->&lt;?php"
    assert md_text("p < 0.05; <.001; a<b") == "p < 0.05; <.001; a&lt;b"


def test_analyze_report_md_has_no_tag_from_the_data(tmp_path):
    path = tmp_path / "answers.csv"
    with path.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["participant", "scenario", "condition", "item", "response"])
        for p in range(1, 9):
            for c, v in (("a", 6), ("b", 3), ("c", 4)):
                w.writerow([f"P{p}", TAG, c, "<b>Q1</b>", v + (p % 3 == 0)])
    out = tmp_path / "rep"
    result = CliRunner().invoke(cli, ["analyze", str(path), "-o", str(out)])
    assert result.exit_code == 0, result.output
    md = (out / "report.md").read_text()
    assert "<img" not in md and "<b>" not in md
    assert "&lt;img src=x onerror=alert(1)>" in md and "&lt;b>Q1&lt;/b>" in md
    assert "<.001" in md or "p < 0.05" in md   # the report's own text is unchanged
    assert TAG not in (out / "report.html").read_text()   # (its figures are <img> tags)
