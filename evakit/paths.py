"""Default locations of experiment data and reports (moved: :mod:`evakit.contracts.layout`).

Kept so ``from evakit.paths import experiment_dir, report_dir`` keeps working; new code uses
:class:`evakit.contracts.layout.ExperimentDir` and :func:`evakit.contracts.layout.report_dir`.
"""

from __future__ import annotations

from pathlib import Path

from evakit.contracts.layout import EXPERIMENTS_ROOT, REPORTS_ROOT, ExperimentDir, report_dir

__all__ = ["EXPERIMENTS_ROOT", "REPORTS_ROOT", "experiment_dir", "report_dir"]


def experiment_dir(study_name: str, override: str | Path | None = None) -> Path:
    """``experiments/<study name>/`` unless ``override`` (``-e/--experiment-dir``) is given."""
    return ExperimentDir.for_study(study_name, override).root
