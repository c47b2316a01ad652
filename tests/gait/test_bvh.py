"""Tests of evakit.gait.bvh: parsing, forward kinematics, presets, mappings, units, axes,
heading, malformed files and the write/read round trip.

Reference values: forward kinematics is checked against an independent per-frame loop built
on the PyPI ``bvh`` parser and ``scipy.spatial.transform.Rotation`` (intrinsic Euler angles in
channel order); speeds against the root displacement read straight from the files' Hips
position channels.
"""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from evakit.errors import GaitError
from evakit.gait import skeleton as sk
from evakit.gait.bvh import (
    detect_preset,
    emotion_from_filename,
    facing_heading,
    forward_kinematics,
    import_bvh,
    load_mapping,
    parse_bvh,
    read_bvh,
    write_bvh,
)
from evakit.gait.cycle import mean_speed
from evakit.gait.library import Gait

WALKS = {
    "angry": "dataset-1_walk_angry_001.bvh",
    "happy": "dataset-1_walk_happy_001.bvh",
    "normal": "dataset-1_walk_normal_001.bvh",
    "sad": "dataset-1_walk_sad_001.bvh",
}


# ---------------------------------------------------------------------------------------------
# helpers


def bvh_text(joints, frames, frame_time=1 / 30):
    """BVH text from ``joints`` = [(name, parent, offset, channels, end_site_offset|None)]."""
    children = {i: [] for i in range(len(joints))}
    for i, j in enumerate(joints):
        if j[1] >= 0:
            children[j[1]].append(i)
    out = ["HIERARCHY"]

    def emit(i, depth):
        name, parent, offset, channels, end = joints[i]
        pad = "  " * depth
        out.append(f"{pad}{'ROOT' if parent < 0 else 'JOINT'} {name}")
        out.append(pad + "{")
        out.append(f"{pad}  OFFSET {offset[0]} {offset[1]} {offset[2]}")
        if channels:
            out.append(f"{pad}  CHANNELS {len(channels)} {' '.join(channels)}")
        for c in children[i]:
            emit(c, depth + 1)
        if end is not None:
            out.extend([f"{pad}  End Site", f"{pad}  {{",
                        f"{pad}    OFFSET {end[0]} {end[1]} {end[2]}", f"{pad}  }}"])
        out.append(pad + "}")

    emit(0, 0)
    frames = np.atleast_2d(frames)
    out.extend(["MOTION", f"Frames: {len(frames)}", f"Frame Time: {frame_time}"])
    out.extend(" ".join(f"{v:.9g}" for v in row) for row in frames)
    return "\n".join(out) + "\n"


def reference_fk(path):
    """World positions (file units) of every joint, per frame, with the PyPI bvh parser."""
    from bvh import Bvh

    mocap = Bvh(Path(path).read_text())
    names = mocap.get_joints_names()
    frames = np.array(mocap.frames, dtype=float)
    out = np.zeros((len(frames), len(names), 3))
    for t in range(len(frames)):
        glob_r, glob_p = {}, {}
        for k, name in enumerate(names):
            channels = mocap.joint_channels(name)
            col = mocap.get_joint_channels_index(name)
            trans = np.array(mocap.joint_offset(name), dtype=float)
            order, angles = "", []
            for c, ch in enumerate(channels):
                if ch.endswith("position"):
                    trans["XYZ".index(ch[0])] = frames[t, col + c]
                else:
                    order += ch[0]
                    angles.append(frames[t, col + c])
            local = Rotation.from_euler(order, angles, degrees=True) if order else (
                Rotation.identity())
            parent = mocap.joint_parent(name)
            if parent is None:
                glob_p[name], glob_r[name] = trans, local
            else:
                pr = glob_r[parent.name]
                glob_p[name] = glob_p[parent.name] + pr.apply(trans)
                glob_r[name] = pr * local
            out[t, k] = glob_p[name]
    return names, out


