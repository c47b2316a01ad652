"""Scenario layout helpers: obstacles as RVO2 polygons, geometry checks, spawn sampling.

Coordinates are on the ground plane, ``(x, z)`` in metres (Y is up). A polygon is an array of
shape ``(k, 2)``; RVO2 wants it counter-clockwise in (x, z), i.e. with a positive shoelace area
``0.5 * sum(x_i z_{i+1} - x_{i+1} z_i)`` (:func:`rvo_polygon` orients it).
"""

from __future__ import annotations

import numpy as np

from evakit.config.schema import Layout
from evakit.errors import ConfigError, SimulationError

PARTICIPANT_RADIUS = 0.4
"""Radius (m) of the invisible obstacle that keeps agents from walking through the participant."""


def signed_area(polygon) -> float:
    """Shoelace area of a polygon in (x, z); positive when counter-clockwise."""
    p = np.asarray(polygon, dtype=np.float64)
    x, z = p[:, 0], p[:, 1]
    return 0.5 * float(np.sum(x * np.roll(z, -1) - np.roll(x, -1) * z))


def rvo_polygon(polygon) -> np.ndarray:
    """The polygon as ``float64[k, 2]``, counter-clockwise (as RVO2 needs), no closing point."""
    p = np.asarray(polygon, dtype=np.float64)
    if len(p) > 3 and np.allclose(p[0], p[-1]):
        p = p[:-1]
    return p[::-1].copy() if signed_area(p) < 0 else p.copy()


def _segments_intersect(a, b, c, d) -> np.ndarray:
    """Proper or touching intersection of segments a-b and c-d (broadcasting, (..., 2) each)."""

    def cross(o, p, q):
        return (p[..., 0] - o[..., 0]) * (q[..., 1] - o[..., 1]) - (p[..., 1] - o[..., 1]) * (
            q[..., 0] - o[..., 0]
        )

    d1, d2 = cross(c, d, a), cross(c, d, b)
    d3, d4 = cross(a, b, c), cross(a, b, d)
    return ((d1 * d2) < 0) & ((d3 * d4) < 0)


def is_simple(polygon) -> bool:
    """True when no two non-adjacent edges of the polygon cross."""
    p = np.asarray(polygon, dtype=np.float64)
    k = len(p)
    a, b = p, np.roll(p, -1, axis=0)
    i, j = np.triu_indices(k, 2)
    keep = ~((i == 0) & (j == k - 1))
    i, j = i[keep], j[keep]
    if i.size == 0:
        return True
    return not bool(np.any(_segments_intersect(a[i], b[i], a[j], b[j])))


def points_in_polygon(points, polygon) -> np.ndarray:
    """Even-odd test: which of ``points`` (``(m, 2)``) lie inside ``polygon``."""
    pts = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    p = np.asarray(polygon, dtype=np.float64)
    x, z = pts[:, 0:1], pts[:, 1:2]
    x0, z0 = p[:, 0], p[:, 1]
    x1, z1 = np.roll(x0, -1), np.roll(z0, -1)
    straddle = (z0 > z) != (z1 > z)
    with np.errstate(divide="ignore", invalid="ignore"):
        xc = x0 + (z - z0) * (x1 - x0) / (z1 - z0)
    crossings = np.sum(straddle & (x < xc), axis=1)
    return (crossings % 2) == 1


def _point_segment_distance(pts, a, b) -> np.ndarray:
    """Distance from each point (m, 2) to each segment (e, 2)-(e, 2): shape (m, e)."""
    ab = b - a
    ap = pts[:, None, :] - a[None, :, :]
    denom = np.maximum(np.sum(ab * ab, axis=1), 1e-18)
    t = np.clip(np.sum(ap * ab[None], axis=2) / denom[None], 0.0, 1.0)
    closest = a[None] + t[..., None] * ab[None]
    return np.linalg.norm(pts[:, None, :] - closest, axis=2)


def _edges(polygons) -> tuple[np.ndarray, np.ndarray]:
    """All polygon edges as start and end points, ``(E, 2)`` each."""
    polys = [np.asarray(p, dtype=np.float64) for p in polygons]
    return np.concatenate(polys), np.concatenate([np.roll(p, -1, axis=0) for p in polys])


