"""Rendered frames: not blank, agents where the camera should see them, deterministic."""

from __future__ import annotations

import numpy as np
import pytest
from walker import place, procedural_walk

from evakit.gait.skeleton import HEAD, L_KNEE, ROOT, SPINE
from evakit.render.camera import participant_camera, project
from evakit.render.mannequin import SKULL, with_skull
from evakit.render.scene import AgentTrack, SceneRenderer, agent_colors_differ

W, H = 96, 72


@pytest.fixture(scope="module")
def renders(layout_yaml):
    """Background-only and with-agent renders of the same layout and camera."""
    import yaml

    from evakit.config.schema import Layout

    layout = Layout.model_validate(yaml.safe_load(layout_yaml))
    cam = participant_camera((0, 0), 1.65, (0, 8), 70.0)
    j = place(procedural_walk(4, 10.0), 0.5, 5.0, np.pi)  # towards the participant
    track = AgentTrack(j, "male")
    with SceneRenderer([], cam, W, H, layout=layout) as r:
        empty = r.render(0)
    with SceneRenderer([track], cam, W, H, layout=layout) as r:
        full = [r.render(i) for i in range(4)]
        lift = r.figures[0].lift
        again = r.render(2)
    with SceneRenderer([track], cam, W, H, layout=layout) as r:
        fresh = r.render(2)
    return dict(cam=cam, joints=j, lift=lift, empty=empty, full=full, again=again, fresh=fresh)


def test_frame_is_not_blank(renders):
    img = renders["full"][0]
    assert img.shape == (H, W, 3) and img.dtype == np.uint8
    assert img.std() > 10
    # sky at the top, ground below: the two halves differ
    assert np.abs(img[:5].mean((0, 1)) - img[-5:].mean((0, 1))).max() > 10


def test_agent_appears_where_its_joints_project(renders):
    diff = agent_colors_differ(renders["full"][1], renders["empty"])
    j = renders["joints"][1].astype(float).copy()
    j[:, 1] += renders["lift"]
    for joint in (HEAD, SPINE, ROOT, L_KNEE):
        c, r = project(j[joint], renders["cam"], W, H)
        assert 0 <= c < W and 0 <= r < H
        patch = diff[int(r) - 1:int(r) + 2, int(c) - 1:int(c) + 2]
        assert patch.any(), f"joint {joint} at pixel ({c:.1f}, {r:.1f}) shows no agent"
    # and the agent is small: most of the picture is the untouched background
    assert diff.mean() < 0.2
    assert not diff[:8].any()  # nothing in the sky above it


def test_frames_are_deterministic(renders):
    assert np.array_equal(renders["again"], renders["full"][2])
    assert np.array_equal(renders["fresh"], renders["full"][2])


def test_agents_move_between_frames(renders):
    assert not np.array_equal(renders["full"][0], renders["full"][3])


def test_gaze_direction_shows_on_the_head():
    """A head turned to the camera looks different from one turned away (face vs hair)."""
    cam = participant_camera((0, 0), 1.6, (0, 3), 30.0)
    j = place(procedural_walk(1, 10.0), 0.0, 3.0, np.pi)
    looks = {}
    for name, yaw in (("towards", np.pi), ("away", 0.0)):
        tr = AgentTrack(j, "male", head_yaw=np.array([yaw]), head_pitch=np.zeros(1))
        with SceneRenderer([tr], cam, W, H) as r:
            looks[name] = r.render(0)
            jj = j[0].astype(float) + [0, r.figures[0].lift, 0]
    centre = with_skull(jj[None])[0, SKULL]
    c, row = project(centre, cam, W, H)
    box = (slice(int(row) - 3, int(row) + 4), slice(int(c) - 3, int(c) + 4))
    d = np.abs(looks["towards"][box].astype(int) - looks["away"][box].astype(int)).max(-1)
    assert (d > 25).mean() > 0.3


def test_mismatched_frame_counts_are_refused():
    from evakit.errors import RenderError

    cam = participant_camera((0, 0), 1.6, (0, 3), 60.0)
    a = AgentTrack(procedural_walk(3, 10.0))
    b = AgentTrack(procedural_walk(4, 10.0))
    with pytest.raises(RenderError, match="different frame counts"):
        SceneRenderer([a, b], cam, W, H)


def test_close_frees_the_context_and_a_second_close_does_nothing():
    cam = participant_camera((0, 0), 1.65, (0, 8), 70.0)
    r = SceneRenderer([], cam, 32, 32)
    offscreen = r.renderer
    first = r.render(0)
    assert first.shape == (32, 32, 3)
    r.close()
    assert r.renderer is None
    assert offscreen._renderer is None and offscreen._platform is None
    r.close()
    with SceneRenderer([], cam, 32, 32) as again:  # a new context after the freed one
        assert np.array_equal(again.render(0), first)


def test_meshes_at_the_same_distance_are_drawn_in_the_order_the_scene_was_built(layout_yaml):
    """pyrender breaks ties of its back-to-front sort by a set's order (object addresses):
    every scenery mesh sits at the origin, so the same trial rendered twice could differ in a
    few pixels where two surfaces meet at one depth (crossing, about one run in four)."""
    import yaml

    from evakit.config.schema import Layout

    layout = Layout.model_validate(yaml.safe_load(layout_yaml))
    cam = participant_camera((0, 0), 1.65, (0, 8), 70.0)
    track = AgentTrack(place(procedural_walk(2, 10.0), 0.5, 5.0, np.pi), "male")
    with SceneRenderer([track], cam, W, H, layout=layout) as r:
        drawn = r.renderer._renderer._sorted_mesh_nodes(r.scene)
        at_origin = [n for n in r.draw_order
                     if np.allclose(r.scene.get_pose(n)[:3, 3], 0.0)]
        assert len(at_origin) >= 3, "the test layout should have several scenery meshes"
        assert [n for n in drawn if n in set(at_origin)] == at_origin
        assert set(drawn) == set(r.scene.mesh_nodes)  # every mesh drawn, once
        assert len(drawn) == len(r.scene.mesh_nodes)
        # back to front still decides between different distances (the agent's parts)
        eye = r.scene.get_pose(r.scene.main_camera_node)[:3, 3]
        dist = [np.linalg.norm(r.scene.get_pose(n)[:3, 3] - eye) for n in drawn
                if not n.mesh.is_transparent]
        assert all(a >= b - 1e-9 for a, b in zip(dist, dist[1:], strict=False))


def test_draw_order_refuses_a_pyrender_it_does_not_know():
    from evakit.errors import RenderError
    from evakit.render.scene import draw_in_fixed_order

    class Renderer:  # what a changed pyrender would look like: no _sorted_mesh_nodes
        _renderer = object()

    with pytest.raises(RenderError, match="_sorted_mesh_nodes"):
        draw_in_fixed_order(Renderer(), [])
