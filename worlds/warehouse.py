"""The parametric warehouse: shelf blocks, outer walls and stations from a WarehouseSpec.

The layout starts at ``spec.origin`` (the lower-left corner of the first block). Blocks form a
grid of ``spec.blocks = (columns, rows)``, ``cross_aisle`` apart. Each block holds
``rows_per_block`` shelf rows running along x, ``aisle`` apart edge to edge, and each row is
``shelves_per_row`` shelf units (``length`` along x, ``depth`` along y) placed end to end.

Stations: pick stations face shelf units from an aisle, drawn with the seeded generator among
every slot with room; drop stations line the south side between the wall and the shelves;
charge then park stations line the north side. A side whose stations do not fit one line,
:data:`STATION_SPACING` apart, takes them in several lines :data:`STATION_ROW_PITCH` apart.
Every station keeps :data:`STATION_CLEARANCE` from every obstacle and
:data:`STATION_SPACING` from every other station, so a robot standing at one touches nothing.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import cast

import numpy as np

from worlds.scenario import (
    STATION_KINDS,
    BoxShape,
    Floor,
    Pose2D,
    StaticObstacle,
    Station,
    StationKind,
    WarehouseSpec,
)

#: Least distance from a station to any obstacle (metres).
STATION_CLEARANCE = 0.6
#: Least distance between two stations, so robots standing at both do not touch (metres).
STATION_SPACING = 1.2
#: Added to half a shelf depth to place a pick station off the shelf face (metres).
PICK_GAP = 0.3
#: Between lines of stations along one side (metres): a lane between robots standing at both.
STATION_ROW_PITCH = 2 * STATION_SPACING


@dataclass(frozen=True)
class _Layout:
    """Derived sizes of a spec: one block, the whole layout and the pitch between rows."""

    block_width: float
    block_height: float
    width: float
    height: float


def _layout(spec: WarehouseSpec) -> _Layout:
    """Block and layout sizes of a spec (no validation)."""
    cols, rows = spec.blocks
    block_w = spec.shelves_per_row * spec.shelf.length
    block_h = spec.rows_per_block * spec.shelf.depth + (spec.rows_per_block - 1) * spec.aisle
    width = cols * block_w + (cols - 1) * spec.cross_aisle
    height = rows * block_h + (rows - 1) * spec.cross_aisle
    return _Layout(block_w, block_h, width, height)


def warehouse_extent(spec: WarehouseSpec) -> tuple[float, float]:
    """The layout's far (upper-right) corner in floor coordinates, origin included."""
    lay = _layout(spec)
    return (spec.origin[0] + lay.width, spec.origin[1] + lay.height)


def warehouse_seed(spec: WarehouseSpec, scenario_seed: int) -> int:
    """The seed the generator uses: the spec's own when it has one, else the scenario's."""
    return scenario_seed if spec.seed is None else spec.seed


