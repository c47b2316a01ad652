"""Fixtures of the browser-session tests: a 2-participant study with a recorded schedule."""

from __future__ import annotations

from pathlib import Path

import pytest

from evakit.config import load_study

CONFIG = Path(__file__).resolve().parents[2] / "configs" / "eva2019.yaml"
SHORT = """
emotions: [happy, neutral]
scenarios:
  - {id: crossing, name: Crossing, agents: 2, layout: scenarios/crossing.yaml}
conditions:
  - {id: baseline, name: Baseline}
  - {id: eva-g, name: EVA-G, emotional_gaits: true, gaze: true}
"""


def short_study(tmp_path: Path):
    """The paper's study cut short: one scenario (2 agents) x 2 conditions, 2 participants,
    2 emotions with one identification agent each (a session: 2 trials, 2 agents)."""
    import yaml

    data = yaml.safe_load(CONFIG.read_text())
    data.update(yaml.safe_load(SHORT))
    data["participants"]["count"] = 2
    data["identification"]["agents_per_emotion"] = 1
    data["identification"]["genders"] = ["female"]
    data["identification"]["scenario"] = "crossing"
    data.pop("power", None)
    data.pop("simulation", None)  # the paper's response model names the four scenarios
    for name in ("crossing",):
        (tmp_path / "scenarios").mkdir(exist_ok=True)
        (tmp_path / "scenarios" / f"{name}.yaml").write_text(
            (CONFIG.parent / "scenarios" / f"{name}.yaml").read_text())
    path = tmp_path / "short.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return load_study(path)


def scheduled_experiment(study, directory: Path) -> Path:
    """``directory`` with schedule.csv, identification.csv and the database (evakit schedule)."""
    from evakit.design.schedule import build_schedule, write_schedule
    from evakit.store.database import record_schedule

    schedule = build_schedule(study, participants=study.participants.count, seed=study.seed)
    write_schedule(schedule, directory, study)
    record_schedule(directory / "study.sqlite", study, schedule)
    return directory


@pytest.fixture
def short(tmp_path):
    return short_study(tmp_path)


@pytest.fixture
def sexp(short, tmp_path) -> Path:
    """A scheduled experiment of the short study (no gait library: video stimuli)."""
    return scheduled_experiment(short, tmp_path / "exp")


@pytest.fixture(scope="session")
def gait_template(tmp_path_factory):
    """The walking gaits, their ``gea.csv`` and short clips, built once for the session
    (``session_fixtures.gait_files``); tests copy them (``copy_gait_files``), never write here."""
    from session_fixtures import gait_files

    return gait_files(tmp_path_factory.mktemp("gait_template"))
