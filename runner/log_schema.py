"""The one definition of an Aisle episode log: topics, schemas, metadata and message builders.

Every message is JSON. Foxglove's topics carry Foxglove's well-known schema names with the
subset of Foxglove's JSON Schema that Aisle writes (schema encoding ``jsonschema``), so a log
opens in Foxglove's 3D panel as it is; Aisle's own topics (``aisle.*``) hold what analysis
needs. The recorder registers channels from :func:`topic_spec`, the reader checks against it,
and the runner builds every message with the functions below instead of writing dicts.

Times are simulation time in integer nanoseconds; a message's ``timestamp`` equals its log
time. Lengths are metres, angles radians, speeds m/s and rad/s. JSON has no infinity or NaN:
Foxglove fields must be finite (a ValueError says which is not), Aisle's numeric fields write
``null`` for a value that is not finite (an infinite clearance with nothing around), and a
laser beam that hits nothing is written as range 0 with intensity 0 (:func:`scan_ranges`
turns those back into ``inf``).
"""

from __future__ import annotations

import json
import math
import platform
import re
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import asdict, dataclass
from importlib import metadata as importlib_metadata
from typing import Any

import numpy as np
import orjson
import trimesh

from planners.episode_metrics import OUTCOMES, FleetMetrics, RobotMetrics
from planners.outcomes import WARNING_EVENTS, EventKind
from runner.json_schemas import (
    LOG_LEVELS,
    array_schema,
    foxglove_schemas,
    maybe_number,
    numbers,
    object_schema,
    strings,
    time_schema,
    typed,
)
from worlds.errors import AisleError
from worlds.scenario import (
    BoxShape,
    CylinderShape,
    MovingObstacle,
    PlannerChoice,
    StaticObstacle,
)
from worlds.shapes import obstacle_mesh

SCHEMA_VERSION = "2"
"""Version of this log layout, stored in the ``aisle`` metadata record; readers check it."""

WORLD_FRAME = "world"
METADATA_NAME = "aisle"
SCENARIO_ATTACHMENT = "scenario.yaml"
SCENARIO_MEDIA_TYPE = "application/yaml"
PROFILE = ""
"""MCAP header profile: none of the well-known ones, as Aisle's messages are plain JSON."""

Message = dict[str, Any]


class LogError(AisleError):
    """A log that cannot be written or read; the message names the file."""


# --------------------------------------------------------------------------- topics

TF = "/tf"
SCENE = "/scene"
EVENTS_LOG = "/events/log"
STATE = "/aisle/state"
EVENTS = "/aisle/events"
TIMING = "/aisle/timing"
SUMMARY = "/aisle/summary"
ROBOT_POSE = "/robots/{robot}/pose"
ROBOT_PATH = "/robots/{robot}/path"
ROBOT_SCAN = "/robots/{robot}/scan"

#: The runner's own event kinds, then every kind the local planners report.
EVENT_KINDS: tuple[str, ...] = tuple(EventKind)
TIMING_KINDS: tuple[str, ...] = ("global", "local")


