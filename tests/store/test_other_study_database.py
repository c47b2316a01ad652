"""``report``, ``status`` and ``serve`` refuse a database that belongs to another study.

Found in a walkthrough: ``evakit ingest`` refused ``-e`` pointing at another study's
experiment folder, but ``evakit report eva2019.yaml -e experiments/mystudy`` wrote a report of
mystudy's answers under eva2019's title, labels and analysis settings, with the paper's values
beside; ``evakit status`` counted them against eva2019's items; ``evakit serve`` started and
its researcher page failed.
"""

from __future__ import annotations

import pytest
from click.testing import CliRunner
from study_copy import copy_eva_config

from evakit.cli import cli
from evakit.config import load_study
from evakit.errors import ServeError
from evakit.web.app import ServerSettings, create_app


@pytest.fixture(scope="module")
def other(tmp_path_factory, eva_config_path):
    """A scheduled experiment folder of a study named 'other' (a copy of eva2019)."""
    root = tmp_path_factory.mktemp("other")
    config = copy_eva_config(eva_config_path, root, "other.yaml",
                             replace=("name: eva2019", "name: other"))
    exp = root / "exp"
    result = CliRunner().invoke(cli, ["schedule", str(config), "-e", str(exp),
                                      "--participants", "4"])
    assert result.exit_code == 0, result.output
    return exp


MESSAGE = "this database belongs to study 'other', not 'eva2019'"


def test_report_refuses(other, eva_config_path, tmp_path):
    out = tmp_path / "rep"
    result = CliRunner().invoke(cli, ["report", str(eva_config_path), "-e", str(other),
                                      "-o", str(out)])
    assert result.exit_code == 2, result.output
    assert MESSAGE in result.output
    assert not out.exists()


def test_status_refuses_with_a_config_and_reads_without(other, eva_config_path):
    result = CliRunner().invoke(cli, ["status", str(eva_config_path), "-e", str(other)])
    assert result.exit_code == 2, result.output
    assert MESSAGE in result.output
    alone = CliRunner().invoke(cli, ["status", "-e", str(other)])
    assert alone.exit_code == 0, alone.output
    assert "study other:" in alone.output


def test_status_usage_shows_config_optional():
    result = CliRunner().invoke(cli, ["status", "--help"])
    assert "status [OPTIONS] [CONFIG]" in result.output


def test_serve_refuses(other, eva_config_path):
    settings = ServerSettings(study=load_study(eva_config_path), experiment_dir=other,
                              stimuli="video")
    with pytest.raises(ServeError, match=MESSAGE):
        create_app(settings)
