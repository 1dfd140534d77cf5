"""Obstacle geometry: world-frame meshes for collision and display, 2-D footprints for grids.

Every static obstacle rests on the floor (z from 0 up) and is placed by its ``Pose2D``: rotated
by yaw about z, then moved to (x, y). :func:`obstacle_mesh` gives the solid as a watertight
triangle mesh; :func:`footprint_polygons` gives its shadow on the floor as convex polygons, which
the rasteriser (:mod:`worlds.raster`) turns into blocked cells.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Iterable, Sequence
from pathlib import Path

import numpy as np
import trimesh

from worlds.errors import AisleError
from worlds.limits import MAX_COORD_M
from worlds.scenario import (
    BoxShape,
    CylinderShape,
    MeshShape,
    PolygonShape,
    Pose2D,
    StaticObstacle,
)

CYLINDER_SECTIONS = 64
"""Sides of the prism that stands in for a cylinder in meshes (display and BVH-free uses)."""

DEFAULT_CIRCLE_TOLERANCE = 0.005
"""How far (m) a cylinder's footprint polygon may reach outside the true circle by default."""

_AREA_EPS = 1e-12
_COLLINEAR_EPS = 1e-12


class ShapeError(AisleError):
    """A shape that cannot be built: a degenerate or self-intersecting polygon, a bad scale."""


class MeshError(AisleError):
    """A mesh file that is missing, unreadable, empty or not watertight."""


# --------------------------------------------------------------------------- mesh files


def load_mesh_file(
    path: Path, scale: float | Sequence[float] = 1.0, *, watertight: bool = True
) -> trimesh.Trimesh:
    """Read an OBJ/STL/GLB/PLY file as one mesh scaled per axis; a scene is concatenated.

    Raises MeshError (naming the file, nothing more, so callers can add the scenario
    location) when the file is missing, unreadable, holds no triangles or, with
    ``watertight``, is not closed: collision and containment need a closed surface.
    """
    path = Path(path)
    factors = _scale_factors(scale)
    if not path.is_file():
        raise MeshError(f"mesh file '{path}' not found")
    stat = path.stat()
    try:
        mesh = _load_cached(str(path.resolve()), stat.st_mtime_ns, stat.st_size).copy()
    except _MeshReadError as problem:
        raise MeshError(f"mesh file '{path}' {problem}") from problem.__cause__
    if watertight and not mesh.is_watertight:
        raise MeshError(f"mesh file '{path}' is not watertight (it has open edges or holes)")
    if not np.allclose(factors, 1.0):
        mesh.apply_transform(np.diag([*factors, 1.0]))
    return mesh


class _MeshReadError(Exception):
    """Why a mesh file is unusable, worded to follow "mesh file 'NAME'"."""


@functools.lru_cache(maxsize=64)
def _load_cached(resolved: str, mtime_ns: int, size: int) -> trimesh.Trimesh:
    """Parse a mesh file once per (path, modification time, size); callers get copies."""
    del mtime_ns, size  # part of the cache key only
    try:
        with np.errstate(all="ignore"):  # huge coordinates are refused below, not warned of
            loaded = trimesh.load(resolved, force="mesh")
    except Exception as exc:  # trimesh raises many types for bad files
        raise _MeshReadError(f"could not be read: {exc}") from exc
    if isinstance(loaded, trimesh.Scene):
        parts = [g for g in loaded.dump() if isinstance(g, trimesh.Trimesh) and len(g.faces)]
        loaded = trimesh.util.concatenate(parts) if parts else None
    if not isinstance(loaded, trimesh.Trimesh) or len(loaded.faces) == 0:
        raise _MeshReadError("holds no triangles (empty or not a mesh)")
    if not np.all(np.isfinite(loaded.vertices)):
        raise _MeshReadError("has non-finite vertex coordinates")
    if np.abs(loaded.vertices).max() > MAX_COORD_M:
        raise _MeshReadError(f"has vertex coordinates beyond {MAX_COORD_M:g} m of its origin")
    return loaded


