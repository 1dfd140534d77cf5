"""Reading scenario files: YAML to a :class:`Scenario`, every problem reported at once.

Parsing checks keys, types and ranges section by section (:mod:`worlds.scenario_fields`);
:mod:`worlds.scenario_checks` then checks the geometry (robots in obstacles, reachability)
on the built world. Either stage's problems come back together as one ScenarioError.
"""

from __future__ import annotations

import math
from collections.abc import Collection, Mapping
from dataclasses import dataclass
from pathlib import Path

from worlds.errors import MapError
from worlds.grid_import import grid_obstacles
from worlds.mapfiles import load_map
from worlds.scenario import (
    STATION_KINDS,
    BoxShape,
    CylinderShape,
    EpisodeSettings,
    Floor,
    MeshShape,
    MovingObstacle,
    PlannerChoice,
    PolygonShape,
    Pose2D,
    RobotConfig,
    RobotFootprint,
    Scenario,
    ShelfSize,
    StaticObstacle,
    Station,
    WallSpec,
    WarehouseSpec,
    yaw_from_degrees,
)
from worlds.scenario_fields import Fields, Problem, ScenarioError, unique_names
from worlds.shapes import ShapeError, polygon_ring
from worlds.warehouse import generate_warehouse, warehouse_extent
from worlds.yaml_lines import KeyPath, YamlDocument, YamlSyntaxError, parse_yaml

TOP_KEYS = (
    "name", "seed", "floor", "warehouse", "grid_map", "obstacles", "stations", "robots",
    "moving", "episode", "planner",
)  # fmt: skip
SHAPE_KEYS = ("box", "cylinder", "polygon", "mesh")
#: Limits that keep a typo from asking for a grid or a fleet that cannot fit in memory.
MAX_GRID_CELLS = 40_000_000
MAX_OBSTACLES = 20_000
MAX_ROBOTS = 2_000
MAX_FLOOR_M = 10_000.0


@dataclass(frozen=True)
class Catalog:
    """What the loader must know from the layers above: robot footprints, planner names.

    A ``None`` planner collection skips that check.
    """

    footprints: Mapping[str, RobotFootprint]
    global_planners: Collection[str] | None = None
    local_planners: Collection[str] | None = None


def read_document(path: Path) -> tuple[str, YamlDocument]:
    """Read and parse a scenario file; unreadable or malformed YAML is a ScenarioError."""
    label = str(path)
    fields = Fields(label, YamlDocument(None, {}), path.parent)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        fields.add((), "no such scenario file")
        raise ScenarioError(fields.problems) from None
    except IsADirectoryError:
        fields.add((), "is a directory, not a scenario file")
        raise ScenarioError(fields.problems) from None
    except UnicodeDecodeError:
        fields.add((), "not a text file (not UTF-8)")
        raise ScenarioError(fields.problems) from None
    except OSError as exc:
        fields.add((), f"cannot read ({exc.strerror})")
        raise ScenarioError(fields.problems) from None
    try:
        return label, parse_yaml(text)
    except YamlSyntaxError as exc:
        fields.problems.append(Problem(label, exc.line, (), f"invalid YAML: {exc}"))
        raise ScenarioError(fields.problems) from None


