"""Reading the points, poses and shapes that every section of a scenario file shares.

Each number is bounded (see :mod:`worlds.limits`): positions within ``MAX_COORD_M`` of the
origin, yaws within a turn, heights within ``MAX_HEIGHT_M``, and horizontal sizes within the
floor's diagonal, which the caller passes as ``span``.
"""

from __future__ import annotations

from collections.abc import Collection

from worlds.limits import (
    MAX_COORD_M,
    MAX_HEIGHT_M,
    MAX_MESH_SCALE,
    MAX_YAW_DEG,
    MIN_MESH_SCALE,
    MIN_SIZE_M,
)
from worlds.scenario import (
    BoxShape,
    CylinderShape,
    MeshShape,
    PolygonShape,
    Pose2D,
    Shape,
    yaw_from_degrees,
)
from worlds.scenario_fields import Bound, Fields
from worlds.shapes import ShapeError, polygon_ring
from worlds.yaml_lines import KeyPath

SHAPE_KEYS = ("box", "cylinder", "polygon", "mesh")

#: A position coordinate, metres.
COORD = Bound(-MAX_COORD_M, MAX_COORD_M)
#: A yaw, degrees.
YAW = Bound(-MAX_YAW_DEG, MAX_YAW_DEG)
#: A height, metres.
HEIGHT = Bound(MIN_SIZE_M, MAX_HEIGHT_M)
#: One factor of a mesh's scale.
SCALE = Bound(MIN_MESH_SCALE, MAX_MESH_SCALE)


def horizontal(span: float) -> Bound:
    """A horizontal size: positive, and no wider than the floor's diagonal ``span``."""
    return Bound(MIN_SIZE_M, span, "the floor's diagonal")


def parse_point(f: Fields, path: KeyPath, value: object) -> tuple[float, float] | None:
    """An ``[x, y]`` position in metres."""
    v = f.vector(path, value, (COORD, COORD))
    return None if v is None else (v[0], v[1])


def parse_pose(f: Fields, path: KeyPath, value: object) -> Pose2D | None:
    """An ``[x, y]`` or ``[x, y, yaw]`` pose, the yaw in degrees and 0 when left out."""
    v = f.vector(path, value, (COORD, COORD, YAW), (2, 3))
    if v is None:
        return None
    return Pose2D(v[0], v[1], yaw_from_degrees(v[2]) if len(v) == 3 else 0.0)


def parse_shape(
    f: Fields, path: KeyPath, m: dict[str, object], allowed: Collection[str], span: float
) -> Shape | None:
    """The one shape key of an obstacle's mapping, which must be among ``allowed``."""
    given = [k for k in SHAPE_KEYS if k in m]
    if len(given) != 1:
        options = ", ".join(allowed)
        what = "no shape" if not given else f"{len(given)} shapes ({', '.join(given)})"
        f.add(path, f"needs exactly one shape key ({options}), got {what}")
        return None
    kind = given[0]
    sp = (*path, kind)
    if kind not in allowed:
        f.add(sp, f"a {kind} is not allowed here (use {', '.join(allowed)})")
        return None
    value = m[kind]
    if kind == "box":
        size = f.vector(sp, value, (horizontal(span), horizontal(span), HEIGHT))
        return None if size is None else BoxShape((size[0], size[1], size[2]))
    if kind == "cylinder":
        return _cylinder(f, sp, value, span)
    if kind == "polygon":
        return _polygon(f, sp, value, span)
    return _mesh(f, sp, value)


def _cylinder(f: Fields, sp: KeyPath, value: object, span: float) -> CylinderShape | None:
    """A ``cylinder:`` shape: its radius (at most half the floor's diagonal) and height."""
    c = f.mapping(sp, value, ("radius", "height"), ("radius", "height"))
    if c is None or "radius" not in c or "height" not in c:
        return None
    half = "half the floor's diagonal"
    r = f.number((*sp, "radius"), c["radius"], MIN_SIZE_M, span / 2, note=half)
    h = f.number((*sp, "height"), c["height"], HEIGHT.low, HEIGHT.high)
    return None if r is None or h is None else CylinderShape(r, h)


def _mesh(f: Fields, sp: KeyPath, value: object) -> MeshShape | None:
    """A ``mesh:`` shape: its file and a scale, one number or one per axis."""
    c = f.mapping(sp, value, ("file", "scale"), ("file",))
    if c is None or "file" not in c:
        return None
    file = f.file_path((*sp, "file"), c["file"])
    scale: tuple[float, ...] | None = (1.0, 1.0, 1.0)
    if "scale" in c:
        raw = c["scale"]
        if isinstance(raw, (int, float)) and not isinstance(raw, bool):
            factor = f.number((*sp, "scale"), raw, SCALE.low, SCALE.high)
            scale = None if factor is None else (factor, factor, factor)
        else:
            scale = f.vector((*sp, "scale"), raw, (SCALE, SCALE, SCALE))
    if file is None or scale is None:
        return None
    return MeshShape(file, (scale[0], scale[1], scale[2]))


def _polygon(f: Fields, sp: KeyPath, value: object, span: float) -> PolygonShape | None:
    """A ``polygon:`` shape: at least three points forming a simple ring, and a height.

    Each coordinate lies within the floor's diagonal of the obstacle's own origin.
    """
    c = f.mapping(sp, value, ("points", "height"), ("points", "height"))
    if c is None or "points" not in c or "height" not in c:
        return None
    items = f.sequence((*sp, "points"), c["points"], min_len=3)
    h = f.number((*sp, "height"), c["height"], HEIGHT.low, HEIGHT.high)
    if items is None or h is None:
        return None
    corner = Bound(-span, span, "the floor's diagonal")
    pts = [f.vector((*sp, "points", i), p, (corner, corner)) for i, p in enumerate(items)]
    if any(p is None for p in pts):
        return None
    shape = PolygonShape(tuple((p[0], p[1]) for p in pts if p is not None), h)
    try:
        polygon_ring(shape)
    except ShapeError as exc:
        f.add((*sp, "points"), str(exc))
        return None
    return shape