def _check_spec(spec: WarehouseSpec, floor: Floor) -> None:
    """Raise ValueError naming the first field that makes the spec impossible."""
    fw, fh = floor.size
    if not (fw > 0 and fh > 0):
        raise ValueError(f"floor size must be positive, got {floor.size}")
    if len(spec.blocks) != 2 or min(spec.blocks) < 1:
        raise ValueError(f"blocks must be two counts >= 1, got {spec.blocks}")
    if spec.rows_per_block < 1:
        raise ValueError(f"rows_per_block must be >= 1, got {spec.rows_per_block}")
    if spec.shelves_per_row < 1:
        raise ValueError(f"shelves_per_row must be >= 1, got {spec.shelves_per_row}")
    s = spec.shelf
    if not (s.length > 0 and s.depth > 0 and s.height > 0):
        raise ValueError(f"shelf length, depth and height must be > 0, got {s}")
    if spec.rows_per_block > 1 and not spec.aisle > 0:
        raise ValueError(f"aisle must be > 0, got {spec.aisle}")
    if max(spec.blocks) > 1 and not spec.cross_aisle > 0:
        raise ValueError(f"cross_aisle must be > 0, got {spec.cross_aisle}")
    if spec.walls is not None:
        t = spec.walls.thickness
        if not (t > 0 and spec.walls.height > 0):
            raise ValueError(f"wall thickness and height must be > 0, got {spec.walls}")
        if 2 * t >= min(fw, fh):
            raise ValueError(f"walls {t:g} m thick leave no room on a {fw:g} x {fh:g} m floor")
    for kind, count in spec.stations.items():
        if kind not in STATION_KINDS:
            allowed = ", ".join(STATION_KINDS)
            raise ValueError(f"unknown station kind {kind!r} (allowed: {allowed})")
        if count < 0:
            raise ValueError(f"station count for {kind!r} must be >= 0, got {count}")
    lo, hi = _inner_bounds(spec, floor)
    ox, oy = spec.origin
    ex, ey = warehouse_extent(spec)
    if ox < lo[0] or oy < lo[1]:
        raise ValueError(
            f"warehouse does not fit the floor: origin ({ox:g}, {oy:g}) is below "
            f"({lo[0]:g}, {lo[1]:g}), inside the walls"
        )
    if ex > hi[0] + 1e-9 or ey > hi[1] + 1e-9:
        raise ValueError(
            f"warehouse does not fit the floor: its far corner ({ex:g}, {ey:g}) is beyond "
            f"({hi[0]:g}, {hi[1]:g}), inside the walls"
        )


def _inner_bounds(spec: WarehouseSpec, floor: Floor) -> tuple[tuple[float, float], ...]:
    """Lower-left and upper-right corners of the floor inside the walls."""
    t = spec.walls.thickness if spec.walls is not None else 0.0
    return ((t, t), (floor.size[0] - t, floor.size[1] - t))


def _box(
    name: str, kind: str, x0: float, y0: float, sx: float, sy: float, sz: float
) -> StaticObstacle:
    """An axis-aligned box obstacle from its lower-left corner and size."""
    return StaticObstacle(
        name=name,
        shape=BoxShape((sx, sy, sz)),
        pose=Pose2D(round(x0 + sx / 2, 9), round(y0 + sy / 2, 9), 0.0),
        kind=kind,
    )


def _shelves(spec: WarehouseSpec) -> tuple[StaticObstacle, ...]:
    """Shelf units row-major: shelf rows south to north, units west to east across blocks."""
    cols, rows = spec.blocks
    lay = _layout(spec)
    s = spec.shelf
    ox, oy = spec.origin
    out: list[StaticObstacle] = []
    for brow in range(rows):
        for srow in range(spec.rows_per_block):
            y0 = oy + brow * (lay.block_height + spec.cross_aisle) + srow * (s.depth + spec.aisle)
            for bcol in range(cols):
                for unit in range(spec.shelves_per_row):
                    x0 = ox + bcol * (lay.block_width + spec.cross_aisle) + unit * s.length
                    out.append(
                        _box(f"shelf_{len(out) + 1}", "shelf", x0, y0, s.length, s.depth, s.height)
                    )
    return tuple(out)


def _walls(spec: WarehouseSpec, floor: Floor) -> tuple[StaticObstacle, ...]:
    """Four wall boxes just inside the floor edges; west and east fit between the others."""
    if spec.walls is None:
        return ()
    fw, fh = floor.size
    t, h = spec.walls.thickness, spec.walls.height
    return (
        _box("wall_south", "wall", 0.0, 0.0, fw, t, h),
        _box("wall_north", "wall", 0.0, fh - t, fw, t, h),
        _box("wall_west", "wall", 0.0, t, t, fh - 2 * t, h),
        _box("wall_east", "wall", fw - t, t, t, fh - 2 * t, h),
    )


