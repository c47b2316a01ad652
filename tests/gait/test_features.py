"""Tests of the 29 gait features as the paper defines them (paper Section 3.5,
``compute_features(..., paper=True)``); the rig-invariant variant is tested in
``test_features_invariant.py``.

Reference values are hand geometry (stated beside each assertion) and an independent, frame by
frame reimplementation of the definitions in ``docs/features.md`` (:func:`reference_features`).
"""

from __future__ import annotations

import functools
import math

import numpy as np
import pytest

from evakit.errors import GaitError
from evakit.gait import features as feats
from evakit.gait.features import PAPER_FEATURES as FEATURES
from evakit.gait.features import PAPER_MOVEMENT_FEATURES as MOVEMENT_FEATURES
from evakit.gait.features import PAPER_POSTURE_FEATURES as POSTURE_FEATURES
from evakit.gait.library import Gait
from evakit.gait.skeleton import (
    HEAD,
    JOINT_INDEX,
    L_FOOT,
    L_HAND,
    L_SHOULDER,
    NECK,
    R_FOOT,
    R_HAND,
    R_SHOULDER,
    ROOT,
    SPINE,
)

compute_features = functools.partial(feats.compute_features, paper=True)


def static_pose() -> np.ndarray:
    """A simple upright pose with round numbers (metres)."""
    p = np.zeros((16, 3))
    p[ROOT] = [0.0, 1.0, 0.0]
    p[SPINE] = [0.0, 1.2, 0.0]
    p[NECK] = [0.0, 1.5, 0.0]
    p[HEAD] = [0.0, 1.7, 0.0]
    p[L_SHOULDER] = [0.2, 1.4, 0.0]
    p[R_SHOULDER] = [-0.2, 1.4, 0.0]
    p[JOINT_INDEX["l_elbow"]] = [0.25, 1.1, 0.0]
    p[JOINT_INDEX["r_elbow"]] = [-0.25, 1.1, 0.0]
    p[L_HAND] = [0.3, 0.8, 0.1]
    p[R_HAND] = [-0.3, 0.8, -0.1]
    p[JOINT_INDEX["l_hip"]] = [0.1, 1.0, 0.0]
    p[JOINT_INDEX["r_hip"]] = [-0.1, 1.0, 0.0]
    p[JOINT_INDEX["l_knee"]] = [0.1, 0.5, 0.0]
    p[JOINT_INDEX["r_knee"]] = [-0.1, 0.5, 0.0]
    p[L_FOOT] = [0.1, 0.0, 0.3]
    p[R_FOOT] = [-0.1, 0.0, -0.3]
    return p


def gait_of(positions: np.ndarray, fps: float = 30.0, gait_id: str = "g") -> Gait:
    return Gait(gait_id=gait_id, positions=np.asarray(positions, dtype=np.float32), fps=fps)


def feature(frame, name: str, row: int = 0) -> float:
    return float(frame[name].iloc[row])


def test_names_are_29_stable_snake_case():
    assert len(POSTURE_FEATURES) == 13 and len(MOVEMENT_FEATURES) == 16
    assert len(FEATURES) == 29 == len(set(FEATURES))
    assert FEATURES == POSTURE_FEATURES + MOVEMENT_FEATURES
    assert all(n == n.lower() and " " not in n for n in FEATURES)
    assert POSTURE_FEATURES[-1] == "stride_length_m" and MOVEMENT_FEATURES[-1] == "cycle_time_s"
    assert MOVEMENT_FEATURES[:3] == ("speed_l_hand_mps", "accel_l_hand_mps2", "jerk_l_hand_mps3")
    # the rig-invariant names: lengths in leg lengths, same order, same movement names
    assert feats.FEATURES[:3] == ("volume_leg3", "area_hands_neck_leg2", "area_feet_root_leg2")
    assert feats.POSTURE_FEATURES[-1] == "stride_length_leg"
    assert feats.MOVEMENT_FEATURES == MOVEMENT_FEATURES and len(feats.FEATURES) == 29
    assert feats.feature_sets(list(FEATURES))[0] == FEATURES
    assert feats.feature_sets(list(feats.FEATURES))[0] == feats.FEATURES


