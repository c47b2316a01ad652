"""Tests of evakit.gait.cycle: foot strikes, strides, eq. 2 stride length and eq. 5 speed.

The procedural walker below has known foot-strike times, cycle time, speed and foot placement,
so the expected values are computed analytically from its parameters (not from evakit).
"""

from __future__ import annotations

import numpy as np
import pytest

from evakit.errors import GaitError
from evakit.gait import skeleton as sk
from evakit.gait.cycle import (
    Stride,
    cycle_summary,
    find_all_strides,
    find_foot_strikes,
    find_strides,
    mean_speed,
    stride_length,
    walk_cycle,
    walking_speed,
)

FOOT_AHEAD = 0.25  # the walker's foot lands this far ahead of the root (m)
HALF_WIDTH = 0.1  # lateral distance of each foot from the path (m)
ANKLE = 0.08  # ankle height in stance (m)


def make_walk(
    *,
    fps: float = 60.0,
    duration: float = 5.0,
    speed: float = 1.3,
    cycle: float = 1.1,
    stance: float = 0.6,
    turn_rate: float = 0.0,
    phase: float = 0.2,
    noise: float = 0.0,
    seed: int = 0,
):
    """A simple biped on the canonical skeleton.

    Returns ``(positions, strikes)`` where ``strikes`` maps foot -> strike times (s) inside
    the clip. The left foot strikes at ``phase + k * cycle``, the right half a cycle later.
    Heading ``theta(t) = turn_rate * t`` (0 = +Z, positive towards +X).
    """
    t = np.arange(int(round(duration * fps))) / fps

    def heading(tt):
        return turn_rate * tt

    def root_xz(tt):
        tt = np.asarray(tt, dtype=float)
        if turn_rate == 0:
            return np.stack([np.zeros_like(tt), speed * tt], axis=-1)
        w = turn_rate
        return np.stack([speed / w * (1 - np.cos(w * tt)), speed / w * np.sin(w * tt)], axis=-1)

    def frame_vectors(tt):
        th = heading(tt)
        fwd = np.stack([np.sin(th), np.cos(th)], axis=-1)
        left = np.stack([np.cos(th), -np.sin(th)], axis=-1)
        return fwd, left

    def foot_track(first_strike, side):
        ks = np.arange(-3, int(duration / cycle) + 4)
        taus = first_strike + ks * cycle
        fwd, left = frame_vectors(taus)
        land = root_xz(taus) + FOOT_AHEAD * fwd + side * HALF_WIDTH * left
        xz = np.zeros((t.size, 2))
        y = np.full(t.size, ANKLE)
        for i in range(len(taus) - 1):
            a, b = taus[i], taus[i + 1]
            off = a + stance * cycle
            in_stance = (t >= a) & (t < off)
            xz[in_stance] = land[i]
            in_swing = (t >= off) & (t < b)
            s = (t[in_swing] - off) / (b - off)
            ease = (1 - np.cos(np.pi * s)) / 2
            xz[in_swing] = land[i] + ease[:, None] * (land[i + 1] - land[i])
            y[in_swing] = ANKLE + 0.12 * np.sin(np.pi * s)
        inside = taus[(taus > 0) & (taus < t[-1])]
        return np.column_stack([xz[:, 0], y, xz[:, 1]]), inside

    l_foot, l_strikes = foot_track(phase, +1)
    r_foot, r_strikes = foot_track(phase + cycle / 2, -1)
    fwd, left = frame_vectors(t)
    rxz = root_xz(t)
    p = np.zeros((t.size, sk.N_JOINTS, 3))

    def at(xz, y):
        return np.column_stack([xz[:, 0], np.broadcast_to(y, xz.shape[:1]), xz[:, 1]])

    bob = 0.02 * np.cos(4 * np.pi * (t - phase) / cycle)
    p[:, sk.ROOT] = at(rxz, 0.95 + bob)
    p[:, sk.SPINE] = at(rxz, 1.2 + bob)
    p[:, sk.NECK] = at(rxz, 1.45 + bob)
    p[:, sk.HEAD] = at(rxz, 1.6 + bob)
    swing = 0.15 * np.sin(2 * np.pi * (t - phase) / cycle)
    for side, (sh, el, ha) in (
        (+1, (sk.L_SHOULDER, sk.L_ELBOW, sk.L_HAND)),
        (-1, (sk.R_SHOULDER, sk.R_ELBOW, sk.R_HAND)),
    ):
        base = rxz + side * 0.18 * left
        p[:, sh] = at(base, 1.4 + bob)
        p[:, el] = at(base - side * swing[:, None] * fwd * 0.5, 1.12 + bob)
        p[:, ha] = at(base - side * swing[:, None] * fwd, 0.85 + bob)
    for side, (hip, knee, foot), track in (
        (+1, (sk.L_HIP, sk.L_KNEE, sk.L_FOOT), l_foot),
        (-1, (sk.R_HIP, sk.R_KNEE, sk.R_FOOT), r_foot),
    ):
        p[:, hip] = at(rxz + side * HALF_WIDTH * left, 0.92 + bob)
        p[:, foot] = track
        p[:, knee] = (p[:, hip] + track) / 2 + np.column_stack(
            [0.05 * fwd[:, 0], np.zeros(t.size), 0.05 * fwd[:, 1]]
        )
    if noise > 0:
        p = p + np.random.default_rng(seed).normal(0.0, noise, p.shape)
    return p, {"left": l_strikes, "right": r_strikes}