def box_clearance(points: np.ndarray, obstacles: tuple[StaticObstacle, ...]) -> np.ndarray:
    """Distance from each point ``(N, 2)`` to the nearest box obstacle (yaw 0 or any yaw).

    Only :class:`BoxShape` obstacles count; points inside a box get distance 0. With no boxes
    every distance is infinite.
    """
    pts = np.atleast_2d(np.asarray(points, dtype=float))
    best = np.full(len(pts), np.inf)
    for ob in obstacles:
        if not isinstance(ob.shape, BoxShape):
            continue
        c, s = np.cos(ob.pose.yaw), np.sin(ob.pose.yaw)
        dx, dy = pts[:, 0] - ob.pose.x, pts[:, 1] - ob.pose.y
        lx, ly = c * dx + s * dy, -s * dx + c * dy
        hx, hy = ob.shape.size[0] / 2, ob.shape.size[1] / 2
        ex = np.maximum(np.abs(lx) - hx, 0.0)
        ey = np.maximum(np.abs(ly) - hy, 0.0)
        best = np.minimum(best, np.hypot(ex, ey))
    return best


def _spread(lo: float, hi: float, count: int) -> list[float]:
    """``count`` positions evenly spread over [lo, hi], each at the centre of its share."""
    step = (hi - lo) / count
    return [lo + (i + 0.5) * step for i in range(count)]


def _band_stations(
    kinds: list[str], band: tuple[float, float], x_lo: float, x_hi: float, side: str
) -> list[tuple[str, float, float]]:
    """Stations of the given kinds in order along one side, in the free band ``(y_lo, y_hi)``
    between the wall and the shelves: one line along its middle when they fit it, else the
    fewest lines that do, :data:`STATION_ROW_PITCH` apart, west to east line by line."""
    if not kinds:
        return []
    lo, hi = band
    if hi - lo < 2 * STATION_CLEARANCE:
        raise ValueError(
            f"no room for {len(kinds)} station(s) on the {side} side: the band between the wall "
            f"and the shelves is {hi - lo:.2f} m, at least {2 * STATION_CLEARANCE:g} m is needed"
        )
    xs = _spread(x_lo, x_hi, len(kinds))
    if len(xs) == 1 or xs[1] - xs[0] >= STATION_SPACING:
        return [(k, x, (lo + hi) / 2) for k, x in zip(kinds, xs, strict=True)]
    per_line = max(1, math.floor((x_hi - x_lo) / STATION_SPACING))
    lines = math.ceil(len(kinds) / per_line)
    room = 1 + math.floor((hi - lo - 2 * STATION_CLEARANCE) / STATION_ROW_PITCH + 1e-9)
    if lines > room:
        raise ValueError(
            f"{len(kinds)} stations along the {side} side would stand closer than "
            f"{STATION_SPACING:g} m to each other: its {hi - lo:.2f} m band holds {room} "
            f"line(s) of at most {per_line} ({STATION_ROW_PITCH:g} m apart), {room * per_line} "
            "in all"
        )
    size = math.ceil(len(kinds) / lines)
    out: list[tuple[str, float, float]] = []
    for line in range(lines):
        part = kinds[line * size : (line + 1) * size]
        y = (lo + hi) / 2 + ((lines - 1) / 2 - line) * STATION_ROW_PITCH
        out += [(k, x, y) for k, x in zip(part, _spread(x_lo, x_hi, len(part)), strict=True)]
    return out


def _pick_slots(spec: WarehouseSpec, shelves: tuple[StaticObstacle, ...]) -> np.ndarray:
    """Candidate pick positions: before the south and north face of every shelf unit."""
    offset = max(spec.shelf.depth / 2 + PICK_GAP, STATION_CLEARANCE)
    half = spec.shelf.depth / 2
    slots = []
    for sh in shelves:
        slots.append((sh.pose.x, sh.pose.y - half - offset))
        slots.append((sh.pose.x, sh.pose.y + half + offset))
    return np.asarray(slots, dtype=float).reshape(-1, 2)


