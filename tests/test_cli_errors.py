"""Output paths the file system refuses end in a clean message (exit 1), not a traceback."""

from __future__ import annotations

import pytest
from click.testing import CliRunner

from evakit.cli import cli


@pytest.mark.parametrize("args", [
    ["schedule", "{config}", "-e", "{bad}"],
    ["gait", "synth", "--n", "2", "-o", "{bad}"],
    ["power", "{config}", "--participants", "6", "--reps", "5", "-o", "{bad}"],
    ["simulate", "responses", "{config}", "-e", "{bad}"],
])
def test_output_under_a_file_is_a_clean_error(tmp_path, eva_config_path, args):
    # each of these used to end in a NotADirectoryError traceback
    blocker = tmp_path / "a-file"
    blocker.write_text("x")
    bad = str(blocker / "out")
    argv = [a.format(config=eva_config_path, bad=bad) for a in args]
    result = CliRunner().invoke(cli, argv)
    assert result.exit_code == 1, result.output
    assert "Traceback" not in result.output
    assert f"cannot read or write {bad}: Not a directory" in result.output
