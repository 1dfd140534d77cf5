"""Reading the layout sections of a scenario file: the floor and what stands on it.

Covers ``floor:``, the ``warehouse:`` generator block, ``grid_map:``, ``obstacles:`` and
``stations:``, and the points, poses and shapes that the fleet sections share.
"""

from __future__ import annotations

import math
from collections.abc import Collection, Mapping

from worlds.errors import MapError
from worlds.grid_import import grid_obstacles
from worlds.mapfiles import load_map
from worlds.scenario import (
    STATION_KINDS,
    BoxShape,
    CylinderShape,
    Floor,
    MeshShape,
    PolygonShape,
    Pose2D,
    Shape,
    ShelfSize,
    StaticObstacle,
    Station,
    WallSpec,
    WarehouseSpec,
    yaw_from_degrees,
)
from worlds.scenario_fields import Fields, parse_entries, unique_names
from worlds.shapes import ShapeError, polygon_ring
from worlds.warehouse import generate_warehouse, warehouse_extent
from worlds.yaml_lines import KeyPath

SHAPE_KEYS = ("box", "cylinder", "polygon", "mesh")
#: Limits that keep a typo from asking for a grid or a world that cannot fit in memory.
MAX_GRID_CELLS = 40_000_000
MAX_OBSTACLES = 20_000
MAX_FLOOR_M = 10_000.0

_WAREHOUSE_KEYS = (
    "blocks", "rows_per_block", "shelves_per_row", "shelf", "aisle", "cross_aisle",
    "origin", "walls", "stations", "seed",
)  # fmt: skip


def parse_floor(f: Fields, top: Mapping[str, object]) -> Floor | None:
    """The ``floor:`` section, refused when its grid would be too large to hold."""
    if "floor" not in top:
        return None
    m = f.mapping(("floor",), top["floor"], ("size", "resolution"), ("size",))
    if m is None or "size" not in m:
        return None
    size = f.vector(("floor", "size"), m["size"], (2,), 0.0, low_open=True)
    res = 0.1
    if "resolution" in m:
        res = f.number(("floor", "resolution"), m["resolution"], 0.005, 10.0)
    if size is None or res is None:
        return None
    if max(size) > MAX_FLOOR_M:
        f.add(("floor", "size"), f"at most {MAX_FLOOR_M:g} m a side, got {max(size):g}")
        return None
    cells = math.ceil(size[0] / res) * math.ceil(size[1] / res)
    if cells > MAX_GRID_CELLS:
        f.add(
            ("floor", "resolution"),
            f"{res:g} m cells over {size[0]:g} x {size[1]:g} m make {cells:,} cells; "
            f"at most {MAX_GRID_CELLS:,} (use a coarser resolution)",
        )
        return None
    return Floor((size[0], size[1]), res)


def parse_layout(
    f: Fields, top: Mapping[str, object], floor: Floor | None, seed: int
) -> tuple[list[StaticObstacle], list[Station]]:
    """Static obstacles and stations: generated, from a grid map, then listed by hand.

    The warehouse block needs the floor to place its shelves; without one it is skipped.
    """
    obstacles: list[StaticObstacle] = []
    stations: list[Station] = []
    if "warehouse" in top and floor is not None:
        obstacles, stations = _warehouse(f, top["warehouse"], floor, seed)
    if "grid_map" in top:
        obstacles.extend(_grid_map(f, top["grid_map"]))
    listed = parse_entries(f, top, "obstacles", _obstacle)
    obstacles.extend(listed.values())
    if len(obstacles) > MAX_OBSTACLES:
        f.add(("obstacles",), f"{len(obstacles)} obstacles; at most {MAX_OBSTACLES} are supported")
    unique_names(f, {("obstacles", i, "name"): ob.name for i, ob in listed.items()}, "obstacle")
    stations.extend(parse_entries(f, top, "stations", _station).values())
    unique_names(f, {("stations", i, "name"): s.name for i, s in enumerate(stations)}, "station")
    return obstacles, stations


def parse_point(f: Fields, path: KeyPath, value: object) -> tuple[float, float] | None:
    """An ``[x, y]`` position in metres."""
    v = f.vector(path, value, (2,))
    return None if v is None else (v[0], v[1])


def parse_pose(f: Fields, path: KeyPath, value: object) -> Pose2D | None:
    """An ``[x, y]`` or ``[x, y, yaw]`` pose, the yaw in degrees and 0 when left out."""
    v = f.vector(path, value, (2, 3))
    if v is None:
        return None
    return Pose2D(v[0], v[1], yaw_from_degrees(v[2]) if len(v) == 3 else 0.0)


