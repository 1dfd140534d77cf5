"""Geometric checks of a parsed scenario on its built world, and the loader's entry point.

These are the problems only geometry can tell: obstacles off the floor, robots starting in
an obstacle or on each other, goals in obstacles or unreachable on the grid inflated by the
robot's radius, mesh files that cannot be used.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path

import numpy as np
from scipy import ndimage

from worlds.limits import MAX_HEIGHT_M, floor_span
from worlds.overrides import apply_overrides
from worlds.scenario import MeshShape, RobotFootprint, Scenario
from worlds.scenario_fields import Fields, ScenarioError
from worlds.scenario_file import Catalog, parse_document, read_document
from worlds.scenario_generated import FleetError
from worlds.shapes import MeshError, load_mesh_file
from worlds.world import World, build_world
from worlds.yaml_lines import KeyPath

#: How far (m) geometry may poke past the floor edge before it counts as off the floor.
_EDGE_TOLERANCE = 1e-6


def load_world(
    path: str | Path, catalog: Catalog, overrides: Mapping[str, object] | None = None
) -> World:
    """Load, validate and build a scenario; raise one ScenarioError with every problem.

    ``overrides`` sets keys by dotted path before validation (see :mod:`worlds.overrides`).
    """
    label, doc = read_document(Path(path))
    fields = Fields(label, apply_overrides(doc, overrides or {}), Path(path).parent)
    return checked_world(fields, parse_document(fields, catalog, Path(path)), catalog)


def checked_world(fields: Fields, scenario: Scenario | None, catalog: Catalog) -> World:
    """Check and build a parsed scenario; raise one ScenarioError with every problem."""
    if scenario is None:
        raise ScenarioError(fields.problems)
    paths = _obstacle_paths(fields, scenario)
    _check_meshes(fields, scenario, paths)
    if fields.problems:
        raise ScenarioError(fields.problems)
    try:
        world = build_world(scenario, catalog.footprints)
    except FleetError as exc:
        fields.add(("fleet",), str(exc))
        raise ScenarioError(fields.problems) from None
    check_world(fields, world, catalog, paths)
    if fields.problems:
        raise ScenarioError(fields.problems)
    return world


def _obstacle_paths(fields: Fields, scenario: Scenario) -> dict[str, KeyPath]:
    """Key path of each obstacle: its list entry, or the block that generated it."""
    doc = fields.doc.value if isinstance(fields.doc.value, dict) else {}
    paths: dict[str, KeyPath] = {}
    written = doc.get("obstacles") if isinstance(doc.get("obstacles"), list) else []
    for i, item in enumerate(written):
        if isinstance(item, dict) and isinstance(item.get("name"), str):
            paths[item["name"]] = ("obstacles", i)
    for ob in scenario.obstacles:
        if ob.name not in paths:
            paths[ob.name] = ("warehouse",) if "warehouse" in doc else ("grid_map",)
    return paths


def _check_meshes(fields: Fields, scenario: Scenario, paths: dict[str, KeyPath]) -> None:
    """Each mesh file must load, and its scaled size keep within the floor and the height limit."""
    span = floor_span(scenario.floor.size)
    for ob in scenario.obstacles:
        if isinstance(ob.shape, MeshShape):
            try:
                mesh = load_mesh_file(ob.shape.path, ob.shape.scale)
            except MeshError as exc:
                fields.add((*paths[ob.name], "mesh", "file"), str(exc))
                continue
            reach = float(np.abs(mesh.vertices[:, :2]).max())
            height = float(np.ptp(mesh.vertices[:, 2]))
            if reach > span or height > MAX_HEIGHT_M:
                fields.add(
                    (*paths[ob.name], "mesh"),
                    f"the scaled mesh reaches {reach:g} m from its origin and stands {height:g} m "
                    f"tall; at most {span:g} m (the floor's diagonal) and {MAX_HEIGHT_M:g} m",
                )


def _off_floor(scenario: Scenario, lo: np.ndarray, hi: np.ndarray) -> bool:
    size = scenario.floor.size
    return bool(
        lo[0] < -_EDGE_TOLERANCE
        or lo[1] < -_EDGE_TOLERANCE
        or hi[0] > size[0] + _EDGE_TOLERANCE
        or hi[1] > size[1] + _EDGE_TOLERANCE
    )


def _inside_floor(scenario: Scenario, xy: tuple[float, float], margin: float = 0.0) -> bool:
    w, h = scenario.floor.size
    return margin <= xy[0] <= w - margin and margin <= xy[1] <= h - margin


class _Reach:
    """4-connected free regions of the grid inflated per radius (8-connected without corner
    cutting reaches the same cells), computed once per radius."""

    def __init__(self, world: World) -> None:
        self.world = world
        self.labels: dict[float, np.ndarray] = {}

    def label(self, radius: float, xy: tuple[float, float]) -> int:
        if radius not in self.labels:
            free = ~self.world.inflated_grid(radius).occupied
            self.labels[radius] = ndimage.label(free)[0]
        grid = self.world.grid
        ix, iy = (int(v) for v in grid.world_to_cell(xy))
        if not grid.in_bounds((ix, iy)):
            return 0
        return int(self.labels[radius][iy, ix])


def check_world(fields: Fields, world: World, catalog: Catalog, paths: dict[str, KeyPath]) -> None:
    """Add the geometric problems of a built world to ``fields``."""
    sc = world.scenario
    for ob in sc.obstacles:
        lo, hi = world.meshes[ob.name].bounds[:, :2]
        if _off_floor(sc, lo, hi):
            fields.add(
                paths[ob.name],
                f"obstacle {ob.name!r} spans x {lo[0]:.2f}..{hi[0]:.2f}, y {lo[1]:.2f}..{hi[1]:.2f}"
                f" m, beyond the floor {sc.floor.size[0]:g} x {sc.floor.size[1]:g} m",
            )
    for i, st in enumerate(sc.stations):
        if not _inside_floor(sc, st.position):
            fields.add(("stations", i, "position"), f"station {st.name!r} is off the floor")
    for i, mv in enumerate(sc.moving):
        for k, wp in enumerate(mv.waypoints):
            if not _inside_floor(sc, wp):
                fields.add(("moving", i, "waypoints", k), "waypoint is off the floor")
    reach = _Reach(world)
    placed: list[tuple[str, tuple[float, float], float]] = []
    station_names = {s.name for s in sc.stations}
    listed = _listed_robots(fields)
    regions: dict[str, tuple[float, int]] = {}
    for i, robot in enumerate(sc.robots):
        fp: RobotFootprint = catalog.footprints[robot.spec]
        path: KeyPath = ("robots", i)
        start_path: KeyPath = (*path, "start") if i < listed else ("fleet", "start")
        lead = "" if i < listed else f"generated robot {robot.id!r}: "
        start = (robot.start.x, robot.start.y)
        start_ok = _check_place(fields, world, start_path, start, fp, "start", lead)
        for other_id, other_xy, other_r in placed:
            gap = math.dist(start, other_xy) - fp.radius - other_r
            if gap < 0:
                fields.add(start_path, f"{lead}overlaps robot {other_id!r} by {-gap:.2f} m")
        placed.append((robot.id, start, fp.radius))
        start_region = reach.label(fp.radius, start) if start_ok else 0
        if start_ok and start_region == 0:
            fields.add(
                start_path,
                f"{lead}on the planning grid inflated by {fp.radius:g} m the start cell is "
                "blocked (move it a cell further from obstacles)",
            )
        if start_region:
            regions[robot.id] = (fp.radius, start_region)
        key = "goal" if len(robot.tasks) == 1 and _has_goal(fields, i) else "tasks"
        for k, task in enumerate(robot.tasks):
            tpath: KeyPath = (*path, "goal") if key == "goal" else (*path, "tasks", k)
            if isinstance(task, str):
                if task not in station_names:
                    fields.add(tpath, f"no station named {task!r}")
                    continue
                xy = sc.station(task).position
            else:
                xy = task
            if not _check_place(fields, world, tpath, xy, fp, "goal"):
                continue
            if start_region and reach.label(fp.radius, xy) != start_region:
                fields.add(
                    tpath,
                    f"unreachable from the start on the grid inflated by {fp.radius:g} m",
                )

    _check_order_stations(fields, world, reach, regions)


def _listed_robots(fields: Fields) -> int:
    """How many robots the document lists; the world's robots after them are generated."""
    doc = fields.doc.value
    robots = doc.get("robots") if isinstance(doc, dict) else None
    return len(robots) if isinstance(robots, list) else 0


