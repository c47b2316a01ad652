"""Layout geometry: polygon winding, inside/clearance tests, layout checks, spawn sampling."""

from __future__ import annotations

import numpy as np
import pytest

from evakit.config import load_layout
from evakit.config.schema import Layout
from evakit.errors import ConfigError, SimulationError
from evakit.sim.scenario import (
    check_layout,
    distance_to_obstacles,
    is_simple,
    layout_polygons,
    navigation_polygons,
    on_walkable,
    points_in_polygon,
    regular_polygon,
    rvo_polygon,
    sample_spawn,
    segment_clearance,
    signed_area,
)

SQUARE_CW = [(0, 0), (0, 2), (2, 2), (2, 0)]  # clockwise in (x, z): area -4


def test_winding():
    assert signed_area(SQUARE_CW) == pytest.approx(-4.0)
    ccw = rvo_polygon(SQUARE_CW)
    assert signed_area(ccw) == pytest.approx(4.0)
    assert rvo_polygon([*SQUARE_CW, SQUARE_CW[0]]).shape == (4, 2)  # closing point dropped
    assert signed_area(regular_polygon((1, 1), 0.5, 8)) > 0


def test_simple_polygon():
    assert is_simple(SQUARE_CW)
    assert not is_simple([(0, 0), (2, 2), (2, 0), (0, 2)])  # a bow tie


def test_inside_and_distances():
    sq = rvo_polygon(SQUARE_CW)
    inside = points_in_polygon([[1, 1], [3, 1], [1, -0.1]], sq)
    assert inside.tolist() == [True, False, False]
    d = distance_to_obstacles([[1, 1], [3, 1], [3, 3], [1, 1.5]], [sq])
    assert d == pytest.approx([-1.0, 1.0, np.sqrt(2), -0.5])
    assert np.isinf(distance_to_obstacles([[0, 0]], [])[0])
    clear = segment_clearance([[-1, -1], [-1, 3], [3, -1]], [[-1, 3], [3, 3], [3, 3]], [sq])
    assert clear == pytest.approx([1.0, 1.0, 1.0])
    assert segment_clearance([[-1, 1]], [[3, 1]], [sq])[0] == 0.0  # crosses


def minimal_layout(**kw) -> Layout:
    data = {
        "id": "t",
        "extent": {"x": [-10, 10], "z": [-10, 10]},
        "participant": {"position": [0, -9], "look_at": [0, 0]},
        "obstacles": [{"kind": "block", "polygon": [[-1, -1], [1, -1], [1, 1], [-1, 1]]}],
        "spawn": [{"x": [-8, 8], "z": [-8, -4]}],
        "goals": [[-5, 5], [5, 5], [0, -5]],
    }
    data.update(kw)
    return Layout.model_validate(data)


def test_check_layout_accepts_the_minimal_one():
    check_layout(minimal_layout(), 0.3)
    assert len(navigation_polygons(minimal_layout())) == 2  # + the participant


@pytest.mark.parametrize(
    "kw, message",
    [
        ({"goals": [[0, 0], [5, 5]]}, r"goals\[0\].*from an obstacle"),
        ({"goals": [[0, -8.9], [5, 5]]}, r"goals\[0\].*participant"),
        ({"goals": [[20, 0], [5, 5]]}, r"goals\[0\].*outside the extent"),
        ({"goals": [], "routes": [[[-5, 0], [5, 0]]]}, r"routes\[0\] leg 0"),
        ({"goals": [], "routes": [[[-5, 0]]]}, "at least 2 waypoints"),
        ({"spawn": [{"x": [-8, 12], "z": [0, 1]}]}, r"spawn\[0\].*outside"),
        ({"obstacles": [{"polygon": [[0, 0], [3, 3], [3, 0], [0, 2]]}]}, "cross each other"),
        ({"obstacles": [{"polygon": [[0, 0], [1, 1], [2, 2]]}]}, "zero area"),
        ({"participant": {"position": [0.5, 0.5], "look_at": [0, 5]}}, "participant.*obstacle"),
        ({"participant": {"position": [0, 11], "look_at": [0, 5]}}, "participant.*outside"),
        ({"participant": {"position": [0, -9], "look_at": [0, -9]}}, "look_at must differ"),
    ],
)
def test_check_layout_errors_name_the_key(kw, message):
    with pytest.raises(ConfigError, match=message):
        check_layout(minimal_layout(**kw), 0.3)


