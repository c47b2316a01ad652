"""Default locations of experiment data and reports."""

from __future__ import annotations

from pathlib import Path

EXPERIMENTS_ROOT = Path("experiments")
REPORTS_ROOT = Path("reports")


def experiment_dir(study_name: str, override: str | Path | None = None) -> Path:
    """``experiments/<study name>/`` unless ``override`` (``-e/--experiment-dir``) is given."""
    return Path(override) if override is not None else EXPERIMENTS_ROOT / study_name


def report_dir(study_name: str, override: str | Path | None = None) -> Path:
    """``reports/<study name>/`` unless ``override`` (``-o``) is given."""
    return Path(override) if override is not None else REPORTS_ROOT / study_name