def _aisle_schemas() -> dict[str, dict[str, Any]]:
    """Aisle's own message schemas, by schema name."""
    scalar = {"type": ["number", "integer", "string", "boolean", "null"]}
    outcome = {
        "title": "aisle.RobotMetrics",
        "description": "One robot's metrics as the runner measured them live "
        "(planners.episode_metrics.RobotMetrics; null for a non-finite number)",
        "type": "object",
        "properties": {
            "robot": typed("string", "Robot id"),
            "outcome": typed("string", "One of " + ", ".join(OUTCOMES), enum=list(OUTCOMES)),
            "task_times_s": numbers("Sim time each task was done, s"),
        },
        "required": ["robot", "outcome"],
        "additionalProperties": {"anyOf": [scalar, {"type": "array"}]},
    }
    return {
        "aisle.FleetState": object_schema(
            "aisle.FleetState",
            "The fleet at one control tick: parallel lists in the order of `robots`",
            {
                "timestamp": time_schema("Simulation time of the tick"),
                "robots": strings("Robot ids; every per-robot list follows this order"),
                "x": numbers("Actual x, m"),
                "y": numbers("Actual y, m"),
                "yaw": numbers("Actual heading, rad"),
                "v": numbers("Actual forward speed, m/s"),
                "omega": numbers("Actual yaw rate, rad/s"),
                "cmd_v": numbers("Planner's commanded speed, m/s"),
                "cmd_omega": numbers("Planner's commanded yaw rate, rad/s"),
                "mode": strings("Planner mode, e.g. apf, annealing, virtual_target, done"),
                "force_x": numbers("Potential-field force, x"),
                "force_y": numbers("Potential-field force, y"),
                "clearance": numbers("Distance to the nearest obstacle or robot, m"),
                "obstacles": strings("Moving obstacle names; the lists below follow them"),
                "obstacle_x": numbers("Moving obstacle x, m"),
                "obstacle_y": numbers("Moving obstacle y, m"),
                "obstacle_yaw": numbers("Moving obstacle heading, rad"),
            },
        ),
        "aisle.Event": object_schema(
            "aisle.Event",
            "Something that happened to a robot or the fleet",
            {
                "timestamp": time_schema("Simulation time of the event"),
                "kind": typed("string", "Event kind", enum=list(EVENT_KINDS)),
                "robot": typed("string", "Robot id, empty for fleet events"),
                "time": typed("number", "Simulation time, s"),
                "x": maybe_number("Where, m (null for fleet events)"),
                "y": maybe_number("Where, m (null for fleet events)"),
                "detail": {"type": "object", "description": "Kind-specific details"},
            },
        ),
        "aisle.Timing": object_schema(
            "aisle.Timing",
            "Wall-clock times of the planning calls of one tick, one per listed robot (the "
            "only wall-clock values in a log)",
            {
                "timestamp": time_schema("Simulation time of the calls"),
                "kind": typed("string", "Planner layer", enum=list(TIMING_KINDS)),
                "robots": strings("Robot id of each call"),
                "seconds": numbers("Wall-clock seconds each call spent planning"),
            },
        ),
        "aisle.Summary": object_schema(
            "aisle.Summary",
            "The final summary of an episode",
            {
                "timestamp": time_schema("Simulation time at the end of the episode"),
                "interrupted": typed("boolean", "Whether the run stopped before its end"),
                "robots": array_schema(outcome, "One outcome per robot"),
                "fleet": {
                    "type": "object",
                    "additionalProperties": scalar,
                    "description": "Fleet-wide figures, e.g. makespan and success rate",
                },
            },
        ),
    }


@dataclass(frozen=True)
class TopicSpec:
    """One channel layout: a topic (``{robot}`` stands for a robot id) and its schema."""

    topic: str
    schema_name: str
    schema_data: bytes
    message_encoding: str = "json"
    schema_encoding: str = "jsonschema"


def _specs() -> dict[str, TopicSpec]:
    """Every topic of an Aisle log, keyed by its topic or topic pattern."""
    schemas = {**foxglove_schemas(), **_aisle_schemas()}
    layout = {
        TF: "foxglove.FrameTransforms",
        SCENE: "foxglove.SceneUpdate",
        EVENTS_LOG: "foxglove.Log",
        ROBOT_POSE: "foxglove.PoseInFrame",
        ROBOT_PATH: "foxglove.PosesInFrame",
        ROBOT_SCAN: "foxglove.LaserScan",
        STATE: "aisle.FleetState",
        EVENTS: "aisle.Event",
        TIMING: "aisle.Timing",
        SUMMARY: "aisle.Summary",
    }
    return {
        topic: TopicSpec(topic, name, json.dumps(schemas[name], separators=(",", ":")).encode())
        for topic, name in layout.items()
    }


TOPICS: dict[str, TopicSpec] = _specs()
_ROBOT_TOPIC = re.compile(r"/robots/([^/]+)/(pose|path|scan)")


def topic_spec(topic: str) -> TopicSpec:
    """The layout of a concrete topic such as ``/tf`` or ``/robots/r1/scan``."""
    spec = TOPICS.get(topic)
    if spec is not None and "{" not in topic:
        return spec
    match = _ROBOT_TOPIC.fullmatch(topic)
    if match is None:
        raise ValueError(f"unknown log topic {topic!r}")
    return TOPICS["/robots/{robot}/" + match.group(2)]


def _robot_topic(pattern: str, robot_id: str) -> str:
    """A per-robot topic; ids may not be empty or hold '/'."""
    if not robot_id or "/" in robot_id:
        raise ValueError(f"robot id {robot_id!r} cannot name a topic")
    return pattern.format(robot=robot_id)


