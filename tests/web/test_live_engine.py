"""The live engine: the participant's pose drives gaze and is avoided as an RVO2 obstacle."""

from __future__ import annotations

import numpy as np
import pytest

from evakit.config import load_layout
from evakit.config.schema import Region
from evakit.web.live import LiveTrial
from evakit.web.protocol import Pose

RATE = 90.0
EMOTIONS = ["happy", "angry", "sad", "neutral"] * 2


def circling_trial(study, exp, scenario="crossing", seconds=10.0, radius=5.0, period_s=20.0):
    """Step a live EVA-G trial while the participant walks a circle round the junction.

    The circle (5 m round the centre of the crossing, 1.6 m/s) runs between the agents'
    routes (squares of 4.6 m and 5.6 m half-side), so agents keep meeting the participant.
    The tracking area is widened to hold it.
    """
    layout = load_layout(study.layout_path(scenario))
    area = Region(x=(-radius - 1, radius + 1), z=(-radius - 1, radius + 1))
    pv = layout.participant.model_copy(update={"tracking_area": area, "position": (radius, 0.0)})
    layout = layout.model_copy(update={"participant": pv})
    live = LiveTrial(study, layout, scenario, "eva-g", "P01", library_dir=exp / "gaits",
                     gea_path=exp / "gea.csv", rate_hz=RATE, duration_s=seconds,
                     emotions=EMOTIONS)
    cx, cz = 0.0, 0.0
    for f in range(live.frames):
        t = f / RATE
        a = 2 * np.pi * t / period_s
        eye = np.array([cx + radius * np.cos(a), 1.6, cz + radius * np.sin(a)])
        live.submit(Pose(client_ms=t * 1e3, eye=eye, quat=np.array([0, 0, 0, 1.0])), now=t)
        live.step()
    return live, live.trial(), layout


@pytest.fixture(scope="module")
def circled(study, library_exp):
    return circling_trial(study, library_exp)


def _target_rotation(trial):
    """Signed angle (deg) from each agent's body heading to the participant, (T, N)."""
    head = trial.joints[:, :, 3, :].astype(np.float64)
    eye = trial.participant_eye.astype(np.float64)[:, None, :]
    d = eye - head
    bearing = np.arctan2(d[..., 0], d[..., 2])
    rel = np.mod(bearing - trial.heading + np.pi, 2 * np.pi) - np.pi
    return np.degrees(rel), np.hypot(d[..., 0], d[..., 2])


def test_happy_and_angry_heads_follow_the_moving_participant(circled, study):
    _, trial, layout = circled
    target, dist = _target_rotation(trial)
    rot = trial.neck_rotation_deg.astype(np.float64)
    limit = study.gaze.max_rotation_deg
    looks = np.isin(trial.emotion, ["happy", "angry"])
    assert looks.sum() == 4
    settle = int(RATE)  # one second to turn the head the first time
    ok = (np.abs(target) < limit - 5) & (dist < study.gaze.max_distance_m)
    ok[:settle] = False
    err = np.abs(rot - target)[:, looks][ok[:, looks]]
    assert err.size > 200
    # the head is on the participant most of the time ...
    assert np.median(err) < 2.0
    # ... and every step turns it towards where the participant is now, by at most the rate
    # limit (180 deg/s = 2 deg per 90 Hz step): rot[t] = rot[t-1] + clip(target[t] - rot[t-1])
    step = study.gaze.rate_deg_per_s / RATE
    expected = rot[:-1] + np.clip(target[1:] - rot[:-1], -step, step)
    miss = np.abs(rot[1:] - expected)[:, looks][ok[1:, looks]]
    assert np.median(miss) < 0.2
    assert np.percentile(miss, 95) < 1.0
    # and it follows where the participant IS: the layout's fixed eye would be far off
    px, pz = load_layout(study.layout_path("crossing")).participant.position
    fixed = trial.joints[:, :, 3, :].astype(np.float64)
    bearing_fixed = np.arctan2(px - fixed[..., 0], pz - fixed[..., 2])
    rel_fixed = np.degrees(np.mod(bearing_fixed - trial.heading + np.pi, 2 * np.pi) - np.pi)
    err_fixed = np.abs(rot - rel_fixed)[:, looks][ok[:, looks]]
    assert np.median(err_fixed) > 3 * np.median(err)


def test_head_turns_within_the_rate_limit(circled, study):
    _, trial, _ = circled
    step = np.abs(np.diff(trial.neck_rotation_deg.astype(np.float64), axis=0))
    assert step.max() <= study.gaze.rate_deg_per_s / RATE + 1e-3
    assert step.max() > 0.5 * study.gaze.rate_deg_per_s / RATE  # the limit is reached


def test_sad_and_neutral_heads_do_not_turn(circled):
    _, trial, _ = circled
    calm = np.isin(trial.emotion, ["sad", "neutral"])
    assert calm.sum() == 4
    assert np.all(trial.neck_rotation_deg[:, calm] == 0)


def test_agents_never_overlap_the_participant_disc(circled):
    live, trial, layout = circled
    eye = trial.participant_eye.astype(np.float64)[:, None, [0, 2]]
    gap = np.hypot(*(trial.root_xz - eye).transpose(2, 0, 1))
    r = trial.agent_radius + layout.participant.radius
    assert gap.min() >= r - 1e-4
    # some agents came close: the test would catch an engine that ignores the participant
    assert gap.min() < r + 0.5
    # and RVO2 kept them out on its own: the after-step push (a last resort) was never needed
    assert live.setup.engine.participant_pushes == 0 == trial.meta["live"]["participant_pushes"]


def test_a_live_trial_records_its_pose_track(circled):
    live, trial, _ = circled
    assert trial.is_live
    assert trial.participant_eye.shape == (trial.num_frames, 3)
    assert trial.participant_quat.shape == (trial.num_frames, 4)
    assert trial.pose_log.shape == (live.frames, 9)
    assert trial.meta["live"]["completed"] is True
    # each frame's eye is the pose submitted just before it (the newest one)
    np.testing.assert_allclose(trial.participant_eye, trial.pose_log[:, 2:5], atol=1e-5)