def _inside_any(points, polygons) -> np.ndarray:
    inside = np.zeros(len(points), dtype=bool)
    for poly in polygons:
        inside |= points_in_polygon(points, poly)
    return inside


def distance_to_obstacles(points, polygons) -> np.ndarray:
    """Signed clearance of each point from a set of polygons: negative inside one.

    Parameters
    ----------
    points : array, shape (m, 2)
    polygons : list of arrays (k, 2)

    Returns
    -------
    ndarray, shape (m,)
        Distance to the nearest polygon edge, negated for points inside a polygon; ``inf``
        when there are no polygons.
    """
    pts = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    if not len(polygons):
        return np.full(len(pts), np.inf)
    c, d = _edges(polygons)
    dist = _point_segment_distance(pts, c, d).min(axis=1)
    return np.where(_inside_any(pts, polygons), -dist, dist)


def segment_clearance(a, b, polygons) -> np.ndarray:
    """Smallest distance between each segment a[i]-b[i] and any polygon (0 if it enters one).

    Parameters
    ----------
    a, b : array, shape (m, 2)
    polygons : list of arrays (k, 2)
    """
    a = np.asarray(a, dtype=np.float64).reshape(-1, 2)
    b = np.asarray(b, dtype=np.float64).reshape(-1, 2)
    if not len(polygons):
        return np.full(len(a), np.inf)
    c, d = _edges(polygons)
    cross = _segments_intersect(a[:, None], b[:, None], c[None], d[None]).any(axis=1)
    inside = _inside_any(a, polygons) | _inside_any(b, polygons)
    dist = np.minimum.reduce(
        [
            _point_segment_distance(a, c, d).min(axis=1),
            _point_segment_distance(b, c, d).min(axis=1),
            _point_segment_distance(c, a, b).min(axis=0),
            _point_segment_distance(d, a, b).min(axis=0),
        ]
    )
    return np.where(cross | inside, 0.0, dist)


def regular_polygon(center, radius: float, sides: int = 8) -> np.ndarray:
    """A counter-clockwise regular polygon around ``center`` (circumscribing a circle of radius)."""
    ang = np.arange(sides) * (2 * np.pi / sides)
    r = radius / np.cos(np.pi / sides)
    c = np.asarray(center, dtype=np.float64)
    return np.stack([c[0] + r * np.cos(ang), c[1] + r * np.sin(ang)], axis=1)


def layout_polygons(layout: Layout) -> list[np.ndarray]:
    """The layout's obstacles as counter-clockwise polygons (checked, see :func:`check_layout`)."""
    out = []
    for k, ob in enumerate(layout.obstacles):
        poly = rvo_polygon(ob.polygon)
        where = f"{_where(layout)}: obstacles[{k}] ({ob.kind})"
        if abs(signed_area(poly)) < 1e-6:
            raise ConfigError(f"{where}: polygon has zero area; expected a solid footprint")
        if not is_simple(poly):
            raise ConfigError(f"{where}: polygon edges cross each other; expected a simple polygon")
        out.append(poly)
    return out


def navigation_polygons(layout: Layout, participant_radius: float = PARTICIPANT_RADIUS):
    """Obstacles RVO2 sees: the layout's plus a small octagon where the participant stands."""
    return [
        *layout_polygons(layout),
        regular_polygon(layout.participant.position, participant_radius),
    ]


WALK_STEP_M = 0.25
"""Spacing (m) of the points at which route legs are checked against the walkable surfaces."""


