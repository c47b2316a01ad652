"""Retargeting a parsed BVH file onto the canonical skeleton (:func:`read_bvh`).

1. A skeleton mapping (:mod:`evakit.gait.bvh.rigs`) picks the 16 canonical joints from the
   forward-kinematics positions.
2. Units (metres per file unit) and the up axis are read from the mapping or detected from the
   body's size and the head-above-feet direction; positions are rotated to Y up (a proper
   rotation, so right-handedness is kept), scaled to metres, turned about Y so that the walker
   faces +Z over its first second (facing = left x up, with left the hip and shoulder lines),
   and moved so that the root starts above the origin.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from evakit.errors import GaitError
from evakit.gait.bvh.parse import forward_kinematics, parse_bvh
from evakit.gait.bvh.rigs import UNITS, SkeletonMapping, _map_joints, resolve_skeleton
from evakit.gait.library import Gait
from evakit.gait.skeleton import (
    HEAD,
    L_FOOT,
    L_HIP,
    L_KNEE,
    L_SHOULDER,
    R_FOOT,
    R_HIP,
    R_SHOULDER,
    ROOT,
)

TYPICAL_HEIGHT_M = 1.7
"""Body height the unit detection aims at (the nearest of :data:`UNITS` on a log scale)."""

HEIGHT_FRACTION = 0.84
"""(head - root) + thigh + shank as a fraction of body height (Winter's segment proportions)."""

HEADING_WINDOW_S = 1.0
"""The initial heading is the mean facing over this many seconds from the first frame."""


def _up_rotation(up: str) -> np.ndarray:
    """A proper rotation taking the file's up axis to +Y."""
    table = {
        "y": [[1, 0, 0], [0, 1, 0], [0, 0, 1]],
        "-y": [[1, 0, 0], [0, -1, 0], [0, 0, -1]],
        "z": [[1, 0, 0], [0, 0, 1], [0, -1, 0]],
        "-z": [[1, 0, 0], [0, 0, -1], [0, 1, 0]],
        "x": [[0, -1, 0], [1, 0, 0], [0, 0, 1]],
        "-x": [[0, 1, 0], [-1, 0, 0], [0, 0, 1]],
    }
    return np.array(table[up], dtype=np.float64)


def detect_up_axis(positions: np.ndarray) -> str:
    """The file axis (``"y"``, ``"-z"``, ...) along which the head lies above the feet."""
    feet = (positions[:, L_FOOT] + positions[:, R_FOOT]) / 2
    v = np.median(positions[:, HEAD] - feet, axis=0)
    axis = int(np.argmax(np.abs(v)))
    return ("-" if v[axis] < 0 else "") + "xyz"[axis]


def detect_units(positions: np.ndarray, path: str = "") -> float:
    """Metres per file unit: the unit of :data:`UNITS` giving a body height nearest 1.7 m.

    The body height is estimated as ((head - root) + thigh + shank) / 0.84.

    Raises
    ------
    GaitError
        No unit gives a plausible human height (0.5 to 2.6 m).
    """
    p = positions
    size = np.median(
        np.linalg.norm(p[:, HEAD] - p[:, ROOT], axis=1)
        + np.linalg.norm(p[:, L_HIP] - p[:, L_KNEE], axis=1)
        + np.linalg.norm(p[:, L_KNEE] - p[:, L_FOOT], axis=1)
    )
    height = size / HEIGHT_FRACTION
    if not height > 0:
        raise GaitError(
            f"{path}: the skeleton has zero size; cannot detect its units", bad_input=True
        )
    unit = min(UNITS, key=lambda u: abs(math.log(height * UNITS[u] / TYPICAL_HEIGHT_M)))
    metres = height * UNITS[unit]
    if not 0.5 <= metres <= 2.6:
        raise GaitError(
            f"{path}: cannot detect the units: the body is {height:.4g} file units tall, which "
            f"is no plausible human height in {', '.join(UNITS)}; set 'units' in a mapping file",
            bad_input=True,
        )
    return UNITS[unit]


def facing_heading(positions: np.ndarray, frames: int) -> float:
    """Mean facing (yaw about +Y, 0 = +Z, positive towards +X) over the first ``frames``.

    Facing is ``left x up`` with ``left`` the sum of the hip and shoulder lines (l - r).
    """
    p = positions[: max(1, frames)]
    left = (p[:, L_HIP] - p[:, R_HIP]) + (p[:, L_SHOULDER] - p[:, R_SHOULDER])
    left = left.mean(axis=0)
    facing_x, facing_z = -left[2], left[0]
    if math.hypot(facing_x, facing_z) < 1e-9:
        return 0.0
    return math.atan2(facing_x, facing_z)


def _yaw_matrix(angle: float) -> np.ndarray:
    """Rotation about +Y by ``angle`` (turning +Z towards +X)."""
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def read_bvh(path: str | Path, *, skeleton: str | Path | SkeletonMapping | None = None) -> Gait:
    """Read a BVH file as a :class:`~evakit.gait.library.Gait` on the canonical skeleton.

    Parameters
    ----------
    path : str or Path
        The ``.bvh`` file.
    skeleton : str, Path, SkeletonMapping or None, default None
        A preset name (``bandai-namco``, ``cmu``, ``cmu-3dsmax``, ``mixamo``, ``evakit``), the
        path of a mapping YAML file, or None to detect the preset from the joint names.

    Returns
    -------
    Gait
        ``gait_id`` = file stem; positions in metres, Y up, facing +Z at the start, root
        starting above the origin (unless the mapping says ``heading: keep``); ``meta`` holds
        ``source="bvh"``, ``file``, ``skeleton``, ``skeleton_detected`` (True when the preset
        was chosen by :func:`~evakit.gait.bvh.rigs.detect_preset`), ``units_m``, ``up_axis``
        and ``heading_deg`` (the turn that was applied).

    Raises
    ------
    GaitError
        Malformed file or mapping (file and line named), or units that cannot be detected.

    Examples
    --------
    >>> gait = read_bvh("dataset-1_walk_sad_001.bvh")  # doctest: +SKIP
    >>> gait.positions.shape  # doctest: +SKIP
    (347, 16, 3)
    """
    mapping = resolve_skeleton(skeleton)
    detected = mapping is None
    bvh = parse_bvh(path)
    mapping, index = _map_joints(bvh, mapping)
    world, _ = forward_kinematics(bvh)
    p = world[:, index, :]
    up = mapping.up or detect_up_axis(p)
    p = p @ _up_rotation(up).T
    units = mapping.units if mapping.units is not None else detect_units(p, bvh.path)
    p = p * units
    fps = bvh.fps
    heading = 0.0
    if mapping.heading == "normalize":
        heading = facing_heading(p, int(round(HEADING_WINDOW_S * fps)))
        origin = np.array([p[0, ROOT, 0], 0.0, p[0, ROOT, 2]])
        p = (p - origin) @ _yaw_matrix(-heading).T
    meta = {
        "source": "bvh",
        "file": Path(path).name,
        "skeleton": mapping.name,
        "skeleton_detected": detected,
        "units_m": float(units),
        "up_axis": up,
        "heading_deg": math.degrees(heading),
    }
    return Gait(gait_id=Path(path).stem, positions=p.astype(np.float32), fps=fps, meta=meta)
