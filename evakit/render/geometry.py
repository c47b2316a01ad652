"""Small vectorised geometry helpers: frames, rotations, rigid transforms, polygon meshes.

Conventions: Y up, metres, right-handed; yaw about +Y with 0 facing +Z and positive turning
+Z towards +X; pitch positive = nose down.
"""

from __future__ import annotations

import numpy as np
import trimesh

from evakit.errors import RenderError


def srgb_to_linear(rgb) -> list[float]:
    """Display (sRGB-like) colour -> the linear value pyrender's shader expects.

    pyrender treats material colours as linear and writes ``color ** (1 / 2.2)``; raising to
    2.2 first makes a surface under unit light show the colour written in the layout.
    """
    return [float(c) ** 2.2 for c in rgb]


def normalize(v: np.ndarray, eps: float = 1e-9) -> np.ndarray:
    """Unit vectors along the last axis (zero vectors stay zero)."""
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    return v / np.maximum(n, eps)


def frames_from_axis(z: np.ndarray, hint: np.ndarray | None = None) -> np.ndarray:
    """Rotation matrices whose third column is ``z`` (unit), shape ``(..., 3, 3)``.

    The first column is perpendicular to ``z`` and to ``hint`` (default +Y, or +X where ``z`` is
    nearly vertical), so a capsule along local +Z turns onto a bone without twisting wildly.
    """
    z = normalize(np.asarray(z, dtype=np.float64))
    if hint is None:
        hint = np.broadcast_to(np.array([0.0, 1.0, 0.0]), z.shape).copy()
        vertical = np.abs(z[..., 1]) > 0.95
        hint[vertical] = np.array([1.0, 0.0, 0.0])
    x = normalize(np.cross(hint, z))
    y = np.cross(z, x)
    return np.stack([x, y, z], axis=-1)


def yaw_pitch_matrix(yaw: np.ndarray, pitch: np.ndarray) -> np.ndarray:
    """``Ry(yaw) @ Rx(pitch)``: a head turned by ``yaw`` and tilted down by ``pitch`` (radians)."""
    yaw = np.asarray(yaw, dtype=np.float64)
    pitch = np.asarray(pitch, dtype=np.float64)
    cy, sy, cp, sp = np.cos(yaw), np.sin(yaw), np.cos(pitch), np.sin(pitch)
    zero, one = np.zeros_like(cy), np.ones_like(cy)
    ry = np.stack(
        [np.stack([cy, zero, sy], -1), np.stack([zero, one, zero], -1),
         np.stack([-sy, zero, cy], -1)], -2
    )
    rx = np.stack(
        [np.stack([one, zero, zero], -1), np.stack([zero, cp, -sp], -1),
         np.stack([zero, sp, cp], -1)], -2
    )
    return ry @ rx


def rigid(rotation: np.ndarray, translation: np.ndarray) -> np.ndarray:
    """4x4 transforms from rotations ``(..., 3, 3)`` and translations ``(..., 3)``."""
    shape = rotation.shape[:-2]
    m = np.zeros((*shape, 4, 4))
    m[..., :3, :3] = rotation
    m[..., :3, 3] = translation
    m[..., 3, 3] = 1.0
    return m


def yaw_of(forward: np.ndarray) -> np.ndarray:
    """Yaw (radians) of direction vectors, 0 = +Z, positive towards +X."""
    return np.arctan2(forward[..., 0], forward[..., 2])


def unwrap_lerp(a: np.ndarray, b: np.ndarray, w: np.ndarray) -> np.ndarray:
    """Interpolate angles (radians) from ``a`` to ``b`` along the shorter arc."""
    d = np.angle(np.exp(1j * (b - a)))
    return a + w * d


def _signed_area(poly: np.ndarray) -> float:
    x, y = poly[:, 0], poly[:, 1]
    return 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


