"""Fixtures of the live-server tests: a small gait library, its gea.csv and the study."""

from __future__ import annotations

from pathlib import Path

import pandas as pd
import pytest

from evakit.config import load_study
from evakit.gait.library import save_library
from evakit.sim.bench import walking_gait

CONFIG = Path(__file__).resolve().parents[2] / "configs" / "eva2019.yaml"


def make_experiment(directory: Path) -> Path:
    """An experiment directory with 8 gaits (2 per emotion) and a gea.csv labelling them."""
    speeds = {"happy": 1.5, "angry": 1.6, "sad": 0.9, "neutral": 1.25}
    gaits, rows = [], []
    for k, (emotion, v) in enumerate(speeds.items()):
        for j, gender in enumerate(("male", "female")):
            gait_id = f"w{2 * k + j:02d}"
            gaits.append(walking_gait(gait_id, speed=v, cycle_s=1.0 + 0.1 * j, gender=gender,
                                      emotion=emotion, head_pitch_deg=5.0))
            rows.append({"gait_id": gait_id, "label": emotion})
    save_library(gaits, directory / "gaits")
    gea = pd.DataFrame(rows)
    for e in speeds:
        gea[f"mean_{e}"] = 3.0
    gea["n_ratings"] = 10
    gea.to_csv(directory / "gea.csv", index=False)
    return directory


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