def procedural_gait(frames=90, fps=30.0, seed=0):
    """A walking-like canonical gait, with per-frame bone-length noise (not a rigid skeleton)."""
    rng = np.random.default_rng(seed)
    t = np.arange(frames) / fps
    rest = np.array([
        [0, 0.95, 0], [0, 1.2, 0], [0, 1.45, 0], [0, 1.6, 0.02],
        [0.18, 1.42, 0], [0.2, 1.13, 0], [0.21, 0.86, 0.03],
        [-0.18, 1.42, 0], [-0.2, 1.13, 0], [-0.21, 0.86, 0.03],
        [0.1, 0.92, 0], [0.11, 0.5, 0.02], [0.1, 0.08, 0],
        [-0.1, 0.92, 0], [-0.11, 0.5, 0.02], [-0.1, 0.08, 0],
    ])
    p = np.repeat(rest[None], frames, axis=0)
    p[:, :, 2] += 1.3 * t[:, None]
    phase = 2 * np.pi * t
    for j, s in ((sk.L_HAND, 1), (sk.R_HAND, -1), (sk.L_FOOT, -1), (sk.R_FOOT, 1)):
        p[:, j, 2] += s * 0.2 * np.sin(phase)
    p += rng.normal(0, 0.004, p.shape)
    return Gait("proc", p.astype(np.float32), fps, {"source": "test"})


def write(tmp_path, name, text):
    path = tmp_path / name
    path.write_text(text)
    return path


def edit_frames(path, out, fn):
    """Copy a BVH file with ``fn(values, frame_index) -> values`` applied to each frame line."""
    lines = Path(path).read_text().splitlines()
    start = next(i for i, line in enumerate(lines) if line.startswith("Frame Time")) + 1
    for k in range(start, len(lines)):
        values = np.array(lines[k].split(), dtype=float)
        lines[k] = " ".join(f"{v:.9g}" for v in fn(values, k - start))
    Path(out).write_text("\n".join(lines) + "\n")
    return Path(out)


# ---------------------------------------------------------------------------------------------
# parsing and forward kinematics


def test_parse_bandai_file(mocap_dir):
    bvh = parse_bvh(mocap_dir / WALKS["sad"])
    # README: 347 frames, 21 joints (+ the joint_Root carrier), 6 channels each
    assert bvh.motion.shape == (347, 22 * 6)
    assert bvh.fps == 30.0
    assert sum(j.is_end_site for j in bvh.joints) == 5
    assert bvh.joints[0].name == "joint_Root"
    assert bvh.joints[1].channels == (
        "Xposition", "Yposition", "Zposition", "Zrotation", "Xrotation", "Yrotation")


def test_fk_matches_an_independent_per_frame_loop(mocap_dir):
    path = mocap_dir / WALKS["angry"]
    names, ref = reference_fk(path)
    bvh = parse_bvh(path)
    ours, _ = forward_kinematics(bvh)
    index = [bvh.names.index(n) for n in names]
    np.testing.assert_allclose(ours[:, index], ref, atol=1e-6)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_fk_any_channel_order_and_position_channels(tmp_path, seed):
    rng = np.random.default_rng(seed)
    orders = ["XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX"]
    joints, frames_cols = [], []
    n_frames = 4
    for i in range(6):
        order = orders[rng.integers(6)]
        rot = [f"{a}rotation" for a in order]
        pos = [] if i not in (0, 3) else ["Xposition", "Yposition", "Zposition"]
        channels = pos[:2] + rot[:1] + pos[2:] + rot[1:] if i == 3 else pos + rot  # mixed
        offset = rng.normal(0, 10, 3).round(3)
        end = rng.normal(0, 5, 3).round(3) if i == 5 else None
        joints.append((f"j{i}", i - 1 if i > 0 else -1, offset, channels, end))
        for ch in channels:
            scale = 50.0 if ch.endswith("position") else 170.0
            frames_cols.append(rng.uniform(-scale, scale, n_frames))
    frames = np.column_stack(frames_cols)
    path = write(tmp_path, "orders.bvh", bvh_text(joints, frames))
    names, ref = reference_fk(path)
    bvh = parse_bvh(path)
    ours, _ = forward_kinematics(bvh)
    np.testing.assert_allclose(ours[:, [bvh.names.index(n) for n in names]], ref, atol=1e-9)
    # the End Site: its parent's position + its parent's rotation applied to the offset
    _, rot = forward_kinematics(bvh)
    k = bvh.names.index("j5/EndSite")
    expected = ours[:, k - 1] + np.einsum("tij,j->ti", rot[:, k - 1], joints[5][4])
    np.testing.assert_allclose(ours[:, k], expected, atol=1e-9)


