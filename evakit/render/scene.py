"""The offscreen scene: scenery + agent figures + camera, rendered frame by frame.

Meshes are built once when the scene is made; :meth:`SceneRenderer.render` only sets node
matrices (precomputed for every frame) and draws.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from dataclasses import dataclass

import numpy as np

from evakit.config.schema import Layout
from evakit.errors import RenderError
from evakit.render.backend import current_platform, import_pyrender
from evakit.render.camera import CameraSpec
from evakit.render.environment import add_environment, add_lights
from evakit.render.geometry import srgb_to_linear
from evakit.render.mannequin import AgentFigure, figure_style

AMBIENT = 0.38
"""Ambient light level (linear RGB) added to the sun."""


@dataclass(frozen=True)
class AgentTrack:
    """What one agent does during a clip.

    Attributes
    ----------
    joints : ndarray, shape (T, 16, 3)
        World joint positions.
    gender : str
        ``"male"`` or ``"female"``.
    head_yaw, head_pitch : ndarray, shape (T,), optional
        Head orientation in radians (yaw 0 = +Z, positive towards +X; pitch positive = down).
        None: derived from the joints.
    """

    joints: np.ndarray
    gender: str = "male"
    head_yaw: np.ndarray | None = None
    head_pitch: np.ndarray | None = None

    @property
    def frames(self) -> int:
        """Number of frames."""
        return int(np.asarray(self.joints).shape[0])


class SceneRenderer:
    """Render a clip offscreen.

    Parameters
    ----------
    agents : sequence of AgentTrack
        Every agent, all with the same number of frames.
    camera : CameraSpec
        The camera (fixed, unless ``camera_poses`` moves it).
    width, height : int
        Image size in pixels.
    layout : Layout, optional
        Scenery; None gives an empty world with a plain ground (gait clips).
    sky : tuple of float, optional
        Background colour (default: the layout's sky colour).
    camera_poses : ndarray, shape (T, 4, 4), optional
        A moving camera: its pose in every frame.
    shadows : bool, default True
        Directional-light shadows (grounds the feet; one extra pass per frame).
    frames : int, optional
        Number of frames of a clip without agents (an empty scene); checked against the
        agents' frame count otherwise.
    """

    def __init__(
        self,
        agents: Sequence[AgentTrack],
        camera: CameraSpec,
        width: int,
        height: int,
        *,
        layout: Layout | None = None,
        sky: tuple[float, float, float] | None = None,
        ground: tuple[float, float, float] = (0.55, 0.56, 0.55),
        camera_poses: np.ndarray | None = None,
        shadows: bool = True,
        frames: int | None = None,
    ) -> None:
        if width < 16 or height < 16:
            raise RenderError(f"image size {width}x{height} is too small (at least 16x16)",
                              bad_input=True)
        lengths = {a.frames for a in agents}
        if len(lengths) > 1:
            raise RenderError(f"agents have different frame counts: {sorted(lengths)}")
        if lengths:
            self.n_frames = lengths.pop()
        elif camera_poses is not None:
            self.n_frames = len(camera_poses)
        else:
            self.n_frames = int(frames) if frames else 1
        if frames is not None and frames != self.n_frames:
            raise RenderError(f"frames={frames} but the agents have {self.n_frames} frames")
        pr = import_pyrender()
        self._pr = pr
        if sky is None:
            sky = layout.sky_color if layout is not None else (0.80, 0.84, 0.88)
        self.scene = pr.Scene(bg_color=[*sky, 1.0], ambient_light=[AMBIENT] * 3)
        if layout is not None:
            added = add_environment(pr, self.scene, layout)
        else:
            added = _add_plain_ground(pr, self.scene, ground)
            add_lights(pr, self.scene)
        self.figures: list[AgentFigure] = []
        male = female = 0
        for a in agents:
            is_female = str(a.gender).lower().startswith("f")
            idx = female if is_female else male
            female, male = (female + 1, male) if is_female else (female, male + 1)
            fig = AgentFigure(pr, a.joints, figure_style(a.gender, idx),
                              head_yaw=a.head_yaw, head_pitch=a.head_pitch)
            fig.add_to(self.scene)
            added.extend(fig.nodes)
            self.figures.append(fig)
        self.camera = camera
        self.camera_poses = camera_poses
        self.cam_node = self.scene.add(camera.to_pyrender(pr, width, height), pose=camera.pose)
        self.width, self.height = width, height
        self.flags = pr.RenderFlags.SHADOWS_DIRECTIONAL if shadows else pr.RenderFlags.NONE
        try:
            self.renderer = pr.OffscreenRenderer(width, height)
        except Exception as exc:
            raise RenderError(
                f"cannot create an offscreen OpenGL context (PYOPENGL_PLATFORM="
                f"{current_platform()}): {exc}"
            ) from exc
        self.draw_order = [n for n in added if n.mesh is not None]
        """The mesh nodes in the order the scene was built: pyrender's draw order between
        nodes at the same distance (:func:`draw_in_fixed_order`)."""
        draw_in_fixed_order(self.renderer, self.draw_order)

    def pose_frame(self, frame: int) -> None:
        """Set every node (and a moving camera) to ``frame``."""
        if not 0 <= frame < self.n_frames:
            raise RenderError(f"frame {frame} is outside 0..{self.n_frames - 1}")
        for fig in self.figures:
            fig.set_frame(self.scene, frame)
        if self.camera_poses is not None:
            self.scene.set_pose(self.cam_node, self.camera_poses[frame])

    def render(self, frame: int) -> np.ndarray:
        """The RGB image of ``frame``, uint8 ``(height, width, 3)``."""
        self.pose_frame(frame)
        color, _ = self.renderer.render(self.scene, flags=self.flags)
        return np.ascontiguousarray(color[..., :3])

    def frames(self, indices: Sequence[int] | None = None) -> Iterator[np.ndarray]:
        """Render ``indices`` (default: every frame) one after another."""
        for i in range(self.n_frames) if indices is None else indices:
            yield self.render(int(i))

    def close(self) -> None:
        """Free the OpenGL context (see :func:`delete_offscreen`)."""
        renderer = getattr(self, "renderer", None)
        if renderer is not None:
            self.renderer = None
            delete_offscreen(renderer)

    def __enter__(self) -> SceneRenderer:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def delete_offscreen(renderer) -> None:
    """Free a pyrender ``OffscreenRenderer``'s OpenGL objects and context.

    What ``OffscreenRenderer.delete`` does (make the context current, delete the renderer's
    buffers, textures and programs, destroy the context), without the full ``gc.collect()``
    it ends with: that walks every object of the process, a quarter to half a second per
    clip in a process holding a study's tables, for no GL resource (everything is freed
    explicitly here; a later ``__del__`` of the emptied renderer finds nothing left to free).
    """
    platform = getattr(renderer, "_platform", None)
    if platform is None:
        return
    platform.make_current()
    renderer._renderer.delete()
    platform.delete_context()
    renderer._renderer = None
    renderer._platform = None


def draw_in_fixed_order(renderer, nodes: Sequence) -> None:
    """Make a pyrender ``OffscreenRenderer`` draw its opaque meshes in an order that is the
    same in every run.

    pyrender draws the meshes back to front by the distance of each node's origin from the
    camera, and keeps the order of a Python set (object addresses) between nodes at the same
    distance: every scenery mesh sits at the origin. Where two surfaces meet at one depth (the
    stacked ground slabs, shadow-map ties), which is drawn first decides the pixel, so the same
    trial rendered twice differed in a few pixels in about one run of four. Here ties keep
    ``nodes``' order (the order the scene was built in); the sort is otherwise pyrender's.

    Raises
    ------
    RenderError
        The installed pyrender draws in a way this does not know (a changed version).
    """
    inner = getattr(renderer, "_renderer", None)
    if inner is None or not callable(getattr(inner, "_sorted_mesh_nodes", None)):
        raise RenderError("this pyrender version has no Renderer._sorted_mesh_nodes: evakit "
                          "cannot fix its draw order (see uv.lock for the tested version)")
    rank = {node: k for k, node in enumerate(nodes)}

    def sorted_mesh_nodes(scene) -> list:
        eye = scene.get_pose(scene.main_camera_node)[:3, 3]

        def key(n) -> tuple[bool, float, int]:  # opaque first, back to front, then built order
            return (n.mesh.is_transparent,
                    -float(np.linalg.norm(scene.get_pose(n)[:3, 3] - eye)),
                    rank.get(n, len(rank)))

        return sorted(scene.mesh_nodes, key=key)

    inner._sorted_mesh_nodes = sorted_mesh_nodes


def _add_plain_ground(pr, scene, color, size: float = 30.0, tile: float = 1.0) -> list:
    """A checkered floor (two colours, one quad per tile) so walking speed reads against it;
    returns its nodes."""
    import trimesh

    nodes = []

    n = int(size / tile)
    for parity, scale in ((0, 1.0), (1, 0.86)):
        verts, faces = [], []
        for i in range(n):
            for k in range(n):
                if (i + k) % 2 != parity:
                    continue
                x0, z0 = (i - n / 2) * tile, (k - n / 2) * tile
                b = len(verts)
                verts += [(x0, 0, z0), (x0 + tile, 0, z0), (x0 + tile, 0, z0 + tile),
                          (x0, 0, z0 + tile)]
                faces += [(b, b + 2, b + 1), (b, b + 3, b + 2)]
        mesh = trimesh.Trimesh(np.array(verts, dtype=float), np.array(faces), process=False)
        mat = pr.MetallicRoughnessMaterial(
            baseColorFactor=[*srgb_to_linear([scale * c for c in color]), 1.0],
            metallicFactor=0.0,
            roughnessFactor=0.9,
        )
        nodes.append(scene.add(pr.Mesh.from_trimesh(mesh, material=mat, smooth=False)))
    return nodes


def agent_colors_differ(a: np.ndarray, b: np.ndarray, tol: int = 12) -> np.ndarray:
    """Pixels where two renders differ by more than ``tol`` in any channel (boolean mask)."""
    return (np.abs(a.astype(np.int16) - b.astype(np.int16)) > tol).any(axis=-1)
