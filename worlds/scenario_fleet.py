"""Reading the fleet sections of a scenario file: what moves, and how an episode runs.

Covers ``planner:``, ``robots:`` with their goals or task queues, ``moving:`` obstacles and
``episode:``; planner and robot spec names are checked against the loader's catalog.
"""

from __future__ import annotations

from collections.abc import Mapping
from functools import partial
from typing import TYPE_CHECKING

from worlds.limits import (
    MAX_CONTROL_RATE_HZ,
    MAX_EPISODE_S,
    MAX_MOVER_SPEED,
    MAX_PHYSICS_DT_S,
    MAX_ROBOTS,
    MIN_CONTROL_RATE_HZ,
    MIN_EPISODE_S,
    MIN_MOVER_SPEED,
    MIN_PHYSICS_DT_S,
    floor_span,
)
from worlds.scenario import (
    LOG_DETAILS,
    ON_DONE,
    EpisodeSettings,
    Floor,
    MovingObstacle,
    PlannerChoice,
    RobotConfig,
)
from worlds.scenario_fields import Fields, parse_entries, unique_names
from worlds.scenario_shapes import parse_point, parse_pose, parse_shape
from worlds.yaml_lines import KeyPath

if TYPE_CHECKING:
    from worlds.scenario_file import Catalog


def parse_planner(f: Fields, top: Mapping[str, object], catalog: Catalog) -> PlannerChoice:
    """The fleet-wide ``planner:`` section; the default planners when absent or wrong."""
    default = PlannerChoice()
    if "planner" not in top:
        return default
    return _planner(f, ("planner",), top["planner"], catalog) or default


def parse_robots(f: Fields, top: Mapping[str, object], catalog: Catalog) -> list[RobotConfig]:
    """The ``robots:`` section; a repeated robot id is a problem."""
    read = partial(_robot, catalog=catalog)
    robots = list(parse_entries(f, top, "robots", read, min_len=1, limit=MAX_ROBOTS).values())
    unique_names(f, {("robots", i, "id"): r.id for i, r in enumerate(robots)}, "robot id")
    return robots


def parse_moving(f: Fields, top: Mapping[str, object], floor: Floor | None) -> list[MovingObstacle]:
    """The ``moving:`` section, shapes no wider than the floor; a repeated name is a problem."""
    read = partial(_moving, span=floor_span(None if floor is None else floor.size))
    moving = list(parse_entries(f, top, "moving", read).values())
    unique_names(f, {("moving", i, "name"): m.name for i, m in enumerate(moving)}, "name")
    return moving


def parse_episode(f: Fields, top: Mapping[str, object]) -> EpisodeSettings:
    """The ``episode:`` section; the default settings when absent or wrong."""
    default = EpisodeSettings()
    if "episode" not in top:
        return default
    return _episode(f, top["episode"]) or default


def _planner(f: Fields, path: KeyPath, value: object, catalog: Catalog) -> PlannerChoice | None:
    """A global and a local planner by name, with their parameters."""
    m = f.mapping(path, value, ("global", "local", "global_params", "local_params"))
    if m is None:
        return None
    default = PlannerChoice()
    g = default.global_planner
    if "global" in m:
        g = f.text((*path, "global"), m["global"], catalog.global_planners)
    loc = default.local_planner
    if "local" in m:
        loc = f.text((*path, "local"), m["local"], catalog.local_planners)
    gp = f.params((*path, "global_params"), m.get("global_params"))
    lp = f.params((*path, "local_params"), m.get("local_params"))
    if g is None or loc is None or gp is None or lp is None:
        return None
    return PlannerChoice(g, loc, gp, lp)


def _robot(f: Fields, path: KeyPath, value: object, catalog: Catalog) -> RobotConfig | None:
    """One robot: id, spec, start, one goal or a task queue, and its own planner if any."""
    keys = ("id", "spec", "start", "goal", "tasks", "planner")
    m = f.mapping(path, value, keys, ("id", "spec", "start"))
    if m is None or any(k not in m for k in ("id", "spec", "start")):
        return None
    rid = f.text((*path, "id"), m["id"])
    spec = f.text((*path, "spec"), m["spec"], sorted(catalog.footprints))
    start = parse_pose(f, (*path, "start"), m["start"])
    if ("goal" in m) == ("tasks" in m):
        f.add(path, "needs exactly one of 'goal' (one place) or 'tasks' (a queue of places)")
        return None
    tasks = _tasks(f, path, m)
    planner = _planner(f, (*path, "planner"), m["planner"], catalog) if "planner" in m else None
    if rid is None or spec is None or start is None or tasks is None:
        return None
    if "planner" in m and planner is None:
        return None
    return RobotConfig(rid, spec, start, tasks, planner)


