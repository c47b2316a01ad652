"""Polygons, extrusion, frames and projections."""

from __future__ import annotations

import numpy as np
import pytest

from evakit.errors import RenderError
from evakit.render.camera import participant_camera, project
from evakit.render.geometry import (
    extrude_xz,
    frames_from_axis,
    triangulate_polygon,
    yaw_pitch_matrix,
)

L_SHAPE = np.array([[0, 0], [4, 0], [4, 1], [1, 1], [1, 3], [0, 3]], dtype=float)  # area 6


def _area(poly, tris):
    a, b, c = poly[tris[:, 0]], poly[tris[:, 1]], poly[tris[:, 2]]
    return 0.5 * np.abs((b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1])
                        - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])).sum()


@pytest.mark.parametrize("poly", [L_SHAPE, L_SHAPE[::-1]])
def test_ear_clipping_covers_a_concave_polygon(poly):
    tris = triangulate_polygon(poly)
    assert tris.shape == (len(poly) - 2, 3)
    assert _area(poly, tris) == pytest.approx(6.0)


def test_extrusion_is_a_closed_solid_of_the_right_volume():
    m = extrude_xz(L_SHAPE, 0.0, 2.5)
    assert m.is_watertight
    assert m.volume == pytest.approx(6.0 * 2.5)
    assert m.bounds[:, 1].tolist() == [0.0, 2.5]


def test_degenerate_polygon_is_refused_with_its_name():
    bowtie = np.array([[0, 0], [1, 1], [1, 0], [0, 1]], dtype=float)  # signed area 0
    with pytest.raises(RenderError, match=r"obstacles\[3\]"):
        extrude_xz(bowtie, 0, 1, where="x.yaml: obstacles[3]")


def test_frames_from_axis_are_rotations_onto_the_axis():
    z = np.array([[0.3, -0.9, 0.1], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]])
    R = frames_from_axis(z)
    assert np.allclose(R[:, :, 2], z / np.linalg.norm(z, axis=1, keepdims=True))
    assert np.allclose(np.einsum("nij,nik->njk", R, R), np.eye(3))
    assert np.allclose(np.linalg.det(R), 1.0)


def test_yaw_and_pitch_conventions():
    # yaw +90 deg turns +Z towards +X (the heading convention of the trial manifests)
    assert np.allclose(yaw_pitch_matrix(np.pi / 2, 0.0) @ [0, 0, 1], [1, 0, 0], atol=1e-12)
    # pitch positive looks down
    fwd = yaw_pitch_matrix(0.0, np.radians(30)) @ [0, 0, 1]
    assert fwd[1] == pytest.approx(-0.5)


def test_projection_matches_pyrender_and_puts_the_target_at_the_centre():
    from evakit.render.backend import import_pyrender

    pr = import_pyrender()
    cam = participant_camera((1.0, 2.0), 1.6, (1.0, 10.0), 60.0)
    ours = cam.projection(96, 72)
    theirs = cam.to_pyrender(pr, 96, 72).get_projection_matrix(96, 72)
    assert np.allclose(ours, theirs)
    px = project(np.array([[1.0, 1.6, 10.0], [3.0, 1.6, 10.0], [1.0, 1.6, -5.0]]), cam, 96, 72)
    assert np.allclose(px[0], [48, 36])
    # looking along +Z with Y up, world +X is on the image's left
    assert px[1, 0] < 48
    assert np.isnan(px[2]).all()  # behind the camera
