"""A low-poly articulated agent driven by the 16 canonical joints.

Each agent is 13 scene nodes whose meshes are built once, from the clip's median bone lengths,
and re-posed every frame by setting node matrices (never rebuilt):

- torso: a lofted tube from the pelvis to the shoulders, in a frame given by the root->neck axis
  and the hip/shoulder left-right axis; male and female variants differ in shoulder, waist and
  hip widths,
- head: a skin sphere with hair over the back and top, dark eyes and a nose pointing along the
  gaze, posed by yaw and pitch (so the gaze direction reads on screen even when small),
- neck, upper arms, forearms (with a hand), thighs and shins as capsules between joints,
- feet as small boxes pointing along the walking direction.

Colours depend on gender and the agent's index only, never on its emotion (colour must not
cue the emotion to the participant).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import trimesh

from evakit.gait.skeleton import (
    HEAD,
    L_ELBOW,
    L_FOOT,
    L_HAND,
    L_HIP,
    L_KNEE,
    L_SHOULDER,
    NECK,
    R_ELBOW,
    R_FOOT,
    R_HAND,
    R_HIP,
    R_KNEE,
    R_SHOULDER,
    ROOT,
)
from evakit.render.geometry import (
    frames_from_axis,
    loft,
    normalize,
    rigid,
    srgb_to_linear,
    superellipse,
    yaw_of,
    yaw_pitch_matrix,
)

RGB = tuple[float, float, float]

SKULL = 16
"""Index of the skull centre appended to the 16 joints (see :func:`with_skull`)."""

CAPSULE_BONES: tuple[tuple[str, int, int], ...] = (
    ("neck", NECK, SKULL),
    ("upper_arm_l", L_SHOULDER, L_ELBOW),
    ("forearm_l", L_ELBOW, L_HAND),
    ("upper_arm_r", R_SHOULDER, R_ELBOW),
    ("forearm_r", R_ELBOW, R_HAND),
    ("thigh_l", L_HIP, L_KNEE),
    ("shin_l", L_KNEE, L_FOOT),
    ("thigh_r", R_HIP, R_KNEE),
    ("shin_r", R_KNEE, R_FOOT),
)
"""Capsule limbs: (node name, from joint, to joint)."""

NODE_NAMES: tuple[str, ...] = (
    "torso", "head", *(b[0] for b in CAPSULE_BONES), "foot_l", "foot_r"
)
"""The agent's scene nodes, in the order of :func:`figure_poses`."""

SKULL_OVER_NECK = 1.25
"""The skull centre is at least this many neck->head lengths from the neck joint, ..."""
SKULL_OVER_TORSO = 0.55
"""... and at least this fraction of the root->neck length (skeletons whose head joint sits
at the base of the skull, as in BVH mocap, still get a head above the shoulders)."""


def with_skull(joints: np.ndarray) -> np.ndarray:
    """Joints ``(T, 16, 3)`` plus the skull centre as joint 16, ``(T, 17, 3)``.

    The centre lies on the neck->head line at a constant distance per clip:
    ``max(SKULL_OVER_NECK * |head - neck|, SKULL_OVER_TORSO * |neck - root|)`` (medians).
    The canonical head joint sits near eye level in synthetic gaits but at the skull's base
    in mocap; both then get a skull whose top is near the body's height.
    """
    j = np.asarray(joints, dtype=np.float64)
    neck_len = float(np.median(np.linalg.norm(j[:, HEAD] - j[:, NECK], axis=-1)))
    torso = float(np.median(np.linalg.norm(j[:, NECK] - j[:, ROOT], axis=-1)))
    dist = max(SKULL_OVER_NECK * neck_len, SKULL_OVER_TORSO * torso)
    centre = j[:, NECK] + dist * normalize(j[:, HEAD] - j[:, NECK])
    return np.concatenate([j, centre[:, None]], axis=1)

FOOT_DROP = 0.06
"""Height of the sole below the foot (ankle) joint, metres."""

_MALE_SHIRTS: tuple[RGB, ...] = (
    (0.16, 0.27, 0.55), (0.20, 0.45, 0.30), (0.45, 0.47, 0.52), (0.55, 0.25, 0.18),
    (0.12, 0.42, 0.52), (0.35, 0.30, 0.22),
)
_FEMALE_SHIRTS: tuple[RGB, ...] = (
    (0.78, 0.30, 0.36), (0.15, 0.55, 0.55), (0.50, 0.28, 0.58), (0.80, 0.60, 0.18),
    (0.85, 0.45, 0.30), (0.30, 0.45, 0.75),
)
_TROUSERS: tuple[RGB, ...] = ((0.16, 0.17, 0.22), (0.22, 0.28, 0.42), (0.30, 0.26, 0.22))
_SKINS: tuple[RGB, ...] = ((0.93, 0.76, 0.62), (0.78, 0.57, 0.42), (0.55, 0.38, 0.26))
_HAIRS: tuple[RGB, ...] = ((0.07, 0.05, 0.04), (0.20, 0.12, 0.06), (0.33, 0.20, 0.09))


