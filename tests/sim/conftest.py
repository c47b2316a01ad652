"""Fixtures of the simulator tests: a small synthetic gait library and its gea.csv."""

from __future__ import annotations

from pathlib import Path

import pandas as pd
import pytest

from evakit.gait.library import save_library
from evakit.sim.bench import walking_gait

EMOTION_STYLE = {
    # emotion: (speeds m/s, head pitch deg) - shapes of the paper's expressive features
    "happy": ((1.45, 1.55, 1.60), 2.0),
    "angry": ((1.50, 1.65, 1.70), 4.0),
    "sad": ((0.85, 0.95, 1.00), 20.0),
    "neutral": ((1.20, 1.30, 1.35), 6.0),
}


def make_library(directory: Path) -> tuple[Path, Path]:
    """12 gaits (3 per emotion, genders alternating) + a gea.csv labelling them."""
    gaits, rows = [], []
    k = 0
    for emotion, (speeds, pitch) in EMOTION_STYLE.items():
        for j, v in enumerate(speeds):
            k += 1
            gender = "male" if j % 2 == 0 else "female"
            gait_id = f"t{k:02d}"
            gaits.append(
                walking_gait(
                    gait_id,
                    speed=v,
                    cycle_s=1.0 + 0.1 * j,
                    head_pitch_deg=pitch,
                    gender=gender,
                    emotion=emotion,
                )
            )
            rows.append({"gait_id": gait_id, "label": emotion})
    rows.append({"gait_id": "t99", "label": None})  # a non-expressive gait
    gaits.append(walking_gait("t99", speed=1.1, gender="female"))
    save_library(gaits, directory / "gaits")
    gea = pd.DataFrame(rows)
    for e in ("happy", "angry", "sad", "neutral"):
        gea[f"mean_{e}"] = 3.0
    gea["n_ratings"] = 10
    gea_path = directory / "gea.csv"
    gea.to_csv(gea_path, index=False)
    return directory / "gaits", gea_path


@pytest.fixture(scope="session")
def library(tmp_path_factory) -> tuple[Path, Path]:
    """(library dir, gea.csv) of the synthetic library."""
    return make_library(tmp_path_factory.mktemp("simlib"))
