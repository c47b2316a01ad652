"""With evakit's procedural gait library: speeds (eq. 5), planted feet, a whole trial."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from evakit.gait.library import GaitLibrary, save_library
from evakit.gait.skeleton import L_FOOT, R_FOOT
from evakit.gea.association import read_gea
from evakit.sim.trial import simulate_trial


@pytest.fixture(scope="module")
def synth_experiment(tmp_path_factory):
    synth = pytest.importorskip("evakit.gait.synth")
    gaits = synth.synthesize_library(24, seed=3)
    root = tmp_path_factory.mktemp("synthexp")
    save_library(gaits, root / "gaits")
    gea = pd.DataFrame(
        {
            "gait_id": [g.gait_id for g in gaits],
            "label": [g.meta["intended_emotion"] for g in gaits],
        }
    )
    for e in ("happy", "angry", "sad", "neutral"):
        gea[f"mean_{e}"] = np.where(gea["label"] == e, 4.0, 2.0)
    gea["n_ratings"] = 10
    gea.to_csv(root / "gea.csv", index=False)
    return root, {g.gait_id: g for g in gaits}


def test_trial_with_synthesised_gaits(eva_study, synth_experiment):
    root, gaits = synth_experiment
    t = simulate_trial(
        eva_study,
        "parking",
        "eva-g",
        library=GaitLibrary.load(root / "gaits"),
        gea=read_gea(root / "gea.csv"),
        duration_s=6.0,
        seed=11,
    )
    for gid, e, speed in zip(t.gait_id, t.emotion, t.meta["gait_speed_mps"], strict=True):
        meta = gaits[gid].meta
        assert meta["intended_emotion"] == e
        assert speed == pytest.approx(meta["speed_mps"], rel=1e-3)  # eq. 5 = the gait's speed
    # agents walk at their gait's speed (eq. 5): the median speed over the trial, for most
    # agents (the others are slowed by RVO2 while passing the crowd in front of the participant)
    v = np.linalg.norm(np.diff(t.root_xz, axis=0), axis=-1) * t.fps
    medians = np.median(v, axis=0)
    speeds = np.asarray(t.meta["gait_speed_mps"])
    assert np.sum(np.abs(medians / speeds - 1) < 0.03) >= 5
    # planted feet (lowest 1 cm of each foot's height range) barely move between frames
    for foot in (L_FOOT, R_FOOT):
        y = t.joints[:, :, foot, 1]
        low = y < y.min(axis=0) + 0.01
        planted = low[1:] & low[:-1]
        step = np.linalg.norm(np.diff(t.joints[:, :, foot][..., [0, 2]], axis=0), axis=-1)
        assert planted.sum() > 100
        assert np.median(step[planted]) < 0.01
