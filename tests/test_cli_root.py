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


def _run_into_a_closed_pipe(args: list[str], cwd) -> subprocess.CompletedProcess:
    """The console script with its standard output a pipe whose reader has gone (as in
    ``evakit ... | head -1`` after head exits)."""
    import os

    read, write = os.pipe()
    os.close(read)
    try:
        return subprocess.run([sys.executable, "-c", "from evakit.cli import main; main()", *args],
                              stdout=write, stderr=subprocess.PIPE, text=True, cwd=cwd,
                              timeout=120)
    finally:
        os.close(write)


def test_a_reader_that_leaves_the_pipe_does_not_stop_the_command(tmp_path):
    res = _run_into_a_closed_pipe(["schedule", "eva2019", "-e", str(tmp_path / "exp")], tmp_path)
    assert res.returncode == 0, res.stderr
    assert "Broken pipe" not in res.stderr and "Traceback" not in res.stderr
    lines = (tmp_path / "exp" / "schedule.csv").read_text().splitlines()
    assert len(lines) == 1 + 360  # the whole schedule: 30 participants x 12 trials
    assert (tmp_path / "exp" / "study.sqlite").is_file()
    assert _run_into_a_closed_pipe(["--help"], tmp_path).returncode == 0


def test_an_error_still_reaches_stderr_with_its_exit_code_when_stdout_has_gone(tmp_path):
    res = _run_into_a_closed_pipe(["schedule", str(tmp_path / "missing.yaml")], tmp_path)
    assert res.returncode == 2 and "missing.yaml" in res.stderr
    assert "Broken pipe" not in res.stderr
