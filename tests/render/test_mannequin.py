"""The articulated figure: poses, ground contact, meshes built once."""

from __future__ import annotations

import numpy as np
import pytest
from walker import place, procedural_walk

from evakit.gait.skeleton import HEAD, L_FOOT, R_FOOT
from evakit.render.mannequin import (
    FOOT_DROP,
    NODE_NAMES,
    SKULL,
    figure_poses,
    figure_style,
    ground_lift,
    head_angles_from_joints,
    with_skull,
)


def test_ground_lift_puts_the_lowest_sole_on_the_ground():
    j = procedural_walk(30, 30.0)
    j[..., 1] -= 0.2  # a clip that sinks into the floor
    lift = ground_lift(j)
    lowest = min(j[:, L_FOOT, 1].min(), j[:, R_FOOT, 1].min()) + lift - FOOT_DROP
    assert lowest == pytest.approx(0.0, abs=1e-6)


def test_head_pose_follows_yaw_and_pitch():
    j = procedural_walk(4, 30.0)
    yaw = np.full(4, np.radians(40.0))
    pitch = np.full(4, np.radians(20.0))
    poses = figure_poses(j, yaw, pitch)
    assert poses.shape == (4, len(NODE_NAMES), 4, 4)
    head = poses[:, NODE_NAMES.index("head")]
    fwd = head[:, :3, 2]  # the nose points along local +Z
    assert np.degrees(np.arctan2(fwd[:, 0], fwd[:, 2])) == pytest.approx(np.full(4, 40.0))
    assert np.degrees(np.arcsin(-fwd[:, 1])) == pytest.approx(np.full(4, 20.0))
    centre = with_skull(j)[:, SKULL]
    assert np.allclose(head[:, :3, 3], centre, atol=1e-5)
    # the skull sits above the head joint, on the neck->head line
    assert np.all(centre[:, 1] > j[:, HEAD, 1])


def test_head_angles_from_joints_see_the_walking_direction():
    j = place(procedural_walk(10, 30.0), 0.0, 0.0, np.radians(-60.0))
    yaw, _ = head_angles_from_joints(j)
    assert np.degrees(yaw) == pytest.approx(np.full(10, -60.0), abs=1.0)


def test_limb_capsules_span_their_bones():
    j = procedural_walk(5, 30.0)
    poses = figure_poses(j, np.zeros(5), np.zeros(5))
    k = NODE_NAMES.index("shin_l")
    from evakit.gait.skeleton import L_KNEE

    mid = 0.5 * (j[:, L_KNEE] + j[:, L_FOOT])
    axis = j[:, L_FOOT] - j[:, L_KNEE]
    axis /= np.linalg.norm(axis, axis=1, keepdims=True)
    assert np.allclose(poses[:, k, :3, 3], mid, atol=1e-5)
    assert np.allclose(poses[:, k, :3, 2], axis, atol=1e-5)


def test_styles_differ_by_gender_not_by_emotion():
    m, f = figure_style("male", 0), figure_style("female", 0)
    assert m.shirt != f.shirt
    assert f.hip_scale > m.hip_scale and f.shoulder_scale < m.shoulder_scale
    assert figure_style("male", 3) == figure_style("male", 3)


def test_meshes_are_built_once_and_reposed(layout):
    from evakit.render.backend import import_pyrender
    from evakit.render.mannequin import AgentFigure

    pr = import_pyrender()
    j = procedural_walk(3, 30.0)
    fig = AgentFigure(pr, j, figure_style("female", 1))
    scene = pr.Scene()
    fig.add_to(scene)
    meshes = [n.mesh for n in fig.nodes]
    fig.set_frame(scene, 2)
    assert [n.mesh for n in fig.nodes] == meshes
    assert np.allclose(scene.get_pose(fig.nodes[0]), fig.poses[2, 0])
