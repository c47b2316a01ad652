"""Measurements of a synthesised (or any) gait's physical plausibility.

Used by the tests, the benchmark and ``evakit gait synth``'s summary: bone-length constancy,
foot sliding while a foot is planted, and the seam of a looping clip.
"""

from __future__ import annotations

import numpy as np

from evakit.gait.skeleton import L_FOOT, R_FOOT, bone_lengths

PLANTED_TOLERANCE_M = 1e-3
"""A foot joint counts as planted while it is within this height of its lowest point in the
clip (the ankle of a flat foot on the ground)."""


def bone_length_error(positions: np.ndarray) -> float:
    """Largest relative deviation of any bone's length from its median over the clip.

    Parameters
    ----------
    positions : ndarray, shape (T, 16, 3)

    Returns
    -------
    float
        ``max |L(t) / median(L) - 1|`` over bones and frames (0.01 = 1 %).
    """
    lengths = bone_lengths(positions)
    return float(np.max(np.abs(lengths / np.median(lengths, axis=0) - 1.0)))


def planted_mask(positions: np.ndarray, foot: int, tol: float = PLANTED_TOLERANCE_M) -> np.ndarray:
    """Frames in which foot joint ``foot`` is planted (within ``tol`` of its lowest height)."""
    y = np.asarray(positions, dtype=np.float64)[:, foot, 1]
    return y <= y.min() + tol


def foot_slide(positions: np.ndarray, tol: float = PLANTED_TOLERANCE_M) -> float:
    """Largest horizontal travel of a planted foot within one contact run, in metres.

    For each foot and each run of consecutive planted frames (see :func:`planted_mask`), the
    distance of the foot joint's X/Z position from where it was at the start of the run; the
    maximum over runs and feet. 0 means the feet never slide.
    """
    p = np.asarray(positions, dtype=np.float64)
    worst = 0.0
    for foot in (L_FOOT, R_FOOT):
        mask = planted_mask(p, foot, tol)
        edges = np.flatnonzero(np.diff(np.concatenate(([0], mask.astype(int), [0]))))
        for start, stop in zip(edges[::2], edges[1::2], strict=True):
            xz = p[start:stop, foot][:, [0, 2]]
            worst = max(worst, float(np.max(np.linalg.norm(xz - xz[0], axis=1))))
    return worst


def seam_discontinuity(positions: np.ndarray, shift: np.ndarray) -> float:
    """How much the loop seam (last frame -> first frame + ``shift``) stands out, as a ratio.

    For every joint, the second difference (acceleration times dt^2) at the seam, computed
    from frames ``T-2, T-1`` and ``0 + shift``, divided by that joint's largest second
    difference inside the clip; the maximum over joints. A seamless loop gives at most about 1;
    a jump gives much more.

    Parameters
    ----------
    positions : ndarray, shape (T, 16, 3)
    shift : array-like, shape (3,)
        The translation over the clip (``(0, 0, n_strides * stride_distance_m)`` for
        synthetic gaits).
    """
    p = np.asarray(positions, dtype=np.float64)
    nxt = p[0] + np.asarray(shift, dtype=np.float64)
    seam = np.linalg.norm(nxt - 2 * p[-1] + p[-2], axis=-1)
    inside = np.max(np.linalg.norm(p[2:] - 2 * p[1:-1] + p[:-2], axis=-1), axis=0)
    return float(np.max(seam / np.maximum(inside, 1e-9)))