def assert_strikes(found, expected_s, fps, tol_s):
    expected = np.asarray(expected_s) * fps
    # strikes closer than the tolerance to either end of the clip are allowed to be missed
    assert len(found) == len(expected), (found, expected)
    assert np.max(np.abs(found - expected)) <= tol_s * fps, (found, expected)


@pytest.mark.parametrize("fps", [30.0, 60.0, 120.0])
def test_strikes_of_a_straight_walk(fps):
    p, truth = make_walk(fps=fps)
    for foot in ("left", "right"):
        assert_strikes(find_foot_strikes(p, fps, foot), truth[foot], fps, tol_s=0.05)


def test_strides_values_match_the_walker():
    fps, speed, cycle = 60.0, 1.3, 1.1
    p, truth = make_walk(fps=fps, speed=speed, cycle=cycle, duration=6.0)
    strides = find_strides(p, fps, "left")
    assert len(strides) == len(truth["left"]) - 1  # every stride between the strikes
    for s in strides:
        assert isinstance(s, Stride) and s.foot == "left"
        assert s.duration_s == pytest.approx(cycle, abs=1.5 / fps)
        assert s.frames == s.end - s.start
        # the root moves at constant speed: eq. 5 gives it back
        assert s.speed_mps == pytest.approx(speed, rel=0.02)
        # eq. 2: widest in double support, feet (speed*cycle/2) apart along the path and
        # 2*HALF_WIDTH apart sideways, both at ankle height
        assert s.length_m == pytest.approx(np.hypot(speed * cycle / 2, 2 * HALF_WIDTH), rel=0.01)


def test_noise_does_not_change_the_strikes():
    fps = 30.0
    clean, truth = make_walk(fps=fps, duration=6.0)
    noisy, _ = make_walk(fps=fps, duration=6.0, noise=0.006, seed=3)
    for foot in ("left", "right"):
        assert_strikes(find_foot_strikes(noisy, fps, foot), truth[foot], fps, tol_s=0.07)
    assert len(find_strides(noisy, fps, "right")) == len(find_strides(clean, fps, "right"))
    assert mean_speed(noisy, fps) == pytest.approx(1.3, rel=0.03)