def pose_topic(robot_id: str) -> str:
    """``/robots/<id>/pose``."""
    return _robot_topic(ROBOT_POSE, robot_id)


def path_topic(robot_id: str) -> str:
    """``/robots/<id>/path``."""
    return _robot_topic(ROBOT_PATH, robot_id)


def scan_topic(robot_id: str) -> str:
    """``/robots/<id>/scan``."""
    return _robot_topic(ROBOT_SCAN, robot_id)


# --------------------------------------------------------------------------- encoding


def encode(message: Mapping[str, Any]) -> bytes:
    """Compact UTF-8 JSON; the same message always gives the same bytes.

    orjson, as measured in bench/log_writers.py: 13 us for a 50-transform /tf where stdlib json
    takes 210 us. It writes a NaN or inf that got past the builders as null.
    """
    return orjson.dumps(message, option=orjson.OPT_SERIALIZE_NUMPY)


def decode(data: bytes) -> Message:
    """A message dict from its JSON bytes."""
    return orjson.loads(data)


# --------------------------------------------------------------------------- metadata


def package_versions() -> dict[str, str]:
    """Versions of Python and the packages that shape a run's numbers."""
    versions = {"python": platform.python_version()}
    for name in ("aisle-testbed", "numpy", "scipy", "numba", "pybullet", "python-fcl", "mcap"):
        try:
            versions[name] = importlib_metadata.version(name)
        except importlib_metadata.PackageNotFoundError:
            versions[name] = "missing"
    return versions


def run_metadata(
    seed: int,
    scenario: str,
    planners: Mapping[str, PlannerChoice],
    versions: Mapping[str, str] | None = None,
) -> dict[str, str]:
    """The ``aisle`` metadata record: schema version, seed, scenario, planners per robot."""
    chosen = {
        robot: {
            "global": p.global_planner,
            "local": p.local_planner,
            "global_params": p.global_params,
            "local_params": p.local_params,
        }
        for robot, p in planners.items()
    }
    return {
        "schema_version": SCHEMA_VERSION,
        "seed": str(int(seed)),
        "scenario": scenario,
        "planners": json.dumps(_plain(chosen), sort_keys=True),
        "versions": json.dumps(dict(versions or package_versions()), sort_keys=True),
    }


# --------------------------------------------------------------------------- value helpers


def stamp(t_ns: int) -> dict[str, int]:
    """Foxglove's time from integer nanoseconds of simulation time."""
    if isinstance(t_ns, bool) or not isinstance(t_ns, int | np.integer) or t_ns < 0:
        raise ValueError(f"times are non-negative integer nanoseconds, got {t_ns!r}")
    sec, nsec = divmod(int(t_ns), 1_000_000_000)
    return {"sec": sec, "nsec": nsec}


def _finite(value: float, name: str) -> float:
    """A finite float, or a ValueError naming the field: Foxglove's JSON has no inf or NaN."""
    out = float(value)
    if not math.isfinite(out):
        raise ValueError(f"{name} must be finite, got {value!r}")
    return out


def _vec(x: float, y: float, z: float = 0.0) -> dict[str, float]:
    """A Vector3 or Point3 dict."""
    return {"x": _finite(x, "x"), "y": _finite(y, "y"), "z": _finite(z, "z")}


def yaw_quaternion(yaw: float) -> dict[str, float]:
    """The quaternion of a turn by ``yaw`` about +z."""
    half = 0.5 * _finite(yaw, "yaw")
    return {"x": 0.0, "y": 0.0, "z": math.sin(half), "w": math.cos(half)}


def _pose_dict(x: float, y: float, yaw: float = 0.0, z: float = 0.0) -> Message:
    """A Foxglove Pose on the floor plane."""
    return {"position": _vec(x, y, z), "orientation": yaw_quaternion(yaw)}


def _floats(values: Iterable[float] | np.ndarray, n: int, name: str) -> list[float | None]:
    """``n`` numbers as Python floats, with None where a value is not finite."""
    arr = np.asarray(values, dtype=float).reshape(-1)
    if arr.shape != (n,):
        raise ValueError(f"{name} has {arr.size} values, expected {n}")
    out: list[float | None] = arr.tolist()
    if not np.isfinite(arr).all():
        out = [v if math.isfinite(v) else None for v in out]  # type: ignore[arg-type]
    return out