WALK = [  # a sidewalk along z = -9 ... -7 and a crossing strip up the middle, |x| < 1
    {"kind": "sidewalk", "polygon": [[-10, -9.5], [10, -9.5], [10, -7], [-10, -7]]},
    {"kind": "crosswalk", "polygon": [[-1, -7], [1, -7], [1, 9], [-1, 9]]},
]


def test_walkable_surfaces_hold_goals_and_route_legs():
    ok = minimal_layout(
        surfaces=WALK, walkable=["sidewalk", "crosswalk"], obstacles=[], goals=[],
        routes=[[[-6, -8], [0, -8], [0, 5], [0.5, 5], [0.5, -8]]],
    )
    check_layout(ok, 0.3)
    assert on_walkable(ok, [[0, 3], [5, -8], [5, 3], [1.04, 3]]).tolist() == [
        True, True, False, True  # on the edge within the 5 cm tolerance
    ]
    # a leg from the sidewalk across the lawn
    bad = ok.model_copy(update={"routes": (((-6.0, -8.0), (5.0, 3.0)),)})
    with pytest.raises(ConfigError, match=r"routes\[0\] leg 0 .*leaves the walkable surfaces"):
        check_layout(bad, 0.3)
    goals = ok.model_copy(update={"routes": (), "goals": ((0.0, 3.0), (5.0, 3.0))})
    with pytest.raises(ConfigError, match=r"goals\[1\] \[5.0, 3.0\] is not on a walkable"):
        check_layout(goals, 0.3)
    # without 'walkable' all the ground is
    assert on_walkable(minimal_layout(), [[5, 3], [11, 0]]).tolist() == [True, False]


def test_walkable_kinds_must_name_surfaces():
    with pytest.raises(ValueError, match="walkable surface kind 'road' is not the kind"):
        minimal_layout(surfaces=WALK, walkable=["road"])


@pytest.mark.parametrize("scenario", ["crossing", "garden", "parking", "scifi"])
def test_study_layouts_are_walkable(eva_study, scenario):
    layout = load_layout(eva_study.layout_path(scenario))
    assert layout.id == scenario
    check_layout(layout, eva_study.navigation.agent_radius)
    polys = layout_polygons(layout)
    assert all(signed_area(p) > 0 for p in polys)
    # the participant stands in the extent, outside every obstacle
    pv = np.array([layout.participant.position])
    assert distance_to_obstacles(pv, polys)[0] > 0.3
    n = eva_study.scenario(scenario).agents
    pts = sample_spawn(layout, n, np.random.default_rng(0), radius=0.3)
    assert pts.shape == (n, 2)


def test_spawn_sampling_is_seeded_and_clear():
    layout = minimal_layout()
    a = sample_spawn(layout, 20, np.random.default_rng(3), radius=0.3)
    b = sample_spawn(layout, 20, np.random.default_rng(3), radius=0.3)
    assert np.array_equal(a, b)
    assert np.all((a[:, 0] >= -8) & (a[:, 0] <= 8) & (a[:, 1] >= -8) & (a[:, 1] <= -4))
    d = np.linalg.norm(a[:, None] - a[None], axis=-1) + np.eye(20) * 9
    assert d.min() >= 0.7 - 1e-9
    assert distance_to_obstacles(a, navigation_polygons(layout)).min() >= 0.4 - 1e-9


def test_spawn_sampling_fails_cleanly_when_full():
    layout = minimal_layout(spawn=[{"x": [4, 5], "z": [-5, -4]}])
    with pytest.raises(SimulationError, match="could not place agent"):
        sample_spawn(layout, 10, np.random.default_rng(0), radius=0.3, max_tries=50)