def test_single_rotation_by_hand(tmp_path):
    # root at (1, 2, 3), child offset (0, 10, 0), root turned +90 deg about Z: the child goes
    # to (1 - 10, 2, 3) (a right-handed turn of +Y towards -X)
    joints = [
        ("a", -1, (0, 0, 0), ["Xposition", "Yposition", "Zposition", "Zrotation"], None),
        ("b", 0, (0, 10, 0), [], (0, 0, 0)),
    ]
    path = write(tmp_path, "hand.bvh", bvh_text(joints, [[1, 2, 3, 90]]))
    pos, _ = forward_kinematics(parse_bvh(path))
    np.testing.assert_allclose(pos[0, 1], [-9, 2, 3], atol=1e-12)


# ---------------------------------------------------------------------------------------------
# the real walks


def test_real_walks_import_facing_plus_z(mocap_dir):
    for name in WALKS.values():
        gait = read_bvh(mocap_dir / name)
        p = gait.positions.astype(float)
        assert gait.meta["skeleton"] == "bandai-namco"
        assert gait.meta["units_m"] == 0.01 and gait.meta["up_axis"] == "y"
        assert p.shape[1:] == (16, 3) and gait.fps == 30.0
        np.testing.assert_allclose(p[0, sk.ROOT, [0, 2]], 0.0, atol=1e-6)
        assert abs(facing_heading(p, 30)) < 1e-6
        travel = p[-1, sk.ROOT] - p[0, sk.ROOT]
        # the walker walks where it faces: +Z (left/right not swapped, not walking backwards)
        assert abs(math.degrees(math.atan2(travel[0], travel[2]))) < 15
        assert np.all(p[:, sk.L_HIP, 0] > p[:, sk.R_HIP, 0] - 0.05)
        # plausible human proportions, in metres
        assert 1.2 < np.median(p[:, sk.HEAD, 1]) < 1.8
        thigh = np.linalg.norm(p[:, sk.L_HIP] - p[:, sk.L_KNEE], axis=1)
        np.testing.assert_allclose(thigh, 0.390811, atol=1e-4)  # OFFSET of LowerLeg_L, cm


def root_channel_speed(path):
    """Hips X/Z position channels (cm): horizontal displacement first->last frame / duration."""
    bvh = parse_bvh(path)
    col = next(j.column for j in bvh.joints if j.name == "Hips")
    xz = bvh.motion[:, [col, col + 2]] / 100.0
    return float(np.linalg.norm(xz[-1] - xz[0]) / ((len(xz) - 1) * bvh.frame_time))


def test_real_walk_speeds_rank_and_match_root_displacement(mocap_dir):
    speeds = {}
    for emotion, name in WALKS.items():
        gait = read_bvh(mocap_dir / name)
        speeds[emotion] = mean_speed(gait.positions, gait.fps)
        estimate = root_channel_speed(mocap_dir / name)
        assert speeds[emotion] == pytest.approx(estimate, rel=0.10)
    assert speeds["angry"] > speeds["happy"] > speeds["normal"] > speeds["sad"]
    # the values measured from the root channels in ../shared/design/gait-kinematics.md
    brief = {"angry": 1.87, "happy": 1.36, "normal": 1.24, "sad": 0.59}
    for emotion, v in brief.items():
        assert speeds[emotion] == pytest.approx(v, rel=0.10)


