"""Fixtures of the renderer's tests: a tiny layout, study config and trial manifests.

Everything shared lives here as fixtures (no sibling imports), so the tests also run under
``pytest --import-mode=importlib``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

LAYOUT_YAML = """\
id: mini
name: Mini street
extent: {x: [-6, 6], z: [-2, 14]}
sky_color: [0.62, 0.75, 0.90]
participant: {position: [0, 0], eye_height: 1.65, look_at: [0, 8]}
obstacles:
  - {kind: building, polygon: [[-6, 4], [-4, 4], [-4, 10], [-5, 12], [-6, 12]], height: 5}
  - {kind: car, polygon: [[3, 6], [4.8, 6], [4.8, 10], [3, 10]], height: 1.5}
props:
  - {kind: tree, position: [4, 12], height: 4, radius: 1.0}
  - {kind: lamp, position: [-3, 6], height: 4}
spawn:
  - {x: [-2, 2], z: [4, 10]}
goals: [[0, 8]]
duration_s: 1.0
"""

STUDY_YAML = """\
name: mini
seed: 7
scenarios:
  - {id: mini, agents: 2, layout: mini.yaml}
conditions:
  - {id: baseline}
  - {id: eva-g, emotional_gaits: true, gaze: true}
questionnaire:
  - {id: Q1, text: "I had a sense of being in the same space as the characters."}
render: {width: 96, height: 72, fps: 10, fov_deg: 70}
"""


def two_walkers(frames: int = 6, fps: float = 10.0) -> np.ndarray:
    """Joints (T, 2, 16, 3): a man walking towards the participant, a woman walking across."""
    from walker import place, procedural_walk

    a = place(procedural_walk(frames, fps), 0.6, 6.0, np.pi)
    b = place(procedural_walk(frames, fps, phase=1.0), -1.5, 5.0, np.pi / 2)
    return np.stack([a, b], axis=1)


def make_manifest(path: Path, *, scenario="mini", condition="baseline", frames=6, fps=10.0,
                  seed=3, rotation_deg=0.0):
    from evakit.render.manifest import write_manifest

    joints = two_walkers(frames, fps)
    T = joints.shape[0]
    heading = np.tile(np.array([np.pi, np.pi / 2], dtype=np.float32), (T, 1))
    meta = {"scenario": scenario, "condition": condition, "seed": seed, "study": "mini",
            "participant": "", "participant_position": [0.0, 0.0],
            "participant_eye_height": 1.65, "participant_look_at": [0.0, 8.0]}
    return write_manifest(path, fps=fps, joints=joints, heading=heading,
                          gender=["male", "female"], meta=meta,
                          neck_rotation_deg=np.full((T, 2), rotation_deg, dtype=np.float32))



@pytest.fixture(scope="session")
def layout_yaml() -> str:
    """The text of the tiny test layout."""
    return LAYOUT_YAML


@pytest.fixture(scope="session")
def manifest_factory():
    """:func:`make_manifest`, for tests that write their own manifests."""
    return make_manifest


@pytest.fixture()
def study_dir(tmp_path: Path) -> Path:
    """A folder with ``study.yaml`` and ``mini.yaml``."""
    (tmp_path / "mini.yaml").write_text(LAYOUT_YAML)
    (tmp_path / "study.yaml").write_text(STUDY_YAML)
    return tmp_path


@pytest.fixture()
def layout(study_dir: Path):
    """The tiny test layout, loaded through :func:`evakit.config.load_layout`."""
    from evakit.config import load_layout

    return load_layout(study_dir / "mini.yaml")


@pytest.fixture()
def experiment(study_dir: Path) -> Path:
    """An experiment folder with manifests of both conditions."""
    exp = study_dir / "exp"
    for cond in ("baseline", "eva-g"):
        make_manifest(exp / "trials" / f"mini__{cond}.npz", condition=cond)
    return exp