def test_turning_walk():
    fps, speed, cycle, w = 60.0, 1.2, 1.0, 0.7  # about 40 deg/s, 200 deg over the clip
    p, truth = make_walk(fps=fps, speed=speed, cycle=cycle, turn_rate=w, duration=5.0)
    for foot in ("left", "right"):
        assert_strikes(find_foot_strikes(p, fps, foot), truth[foot], fps, tol_s=0.05)
    # eq. 5 over one cycle measures the chord of the arc walked: 2 v/w sin(w T / 2) / T
    chord_speed = 2 * speed / w * np.sin(w * cycle / 2) / cycle
    for s in find_strides(p, fps, "left"):
        assert s.speed_mps == pytest.approx(chord_speed, rel=0.02)
        assert s.duration_s == pytest.approx(cycle, abs=1.5 / fps)


@pytest.mark.parametrize("phase", [-0.35, -0.6, -0.05])
def test_recording_starting_mid_stride(phase):
    # negative phase: the left foot struck before the first frame (mid-stance or mid-swing)
    fps = 60.0
    p, truth = make_walk(fps=fps, phase=phase, duration=4.0)
    left = find_foot_strikes(p, fps, "left")
    assert left[0] > 0.05 * fps  # the stance under way at frame 0 is not a strike
    assert_strikes(left, truth["left"], fps, tol_s=0.05)
    assert_strikes(find_foot_strikes(p, fps, "right"), truth["right"], fps, tol_s=0.05)


def test_in_place_walk():
    # root-fixed (treadmill-like) clip: the stance foot slides back at the walking speed
    fps = 30.0
    p, truth = make_walk(fps=fps, duration=5.0)
    p[:, :, [0, 2]] -= p[:, :1, [0, 2]]
    for foot in ("left", "right"):
        assert_strikes(find_foot_strikes(p, fps, foot), truth[foot], fps, tol_s=0.05)
    cycle = walk_cycle(p, fps)
    assert cycle.duration_s == pytest.approx(1.1, abs=1.5 / fps)
    assert cycle.speed_mps == pytest.approx(0.0, abs=1e-9)  # eq. 5: the root does not move


def test_all_strides_of_a_long_clip_are_found():
    fps, cycle = 30.0, 1.0
    p, truth = make_walk(fps=fps, cycle=cycle, duration=12.0, phase=0.3)
    for foot in ("left", "right"):
        strides = find_strides(p, fps, foot)
        assert len(strides) == len(truth[foot]) - 1 >= 10
        assert all(b.start == a.end for a, b in zip(strides[:-1], strides[1:], strict=True))


def test_walk_cycle_is_the_central_stride():
    fps = 60.0
    p, _ = make_walk(fps=fps, duration=6.0)
    cycle = walk_cycle(p, fps)
    every = find_strides(p, fps, "left") + find_strides(p, fps, "right")
    middle = (p.shape[0] - 1) / 2
    best = min(abs((s.start + s.end) / 2 - middle) for s in every)
    assert abs((cycle.start + cycle.end) / 2 - middle) == best
    summary = cycle_summary(p, fps)
    assert summary["cycle_s"] == cycle.duration_s
    assert summary["stride_m"] == cycle.length_m
    assert summary["speed_mps"] == pytest.approx(1.3, rel=0.02)


def test_all_strides_are_both_feet_in_time_order():
    fps = 60.0
    p, truth = make_walk(fps=fps, duration=6.0, phase=0.3)
    every = find_all_strides(p, fps)
    assert sorted(every, key=lambda s: (s.start, s.foot)) == every
    assert [s for s in every if s.foot == "left"] == find_strides(p, fps, "left")
    assert [s for s in every if s.foot == "right"] == find_strides(p, fps, "right")
    assert len(every) == len(truth["left"]) + len(truth["right"]) - 2
    short, _ = make_walk(fps=fps, duration=0.9, cycle=1.1)
    assert find_all_strides(short, fps, require=False) == []
    with pytest.raises(GaitError, match="holds no complete stride: found 1 left and 1 right"):
        find_all_strides(short, fps)