def test_import_bvh_meta(mocap_dir):
    gaits = import_bvh([mocap_dir / WALKS["normal"]], gender="female")
    m = gaits[0].meta
    assert m["intended_emotion"] == "neutral" and m["gender"] == "female"
    assert m["subject"] == "dataset-1_walk_normal_001" and m["source"] == "bvh"
    assert 0.9 < m["cycle_s"] < 1.3 and 0.3 < m["stride_m"] < 1.0
    assert m["cycle_end"] > m["cycle_start"]


# ---------------------------------------------------------------------------------------------
# units, axes and heading


def test_units_up_axis_and_heading_are_normalised(mocap_dir, tmp_path):
    src = mocap_dir / WALKS["happy"]
    base = read_bvh(src)

    def zup_turned_metres(values, _):
        v = values.copy()
        # joint_Root rotations are columns 3 (Z), 4 (X), 5 (Y)
        v[4] = 90.0  # +90 deg about X: the file's up becomes +Z
        v[3] = 37.0  # and a turn about the (new) vertical, so the walker faces elsewhere
        pos_cols = np.arange(v.size).reshape(-1, 6)[:, :3].ravel()
        v[pos_cols] /= 100.0  # metres
        return v

    text = edit_frames(src, tmp_path / "zup.bvh", zup_turned_metres).read_text()
    # OFFSETs in metres too (End Sites use them)
    text = re.sub(r"OFFSET (\S+) (\S+) (\S+)",
                  lambda m: "OFFSET " + " ".join(f"{float(x) / 100:.9g}" for x in m.groups()), text)
    path = write(tmp_path, "zup_m.bvh", text)
    gait = read_bvh(path)
    assert gait.meta["up_axis"] == "z" and gait.meta["units_m"] == 1.0
    np.testing.assert_allclose(gait.positions, base.positions, atol=2e-4)


@pytest.mark.parametrize(("factor", "unit"), [(1.0, 0.01), (10.0, 0.001), (0.01, 1.0)])
def test_unit_detection(mocap_dir, tmp_path, factor, unit):
    src = mocap_dir / WALKS["angry"]

    def scale(values, _):
        v = values.copy()
        v[np.arange(v.size).reshape(-1, 6)[:, :3].ravel()] *= factor
        return v

    gait = read_bvh(edit_frames(src, tmp_path / "scaled.bvh", scale))
    assert gait.meta["units_m"] == unit
    np.testing.assert_allclose(gait.positions, read_bvh(src).positions, atol=1e-4)


def test_implausible_size_is_refused(mocap_dir, tmp_path):
    def tiny(values, _):
        v = values.copy()
        v[np.arange(v.size).reshape(-1, 6)[:, :3].ravel()] *= 1e-5
        return v

    path = edit_frames(mocap_dir / WALKS["angry"], tmp_path / "tiny.bvh", tiny)
    with pytest.raises(GaitError, match="cannot detect the units.*'units' in a mapping"):
        read_bvh(path)


# ---------------------------------------------------------------------------------------------
# presets and mappings

CMU = [
    ("Hips", -1, (0, 0, 0)), ("LHipJoint", 0, (0, 0, 0)), ("LeftUpLeg", 1, (1.36, -1.79, 0.84)),
    ("LeftLeg", 2, (2.45, -6.73, 0)), ("LeftFoot", 3, (2.56, -7.04, 0)),
    ("RHipJoint", 0, (0, 0, 0)), ("RightUpLeg", 5, (-1.31, -1.79, 0.84)),
    ("RightLeg", 6, (-2.54, -6.98, 0)), ("RightFoot", 7, (-2.57, -7.06, 0)),
    ("LowerBack", 0, (0, 0, 0)), ("Spine", 9, (0.03, 2.04, -0.02)),
    ("Spine1", 10, (0.06, 2.06, -0.06)), ("Neck", 11, (0, 0, 0)),
    ("Neck1", 12, (-0.03, 1.76, 0.02)),
    ("Head", 13, (-0.01, 1.76, 0.12)), ("LeftShoulder", 12, (0, 0, 0)),
    ("LeftArm", 15, (3.1, 0.4, 0)), ("LeftForeArm", 16, (4.8, 0, 0)),
    ("LeftHand", 17, (3.7, 0, 0)), ("RightShoulder", 12, (0, 0, 0)),
    ("RightArm", 19, (-3.1, 0.4, 0)), ("RightForeArm", 20, (-4.8, 0, 0)),
    ("RightHand", 21, (-3.7, 0, 0)),
]
"""A CMU-style hierarchy (names of the cgspeed conversions, offsets in CMU units)."""