def _has_goal(fields: Fields, index: int) -> bool:
    doc = fields.doc.value
    robots = doc.get("robots") if isinstance(doc, dict) else None
    return (
        isinstance(robots, list)
        and index < len(robots)
        and isinstance(robots[index], dict)
        and "goal" in robots[index]
    )


def _check_order_stations(
    fields: Fields, world: World, reach: _Reach, regions: dict[str, tuple[float, int]]
) -> None:
    """Every station orders draw from must be reachable from every robot's start, as any
    robot may be given any order; one problem per station, naming the first robot."""
    sc = world.scenario
    if sc.orders is None:
        return
    for kind, names in (("pick", sc.orders.pick), ("drop", sc.orders.drop)):
        chosen = names if names is not None else [s.name for s in sc.stations if s.kind == kind]
        path: KeyPath = ("orders", kind) if names is not None else ("orders",)
        for name in chosen:
            xy = sc.station(name).position
            labels = {r: reach.label(r, xy) for r in {radius for radius, _ in regions.values()}}
            away = [rid for rid, (radius, region) in regions.items() if labels[radius] != region]
            if away:
                more = f" and {len(away) - 1} more" if len(away) > 1 else ""
                fields.add(
                    path,
                    f"{kind} station {name!r} is unreachable from the start of robot "
                    f"{away[0]!r}{more} on the planning grid",
                )


def _check_place(
    fields: Fields,
    world: World,
    path: KeyPath,
    xy: tuple[float, float],
    fp: RobotFootprint,
    what: str,
    lead: str = "",
) -> bool:
    """A robot disc at ``xy`` must lie on the floor and touch no static obstacle; ``lead``
    starts each message (it names a generated robot)."""
    sc = world.scenario
    if not _inside_floor(sc, xy, fp.radius):
        fields.add(
            path,
            f"{lead}{what} ({xy[0]:g}, {xy[1]:g}) puts the {fp.radius:g} m robot off the floor "
            f"{sc.floor.size[0]:g} x {sc.floor.size[1]:g} m",
        )
        return False
    hits = world.collision.static_hits(fp.radius, fp.height, xy)
    if hits:
        names = ", ".join(repr(h) for h in hits[:3]) + (" ..." if len(hits) > 3 else "")
        fields.add(path, f"{lead}inside obstacle {names}")
        return False
    return True