def test_clip_too_short_for_a_stride_is_refused():
    fps = 60.0
    p, _ = make_walk(fps=fps, duration=0.9, cycle=1.1)
    with pytest.raises(GaitError, match="no complete stride") as info:
        walk_cycle(p, fps)
    assert "0.90 s" in info.value.message
    with pytest.raises(GaitError, match="no complete stride"):
        mean_speed(p, fps)
    assert find_strides(p, fps, "left") == []


def test_standing_still_has_no_stride():
    p, _ = make_walk(duration=3.0)
    still = np.repeat(p[:1], p.shape[0], axis=0)
    with pytest.raises(GaitError, match="no complete stride"):
        walk_cycle(still, 60.0)


def test_bad_arguments():
    p, _ = make_walk(duration=2.0)
    with pytest.raises(GaitError, match="'foot' parameter must be 'left' or 'right'"):
        find_foot_strikes(p, 60.0, "middle")
    with pytest.raises(GaitError, match="shape"):
        find_strides(p[:, :10], 60.0)
    with pytest.raises(GaitError, match="fps"):
        walk_cycle(p, 0.0)
    bad = p.copy()
    bad[3, 2, 1] = np.nan
    with pytest.raises(GaitError, match="NaN"):
        walk_cycle(bad, 60.0)
    with pytest.raises(GaitError, match="bad frame range"):
        walking_speed(p, 60.0, 10, 10)
    with pytest.raises(GaitError, match="empty frame range"):
        stride_length(p, 5, 5)


# ---------------------------------------------------------------------------------------------
# the shared Bandai-Namco walks (read with evakit.gait.bvh)

REAL = ["angry", "happy", "normal", "sad"]


@pytest.fixture(scope="module")
def real_walks(mocap_dir):
    from evakit.gait.bvh import read_bvh

    return {e: read_bvh(mocap_dir / f"dataset-1_walk_{e}_001.bvh") for e in REAL}


@pytest.mark.parametrize("emotion", REAL)
def test_real_walk_strikes_alternate_and_strides_are_regular(real_walks, emotion):
    gait = real_walks[emotion]
    left = find_foot_strikes(gait.positions, gait.fps, "left")
    right = find_foot_strikes(gait.positions, gait.fps, "right")
    assert len(left) >= 5 and len(right) >= 4  # 143..347 frames of steady walking
    # exactly one right strike between consecutive left strikes (and vice versa)
    for a, b in zip(left[:-1], left[1:], strict=True):
        assert np.sum((right > a) & (right < b)) == 1
    for a, b in zip(right[:-1], right[1:], strict=True):
        assert np.sum((left > a) & (left < b)) == 1
    durations = np.array([s.duration_s for s in find_strides(gait.positions, gait.fps, "left")])
    assert np.all(np.abs(durations / np.median(durations) - 1) < 0.1)
    assert 0.6 < np.median(durations) < 2.0


@pytest.mark.parametrize("emotion", REAL)
def test_real_walk_cut_mid_stride_and_noisy(real_walks, emotion):
    gait = real_walks[emotion]
    p, fps = gait.positions.astype(float), gait.fps
    full = find_foot_strikes(p, fps, "left")
    for cut in (3, 8, 13):  # frames dropped at the start: the clip now starts mid-stride
        strikes = find_foot_strikes(p[cut:], fps, "left")
        # a strike in the first 0.1 s shows too little swing to be certain: either is fine
        strikes = strikes[strikes >= 4]
        expected = full[full - cut >= 4] - cut
        assert len(strikes) == len(expected)
        assert np.max(np.abs(strikes - expected)) <= 1
    noisy = p + np.random.default_rng(1).normal(0, 0.005, p.shape)
    strikes = find_foot_strikes(noisy, fps, "left")
    assert len(strikes) == len(full) and np.max(np.abs(strikes - full)) <= 2
    assert mean_speed(noisy, fps) == pytest.approx(mean_speed(p, fps), rel=0.02)