def rig_file(tmp_path, rig, prefix="", name="rig.bvh", frames=3):
    joints = []
    for n, parent, off in rig:
        ch = ["Xposition", "Yposition", "Zposition", "Zrotation", "Yrotation", "Xrotation"] if (
            parent < 0) else ["Zrotation", "Yrotation", "Xrotation"]
        joints.append((prefix + n, parent, off, ch, (0, 1, 0) if n.endswith(("Hand", "Head")) else
                       None))
    rng = np.random.default_rng(0)
    n_cols = 6 + 3 * (len(rig) - 1)
    values = rng.uniform(-20, 20, (frames, n_cols))
    values[:, :3] = [0, 17, 0]  # root position; the angles are random
    return write(tmp_path, name, bvh_text(joints, values))


def test_cmu_preset_is_detected_and_scaled(tmp_path):
    path = rig_file(tmp_path, CMU)
    bvh = parse_bvh(path)
    assert detect_preset(bvh.names).name == "cmu"
    gait = read_bvh(path, skeleton="cmu")
    world, _ = forward_kinematics(bvh)
    units = 0.0254 / 0.45  # the CMU AMC unit: inches / 0.45
    assert gait.meta["units_m"] == pytest.approx(units)
    # distances are preserved by the axis and heading changes: compare a bone length
    want = np.linalg.norm(world[:, bvh.names.index("LeftForeArm")]
                          - world[:, bvh.names.index("LeftHand")], axis=1) * units
    got = np.linalg.norm(gait.positions[:, sk.L_ELBOW] - gait.positions[:, sk.L_HAND], axis=1)
    np.testing.assert_allclose(got, want, rtol=1e-5)
    want = np.linalg.norm(world[:, bvh.names.index("Hips")] - world[:, bvh.names.index("Spine1")],
                          axis=1) * units
    got = np.linalg.norm(gait.positions[:, sk.ROOT] - gait.positions[:, sk.SPINE], axis=1)
    np.testing.assert_allclose(got, want, rtol=1e-5)


MIXAMO = [
    ("Hips", -1, (0, 0, 0)), ("Spine", 0, (0, 9.9, 1.2)), ("Spine1", 1, (0, 11.6, 0)),
    ("Spine2", 2, (0, 13.3, 0)), ("Neck", 3, (0, 15.0, 0)), ("Head", 4, (0, 10.3, 3.1)),
    ("LeftShoulder", 3, (6.1, 9.1, 0.8)), ("LeftArm", 6, (12.9, 0, 0)),
    ("LeftForeArm", 7, (27.4, 0, 0)), ("LeftHand", 8, (27.6, 0, 0)),
    ("RightShoulder", 3, (-6.1, 9.1, 0.8)), ("RightArm", 10, (-12.9, 0, 0)),
    ("RightForeArm", 11, (-27.4, 0, 0)), ("RightHand", 12, (-27.6, 0, 0)),
    ("LeftUpLeg", 0, (9.1, -6.7, -0.1)), ("LeftLeg", 14, (0, -40.7, -0.2)),
    ("LeftFoot", 15, (0, -40.2, -1.5)), ("LeftToeBase", 16, (0, -8.5, 9.0)),
    ("RightUpLeg", 0, (-9.1, -6.7, -0.1)), ("RightLeg", 18, (0, -40.7, -0.2)),
    ("RightFoot", 19, (0, -40.2, -1.5)), ("RightToeBase", 20, (0, -8.5, 9.0)),
]
"""A Mixamo-style hierarchy (centimetres)."""