def parse_scenario(path: Path, catalog: Catalog) -> tuple[Scenario | None, Fields]:
    """Parse a scenario file into the model, collecting every schema problem."""
    label, doc = read_document(path)
    f = Fields(label, doc, path.parent)
    top = f.mapping((), doc.value, TOP_KEYS, ("name", "seed", "floor", "robots"))
    if top is None:
        return None, f
    name = f.text(("name",), top.get("name")) if "name" in top else None
    seed = f.integer(("seed",), top.get("seed"), 0, 2**63 - 1) if "seed" in top else None
    floor = _floor(f, top.get("floor")) if "floor" in top else None
    obstacles: list[StaticObstacle] = []
    stations: list[Station] = []
    names: dict[KeyPath, str] = {}
    if "warehouse" in top and floor is not None:
        _warehouse(f, top["warehouse"], floor, seed or 0, obstacles, stations)
    if "grid_map" in top:
        _grid_map(f, top["grid_map"], obstacles)
    if "obstacles" in top:
        items = f.sequence(("obstacles",), top["obstacles"]) or []
        for i, item in enumerate(items):
            ob = _obstacle(f, ("obstacles", i), item)
            if ob is not None:
                obstacles.append(ob)
                names[("obstacles", i, "name")] = ob.name
    if len(obstacles) > MAX_OBSTACLES:
        f.add(("obstacles",), f"{len(obstacles)} obstacles; at most {MAX_OBSTACLES} are supported")
    unique_names(f, names, "obstacle")
    if "stations" in top:
        items = f.sequence(("stations",), top["stations"]) or []
        for i, item in enumerate(items):
            st = _station(f, ("stations", i), item)
            if st is not None:
                stations.append(st)
    unique_names(f, {(("stations", i, "name")): s.name for i, s in enumerate(stations)}, "station")
    planner = PlannerChoice()
    if "planner" in top:
        planner = _planner(f, ("planner",), top["planner"], catalog) or planner
    robots: list[RobotConfig] = []
    if "robots" in top:
        items = f.sequence(("robots",), top["robots"], min_len=1) or []
        if len(items) > MAX_ROBOTS:
            f.add(("robots",), f"{len(items)} robots; at most {MAX_ROBOTS} are supported")
            items = []
        for i, item in enumerate(items):
            rb = _robot(f, ("robots", i), item, catalog)
            if rb is not None:
                robots.append(rb)
        unique_names(f, {("robots", i, "id"): r.id for i, r in enumerate(robots)}, "robot id")
    moving: list[MovingObstacle] = []
    if "moving" in top:
        items = f.sequence(("moving",), top["moving"]) or []
        for i, item in enumerate(items):
            mv = _moving(f, ("moving", i), item)
            if mv is not None:
                moving.append(mv)
        unique_names(f, {("moving", i, "name"): m.name for i, m in enumerate(moving)}, "name")
    episode = EpisodeSettings()
    if "episode" in top:
        episode = _episode(f, top["episode"]) or episode
    if f.problems or name is None or seed is None or floor is None:
        return None, f
    scenario = Scenario(
        name=name,
        seed=seed,
        floor=floor,
        obstacles=tuple(obstacles),
        stations=tuple(stations),
        robots=tuple(robots),
        moving=tuple(moving),
        episode=episode,
        planner=planner,
        source=path,
    )
    return scenario, f


def _floor(f: Fields, value: object) -> Floor | None:
    m = f.mapping(("floor",), value, ("size", "resolution"), ("size",))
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


def _point(f: Fields, path: KeyPath, value: object) -> tuple[float, float] | None:
    v = f.vector(path, value, (2,))
    return None if v is None else (v[0], v[1])


def _pose(f: Fields, path: KeyPath, value: object) -> Pose2D | None:
    v = f.vector(path, value, (2, 3))
    if v is None:
        return None
    return Pose2D(v[0], v[1], yaw_from_degrees(v[2]) if len(v) == 3 else 0.0)


def _shape(
    f: Fields, path: KeyPath, m: dict[str, object], allowed: Collection[str]
) -> BoxShape | CylinderShape | PolygonShape | MeshShape | None:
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
        c = f.mapping(sp, value, ("radius", "height"), ("radius", "height"))
        if c is None or "radius" not in c or "height" not in c:
            return None
        r = f.number((*sp, "radius"), c["radius"], 0.0, 1000.0, low_open=True)
        h = f.number((*sp, "height"), c["height"], 0.0, 1000.0, low_open=True)
        return None if r is None or h is None else CylinderShape(r, h)
    if kind == "polygon":
        return _polygon(f, sp, value)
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
    c = f.mapping(sp, value, ("points", "height"), ("points", "height"))
    if c is None or "points" not in c or "height" not in c:
        return None
    items = f.sequence((*sp, "points"), c["points"], min_len=3)
    h = f.number((*sp, "height"), c["height"], 0.0, 1000.0, low_open=True)
    if items is None or h is None:
        return None
    pts = [_point(f, (*sp, "points", i), p) for i, p in enumerate(items)]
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
    m = f.mapping(path, value, ("name", "kind", "pose", *SHAPE_KEYS), ("name",))
    if m is None:
        return None
    name = f.text((*path, "name"), m["name"]) if "name" in m else None
    kind = f.text((*path, "kind"), m["kind"]) if "kind" in m else "obstacle"
    pose = _pose(f, (*path, "pose"), m["pose"]) if "pose" in m else Pose2D(0.0, 0.0)
    shape = _shape(f, path, m, SHAPE_KEYS)
    if name is None or kind is None or pose is None or shape is None:
        return None
    return StaticObstacle(name, shape, pose, kind)