def _tasks(
    f: Fields, path: KeyPath, m: dict[str, object]
) -> tuple[str | tuple[float, float], ...] | None:
    """A robot's places to visit: its ``goal`` alone, or every entry of its ``tasks``."""
    if "goal" in m:
        t = _task(f, (*path, "goal"), m["goal"])
        return None if t is None else (t,)
    items = f.sequence((*path, "tasks"), m["tasks"], min_len=1)
    tasks = [_task(f, (*path, "tasks", i), item) for i, item in enumerate(items or [])]
    if items is None or any(t is None for t in tasks):
        return None
    return tuple(t for t in tasks if t is not None)


def _task(f: Fields, path: KeyPath, value: object) -> str | tuple[float, float] | None:
    """A place to go: a station by name, or an ``[x, y]`` point."""
    if isinstance(value, str):
        return f.text(path, value)
    return parse_point(f, path, value)


def _moving(f: Fields, path: KeyPath, value: object, span: float) -> MovingObstacle | None:
    """One moving obstacle: a box or cylinder going through its waypoints at a speed."""
    keys = ("name", "kind", "box", "cylinder", "polygon", "mesh", "waypoints", "speed", "mode")
    m = f.mapping(path, value, keys, ("name", "waypoints", "speed"))
    if m is None or any(k not in m for k in ("name", "waypoints", "speed")):
        return None
    name = f.text((*path, "name"), m["name"])
    kind = f.text((*path, "kind"), m["kind"]) if "kind" in m else "person"
    shape = parse_shape(f, path, m, ("box", "cylinder"), span)
    items = f.sequence((*path, "waypoints"), m["waypoints"], min_len=2)
    pts = [parse_point(f, (*path, "waypoints", i), p) for i, p in enumerate(items or [])]
    speed = f.number((*path, "speed"), m["speed"], MIN_MOVER_SPEED, MAX_MOVER_SPEED)
    mode = f.text((*path, "mode"), m["mode"], ("loop", "once")) if "mode" in m else "loop"
    if (
        name is None
        or kind is None
        or shape is None
        or items is None
        or any(p is None for p in pts)
        or speed is None
        or mode is None
    ):
        return None
    waypoints = tuple(p for p in pts if p is not None)
    if all(w == waypoints[0] for w in waypoints):
        f.add((*path, "waypoints"), "all waypoints are the same point")
        return None
    return MovingObstacle(name, shape, waypoints, speed, mode, kind)  # type: ignore[arg-type]


def _episode(f: Fields, value: object) -> EpisodeSettings | None:
    """Physics step, control rate, time limit, what robots do at their last task, and
    whether the safety layer stands between the planners and the wheels."""
    p: KeyPath = ("episode",)
    m = f.mapping(p, value, ("physics_dt", "control_rate", "max_time", "on_done", "safety", "log"))
    if m is None:
        return None
    d = EpisodeSettings()
    dt = f.number(
        (*p, "physics_dt"), m.get("physics_dt", d.physics_dt), MIN_PHYSICS_DT_S, MAX_PHYSICS_DT_S
    )
    rate = f.number(
        (*p, "control_rate"),
        m.get("control_rate", d.control_rate),
        MIN_CONTROL_RATE_HZ,
        MAX_CONTROL_RATE_HZ,
    )
    tmax = f.number((*p, "max_time"), m.get("max_time", d.max_time), MIN_EPISODE_S, MAX_EPISODE_S)
    on_done = f.text((*p, "on_done"), m.get("on_done", d.on_done), ON_DONE)
    safety = f.boolean((*p, "safety"), m.get("safety", d.safety))
    log = f.text((*p, "log"), m.get("log", d.log), LOG_DETAILS)
    if dt is None or rate is None or tmax is None or on_done is None or safety is None:
        return None
    if log is None:
        return None
    if rate * dt > 1.0 + 1e-9:
        f.add((*p, "control_rate"), f"{rate:g} Hz is faster than the physics step {dt:g} s")
        return None
    return EpisodeSettings(dt, rate, tmax, on_done, safety, log)  # type: ignore[arg-type]