def test_mixamo_preset_strips_the_prefix(tmp_path):
    fixed = MIXAMO
    path = rig_file(tmp_path, fixed, prefix="mixamorig:")
    bvh = parse_bvh(path)
    assert detect_preset(bvh.names).name == "mixamo"
    gait = read_bvh(path)
    assert gait.meta["skeleton"] == "mixamo"
    world, _ = forward_kinematics(bvh)
    want = np.linalg.norm(world[:, bvh.names.index("mixamorig:LeftLeg")]
                          - world[:, bvh.names.index("mixamorig:LeftFoot")], axis=1)
    got = np.linalg.norm(gait.positions[:, sk.L_KNEE] - gait.positions[:, sk.L_FOOT], axis=1)
    np.testing.assert_allclose(got, want * gait.meta["units_m"], rtol=1e-5)


def test_unknown_rig_asks_for_a_mapping(tmp_path):
    rig = [(f"bone{i}", p, o) for i, (_, p, o) in enumerate(CMU)]
    with pytest.raises(GaitError, match="no skeleton preset .* write a mapping YAML") as info:
        read_bvh(rig_file(tmp_path, rig))
    assert info.value.exit_code == 2


BANDAI_MAPPING = """\
name: my-bandai
units: cm
up: y
joints:
  root: Hips
  spine: [Chest, Spine]
  neck: Neck
  head: Head
  l_shoulder: UpperArm_L
  l_elbow: LowerArm_L
  l_hand: Hand_L
  r_shoulder: UpperArm_R
  r_elbow: LowerArm_R
  r_hand: Hand_R
  l_hip: UpperLeg_L
  l_knee: LowerLeg_L
  l_foot: Foot_L
  r_hip: UpperLeg_R
  r_knee: LowerLeg_R
  r_foot: Foot_R
"""


def test_user_mapping_file(mocap_dir, tmp_path):
    mapping = write(tmp_path, "map.yaml", BANDAI_MAPPING)
    gait = read_bvh(mocap_dir / WALKS["sad"], skeleton=mapping)
    assert gait.meta["skeleton"] == "my-bandai"
    np.testing.assert_array_equal(gait.positions, read_bvh(mocap_dir / WALKS["sad"]).positions)
    # the mapping decides which joint is used: head mapped onto the chest joint
    other = write(tmp_path, "end.yaml", BANDAI_MAPPING.replace("  head: Head", "  head: Chest"))
    moved = read_bvh(mocap_dir / WALKS["sad"], skeleton=other)
    np.testing.assert_array_equal(moved.positions[:, sk.HEAD], moved.positions[:, sk.SPINE])


def test_mapping_naming_an_unknown_joint(mocap_dir, tmp_path):
    mapping = write(tmp_path, "bad.yaml", BANDAI_MAPPING.replace("l_knee: LowerLeg_L",
                                                                 "l_knee: Knee_L"))
    with pytest.raises(GaitError) as info:
        read_bvh(mocap_dir / WALKS["sad"], skeleton=mapping)
    msg = info.value.message
    assert msg.startswith(f"{mapping}:16: joints.l_knee: no joint named Knee_L in ")
    assert "LowerLeg_L" in msg  # lists the file's joints


@pytest.mark.parametrize(("edit", "pattern"), [
    (("  neck: Neck\n", "  nek: Neck\n"), r"map.yaml:7: joints.nek: unknown canonical joint"),
    (("  neck: Neck\n", ""), r"map.yaml:4: joints: missing canonical joint\(s\) neck"),
    (("units: cm", "units: furlongs"), r"map.yaml:2: 'units' must be auto, one of m, cm"),
    (("up: y", "up: w"), r"map.yaml:3: 'up' must be auto or one of"),
    (("name: my-bandai", "colour: red"), r"map.yaml:1: unknown key 'colour'"),
    (("  head: Head", "  head: [Head"), r"map.yaml:\d+: not valid YAML"),
])
def test_bad_mapping_files(tmp_path, edit, pattern):
    path = write(tmp_path, "map.yaml", BANDAI_MAPPING.replace(*edit))
    with pytest.raises(GaitError, match=pattern):
        load_mapping(path)