def parse_shape(
    f: Fields, path: KeyPath, m: dict[str, object], allowed: Collection[str]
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
        size = f.vector(sp, value, (3,), 0.0, low_open=True)
        return None if size is None else BoxShape((size[0], size[1], size[2]))
    if kind == "cylinder":
        return _cylinder(f, sp, value)
    if kind == "polygon":
        return _polygon(f, sp, value)
    return _mesh(f, sp, value)


def _cylinder(f: Fields, sp: KeyPath, value: object) -> CylinderShape | None:
    """A ``cylinder:`` shape: its radius and height."""
    c = f.mapping(sp, value, ("radius", "height"), ("radius", "height"))
    if c is None or "radius" not in c or "height" not in c:
        return None
    r = f.number((*sp, "radius"), c["radius"], 0.0, 1000.0, low_open=True)
    h = f.number((*sp, "height"), c["height"], 0.0, 1000.0, low_open=True)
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
            raw = [raw, raw, raw]
        scale = f.vector((*sp, "scale"), raw, (3,), 0.0, low_open=True)
    if file is None or scale is None:
        return None
    return MeshShape(file, (scale[0], scale[1], scale[2]))


def _polygon(f: Fields, sp: KeyPath, value: object) -> PolygonShape | None:
    """A ``polygon:`` shape: at least three points forming a simple ring, and a height."""
    c = f.mapping(sp, value, ("points", "height"), ("points", "height"))
    if c is None or "points" not in c or "height" not in c:
        return None
    items = f.sequence((*sp, "points"), c["points"], min_len=3)
    h = f.number((*sp, "height"), c["height"], 0.0, 1000.0, low_open=True)
    if items is None or h is None:
        return None
    pts = [parse_point(f, (*sp, "points", i), p) for i, p in enumerate(items)]
    if any(p is None for p in pts):
        return None
    shape = PolygonShape(tuple(p for p in pts if p is not None), h)
    try:
        polygon_ring(shape)
    except ShapeError as exc:
        f.add((*sp, "points"), str(exc))
        return None
    return shape


def _obstacle(f: Fields, path: KeyPath, value: object) -> StaticObstacle | None:
    """One entry of ``obstacles:``: a named shape at a pose, the origin by default."""
    m = f.mapping(path, value, ("name", "kind", "pose", *SHAPE_KEYS), ("name",))
    if m is None:
        return None
    name = f.text((*path, "name"), m["name"]) if "name" in m else None
    kind = f.text((*path, "kind"), m["kind"]) if "kind" in m else "obstacle"
    pose = parse_pose(f, (*path, "pose"), m["pose"]) if "pose" in m else Pose2D(0.0, 0.0)
    shape = parse_shape(f, path, m, SHAPE_KEYS)
    if name is None or kind is None or pose is None or shape is None:
        return None
    return StaticObstacle(name, shape, pose, kind)


def _station(f: Fields, path: KeyPath, value: object) -> Station | None:
    """One entry of ``stations:``: a name, a kind and a position."""
    m = f.mapping(path, value, ("name", "kind", "position"), ("name", "kind", "position"))
    if m is None or any(k not in m for k in ("name", "kind", "position")):
        return None
    name = f.text((*path, "name"), m["name"])
    kind = f.text((*path, "kind"), m["kind"], STATION_KINDS)
    pos = parse_point(f, (*path, "position"), m["position"])
    if name is None or kind is None or pos is None:
        return None
    return Station(name, kind, pos)  # type: ignore[arg-type]


def _warehouse(
    f: Fields, value: object, floor: Floor, seed: int
) -> tuple[list[StaticObstacle], list[Station]]:
    """What the ``warehouse:`` block generates, or nothing if it does not fit the floor."""
    p: KeyPath = ("warehouse",)
    spec = _warehouse_spec(f, value)
    if spec is None:
        return [], []
    extent = warehouse_extent(spec)
    if extent[0] > floor.size[0] or extent[1] > floor.size[1]:
        f.add(
            p,
            f"the layout reaches ({extent[0]:.2f}, {extent[1]:.2f}) m, beyond the floor "
            f"{floor.size[0]:g} x {floor.size[1]:g} m",
        )
        return [], []
    try:
        obs, sts = generate_warehouse(spec, floor, spec.seed if spec.seed is not None else seed)
    except ValueError as exc:
        f.add(p, str(exc))
        return [], []
    return list(obs), list(sts)


def _warehouse_spec(f: Fields, value: object) -> WarehouseSpec | None:
    """The generator settings of the ``warehouse:`` block; None if any is wrong."""
    p: KeyPath = ("warehouse",)
    m = f.mapping(p, value, _WAREHOUSE_KEYS)
    if m is None:
        return None
    before = len(f.problems)
    kw: dict[str, object] = {}
    if "blocks" in m:
        kw["blocks"] = _blocks(f, (*p, "blocks"), m["blocks"])
    for key, hi in (("rows_per_block", 100), ("shelves_per_row", 200)):
        if key in m:
            kw[key] = f.integer((*p, key), m[key], 1, hi)
    for key in ("aisle", "cross_aisle"):
        if key in m:
            kw[key] = f.number((*p, key), m[key], 0.0, 100.0, low_open=True)
    if "origin" in m:
        kw["origin"] = parse_point(f, (*p, "origin"), m["origin"])
    if "seed" in m:
        kw["seed"] = f.integer((*p, "seed"), m["seed"], 0, 2**63 - 1)
    if "shelf" in m:
        dims = _sizes(f, (*p, "shelf"), m["shelf"], ("length", "depth", "height"))
        kw["shelf"] = None if dims is None else ShelfSize(**dims)
    if "walls" in m:
        kw["walls"] = _walls(f, (*p, "walls"), m["walls"])
    if "stations" in m:
        kw["stations"] = _station_counts(f, (*p, "stations"), m["stations"])
    if len(f.problems) > before or any(v is None for k, v in kw.items() if k != "walls"):
        return None
    return WarehouseSpec(**kw)  # type: ignore[arg-type]


def _blocks(f: Fields, path: KeyPath, value: object) -> tuple[int, int] | None:
    """The warehouse's ``[columns, rows]`` of shelf blocks."""
    items = f.sequence(path, value)
    if items is None:
        return None
    if len(items) != 2:
        f.add(path, f"expected [columns, rows], got {len(items)} numbers")
        return None
    b = [f.integer((*path, i), v, 1, 100) for i, v in enumerate(items)]
    if b[0] is None or b[1] is None:
        return None
    return (b[0], b[1])


def _sizes(
    f: Fields, path: KeyPath, value: object, keys: tuple[str, ...]
) -> dict[str, float] | None:
    """A mapping of some of ``keys`` to positive sizes in metres, the rest left to defaults."""
    m = f.mapping(path, value, keys)
    if m is None:
        return None
    dims = {k: f.number((*path, k), m[k], 0.0, 100.0, low_open=True) for k in keys if k in m}
    if None in dims.values():
        return None
    return {k: v for k, v in dims.items() if v is not None}


def _walls(f: Fields, path: KeyPath, value: object) -> WallSpec | None:
    """The warehouse's fence: true, false (None, no walls) or its thickness and height."""
    if value is False:
        return None
    if value is True:
        return WallSpec()
    dims = _sizes(f, path, value, ("thickness", "height"))
    return None if dims is None else WallSpec(**dims)


def _station_counts(f: Fields, path: KeyPath, value: object) -> dict[str, int] | None:
    """How many stations of each kind the warehouse generator places."""
    m = f.mapping(path, value, STATION_KINDS)
    if m is None:
        return None
    counts = {k: f.integer((*path, k), v, 0, 1000) for k, v in m.items()}
    return {k: v for k, v in counts.items() if v is not None}


def _grid_map(f: Fields, value: object) -> tuple[StaticObstacle, ...]:
    """The ``grid_map:`` section: a map file's occupied cells as boxes of one height."""
    p: KeyPath = ("grid_map",)
    m = f.mapping(p, value, ("file", "resolution", "height"), ("file",))
    if m is None or "file" not in m:
        return ()
    file = f.file_path((*p, "file"), m["file"])
    res = f.number((*p, "resolution"), m.get("resolution", 1.0), 0.005, 100.0)
    height = f.number((*p, "height"), m.get("height", 1.0), 0.0, 100.0, low_open=True)
    if file is None or res is None or height is None:
        return ()
    try:
        grid = load_map(file, res)
    except MapError as exc:
        f.add((*p, "file"), str(exc))
        return ()
    return grid_obstacles(grid, height)