def _scale_factors(scale: float | Sequence[float]) -> np.ndarray:
    """A scalar or (x, y, z) scale as three positive factors."""
    factors = np.broadcast_to(np.asarray(scale, dtype=float), (3,)).copy()
    if not np.all(np.isfinite(factors)) or np.any(factors <= 0):
        raise ShapeError(f"mesh scale must be positive, got {scale}")
    return factors


# --------------------------------------------------------------------------- poses


def pose_matrix(pose: Pose2D) -> np.ndarray:
    """The 4x4 transform of a floor pose: yaw about z, then translation in x and y."""
    c, s = math.cos(pose.yaw), math.sin(pose.yaw)
    return np.array(
        [[c, -s, 0.0, pose.x], [s, c, 0.0, pose.y], [0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 1.0]]
    )


def _place_xy(points: np.ndarray, pose: Pose2D) -> np.ndarray:
    """Rotate (..., 2) local points by the pose's yaw and move them to its position."""
    c, s = math.cos(pose.yaw), math.sin(pose.yaw)
    x, y = points[..., 0], points[..., 1]
    return np.stack([c * x - s * y + pose.x, s * x + c * y + pose.y], axis=-1)


# --------------------------------------------------------------------------- polygons


def _clean_ring(points: Sequence[Sequence[float]]) -> np.ndarray:
    """A polygon ring, counter-clockwise, without repeated or collinear vertices."""
    pts = np.asarray(points, dtype=float).reshape(-1, 2)
    if not np.all(np.isfinite(pts)):
        raise ShapeError("polygon points must be finite numbers")
    ring = [p for i, p in enumerate(pts) if i == 0 or not np.allclose(p, pts[i - 1])]
    if len(ring) > 1 and np.allclose(ring[0], ring[-1]):
        ring.pop()
    changed = True
    while changed and len(ring) >= 3:
        changed = False
        for i in range(len(ring)):
            a, b, c = ring[i - 1], ring[i], ring[(i + 1) % len(ring)]
            if abs(_cross(a, b, c)) <= _COLLINEAR_EPS * max(1.0, _span(a, b, c)):
                ring.pop(i)
                changed = True
                break
    if len(ring) < 3:
        raise ShapeError("a polygon needs at least three non-collinear points")
    out = np.array(ring)
    area = _signed_area(out)
    if abs(area) <= _AREA_EPS or not _is_simple(out):
        raise ShapeError("polygon is not simple (its edges cross or touch) or has no area")
    return out if area > 0 else out[::-1].copy()


def _is_simple(ring: np.ndarray) -> bool:
    """True when no two non-adjacent edges of the ring meet (touching counts as meeting)."""
    n = len(ring)
    a = ring
    b = np.roll(ring, -1, axis=0)
    i, j = np.triu_indices(n, 2)
    keep = ~((i == 0) & (j == n - 1))  # the first and last edges share a vertex
    i, j = i[keep], j[keep]
    if len(i) == 0:
        return True

    def orient(p: np.ndarray, q: np.ndarray, r: np.ndarray) -> np.ndarray:
        v = (q[:, 0] - p[:, 0]) * (r[:, 1] - p[:, 1]) - (q[:, 1] - p[:, 1]) * (r[:, 0] - p[:, 0])
        return np.sign(np.where(np.abs(v) <= _COLLINEAR_EPS, 0.0, v))

    def on_segment(p: np.ndarray, q: np.ndarray, r: np.ndarray) -> np.ndarray:
        lo, hi = np.minimum(p, q), np.maximum(p, q)
        return np.all((r >= lo - _COLLINEAR_EPS) & (r <= hi + _COLLINEAR_EPS), axis=1)

    p1, q1, p2, q2 = a[i], b[i], a[j], b[j]
    o1, o2 = orient(p1, q1, p2), orient(p1, q1, q2)
    o3, o4 = orient(p2, q2, p1), orient(p2, q2, q1)
    proper = (o1 * o2 < 0) & (o3 * o4 < 0)
    touch = (
        ((o1 == 0) & on_segment(p1, q1, p2))
        | ((o2 == 0) & on_segment(p1, q1, q2))
        | ((o3 == 0) & on_segment(p2, q2, p1))
        | ((o4 == 0) & on_segment(p2, q2, q1))
    )
    return not bool(np.any(proper | touch))


