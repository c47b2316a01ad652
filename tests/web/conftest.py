"""Fixtures of the live-server tests: a small gait library, its gea.csv and the study."""

from __future__ import annotations

from pathlib import Path

import pytest

from evakit.config import load_study
from evakit.sim.bench import walking_experiment

CONFIG = Path(__file__).resolve().parents[2] / "configs" / "eva2019.yaml"


def make_experiment(directory: Path) -> Path:
    """An experiment directory with 8 gaits (2 per emotion) and a gea.csv labelling them."""
    return walking_experiment(directory).root


@pytest.fixture(scope="session")
def study():
    """The paper's study config."""
    return load_study(CONFIG)


@pytest.fixture(scope="session")
def library_exp(tmp_path_factory) -> Path:
    """A read-only experiment directory holding the library (tests copy it to record)."""
    return make_experiment(tmp_path_factory.mktemp("liveexp"))


@pytest.fixture
def exp(library_exp, tmp_path) -> Path:
    """A fresh experiment directory (gaits/ and gea.csv linked from the shared one)."""
    (tmp_path / "gaits").symlink_to(library_exp / "gaits", target_is_directory=True)
    (tmp_path / "gea.csv").symlink_to(library_exp / "gea.csv")
    return tmp_path
