"""BVH import and export on the canonical 16-joint skeleton.

Reading (:func:`read_bvh`) runs in four steps:

1. :func:`parse_bvh` reads the HIERARCHY (joints, OFFSETs, CHANNELS in any order, End Sites)
   and the MOTION block into a ``(frames, channels)`` array, with errors naming the file and
   line (truncated motion, a frame line with the wrong number of values, a ``Frames:`` count
   that does not match the lines that follow, a value that is not a number, ...).
2. :func:`forward_kinematics` computes the world position of every joint and End Site in all
   frames at once (a loop over joints, vectorised over frames). Rotation channels compose in
   the order listed (``Zrotation Xrotation Yrotation`` is ``Rz @ Rx @ Ry``, angles in degrees,
   column vectors, local to parent). A joint with position channels takes them as its local
   translation (they replace its OFFSET, as motion-capture exporters write them); a joint
   without takes its OFFSET.
3. A skeleton mapping (a preset of :mod:`evakit.gait.bvh_presets` or a user YAML file, see
   :func:`load_mapping`) picks the 16 canonical joints.
4. Units (metres per file unit) and the up axis are read from the mapping or detected from the
   body's size and the head-above-feet direction; positions are rotated to Y up (a proper
   rotation, so right-handedness is kept), scaled to metres, turned about Y so that the walker
   faces +Z over its first second (facing = left x up, with left the hip and shoulder lines),
   and moved so that the root starts above the origin.

Writing (:func:`write_bvh`) emits the canonical skeleton in metres with six channels on every
joint; the rotations point each bone along its rest direction (so other tools show a sensible
skeleton) and the position channels carry the exact joint positions, so :func:`read_bvh` reads
the file back to the same positions (within 1e-6 m).
"""

from __future__ import annotations

import math
import re
import warnings
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from evakit.errors import GaitError
from evakit.gait.library import Gait
from evakit.gait.skeleton import (
    HEAD,
    JOINT_INDEX,
    JOINTS,
    L_FOOT,
    L_HIP,
    L_KNEE,
    L_SHOULDER,
    N_JOINTS,
    PARENTS,
    R_FOOT,
    R_HIP,
    R_SHOULDER,
    ROOT,
    SPINE,
)

ROTATION_CHANNELS = ("Xrotation", "Yrotation", "Zrotation")
POSITION_CHANNELS = ("Xposition", "Yposition", "Zposition")
_AXIS = {"X": 0, "Y": 1, "Z": 2}

UNITS: dict[str, float] = {"m": 1.0, "cm": 0.01, "mm": 0.001, "in": 0.0254, "cmu": 0.0254 / 0.45}
"""Unit names accepted in mappings -> metres per file unit (``cmu`` = the CMU AMC unit)."""

TYPICAL_HEIGHT_M = 1.7
"""Body height the unit detection aims at (the nearest of :data:`UNITS` on a log scale)."""

HEIGHT_FRACTION = 0.84
"""(head - root) + thigh + shank as a fraction of body height (Winter's segment proportions)."""

HEADING_WINDOW_S = 1.0
"""The initial heading is the mean facing over this many seconds from the first frame."""

EMOTION_WORDS: dict[str, str] = {
    "happy": "happy",
    "angry": "angry",
    "sad": "sad",
    "neutral": "neutral",
    "normal": "neutral",
}
"""File-name words read as an intended emotion (Bandai-Namco's ``normal`` is neutral)."""


# --------------------------------------------------------------------------------------------
# Parsing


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


# --------------------------------------------------------------------------------------------
# Forward kinematics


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


# --------------------------------------------------------------------------------------------
# Skeleton mappings


