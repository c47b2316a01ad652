"""``evakit analyze``: an identification answer with an unknown emotion names its own file.

Found in a walkthrough: the error named the questionnaire file (``responses.csv: identification
answer 97 ...``), so the user looked for the bad row in the wrong file.
"""

from __future__ import annotations

from click.testing import CliRunner
from test_summary_accuracy_text import write_answers

from evakit.cli import cli


def test_unknown_emotion_names_the_identification_file(tmp_path):
    answers = write_answers(tmp_path)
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