def test_static_pose_geometry():
    pose = static_pose()
    gait = gait_of(np.repeat(pose[None], 40, axis=0), fps=25.0)
    f = compute_features([gait], cycles=[(5, 30)])
    assert list(f.columns) == list(FEATURES) and list(f.index) == ["g"]
    # bounding box: x -0.3..0.3, y 0..1.7, z -0.3..0.3 -> 0.6 * 1.7 * 0.6
    assert feature(f, "volume_m3") == pytest.approx(0.6 * 1.7 * 0.6, rel=1e-6)
    # hands-neck triangle: |(b - a) x (c - a)| / 2 with a = l_hand, b = r_hand, c = neck
    a, b, c = pose[L_HAND], pose[R_HAND], pose[NECK]
    assert feature(f, "area_hands_neck_m2") == pytest.approx(
        0.5 * np.linalg.norm(np.cross(b - a, c - a)), rel=1e-6
    )
    # feet-root triangle: feet (+-0.1, 0, +-0.3), root (0, 1, 0); base |lf - rf| = sqrt(0.4),
    # height = distance of the root from the line through the feet (which passes the origin) = 1
    assert feature(f, "area_feet_root_m2") == pytest.approx(0.5 * math.sqrt(0.4) * 1.0, rel=1e-6)
    # hand (0.3, -0.2, 0.1) from the root -> sqrt(0.14); foot (0.1, -1, 0.3) -> sqrt(1.1)
    assert feature(f, "dist_l_hand_root_m") == pytest.approx(math.sqrt(0.14), rel=1e-6)
    assert feature(f, "dist_r_hand_root_m") == pytest.approx(math.sqrt(0.14), rel=1e-6)
    assert feature(f, "dist_l_foot_root_m") == pytest.approx(math.sqrt(1.1), rel=1e-6)
    # shoulders at neck + (+-0.2, -0.1, 0): angle at the neck = 2 atan(0.2 / 0.1)
    neck_angle = math.degrees(2 * math.atan(2.0))
    assert feature(f, "angle_neck_shoulders_deg") == pytest.approx(neck_angle, abs=1e-4)
    # isosceles triangle: each shoulder angle = (180 - neck angle) / 2
    assert feature(f, "angle_l_shoulder_deg") == pytest.approx((180 - neck_angle) / 2, abs=1e-4)
    assert feature(f, "angle_r_shoulder_deg") == pytest.approx((180 - neck_angle) / 2, abs=1e-4)
    # upright: the back (neck -> root) points straight down, the head straight up
    assert feature(f, "angle_neck_vertical_back_deg") == pytest.approx(180.0, abs=1e-3)
    assert feature(f, "angle_neck_head_back_deg") == pytest.approx(180.0, abs=1e-3)
    # eq. 2: feet 0.2 apart in x and 0.6 in z
    assert feature(f, "stride_length_m") == pytest.approx(math.sqrt(0.4), rel=1e-6)
    for name in MOVEMENT_FEATURES[:-1]:
        assert feature(f, name) == pytest.approx(0.0, abs=1e-9)
    assert feature(f, "cycle_time_s") == pytest.approx(25 / 25.0)