def _cross(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> float:
    """Twice the signed area of triangle abc (positive when counter-clockwise)."""
    return float((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]))


def _span(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> float:
    """A length scale of three points, so collinearity tests are scale-free."""
    return float(max(np.abs(b - a).max(), np.abs(c - b).max())) ** 2


def _signed_area(ring: np.ndarray) -> float:
    """Shoelace area of a ring, positive when counter-clockwise."""
    x, y = ring[:, 0], ring[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


def _in_triangle(p: np.ndarray, a: np.ndarray, b: np.ndarray, c: np.ndarray) -> bool:
    """True when p lies inside or on the counter-clockwise triangle abc."""
    return _cross(a, b, p) >= 0 and _cross(b, c, p) >= 0 and _cross(c, a, p) >= 0


def triangulate_polygon(ring: np.ndarray) -> np.ndarray:
    """Ear-clip a simple counter-clockwise ring into (T, 3) vertex indices, all CCW.

    Raises ShapeError when no ear can be found, which means the ring intersects itself.
    """
    n = len(ring)
    idx = list(range(n))
    tris: list[tuple[int, int, int]] = []
    while len(idx) > 3:
        for k in range(len(idx)):
            i, j, m = idx[k - 1], idx[k], idx[(k + 1) % len(idx)]
            a, b, c = ring[i], ring[j], ring[m]
            turn = _cross(a, b, c)
            flat = abs(turn) <= _COLLINEAR_EPS * max(1.0, _span(a, b, c))
            if (turn < 0 and not flat) or (flat and np.dot(a - b, c - b) > 0):
                continue  # reflex, or a spike back along the same line
            others = (q for q in idx if q not in (i, j, m))
            if not flat and any(_in_triangle(ring[q], a, b, c) for q in others):
                continue
            tris.append((i, j, m))
            idx.pop(k)
            break
        else:
            raise ShapeError("polygon is not simple (its edges cross or touch)")
    tris.append((idx[0], idx[1], idx[2]))
    return np.array(tris, dtype=np.int64)


def polygon_ring(shape: PolygonShape) -> np.ndarray:
    """The shape's polygon in its own frame: counter-clockwise, no repeated/collinear points."""
    return _clean_ring(shape.points)


def extrude_polygon(ring: np.ndarray, height: float) -> trimesh.Trimesh:
    """A closed prism over a counter-clockwise ring, from z = 0 to ``height``."""
    if not height > 0:
        raise ShapeError(f"polygon height must be positive, got {height}")
    n = len(ring)
    tris = triangulate_polygon(ring)
    vertices = np.vstack([np.c_[ring, np.zeros(n)], np.c_[ring, np.full(n, float(height))]])
    i = np.arange(n)
    j = (i + 1) % n
    walls = np.vstack([np.c_[i, j, j + n], np.c_[i, j + n, i + n]])
    faces = np.vstack([tris[:, ::-1], tris + n, walls])
    return trimesh.Trimesh(vertices, faces, process=False)


# --------------------------------------------------------------------------- obstacles


def local_mesh(ob: StaticObstacle) -> trimesh.Trimesh:
    """The obstacle's mesh in its own frame, resting on z = 0 (before yaw and translation)."""
    shape = ob.shape
    if isinstance(shape, BoxShape):
        sx, sy, sz = (float(v) for v in shape.size)
        if min(sx, sy, sz) <= 0:
            raise ShapeError(f"box sizes must be positive, got {shape.size}")
        mesh = trimesh.creation.box(extents=(sx, sy, sz))
        mesh.apply_translation((0.0, 0.0, sz / 2))
        return mesh
    if isinstance(shape, CylinderShape):
        if shape.radius <= 0 or shape.height <= 0:
            raise ShapeError("cylinder radius and height must be positive")
        mesh = trimesh.creation.cylinder(
            radius=shape.radius, height=shape.height, sections=CYLINDER_SECTIONS
        )
        mesh.apply_translation((0.0, 0.0, shape.height / 2))
        return mesh
    if isinstance(shape, PolygonShape):
        return extrude_polygon(polygon_ring(shape), shape.height)
    if isinstance(shape, MeshShape):
        mesh = load_mesh_file(shape.path, shape.scale)
        mesh.apply_translation((0.0, 0.0, -float(mesh.vertices[:, 2].min())))
        return mesh
    raise ShapeError(f"unknown shape {type(shape).__name__}")


def obstacle_mesh(ob: StaticObstacle) -> trimesh.Trimesh:
    """The obstacle as a watertight mesh in the world frame, resting on the floor.

    Meshes keep their own xy origin (so models place as authored) and are only lifted or
    lowered to rest on z = 0; every shape is then turned by yaw and moved to (x, y).
    """
    mesh = local_mesh(ob)
    mesh.apply_transform(pose_matrix(ob.pose))
    return mesh


def circle_sides(radius: float, tolerance: float) -> int:
    """Sides of the circumscribing regular polygon that strays at most ``tolerance`` outside."""
    if tolerance <= 0:
        raise ValueError(f"tolerance must be positive, got {tolerance}")
    half_angle = math.acos(radius / (radius + tolerance))
    return max(8, math.ceil(math.pi / half_angle))


def circumscribed_polygon(radius: float, sides: int) -> np.ndarray:
    """A regular polygon whose edges touch the circle from outside, so it covers the disc."""
    vertex_radius = radius / math.cos(math.pi / sides)
    angles = (np.arange(sides) + 0.5) * (2 * math.pi / sides)
    return vertex_radius * np.c_[np.cos(angles), np.sin(angles)]


def footprint_polygons(
    ob: StaticObstacle,
    tolerance: float = DEFAULT_CIRCLE_TOLERANCE,
    mesh: trimesh.Trimesh | None = None,
) -> list[np.ndarray]:
    """The obstacle's shadow on the floor as convex (k, 2) polygons in world coordinates.

    The union always covers the true footprint, so a grid built from it is conservative:
    boxes give their 4 corners, cylinders a regular polygon circumscribing the circle
    (reaching at most ``tolerance`` outside it), polygons their ear-clipped triangles, and
    meshes their triangles projected to xy (degenerate ones dropped). ``mesh`` may pass the
    world-frame mesh of a mesh obstacle that is already loaded.
    """
    shape = ob.shape
    if isinstance(shape, BoxShape):
        hx, hy = shape.size[0] / 2, shape.size[1] / 2
        local = np.array([[-hx, -hy], [hx, -hy], [hx, hy], [-hx, hy]])
        return [_place_xy(local, ob.pose)]
    if isinstance(shape, CylinderShape):
        local = circumscribed_polygon(shape.radius, circle_sides(shape.radius, tolerance))
        return [_place_xy(local, ob.pose)]
    if isinstance(shape, PolygonShape):
        ring = polygon_ring(shape)
        tris = _place_xy(ring[triangulate_polygon(ring)], ob.pose)
        return list(_drop_degenerate(tris))
    if isinstance(shape, MeshShape):
        world = mesh if mesh is not None else obstacle_mesh(ob)
        return list(_drop_degenerate(np.asarray(world.triangles)[:, :, :2]))
    raise ShapeError(f"unknown shape {type(shape).__name__}")


def _drop_degenerate(tris: np.ndarray) -> np.ndarray:
    """(T, 3, 2) triangles without those of (near) zero area; they add nothing to a union."""
    a, b, c = tris[:, 0], tris[:, 1], tris[:, 2]
    area2 = np.abs(
        (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])
    )
    return tris[area2 > 2 * _AREA_EPS]


def merge_meshes(meshes: Iterable[trimesh.Trimesh]) -> trimesh.Trimesh | None:
    """All meshes as one (for display and export), or None when there are none."""
    parts = [m for m in meshes if len(m.faces)]
    if not parts:
        return None
    return trimesh.util.concatenate(parts)
