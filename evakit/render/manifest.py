"""Read trial manifests (``experiments/<name>/trials/*.npz``) for rendering.

The format is the simulator's (see the shared contracts): ``fps``, ``root_xz`` float[T, N, 2],
``heading`` float[T, N] (radians, yaw about +Y, 0 = +Z, positive towards +X), ``joints``
float[T, N, 16, 3] (world, after gaze), ``neck_flexion_deg`` and ``neck_rotation_deg`` float[T, N],
``emotion``, ``gender``, ``gait_id`` str[N], ``agent_radius`` and ``meta`` (JSON: scenario,
condition, seed, participant position, eye height and look_at, layout path, study, participant).
The file is read here directly (no simulator import), every field checked with a message naming
the file and the field.
"""

from __future__ import annotations

import json
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from evakit.errors import RenderError
from evakit.render.scene import AgentTrack

REQUIRED = (
    "fps", "root_xz", "heading", "joints", "neck_flexion_deg", "neck_rotation_deg",
    "emotion", "gender", "gait_id", "meta",
)
LIVE_FIELDS = ("participant_eye", "participant_quat")
"""Fields of a live recording (``evakit serve``) that move the camera along the recorded eye."""


@dataclass(frozen=True)
class Manifest:
    """A trial manifest, checked.

    Attributes
    ----------
    path : Path
    fps : float
    joints : ndarray, float32 (T, N, 16, 3)
    heading, neck_flexion_deg, neck_rotation_deg : ndarray, float32 (T, N)
    emotion, gender, gait_id : tuple of str
    meta : dict
    """

    path: Path
    fps: float
    joints: np.ndarray
    heading: np.ndarray
    neck_flexion_deg: np.ndarray
    neck_rotation_deg: np.ndarray
    emotion: tuple[str, ...]
    gender: tuple[str, ...]
    gait_id: tuple[str, ...]
    meta: dict[str, Any] = field(default_factory=dict)
    participant_eye: np.ndarray | None = None
    """Live recordings: float (T, 3) the participant's eye per frame."""
    participant_quat: np.ndarray | None = None
    """Live recordings: float (T, 4) their head orientation (x, y, z, w) per frame."""

    @property
    def frames(self) -> int:
        """Number of frames."""
        return int(self.joints.shape[0])

    @property
    def agents(self) -> int:
        """Number of agents."""
        return int(self.joints.shape[1])

    @property
    def duration_s(self) -> float:
        """Length in seconds."""
        return self.frames / self.fps

    def head_angles(self) -> tuple[np.ndarray, np.ndarray]:
        """Head yaw and pitch (radians, ``(T, N)``): heading + neck rotation, neck flexion."""
        yaw = self.heading.astype(np.float64) + np.radians(self.neck_rotation_deg)
        pitch = np.radians(self.neck_flexion_deg.astype(np.float64))
        return yaw, pitch

    def camera_poses(self, times_s: np.ndarray) -> np.ndarray | None:
        """The recorded eye's camera poses ``(len(times_s), 4, 4)`` (None: not a recording).

        Camera-to-world matrices (looking along the camera's -Z, OpenGL and three.js alike):
        the eye interpolated linearly between frames, the orientation normalised-linearly
        along the shorter arc; times past the end hold the last frame.
        """
        if self.participant_eye is None or self.participant_quat is None:
            return None
        pos = np.clip(np.asarray(times_s, dtype=np.float64) * self.fps, 0, self.frames - 1)
        i0 = np.floor(pos).astype(int)
        i1 = np.minimum(i0 + 1, self.frames - 1)
        w = (pos - i0)[:, None]
        eye = (1 - w) * self.participant_eye[i0] + w * self.participant_eye[i1]
        q0 = self.participant_quat[i0].astype(np.float64)
        q1 = self.participant_quat[i1].astype(np.float64)
        q1 = np.where(np.sum(q0 * q1, axis=1, keepdims=True) < 0, -q1, q1)
        q = (1 - w) * q0 + w * q1
        q /= np.linalg.norm(q, axis=1, keepdims=True)
        x, y, z, s = q.T
        m = np.zeros((len(q), 4, 4))
        m[:, 0, 0] = 1 - 2 * (y * y + z * z)
        m[:, 0, 1] = 2 * (x * y - z * s)
        m[:, 0, 2] = 2 * (x * z + y * s)
        m[:, 1, 0] = 2 * (x * y + z * s)
        m[:, 1, 1] = 1 - 2 * (x * x + z * z)
        m[:, 1, 2] = 2 * (y * z - x * s)
        m[:, 2, 0] = 2 * (x * z - y * s)
        m[:, 2, 1] = 2 * (y * z + x * s)
        m[:, 2, 2] = 1 - 2 * (x * x + y * y)
        m[:, :3, 3] = eye
        m[:, 3, 3] = 1.0
        return m

    def tracks(self, times_s: np.ndarray | None = None) -> list[AgentTrack]:
        """One :class:`AgentTrack` per agent, resampled at ``times_s`` (default: every frame).

        Joints are interpolated linearly between manifest frames, head yaw along the shorter
        arc; times past the end hold the last frame.
        """
        yaw, pitch = self.head_angles()
        if times_s is None:
            j, y, p = self.joints.astype(np.float64), yaw, pitch
        else:
            pos = np.clip(np.asarray(times_s, dtype=np.float64) * self.fps, 0, self.frames - 1)
            i0 = np.floor(pos).astype(int)
            i1 = np.minimum(i0 + 1, self.frames - 1)
            w = pos - i0
            j = (1 - w)[:, None, None, None] * self.joints[i0] + w[:, None, None, None] * \
                self.joints[i1]
            d = np.angle(np.exp(1j * (yaw[i1] - yaw[i0])))
            y = yaw[i0] + w[:, None] * d
            p = (1 - w)[:, None] * pitch[i0] + w[:, None] * pitch[i1]
        return [
            AgentTrack(joints=j[:, a], gender=self.gender[a], head_yaw=y[:, a],
                       head_pitch=p[:, a])
            for a in range(self.agents)
        ]