def test_head_and_trunk_angles_follow_tilt():
    pose = static_pose()
    pose[HEAD] = pose[NECK] + 0.2 * np.array([0.0, math.cos(math.radians(30)), 0.5])
    # lean the trunk: root 0.5 below and 0.5 * tan(20 deg) behind the neck
    pose[ROOT] = pose[NECK] + np.array([0.0, -0.5, -0.5 * math.tan(math.radians(20))])
    f = compute_features([gait_of(np.repeat(pose[None], 10, axis=0))], cycles=[(0, 9)])
    # back makes 20 deg with straight down -> 160 deg with the upward vertical
    assert feature(f, "angle_neck_vertical_back_deg") == pytest.approx(160.0, abs=1e-3)
    # head 30 deg forward of up, back 20 deg behind down -> 180 - 30 - 20... in the same plane:
    # head direction (0, cos30, sin30), back direction (0, -cos20, -sin20): angle = 180 - 30 + 20
    assert feature(f, "angle_neck_head_back_deg") == pytest.approx(170.0, abs=1e-3)


def test_constant_velocity_gives_speed_and_no_acceleration():
    pose = static_pose()
    fps, v = 30.0, np.array([0.0, 0.0, 1.5])
    T = 50
    positions = pose[None] + (np.arange(T) / fps)[:, None, None] * v
    f = compute_features([gait_of(positions, fps)], cycles=[(10, 40)])
    for joint in ("l_hand", "r_hand", "l_foot", "r_foot", "head"):
        assert feature(f, f"speed_{joint}_mps") == pytest.approx(1.5, rel=1e-4)
        # float32 positions: differences of order 2 and 3 are rounding noise times fps^k
        assert feature(f, f"accel_{joint}_mps2") < 0.05
        assert feature(f, f"jerk_{joint}_mps3") < 5.0
    # translation leaves posture unchanged
    ref = compute_features([gait_of(np.repeat(pose[None], T, axis=0), fps)], cycles=[(10, 40)])
    for name in POSTURE_FEATURES:
        assert feature(f, name) == pytest.approx(feature(ref, name), rel=1e-4, abs=1e-6)


def test_quadratic_motion_has_exact_finite_differences():
    # x(t) = a t^2 / 2: forward differences give speed a (t + dt / 2), acceleration a, jerk 0
    fps, a, T = 20.0, 2.0, 40
    t = np.arange(T) / fps
    pose = static_pose()
    positions = np.repeat(pose[None], T, axis=0)
    positions[:, HEAD, 0] += 0.5 * a * t**2
    f = compute_features([gait_of(positions, fps)], cycles=[(0, 20)])
    mean_speed = np.mean(a * (t[:20] + 0.5 / fps))
    assert feature(f, "speed_head_mps") == pytest.approx(mean_speed, rel=1e-4)
    assert feature(f, "accel_head_mps2") == pytest.approx(a, rel=1e-3)
    assert feature(f, "jerk_head_mps3") == pytest.approx(0.0, abs=0.5)


def reference_features(gait: Gait, start: int, end: int) -> dict[str, float]:
    """Frame-by-frame reimplementation of docs/features.md, for cross-checking."""
    p = np.asarray(gait.positions, dtype=np.float64)

    def ang(u, v):
        cu = np.dot(u, v) / (np.linalg.norm(u) * np.linalg.norm(v))
        return math.degrees(math.acos(max(-1.0, min(1.0, cu))))

    def tri(a, b, c):
        return 0.5 * np.linalg.norm(np.cross(b - a, c - a))

    rows = []
    for t in range(start, end):
        q = p[t]
        ext = q.max(axis=0) - q.min(axis=0)
        rows.append(
            [
                ext[0] * ext[1] * ext[2],
                tri(q[L_HAND], q[R_HAND], q[NECK]),
                tri(q[L_FOOT], q[R_FOOT], q[ROOT]),
                *(np.linalg.norm(q[j] - q[ROOT]) for j in (L_HAND, R_HAND, L_FOOT, R_FOOT)),
                ang(q[L_SHOULDER] - q[NECK], q[R_SHOULDER] - q[NECK]),
                ang(q[NECK] - q[L_SHOULDER], q[R_SHOULDER] - q[L_SHOULDER]),
                ang(q[NECK] - q[R_SHOULDER], q[L_SHOULDER] - q[R_SHOULDER]),
                ang(np.array([0.0, 1.0, 0.0]), q[ROOT] - q[NECK]),
                ang(q[HEAD] - q[NECK], q[ROOT] - q[NECK]),
            ]
        )
    out = dict(zip(POSTURE_FEATURES[:-1], np.mean(rows, axis=0), strict=True))
    out["stride_length_m"] = max(
        np.linalg.norm(p[t, L_FOOT] - p[t, R_FOOT]) for t in range(start, end)
    )
    for name, j in (
        ("l_hand", L_HAND),
        ("r_hand", R_HAND),
        ("l_foot", L_FOOT),
        ("r_foot", R_FOOT),
        ("head", HEAD),
    ):
        x = p[:, j]
        for order, kind in ((1, "speed"), (2, "accel"), (3, "jerk")):
            d = np.diff(x, n=order, axis=0) * gait.fps**order
            ts = [t for t in range(start, end) if t < len(d)]
            key = next(k for k in MOVEMENT_FEATURES if k.startswith(f"{kind}_{name}_"))
            out[key] = float(np.mean([np.linalg.norm(d[t]) for t in ts]))
    out["cycle_time_s"] = (end - start) / gait.fps
    return out