@dataclass(frozen=True)
class SkeletonMapping:
    """How a BVH rig maps onto the canonical skeleton.

    Attributes
    ----------
    name : str
        Preset name or mapping file path.
    joints : dict of str to tuple of str
        Canonical joint -> candidate BVH joint names (the first present wins).
    units : float or None
        Metres per file unit; None = detect.
    up : str or None
        The file's up axis (``"y"``, ``"z"``, ``"-z"``, ...); None = detect.
    strip_prefix : str or None
        Regular expression removed from the start of every BVH joint name before matching.
    heading : {"normalize", "keep"}
        Whether to turn the walker to face +Z and move its root above the origin.
    signature : tuple of str
        Names that identify the rig (used by preset detection only).
    lines : dict of str to int
        Canonical joint -> line of its entry in a mapping file (for error messages).
    source : str
        The mapping file's path, or ``skeleton preset '<name>'``.
    """

    name: str
    joints: dict[str, tuple[str, ...]]
    units: float | None = None
    up: str | None = None
    strip_prefix: str | None = None
    heading: str = "normalize"
    signature: tuple[str, ...] = ()
    lines: dict[str, int] = field(default_factory=dict)
    source: str = ""

    def clean(self, name: str) -> str:
        """A BVH joint name with the mapping's prefix removed."""
        return re.sub(self.strip_prefix, "", name) if self.strip_prefix else name

    def known_names(self) -> set[str]:
        """Every BVH name this mapping mentions."""
        names = {n for cands in self.joints.values() for n in cands}
        return names | set(self.signature)


def preset_names() -> list[str]:
    """Names of the built-in skeleton presets."""
    from evakit.gait.bvh_presets import PRESETS

    return sorted(PRESETS)


def get_preset(name: str) -> SkeletonMapping:
    """A built-in preset as a :class:`SkeletonMapping`."""
    from evakit.gait.bvh_presets import PRESETS

    if name not in PRESETS:
        raise GaitError(
            f"unknown skeleton preset '{name}'; expected one of {', '.join(sorted(PRESETS))} "
            "or the path of a mapping YAML file",
            bad_input=True,
        )
    p = PRESETS[name]
    return SkeletonMapping(
        name=name,
        joints={k: tuple(v) for k, v in p["joints"].items()},
        units=p["units"],
        up=p["up"],
        strip_prefix=p["strip_prefix"],
        heading=p["heading"],
        signature=tuple(p["signature"]),
        source=f"skeleton preset '{name}'",
    )


def _parse_units(value: Any, where: str) -> float | None:
    if value is None or value == "auto":
        return None
    if isinstance(value, bool):
        value = str(value)
    if isinstance(value, (int, float)):
        if value > 0 and math.isfinite(value):
            return float(value)
    elif str(value) in UNITS:
        return UNITS[str(value)]
    raise GaitError(
        f"{where}: 'units' must be auto, one of {', '.join(UNITS)} or a positive number of "
        f"metres per file unit. Got {value!r} instead.",
        bad_input=True,
    )


_UP_AXES = ("x", "y", "z", "-x", "-y", "-z", "+x", "+y", "+z")


