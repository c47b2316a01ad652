"""The live protocol: pose messages are checked and counted, frames round-trip."""

from __future__ import annotations

import struct

import numpy as np
import pytest

from evakit.web.protocol import (
    POSE_BURST,
    POSE_BYTES,
    PoseGate,
    decode_frame,
    encode_frame,
    encode_pose,
)

AREA = ((5.5, 8.5), (5.5, 8.5))


def gate() -> PoseGate:
    return PoseGate(area_x=AREA[0], area_z=AREA[1])


def test_a_good_pose_is_taken_and_normalised():
    g = gate()
    pose = g.check(encode_pose(12.5, [7.0, 1.6, 7.2], [0, 0.2, 0, 0.9]), now=0.0)
    assert pose is not None
    assert pose.client_ms == 12.5
    np.testing.assert_allclose(pose.eye, [7.0, 1.6, 7.2])
    assert np.linalg.norm(pose.quat) == pytest.approx(1.0)
    assert g.counts() == {"accepted": 1, "dropped": dict.fromkeys(g.dropped, 0)}


@pytest.mark.parametrize(
    ("data", "reason"),
    [
        (b"", "length"),
        (b"\x00" * (POSE_BYTES - 1), "length"),
        (b"\x00" * (POSE_BYTES + 8), "length"),
        (encode_pose(0, [np.nan, 1.6, 7], [0, 0, 0, 1]), "not_finite"),
        (encode_pose(0, [7, 1.6, 7], [0, 0, 0, np.inf]), "not_finite"),
        (encode_pose(np.nan, [7, 1.6, 7], [0, 0, 0, 1]), "not_finite"),
        (encode_pose(0, [1e300, 1.6, 7], [0, 0, 0, 1]), "out_of_area"),
        (encode_pose(0, [7, 1.6, -1e9], [0, 0, 0, 1]), "out_of_area"),
        (encode_pose(0, [9.1, 1.6, 7], [0, 0, 0, 1]), "out_of_area"),  # margin is 0.5 m
        (encode_pose(0, [7, 40.0, 7], [0, 0, 0, 1]), "eye_height"),
        (encode_pose(0, [7, -1.0, 7], [0, 0, 0, 1]), "eye_height"),
        (encode_pose(0, [7, 1.6, 7], [0, 0, 0, 0]), "quaternion"),
        (encode_pose(0, [7, 1.6, 7], [0, 0, 0, 1e6]), "quaternion"),
    ],
)
def test_bad_poses_are_dropped_and_counted(data, reason):
    g = gate()
    assert g.check(data, now=0.0) is None
    assert g.dropped[reason] == 1
    assert g.dropped_total == 1 and g.accepted == 0


def test_a_pose_just_outside_the_area_is_kept_within_the_margin():
    assert gate().check(encode_pose(0, [8.9, 1.6, 5.1], [0, 0, 0, 1]), now=0.0) is not None


def test_flooding_is_dropped_beyond_the_burst_and_recovers():
    g = gate()
    msg = encode_pose(0, [7, 1.6, 7], [0, 0, 0, 1])
    taken = sum(g.check(msg, now=1.0) is not None for _ in range(1000))
    assert taken == POSE_BURST
    assert g.dropped["flood"] == 1000 - POSE_BURST
    # a second later the bucket has refilled
    assert g.check(msg, now=2.0) is not None


def test_a_90_hz_client_is_never_flood_limited():
    g = gate()
    msg = encode_pose(0, [7, 1.6, 7], [0, 0, 0, 1])
    assert all(g.check(msg, now=k / 90) is not None for k in range(900))
    assert g.dropped_total == 0


@pytest.mark.parametrize("text", ["", "not json", "[1, 2]", '{"type": "teleport"}',
                                  '{"no": "type"}', "{" * 5000, '"end"'])
def test_bad_control_messages_are_dropped(text):
    g = gate()
    assert g.control(text, now=0.0) is None
    assert g.dropped["malformed"] == 1


def test_the_end_message_is_understood():
    assert gate().control('{"type": "end"}', now=0.0) == {"type": "end"}


def test_pose_layout_is_eight_little_endian_doubles():
    data = encode_pose(1, [2, 3, 4], [5, 6, 7, 8])
    assert len(data) == POSE_BYTES == 64
    assert struct.unpack("<8d", data) == (1, 2, 3, 4, 5, 6, 7, 8)


def test_frames_round_trip():
    rng = np.random.default_rng(0)
    joints = rng.normal(size=(3, 16, 3)).astype(np.float32)
    yaw, pitch = rng.normal(size=3), rng.normal(size=3)
    f = decode_frame(encode_frame(7, 0.5, 123.0, joints, yaw, pitch))
    assert (f["step"], f["time_s"], f["echo_ms"]) == (7, 0.5, 123.0)
    np.testing.assert_array_equal(f["joints"], joints)
    np.testing.assert_allclose(f["head_yaw"], yaw, rtol=1e-6)
    np.testing.assert_allclose(f["head_pitch"], pitch, rtol=1e-6)
    assert len(encode_frame(0, 0, 0, joints, yaw, pitch)) == 32 + 3 * 50 * 4


def test_a_truncated_frame_is_refused():
    data = encode_frame(0, 0, 0, np.zeros((2, 16, 3)), np.zeros(2), np.zeros(2))
    with pytest.raises(ValueError, match="float32"):
        decode_frame(data[:-4])
    with pytest.raises(ValueError, match="at least"):
        decode_frame(data[:10])