def _maybe_float(value: float | None) -> float | None:
    """A float, or None when not finite or not given."""
    if value is None:
        return None
    out = float(value)
    return out if math.isfinite(out) else None


def _plain(value: Any) -> Any:
    """Plain JSON values from numpy scalars, arrays, tuples; non-finite floats become None."""
    if isinstance(value, Mapping):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, np.ndarray):
        return _plain(value.tolist())
    if isinstance(value, list | tuple):
        return [_plain(v) for v in value]
    if isinstance(value, np.generic):
        return _plain(value.item())
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if value is None or isinstance(value, bool | int | str):
        return value
    raise ValueError(f"cannot log a value of type {type(value).__name__}: {value!r}")


# --------------------------------------------------------------------------- Foxglove builders


def frame_transforms(
    t_ns: int, frames: Mapping[str, Sequence[float]], parent: str = WORLD_FRAME
) -> Message:
    """One FrameTransforms: ``parent`` to each child frame at its (x, y, yaw)."""
    ts = stamp(t_ns)
    poses = np.asarray(list(frames.values()), dtype=float).reshape(len(frames), 3)
    if not np.isfinite(poses).all():
        raise ValueError(f"frame poses must be finite, got {poses[~np.isfinite(poses).all(1)]}")
    return {
        "transforms": [
            {
                "timestamp": ts,
                "parent_frame_id": parent,
                "child_frame_id": child,
                "translation": {"x": x, "y": y, "z": 0.0},
                "rotation": {
                    "x": 0.0,
                    "y": 0.0,
                    "z": math.sin(0.5 * yaw),
                    "w": math.cos(0.5 * yaw),
                },
            }
            for child, (x, y, yaw) in zip(frames, poses.tolist(), strict=True)
        ]
    }


def pose_in_frame(
    t_ns: int, x: float, y: float, yaw: float, frame_id: str = WORLD_FRAME
) -> Message:
    """A PoseInFrame on the floor plane."""
    return {"timestamp": stamp(t_ns), "frame_id": frame_id, "pose": _pose_dict(x, y, yaw)}


def poses_in_frame(
    t_ns: int, points: np.ndarray | Sequence[Sequence[float]], frame_id: str = WORLD_FRAME
) -> Message:
    """A PosesInFrame from (N, 2) waypoints, headed along the path, or (N, 3) x, y, yaw."""
    pts = np.asarray(points, dtype=float)
    if pts.size == 0:
        pts = pts.reshape(0, 3)
    if pts.ndim == 2 and pts.shape[1] == 2:
        step = np.diff(pts, axis=0)
        heading = np.arctan2(step[:, 1], step[:, 0]) if len(step) else np.zeros(0)
        yaw = np.append(heading, heading[-1] if len(heading) else 0.0)
        pts = np.column_stack([pts, yaw])
    if pts.ndim != 2 or pts.shape[1] != 3:
        raise ValueError(f"path points must be (N, 2) or (N, 3), got {pts.shape}")
    poses = [_pose_dict(x, y, yaw) for x, y, yaw in pts.tolist()]
    return {"timestamp": stamp(t_ns), "frame_id": frame_id, "poses": poses}


def laser_scan(
    t_ns: int,
    frame_id: str,
    ranges: np.ndarray | Sequence[float],
    start_angle: float = 0.0,
    end_angle: float | None = None,
) -> Message:
    """A LaserScan in ``frame_id``; beams are evenly spaced, by default over a full turn.

    A beam that hits nothing (inf or NaN) is written as range 0 with intensity 0; every hit
    has intensity 1.
    """
    r = np.asarray(ranges, dtype=float).reshape(-1)
    hit = np.isfinite(r)
    if end_angle is None:
        end_angle = start_angle + 2.0 * math.pi * (len(r) - 1) / max(len(r), 1)
    return {
        "timestamp": stamp(t_ns),
        "frame_id": frame_id,
        "pose": _pose_dict(0.0, 0.0),
        "start_angle": _finite(start_angle, "start_angle"),
        "end_angle": _finite(end_angle, "end_angle"),
        "ranges": np.where(hit, r, 0.0).tolist(),
        "intensities": hit.astype(float).tolist(),
    }