def load_mapping(path: str | Path) -> SkeletonMapping:
    """Read a skeleton mapping YAML file.

    The file holds ``joints:`` (each of the 16 canonical joints -> a BVH joint name or a list
    of candidate names) and optionally ``name``, ``units`` (``auto``, ``m``, ``cm``, ``mm``,
    ``in``, ``cmu`` or metres per unit), ``up`` (``auto``, ``y``, ``z``, ``-z``, ...),
    ``strip_prefix`` (a regular expression) and ``heading`` (``normalize`` or ``keep``).

    Raises
    ------
    GaitError
        The file is missing, not YAML, or has an unknown key, an unknown or missing canonical
        joint, or a bad value; the message names the file and line.
    """
    import yaml

    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise GaitError(
            f"{path}: cannot read mapping file ({exc.strerror})", bad_input=True
        ) from exc
    try:
        node = yaml.compose(text)
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        line = f":{mark.line + 1}" if mark is not None else ""
        raise GaitError(f"{path}{line}: not valid YAML ({exc})", bad_input=True) from exc
    if not isinstance(data, dict) or not isinstance(node, yaml.MappingNode):
        raise GaitError(f"{path}:1: expected a mapping with a 'joints:' section", bad_input=True)
    key_lines = {k.value: k.start_mark.line + 1 for k, _ in node.value}
    allowed = {"name", "units", "up", "strip_prefix", "heading", "joints"}
    for key in data:
        if key not in allowed:
            raise GaitError(
                f"{path}:{key_lines.get(key, 1)}: unknown key '{key}'; expected one of "
                f"{', '.join(sorted(allowed))}",
                bad_input=True,
            )
    joints_node = next((v for k, v in node.value if k.value == "joints"), None)
    joints = data.get("joints")
    if not isinstance(joints, dict) or not isinstance(joints_node, yaml.MappingNode):
        line = key_lines.get("joints", 1)
        raise GaitError(
            f"{path}:{line}: 'joints' must map each canonical joint to a BVH joint name",
            bad_input=True,
        )
    lines = {str(k.value): k.start_mark.line + 1 for k, _ in joints_node.value}
    out: dict[str, tuple[str, ...]] = {}
    for key, value in joints.items():
        key = str(key)
        if key not in JOINT_INDEX:
            raise GaitError(
                f"{path}:{lines.get(key, 1)}: joints.{key}: unknown canonical joint; expected "
                f"one of {', '.join(JOINTS)}",
                bad_input=True,
            )
        names = value if isinstance(value, list) else [value]
        if not names or not all(isinstance(n, (str, int)) and str(n) for n in names):
            raise GaitError(
                f"{path}:{lines[key]}: joints.{key}: expected a BVH joint name or a list of "
                f"names, got {value!r}",
                bad_input=True,
            )
        out[key] = tuple(str(n) for n in names)
    missing = [j for j in JOINTS if j not in out]
    if missing:
        raise GaitError(
            f"{path}:{key_lines['joints']}: joints: missing canonical joint(s) "
            f"{', '.join(missing)} (all 16 are needed)",
            bad_input=True,
        )
    up = data.get("up")
    if up is not None and up != "auto" and str(up).lower() not in _UP_AXES:
        raise GaitError(
            f"{path}:{key_lines['up']}: 'up' must be auto or one of x, y, z, -x, -y, -z. "
            f"Got {up!r} instead.",
            bad_input=True,
        )
    heading = data.get("heading", "normalize")
    if heading not in ("normalize", "keep"):
        raise GaitError(
            f"{path}:{key_lines['heading']}: 'heading' must be normalize or keep. "
            f"Got {heading!r} instead.",
            bad_input=True,
        )
    prefix = data.get("strip_prefix")
    if prefix is not None:
        try:
            re.compile(str(prefix))
        except re.error as exc:
            raise GaitError(
                f"{path}:{key_lines['strip_prefix']}: 'strip_prefix' is not a regular "
                f"expression ({exc})",
                bad_input=True,
            ) from exc
    return SkeletonMapping(
        name=str(data.get("name") or path),
        joints=out,
        units=_parse_units(data.get("units"), f"{path}:{key_lines.get('units', 1)}"),
        up=None if up in (None, "auto") else str(up).lower().lstrip("+"),
        strip_prefix=None if prefix is None else str(prefix),
        heading=heading,
        signature=(),
        lines=lines,
        source=str(path),
    )


def resolve_skeleton(skeleton: str | Path | SkeletonMapping | None) -> SkeletonMapping | None:
    """A preset name, mapping path or mapping -> :class:`SkeletonMapping` (None stays None)."""
    if skeleton is None or isinstance(skeleton, SkeletonMapping):
        return skeleton
    text = str(skeleton)
    if text.endswith((".yaml", ".yml")) or Path(text).is_file():
        return load_mapping(text)
    return get_preset(text)


def _resolve_joints(mapping: SkeletonMapping, names: Sequence[str]) -> dict[str, int] | None:
    cleaned = {mapping.clean(n): i for i, n in reversed(list(enumerate(names)))}
    out = {}
    for joint in JOINTS:
        found = next((cleaned[c] for c in mapping.joints.get(joint, ()) if c in cleaned), None)
        if found is None:
            return None
        out[joint] = found
    return out


def detect_preset(names: Sequence[str]) -> SkeletonMapping | None:
    """The preset that maps all 16 joints of a file and knows most of its joint names."""
    best, best_score = None, -1
    for preset in preset_names():
        mapping = get_preset(preset)
        if _resolve_joints(mapping, names) is None:
            continue
        known = mapping.known_names()
        score = sum(mapping.clean(n) in known for n in names)
        if score > best_score:
            best, best_score = mapping, score
    return best


