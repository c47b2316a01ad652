"""BVH parsing and forward kinematics.

:func:`parse_bvh` reads the HIERARCHY (joints, OFFSETs, CHANNELS in any order, End Sites) and the
MOTION block into a ``(frames, channels)`` array, with errors naming the file and line
(truncated motion, a frame line with the wrong number of values, a ``Frames:`` count that does
not match the lines that follow, a value that is not a number, ...).

:func:`forward_kinematics` computes the world position of every joint and End Site in all
frames at once (a loop over joints, vectorised over frames). Rotation channels compose in the
order listed (``Zrotation Xrotation Yrotation`` is ``Rz @ Rx @ Ry``, angles in degrees, column
vectors, local to parent). A joint with position channels takes them as its local translation
(they replace its OFFSET, as motion-capture exporters write them); a joint without takes its
OFFSET.
"""

from __future__ import annotations

import math
import re
import warnings
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from evakit.errors import GaitError

ROTATION_CHANNELS = ("Xrotation", "Yrotation", "Zrotation")
POSITION_CHANNELS = ("Xposition", "Yposition", "Zposition")
_AXIS = {"X": 0, "Y": 1, "Z": 2}



@dataclass(frozen=True)
class BvhJoint:
    """One joint (or End Site) of a BVH hierarchy.

    Attributes
    ----------
    name : str
        Joint name; End Sites are named ``"<parent>/EndSite"``.
    parent : int
        Index of the parent joint, -1 for the root.
    offset : ndarray, shape (3,)
        OFFSET in file units.
    channels : tuple of str
        Channel names in file order (empty for End Sites).
    column : int
        Index of the joint's first channel in a MOTION frame.
    line : int
        1-based line of the joint's ``ROOT``/``JOINT``/``End Site`` keyword.
    """

    name: str
    parent: int
    offset: np.ndarray
    channels: tuple[str, ...]
    column: int
    line: int

    @property
    def is_end_site(self) -> bool:
        """True for an End Site."""
        return self.name.endswith("/EndSite")


@dataclass(frozen=True)
class BvhFile:
    """A parsed BVH file: hierarchy plus motion."""

    path: str
    joints: tuple[BvhJoint, ...]
    frame_time: float
    motion: np.ndarray = field(repr=False)

    @property
    def fps(self) -> float:
        """Frames per second (``1 / Frame Time``, rounded when within 1e-3 of an integer)."""
        fps = 1.0 / self.frame_time
        return float(round(fps)) if abs(fps - round(fps)) < 1e-3 * fps else fps

    @property
    def names(self) -> list[str]:
        """Joint names in hierarchy order (End Sites included)."""
        return [j.name for j in self.joints]


class _Tokens:
    """Whitespace tokens of the HIERARCHY with their 1-based line numbers."""

    def __init__(self, path: str, lines: Sequence[str], start: int, stop: int) -> None:
        self.path = path
        self.items: list[tuple[str, int]] = []
        for i in range(start, stop):
            for tok in lines[i].split():
                self.items.append((tok, i + 1))
        self.pos = 0
        self.last_line = stop

    def error(self, message: str, line: int | None = None) -> GaitError:
        where = line if line is not None else self.peek_line()
        return GaitError(f"{self.path}:{where}: {message}", bad_input=True)

    def peek(self) -> str | None:
        return self.items[self.pos][0] if self.pos < len(self.items) else None

    def peek_line(self) -> int:
        return self.items[self.pos][1] if self.pos < len(self.items) else self.last_line

    def take(self, what: str) -> tuple[str, int]:
        if self.pos >= len(self.items):
            raise self.error(f"unexpected end of HIERARCHY, expected {what}")
        item = self.items[self.pos]
        self.pos += 1
        return item

    def expect(self, token: str) -> int:
        tok, line = self.take(f"'{token}'")
        if tok != token:
            raise self.error(f"expected '{token}', found '{tok}'", line)
        return line

    def number(self, what: str) -> float:
        tok, line = self.take(what)
        try:
            return float(tok)
        except ValueError:
            raise self.error(f"expected {what} (a number), found '{tok}'", line) from None

    def rest_of_line(self, line: int) -> list[str]:
        out = []
        while self.pos < len(self.items) and self.items[self.pos][1] == line:
            if self.items[self.pos][0] == "{":
                break
            out.append(self.items[self.pos][0])
            self.pos += 1
        return out


