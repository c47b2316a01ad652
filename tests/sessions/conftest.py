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
    data["simulation"]["responses"]["condition_effects"] = {}
    data["simulation"]["responses"]["scenario_condition_scale"] = {}
    data["simulation"]["responses"]["scenario_effects"] = {}
    data["simulation"]["identification"]["confusion"] = {}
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


def gait_experiment(directory: Path) -> Path:
    """Add the live tests' small gait library and gea.csv (tests/web/conftest.py)."""
    import importlib.util

    spec = importlib.util.spec_from_file_location(
        "web_fixtures", Path(__file__).resolve().parents[1] / "web" / "conftest.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.make_experiment(directory)


def identification_clips(exp: Path, agents: list[str]) -> None:
    """Short real H.264 clips for ``agents`` listed in stimuli.csv as ``evakit render
    identification`` lists them (a plain moving bar: rendering agents takes ~30 s, and the
    session only streams the file stimuli.csv names)."""
    import numpy as np

    from evakit.render.trials import write_stimuli_csv
    from evakit.render.video import sha256_of, write_mp4

    out = exp / "stimuli"
    out.mkdir(parents=True, exist_ok=True)
    rows = []
    for k, agent in enumerate(agents):
        frames = []
        for i in range(8):
            f = np.full((48, 64, 3), 40 * k, np.uint8)
            f[:, 8 * i:8 * i + 8] = 255
            frames.append(f)
        path = out / f"identification__{agent}.mp4"
        write_mp4(frames, path, fps=8)
        rows.append({"stimulus": f"identification__{agent}", "scenario": "crossing",
                     "condition": "identification", "participant": "", "file": path.name,
                     "sha256": sha256_of(path), "frames": 8, "fps": 8.0, "width": 64,
                     "height": 48, "seed": 0})
    write_stimuli_csv(rows, out / "stimuli.csv")