def scan_ranges(message: Mapping[str, Any]) -> np.ndarray:
    """A LaserScan message's ranges with ``inf`` for beams that hit nothing."""
    r = np.asarray(message["ranges"], dtype=float)
    hits = np.asarray(message["intensities"], dtype=float)
    return np.where(hits > 0, r, np.inf)


def log_entry(t_ns: int, text: str, level: str = "info", name: str = "aisle") -> Message:
    """A foxglove.Log line for people reading the log."""
    if level not in LOG_LEVELS:
        raise ValueError(f"log level {level!r} is not one of {', '.join(LOG_LEVELS)}")
    return {
        "timestamp": stamp(t_ns),
        "level": LOG_LEVELS[level],
        "message": text,
        "name": name,
        "file": "",
        "line": 0,
    }


# --------------------------------------------------------------------------- scene

SHELF_COLOR = (0.62, 0.45, 0.28, 1.0)
WALL_COLOR = (0.55, 0.55, 0.58, 1.0)
OBSTACLE_COLOR = (0.45, 0.47, 0.5, 1.0)
ROBOT_COLOR = (0.15, 0.45, 0.85, 1.0)
MOVING_COLOR = (0.95, 0.55, 0.1, 1.0)


def _rgba(color: Sequence[float]) -> dict[str, float]:
    """A Foxglove Color."""
    r, g, b, a = (float(c) for c in color)
    return {"r": r, "g": g, "b": b, "a": a}


def _entity(
    t_ns: int, frame_id: str, entity_id: str, kind: str, frame_locked: bool, **primitives: Any
) -> Message:
    """A SceneEntity with every primitive list present (Foxglove requires them all)."""
    lists = ("arrows", "cubes", "spheres", "cylinders", "lines", "triangles", "texts", "models")
    unknown = set(primitives) - set(lists)
    if unknown:
        raise ValueError(f"unknown primitive lists {sorted(unknown)}")
    return {
        "timestamp": stamp(t_ns),
        "frame_id": frame_id,
        "id": entity_id,
        "lifetime": {"sec": 0, "nsec": 0},
        "frame_locked": frame_locked,
        "metadata": [{"key": "kind", "value": kind}],
        **{name: primitives.get(name, []) for name in lists},
    }


def _cube(x: float, y: float, yaw: float, size: Sequence[float], color: Sequence[float]) -> Message:
    """A cube resting on the floor, centred at (x, y)."""
    sx, sy, sz = (float(s) for s in size)
    return {"pose": _pose_dict(x, y, yaw, sz / 2), "size": _vec(sx, sy, sz), "color": _rgba(color)}


def _cylinder(x: float, y: float, radius: float, height: float, color: Sequence[float]) -> Message:
    """An upright cylinder resting on the floor, centred at (x, y)."""
    d = 2.0 * float(radius)
    return {
        "pose": _pose_dict(x, y, 0.0, float(height) / 2),
        "size": _vec(d, d, height),
        "bottom_scale": 1.0,
        "top_scale": 1.0,
        "color": _rgba(color),
    }


def _triangles(mesh: trimesh.Trimesh, color: Sequence[float]) -> Message:
    """A triangle list of a world-frame mesh: three points per face, one colour."""
    corners = np.asarray(mesh.vertices, dtype=float)[np.asarray(mesh.faces)].reshape(-1, 3)
    return {
        "pose": _pose_dict(0.0, 0.0),
        "points": [{"x": x, "y": y, "z": z} for x, y, z in corners.tolist()],
        "color": _rgba(color),
        "colors": [],
        "indices": [],
    }


def obstacle_entity(t_ns: int, ob: StaticObstacle, mesh: trimesh.Trimesh | None = None) -> Message:
    """A static obstacle in the world frame: a box as a cube, a cylinder as a cylinder, and
    any other shape as the triangles of its world-frame mesh (``mesh``, or built here)."""
    color = {"shelf": SHELF_COLOR, "wall": WALL_COLOR}.get(ob.kind, OBSTACLE_COLOR)
    p = ob.pose
    if isinstance(ob.shape, BoxShape):
        prims = {"cubes": [_cube(p.x, p.y, p.yaw, ob.shape.size, color)]}
    elif isinstance(ob.shape, CylinderShape):
        prims = {"cylinders": [_cylinder(p.x, p.y, ob.shape.radius, ob.shape.height, color)]}
    else:
        prims = {"triangles": [_triangles(mesh if mesh is not None else obstacle_mesh(ob), color)]}
    return _entity(t_ns, WORLD_FRAME, ob.name, ob.kind, False, **prims)


