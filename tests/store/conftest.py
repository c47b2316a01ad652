"""Fixtures of the study-database tests: a small experiment with a written schedule."""

from __future__ import annotations

import csv
from pathlib import Path

import pytest
from db_dump import dump

N_PARTICIPANTS = 6


@pytest.fixture
def schedule6(eva_study):
    """A 6-participant schedule of the EVA study (72 trials, 48 identification agents)."""
    from evakit.design.schedule import build_schedule

    return build_schedule(eva_study, participants=N_PARTICIPANTS, seed=1)


@pytest.fixture
def exp(tmp_path, eva_study, schedule6) -> Path:
    """An experiment directory holding schedule.csv and identification.csv (no database)."""
    from evakit.design.schedule import write_schedule

    out = tmp_path / "exp"
    write_schedule(schedule6, out, eva_study)
    return out


@pytest.fixture
def answers(eva_study, schedule6):
    """Simulated long answers to every trial of ``schedule6`` (360 rows)."""
    from evakit.participants.responses import simulate_responses

    return simulate_responses(eva_study, schedule6.trials, seed=3)


@pytest.fixture
def ident_answers(eva_study, schedule6):
    """Simulated identification answers for ``schedule6`` (48 rows)."""
    from evakit.participants.identification_answers import simulate_identification

    return simulate_identification(eva_study, schedule6.identification, seed=3)


def write_rows(path: Path, rows: list[list]) -> Path:
    """Write rows (header first) as a CSV file."""
    with path.open("w", newline="", encoding="utf-8") as fh:
        csv.writer(fh).writerows(rows)
    return path


@pytest.fixture
def rows_csv():
    """``rows_csv(path, rows)`` writes a CSV file (helper as a fixture)."""
    return write_rows


@pytest.fixture
def db_dump():
    """``db_dump(path)`` -> the database as SQL text (helper as a fixture)."""
    return dump
