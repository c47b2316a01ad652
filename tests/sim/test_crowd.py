"""Steering policy: preferred velocity at the gait's speed, new targets, routes, stuck agents."""

from __future__ import annotations

import numpy as np
import pytest

from evakit.config.schema import Layout
from evakit.errors import SimulationError
from evakit.sim.crowd import Steering, steering_for_layout, visibility_matrix
from evakit.sim.scenario import navigation_polygons

POINTS = np.array([[0.0, 10.0], [10.0, 0.0], [0.0, -10.0]])


def test_preferred_velocity_points_at_target_with_gait_speed():
    succ = ~np.eye(3, dtype=bool)
    st = Steering(POINTS, succ, [0, 1], [1.3, 0.9], goal_radius=0.5)
    v = st.update(np.array([[0.0, 0.0], [4.0, 3.0]]), 0.1, np.random.default_rng(0))
    assert np.hypot(*v.T) == pytest.approx([1.3, 0.9])
    assert v[0] == pytest.approx([0.0, 1.3])
    assert v[1] / 0.9 == pytest.approx(np.array([6.0, -3.0]) / np.hypot(6, 3))


def test_new_target_when_reached_is_a_successor():
    succ = np.array([[False, True, False], [False, False, True], [True, False, False]])
    st = Steering(POINTS, succ, [0, 1, 2], [1.0, 1.0, 1.0], goal_radius=0.5)
    v = st.update(POINTS + 0.1, 0.1, np.random.default_rng(0))
    assert st.target.tolist() == [1, 2, 0] and st.reached.tolist() == [1, 1, 1]
    assert np.hypot(*v.T) == pytest.approx([1.0, 1.0, 1.0])


def test_random_successor_is_seeded_and_uniform():
    succ = ~np.eye(3, dtype=bool)
    draws = []
    for seed in (1, 1, 2):
        st = Steering(POINTS, succ, np.zeros(3000, dtype=int), np.ones(3000), goal_radius=0.5)
        st.update(np.repeat(POINTS[:1], 3000, 0), 0.1, np.random.default_rng(seed))
        draws.append(st.target.copy())
    assert np.array_equal(draws[0], draws[1]) and not np.array_equal(draws[0], draws[2])
    assert set(draws[0]) == {1, 2}
    assert abs((draws[0] == 1).mean() - 0.5) < 0.05


def test_stuck_agent_moves_on():
    succ = ~np.eye(3, dtype=bool)
    st = Steering(POINTS, succ, [0], [1.0], goal_radius=0.5, stuck_s=2.0)
    rng = np.random.default_rng(0)
    for _ in range(25):  # 2.5 s standing still
        st.update(np.array([[5.0, 5.0]]), 0.1, rng)
    assert st.target[0] != 0 and st.reached[0] == 0


def test_steering_checks_its_inputs():
    with pytest.raises(SimulationError, match="no successor"):
        Steering(POINTS, np.zeros((3, 3), bool), [0], [1.0], goal_radius=0.5)
    with pytest.raises(SimulationError, match="point indices"):
        Steering(POINTS, ~np.eye(3, dtype=bool), [3], [1.0], goal_radius=0.5)
    with pytest.raises(SimulationError, match="one value per agent"):
        Steering(POINTS, ~np.eye(3, dtype=bool), [0], [1.0, 2.0], goal_radius=0.5)


def test_visibility_matrix_respects_obstacles():
    wall = np.array([[-1.0, -0.2], [1.0, -0.2], [1.0, 0.2], [-1.0, 0.2]])
    pts = np.array([[0.0, 3.0], [0.0, -3.0], [5.0, 0.0]])
    m = visibility_matrix(pts, [wall], 0.3)
    assert m.tolist() == [[False, False, True], [False, False, True], [True, True, False]]


def layout(**kw) -> Layout:
    data = {
        "id": "t",
        "extent": {"x": [-10, 10], "z": [-10, 10]},
        "participant": {"position": [0, -9.5], "look_at": [0, 0]},
        "obstacles": [{"polygon": [[-1, -1], [1, -1], [1, 1], [-1, 1]]}],
        "spawn": [{"x": [-8, 8], "z": [-8, -4]}],
        "goals": [[-5, 5], [5, 5], [0, -5], [5, -5]],
    }
    data.update(kw)
    return Layout.model_validate(data)


def test_routes_start_at_nearest_visible_waypoint_and_loop():
    lay = layout(goals=[], routes=[[[-5, -5], [5, -5], [5, 5], [-5, 5]], [[8, 8], [8, -8]]])
    polys = navigation_polygons(lay)
    start = np.array([[-4.0, -6.0], [7.0, 0.0], [0.0, -3.0]])
    st = steering_for_layout(
        lay,
        start,
        np.ones(3),
        np.random.default_rng(0),
        polygons=polys,
        agent_radius=0.3,
        goal_radius=0.5,
    )
    # agent 0 -> route 0, nearest (-5, -5); agent 1 -> route 1, nearest (8, -8) or (8, 8)
    assert st.points[st.target[0]].tolist() == [-5, -5]
    assert st.points[st.target[1]].tolist() in ([8, 8], [8, -8])
    assert st.points[st.target[2]].tolist() in ([-5, -5], [5, -5])  # route 0 again
    order = []
    pos = start.copy()
    for _ in range(4):
        pos[0] = st.points[st.target[0]]
        st.update(pos, 0.1, np.random.default_rng(0))
        order.append(st.points[st.target[0]].tolist())
    assert order == [[5, -5], [5, 5], [-5, 5], [-5, -5]]


def test_goals_start_visible_and_far_enough():
    lay = layout()
    polys = navigation_polygons(lay)
    start = np.array([[0.0, -2.5]] * 50)  # the block hides (-5, 5) and (5, 5) from here
    st = steering_for_layout(
        lay,
        start,
        np.ones(50),
        np.random.default_rng(1),
        polygons=polys,
        agent_radius=0.3,
        goal_radius=0.5,
    )
    chosen = {tuple(st.points[t]) for t in st.target}
    assert chosen == {(0.0, -5.0), (5.0, -5.0)}
    with pytest.raises(SimulationError, match="single goal"):
        steering_for_layout(
            layout(goals=[[5, 5]]),
            start,
            np.ones(50),
            np.random.default_rng(1),
            polygons=polys,
            agent_radius=0.3,
            goal_radius=0.5,
        )
