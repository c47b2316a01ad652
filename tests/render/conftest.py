"""Fixtures of the renderer's tests: a tiny layout, study config and trial manifests."""

from __future__ import annotations

from pathlib import Path

import pytest
from render_testdata import LAYOUT_YAML, STUDY_YAML, make_manifest


@pytest.fixture()
def study_dir(tmp_path: Path) -> Path:
    """A folder with ``study.yaml`` and ``mini.yaml``."""
    (tmp_path / "mini.yaml").write_text(LAYOUT_YAML)
    (tmp_path / "study.yaml").write_text(STUDY_YAML)
    return tmp_path


@pytest.fixture()
def layout(study_dir: Path):
    from evakit.config import load_layout

    return load_layout(study_dir / "mini.yaml")


@pytest.fixture()
def experiment(study_dir: Path) -> Path:
    """An experiment folder with manifests of both conditions."""
    exp = study_dir / "exp"
    for cond in ("baseline", "eva-g"):
        make_manifest(exp / "trials" / f"mini__{cond}.npz", condition=cond)
    return exp