def test_unknown_preset(mocap_dir):
    with pytest.raises(GaitError, match="unknown skeleton preset 'vicon'; expected one of"):
        read_bvh(mocap_dir / WALKS["sad"], skeleton="vicon")


# ---------------------------------------------------------------------------------------------
# malformed files

SMALL = [
    ("a", -1, (0, 0, 0), ["Xposition", "Yposition", "Zposition", "Zrotation", "Xrotation",
                         "Yrotation"], None),
    ("b", 0, (0, 10, 0), ["Zrotation", "Xrotation", "Yrotation"], (0, 5, 0)),
]


def small_file(tmp_path, n=4):
    return bvh_text(SMALL, np.arange(n * 9, dtype=float).reshape(n, 9))


def test_truncated_motion_block(tmp_path):
    text = small_file(tmp_path)
    lines = text.splitlines()
    path = write(tmp_path, "cut.bvh", "\n".join(lines[:-2]) + "\n")
    with pytest.raises(GaitError) as info:
        parse_bvh(path)
    assert re.fullmatch(
        r".*cut\.bvh:\d+: MOTION block truncated: 'Frames: 4' \(line 17\) but only 2 frame "
        r"line\(s\) follow", info.value.message)
    assert info.value.exit_code == 2


def test_truncated_last_frame_line(tmp_path):
    text = small_file(tmp_path).rstrip("\n")
    path = write(tmp_path, "cut.bvh", text[: text.rfind(" ")])
    with pytest.raises(GaitError, match=r"cut\.bvh:22: frame 4 has 8 value\(s\), expected 9"):
        parse_bvh(path)


def test_wrong_channel_count_on_a_frame_line(tmp_path):
    lines = small_file(tmp_path).splitlines()
    lines[19] += " 1.5"  # frame 2, line 20
    path = write(tmp_path, "extra.bvh", "\n".join(lines))
    with pytest.raises(GaitError, match=r"extra\.bvh:20: frame 2 has 10 value\(s\), expected 9 "
                                        r"\(the number of CHANNELS"):
        parse_bvh(path)


def test_frames_count_larger_than_declared(tmp_path):
    path = write(tmp_path, "more.bvh", small_file(tmp_path).replace("Frames: 4", "Frames: 3"))
    with pytest.raises(GaitError, match=r"more\.bvh:22: 'Frames: 3' \(line 17\) does not match "
                                        r"the 4 frame lines"):
        parse_bvh(path)


def test_value_that_is_not_a_number(tmp_path):
    lines = small_file(tmp_path).splitlines()
    values = lines[20].split()  # frame 3, line 21
    values[4] = "1.2.3"
    lines[20] = " ".join(values)
    path = write(tmp_path, "nan.bvh", "\n".join(lines))
    with pytest.raises(GaitError, match=r"nan\.bvh:21: frame 3, value 5: expected a finite number, "
                                        r"found '1\.2\.3'"):
        parse_bvh(path)


@pytest.mark.parametrize(("edit", "pattern"), [
    (("CHANNELS 3 Zrotation", "CHANNELS 3 Wrotation"), r":9: unknown channel 'Wrotation'"),
    (("CHANNELS 3 Zrotation Xrotation Yrotation", "CHANNELS 4 Zrotation Xrotation Yrotation"),
     r":9: CHANNELS 4 of joint 'b' lists 3 channel name"),
    (("OFFSET 0 10 0", "OFFSET 0 ten 0"),
     r":8: expected an OFFSET value \(a number\), found 'ten'"),
    (("MOTION", "MOTIONS"), r":\d+: no MOTION block"),
    (("HIERARCHY", "HIERARCHIES"), r":1: not a BVH file"),
    (("Frame Time: ", "Frame Time: -"), r":18: expected 'Frame Time: SECONDS' \(a positive"),
    (("Frames: 4", "Frames: four"), r":17: expected 'Frames: N'"),
    (("JOINT b", "JOINT a"), r":6: joint name 'a' used twice"),
    (("  End Site", "  End Sight"), r":10: expected 'End Site', found 'End Sight'"),
])
def test_malformed_hierarchy(tmp_path, edit, pattern):
    path = write(tmp_path, "bad.bvh", small_file(tmp_path).replace(*edit, 1))
    with pytest.raises(GaitError, match=r"bad\.bvh" + pattern):
        parse_bvh(path)


