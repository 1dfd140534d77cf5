"""The robots a ``fleet:`` section generates, placed on the built world's grid.

``start: park`` puts one robot on each park station in station order, facing away from the
nearest floor edge; ``start: spread`` draws free places over the floor with a generator
seeded from the scenario seed. Generated robots have no tasks: orders give them work.
"""

from __future__ import annotations

import itertools
import math
from collections import Counter
from collections.abc import Callable, Mapping
from dataclasses import replace

import numpy as np
from scipy import ndimage

from worlds.grid import OccupancyGrid
from worlds.scenario import (
    BoxShape,
    FleetSpec,
    MovingObstacle,
    Pose2D,
    RobotConfig,
    RobotFootprint,
    Scenario,
)

#: Added to a robot's diameter for the lattice pitch of spread starts (metres): robots
#: standing on neighbouring places keep this gap.
SPREAD_GAP = 0.4
#: Clearance beyond the robot's radius from every static obstacle at a spread start (m).
SPREAD_CLEARANCE = 0.15
#: Least distance from a spread start to any station (m), so no robot stands on a station.
SPREAD_STATION_GAP = 1.0
#: The spawn key of the spread generator's stream under the scenario seed, apart from the
#: streams an episode spawns from its own seed.
SPREAD_STREAM = 0x666C656574


class FleetError(ValueError):
    """The fleet's robots cannot be placed (too few park stations or free places)."""


def expand_fleet(
    scenario: Scenario,
    inflated: Callable[[float], OccupancyGrid],
    footprints: Mapping[str, RobotFootprint],
) -> Scenario:
    """The scenario with its ``fleet:`` robots added after the listed ones.

    ``inflated`` gives the floor's grid inflated by a radius (``World.inflated_grid``).
    Listed robots always have a task, so a scenario holding ``fleet.count`` robots without
    tasks is already expanded and comes back unchanged. Raises FleetError.
    """
    fleet = scenario.fleet
    if fleet is None or sum(1 for r in scenario.robots if not r.tasks) >= fleet.count:
        return scenario
    radius = footprints[fleet.spec].radius
    if fleet.start == "park":
        starts = park_starts(scenario, fleet)
    else:
        starts = spread_starts(scenario, fleet, inflated, radius, footprints)
    ids = generated_ids(scenario.robots, fleet.count)
    robots = tuple(RobotConfig(i, fleet.spec, s, ()) for i, s in zip(ids, starts, strict=True))
    return replace(scenario, robots=scenario.robots + robots)


def generated_ids(listed: tuple[RobotConfig, ...], count: int) -> list[str]:
    """``r001``, ``r002``, ... numbered on after the listed robots, skipping their ids; more
    digits when the fleet needs them."""
    taken = {r.id for r in listed}
    width = max(3, len(str(len(listed) + count)))
    ids: list[str] = []
    n = len(listed)
    while len(ids) < count:
        n += 1
        rid = f"r{n:0{width}d}"
        if rid not in taken:
            ids.append(rid)
    return ids


def park_starts(scenario: Scenario, fleet: FleetSpec) -> list[Pose2D]:
    """One start per park station in station order, facing away from the nearest floor edge."""
    parks = [s for s in scenario.stations if s.kind == "park"]
    if len(parks) < fleet.count:
        raise FleetError(
            f"start: park needs a park station per generated robot: {fleet.count} robots, "
            f"{len(parks)} park stations"
        )
    w, h = scenario.floor.size
    poses = []
    for st in parks[: fleet.count]:
        x, y = st.position
        edges = ((y, math.pi / 2), (h - y, -math.pi / 2), (x, 0.0), (w - x, math.pi))
        poses.append(Pose2D(x, y, min(edges, key=lambda e: e[0])[1]))
    return poses