def generate_warehouse(
    spec: WarehouseSpec, floor: Floor, seed: int
) -> tuple[tuple[StaticObstacle, ...], tuple[Station, ...]]:
    """Shelves, walls and stations of a warehouse spec, the same for the same seed.

    Obstacles come shelves first (``shelf_1``, ...), then ``wall_south``, ``wall_north``,
    ``wall_west``, ``wall_east``. Stations come as ``drop_k``, ``charge_k``, ``park_k`` and
    ``pick_k``. Raises ValueError when the spec cannot be built on this floor.
    """
    _check_spec(spec, floor)
    rng = np.random.default_rng(seed)
    shelves = _shelves(spec)
    obstacles = shelves + _walls(spec, floor)
    counts = {k: int(spec.stations.get(k, 0)) for k in STATION_KINDS}
    (x_lo, y_lo), (x_hi, y_hi) = _inner_bounds(spec, floor)
    _, top = warehouse_extent(spec)

    placed = _band_stations(["drop"] * counts["drop"], (y_lo, spec.origin[1]), x_lo, x_hi, "south")
    north_kinds = ["charge"] * counts["charge"] + ["park"] * counts["park"]
    placed += _band_stations(north_kinds, (top, y_hi), x_lo, x_hi, "north")

    if counts["pick"]:
        slots = _pick_slots(spec, shelves)
        inside = (
            (slots[:, 0] >= x_lo + STATION_CLEARANCE)
            & (slots[:, 0] <= x_hi - STATION_CLEARANCE)
            & (slots[:, 1] >= y_lo + STATION_CLEARANCE)
            & (slots[:, 1] <= y_hi - STATION_CLEARANCE)
        )
        ok = inside & (box_clearance(slots, obstacles) >= STATION_CLEARANCE - 1e-9)
        fixed = np.asarray([(x, y) for _, x, y in placed], dtype=float).reshape(-1, 2)
        chosen: list[int] = []
        for i in rng.permutation(len(slots)):
            if len(chosen) == counts["pick"]:
                break
            if not ok[i]:
                continue
            others = np.vstack([fixed, slots[chosen]]) if chosen else fixed
            if len(others) and np.min(np.hypot(*(others - slots[i]).T)) < STATION_SPACING:
                continue
            chosen.append(int(i))
        if len(chosen) < counts["pick"]:
            raise ValueError(
                f"found room for only {len(chosen)} pick station(s) in the aisles, "
                f"{counts['pick']} asked (each needs {STATION_CLEARANCE:g} m clearance and "
                f"{STATION_SPACING:g} m spacing)"
            )
        placed += [("pick", float(slots[i, 0]), float(slots[i, 1])) for i in sorted(chosen)]

    numbers = dict.fromkeys(STATION_KINDS, 0)
    stations: list[Station] = []
    for kind, x, y in placed:
        numbers[kind] += 1
        position = (round(x, 6), round(y, 6))
        stations.append(Station(f"{kind}_{numbers[kind]}", cast(StationKind, kind), position))
    _check_stations(stations, obstacles, floor)
    return obstacles, tuple(stations)


def _check_stations(
    stations: list[Station], obstacles: tuple[StaticObstacle, ...], floor: Floor
) -> None:
    """Every station on the floor and clear of every obstacle; raise ValueError otherwise."""
    if not stations:
        return
    pts = np.asarray([s.position for s in stations], dtype=float)
    clear = box_clearance(pts, obstacles)
    for st, c, (x, y) in zip(stations, clear, pts, strict=True):
        if not (0 <= x <= floor.size[0] and 0 <= y <= floor.size[1]):
            raise ValueError(f"station {st.name} at ({x:g}, {y:g}) is off the floor")
        if c < STATION_CLEARANCE - 1e-9:
            raise ValueError(
                f"station {st.name} at ({x:g}, {y:g}) is {c:.2f} m from an obstacle, "
                f"less than {STATION_CLEARANCE:g} m"
            )