def test_missing_brace(tmp_path):
    text = small_file(tmp_path)
    cut = text.replace("  }\n}\nMOTION", "  }\nMOTION")
    path = write(tmp_path, "brace.bvh", cut)
    with pytest.raises(GaitError, match=r"brace\.bvh:\d+: unexpected end of HIERARCHY inside "
                                        r"joint 'a', expected '}'"):
        parse_bvh(path)


def test_missing_file(tmp_path):
    with pytest.raises(GaitError, match="cannot read BVH file"):
        parse_bvh(tmp_path / "nope.bvh")


# ---------------------------------------------------------------------------------------------
# export round trip


def test_round_trip_real_walks(mocap_dir, tmp_path):
    for name in WALKS.values():
        gait = read_bvh(mocap_dir / name)
        back = read_bvh(write_bvh(gait, tmp_path / name))
        assert back.meta["skeleton"] == "evakit" and back.fps == gait.fps
        assert np.max(np.abs(back.positions - gait.positions)) < 1e-4


def test_round_trip_non_rigid_procedural_gait(tmp_path):
    gait = procedural_gait()
    path = write_bvh(gait, tmp_path / "proc.bvh")
    back = read_bvh(path)
    assert np.max(np.abs(back.positions - gait.positions)) < 1e-4
    assert back.fps == 30.0
    # the rotations point each limb and spine bone (OFFSET in the parent's frame) at its
    # child's real position, so viewers that ignore the position channels show the pose
    bvh = parse_bvh(path)
    assert [j.name for j in bvh.joints if not j.is_end_site] == list(sk.JOINTS)
    world, rot = forward_kinematics(bvh)
    names = bvh.names
    for parent, child in [("spine", "neck"), ("neck", "head"), ("l_shoulder", "l_elbow"),
                          ("l_elbow", "l_hand"), ("r_hip", "r_knee"), ("r_knee", "r_foot")]:
        j, c = names.index(parent), names.index(child)
        bone = np.einsum("tij,j->ti", rot[:, j], bvh.joints[c].offset)
        real = world[:, c] - world[:, j]
        cos = np.sum(bone * real, axis=1) / np.linalg.norm(bone, axis=1) / np.linalg.norm(
            real, axis=1)
        assert np.all(cos > 1 - 1e-9), (parent, child)


def test_round_trip_odd_fps_and_degenerate_pose(tmp_path):
    gait = procedural_gait(frames=5, fps=24.0)
    p = gait.positions.copy()
    p[:, sk.L_HAND] = p[:, sk.L_ELBOW] + (p[:, sk.L_SHOULDER] - p[:, sk.L_ELBOW])  # folded arm
    gait = Gait("odd", p, 24.0, {})
    back = read_bvh(write_bvh(gait, tmp_path / "odd.bvh"))
    assert back.fps == 24.0
    assert np.max(np.abs(back.positions - gait.positions)) < 1e-4


def test_emotion_from_filename():
    assert emotion_from_filename("dataset-1_walk_angry_001.bvh") == "angry"
    assert emotion_from_filename("dataset-1_walk_normal_001") == "neutral"
    assert emotion_from_filename("/x/Sad-walk.bvh") == "sad"
    assert emotion_from_filename("walk_001.bvh") is None
    assert emotion_from_filename("happy_to_sad.bvh") is None  # ambiguous
    assert emotion_from_filename("sadness.bvh") is None  # words, not substrings
