"""Projected agent sizes (evakit.render.legibility) against the pinhole formula."""

from __future__ import annotations

import numpy as np
import pytest

from evakit.gait.skeleton import HEAD, NECK
from evakit.render.legibility import agent_pixel_heights, legibility_summary
from evakit.sim.trial import Trial


def standing_trial(distances):
    # agents straight ahead of a participant at the origin (eyes 1.65 m) looking along +Z,
    # feet at y = 0, neck at 1.48 m, head joint at 1.60 m; facing the participant
    n = len(distances)
    joints = np.zeros((1, n, 16, 3), np.float32)
    for k, d in enumerate(distances):
        joints[0, k, :, 2] = d
        joints[0, k, :, 1] = 0.9
        joints[0, k, 0, 1] = 0.0
        joints[0, k, NECK, 1] = 1.48
        joints[0, k, HEAD, 1] = 1.60
    root = np.array([[[0.0, d] for d in distances]], np.float32)
    return Trial(
        fps=30.0, root_xz=root, heading=np.full((1, n), np.pi, np.float32), joints=joints,
        neck_flexion_deg=np.zeros((1, n), np.float32),
        neck_rotation_deg=np.zeros((1, n), np.float32), emotion=np.array(["happy"] * n),
        gender=np.array(["male"] * n), gait_id=np.array(["g"] * n),
        agent=np.array([f"id{i + 1:02d}" for i in range(n)]), agent_radius=0.3,
        meta={"participant_position": [0.0, 0.0], "participant_eye_height": 1.65,
              "participant_look_at": [0.0, 5.0], "scenario": "s", "condition": "c"},
    )


def test_pixel_heights_follow_the_pinhole_formula():
    # focal length in pixels: (720 / 2) / tan(70 deg / 2) = 514.13; 1.6 m at 10 m -> 82.26 px
    f = 360 / np.tan(np.radians(35.0))
    sizes = agent_pixel_heights(standing_trial([10.0, 5.0, -3.0]), width=1280, height=720,
                                fov_deg=70.0)
    assert sizes.body_px[0, 0] == pytest.approx(f * 1.6 / 10, rel=1e-6)
    assert sizes.body_px[0, 1] == pytest.approx(f * 1.6 / 5, rel=1e-6)
    assert sizes.head_px[0, 0] == pytest.approx(2 * f * 0.12 / 10, rel=1e-6)
    assert np.isnan(sizes.body_px[0, 2])  # behind the participant


def test_summary_at_opportunities(eva_study):
    s = legibility_summary(standing_trial([10.0, 5.0, 12.0]), eva_study)
    f = 360 / np.tan(np.radians(eva_study.render.fov_deg / 2))
    # 12 m is beyond the 10 m opportunity distance; min at 10 m, median of 10 and 5 m
    assert s["opportunities"] == 2
    assert s["body_px_min"] == pytest.approx(f * 0.16, rel=1e-6)
    assert s["body_px_median"] == pytest.approx(f * 1.6 * (1 / 10 + 1 / 5) / 2, rel=1e-6)