def _station(f: Fields, path: KeyPath, value: object) -> Station | None:
    m = f.mapping(path, value, ("name", "kind", "position"), ("name", "kind", "position"))
    if m is None or any(k not in m for k in ("name", "kind", "position")):
        return None
    name = f.text((*path, "name"), m["name"])
    kind = f.text((*path, "kind"), m["kind"], STATION_KINDS)
    pos = _point(f, (*path, "position"), m["position"])
    if name is None or kind is None or pos is None:
        return None
    return Station(name, kind, pos)  # type: ignore[arg-type]


def _warehouse(
    f: Fields,
    value: object,
    floor: Floor,
    seed: int,
    obstacles: list[StaticObstacle],
    stations: list[Station],
) -> None:
    keys = (
        "blocks", "rows_per_block", "shelves_per_row", "shelf", "aisle", "cross_aisle",
        "origin", "walls", "stations", "seed",
    )  # fmt: skip
    p: KeyPath = ("warehouse",)
    m = f.mapping(p, value, keys)
    if m is None:
        return
    before = len(f.problems)
    spec = WarehouseSpec()
    kw: dict[str, object] = {}
    if "blocks" in m:
        items = f.sequence((*p, "blocks"), m["blocks"])
        if items is not None and len(items) != 2:
            f.add((*p, "blocks"), f"expected [columns, rows], got {len(items)} numbers")
        elif items is not None:
            b = [f.integer((*p, "blocks", i), v, 1, 100) for i, v in enumerate(items)]
            if None not in b:
                kw["blocks"] = (b[0], b[1])
    for key, hi in (("rows_per_block", 100), ("shelves_per_row", 200)):
        if key in m:
            kw[key] = f.integer((*p, key), m[key], 1, hi)
    for key in ("aisle", "cross_aisle"):
        if key in m:
            kw[key] = f.number((*p, key), m[key], 0.0, 100.0, low_open=True)
    if "origin" in m:
        kw["origin"] = _point(f, (*p, "origin"), m["origin"])
    if "seed" in m:
        kw["seed"] = f.integer((*p, "seed"), m["seed"], 0, 2**63 - 1)
    if "shelf" in m:
        s = f.mapping((*p, "shelf"), m["shelf"], ("length", "depth", "height"))
        if s is not None:
            dims = {
                k: f.number((*p, "shelf", k), s[k], 0.0, 100.0, low_open=True)
                for k in ("length", "depth", "height")
                if k in s
            }
            kw["shelf"] = ShelfSize(**dims) if None not in dims.values() else None
    if "walls" in m:
        w = m["walls"]
        if w is False:
            kw["walls"] = None
        elif w is True:
            kw["walls"] = WallSpec()
        else:
            wm = f.mapping((*p, "walls"), w, ("thickness", "height"))
            if wm is not None:
                dims = {
                    k: f.number((*p, "walls", k), wm[k], 0.0, 100.0, low_open=True)
                    for k in ("thickness", "height")
                    if k in wm
                }
                kw["walls"] = WallSpec(**dims) if None not in dims.values() else None
    if "stations" in m:
        sm = f.mapping((*p, "stations"), m["stations"], STATION_KINDS)
        if sm is not None:
            counts = {k: f.integer((*p, "stations", k), v, 0, 1000) for k, v in sm.items()}
            kw["stations"] = {k: v for k, v in counts.items() if v is not None}
    if len(f.problems) > before or any(v is None for k, v in kw.items() if k != "walls"):
        return
    spec = WarehouseSpec(**kw)  # type: ignore[arg-type]
    extent = warehouse_extent(spec)
    if extent[0] > floor.size[0] or extent[1] > floor.size[1]:
        f.add(
            p,
            f"the layout reaches ({extent[0]:.2f}, {extent[1]:.2f}) m, beyond the floor "
            f"{floor.size[0]:g} x {floor.size[1]:g} m",
        )
        return
    try:
        obs, sts = generate_warehouse(spec, floor, spec.seed if spec.seed is not None else seed)
    except ValueError as exc:
        f.add(p, str(exc))
        return
    obstacles.extend(obs)
    stations.extend(sts)


