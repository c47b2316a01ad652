"""The 29 gait features of the EVA paper (Section 3.5), computed over one walk cycle.

Posture (13): eight geometric quantities and five angles measured in every frame of the walk
cycle and averaged (eq. 3), plus the stride length of eq. 2. Movement (16): the magnitude of the
first, second and third time derivative of the head, both hands and both feet, averaged over the
cycle (eq. 4), plus the cycle time. Every feature of every gait is computed in one pass with numpy
over all gaits' cycle frames laid end to end (no Python loop over gaits or frames).

Units: metres, seconds, degrees. Derivatives are forward differences scaled by the gait's
``fps``. The definitions (and the choice made for the paper's "five angles", of which it
describes four) are in ``docs/features.md``.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from evakit.errors import GaitError
from evakit.gait.skeleton import (
    HEAD,
    L_FOOT,
    L_HAND,
    L_SHOULDER,
    NECK,
    R_FOOT,
    R_HAND,
    R_SHOULDER,
    ROOT,
)

if TYPE_CHECKING:  # pragma: no cover
    import pandas as pd

    from evakit.gait.library import Gait

POSTURE_FRAME_FEATURES: tuple[str, ...] = (
    "volume_m3",
    "area_hands_neck_m2",
    "area_feet_root_m2",
    "dist_l_hand_root_m",
    "dist_r_hand_root_m",
    "dist_l_foot_root_m",
    "dist_r_foot_root_m",
    "angle_neck_shoulders_deg",
    "angle_l_shoulder_deg",
    "angle_r_shoulder_deg",
    "angle_neck_vertical_back_deg",
    "angle_neck_head_back_deg",
)
"""The per-frame posture features, averaged over the cycle (eq. 3)."""

POSTURE_FEATURES: tuple[str, ...] = (*POSTURE_FRAME_FEATURES, "stride_length_m")
"""The 13 posture features: per-frame averages plus the stride length (eq. 2)."""

MOVEMENT_JOINTS: tuple[tuple[str, int], ...] = (
    ("l_hand", L_HAND),
    ("r_hand", R_HAND),
    ("l_foot", L_FOOT),
    ("r_foot", R_FOOT),
    ("head", HEAD),
)
"""The five joints whose derivatives are movement features (name, joint index)."""

_DERIVATIVES: tuple[tuple[str, str], ...] = (
    ("speed", "mps"),
    ("accel", "mps2"),
    ("jerk", "mps3"),
)

MOVEMENT_FRAME_FEATURES: tuple[str, ...] = tuple(
    f"{kind}_{joint}_{unit}" for joint, _ in MOVEMENT_JOINTS for kind, unit in _DERIVATIVES
)
"""The 15 per-frame movement features (joint-major: speed, accel, jerk of each joint)."""

MOVEMENT_FEATURES: tuple[str, ...] = (*MOVEMENT_FRAME_FEATURES, "cycle_time_s")
"""The 16 movement features: per-frame averages plus the cycle time (eq. 4)."""

FEATURES: tuple[str, ...] = (*POSTURE_FEATURES, *MOVEMENT_FEATURES)
"""All 29 feature names, posture first, in the column order of ``features.csv``."""

_UP = np.array([0.0, 1.0, 0.0])


def compute_features(
    gaits: Sequence[Gait],
    *,
    cycles: Sequence[Any] | None = None,
    ids: Sequence[str] | None = None,
) -> pd.DataFrame:
    """Compute the 29 gait features of every gait over one walk cycle.

    Parameters
    ----------
    gaits : sequence of Gait
        The gaits (canonical 16-joint skeleton, metres).
    cycles : sequence, optional
        One walk cycle per gait: a ``Stride`` (anything with ``start`` and ``end``) or a
        ``(start, end)`` pair of frame indices, ``end`` being the next strike of the same foot
        (frames ``start..end-1`` form the cycle). Default: ``evakit.gait.cycle.walk_cycle`` of
        each gait.
    ids : sequence of str, optional
        Row labels (default: each gait's ``gait_id``); pass them when one gait appears several
        times with different cycles.

    Returns
    -------
    DataFrame
        Indexed by ``gait_id``, one column per name in :data:`FEATURES`, float64.

    Raises
    ------
    GaitError
        A cycle lies outside its clip, is shorter than two frames, or a gait holds no complete
        walk cycle.

    Examples
    --------
    >>> from evakit.gait.library import load_library          # doctest: +SKIP
    >>> compute_features(load_library("experiments/eva2019/gaits")).shape  # doctest: +SKIP
    (342, 29)
    """
    import pandas as pd

    gaits = list(gaits)
    if cycles is None:
        cycles = find_cycles(gaits)
    if len(cycles) != len(gaits):
        raise GaitError(f"got {len(cycles)} walk cycles for {len(gaits)} gaits")
    starts, ends = cycle_bounds(gaits, cycles)
    values = feature_matrix(gaits, starts, ends)
    index = [g.gait_id for g in gaits] if ids is None else [str(i) for i in ids]
    if len(index) != len(gaits):
        raise GaitError(f"got {len(index)} ids for {len(gaits)} gaits")
    frame = pd.DataFrame(values, columns=list(FEATURES), index=pd.Index(index, name="gait_id"))
    return frame


def find_cycles(gaits: Sequence[Gait]) -> list[Any]:
    """The walk cycle of every gait (``evakit.gait.cycle.walk_cycle``).

    Raises
    ------
    GaitError
        A gait holds no complete walk cycle (the message names the gait).
    """
    from evakit.gait.cycle import walk_cycle

    out = []
    for gait in gaits:
        try:
            out.append(walk_cycle(gait.positions, gait.fps))
        except GaitError as exc:
            message = f"gait '{gait.gait_id}': {exc.message}"
            raise GaitError(message, bad_input=exc.bad_input) from exc
    return out


def feature_matrix(gaits: Sequence[Gait], starts: np.ndarray, ends: np.ndarray) -> np.ndarray:
    """The feature values as a ``(n_gaits, 29)`` float64 array (columns as :data:`FEATURES`).

    Parameters
    ----------
    gaits : sequence of Gait
    starts, ends : ndarray of int
        First frame of each cycle and the frame of the next strike of the same foot.
    """
    n = len(gaits)
    if n == 0:
        return np.zeros((0, len(FEATURES)))
    starts = np.asarray(starts, dtype=np.int64)
    ends = np.asarray(ends, dtype=np.int64)
    tau = ends - starts
    fps = np.array([float(g.fps) for g in gaits])
    frames = np.array([g.frames for g in gaits], dtype=np.int64)
    # Each gait contributes its cycle frames plus up to 3 frames after it (for the forward
    # differences of order 1..3), all laid end to end in one array.
    seg_end = np.minimum(ends + 3, frames)
    seg_len = seg_end - starts
    offsets = np.concatenate([[0], np.cumsum(seg_len)[:-1]])
    flat = np.concatenate(
        [
            np.asarray(g.positions[s:e], dtype=np.float64)
            for g, s, e in zip(gaits, starts, seg_end, strict=True)
        ]
    )
    owner = np.repeat(np.arange(n), seg_len)
    local = np.arange(flat.shape[0]) - offsets[owner]
    in_cycle = local < tau[owner]

    out = np.empty((n, len(FEATURES)))
    # ----- posture, per frame, averaged over the cycle frames (eq. 3)
    cyc = flat[in_cycle]
    cyc_owner = owner[in_cycle]
    per_frame = _posture_per_frame(cyc)
    sums = np.zeros((n, per_frame.shape[1]))
    np.add.at(sums, cyc_owner, per_frame)
    n_post = len(POSTURE_FRAME_FEATURES)
    out[:, :n_post] = sums / tau[:, None]
    # ----- stride length (eq. 2): largest distance between the feet over the cycle
    feet = np.linalg.norm(cyc[:, L_FOOT] - cyc[:, R_FOOT], axis=-1)
    stride = np.full(n, -np.inf)
    np.maximum.at(stride, cyc_owner, feet)
    out[:, n_post] = stride
    # ----- movement (eq. 4): |d^k p / dt^k| by forward differences, averaged over the cycle
    joints = flat[:, [j for _, j in MOVEMENT_JOINTS]]  # (F, 5, 3)
    col = len(POSTURE_FEATURES)
    deriv = joints
    mags = []
    for order in (1, 2, 3):
        # deriv[i] = forward difference of order `order` at flat frame i (valid where the
        # `order` frames after i belong to the same gait's segment)
        deriv = (deriv[1:] - deriv[:-1]) * fps[owner[: deriv.shape[0] - 1], None, None]
        valid = local[: deriv.shape[0]] < (seg_len[owner[: deriv.shape[0]]] - order)
        use = valid & (local[: deriv.shape[0]] < tau[owner[: deriv.shape[0]]])
        mag = np.linalg.norm(deriv, axis=-1)  # (F - order, 5)
        total = np.zeros((n, len(MOVEMENT_JOINTS)))
        count = np.zeros(n)
        np.add.at(total, owner[: deriv.shape[0]][use], mag[use])
        np.add.at(count, owner[: deriv.shape[0]][use], 1.0)
        if np.any(count == 0):
            bad = gaits[int(np.flatnonzero(count == 0)[0])].gait_id
            raise GaitError(
                f"gait '{bad}': its walk cycle is too short for a derivative of order {order}"
            )
        mags.append(total / count[:, None])
    # columns are joint-major: speed, accel, jerk of l_hand, then r_hand, ...
    stacked = np.stack(mags, axis=-1)  # (n, 5 joints, 3 orders)
    out[:, col : col + 15] = stacked.reshape(n, 15)
    out[:, col + 15] = tau / fps
    return out


def _posture_per_frame(p: np.ndarray) -> np.ndarray:
    """The 12 per-frame posture values of frames ``p`` of shape ``(F, 16, 3)``."""
    extent = p.max(axis=1) - p.min(axis=1)
    volume = np.prod(extent, axis=-1)
    neck = p[:, NECK]
    root = p[:, ROOT]
    area_hands = _triangle_area(p[:, L_HAND], p[:, R_HAND], neck)
    area_feet = _triangle_area(p[:, L_FOOT], p[:, R_FOOT], root)
    dists = np.linalg.norm(p[:, [L_HAND, R_HAND, L_FOOT, R_FOOT]] - root[:, None], axis=-1)
    ls, rs = p[:, L_SHOULDER], p[:, R_SHOULDER]
    back = root - neck
    up = np.broadcast_to(_UP, neck.shape)
    angles = np.stack(
        [
            _angle(ls - neck, rs - neck),
            _angle(neck - ls, rs - ls),
            _angle(neck - rs, ls - rs),
            _angle(up, back),
            _angle(p[:, HEAD] - neck, back),
        ],
        axis=1,
    )
    return np.column_stack([volume, area_hands, area_feet, dists, angles])


def _triangle_area(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    return 0.5 * np.linalg.norm(np.cross(b - a, c - a), axis=-1)


def _angle(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Angle in degrees between vectors ``u`` and ``v`` (row-wise); 0 where either is zero."""
    cross = np.linalg.norm(np.cross(u, v), axis=-1)
    dot = np.einsum("ij,ij->i", u, v)
    return np.degrees(np.arctan2(cross, dot))


def cycle_bounds(gaits: Sequence[Gait], cycles: Sequence[Any]) -> tuple[np.ndarray, np.ndarray]:
    """First frame and closing strike of each gait's walk cycle, checked against the clip.

    Parameters
    ----------
    gaits : sequence of Gait
    cycles : sequence
        ``Stride`` objects (``start``, ``end``) or ``(start, end)`` pairs.

    Returns
    -------
    starts, ends : ndarray of int64

    Raises
    ------
    GaitError
        A cycle is not a pair of ints or lies outside its clip.
    """
    starts = np.empty(len(gaits), dtype=np.int64)
    ends = np.empty(len(gaits), dtype=np.int64)
    for i, (gait, cycle) in enumerate(zip(gaits, cycles, strict=True)):
        if hasattr(cycle, "start") and hasattr(cycle, "end"):
            s, e = int(cycle.start), int(cycle.end)
        else:
            try:
                s, e = (int(v) for v in cycle)
            except (TypeError, ValueError) as exc:
                raise GaitError(
                    f"gait '{gait.gait_id}': a walk cycle must be a Stride or a (start, end) "
                    f"pair of frame indices, got {cycle!r}"
                ) from exc
        if not (s >= 0 and s + 2 <= e < gait.frames):
            raise GaitError(
                f"gait '{gait.gait_id}': walk cycle frames {s}..{e} must satisfy "
                f"0 <= start, start + 2 <= end < frames ({gait.frames})"
            )
        starts[i], ends[i] = s, e
    return starts, ends