def on_walkable(layout: Layout, points, tolerance: float = 0.05) -> np.ndarray:
    """Which points (``(m, 2)``) lie on the layout's walkable ground.

    With ``layout.walkable`` empty that is the whole extent; otherwise the union of the
    surfaces of those kinds, widened by ``tolerance`` metres (points on an edge count).
    """
    pts = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    ex = layout.extent
    inside = (
        (pts[:, 0] >= min(ex.x) - tolerance)
        & (pts[:, 0] <= max(ex.x) + tolerance)
        & (pts[:, 1] >= min(ex.z) - tolerance)
        & (pts[:, 1] <= max(ex.z) + tolerance)
    )
    if not layout.walkable:
        return inside
    polys = [
        np.asarray(sf.polygon, dtype=np.float64)
        for sf in layout.surfaces
        if sf.kind in layout.walkable
    ]
    on = _inside_any(pts, polys)
    if tolerance > 0 and not on.all():
        rest = np.flatnonzero(~on)
        c, d = _edges(polys)
        on[rest] = _point_segment_distance(pts[rest], c, d).min(axis=1) <= tolerance
    return on & inside


def _where(layout: Layout) -> str:
    return str(layout.source) if layout.source is not None else f"layout '{layout.id}'"


def check_layout(layout: Layout, agent_radius: float) -> None:
    """Check that agents can walk the layout; raise :class:`ConfigError` naming what is wrong.

    Checks: obstacle polygons are simple with area; the participant stands on free ground in
    the extent and looks somewhere else; spawn regions lie in the extent; goals and route
    waypoints lie in the extent, at least ``agent_radius`` clear of every obstacle and of the
    participant; route legs (each waypoint to the next, and the last back to the first) keep
    ``agent_radius`` clear of obstacles.
    """
    where = _where(layout)
    polys = navigation_polygons(layout)
    ex = layout.extent
    lo = np.array([min(ex.x), min(ex.z)])
    hi = np.array([max(ex.x), max(ex.z)])

    def in_extent(p):
        return bool(np.all(p >= lo) and np.all(p <= hi))

    pv = np.asarray(layout.participant.position, dtype=np.float64)
    if not in_extent(pv):
        raise ConfigError(f"{where}: participant.position {pv.tolist()} lies outside the extent")
    if len(polys) > 1 and distance_to_obstacles(pv[None], polys[:-1])[0] < PARTICIPANT_RADIUS:
        raise ConfigError(
            f"{where}: participant.position {pv.tolist()} is inside or within "
            f"{PARTICIPANT_RADIUS} m of an obstacle; expected free ground"
        )
    if np.allclose(pv, layout.participant.look_at):
        raise ConfigError(f"{where}: participant.look_at must differ from participant.position")
    for k, reg in enumerate(layout.spawn):
        corners = np.array([[reg.x[0], reg.z[0]], [reg.x[1], reg.z[1]]])
        if not (in_extent(corners[0]) and in_extent(corners[1])):
            raise ConfigError(f"{where}: spawn[{k}] {reg.x} x {reg.z} lies outside the extent")
        if reg.x[1] <= reg.x[0] or reg.z[1] <= reg.z[0]:
            raise ConfigError(
                f"{where}: spawn[{k}]: expected x and z as (low, high) with low < high"
            )
    for k, g in enumerate(layout.goals):
        p = np.asarray(g, dtype=np.float64)
        if not in_extent(p):
            raise ConfigError(f"{where}: goals[{k}] {list(g)} lies outside the extent")
        clear = float(distance_to_obstacles(p[None], polys)[0])
        if clear < agent_radius:
            raise ConfigError(
                f"{where}: goals[{k}] {list(g)} is {clear:.2f} m from an obstacle or the "
                f"participant; expected at least the agent radius {agent_radius} m"
            )
    if layout.walkable and layout.goals:
        off = np.flatnonzero(~on_walkable(layout, np.asarray(layout.goals, dtype=np.float64)))
        if off.size:
            k = int(off[0])
            raise ConfigError(
                f"{where}: goals[{k}] {list(layout.goals[k])} is not on a walkable surface; "
                f"expected a point on a surface of kind {', '.join(layout.walkable)}"
            )
    for r, route in enumerate(layout.routes):
        pts = np.asarray(route, dtype=np.float64)
        if len(pts) < 2:
            raise ConfigError(f"{where}: routes[{r}] needs at least 2 waypoints, got {len(pts)}")
        if layout.walkable:
            for k in range(len(pts)):
                a, b = pts[k], pts[(k + 1) % len(pts)]
                steps = max(2, int(np.ceil(np.hypot(*(b - a)) / WALK_STEP_M)) + 1)
                line = a + np.linspace(0.0, 1.0, steps)[:, None] * (b - a)
                off = np.flatnonzero(~on_walkable(layout, line))
                if off.size:
                    raise ConfigError(
                        f"{where}: routes[{r}] leg {k} ({a.tolist()} -> {b.tolist()}) leaves "
                        f"the walkable surfaces ({', '.join(layout.walkable)}) at "
                        f"{np.round(line[off[0]], 2).tolist()}"
                    )
        for k, p in enumerate(pts):
            if not in_extent(p):
                raise ConfigError(f"{where}: routes[{r}][{k}] {p.tolist()} lies outside the extent")
        clear = segment_clearance(pts, np.roll(pts, -1, axis=0), polys)
        bad = np.flatnonzero(clear < agent_radius)
        if bad.size:
            k = int(bad[0])
            raise ConfigError(
                f"{where}: routes[{r}] leg {k} ({pts[k].tolist()} -> "
                f"{pts[(k + 1) % len(pts)].tolist()}) passes {clear[k]:.2f} m from an obstacle "
                f"or the participant; expected at least the agent radius {agent_radius} m"
            )


