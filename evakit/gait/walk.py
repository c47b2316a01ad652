"""Is this clip a walk, and which part of it? Rest-frame trimming and stride regularity.

Motion-capture files often begin or end with frames that are no walking: a T-pose calibration
frame (cgspeed's CMU conversions start with one), or the performer standing still before
setting off and after stopping. :func:`trim_rest` finds such runs at either end:

- **T-pose**: both hands higher than :data:`TPOSE_HAND_DROP` leg lengths below the shoulders
  (walking hands hang about 0.55 leg lengths below them);
- **rest**: the root's horizontal speed, smoothed with a Gaussian of :data:`REST_SMOOTH_S`,
  below :data:`REST_SPEED_MPS`.

:func:`check_walk` then measures the trimmed clip (strides of both feet, walking speed along
the ground track, see :mod:`evakit.gait.speed`) and lists what makes it no regular walk:

- no complete stride (always refused: nothing to measure);
- a walking speed below :data:`MIN_WALK_SPEED_MPS` (standing, dancing on the spot, an
  in-place or treadmill clip) or a median stride duration outside :data:`CYCLE_RANGE_S`;
- stride durations whose coefficient of variation exceeds :data:`MAX_CYCLE_CV`, or stride
  speeds whose coefficient of variation exceeds :data:`MAX_SPEED_CV` (a start-walk-stop clip,
  a stylised walk).

Those problems refuse the clip on import unless ``allow_irregular`` is given, in which case the
index records them in ``walk_flags``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from evakit.errors import GaitError
from evakit.gait.skeleton import (
    L_FOOT,
    L_HAND,
    L_HIP,
    L_KNEE,
    L_SHOULDER,
    R_FOOT,
    R_HAND,
    R_HIP,
    R_KNEE,
    R_SHOULDER,
)

TPOSE_HAND_DROP = 0.25
"""A frame is a T-pose when both hands are less than this many leg lengths below the shoulders."""

REST_SPEED_MPS = 0.2
"""Root speed (m/s) below which a frame at either end counts as standing (rest)."""

REST_SMOOTH_S = 0.25
"""Gaussian standard deviation (seconds) of the root speed used for rest detection."""

MIN_WALK_SPEED_MPS = 0.3
"""Walking speed below which a clip is no walk over the ground."""

CYCLE_RANGE_S = (0.5, 2.5)
"""Plausible median stride duration of a walk (seconds)."""

MAX_CYCLE_CV = 0.15
"""Largest coefficient of variation of the stride durations of a regular walk."""

MAX_SPEED_CV = 0.25
"""Largest coefficient of variation of the per-stride walking speeds of a regular walk."""

MIN_FRAMES_LEFT = 3
"""Trimming never leaves fewer frames than this."""


def leg_length(positions: np.ndarray) -> float:
    """The body measure features and checks are scaled by: thigh + shank, in metres.

    The median over frames of ``|hip - knee| + |knee - ankle|``, averaged over both legs. The
    hip, knee and ankle joint centres sit at the same anatomical places in every rig seen so
    far (Bandai-Namco, CMU in two conversions, Mixamo, evakit's synthesiser: 0.79-0.87 m for
    adults), unlike the shoulders and the head.
    """
    return float(leg_lengths(positions))


def leg_lengths(positions: np.ndarray) -> np.ndarray:
    """:func:`leg_length` of clips stacked along extra axes: ``positions`` is
    ``(frames, ..., joints, 3)``; returns the ``...`` shape (a 0-d array for one clip).

    Raises
    ------
    GaitError
        A leg of zero length.
    """
    p = np.asarray(positions, dtype=np.float64)
    legs = []
    for hip, knee, foot in ((L_HIP, L_KNEE, L_FOOT), (R_HIP, R_KNEE, R_FOOT)):
        legs.append(
            np.linalg.norm(p[..., hip, :] - p[..., knee, :], axis=-1)
            + np.linalg.norm(p[..., knee, :] - p[..., foot, :], axis=-1)
        )
    value = np.median(np.mean(legs, axis=0), axis=0)
    if not np.all(value > 0):
        raise GaitError("the skeleton's legs have zero length; cannot scale its features")
    return value


@dataclass(frozen=True)
class Trim:
    """Frames kept after trimming (``start .. stop - 1``) and what was cut at each end."""

    start: int
    stop: int
    cut_start: str = ""
    cut_end: str = ""

    def describe(self, frames: int, fps: float) -> str:
        """``""`` when nothing was cut, else e.g. ``"trimmed 1 T-pose frame at the start"``."""
        parts = []
        if self.start:
            parts.append(f"{self.start} {self.cut_start} frame(s) ({self.start / fps:.2f} s) "
                         "at the start")
        if self.stop < frames:
            n = frames - self.stop
            parts.append(f"{n} {self.cut_end} frame(s) ({n / fps:.2f} s) at the end")
        return ("trimmed " + " and ".join(parts)) if parts else ""


def _end_run(mask: np.ndarray, from_end: bool) -> int:
    """Length of the run of True at the start (or end) of ``mask``."""
    m = mask[::-1] if from_end else mask
    off = np.flatnonzero(~m)
    return int(off[0]) if off.size else int(m.size)


def trim_rest(positions: np.ndarray, fps: float) -> Trim:
    """Find T-pose and rest frames at either end of a clip (see the module notes).

    Parameters
    ----------
    positions : ndarray, shape (T, 16, 3)
        Canonical joint positions in metres, Y up.
    fps : float
        Frames per second.

    Returns
    -------
    Trim
        The frames to keep; ``cut_start``/``cut_end`` say ``"T-pose"``, ``"rest"`` or
        ``"T-pose and rest"``.
    """
    from scipy.ndimage import gaussian_filter1d

    from evakit.gait.speed import root_velocity

    p = np.asarray(positions, dtype=np.float64)
    T = p.shape[0]
    if T <= MIN_FRAMES_LEFT:
        return Trim(0, T)
    leg = leg_length(p)
    shoulders = np.maximum(p[:, L_SHOULDER, 1], p[:, R_SHOULDER, 1])
    hands = np.minimum(p[:, L_HAND, 1], p[:, R_HAND, 1])
    tpose = hands > shoulders - TPOSE_HAND_DROP * leg
    t0, t1 = _end_run(tpose, False), _end_run(tpose, True)
    if t0 + t1 >= T - MIN_FRAMES_LEFT:
        return Trim(0, T)  # a T-pose throughout is no calibration frame: leave it to the checks
    body = p[t0 : T - t1]
    speed = np.linalg.norm(root_velocity(body, fps), axis=1)
    sigma = REST_SMOOTH_S * fps
    if sigma >= 0.5 and speed.size >= 3:
        speed = gaussian_filter1d(speed, sigma, mode="nearest")
    rest = speed < REST_SPEED_MPS
    r0, r1 = _end_run(rest, False), _end_run(rest, True)
    if r0 + r1 >= body.shape[0] - MIN_FRAMES_LEFT:
        r0 = r1 = 0  # standing throughout: nothing to trim to, the checks will say so

    def why(t: int, r: int) -> str:
        return " and ".join(w for w, n in (("T-pose", t), ("rest", r)) if n)

    return Trim(t0 + r0, T - t1 - r1, why(t0, r0), why(t1, r1))


@dataclass(frozen=True)
class WalkCheck:
    """What :func:`check_walk` measured on the (trimmed) clip.

    Attributes
    ----------
    trim : Trim
        Frames kept, relative to the clip given to :func:`check_walk`.
    strides : list of Stride
        Complete strides of both feet in the kept frames (frame numbers relative to
        ``trim.start``), in time order.
    speed_mps : float
        Walking speed: mean forward speed along the ground track from the first strike to the
        last stride's end (:mod:`evakit.gait.speed`).
    stride_speeds_mps : tuple of float
        Walking speed over each stride.
    displacement_speed_mps : float
        The paper's eq. 5 over all complete strides (chord / time; kept for comparison).
    cycle_cv, speed_cv : float
        Coefficients of variation of the stride durations and the stride speeds.
    problems : list of str
        Why the clip is no regular walk (empty when it is one).
    """

    trim: Trim
    strides: list = field(repr=False)
    speed_mps: float
    stride_speeds_mps: tuple[float, ...]
    displacement_speed_mps: float
    cycle_cv: float
    speed_cv: float
    problems: list[str]

    @property
    def regular(self) -> bool:
        """True when the clip is a regular walk (no problems)."""
        return not self.problems

    def index_fields(self) -> dict[str, float | int | str]:
        """The library index columns this check fills (see docs/mocap.md)."""
        speeds = np.asarray(self.stride_speeds_mps)
        return {
            "speed_mps": self.speed_mps,
            "stride_speed_mean_mps": float(speeds.mean()),
            "stride_speed_sd_mps": float(speeds.std(ddof=1)) if speeds.size > 1 else 0.0,
            "n_strides": len(self.strides),
            "displacement_speed_mps": self.displacement_speed_mps,
            "walk_flags": "; ".join(self.problems),
        }


def _cv(x: np.ndarray) -> float:
    return float(x.std(ddof=1) / x.mean()) if x.size > 1 and x.mean() > 0 else 0.0


def check_walk(positions: np.ndarray, fps: float, *, trim: bool = True) -> WalkCheck:
    """Trim rest frames, find the strides and say whether the clip is a regular walk.

    Parameters
    ----------
    positions : ndarray, shape (T, 16, 3)
        Canonical joint positions in metres, Y up.
    fps : float
        Frames per second.
    trim : bool, default True
        Trim T-pose and rest frames at either end first (:func:`trim_rest`).

    Returns
    -------
    WalkCheck

    Raises
    ------
    GaitError
        The (trimmed) clip holds no complete stride.
    """
    from evakit.gait.cycle import find_all_strides, mean_speed
    from evakit.gait.speed import forward_speed, path_speed

    p = np.asarray(positions, dtype=np.float64)
    cut = trim_rest(p, fps) if trim else Trim(0, p.shape[0])
    q = p[cut.start : cut.stop]
    strides = find_all_strides(q, fps)
    durations = np.array([s.duration_s for s in strides])
    cycle = float(np.median(durations))
    speed = forward_speed(q, fps, window_s=cycle)
    first, last = min(s.start for s in strides), max(s.end for s in strides)
    walking = path_speed(speed, first, last)
    stride_speeds = np.array([path_speed(speed, s.start, s.end) for s in strides])
    problems = []
    if walking < MIN_WALK_SPEED_MPS:
        problems.append(
            f"not a walk over the ground: walking speed {walking:.2f} m/s (a walk is at least "
            f"{MIN_WALK_SPEED_MPS} m/s; in-place and treadmill clips are not measured)"
        )
    lo, hi = CYCLE_RANGE_S
    if not lo <= cycle <= hi:
        problems.append(
            f"not a walk: median stride duration {cycle:.2f} s (a walk's is {lo}-{hi} s)"
        )
    cycle_cv, speed_cv = _cv(durations), _cv(stride_speeds)
    if cycle_cv > MAX_CYCLE_CV:
        problems.append(
            f"irregular strides: durations {durations.min():.2f}-{durations.max():.2f} s "
            f"(coefficient of variation {cycle_cv:.0%}, at most {MAX_CYCLE_CV:.0%})"
        )
    if speed_cv > MAX_SPEED_CV:
        problems.append(
            f"irregular speed: strides at {stride_speeds.min():.2f}-{stride_speeds.max():.2f} "
            f"m/s (coefficient of variation {speed_cv:.0%}, at most {MAX_SPEED_CV:.0%})"
        )
    return WalkCheck(
        trim=cut,
        strides=strides,
        speed_mps=walking,
        stride_speeds_mps=tuple(float(s) for s in stride_speeds),
        displacement_speed_mps=mean_speed(q, fps),
        cycle_cv=cycle_cv,
        speed_cv=speed_cv,
        problems=problems,
    )