def read_manifest(path: str | Path) -> Manifest:
    """Read and check a trial manifest.

    Raises
    ------
    RenderError
        The file is missing, not an npz, lacks a field or has one of the wrong shape
        (bad input; the message names the file and the field).
    """
    path = Path(path)
    if not path.is_file():
        raise RenderError(f"{path}: trial manifest not found", bad_input=True)
    try:
        data = np.load(path, allow_pickle=False)
    except (OSError, ValueError, zipfile.BadZipFile) as exc:
        raise RenderError(f"{path}: not a readable .npz trial manifest ({exc})",
                          bad_input=True) from exc
    with data:
        missing = [k for k in REQUIRED if k not in data.files]
        if missing:
            raise RenderError(
                f"{path}: trial manifest lacks field(s) {', '.join(missing)} "
                f"(expected {', '.join(REQUIRED)})", bad_input=True,
            )
        fields = {k: data[k] for k in REQUIRED}
        live = {k: np.asarray(data[k], dtype=np.float64) for k in LIVE_FIELDS
                if k in data.files}
    joints = np.asarray(fields["joints"], dtype=np.float32)
    if joints.ndim != 4 or joints.shape[2:] != (16, 3) or joints.shape[0] < 1:
        raise RenderError(f"{path}: field 'joints' must have shape (T, N, 16, 3), got "
                          f"{joints.shape}", bad_input=True)
    T, N = joints.shape[:2]
    if not np.all(np.isfinite(joints)):
        raise RenderError(f"{path}: field 'joints' contains NaN or infinite values",
                          bad_input=True)
    arrays = {}
    for k in ("heading", "neck_flexion_deg", "neck_rotation_deg"):
        a = np.asarray(fields[k], dtype=np.float32)
        if a.shape != (T, N):
            raise RenderError(f"{path}: field '{k}' must have shape ({T}, {N}), got {a.shape}",
                              bad_input=True)
        arrays[k] = a
    strings = {}
    for k in ("emotion", "gender", "gait_id"):
        a = np.asarray(fields[k]).astype(str).reshape(-1)
        if a.shape != (N,):
            raise RenderError(f"{path}: field '{k}' must hold {N} strings, got {a.shape}",
                              bad_input=True)
        strings[k] = tuple(a.tolist())
    fps = float(np.asarray(fields["fps"]).reshape(()))
    if not fps > 0:
        raise RenderError(f"{path}: field 'fps' must be positive, got {fps}", bad_input=True)
    try:
        meta = json.loads(str(np.asarray(fields["meta"]).reshape(())))
    except (json.JSONDecodeError, ValueError) as exc:
        raise RenderError(f"{path}: field 'meta' is not a JSON object ({exc})",
                          bad_input=True) from exc
    if not isinstance(meta, dict):
        raise RenderError(f"{path}: field 'meta' is not a JSON object", bad_input=True)
    if live and len(live) != len(LIVE_FIELDS):
        raise RenderError(f"{path}: a live recording needs both {' and '.join(LIVE_FIELDS)}, "
                          f"it has only {', '.join(live)}", bad_input=True)
    for k, width in (("participant_eye", 3), ("participant_quat", 4)):
        if k in live:
            if live[k].shape != (T, width):
                raise RenderError(f"{path}: field '{k}' must have shape ({T}, {width}), got "
                                  f"{live[k].shape}", bad_input=True)
            if not np.all(np.isfinite(live[k])):
                raise RenderError(f"{path}: field '{k}' contains NaN or infinite values",
                                  bad_input=True)
    if "participant_quat" in live and np.any(np.linalg.norm(live["participant_quat"], axis=1)
                                             < 0.5):
        raise RenderError(f"{path}: field 'participant_quat' holds quaternions far from unit "
                          "length", bad_input=True)
    return Manifest(path=path, fps=fps, joints=joints, meta=meta, **arrays, **strings, **live)


def write_manifest(
    path: str | Path,
    *,
    fps: float,
    joints: np.ndarray,
    heading: np.ndarray,
    gender: list[str],
    meta: dict[str, Any],
    emotion: list[str] | None = None,
    gait_id: list[str] | None = None,
    neck_flexion_deg: np.ndarray | None = None,
    neck_rotation_deg: np.ndarray | None = None,
    agent_radius: float = 0.3,
) -> Path:
    """Write a manifest in the simulator's format (for tests and hand-made stimuli)."""
    joints = np.asarray(joints, dtype=np.float32)
    T, N = joints.shape[:2]
    zeros = np.zeros((T, N), dtype=np.float32)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    np.savez_compressed(
        path,
        fps=np.float64(fps),
        root_xz=joints[:, :, 0, [0, 2]],
        heading=np.asarray(heading, dtype=np.float32),
        joints=joints,
        neck_flexion_deg=zeros if neck_flexion_deg is None else
        np.asarray(neck_flexion_deg, dtype=np.float32),
        neck_rotation_deg=zeros if neck_rotation_deg is None else
        np.asarray(neck_rotation_deg, dtype=np.float32),
        emotion=np.array(emotion or ["neutral"] * N),
        gender=np.array(gender),
        gait_id=np.array(gait_id or [f"g{i:03d}" for i in range(N)]),
        agent_radius=np.float64(agent_radius),
        meta=np.array(json.dumps(meta, sort_keys=True)),
    )
    return path