def sample_spawn(
    layout: Layout,
    n: int,
    rng: np.random.Generator,
    *,
    radius: float,
    polygons: list[np.ndarray] | None = None,
    margin: float = 0.1,
    max_tries: int = 200,
    sees_target: bool = True,
    within: tuple[tuple[float, float], float] | None = None,
) -> np.ndarray:
    """Draw ``n`` start positions in the layout's spawn regions.

    Regions are chosen with probability proportional to their area; a draw is kept when it is
    at least ``radius + margin`` clear of every obstacle, ``2 * radius + margin`` from every
    agent placed before and (``sees_target``) has a straight, ``radius``-clear line to a goal or,
    with routes, to a waypoint of the agent's route (agent ``i`` walks route
    ``i % len(routes)``). With ``within = ((x, z), r)`` a draw must also lie within ``r`` metres
    (horizontal) of ``(x, z)``; the identification agents use it to start within gaze range of
    the participant. Without it the random stream is unchanged.

    Raises
    ------
    SimulationError
        The regions cannot hold ``n`` agents (after ``max_tries`` draws per agent).
    """
    polys = navigation_polygons(layout) if polygons is None else polygons
    regions = np.array([[r.x[0], r.x[1], r.z[0], r.z[1]] for r in layout.spawn], dtype=np.float64)
    areas = (regions[:, 1] - regions[:, 0]) * (regions[:, 3] - regions[:, 2])
    prob = areas / areas.sum()
    placed = np.zeros((n, 2))
    routes = [np.asarray(r, dtype=np.float64) for r in layout.routes]
    goals = np.asarray(layout.goals, dtype=np.float64).reshape(-1, 2)
    for i in range(n):
        targets = routes[i % len(routes)] if routes else goals
        for _ in range(max_tries):
            reg = regions[rng.choice(len(regions), p=prob)]
            p = np.array([rng.uniform(reg[0], reg[1]), rng.uniform(reg[2], reg[3])])
            if polys and distance_to_obstacles(p[None], polys)[0] < radius + margin:
                continue
            if within is not None and np.hypot(*(p - np.asarray(within[0]))) > within[1]:
                continue
            if i and np.min(np.linalg.norm(placed[:i] - p, axis=1)) < 2 * radius + margin:
                continue
            if sees_target and polys:
                clear = segment_clearance(np.repeat(p[None], len(targets), 0), targets, polys)
                if not np.any(clear >= radius):
                    continue
            placed[i] = p
            break
        else:
            raise SimulationError(
                f"{_where(layout)}: could not place agent {i + 1} of {n} in the spawn regions "
                f"(clear of obstacles and other agents, in sight of a target) after {max_tries} "
                "draws; enlarge the spawn regions, move them nearer the goals/routes or use "
                "fewer agents",
                bad_input=True,
            )
    return placed
