"""Static scenery from a scenario layout: ground, obstacles, props, sky, lights.

Obstacles are the layout's ground polygons extruded to their height, shaped by ``kind``:

- ``building``: a block with a darker roof slab and a band of dark windows,
- ``car``: a body up to 55 % of the height and a glass cabin on the shrunk polygon,
- ``planter``: a low box with a bush on top, ``wall``: a plain block,
- ``pod``: a sci-fi block with a glowing band, anything else: a plain block.

Props (agents do not avoid them) by ``kind``: ``tree``, ``lamp``, ``bush``, ``sign``,
``bollard``, ``light`` (glowing column); anything else is a plain column. A colour given in the
layout overrides the kind's default. The ground is the layout's extent with a faint 2 m grid
(depth cue) on a wider darker apron so the horizon is not empty.
"""

from __future__ import annotations

import numpy as np
import trimesh

from evakit.config.schema import Layout
from evakit.render.geometry import extrude_xz

RGB = tuple[float, float, float]

OBSTACLE_COLORS: dict[str, RGB] = {
    "building": (0.72, 0.66, 0.58),
    "car": (0.62, 0.12, 0.12),
    "planter": (0.55, 0.45, 0.36),
    "wall": (0.70, 0.70, 0.68),
    "pod": (0.78, 0.82, 0.88),
    "block": (0.60, 0.60, 0.62),
}
PROP_COLORS: dict[str, RGB] = {
    "tree": (0.22, 0.48, 0.20),
    "lamp": (0.25, 0.25, 0.28),
    "bush": (0.25, 0.52, 0.22),
    "sign": (0.15, 0.35, 0.70),
    "bollard": (0.85, 0.70, 0.15),
    "light": (0.40, 0.90, 1.00),
}
_TRUNK: RGB = (0.40, 0.28, 0.18)


Item = tuple[trimesh.Trimesh, RGB, bool, bool]
"""(mesh in world coordinates, colour, smooth shading, emissive)."""


def _shrink(poly: np.ndarray, amount: float) -> np.ndarray:
    """Move every vertex ``amount`` metres towards the centroid (negative: outwards)."""
    c = poly.mean(axis=0)
    d = poly - c
    n = np.linalg.norm(d, axis=1, keepdims=True)
    return c + d * np.maximum((n - amount) / np.maximum(n, 1e-9), 0.3)


def obstacle_items(layout: Layout) -> list[Item]:
    """Meshes of the layout's obstacles."""
    items: list[Item] = []
    name = layout.source.name if layout.source else layout.id
    for i, ob in enumerate(layout.obstacles):
        where = f"{name}: obstacles[{i}]"
        poly = np.asarray(ob.polygon, dtype=np.float64)
        default = OBSTACLE_COLORS.get(ob.kind, OBSTACLE_COLORS["block"])
        color = tuple(ob.color) if ob.color else default
        h = ob.height
        if ob.kind == "car":
            items.append((extrude_xz(poly, 0.12, 0.55 * h, where=where), color, False, False))
            items.append((extrude_xz(_shrink(poly, 0.45), 0.55 * h - 0.02, h, where=where),
                          (0.20, 0.26, 0.32), False, False))
            items.append((extrude_xz(_shrink(poly, 0.15), 0.0, 0.14, where=where),
                          (0.08, 0.08, 0.08), False, False))
        elif ob.kind == "building":
            items.append((extrude_xz(poly, 0.0, h, where=where), color, False, False))
            items.append((extrude_xz(_shrink(poly, -0.15), h - 0.05, h + 0.25, where=where),
                          tuple(0.6 * c for c in color), False, False))
            if h > 2.5:
                items.append((extrude_xz(_shrink(poly, -0.02), 1.2, min(2.2, h - 0.3),
                                         where=where), (0.18, 0.22, 0.28), False, False))
        elif ob.kind == "planter":
            items.append((extrude_xz(poly, 0.0, h, where=where), color, False, False))
            items.append((extrude_xz(_shrink(poly, 0.08), h - 0.03, h + 0.35, where=where),
                          PROP_COLORS["bush"], False, False))
        elif ob.kind == "pod":
            items.append((extrude_xz(poly, 0.0, h, where=where), color, False, False))
            items.append((extrude_xz(_shrink(poly, -0.03), 0.55 * h, 0.62 * h, where=where),
                          PROP_COLORS["light"], False, True))
        else:
            items.append((extrude_xz(poly, 0.0, h, where=where), color, False, False))
    return items


def _column(x: float, z: float, r: float, y0: float, y1: float, sections: int = 10):
    c = trimesh.creation.cylinder(radius=r, height=y1 - y0, sections=sections)
    c.apply_transform(trimesh.transformations.rotation_matrix(-np.pi / 2, [1, 0, 0]))
    c.apply_translation([x, 0.5 * (y0 + y1), z])
    return c