def robot_entity(t_ns: int, robot_id: str, radius: float, height: float) -> Message:
    """A robot drawn in its own frame (moved by /tf): a cylinder, a heading arrow, its id."""
    h = float(height)
    arrow = {
        "pose": _pose_dict(0.0, 0.0, 0.0, h + 0.02),
        "shaft_length": 0.6 * radius,
        "shaft_diameter": 0.1 * radius,
        "head_length": 0.4 * radius,
        "head_diameter": 0.3 * radius,
        "color": _rgba((1.0, 1.0, 1.0, 1.0)),
    }
    label = {
        "pose": _pose_dict(0.0, 0.0, 0.0, h + 0.3),
        "billboard": True,
        "font_size": 14.0,
        "scale_invariant": True,
        "color": _rgba((1.0, 1.0, 1.0, 1.0)),
        "text": robot_id,
    }
    return _entity(
        t_ns,
        robot_id,
        robot_id,
        "robot",
        True,
        cylinders=[_cylinder(0.0, 0.0, radius, h, ROBOT_COLOR)],
        arrows=[arrow],
        texts=[label],
    )


def moving_entity(t_ns: int, ob: MovingObstacle) -> Message:
    """A moving obstacle drawn in its own frame (moved by /tf)."""
    if isinstance(ob.shape, BoxShape):
        prims = {"cubes": [_cube(0.0, 0.0, 0.0, ob.shape.size, MOVING_COLOR)]}
    else:
        prims = {"cylinders": [_cylinder(0.0, 0.0, ob.shape.radius, ob.shape.height, MOVING_COLOR)]}
    return _entity(t_ns, ob.name, ob.name, ob.kind, True, **prims)


def scene_update(
    t_ns: int, entities: Sequence[Message] = (), deleted_ids: Sequence[str] = ()
) -> Message:
    """A SceneUpdate adding or replacing ``entities`` and deleting entities by id."""
    ts = stamp(t_ns)
    deletions = [{"timestamp": ts, "type": 0, "id": i} for i in deleted_ids]
    return {"deletions": deletions, "entities": list(entities)}


def initial_scene(
    t_ns: int,
    obstacles: Sequence[StaticObstacle],
    robots: Mapping[str, tuple[float, float]],
    moving: Sequence[MovingObstacle] = (),
    meshes: Mapping[str, trimesh.Trimesh] | None = None,
) -> Message:
    """The SceneUpdate written once at the start: static obstacles, robots by id to
    (radius, height), and moving obstacles; ``meshes`` (the world's, by name) saves rebuilding."""
    meshes = meshes or {}
    entities = [obstacle_entity(t_ns, ob, meshes.get(ob.name)) for ob in obstacles]
    entities += [robot_entity(t_ns, rid, r, h) for rid, (r, h) in robots.items()]
    entities += [moving_entity(t_ns, ob) for ob in moving]
    return scene_update(t_ns, entities)


# --------------------------------------------------------------------------- Aisle builders


def fleet_state(
    t_ns: int,
    robots: Sequence[str],
    *,
    x: Sequence[float] | np.ndarray,
    y: Sequence[float] | np.ndarray,
    yaw: Sequence[float] | np.ndarray,
    v: Sequence[float] | np.ndarray,
    omega: Sequence[float] | np.ndarray,
    cmd_v: Sequence[float] | np.ndarray,
    cmd_omega: Sequence[float] | np.ndarray,
    mode: Sequence[str],
    force_x: Sequence[float] | np.ndarray,
    force_y: Sequence[float] | np.ndarray,
    clearance: Sequence[float] | np.ndarray,
    obstacles: Sequence[str] = (),
    obstacle_x: Sequence[float] | np.ndarray = (),
    obstacle_y: Sequence[float] | np.ndarray = (),
    obstacle_yaw: Sequence[float] | np.ndarray = (),
) -> Message:
    """The /aisle/state message of one control tick: per-robot lists in ``robots`` order."""
    n, k = len(robots), len(obstacles)
    modes = [str(m) for m in mode]
    if len(modes) != n:
        raise ValueError(f"mode has {len(modes)} values, expected {n}")
    per_robot = dict(
        x=x, y=y, yaw=yaw, v=v, omega=omega, cmd_v=cmd_v, cmd_omega=cmd_omega,
        force_x=force_x, force_y=force_y, clearance=clearance,
    )  # fmt: skip
    per_obstacle = dict(obstacle_x=obstacle_x, obstacle_y=obstacle_y, obstacle_yaw=obstacle_yaw)
    msg: Message = {"timestamp": stamp(t_ns), "robots": [str(r) for r in robots]}
    msg.update(_columns(per_robot, n))
    msg["mode"] = modes
    msg["obstacles"] = [str(o) for o in obstacles]
    msg.update(_columns(per_obstacle, k))
    return msg