@dataclass(frozen=True)
class FigureStyle:
    """Colours and body shape of one agent.

    Attributes
    ----------
    gender : str
        ``"male"`` or ``"female"`` (anything else is drawn as male).
    shirt, trousers, skin, hair, shoes : tuple of float
        Linear RGB colours in 0..1.
    limb_scale : float
        Multiplier of limb thickness (female figures are slimmer).
    shoulder_scale, hip_scale, waist_scale : float
        Multipliers of the torso widths taken from the joints.
    long_hair : bool
        Female figures have hair down to the nape.
    """

    gender: str
    shirt: RGB
    trousers: RGB
    skin: RGB
    hair: RGB
    shoes: RGB = (0.12, 0.10, 0.09)
    limb_scale: float = 1.0
    shoulder_scale: float = 1.0
    hip_scale: float = 1.0
    waist_scale: float = 1.0
    long_hair: bool = False


def figure_style(gender: str, index: int) -> FigureStyle:
    """The style of agent ``index`` (0-based) of the given gender (deterministic)."""
    female = str(gender).lower().startswith("f")
    shirts = _FEMALE_SHIRTS if female else _MALE_SHIRTS
    common = dict(
        shirt=shirts[index % len(shirts)],
        trousers=_TROUSERS[(index // 2) % len(_TROUSERS)],
        skin=_SKINS[(index * 7 + 1) % len(_SKINS)],
        hair=_HAIRS[(index * 5 + 2) % len(_HAIRS)],
    )
    if female:
        return FigureStyle(
            gender="female", limb_scale=0.85, shoulder_scale=0.88, hip_scale=1.12,
            waist_scale=0.82, long_hair=True, **common,
        )
    return FigureStyle(gender="male", **common)


@dataclass(frozen=True)
class BodyMeasures:
    """Median segment sizes of a clip, used to build the meshes once (metres)."""

    bones: dict[str, float]
    torso_length: float
    shoulder_width: float
    hip_width: float
    head_radius: float


def body_measures(joints: np.ndarray) -> BodyMeasures:
    """Median bone lengths and widths over the frames of ``joints`` ``(T, 16, 3)``."""
    j = with_skull(joints)
    bones = {
        name: float(np.median(np.linalg.norm(j[:, b] - j[:, a], axis=-1)))
        for name, a, b in CAPSULE_BONES
    }
    torso = float(np.median(np.linalg.norm(j[:, NECK] - j[:, ROOT], axis=-1)))
    sw = float(np.median(np.linalg.norm(j[:, L_SHOULDER] - j[:, R_SHOULDER], axis=-1)))
    hw = float(np.median(np.linalg.norm(j[:, L_HIP] - j[:, R_HIP], axis=-1)))
    head_r = float(np.clip(0.42 * bones["neck"], 0.095, 0.125))
    return BodyMeasures(bones, max(torso, 0.2), max(sw, 0.2), max(hw, 0.14), head_r)


# --------------------------------------------------------------------------- meshes


def _torso_mesh(m: BodyMeasures, style: FigureStyle) -> trimesh.Trimesh:
    L = m.torso_length
    hip_half = 0.5 * m.hip_width * style.hip_scale + 0.055 * style.limb_scale
    sh_half = 0.5 * m.shoulder_width * style.shoulder_scale
    waist = 0.5 * min(m.hip_width, m.shoulder_width) * style.waist_scale + 0.03
    k = 14
    rings = [
        superellipse(k, hip_half * 0.85, 0.10, -0.10 * L),
        superellipse(k, hip_half, 0.115, 0.02 * L),
        superellipse(k, waist, 0.10, 0.40 * L),
        superellipse(k, sh_half * 0.80, 0.115, 0.78 * L),
        superellipse(k, sh_half * 0.84, 0.10, 0.98 * L),
        superellipse(k, sh_half * 0.45, 0.075, 1.09 * L),
        superellipse(k, 0.06, 0.055, 1.15 * L),
    ]
    return loft(rings)


def _head_meshes(r: float, style: FigureStyle) -> list[tuple[trimesh.Trimesh, RGB, bool]]:
    skin = trimesh.creation.icosphere(subdivisions=2, radius=r)
    hair = trimesh.creation.icosphere(subdivisions=2, radius=r * 1.07)
    c = hair.triangles_center
    # Hair over the top and the back; the face (front, below the brow) stays bare.
    lower = -0.85 if style.long_hair else -0.5
    keep = (c[:, 1] > 0.3 * r) | ((c[:, 2] < 0.25 * r) & (c[:, 1] > lower * r))
    hair.update_faces(keep)
    hair.remove_unreferenced_vertices()
    eyes = []
    for side in (-1.0, 1.0):
        e = trimesh.creation.icosphere(subdivisions=1, radius=0.17 * r)
        e.apply_translation([side * 0.36 * r, 0.12 * r, 0.86 * r])
        eyes.append(e)
    nose = trimesh.creation.cone(radius=0.2 * r, height=0.42 * r, sections=8)
    nose.apply_translation([0.0, -0.12 * r, 0.86 * r])
    return [
        (skin, style.skin, True),
        (hair, style.hair, True),
        (trimesh.util.concatenate(eyes), (0.05, 0.05, 0.06), True),
        (nose, tuple(0.92 * c for c in style.skin), False),
    ]


def _limb_radius(name: str, style: FigureStyle) -> float:
    base = {"neck": 0.058, "upper_arm": 0.05, "forearm": 0.04, "thigh": 0.075, "shin": 0.055}
    key = name.rsplit("_", 1)[0] if name != "neck" else "neck"
    return base[key] * style.limb_scale


def _limb_color(name: str, style: FigureStyle) -> RGB:
    if name == "neck":
        return style.skin
    if name.startswith(("thigh", "shin")):
        return style.trousers
    if name.startswith("forearm"):
        return style.skin
    return style.shirt


def _foot_mesh(style: FigureStyle) -> trimesh.Trimesh:
    w = 0.095 * (0.92 if style.gender == "female" else 1.0)
    box = trimesh.creation.box(extents=[w, FOOT_DROP + 0.02, 0.25])
    box.apply_translation([0.0, -FOOT_DROP / 2 + 0.01, 0.06])
    return box


def figure_parts(
    measures: BodyMeasures, style: FigureStyle
) -> dict[str, list[tuple[trimesh.Trimesh, RGB, bool]]]:
    """The meshes of every node in its local frame: name -> [(mesh, colour, smooth)]."""
    parts: dict[str, list[tuple[trimesh.Trimesh, RGB, bool]]] = {
        "torso": [(_torso_mesh(measures, style), style.shirt, True)],
        "head": _head_meshes(measures.head_radius, style),
    }
    for name, _, _ in CAPSULE_BONES:
        length = max(measures.bones[name], 0.02)
        r = _limb_radius(name, style)
        cap = trimesh.creation.capsule(height=length, radius=r, count=[8, 8])
        items = [(cap, _limb_color(name, style), True)]
        if name.startswith("forearm"):
            hand = trimesh.creation.icosphere(subdivisions=1, radius=r * 1.25)
            hand.apply_translation([0.0, 0.0, length / 2 + 0.02])
            items.append((hand, style.skin, True))
        parts[name] = items
    parts["foot_l"] = [(_foot_mesh(style), style.shoes, False)]
    parts["foot_r"] = [(_foot_mesh(style), style.shoes, False)]
    return parts


# --------------------------------------------------------------------------- poses


def body_frames(joints: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Left, up and forward unit vectors of the trunk in every frame (each ``(T, 3)``)."""
    j = np.asarray(joints, dtype=np.float64)
    up = normalize(j[:, NECK] - j[:, ROOT])
    across = (j[:, L_SHOULDER] - j[:, R_SHOULDER]) + (j[:, L_HIP] - j[:, R_HIP])
    left = normalize(across - np.sum(across * up, -1, keepdims=True) * up)
    forward = np.cross(left, up)
    return left, up, forward


def head_angles_from_joints(joints: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Head yaw and pitch (radians) implied by the joints alone: trunk facing, neck tilt."""
    j = np.asarray(joints, dtype=np.float64)
    _, _, forward = body_frames(j)
    flat = normalize(forward * np.array([1.0, 0.0, 1.0]))
    yaw = yaw_of(flat)
    neck = j[:, HEAD] - j[:, NECK]
    pitch = np.arctan2(np.sum(neck * flat, -1), neck[:, 1])
    return yaw, pitch


def ground_lift(joints: np.ndarray) -> float:
    """Constant vertical offset that puts the lowest sole of the clip on the ground (y = 0)."""
    j = np.asarray(joints, dtype=np.float64)
    lowest = float(min(j[:, L_FOOT, 1].min(), j[:, R_FOOT, 1].min()))
    return FOOT_DROP - lowest


def figure_poses(
    joints: np.ndarray,
    head_yaw: np.ndarray,
    head_pitch: np.ndarray,
    *,
    lift: float = 0.0,
) -> np.ndarray:
    """World matrices of every node in every frame.

    Parameters
    ----------
    joints : ndarray, shape (T, 16, 3)
        World joint positions (Y up, metres).
    head_yaw, head_pitch : ndarray, shape (T,)
        Head orientation in radians: yaw 0 = facing +Z, positive towards +X; pitch positive =
        looking down.
    lift : float, default 0
        Vertical offset added to every node (see :func:`ground_lift`).

    Returns
    -------
    ndarray, shape (T, 13, 4, 4)
        One 4x4 matrix per node of :data:`NODE_NAMES`.
    """
    j = with_skull(joints)
    j[..., 1] += lift
    T = j.shape[0]
    out = np.empty((T, len(NODE_NAMES), 4, 4))
    left, up, forward = body_frames(j)
    out[:, 0] = rigid(np.stack([left, up, forward], axis=-1), j[:, ROOT])
    out[:, 1] = rigid(yaw_pitch_matrix(head_yaw, head_pitch), j[:, SKULL])
    for k, (_, a, b) in enumerate(CAPSULE_BONES, start=2):
        d = j[:, b] - j[:, a]
        out[:, k] = rigid(frames_from_axis(d, hint=np.broadcast_to(left, d.shape)),
                          0.5 * (j[:, a] + j[:, b]))
    flat = normalize(forward * np.array([1.0, 0.0, 1.0]))
    foot_rot = yaw_pitch_matrix(yaw_of(flat), np.zeros(T))
    out[:, -2] = rigid(foot_rot, j[:, L_FOOT])
    out[:, -1] = rigid(foot_rot, j[:, R_FOOT])
    return out


class AgentFigure:
    """One agent's nodes in a pyrender scene, posed frame by frame.

    Parameters
    ----------
    pyrender : module
        The imported pyrender module (see :func:`evakit.render.backend.import_pyrender`).
    joints : ndarray, shape (T, 16, 3)
        World joint positions of the whole clip (sizes the meshes, lifts onto the ground).
    head_yaw, head_pitch : ndarray, shape (T,), optional
        Head orientation (radians). Default: from the joints (:func:`head_angles_from_joints`).
    style : FigureStyle
        Colours and shape.
    on_ground : bool, default True
        Lift or lower the whole clip by a constant so the lowest sole touches y = 0.
    """

    def __init__(
        self,
        pyrender,
        joints: np.ndarray,
        style: FigureStyle,
        *,
        head_yaw: np.ndarray | None = None,
        head_pitch: np.ndarray | None = None,
        on_ground: bool = True,
    ) -> None:
        joints = np.asarray(joints, dtype=np.float64)
        if head_yaw is None or head_pitch is None:
            yaw, pitch = head_angles_from_joints(joints)
            head_yaw = yaw if head_yaw is None else head_yaw
            head_pitch = pitch if head_pitch is None else head_pitch
        self.style = style
        self.measures = body_measures(joints)
        self.lift = ground_lift(joints) if on_ground else 0.0
        self.poses = figure_poses(joints, head_yaw, head_pitch, lift=self.lift)
        self.meshes = {
            name: build_mesh(pyrender, items)
            for name, items in figure_parts(self.measures, style).items()
        }
        self.nodes: list = []

    @property
    def frames(self) -> int:
        """Number of frames the figure can show."""
        return int(self.poses.shape[0])

    def add_to(self, scene, frame: int = 0) -> None:
        """Add the nodes to ``scene`` at the pose of ``frame``."""
        self.nodes = [
            scene.add(self.meshes[name], pose=self.poses[frame, k], name=name)
            for k, name in enumerate(NODE_NAMES)
        ]

    def set_frame(self, scene, frame: int) -> None:
        """Re-pose every node to ``frame`` (matrices only; meshes untouched)."""
        poses = self.poses[frame]
        for k, node in enumerate(self.nodes):
            scene.set_pose(node, poses[k])


def build_mesh(pyrender, items: list[tuple[trimesh.Trimesh, RGB, bool]]):
    """One pyrender mesh with a primitive per (trimesh, colour, smooth) item."""
    prims = []
    for tm, rgb, smooth in items:
        mat = pyrender.MetallicRoughnessMaterial(
            baseColorFactor=[*srgb_to_linear(rgb), 1.0], metallicFactor=0.0,
            roughnessFactor=0.85,
        )
        prims.extend(pyrender.Mesh.from_trimesh(tm, material=mat, smooth=smooth).primitives)
    return pyrender.Mesh(primitives=prims)
