"""``evakit gea label CONFIG`` (as a docs page once wrote it) says what RATINGS must be.

Found in a walkthrough: the command read the study config as a ratings CSV and stopped with
``mystudy.yaml:2: 1 cells, but the header (line 1) has 3``.
"""

from __future__ import annotations

from click.testing import CliRunner

from evakit.cli import cli


def test_a_config_given_as_ratings_is_named_as_such(tmp_path, eva_config_path):
    result = CliRunner().invoke(cli, ["gea", "label", str(eva_config_path),
                                      "-o", str(tmp_path / "gea.csv")])
    assert result.exit_code == 2, result.output
    assert "a YAML file, not ratings; expected a ratings CSV" in result.output
    assert "-c/--config" in result.output
    assert not (tmp_path / "gea.csv").exists()
