"""Live recordings: the trial-manifest contract plus the pose track, re-rendered from the eye."""

from __future__ import annotations

import math

import numpy as np
import pytest

from evakit.config import load_layout
from evakit.errors import RenderError, SimulationError
from evakit.render.manifest import read_manifest
from evakit.render.trials import plan_recorded
from evakit.sim.trial import LIVE_KEYS, MANIFEST_KEYS, load_trial, trial_path
from evakit.web.live import LiveTrial, start_quaternion
from evakit.web.protocol import Pose


def yaw_quat(yaw: float) -> np.ndarray:
    return np.array([0.0, math.sin(yaw / 2), 0.0, math.cos(yaw / 2)])


def record(study, exp, scenario="garden", condition="eva-g", participant="P09", frames=20,
           turn=True):
    """A short live trial; the participant turns round (180 deg) when ``turn``."""
    layout = load_layout(study.layout_path(scenario))
    live = LiveTrial(study, layout, scenario, condition, participant,
                     library_dir=exp / "gaits", gea_path=exp / "gea.csv", rate_hz=30.0,
                     duration_s=frames / 30.0)
    x, z = layout.participant.position
    q0 = start_quaternion(layout)
    for f in range(frames):
        yaw = math.pi * f / (frames - 1) if turn else 0.0
        q = yaw_quat(yaw)
        # q0 then a turn about +Y (both are yaw-only)
        quat = np.array([0, q0[1] * q[3] + q0[3] * q[1], 0, q0[3] * q[3] - q0[1] * q[1]])
        live.submit(Pose(f * 33.0, np.array([x + 0.02 * f, 1.7, z]), quat), now=f / 30.0)
        live.step()
    path = live.trial().save(trial_path(exp, scenario, condition, participant))
    return path, layout


def test_a_recording_is_a_trial_manifest_with_the_pose_track(study, exp):
    path, _ = record(study, exp)
    with np.load(path) as data:
        assert list(data.files) == [*MANIFEST_KEYS, *LIVE_KEYS]
    trial = load_trial(path)
    assert trial.participant_eye.shape == (20, 3) and trial.participant_quat.shape == (20, 4)
    assert trial.pose_log.shape == (20, 9)
    np.testing.assert_allclose(trial.participant_eye[:, 0] - trial.participant_eye[0, 0],
                               0.02 * np.arange(20), atol=1e-5)
    assert trial.meta["live"]["rate_hz"] == 30.0 and trial.fps == 30.0


def test_saving_the_same_recording_twice_gives_the_same_bytes(study, exp):
    path, _ = record(study, exp, participant="P10")
    trial = load_trial(path)
    again = trial.save(path.with_name("copy.npz"))
    assert again.read_bytes() == path.read_bytes()


def test_offline_manifests_stay_without_live_keys(study, exp):
    from evakit.sim.trial import simulate_trial_files

    trial = simulate_trial_files(study, "garden", "eva-g", library_dir=exp / "gaits",
                                 gea_path=exp / "gea.csv", duration_s=0.2)
    assert not trial.is_live
    assert list(trial.arrays()) == list(MANIFEST_KEYS)


def test_a_half_live_manifest_is_refused(study, exp, tmp_path):
    path, _ = record(study, exp, participant="P11")
    with np.load(path) as data:
        arrays = {k: data[k] for k in data.files if k != "pose_log"}
    bad = tmp_path / "bad.npz"
    np.savez(bad, **arrays)
    with pytest.raises(SimulationError, match="needs all of participant_eye"):
        load_trial(bad)


def test_a_wrong_pose_track_shape_is_refused_by_the_renderer(study, exp, tmp_path):
    path, _ = record(study, exp, participant="P12")
    with np.load(path) as data:
        arrays = {k: data[k] for k in data.files}
    arrays["participant_quat"] = arrays["participant_quat"][:, :3]
    bad = tmp_path / "bad.npz"
    np.savez(bad, **arrays)
    with pytest.raises(RenderError, match="participant_quat' must have shape"):
        read_manifest(bad)


def test_the_camera_follows_the_recorded_eye(study, exp):
    path, layout = record(study, exp, participant="P13")
    man = read_manifest(path)
    poses = man.camera_poses(np.arange(20) / 30.0)
    np.testing.assert_allclose(poses[:, :3, 3], man.participant_eye, atol=1e-5)
    # the camera looks along its -Z: first towards look_at, at the end the opposite way
    pv = layout.participant
    want = np.array([pv.look_at[0] - pv.position[0], pv.look_at[1] - pv.position[1]])
    want /= np.linalg.norm(want)
    first, last = -poses[0][:3, 2], -poses[-1][:3, 2]
    np.testing.assert_allclose(first[[0, 2]], want, atol=1e-5)
    np.testing.assert_allclose(last[[0, 2]], -want, atol=1e-5)


def test_render_trials_recorded_sees_what_the_participant_saw(study, exp):
    from evakit.render.trials import RenderOptions, render_trial

    # the same participant (same seed: same agents and gaits), once turning round, once not
    path, _ = record(study, exp, participant="P14")
    record(study, exp, condition="eva-o", participant="P14", turn=False)
    jobs = plan_recorded(study, exp)
    assert [j.stimulus for j in jobs] == ["garden__eva-g__P14", "garden__eva-o__P14"]
    out = exp / "stimuli"
    opts = RenderOptions(width=64, height=48, fps=30.0, duration_s=20 / 30, fov_deg=100.0,
                         shadows=False)
    rows = [render_trial(j, out, opts) for j in jobs]
    assert [r["frames"] for r in rows] == [20, 20]
    import imageio.v3 as iio

    turned = iio.imread(out / "garden__eva-g__P14.mp4").astype(int)
    still = iio.imread(out / "garden__eva-o__P14.mp4").astype(int)
    first, last = np.abs(turned[0] - still[0]).mean(), np.abs(turned[-1] - still[-1]).mean()
    # same first view; the participant who turned round ends up seeing something else
    assert first < 3
    assert last > 5 * first + 5


def test_render_trials_recorded_on_the_command_line(study, exp):
    from click.testing import CliRunner

    from evakit._cli.root import cli

    config = str(study.source)
    runner = CliRunner()
    r = runner.invoke(cli, ["render", "trials", config, "-e", str(exp), "--recorded"])
    assert r.exit_code == 2 and "no live recording" in r.output
    record(study, exp, participant="P16", frames=6)
    r = runner.invoke(cli, ["render", "trials", config, "-e", str(exp), "--recorded",
                            "--width", "32", "--height", "32", "--duration", "0.1",
                            "--no-shadows", "--no-progress"])
    assert r.exit_code == 0, r.output
    assert (exp / "stimuli" / "garden__eva-g__P16.mp4").is_file()
    rows = (exp / "stimuli" / "stimuli.csv").read_text().splitlines()
    assert rows[1].startswith("garden__eva-g__P16,garden,eva-g,P16,")