def _columns(columns: Mapping[str, Any], n: int) -> dict[str, list[float | None]]:
    """Equal-length float columns as JSON lists (non-finite values as null), converted in
    one numpy call rather than one per column: this runs every control tick."""
    try:
        arr = np.array(list(columns.values()), dtype=float).reshape(len(columns), -1)
    except ValueError:
        arr = np.empty((0, 0))
    if arr.shape != (len(columns), n):
        return {name: _floats(values, n, name) for name, values in columns.items()}
    rows = arr.tolist()
    if not np.isfinite(arr).all():
        rows = [[v if math.isfinite(v) else None for v in row] for row in rows]
    return dict(zip(columns, rows, strict=True))


def event(
    t_ns: int,
    kind: str,
    robot: str = "",
    x: float | None = None,
    y: float | None = None,
    detail: Mapping[str, Any] | None = None,
) -> Message:
    """An /aisle/events message; ``robot`` is empty and x, y None for fleet events."""
    if kind not in EVENT_KINDS:
        raise ValueError(f"event kind {kind!r} is not one of {', '.join(EVENT_KINDS)}")
    return {
        "timestamp": stamp(t_ns),
        "kind": kind,
        "robot": robot,
        "time": int(t_ns) / 1e9,
        "x": _maybe_float(x),
        "y": _maybe_float(y),
        "detail": _plain(dict(detail or {})),
    }


def event_log(message: Mapping[str, Any]) -> Message:
    """The human-readable foxglove.Log line of an /aisle/events message."""
    t_ns = message["timestamp"]["sec"] * 1_000_000_000 + message["timestamp"]["nsec"]
    where = ""
    if message["x"] is not None and message["y"] is not None:
        where = f" at ({message['x']:.2f}, {message['y']:.2f})"
    who = f"{message['robot']}: " if message["robot"] else ""
    extra = " ".join(f"{k}={v}" for k, v in message["detail"].items())
    text = f"{who}{message['kind']}{where}" + (f" {extra}" if extra else "")
    level = "warning" if message["kind"] in WARNING_EVENTS else "info"
    return log_entry(t_ns, text, level)


def timing(t_ns: int, kind: str, robots: Sequence[str], seconds: Sequence[float]) -> Message:
    """An /aisle/timing message: wall-clock seconds of one tick's global or local planning
    calls, one per listed robot (a robot may appear more than once). One message a tick
    rather than one a call keeps a 50-robot fleet's timings from costing 50 messages."""
    if kind not in TIMING_KINDS:
        raise ValueError(f"timing kind {kind!r} is not one of {', '.join(TIMING_KINDS)}")
    if len(robots) != len(seconds):
        raise ValueError(f"{len(robots)} robots but {len(seconds)} timings")
    return {
        "timestamp": stamp(t_ns),
        "kind": kind,
        "robots": [str(r) for r in robots],
        "seconds": [_finite(v, "seconds") for v in seconds],
    }


def summary(
    t_ns: int,
    robots: Sequence[RobotMetrics],
    fleet: FleetMetrics,
    interrupted: bool,
) -> Message:
    """The /aisle/summary message written once when the episode ends or is interrupted:
    every robot's and the fleet's metrics as the runner measured them live."""
    outcomes = []
    for r in robots:
        if r.outcome not in OUTCOMES:
            raise ValueError(f"outcome {r.outcome!r} is not one of {', '.join(OUTCOMES)}")
        outcomes.append(_plain(asdict(r)))
    plain_fleet = _plain(asdict(fleet))
    return {
        "timestamp": stamp(t_ns),
        "interrupted": bool(interrupted),
        "robots": outcomes,
        "fleet": plain_fleet,
    }
