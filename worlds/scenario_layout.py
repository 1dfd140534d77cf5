"""Reading the layout sections of a scenario file: the floor and what stands on it.

Covers ``floor:``, ``grid_map:``, ``obstacles:`` and ``stations:``; the ``warehouse:``
generator block is read by :mod:`worlds.scenario_warehouse`, and the points, poses and shapes
that the fleet sections share by :mod:`worlds.scenario_shapes`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from functools import partial

from worlds.errors import MapError
from worlds.grid_import import grid_obstacles
from worlds.limits import (
    MAX_FLOOR_M,
    MAX_FLOOR_RESOLUTION_M,
    MAX_GRID_CELLS,
    MAX_MAP_RESOLUTION_M,
    MAX_OBSTACLES,
    MIN_FLOOR_M,
    MIN_RESOLUTION_M,
    floor_span,
)
from worlds.mapfiles import load_map
from worlds.scenario import STATION_KINDS, Floor, Pose2D, StaticObstacle, Station
from worlds.scenario_fields import Bound, Fields, parse_entries, unique_names
from worlds.scenario_shapes import HEIGHT, SHAPE_KEYS, parse_point, parse_pose, parse_shape
from worlds.scenario_warehouse import parse_warehouse
from worlds.yaml_lines import KeyPath

#: The floor's default grid cell, metres.
DEFAULT_RESOLUTION_M = 0.1
_SIDE = Bound(MIN_FLOOR_M, MAX_FLOOR_M)


def parse_floor(f: Fields, top: Mapping[str, object]) -> Floor | None:
    """The ``floor:`` section, refused when its grid would be too large to hold."""
    if "floor" not in top:
        return None
    m = f.mapping(("floor",), top["floor"], ("size", "resolution"), ("size",))
    if m is None or "size" not in m:
        return None
    size = f.vector(("floor", "size"), m["size"], (_SIDE, _SIDE))
    res: float | None = DEFAULT_RESOLUTION_M
    if "resolution" in m:
        res = f.number(
            ("floor", "resolution"), m["resolution"], MIN_RESOLUTION_M, MAX_FLOOR_RESOLUTION_M
        )
    if size is None or res is None:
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
        obstacles, stations = parse_warehouse(f, top["warehouse"], floor, seed)
    if "grid_map" in top:
        obstacles.extend(_grid_map(f, top["grid_map"]))
    span = floor_span(None if floor is None else floor.size)
    listed = parse_entries(f, top, "obstacles", partial(_obstacle, span=span))
    obstacles.extend(listed.values())
    if len(obstacles) > MAX_OBSTACLES:
        f.add(("obstacles",), f"{len(obstacles)} obstacles; at most {MAX_OBSTACLES} are supported")
    unique_names(f, {("obstacles", i, "name"): ob.name for i, ob in listed.items()}, "obstacle")
    stations.extend(parse_entries(f, top, "stations", _station).values())
    unique_names(f, {("stations", i, "name"): s.name for i, s in enumerate(stations)}, "station")
    return obstacles, stations


def _obstacle(f: Fields, path: KeyPath, value: object, span: float) -> StaticObstacle | None:
    """One entry of ``obstacles:``: a named shape at a pose, the origin by default.

    ``span`` is the floor's diagonal, the widest the shape may be.
    """
    m = f.mapping(path, value, ("name", "kind", "pose", *SHAPE_KEYS), ("name",))
    if m is None:
        return None
    name = f.text((*path, "name"), m["name"]) if "name" in m else None
    kind = f.text((*path, "kind"), m["kind"]) if "kind" in m else "obstacle"
    pose = parse_pose(f, (*path, "pose"), m["pose"]) if "pose" in m else Pose2D(0.0, 0.0)
    shape = parse_shape(f, path, m, SHAPE_KEYS, span)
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


def _grid_map(f: Fields, value: object) -> tuple[StaticObstacle, ...]:
    """The ``grid_map:`` section: a map file's occupied cells as boxes of one height."""
    p: KeyPath = ("grid_map",)
    m = f.mapping(p, value, ("file", "resolution", "height"), ("file",))
    if m is None or "file" not in m:
        return ()
    file = f.file_path((*p, "file"), m["file"])
    res = f.number(
        (*p, "resolution"), m.get("resolution", 1.0), MIN_RESOLUTION_M, MAX_MAP_RESOLUTION_M
    )
    height = f.number((*p, "height"), m.get("height", 1.0), HEIGHT.low, HEIGHT.high)
    if file is None or res is None or height is None:
        return ()
    try:
        grid = load_map(file, res)
    except MapError as exc:
        f.add((*p, "file"), str(exc))
        return ()
    return grid_obstacles(grid, height)