def _map_joints(bvh: BvhFile, mapping: SkeletonMapping | None) -> tuple[SkeletonMapping, list]:
    names = bvh.names
    if mapping is None:
        mapping = detect_preset(names)
        if mapping is None:
            shown = [n for n in names if not n.endswith("/EndSite")]
            raise GaitError(
                f"{bvh.path}: no skeleton preset ({', '.join(preset_names())}) matches this "
                f"file's joints ({', '.join(shown)}); write a mapping YAML file (see "
                "docs/mocap.md) and pass it with --skeleton",
                bad_input=True,
            )
    index = _resolve_joints(mapping, names)
    if index is None:
        cleaned = {mapping.clean(n) for n in names}
        for joint in JOINTS:
            candidates = mapping.joints.get(joint, ())
            if not any(c in cleaned for c in candidates):
                where = mapping.source or mapping.name
                if joint in mapping.lines:
                    where = f"{where}:{mapping.lines[joint]}"
                shown = [n for n in names if not n.endswith("/EndSite")]
                raise GaitError(
                    f"{where}: joints.{joint}: no joint named {' or '.join(candidates)} in "
                    f"{bvh.path}; its joints are {', '.join(shown)}",
                    bad_input=True,
                )
    return mapping, [index[j] for j in JOINTS]


# --------------------------------------------------------------------------------------------
# Units, axes and heading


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


# --------------------------------------------------------------------------------------------
# Reading


def read_bvh(path: str | Path, *, skeleton: str | Path | SkeletonMapping | None = None) -> Gait:
    """Read a BVH file as a :class:`~evakit.gait.library.Gait` on the canonical skeleton.

    Parameters
    ----------
    path : str or Path
        The ``.bvh`` file.
    skeleton : str, Path, SkeletonMapping or None, default None
        A preset name (``bandai-namco``, ``cmu``, ``mixamo``, ``evakit``), the path of a
        mapping YAML file, or None to detect the preset from the joint names.

    Returns
    -------
    Gait
        ``gait_id`` = file stem; positions in metres, Y up, facing +Z at the start, root
        starting above the origin (unless the mapping says ``heading: keep``); ``meta`` holds
        ``source="bvh"``, ``file``, ``skeleton``, ``units_m``, ``up_axis`` and
        ``heading_deg`` (the turn that was applied).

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
        "units_m": float(units),
        "up_axis": up,
        "heading_deg": math.degrees(heading),
    }
    return Gait(gait_id=Path(path).stem, positions=p.astype(np.float32), fps=fps, meta=meta)


# --------------------------------------------------------------------------------------------
# Writing

_REST_DIRECTIONS: dict[int, tuple[float, float, float]] = {
    SPINE: (0, 1, 0),
    JOINT_INDEX["neck"]: (0, 1, 0),
    HEAD: (0, 1, 0),
    L_SHOULDER: (1, 0, 0),
    R_SHOULDER: (-1, 0, 0),
    L_HIP: (1, 0, 0),
    R_HIP: (-1, 0, 0),
}
"""Rest direction of each bone (child joint) in its parent's frame; the others point down."""

_PRIMARY_CHILD: dict[int, int] = {
    SPINE: JOINT_INDEX["neck"],
    JOINT_INDEX["neck"]: HEAD,
    L_SHOULDER: JOINT_INDEX["l_elbow"],
    JOINT_INDEX["l_elbow"]: JOINT_INDEX["l_hand"],
    R_SHOULDER: JOINT_INDEX["r_elbow"],
    JOINT_INDEX["r_elbow"]: JOINT_INDEX["r_hand"],
    L_HIP: L_KNEE,
    L_KNEE: L_FOOT,
    R_HIP: JOINT_INDEX["r_knee"],
    JOINT_INDEX["r_knee"]: R_FOOT,
}
"""The child each joint's rotation points along its rest direction."""

