"""``evakit analyze``: an identification answer with an unknown emotion names its own file.

Found in a walkthrough: the error named the questionnaire file (``responses.csv: identification
answer 97 ...``), so the user looked for the bad row in the wrong file.
"""

from __future__ import annotations

import csv

from click.testing import CliRunner

from evakit.cli import cli


def test_unknown_emotion_names_the_identification_file(tmp_path):
    answers = tmp_path / "answers.csv"
    with answers.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["participant", "scenario", "condition", "item", "response"])
        for p in range(1, 5):
            for c, v in (("a", 5), ("b", 3)):
                w.writerow([f"P{p}", "room", c, "Q1", v + p % 2])
    ident = tmp_path / "ident.csv"
    ident.write_text("participant,agent,emotion,response\n"
                     "P1,id01,happy,happy\nP1,id02,joy,happy\n")
    out = tmp_path / "rep"
    result = CliRunner().invoke(cli, ["analyze", str(answers), "--identification", str(ident),
                                      "-o", str(out)])
    assert result.exit_code == 2, result.output
    assert f"{ident}: identification answer 2 (participant P1, agent id02), column " \
           "'emotion': 'joy'" in result.output
    assert str(answers) not in result.output
    assert not out.exists()
