"""Shared pytest fixtures."""

from __future__ import annotations

from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
SHARED = REPO.parent / "shared"
MOCAP = SHARED / "data" / "mocap" / "bandai-namco-1"
MORE_RIGS = MOCAP.parent / "more-rigs"
PAPER_TABLES = SHARED / "data" / "paper_tables"
EVA_CONFIG = REPO / "configs" / "eva2019.yaml"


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
    """The shared Bandai-Namco walks; skips the test where ../shared/data is absent."""
    if not MOCAP.is_dir():
        pytest.skip(f"shared mocap sample not found at {MOCAP} (../shared/data is absent)")
    return MOCAP


@pytest.fixture(scope="session")
def more_rigs_dir() -> Path:
    """Real walks from other rigs (CMU, Mixamo, Bandai-Namco 2); skips where absent."""
    if not MORE_RIGS.is_dir():
        pytest.skip(f"shared mocap from other rigs not found at {MORE_RIGS} (../shared/data "
                    "is absent)")
    return MORE_RIGS


@pytest.fixture(scope="session")
def paper_tables_dir() -> Path:
    """The paper's published tables; skips the test where ../shared/data is absent."""
    if not PAPER_TABLES.is_dir():
        pytest.skip(f"paper tables not found at {PAPER_TABLES} (../shared/data is absent)")
    return PAPER_TABLES
