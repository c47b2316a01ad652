"""A procedural test walker for the renderer's tests.

Not a gait model (that is :mod:`evakit.gait.synth`): a sinusoidal sagittal-plane walk on the
canonical skeleton with Winter's segment proportions (fractions of height, after Drillis &
Contini, see ``gait-kinematics.md``), so the renderer can be exercised without a gait library.
"""

from __future__ import annotations

import numpy as np

from evakit.gait.skeleton import (
    HEAD,
    L_ELBOW,
    L_FOOT,
    L_HAND,
    L_HIP,
    L_KNEE,
    L_SHOULDER,
    N_JOINTS,
    NECK,
    R_ELBOW,
    R_FOOT,
    R_HAND,
    R_HIP,
    R_KNEE,
    R_SHOULDER,
    ROOT,
    SPINE,
)


def procedural_walk(
    frames: int,
    fps: float,
    *,
    speed: float = 1.3,
    height: float = 1.75,
    cadence_hz: float = 0.9,
    phase: float = 0.0,
) -> np.ndarray:
    """Joint positions of a walker going along +Z from the origin.

    Parameters
    ----------
    frames : int
        Number of frames.
    fps : float
        Frames per second.
    speed : float, default 1.3
        Walking speed, m/s.
    height : float, default 1.75
        Body height, metres.
    cadence_hz : float, default 0.9
        Strides (left-right cycles) per second.
    phase : float, default 0
        Phase offset of the cycle, radians.

    Returns
    -------
    ndarray, float32, shape (frames, 16, 3)
    """
    H = height
    t = np.arange(frames) / fps
    ph = 2 * np.pi * cadence_hz * t + phase
    p = np.zeros((frames, N_JOINTS, 3))
    hip_y = 0.530 * H + 0.012 * H * np.cos(2 * ph)
    root = np.column_stack([np.zeros(frames), hip_y, speed * t])
    p[:, ROOT] = root
    p[:, SPINE] = root + [0, 0.14 * H, 0.01]
    p[:, NECK] = root + [0, 0.288 * H, 0.02]
    p[:, HEAD] = root + [0, 0.40 * H, 0.03]
    thigh, shank = 0.245 * H, 0.246 * H
    upper, fore = 0.186 * H, 0.146 * H
    for side, (hip, knee, foot, sh, el, ha) in (
        (1.0, (L_HIP, L_KNEE, L_FOOT, L_SHOULDER, L_ELBOW, L_HAND)),
        (-1.0, (R_HIP, R_KNEE, R_FOOT, R_SHOULDER, R_ELBOW, R_HAND)),
    ):
        phi = ph if side > 0 else ph + np.pi
        hip_angle = np.radians(22.0) * np.sin(phi)
        knee_flex = np.radians(5.0) + np.radians(32.0) * np.clip(np.sin(phi + 1.2), 0, None)
        p[:, hip] = root + [side * 0.0955 * H, 0, 0]
        kv = np.column_stack([np.zeros(frames), -np.cos(hip_angle), np.sin(hip_angle)])
        p[:, knee] = p[:, hip] + thigh * kv
        shin_angle = hip_angle - knee_flex
        fv = np.column_stack([np.zeros(frames), -np.cos(shin_angle), np.sin(shin_angle)])
        p[:, foot] = p[:, knee] + shank * fv
        p[:, sh] = p[:, NECK] + [side * 0.1295 * H, -0.01 * H, -0.01]
        arm = -0.7 * hip_angle
        av = np.column_stack([np.full(frames, side * 0.08), -np.cos(arm), np.sin(arm)])
        p[:, el] = p[:, sh] + upper * av / np.linalg.norm(av, axis=1, keepdims=True)
        fa = arm + np.radians(15.0)
        fv2 = np.column_stack([np.full(frames, side * 0.05), -np.cos(fa), np.sin(fa)])
        p[:, ha] = p[:, el] + fore * fv2 / np.linalg.norm(fv2, axis=1, keepdims=True)
    return p.astype(np.float32)


def place(joints: np.ndarray, x: float, z: float, yaw: float) -> np.ndarray:
    """Turn a +Z walker by ``yaw`` (radians, +Z towards +X), then move it to ``(x, z)``."""
    c, s = np.cos(yaw), np.sin(yaw)
    rot = np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])
    out = np.asarray(joints, dtype=np.float64) @ rot.T
    out[..., 0] += x
    out[..., 2] += z
    return out.astype(np.float32)