def triangulate_polygon(poly: np.ndarray, *, where: str = "polygon") -> np.ndarray:
    """Ear-clipping triangulation of a simple polygon (convex or not).

    Parameters
    ----------
    poly : ndarray, shape (n, 2)
        Vertices in order (either winding).
    where : str
        Named in the error message (e.g. ``"crossing.yaml: obstacles[2]"``).

    Returns
    -------
    ndarray of int, shape (n - 2, 3)
        Counter-clockwise triangles (in the polygon's own 2-D axes) indexing ``poly``.

    Raises
    ------
    RenderError
        The polygon is degenerate or self-intersecting (no ear can be cut).
    """
    poly = np.asarray(poly, dtype=np.float64)
    area = _signed_area(poly)
    if abs(area) < 1e-9:
        raise RenderError(f"{where}: the polygon has zero area", bad_input=True)
    idx = list(range(len(poly))) if area > 0 else list(range(len(poly)))[::-1]
    tris: list[tuple[int, int, int]] = []
    guard = 0
    while len(idx) > 3:
        guard += 1
        if guard > 10 * len(poly) ** 2:
            raise RenderError(
                f"{where}: cannot triangulate the polygon (is it self-intersecting?)",
                bad_input=True,
            )
        n = len(idx)
        for k in range(n):
            i0, i1, i2 = idx[k - 1], idx[k], idx[(k + 1) % n]
            a, b, c = poly[i0], poly[i1], poly[i2]
            cross = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
            if cross <= 1e-12:
                continue
            inside = False
            for j in idx:
                if j in (i0, i1, i2):
                    continue
                if _in_triangle(poly[j], a, b, c):
                    inside = True
                    break
            if not inside:
                tris.append((i0, i1, i2))
                idx.pop(k)
                break
        else:
            raise RenderError(
                f"{where}: cannot triangulate the polygon (is it self-intersecting?)",
                bad_input=True,
            )
    tris.append((idx[0], idx[1], idx[2]))
    return np.array(tris, dtype=np.int64)


def _in_triangle(p, a, b, c) -> bool:
    def side(p1, p2, p3):
        return (p1[0] - p3[0]) * (p2[1] - p3[1]) - (p2[0] - p3[0]) * (p1[1] - p3[1])

    d1, d2, d3 = side(p, a, b), side(p, b, c), side(p, c, a)
    neg = (d1 < 0) or (d2 < 0) or (d3 < 0)
    pos = (d1 > 0) or (d2 > 0) or (d3 > 0)
    return not (neg and pos)


def extrude_xz(
    polygon: np.ndarray, y0: float, y1: float, *, where: str = "polygon"
) -> trimesh.Trimesh:
    """A prism: the ground polygon ``(x, z)`` extruded from height ``y0`` to ``y1``.

    Faces point outwards (flat shading suits these solids).
    """
    poly = np.asarray(polygon, dtype=np.float64)
    if poly.ndim != 2 or poly.shape[1] != 2 or len(poly) < 3:
        raise RenderError(f"{where}: expected at least 3 (x, z) points", bad_input=True)
    if np.allclose(poly[0], poly[-1]):
        poly = poly[:-1]
    # Work in (x, -z) so counter-clockwise there means an upward (+Y) normal in 3-D.
    flat = np.column_stack([poly[:, 0], -poly[:, 1]])
    tris = triangulate_polygon(flat, where=where)
    if _signed_area(flat) < 0:
        flat = flat[::-1]
        poly = poly[::-1]
        tris = triangulate_polygon(flat, where=where)
    n = len(poly)
    bottom = np.column_stack([poly[:, 0], np.full(n, y0), poly[:, 1]])
    top = np.column_stack([poly[:, 0], np.full(n, y1), poly[:, 1]])
    verts = np.vstack([bottom, top])
    faces = [tris + n, tris[:, ::-1]]
    side = []
    for i in range(n):
        j = (i + 1) % n
        side.append((i, j, j + n))
        side.append((i, j + n, i + n))
    faces.append(np.array(side))
    mesh = trimesh.Trimesh(verts, np.vstack(faces), process=True)
    mesh.fix_normals()
    return mesh


def loft(rings: list[np.ndarray]) -> trimesh.Trimesh:
    """A closed tube through rings of equal point count (each ``(k, 3)``), capped at both ends."""
    k = len(rings[0])
    verts = np.vstack(rings + [rings[0].mean(0, keepdims=True), rings[-1].mean(0, keepdims=True)])
    faces = []
    for r in range(len(rings) - 1):
        for i in range(k):
            a, b = r * k + i, r * k + (i + 1) % k
            faces.append((a, b, b + k))
            faces.append((a, b + k, a + k))
    c0, c1 = len(verts) - 2, len(verts) - 1
    last = (len(rings) - 1) * k
    for i in range(k):
        faces.append((c0, (i + 1) % k, i))
        faces.append((c1, last + i, last + (i + 1) % k))
    mesh = trimesh.Trimesh(verts, np.array(faces), process=True)
    mesh.fix_normals()
    return mesh


def superellipse(k: int, half_x: float, half_z: float, y: float, power: float = 2.5) -> np.ndarray:
    """``k`` points of a rounded rectangle of half sizes ``half_x, half_z`` at height ``y``."""
    t = np.linspace(0.0, 2 * np.pi, k, endpoint=False)
    c, s = np.cos(t), np.sin(t)
    x = half_x * np.sign(c) * np.abs(c) ** (2 / power)
    z = half_z * np.sign(s) * np.abs(s) ** (2 / power)
    return np.column_stack([x, np.full(k, y), z])
