"""Shared pytest fixtures."""

from __future__ import annotations

from pathlib import Path

import pytest

from evakit.config.builtin import builtin_config
from evakit.contracts.shared_data import not_found_where, shared_data_path

REPO = Path(__file__).resolve().parents[1]
MOCAP_PARTS = ("mocap", "bandai-namco-1")
MORE_RIGS_PARTS = ("mocap", "more-rigs")
EVA_CONFIG = builtin_config("eva2019")


@pytest.fixture(scope="session")
def eva_config_path() -> Path:
    """Path of the paper's study config."""
    return EVA_CONFIG


@pytest.fixture(scope="session")
def eva_study():
    """The paper's study config, loaded."""
    from evakit.config import load_study

    return load_study(EVA_CONFIG)


@pytest.fixture(scope="session")
def mocap_dir() -> Path:
    """The shared Bandai-Namco walks; skips the test where the shared data folder is absent."""
    path = shared_data_path(*MOCAP_PARTS)
    if path is None or not path.is_dir():
        pytest.skip(f"shared mocap sample not found {not_found_where(*MOCAP_PARTS)}")
    return path


@pytest.fixture(scope="session")
def more_rigs_dir() -> Path:
    """Real walks from other rigs (CMU, Mixamo, Bandai-Namco 2); skips where absent."""
    path = shared_data_path(*MORE_RIGS_PARTS)
    if path is None or not path.is_dir():
        pytest.skip(f"shared mocap from other rigs not found {not_found_where(*MORE_RIGS_PARTS)}")
    return path


@pytest.fixture(scope="session")
def paper_tables_dir() -> Path:
    """The paper's published tables; skips the test where the shared data folder is absent."""
    path = shared_data_path("paper_tables")
    if path is None or not path.is_dir():
        pytest.skip(f"paper tables not found {not_found_where('paper_tables')}")
    return path