_END_SITES: dict[int, tuple[float, float, float]] = {
    HEAD: (0.0, 0.15, 0.0),
    JOINT_INDEX["l_hand"]: (0.0, -0.08, 0.0),
    JOINT_INDEX["r_hand"]: (0.0, -0.08, 0.0),
    L_FOOT: (0.0, -0.05, 0.12),
    R_FOOT: (0.0, -0.05, 0.12),
}


def _rest_direction(joint: int) -> np.ndarray:
    return np.array(_REST_DIRECTIONS.get(joint, (0, -1, 0)), dtype=np.float64)


def _unit(v: np.ndarray) -> np.ndarray:
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    return v / np.where(n > 1e-12, n, 1.0)


def _swing(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Rotations ``(T, 3, 3)`` taking unit vectors ``a`` to ``b`` by the shortest arc."""
    v = np.cross(a, b)
    c = np.einsum("ti,ti->t", a, b)
    K = np.zeros(a.shape[:1] + (3, 3))
    K[:, 0, 1], K[:, 0, 2], K[:, 1, 2] = -v[:, 2], v[:, 1], -v[:, 0]
    K[:, 1, 0], K[:, 2, 0], K[:, 2, 1] = v[:, 2], -v[:, 1], v[:, 0]
    opposite = c < -0.999999
    scale = np.where(opposite, 0.0, 1.0 / np.where(opposite, 1.0, 1.0 + c))
    R = np.eye(3) + K + (K @ K) * scale[:, None, None]
    if np.any(opposite):
        # half turn about any axis perpendicular to a
        aa = a[opposite]
        helper = np.where(np.abs(aa[:, :1]) < 0.9, [[1.0, 0, 0]], [[0, 1.0, 0]])
        axis = _unit(np.cross(aa, helper))
        R[opposite] = 2 * np.einsum("ti,tj->tij", axis, axis) - np.eye(3)
    return R


def _global_rotations(p: np.ndarray) -> np.ndarray:
    """A global rotation per canonical joint and frame for :func:`write_bvh`."""
    T = p.shape[0]
    R = np.empty((T, N_JOINTS, 3, 3))
    x = _unit(p[:, L_HIP] - p[:, R_HIP])
    y = p[:, SPINE] - p[:, ROOT]
    y = _unit(y - np.einsum("ti,ti->t", y, x)[:, None] * x)
    bad = np.linalg.norm(y, axis=1) < 0.5
    y[bad] = (0.0, 1.0, 0.0)
    z = _unit(np.cross(x, y))
    R[:, ROOT] = np.stack([x, y, z], axis=-1)
    for j in range(1, N_JOINTS):
        parent_r = R[:, PARENTS[j]]
        child = _PRIMARY_CHILD.get(j)
        if child is None:
            R[:, j] = parent_r
            continue
        rest = parent_r @ _rest_direction(child)
        actual = _unit(p[:, child] - p[:, j])
        R[:, j] = _swing(rest, actual) @ parent_r
    return R


def write_bvh(gait: Gait, path: str | Path) -> Path:
    """Write a gait as BVH of the canonical skeleton (metres, Y up, ZXY rotations).

    Every joint carries six channels: its position channels hold the exact translation from
    its parent, so :func:`read_bvh` reads the file back to the same positions (to about
    1e-6 m); its rotations turn each bone from its rest direction (spine, neck and head up,
    shoulders and hips sideways, limbs down) to the pose, so viewers that use the OFFSETs show
    a sensible skeleton too.

    Parameters
    ----------
    gait : Gait
        The gait to write.
    path : str or Path
        Output ``.bvh`` file (parent folders are created).

    Returns
    -------
    Path
        ``path``.
    """
    from scipy.spatial.transform import Rotation

    path = Path(path)
    p = np.asarray(gait.positions, dtype=np.float64)
    if p.ndim != 3 or p.shape[1:] != (N_JOINTS, 3) or p.shape[0] == 0:
        raise GaitError(
            f"gait '{gait.gait_id}': expected positions of shape (T, {N_JOINTS}, 3), got {p.shape}"
        )
    T = p.shape[0]
    R = _global_rotations(p)
    local_t = np.empty((T, N_JOINTS, 3))
    local_r = np.empty((T, N_JOINTS, 3, 3))
    local_t[:, ROOT] = p[:, ROOT]
    local_r[:, ROOT] = R[:, ROOT]
    for j in range(1, N_JOINTS):
        parent_r = R[:, PARENTS[j]]
        local_t[:, j] = np.einsum("tji,tj->ti", parent_r, p[:, j] - p[:, PARENTS[j]])
        local_r[:, j] = np.swapaxes(parent_r, 1, 2) @ R[:, j]
    euler = Rotation.from_matrix(local_r.reshape(-1, 3, 3)).as_euler("ZXY", degrees=True)
    euler = euler.reshape(T, N_JOINTS, 3)
    lengths = np.median(np.linalg.norm(local_t[:, 1:], axis=2), axis=0)
    children: dict[int, list[int]] = {j: [] for j in range(N_JOINTS)}
    for j in range(1, N_JOINTS):
        children[PARENTS[j]].append(j)

    out: list[str] = ["HIERARCHY"]

    def emit(j: int, depth: int) -> None:
        pad = "  " * depth
        if j == ROOT:
            out.append(f"ROOT {JOINTS[j]}")
            offset = np.zeros(3)
        else:
            out.append(f"{pad}JOINT {JOINTS[j]}")
            offset = _rest_direction(j) * lengths[j - 1]
        out.append(pad + "{")
        out.append(f"{pad}  OFFSET {offset[0]:.6f} {offset[1]:.6f} {offset[2]:.6f}")
        out.append(
            f"{pad}  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation"
        )
        for c in children[j]:
            emit(c, depth + 1)
        if j in _END_SITES:
            e = _END_SITES[j]
            out.extend([
                f"{pad}  End Site",
                f"{pad}  {{",
                f"{pad}    OFFSET {e[0]:.6f} {e[1]:.6f} {e[2]:.6f}",
                f"{pad}  }}",
            ])
        out.append(pad + "}")

    emit(ROOT, 0)
    order = []

    def walk(j: int) -> None:
        order.append(j)
        for c in children[j]:
            walk(c)

    walk(ROOT)
    frame = np.concatenate([local_t[:, order], euler[:, order]], axis=2).reshape(T, -1)
    out += ["MOTION", f"Frames: {T}", f"Frame Time: {1.0 / gait.fps:.10f}"]
    fmt = " ".join(["%.7f"] * frame.shape[1])
    out += [fmt % tuple(row) for row in frame]
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("\n".join(out) + "\n", encoding="utf-8")
    return path


# --------------------------------------------------------------------------------------------
# Importing into a library


EXPORT_META = "gaits.csv"
"""Written by ``evakit gait export`` beside the BVH files: each gait's ``gait_id, subject,
gender, intended_emotion`` (BVH has no place for them), read back by :func:`import_bvh`."""
EXPORT_META_COLUMNS: tuple[str, ...] = ("gait_id", "subject", "gender", "intended_emotion")


def write_export_meta(gaits: Iterable[Gait], folder: str | Path) -> Path:
    """Write :data:`EXPORT_META` (gait_id, subject, gender, intended_emotion) into ``folder``."""
    import csv

    path = Path(folder) / EXPORT_META
    with path.open("w", newline="", encoding="utf-8") as fh:
        writer = csv.writer(fh)
        writer.writerow(EXPORT_META_COLUMNS)
        for g in gaits:
            writer.writerow([g.gait_id, *(
                "" if g.meta.get(c) is None or str(g.meta.get(c)) == "nan" else g.meta[c]
                for c in EXPORT_META_COLUMNS[1:])])
    return path


def read_export_meta(folder: str | Path) -> dict[str, dict[str, str]]:
    """gait_id -> {subject, gender, intended_emotion} from :data:`EXPORT_META` in ``folder``
    ({} when there is none). Empty cells are left out, except ``intended_emotion`` (empty =
    not expressive)."""
    import csv

    path = Path(folder) / EXPORT_META
    if not path.is_file():
        return {}
    try:
        with path.open(newline="", encoding="utf-8") as fh:
            rows = list(csv.DictReader(fh))
    except (OSError, UnicodeDecodeError, csv.Error) as exc:
        raise GaitError(f"{path}: cannot read it ({exc})", bad_input=True) from exc
    if rows and "gait_id" not in rows[0]:
        raise GaitError(
            f"{path}:1: no gait_id column; expected {', '.join(EXPORT_META_COLUMNS)}",
            bad_input=True,
        )
    allowed = {"gender": ("female", "male", "unknown"),
               "intended_emotion": ("", *sorted(set(EMOTION_WORDS.values())))}
    out: dict[str, dict[str, str]] = {}
    for line, row in enumerate(rows, start=2):
        known = {c: (row.get(c) or "").strip() for c in EXPORT_META_COLUMNS[1:] if c in row}
        for c, values in allowed.items():
            if c in known and (known[c] or c == "intended_emotion") and known[c] not in values:
                raise GaitError(
                    f"{path}:{line}: column '{c}': '{known[c]}'; expected one of "
                    f"{', '.join(v or '(empty)' for v in values)}",
                    bad_input=True,
                )
        out[row["gait_id"]] = {
            c: v for c, v in known.items() if v or c == "intended_emotion"
        }
    return out


def emotion_from_filename(name: str) -> str | None:
    """The intended emotion named in a file name (``dataset-1_walk_angry_001`` -> ``angry``).

    Words are split at ``_``, ``-``, ``.`` and spaces; ``normal`` reads as ``neutral``.
    Returns None when no emotion word (or more than one) appears.
    """
    words = {EMOTION_WORDS[w] for w in re.split(r"[_\-. ]+", Path(name).stem.lower()) if w in
             EMOTION_WORDS}
    return words.pop() if len(words) == 1 else None


def import_bvh(
    paths: Iterable[str | Path],
    *,
    skeleton: str | Path | SkeletonMapping | None = None,
    gender: str | None = None,
    emotion: str | None = None,
    subject: str | None = None,
) -> list[Gait]:
    """Read BVH files as library gaits, with their walk-cycle values in ``meta``.

    Parameters
    ----------
    paths : iterable of str or Path
        BVH files.
    skeleton : str, Path, SkeletonMapping or None, default None
        As in :func:`read_bvh` (None = detect per file).
    gender : str or None, default None
        Recorded in every gait's ``gender``; None = the gait's row of :data:`EXPORT_META`
        beside the file (written by ``evakit gait export``), else ``"unknown"``.
    emotion : str or None, default None
        Intended emotion of every gait; None = the gait's row of :data:`EXPORT_META`, else
        read from each file name (:func:`emotion_from_filename`), ``""`` when it names none.
    subject : str or None, default None
        Subject id for every gait; None = the gait's row of :data:`EXPORT_META`, else the
        file stem.

    Returns
    -------
    list of Gait
        ``meta`` has the library index fields: ``source, subject, gender, intended_emotion,
        speed_mps`` (eq. 5 over all complete strides), ``cycle_s`` and ``stride_m`` (eq. 2 over
        the central walk cycle), plus the cycle's frames and :func:`read_bvh`'s fields.

    Raises
    ------
    GaitError
        A file cannot be read, or holds no complete stride.
    """
    from evakit.gait.cycle import cycle_summary

    mapping = resolve_skeleton(skeleton)
    gaits = []
    sidecars: dict[Path, dict[str, dict[str, str]]] = {}
    for path in paths:
        gait = read_bvh(path, skeleton=mapping)
        try:
            summary = cycle_summary(gait.positions, gait.fps)
        except GaitError as exc:
            raise GaitError(f"{path}: {exc.message}", bad_input=True) from exc
        folder = Path(path).parent
        if folder not in sidecars:
            sidecars[folder] = read_export_meta(folder)
        known = sidecars[folder].get(gait.gait_id, {})
        meta = dict(gait.meta)
        meta.update(
            subject=subject if subject is not None else (known.get("subject") or gait.gait_id),
            gender=gender or known.get("gender") or "unknown",
            intended_emotion=emotion if emotion is not None else (
                known.get("intended_emotion") if "intended_emotion" in known
                else emotion_from_filename(str(path)) or ""
            ),
            **summary,
        )
        gaits.append(Gait(gait.gait_id, gait.positions, gait.fps, meta))
    return gaits