def parse_bvh(path: str | Path) -> BvhFile:
    """Parse a BVH file (hierarchy and motion), without forward kinematics.

    Parameters
    ----------
    path : str or Path
        The ``.bvh`` file.

    Returns
    -------
    BvhFile

    Raises
    ------
    GaitError
        The file is missing or malformed; the message names the file and line number and says
        what was expected.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8", errors="replace")
    except OSError as exc:
        raise GaitError(f"{path}: cannot read BVH file ({exc.strerror})", bad_input=True) from exc
    lines = text.splitlines()
    name = str(path)
    first = next((i for i, line in enumerate(lines) if line.strip()), None)
    if first is None or lines[first].split()[0].upper() != "HIERARCHY":
        raise GaitError(
            f"{name}:{(first or 0) + 1}: not a BVH file: expected 'HIERARCHY' on the first line",
            bad_input=True,
        )
    motion_line = next(
        (i for i in range(first + 1, len(lines)) if lines[i].strip().upper() == "MOTION"), None
    )
    if motion_line is None:
        raise GaitError(
            f"{name}:{len(lines)}: no MOTION block: expected a line 'MOTION' after the HIERARCHY",
            bad_input=True,
        )
    tokens = _Tokens(name, lines, first + 1, motion_line)
    joints: list[BvhJoint] = []
    n_channels = _parse_joint(tokens, joints, parent=-1, column=0, keyword="ROOT")
    if tokens.peek() is not None:
        raise tokens.error(
            f"unexpected '{tokens.peek()}' after the root joint's closing brace "
            "(only one ROOT is supported)"
        )
    frame_time, n_frames, data_start = _parse_motion_header(name, lines, motion_line)
    motion = _parse_frames(name, lines, data_start, n_frames, n_channels)
    return BvhFile(path=name, joints=tuple(joints), frame_time=frame_time, motion=motion)


def _parse_joint(
    tokens: _Tokens, joints: list[BvhJoint], parent: int, column: int, keyword: str
) -> int:
    """Parse ``ROOT|JOINT name { ... }``; returns the next free channel column."""
    tok, line = tokens.take(f"'{keyword}'")
    if tok != keyword:
        raise tokens.error(f"expected '{keyword}', found '{tok}'", line)
    name_parts = tokens.rest_of_line(line)
    if not name_parts:
        raise tokens.error(f"{keyword} without a joint name", line)
    name = " ".join(name_parts)
    if any(j.name == name for j in joints):
        raise tokens.error(f"joint name '{name}' used twice", line)
    tokens.expect("{")
    tokens.expect("OFFSET")
    offset = np.array([tokens.number("an OFFSET value") for _ in range(3)])
    channels: tuple[str, ...] = ()
    if tokens.peek() == "CHANNELS":
        _, cline = tokens.take("CHANNELS")
        tok, nline = tokens.take("a channel count")
        if not tok.isdigit():
            raise tokens.error(f"expected a channel count after CHANNELS, found '{tok}'", nline)
        count = int(tok)
        names = tokens.rest_of_line(cline)
        if len(names) != count:
            raise tokens.error(
                f"CHANNELS {count} of joint '{name}' lists {len(names)} channel name(s)", cline
            )
        for ch in names:
            if ch not in ROTATION_CHANNELS + POSITION_CHANNELS:
                raise tokens.error(
                    f"unknown channel '{ch}' of joint '{name}'; expected one of "
                    f"{', '.join(POSITION_CHANNELS + ROTATION_CHANNELS)}",
                    cline,
                )
        if len(set(names)) != len(names):
            raise tokens.error(f"joint '{name}' lists a channel twice", cline)
        channels = tuple(names)
    elif keyword == "ROOT":
        raise tokens.error(f"root joint '{name}' has no CHANNELS line")
    index = len(joints)
    joints.append(BvhJoint(name, parent, offset, channels, column, line))
    column += len(channels)
    while True:
        tok = tokens.peek()
        if tok == "}":
            tokens.take("'}'")
            return column
        if tok == "JOINT":
            column = _parse_joint(tokens, joints, index, column, "JOINT")
        elif tok == "End":
            _, eline = tokens.take("End Site")
            site = tokens.take("'Site'")
            if site[0] != "Site":
                raise tokens.error(f"expected 'End Site', found 'End {site[0]}'", eline)
            tokens.expect("{")
            tokens.expect("OFFSET")
            end_offset = np.array([tokens.number("an OFFSET value") for _ in range(3)])
            tokens.expect("}")
            joints.append(BvhJoint(f"{name}/EndSite", index, end_offset, (), column, eline))
        elif tok is None:
            raise tokens.error(f"unexpected end of HIERARCHY inside joint '{name}', expected '}}'")
        else:
            raise tokens.error(
                f"unexpected '{tok}' in joint '{name}'; expected JOINT, End Site or '}}'"
            )


def _parse_motion_header(name: str, lines: Sequence[str], motion_line: int):
    header = []
    i = motion_line + 1
    while len(header) < 2 and i < len(lines):
        if lines[i].strip():
            header.append(i)
        i += 1
    if len(header) < 2:
        raise GaitError(
            f"{name}:{len(lines)}: MOTION block truncated: expected 'Frames: N' and "
            "'Frame Time: SECONDS' lines",
            bad_input=True,
        )
    m = re.fullmatch(r"\s*Frames:\s*(\S+)\s*", lines[header[0]])
    if not m or not m.group(1).isdigit():
        raise GaitError(
            f"{name}:{header[0] + 1}: expected 'Frames: N' (a whole number), "
            f"found '{lines[header[0]].strip()}'",
            bad_input=True,
        )
    n_frames = int(m.group(1))
    m = re.fullmatch(r"\s*Frame\s+Time:\s*(\S+)\s*", lines[header[1]])
    frame_time = None
    if m:
        try:
            frame_time = float(m.group(1))
        except ValueError:
            frame_time = None
    if frame_time is None or not (frame_time > 0 and math.isfinite(frame_time)):
        raise GaitError(
            f"{name}:{header[1] + 1}: expected 'Frame Time: SECONDS' (a positive number), "
            f"found '{lines[header[1]].strip()}'",
            bad_input=True,
        )
    return frame_time, n_frames, header[1] + 1


def _parse_frames(
    name: str, lines: Sequence[str], start: int, n_frames: int, n_channels: int
) -> np.ndarray:
    body = "\n".join(lines[start:])
    # tokens per line, vectorised: a token starts at a non-space byte after a space or newline
    raw = np.frombuffer(body.encode("utf-8", errors="replace"), dtype=np.uint8)
    newline = raw == 10
    space = newline | (raw == 32) | (raw == 9) | (raw == 13) | (raw == 11) | (raw == 12)
    starts = ~space
    starts[1:] &= space[:-1]
    line_of_token = np.searchsorted(np.flatnonzero(newline), np.flatnonzero(starts))
    counts = np.bincount(line_of_token, minlength=len(lines) - start)
    filled = np.flatnonzero(counts)
    lengths = counts[filled]
    wrong = np.flatnonzero(lengths[:n_frames] != n_channels)
    if wrong.size:
        k = int(wrong[0])
        raise GaitError(
            f"{name}:{start + filled[k] + 1}: frame {k + 1} has {lengths[k]} value(s), expected "
            f"{n_channels} (the number of CHANNELS in the HIERARCHY)",
            bad_input=True,
        )
    if filled.size < n_frames:
        raise GaitError(
            f"{name}:{len(lines)}: MOTION block truncated: 'Frames: {n_frames}' "
            f"(line {start - 1}) but only {filled.size} frame line(s) follow",
            bad_input=True,
        )
    if filled.size > n_frames:
        raise GaitError(
            f"{name}:{start + filled[n_frames] + 1}: 'Frames: {n_frames}' (line {start - 1}) "
            f"does not match the {filled.size} frame lines that follow",
            bad_input=True,
        )
    if n_frames == 0:
        raise GaitError(f"{name}:{start - 1}: the MOTION block holds no frame", bad_input=True)
    motion = None
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        try:
            motion = np.fromstring(body, dtype=np.float64, sep=" ")
        except (ValueError, DeprecationWarning):
            motion = None
    if motion is None or motion.size != n_frames * n_channels or not np.all(np.isfinite(motion)):
        _raise_bad_value(name, lines, start)
    return motion.reshape(n_frames, n_channels)


def _raise_bad_value(name: str, lines: Sequence[str], start: int) -> None:
    """Find and report the first frame value that is not a finite number."""
    frame = 0
    for i in range(start, len(lines)):
        tokens = lines[i].split()
        if not tokens:
            continue
        frame += 1
        for c, tok in enumerate(tokens):
            try:
                ok = math.isfinite(float(tok))
            except ValueError:
                ok = False
            if not ok:
                raise GaitError(
                    f"{name}:{i + 1}: frame {frame}, value {c + 1}: expected a finite number, "
                    f"found '{tok}'",
                    bad_input=True,
                )
    raise GaitError(f"{name}:{start}: cannot read the MOTION values", bad_input=True)



def _axis_rotations(axis: int, degrees: np.ndarray) -> np.ndarray:
    """Rotation matrices ``(T, 3, 3)`` about X (0), Y (1) or Z (2)."""
    a = np.radians(degrees)
    c, s = np.cos(a), np.sin(a)
    m = np.zeros(a.shape + (3, 3))
    i, j = [(1, 2), (2, 0), (0, 1)][axis]
    m[:, axis, axis] = 1.0
    m[:, i, i] = c
    m[:, j, j] = c
    m[:, i, j] = -s
    m[:, j, i] = s
    return m


def forward_kinematics(bvh: BvhFile) -> tuple[np.ndarray, np.ndarray]:
    """World positions and rotations of every joint (End Sites included) in every frame.

    Parameters
    ----------
    bvh : BvhFile
        A parsed file.

    Returns
    -------
    positions : ndarray, shape (T, J, 3)
        In file units and axes, joints in :attr:`BvhFile.names` order.
    rotations : ndarray, shape (T, J, 3, 3)
        Global rotation of each joint's frame (End Sites: their parent's).
    """
    motion = bvh.motion
    T = motion.shape[0]
    J = len(bvh.joints)
    pos = np.empty((T, J, 3))
    rot = np.empty((T, J, 3, 3))
    for k, joint in enumerate(bvh.joints):
        local_t = np.broadcast_to(joint.offset, (T, 3)).copy()
        local_r = None
        for c, ch in enumerate(joint.channels):
            values = motion[:, joint.column + c]
            axis = _AXIS[ch[0]]
            if ch.endswith("position"):
                local_t[:, axis] = values
            else:
                r = _axis_rotations(axis, values)
                local_r = r if local_r is None else local_r @ r
        if joint.parent < 0:
            pos[:, k] = local_t
            rot[:, k] = local_r if local_r is not None else np.eye(3)
            continue
        parent_r = rot[:, joint.parent]
        pos[:, k] = pos[:, joint.parent] + np.einsum("tij,tj->ti", parent_r, local_t)
        rot[:, k] = parent_r if local_r is None else parent_r @ local_r
    return pos, rot
