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