def spread_starts(
    scenario: Scenario,
    fleet: FleetSpec,
    inflated: Callable[[float], OccupancyGrid],
    radius: float,
    footprints: Mapping[str, RobotFootprint],
) -> list[Pose2D]:
    """``fleet.count`` distinct places drawn from :func:`spread_places` with the scenario's
    seed, in lattice order (south to north, west to east), facing +x."""
    places = spread_places(scenario, inflated, radius, footprints)
    if len(places) < fleet.count:
        pitch = _pitch(radius, scenario.floor.resolution)
        raise FleetError(
            f"room for only {len(places)} of {fleet.count} robots spread over the floor "
            f"(places {pitch:g} m apart, {radius + SPREAD_CLEARANCE:g} m from obstacles, "
            f"{SPREAD_STATION_GAP:g} m from stations, off the routes of moving obstacles)"
        )
    seq = np.random.SeedSequence(scenario.seed, spawn_key=(SPREAD_STREAM,))
    chosen = np.sort(np.random.default_rng(seq).choice(len(places), fleet.count, replace=False))
    return [Pose2D(float(places[i, 0]), float(places[i, 1]), 0.0) for i in chosen]


def spread_places(
    scenario: Scenario,
    inflated: Callable[[float], OccupancyGrid],
    radius: float,
    footprints: Mapping[str, RobotFootprint],
) -> np.ndarray:
    """(N, 2) cell centres on a lattice :data:`SPREAD_GAP` wider than a robot, where a robot
    of ``radius`` may start: :data:`SPREAD_CLEARANCE` clear of static obstacles, on the
    part of the floor that holds the most stations, away from stations, listed robots and
    movers' routes."""
    grid = inflated(radius + SPREAD_CLEARANCE)
    step = max(1, math.ceil(_pitch(radius, grid.resolution) / grid.resolution - 1e-9))
    iy, ix = np.mgrid[step // 2 : grid.height : step, step // 2 : grid.width : step]
    cells = np.column_stack([ix.ravel(), iy.ravel()])
    cells = cells[~grid.occupied[cells[:, 1], cells[:, 0]]]
    cells = cells[_on_the_stations_floor(scenario, inflated(radius), cells)]
    pts = np.round(grid.cell_to_world(cells), 6)
    keep = np.ones(len(pts), dtype=bool)
    for st in scenario.stations:
        keep &= np.hypot(*(pts - st.position).T) >= SPREAD_STATION_GAP
    for r in scenario.robots:
        gap = radius + footprints[r.spec].radius + SPREAD_GAP
        keep &= np.hypot(pts[:, 0] - r.start.x, pts[:, 1] - r.start.y) >= gap
    for mv in scenario.moving:
        keep &= _route_distance(pts, mv) >= radius + _reach(mv) + SPREAD_GAP
    return pts[keep]


def _pitch(radius: float, resolution: float) -> float:
    """The spread lattice's pitch (m): a diameter and the gap, rounded up to whole cells."""
    return math.ceil((2 * radius + SPREAD_GAP) / resolution - 1e-9) * resolution


def _on_the_stations_floor(
    scenario: Scenario, planning: OccupancyGrid, cells: np.ndarray
) -> np.ndarray:
    """Which cells lie in the free region of the planning grid that holds the most stations
    (every cell when no station is on a free cell), so a robot there can reach the work."""
    labels = ndimage.label(~planning.occupied)[0]
    held: Counter[int] = Counter()
    for st in scenario.stations:
        cx, cy = (int(v) for v in planning.world_to_cell(st.position))
        if planning.in_bounds((cx, cy)) and labels[cy, cx]:
            held[int(labels[cy, cx])] += 1
    if not held:
        return np.ones(len(cells), dtype=bool)
    ours = max(sorted(held), key=lambda label: held[label])
    return labels[cells[:, 1], cells[:, 0]] == ours


def _reach(mover: MovingObstacle) -> float:
    """How far a moving obstacle reaches from its centre (m)."""
    if isinstance(mover.shape, BoxShape):
        return math.hypot(mover.shape.size[0], mover.shape.size[1]) / 2
    return mover.shape.radius


def _route_distance(pts: np.ndarray, mover: MovingObstacle) -> np.ndarray:
    """Distance from each point to the mover's route (back to its first point on a loop)."""
    way = list(mover.waypoints) + ([mover.waypoints[0]] if mover.mode == "loop" else [])
    best = np.full(len(pts), np.inf)
    for a, b in itertools.pairwise(way):
        ab = np.subtract(b, a)
        t = np.clip(((pts - a) @ ab) / max(float(ab @ ab), 1e-12), 0.0, 1.0)
        best = np.minimum(best, np.hypot(*(pts - (np.asarray(a) + t[:, None] * ab)).T))
    return best