def test_batch_matches_frame_by_frame_reference():
    rng = np.random.default_rng(3)
    gaits, cycles = [], []
    for i, (T, fps, cyc) in enumerate(
        [(30, 30.0, (4, 25)), (45, 60.0, (10, 44)), (20, 24.0, (0, 18))]
    ):
        base = static_pose()[None] + np.cumsum(rng.normal(0, 0.01, (T, 16, 3)), axis=0)
        gaits.append(gait_of(base, fps, gait_id=f"g{i}"))
        cycles.append(cyc)
    batch = compute_features(gaits, cycles=cycles)
    for gait, (s, e) in zip(gaits, cycles, strict=True):
        ref = reference_features(gait, s, e)
        for name in FEATURES:
            assert batch.at[gait.gait_id, name] == pytest.approx(ref[name], rel=1e-5, abs=1e-7), (
                name
            )
    # one gait at a time gives the same numbers as the batch
    single = compute_features([gaits[1]], cycles=[cycles[1]])
    np.testing.assert_allclose(single.to_numpy()[0], batch.to_numpy()[1], rtol=1e-12)


def test_cycle_may_be_a_stride_object_and_ids_can_repeat_a_gait():
    from dataclasses import dataclass

    @dataclass
    class Cycle:
        start: int
        end: int

    pose = np.repeat(static_pose()[None], 30, axis=0)
    g = gait_of(pose)
    f = compute_features([g, g], cycles=[Cycle(0, 10), (5, 29)], ids=["a", "b"])
    assert list(f.index) == ["a", "b"]
    assert f.at["a", "cycle_time_s"] == pytest.approx(10 / 30)
    assert f.at["b", "cycle_time_s"] == pytest.approx(24 / 30)


@pytest.mark.parametrize(
    "cycle, fragment",
    [((0, 30), "must satisfy"), ((-1, 5), "must satisfy"), ((4, 5), "must satisfy"), ("x", "pair")],
)
def test_bad_cycles_are_refused(cycle, fragment):
    g = gait_of(np.repeat(static_pose()[None], 30, axis=0), gait_id="walk7")
    with pytest.raises(GaitError, match=fragment) as err:
        compute_features([g], cycles=[cycle])
    assert "walk7" in str(err.value)


def test_cycle_count_must_match():
    g = gait_of(np.repeat(static_pose()[None], 30, axis=0))
    with pytest.raises(GaitError, match="2 walk cycles for 1 gaits"):
        compute_features([g], cycles=[(0, 10), (0, 10)])


def test_no_complete_stride_names_the_gait():
    g = gait_of(np.repeat(static_pose()[None], 30, axis=0), gait_id="standing")
    with pytest.raises(GaitError, match="standing"):
        compute_features([g])
