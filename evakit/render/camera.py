"""Cameras: the participant's head-mounted view, the front view of a walker, projection.

pyrender (OpenGL) cameras look down their local -Z axis with +Y up; a camera pose is the
camera-to-world matrix.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from evakit.errors import RenderError
from evakit.render.geometry import normalize


@dataclass(frozen=True)
class CameraSpec:
    """A perspective camera: pose (camera-to-world 4x4), vertical field of view, clip planes."""

    pose: np.ndarray
    yfov_deg: float
    znear: float = 0.1
    zfar: float = 300.0

    def projection(self, width: int, height: int) -> np.ndarray:
        """The OpenGL projection matrix for an image of ``width`` x ``height`` pixels."""
        aspect = width / height
        f = 1.0 / np.tan(np.radians(self.yfov_deg) / 2)
        n, fa = self.znear, self.zfar
        return np.array(
            [
                [f / aspect, 0, 0, 0],
                [0, f, 0, 0],
                [0, 0, (fa + n) / (n - fa), 2 * fa * n / (n - fa)],
                [0, 0, -1, 0],
            ]
        )

    def to_pyrender(self, pyrender, width: int, height: int):
        """A ``pyrender.PerspectiveCamera`` with this field of view and the image's aspect."""
        return pyrender.PerspectiveCamera(
            yfov=np.radians(self.yfov_deg), znear=self.znear, zfar=self.zfar,
            aspectRatio=width / height,
        )


def look_at(eye, target, up=(0.0, 1.0, 0.0)) -> np.ndarray:
    """Camera-to-world matrix of a camera at ``eye`` looking at ``target``.

    Raises
    ------
    RenderError
        ``eye`` and ``target`` coincide, or the view direction is parallel to ``up``.
    """
    eye = np.asarray(eye, dtype=np.float64)
    target = np.asarray(target, dtype=np.float64)
    fwd = target - eye
    if np.linalg.norm(fwd) < 1e-9:
        raise RenderError("camera eye and look-at point coincide", bad_input=True)
    fwd = normalize(fwd)
    right = np.cross(fwd, np.asarray(up, dtype=np.float64))
    if np.linalg.norm(right) < 1e-9:
        raise RenderError("camera looks straight along the up axis", bad_input=True)
    right = normalize(right)
    true_up = np.cross(right, fwd)
    m = np.eye(4)
    m[:3, 0], m[:3, 1], m[:3, 2], m[:3, 3] = right, true_up, -fwd, eye
    return m


def participant_camera(
    position, eye_height: float, look_at_xz, fov_deg: float, *, pitch_deg: float = 0.0
) -> CameraSpec:
    """The participant's head-mounted view: at ``position`` (x, z), eyes at ``eye_height``.

    Parameters
    ----------
    position, look_at_xz : (float, float)
        Standing point and the ground point faced, (x, z) in metres.
    eye_height : float
        Eye height above the ground, metres.
    fov_deg : float
        Vertical field of view of the head-mounted display (``study.render.fov_deg``).
    pitch_deg : float, default 0
        Head tilt, positive looking down; 0 = level gaze towards ``look_at_xz``.
    """
    px, pz = map(float, position)
    tx, tz = map(float, look_at_xz)
    eye = np.array([px, eye_height, pz])
    d = np.array([tx - px, 0.0, tz - pz])
    if np.linalg.norm(d) < 1e-9:
        raise RenderError("participant look_at equals the participant position", bad_input=True)
    d = normalize(d)
    target = eye + d - np.array([0.0, np.tan(np.radians(pitch_deg)), 0.0])
    return CameraSpec(pose=look_at(eye, target), yfov_deg=float(fov_deg))


def front_camera(
    subject_xz, facing_yaw: float, *, distance: float = 4.0, height: float = 1.25,
    target_height: float = 0.95, fov_deg: float = 40.0,
) -> CameraSpec:
    """A camera ``distance`` m in front of a walker facing ``facing_yaw``, looking back at it."""
    x, z = map(float, subject_xz)
    f = np.array([np.sin(facing_yaw), 0.0, np.cos(facing_yaw)])
    eye = np.array([x, height, z]) + distance * f
    return CameraSpec(pose=look_at(eye, [x, target_height, z]), yfov_deg=fov_deg)


def project(points: np.ndarray, camera: CameraSpec, width: int, height: int) -> np.ndarray:
    """Pixel coordinates (column, row; row 0 at the top) of world points ``(..., 3)``.

    Points behind the camera get NaN.
    """
    pts = np.asarray(points, dtype=np.float64)
    hom = np.concatenate([pts, np.ones((*pts.shape[:-1], 1))], axis=-1)
    view = np.linalg.inv(camera.pose)
    clip = hom @ (camera.projection(width, height) @ view).T
    w = clip[..., 3:4]
    ndc = np.where(w > 1e-9, clip[..., :3] / np.where(w > 1e-9, w, 1.0), np.nan)
    col = (ndc[..., 0] + 1) / 2 * width
    row = (1 - ndc[..., 1]) / 2 * height
    return np.stack([col, row], axis=-1)