def _grid_map(f: Fields, value: object, obstacles: list[StaticObstacle]) -> None:
    p: KeyPath = ("grid_map",)
    m = f.mapping(p, value, ("file", "resolution", "height"), ("file",))
    if m is None or "file" not in m:
        return
    file = f.file_path((*p, "file"), m["file"])
    res = f.number((*p, "resolution"), m.get("resolution", 1.0), 0.005, 100.0)
    height = f.number((*p, "height"), m.get("height", 1.0), 0.0, 100.0, low_open=True)
    if file is None or res is None or height is None:
        return
    try:
        grid = load_map(file, res)
    except MapError as exc:
        f.add((*p, "file"), str(exc))
        return
    obstacles.extend(grid_obstacles(grid, height))


def _planner(f: Fields, path: KeyPath, value: object, catalog: Catalog) -> PlannerChoice | None:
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
    keys = ("id", "spec", "start", "goal", "tasks", "planner")
    m = f.mapping(path, value, keys, ("id", "spec", "start"))
    if m is None or any(k not in m for k in ("id", "spec", "start")):
        return None
    rid = f.text((*path, "id"), m["id"])
    spec = f.text((*path, "spec"), m["spec"], sorted(catalog.footprints))
    start = _pose(f, (*path, "start"), m["start"])
    tasks: list[str | tuple[float, float]] = []
    if ("goal" in m) == ("tasks" in m):
        f.add(path, "needs exactly one of 'goal' (one place) or 'tasks' (a queue of places)")
        return None
    ok = True
    if "goal" in m:
        t = _task(f, (*path, "goal"), m["goal"])
        ok = t is not None
        if t is not None:
            tasks.append(t)
    else:
        items = f.sequence((*path, "tasks"), m["tasks"], min_len=1)
        ok = items is not None
        for i, item in enumerate(items or []):
            t = _task(f, (*path, "tasks", i), item)
            ok = ok and t is not None
            if t is not None:
                tasks.append(t)
    planner = None
    if "planner" in m:
        planner = _planner(f, (*path, "planner"), m["planner"], catalog)
        ok = ok and planner is not None
    if rid is None or spec is None or start is None or not ok:
        return None
    return RobotConfig(rid, spec, start, tuple(tasks), planner)


def _task(f: Fields, path: KeyPath, value: object) -> str | tuple[float, float] | None:
    if isinstance(value, str):
        return f.text(path, value)
    return _point(f, path, value)


def _moving(f: Fields, path: KeyPath, value: object) -> MovingObstacle | None:
    keys = ("name", "kind", "box", "cylinder", "polygon", "mesh", "waypoints", "speed", "mode")
    m = f.mapping(path, value, keys, ("name", "waypoints", "speed"))
    if m is None or any(k not in m for k in ("name", "waypoints", "speed")):
        return None
    name = f.text((*path, "name"), m["name"])
    kind = f.text((*path, "kind"), m["kind"]) if "kind" in m else "person"
    shape = _shape(f, path, m, ("box", "cylinder"))
    items = f.sequence((*path, "waypoints"), m["waypoints"], min_len=2)
    pts = [_point(f, (*path, "waypoints", i), p) for i, p in enumerate(items or [])]
    speed = f.number((*path, "speed"), m["speed"], 0.0, 20.0, low_open=True)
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
    p: KeyPath = ("episode",)
    m = f.mapping(p, value, ("physics_dt", "control_rate", "max_time", "on_done"))
    if m is None:
        return None
    d = EpisodeSettings()
    dt = f.number((*p, "physics_dt"), m.get("physics_dt", d.physics_dt), 1e-5, 0.1, True)
    rate = f.number((*p, "control_rate"), m.get("control_rate", d.control_rate), 0.0, 1000.0, True)
    tmax = f.number((*p, "max_time"), m.get("max_time", d.max_time), 0.0, 86_400.0, True)
    on_done = f.text((*p, "on_done"), m.get("on_done", d.on_done), ("stay", "leave"))
    if dt is None or rate is None or tmax is None or on_done is None:
        return None
    if rate * dt > 1.0 + 1e-9:
        f.add((*p, "control_rate"), f"{rate:g} Hz is faster than the physics step {dt:g} s")
        return None
    return EpisodeSettings(dt, rate, tmax, on_done)  # type: ignore[arg-type]
