"""Gait loops: eq. 5 speed, periodic frames, phase by distance (no foot sliding), heading."""

from __future__ import annotations

import numpy as np
import pytest

from evakit.errors import GaitError
from evakit.gait.library import Gait
from evakit.gait.skeleton import L_FOOT, R_FOOT, ROOT
from evakit.sim.bench import walking_gait
from evakit.sim.playback import GaitPlayer, make_loop, to_world


def test_loop_speed_is_eq5():
    g = walking_gait("a", speed=1.4, cycle_s=1.0, fps=30, strides=2)
    loop = make_loop(g)
    # eq. 5: root displacement over the loop / loop duration; the loop is the whole clip
    assert loop.num_frames == 60 and loop.period_s == pytest.approx(2.0)
    assert loop.speed_mps == pytest.approx(1.4, rel=1e-5)
    assert loop.length_m == pytest.approx(2.8, rel=1e-5)
    assert np.array_equal(loop.frames[-1], loop.frames[0])


def test_loop_turns_the_walk_to_plus_z():
    g = walking_gait("a", speed=1.2)
    yaw = np.radians(40.0)
    p = g.positions.astype(np.float64).copy()
    x, z = p[..., 0].copy(), p[..., 2].copy()
    p[..., 0] = x * np.cos(yaw) + z * np.sin(yaw)
    p[..., 2] = -x * np.sin(yaw) + z * np.cos(yaw)
    turned = Gait("b", p.astype(np.float32), g.fps, dict(g.meta))
    a, b = make_loop(g), make_loop(turned)
    assert b.speed_mps == pytest.approx(a.speed_mps, rel=1e-5)
    assert b.frames == pytest.approx(a.frames, abs=1e-4)


def test_loop_of_a_non_walking_gait_raises():
    g = walking_gait("a", speed=1.2)
    still = g.positions.copy()
    still[..., 2] -= g.positions[:, ROOT : ROOT + 1, 2]
    with pytest.raises(GaitError, match="walking gait"):
        make_loop(Gait("s", still, g.fps, {"source": "synth"}))
    with pytest.raises(GaitError, match="usable range"):
        make_loop(g, bounds=(5, 6))


def test_playback_reproduces_the_clip_at_its_own_speed():
    g = walking_gait("a", speed=1.3, cycle_s=1.1, fps=30)
    loop = make_loop(g)
    player = GaitPlayer([loop], np.zeros(1, dtype=int))
    step = loop.speed_mps / g.fps
    pos = g.positions.astype(np.float64)
    for t in range(1, 40):
        local = player.advance(np.array([step]))
        world = to_world(local, np.zeros(1), np.array([[0.0, step * t]]))
        # matches the clip at frame t, up to the root's sideways sway removed by the carrier
        expect = pos[t] - [pos[0, ROOT, 0], 0, pos[0, ROOT, 2]]
        assert world[0] == pytest.approx(expect.astype(np.float32), abs=2e-4)


@pytest.mark.parametrize("speed_factor", [0.4, 1.0, 1.7])
def test_stance_foot_does_not_slide_at_any_speed(speed_factor):
    # the agent walks along +X (heading 90 deg) slower or faster than its gait: feet planted
    # on the ground (y < 0.06) must stay put in the world
    g = walking_gait("a", speed=1.3, cycle_s=1.0, fps=30)
    loop = make_loop(g)
    player = GaitPlayer([loop], np.zeros(1, dtype=int))
    step = speed_factor * loop.speed_mps / 30
    heading = np.array([np.pi / 2])
    prev = None
    slides = []
    for t in range(1, 120):
        world = to_world(player.advance(np.array([step])), heading, np.array([[step * t, 2.0]]))
        if prev is not None:
            for foot in (L_FOOT, R_FOOT):
                if world[0, foot, 1] < 0.0501 and prev[0, foot, 1] < 0.0501:
                    slides.append(np.linalg.norm(world[0, foot, [0, 2]] - prev[0, foot, [0, 2]]))
        prev = world
    assert len(slides) > 40
    assert max(slides) < 2e-3


def test_stopped_agent_freezes_its_pose():
    loop = make_loop(walking_gait("a"))
    player = GaitPlayer([loop], np.zeros(2, dtype=int), start_distance=np.array([0.3, 0.9]))
    a = player.advance(np.zeros(2)).copy()
    b = player.advance(np.zeros(2))
    assert np.array_equal(a, b)
    assert not np.allclose(a[0], a[1])  # different start phases


def test_several_gaits_at_once():
    loops = [
        make_loop(walking_gait("a", speed=1.0, cycle_s=1.0)),
        make_loop(walking_gait("b", speed=1.6, cycle_s=1.2, fps=25)),
    ]
    player = GaitPlayer(loops, np.array([0, 1, 1, 0]))
    assert player.speeds() == pytest.approx([1.0, 1.6, 1.6, 1.0], rel=1e-5)
    out = player.advance(np.full(4, 0.05))
    single = GaitPlayer([loops[1]], np.zeros(1, dtype=int)).advance(np.array([0.05]))
    assert out[1] == pytest.approx(single[0])
    with pytest.raises(GaitError, match="loop indices"):
        GaitPlayer(loops, np.array([2]))


def test_to_world_heading_convention():
    # heading 0 faces +Z; heading +90 deg turns +Z towards +X; the agent's left (+X) goes to -Z
    local = np.zeros((1, 16, 3), dtype=np.float32)
    local[0, 1] = [0.0, 1.0, 1.0]  # a point ahead
    local[0, 2] = [1.0, 1.0, 0.0]  # a point on the left
    w = to_world(local, np.array([np.pi / 2]), np.array([[10.0, 20.0]]))
    assert w[0, 1] == pytest.approx([11.0, 1.0, 20.0], abs=1e-6)
    assert w[0, 2] == pytest.approx([10.0, 1.0, 19.0], abs=1e-6)
