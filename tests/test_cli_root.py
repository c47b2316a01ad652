"""The root command: version, help, lazy imports, error handling."""

from __future__ import annotations

import subprocess
import sys

from click.testing import CliRunner

from evakit import __version__
from evakit.cli import cli


def test_version():
    result = CliRunner().invoke(cli, ["--version"])
    assert result.exit_code == 0
    assert __version__ in result.output


def test_help_lists_every_stage():
    result = CliRunner().invoke(cli, ["--help"])
    assert result.exit_code == 0
    for name in ("validate", "schedule", "gait", "gea", "simulate", "render", "ingest",
                 "status", "analyze", "report", "power", "demo", "bench"):
        assert name in result.output


def test_help_does_not_import_heavy_modules():
    code = (
        "import sys; from evakit.cli import main\n"
        "try:\n    main(['--help'])\nexcept SystemExit:\n    pass\n"
        "heavy = [m for m in ('pyrender', 'sklearn', 'matplotlib', 'pyrvo', 'pandas', 'scipy')"
        " if m in sys.modules]\nprint('HEAVY', heavy)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert "HEAVY []" in out.stdout


def test_every_group_help_has_an_example():
    for group in ("gait", "gea", "simulate", "bench", "render", "ingest"):
        result = CliRunner().invoke(cli, [group, "--help"])
        assert result.exit_code == 0
        assert "Example:" in result.output and "evakit " in result.output


def test_a_refused_output_path_is_a_message_not_a_traceback(tmp_path):
    blocker = tmp_path / "a_file"
    blocker.write_text("not a folder")
    responses = tmp_path / "r.csv"
    responses.write_text(
        "participant,scenario,condition,item,response\n"
        + "".join(f"P{p},s,{c},Q1,{(p + i) % 7 + 1}\n" for p in range(1, 7)
                  for i, c in enumerate(("a", "b", "c")))
    )
    result = CliRunner().invoke(cli, ["analyze", str(responses), "-o", str(blocker / "out")])
    assert result.exit_code == 1
    assert "Traceback" not in result.output
    assert "a_file" in result.output