def prop_items(layout: Layout) -> list[Item]:
    """Meshes of the layout's props."""
    items: list[Item] = []
    for pr in layout.props:
        x, z = pr.position
        h, r = pr.height, pr.radius
        color = tuple(pr.color) if pr.color else PROP_COLORS.get(pr.kind, (0.55, 0.55, 0.58))
        if pr.kind == "tree":
            items.append((_column(x, z, 0.12 * max(r, 0.5), 0.0, 0.55 * h), _TRUNK, True, False))
            crown = trimesh.creation.icosphere(subdivisions=1, radius=max(r, 0.4))
            crown.apply_scale([1.0, 1.15, 1.0])
            crown.apply_translation([x, 0.55 * h + 0.8 * max(r, 0.4), z])
            items.append((crown, color, False, False))
        elif pr.kind == "lamp":
            items.append((_column(x, z, min(r, 0.08), 0.0, h), color, True, False))
            bulb = trimesh.creation.icosphere(subdivisions=1, radius=0.18)
            bulb.apply_translation([x, h + 0.1, z])
            items.append((bulb, (1.0, 0.95, 0.75), True, True))
        elif pr.kind == "bush":
            b = trimesh.creation.icosphere(subdivisions=1, radius=r)
            b.apply_scale([1.0, h / (2 * r), 1.0])
            b.apply_translation([x, 0.5 * h, z])
            items.append((b, color, False, False))
        elif pr.kind == "sign":
            items.append((_column(x, z, 0.04, 0.0, h), (0.5, 0.5, 0.5), True, False))
            board = trimesh.creation.box(extents=[max(2 * r, 0.5), 0.45, 0.04])
            board.apply_translation([x, h, z])
            items.append((board, color, False, False))
        elif pr.kind == "light":
            items.append((_column(x, z, r, 0.0, h), color, True, True))
        else:
            items.append((_column(x, z, r, 0.0, h), color, True, False))
    return items


def ground_items(layout: Layout, *, grid_m: float = 2.0, apron_m: float = 40.0) -> list[Item]:
    """The walkable ground with a faint grid, on a wider darker apron."""
    (x0, x1), (z0, z1) = layout.extent.x, layout.extent.z
    g = np.asarray(layout.ground_color, dtype=np.float64)
    ground = trimesh.creation.box(extents=[x1 - x0, 0.02, z1 - z0])
    ground.apply_translation([(x0 + x1) / 2, -0.01, (z0 + z1) / 2])
    apron = trimesh.creation.box(extents=[x1 - x0 + 2 * apron_m, 0.02, z1 - z0 + 2 * apron_m])
    apron.apply_translation([(x0 + x1) / 2, -0.05, (z0 + z1) / 2])
    lines = []
    w = 0.03
    for x in np.arange(np.ceil(x0 / grid_m) * grid_m, x1 + 1e-9, grid_m):
        b = trimesh.creation.box(extents=[w, 0.01, z1 - z0])
        b.apply_translation([x, 0.0, (z0 + z1) / 2])
        lines.append(b)
    for z in np.arange(np.ceil(z0 / grid_m) * grid_m, z1 + 1e-9, grid_m):
        b = trimesh.creation.box(extents=[x1 - x0, 0.012, w])
        b.apply_translation([(x0 + x1) / 2, 0.0, z])
        lines.append(b)
    items: list[Item] = [
        (ground, tuple(g), False, False),
        (apron, tuple(0.7 * g), False, False),
    ]
    if lines:
        items.append((trimesh.util.concatenate(lines), tuple(0.85 * g), False, False))
    return items


def environment_items(layout: Layout) -> list[Item]:
    """Every static mesh of a scenario."""
    return ground_items(layout) + obstacle_items(layout) + prop_items(layout)


def add_environment(pyrender, scene, layout: Layout, *, sun_intensity: float = 3.2) -> list:
    """Add the scenery and lights of ``layout`` to ``scene``; returns the added nodes.

    Static meshes that share a colour are merged into one mesh (fewer draw calls).
    """
    groups: dict[tuple, list[trimesh.Trimesh]] = {}
    for mesh, color, smooth, emissive in environment_items(layout):
        groups.setdefault((tuple(round(c, 4) for c in color), smooth, emissive), []).append(mesh)
    nodes = []
    for (color, smooth, emissive), meshes in groups.items():
        mat = pyrender.MetallicRoughnessMaterial(
            baseColorFactor=[*color, 1.0], metallicFactor=0.0, roughnessFactor=0.9,
            emissiveFactor=list(color) if emissive else None,
        )
        mesh = pyrender.Mesh.from_trimesh(
            trimesh.util.concatenate(meshes), material=mat, smooth=smooth
        )
        nodes.append(scene.add(mesh))
    nodes.extend(add_lights(pyrender, scene, sun_intensity=sun_intensity))
    return nodes


def add_lights(
    pyrender, scene, *, sun_intensity: float = 3.2, sun_from=(4.0, 10.0, 6.0)
) -> list:
    """One sun (the only shadow caster) shining from ``sun_from`` towards the origin.

    The rest of the light is the scene's ambient term (set by the caller), so one shadow pass
    is enough.
    """
    from evakit.render.camera import look_at

    sun = pyrender.DirectionalLight(color=[1.0, 0.97, 0.90], intensity=sun_intensity)
    return [scene.add(sun, pose=look_at(sun_from, [0.0, 0.0, 0.0]))]
