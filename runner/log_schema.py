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
from planners.local_types import EVENT_KINDS as LOCAL_EVENT_KINDS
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
EVENT_KINDS: tuple[str, ...] = (
    "plan",
    "replan",
    "stalled",
    "collision",
    "stuck",
    "task_done",
    "timeout",
    "deadlock",
    *LOCAL_EVENT_KINDS,
)
WARNING_EVENTS = frozenset(
    {"stalled", "annealing_failed", "collision", "stuck", "gave_up", "timeout", "deadlock"}
)
TIMING_KINDS: tuple[str, ...] = ("global", "local")
LOG_LEVELS: dict[str, int] = {
    "unknown": 0,
    "debug": 1,
    "info": 2,
    "warning": 3,
    "error": 4,
    "fatal": 5,
}


# --------------------------------------------------------------------------- JSON Schema parts


def _typed(kind: str | list[str], description: str, **extra: Any) -> dict[str, Any]:
    """A scalar property, as Foxglove's generated schemas write it."""
    return {"type": kind, "description": description, **extra}


def _object(title: str, description: str, properties: dict[str, Any]) -> dict[str, Any]:
    """An object whose every property is required, like Foxglove's generated schemas."""
    return {
        "title": title,
        "description": description,
        "type": "object",
        "properties": properties,
        "required": list(properties),
    }


def _array(items: dict[str, Any], description: str) -> dict[str, Any]:
    """An array property."""
    return {"type": "array", "items": items, "description": description}


def _time(description: str) -> dict[str, Any]:
    """Foxglove's ``time``: seconds and nanoseconds."""
    return {
        "type": "object",
        "title": "time",
        "properties": {
            "sec": {"type": "integer", "minimum": 0},
            "nsec": {"type": "integer", "minimum": 0, "maximum": 999999999},
        },
        "description": description,
    }


def _duration(description: str) -> dict[str, Any]:
    """Foxglove's ``duration``: signed seconds and nanoseconds."""
    return {
        "type": "object",
        "title": "duration",
        "properties": {
            "sec": {"type": "integer"},
            "nsec": {"type": "integer", "minimum": 0, "maximum": 999999999},
        },
        "description": description,
    }


def _xyz(title: str, description: str, noun: str) -> dict[str, Any]:
    """A Vector3 or Point3."""
    return _object(
        title, description, {a: _typed("number", f"{a} coordinate {noun}") for a in "xyz"}
    )


def _vector3(description: str) -> dict[str, Any]:
    """``foxglove.Vector3``."""
    return _xyz("foxglove.Vector3", description, "length")


def _point3() -> dict[str, Any]:
    """``foxglove.Point3``."""
    return _xyz("foxglove.Point3", "A point representing a position in 3D space", "position")


def _quaternion(description: str) -> dict[str, Any]:
    """``foxglove.Quaternion``."""
    return _object(
        "foxglove.Quaternion", description, {a: _typed("number", f"{a} value") for a in "xyzw"}
    )


def _pose(description: str) -> dict[str, Any]:
    """``foxglove.Pose``."""
    return _object(
        "foxglove.Pose",
        description,
        {
            "position": _vector3("Point denoting position in 3D space"),
            "orientation": _quaternion("Quaternion denoting orientation in 3D space"),
        },
    )


def _color(description: str) -> dict[str, Any]:
    """``foxglove.Color``."""
    names = {"r": "Red", "g": "Green", "b": "Blue", "a": "Alpha"}
    return _object(
        "foxglove.Color",
        description,
        {k: _typed("number", f"{v} value between 0 and 1") for k, v in names.items()},
    )


def _enum(title: str, description: str, values: Sequence[tuple[str, str]]) -> dict[str, Any]:
    """A Foxglove enum: ``oneOf`` constants numbered in order."""
    options = [{"title": t, "const": i, "description": d} for i, (t, d) in enumerate(values)]
    return {"title": title, "description": description, "oneOf": options}


def _indices() -> dict[str, Any]:
    """Index arrays of line and triangle primitives."""
    return _array(
        {"type": "integer", "minimum": 0},
        "Indices into the `points` and `colors` attribute arrays",
    )


def _primitive(title: str, description: str, pose: str, **fields: Any) -> dict[str, Any]:
    """A scene primitive: a pose first, then its own fields."""
    return _object(title, description, {"pose": _pose(pose), **fields})


def _scene_entity() -> dict[str, Any]:
    """``foxglove.SceneEntity`` with every primitive list Foxglove defines."""
    colour = _color("Color of the primitive")
    points = _array(_point3(), "Points")
    colours = _array(_color("A color in RGBA format"), "Per-point colors")
    size = _vector3("Size along each axis")
    return _object(
        "foxglove.SceneEntity",
        "A visual element in a 3D scene. An entity may be composed of multiple primitives "
        "which all share the same frame of reference.",
        {
            "timestamp": _time("Timestamp of the entity"),
            "frame_id": _typed("string", "Frame of reference"),
            "id": _typed("string", "Identifier for the entity"),
            "lifetime": _duration("Length of time after which the entity is removed; 0 never"),
            "frame_locked": _typed("boolean", "Whether the entity follows its frame"),
            "metadata": _array(
                _object(
                    "foxglove.KeyValuePair",
                    "A key with its associated value",
                    {"key": _typed("string", "Key"), "value": _typed("string", "Value")},
                ),
                "Additional user-provided metadata associated with the entity",
            ),
            "arrows": _array(
                _primitive(
                    "foxglove.ArrowPrimitive",
                    "A primitive representing an arrow",
                    "Position of the arrow's tail and orientation of the arrow",
                    shaft_length=_typed("number", "Length of the arrow shaft"),
                    shaft_diameter=_typed("number", "Diameter of the arrow shaft"),
                    head_length=_typed("number", "Length of the arrow head"),
                    head_diameter=_typed("number", "Diameter of the arrow head"),
                    color=colour,
                ),
                "Arrow primitives",
            ),
            "cubes": _array(
                _primitive(
                    "foxglove.CubePrimitive",
                    "A primitive representing a cube or rectangular prism",
                    "Position of the center of the cube and orientation of the cube",
                    size=size,
                    color=colour,
                ),
                "Cube primitives",
            ),
            "spheres": _array(
                _primitive(
                    "foxglove.SpherePrimitive",
                    "A primitive representing a sphere or ellipsoid",
                    "Position of the center of the sphere and orientation of the sphere",
                    size=size,
                    color=colour,
                ),
                "Sphere primitives",
            ),
            "cylinders": _array(
                _primitive(
                    "foxglove.CylinderPrimitive",
                    "A primitive representing a cylinder, elliptic cylinder, or truncated cone",
                    "Position of the center of the cylinder and orientation of the cylinder",
                    size=_vector3("Size of the cylinder's bounding box"),
                    bottom_scale=_typed("number", "0-1, ratio of the bottom face diameter"),
                    top_scale=_typed("number", "0-1, ratio of the top face diameter"),
                    color=colour,
                ),
                "Cylinder primitives",
            ),
            "lines": _array(
                {
                    **_object(
                        "foxglove.LinePrimitive",
                        "A primitive representing a series of points connected by lines",
                        {
                            "type": _enum(
                                "foxglove.LineType",
                                "Drawing primitive to use for lines",
                                [
                                    ("LINE_STRIP", "Connected line segments"),
                                    ("LINE_LOOP", "Closed polygon"),
                                    ("LINE_LIST", "Individual line segments"),
                                ],
                            ),
                            "pose": _pose("Origin of lines relative to reference frame"),
                            "thickness": _typed("number", "Line thickness"),
                            "scale_invariant": _typed("boolean", "Thickness in screen pixels"),
                            "points": points,
                            "color": colour,
                            "colors": colours,
                            "indices": _indices(),
                        },
                    )
                },
                "Line primitives",
            ),
            "triangles": _array(
                _primitive(
                    "foxglove.TriangleListPrimitive",
                    "A primitive representing a set of triangles or a surface tiled by triangles",
                    "Origin of triangles relative to reference frame",
                    points=_array(_point3(), "Vertices, interpreted as a list of triples"),
                    color=colour,
                    colors=colours,
                    indices=_indices(),
                ),
                "Triangle list primitives",
            ),
            "texts": _array(
                _primitive(
                    "foxglove.TextPrimitive",
                    "A primitive representing a text label",
                    "Position of the center of the text box and orientation of the text",
                    billboard=_typed("boolean", "Whether the text always faces the camera"),
                    font_size=_typed("number", "Font size (height of one line of text)"),
                    scale_invariant=_typed("boolean", "Font size in screen pixels"),
                    color=colour,
                    text=_typed("string", "Text"),
                ),
                "Text primitives",
            ),
            "models": _array(
                _primitive(
                    "foxglove.ModelPrimitive",
                    "A primitive representing a 3D model file",
                    "Origin of model relative to reference frame",
                    scale=_vector3("Scale factor to apply to the model along each axis"),
                    color=colour,
                    override_color=_typed("boolean", "Whether to use `color` over materials"),
                    url=_typed("string", "URL pointing to model file"),
                    media_type=_typed("string", "Media type of embedded model"),
                    data=_typed("string", "Embedded model", contentEncoding="base64"),
                ),
                "Model primitives",
            ),
        },
    )


def _foxglove_schemas() -> dict[str, dict[str, Any]]:
    """The Foxglove message schemas Aisle writes, by schema name."""
    transform = _object(
        "foxglove.FrameTransform",
        "A transform between two reference frames in 3D space",
        {
            "timestamp": _time("Timestamp of transform"),
            "parent_frame_id": _typed("string", "Name of the parent frame"),
            "child_frame_id": _typed("string", "Name of the child frame"),
            "translation": _vector3("Translation component of the transform"),
            "rotation": _quaternion("Rotation component of the transform"),
        },
    )
    deletion = _object(
        "foxglove.SceneEntityDeletion",
        "Command to remove previously published entities",
        {
            "timestamp": _time("Only matching entities earlier than this are deleted"),
            "type": _enum(
                "foxglove.SceneEntityDeletionType",
                "Type of deletion action to perform",
                [("MATCHING_ID", "Delete the entity with `id`"), ("ALL", "Delete all")],
            ),
            "id": _typed("string", "Identifier which must match if `type` is `MATCHING_ID`."),
        },
    )
    levels = [(name.upper(), f"{name.capitalize()} log level") for name in LOG_LEVELS]
    return {
        "foxglove.FrameTransforms": _object(
            "foxglove.FrameTransforms",
            "An array of FrameTransform messages",
            {"transforms": _array(transform, "Array of transforms")},
        ),
        "foxglove.PoseInFrame": _object(
            "foxglove.PoseInFrame",
            "A timestamped pose for an object or reference frame in 3D space",
            {
                "timestamp": _time("Timestamp of pose"),
                "frame_id": _typed("string", "Frame of reference for pose position"),
                "pose": _pose("Pose in 3D space"),
            },
        ),
        "foxglove.PosesInFrame": _object(
            "foxglove.PosesInFrame",
            "An array of timestamped poses for an object or reference frame in 3D space",
            {
                "timestamp": _time("Timestamp of pose"),
                "frame_id": _typed("string", "Frame of reference for pose position"),
                "poses": _array(_pose("A position and orientation"), "Poses in 3D space"),
            },
        ),
        "foxglove.LaserScan": _object(
            "foxglove.LaserScan",
            "A single scan from a planar laser range-finder",
            {
                "timestamp": _time("Timestamp of scan"),
                "frame_id": _typed("string", "Frame of reference"),
                "pose": _pose("Origin of scan relative to frame of reference"),
                "start_angle": _typed("number", "Bearing of first point, in radians"),
                "end_angle": _typed("number", "Bearing of last point, in radians"),
                "ranges": _array({"type": "number"}, "Distance of detections from origin"),
                "intensities": _array({"type": "number"}, "Intensity of detections"),
            },
        ),
        "foxglove.SceneUpdate": _object(
            "foxglove.SceneUpdate",
            "An update to the entities displayed in a 3D scene",
            {
                "deletions": _array(deletion, "Scene entities to delete"),
                "entities": _array(_scene_entity(), "Scene entities to add or replace"),
            },
        ),
        "foxglove.Log": _object(
            "foxglove.Log",
            "A log message",
            {
                "timestamp": _time("Timestamp of log message"),
                "level": _enum("foxglove.LogLevel", "Log level", levels),
                "message": _typed("string", "Log message"),
                "name": _typed("string", "Process or node name"),
                "file": _typed("string", "Filename"),
                "line": _typed("integer", "Line number in the file", minimum=0),
            },
        ),
    }


def _numbers(description: str) -> dict[str, Any]:
    """A list of numbers, one per robot or obstacle; null where a value is not finite."""
    return _array({"type": ["number", "null"]}, description)


def _strings(description: str) -> dict[str, Any]:
    """A list of strings."""
    return _array({"type": "string"}, description)


def _maybe(description: str) -> dict[str, Any]:
    """A number that is null when not finite or not known."""
    return _typed(["number", "null"], description)


def _aisle_schemas() -> dict[str, dict[str, Any]]:
    """Aisle's own message schemas, by schema name."""
    scalar = {"type": ["number", "integer", "string", "boolean", "null"]}
    outcome = {
        "title": "aisle.RobotMetrics",
        "description": "One robot's metrics as the runner measured them live "
        "(planners.episode_metrics.RobotMetrics; null for a non-finite number)",
        "type": "object",
        "properties": {
            "robot": _typed("string", "Robot id"),
            "outcome": _typed("string", "One of " + ", ".join(OUTCOMES), enum=list(OUTCOMES)),
            "task_times_s": _numbers("Sim time each task was done, s"),
        },
        "required": ["robot", "outcome"],
        "additionalProperties": {"anyOf": [scalar, {"type": "array"}]},
    }
    return {
        "aisle.FleetState": _object(
            "aisle.FleetState",
            "The fleet at one control tick: parallel lists in the order of `robots`",
            {
                "timestamp": _time("Simulation time of the tick"),
                "robots": _strings("Robot ids; every per-robot list follows this order"),
                "x": _numbers("Actual x, m"),
                "y": _numbers("Actual y, m"),
                "yaw": _numbers("Actual heading, rad"),
                "v": _numbers("Actual forward speed, m/s"),
                "omega": _numbers("Actual yaw rate, rad/s"),
                "cmd_v": _numbers("Planner's commanded speed, m/s"),
                "cmd_omega": _numbers("Planner's commanded yaw rate, rad/s"),
                "mode": _strings("Planner mode, e.g. apf, annealing, virtual_target, done"),
                "force_x": _numbers("Potential-field force, x"),
                "force_y": _numbers("Potential-field force, y"),
                "clearance": _numbers("Distance to the nearest obstacle or robot, m"),
                "obstacles": _strings("Moving obstacle names; the lists below follow them"),
                "obstacle_x": _numbers("Moving obstacle x, m"),
                "obstacle_y": _numbers("Moving obstacle y, m"),
                "obstacle_yaw": _numbers("Moving obstacle heading, rad"),
            },
        ),
        "aisle.Event": _object(
            "aisle.Event",
            "Something that happened to a robot or the fleet",
            {
                "timestamp": _time("Simulation time of the event"),
                "kind": _typed("string", "Event kind", enum=list(EVENT_KINDS)),
                "robot": _typed("string", "Robot id, empty for fleet events"),
                "time": _typed("number", "Simulation time, s"),
                "x": _maybe("Where, m (null for fleet events)"),
                "y": _maybe("Where, m (null for fleet events)"),
                "detail": {"type": "object", "description": "Kind-specific details"},
            },
        ),
        "aisle.Timing": _object(
            "aisle.Timing",
            "Wall-clock times of the planning calls of one tick, one per listed robot (the "
            "only wall-clock values in a log)",
            {
                "timestamp": _time("Simulation time of the calls"),
                "kind": _typed("string", "Planner layer", enum=list(TIMING_KINDS)),
                "robots": _strings("Robot id of each call"),
                "seconds": _numbers("Wall-clock seconds each call spent planning"),
            },
        ),
        "aisle.Summary": _object(
            "aisle.Summary",
            "The final summary of an episode",
            {
                "timestamp": _time("Simulation time at the end of the episode"),
                "interrupted": _typed("boolean", "Whether the run stopped before its end"),
                "robots": _array(outcome, "One outcome per robot"),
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
    schemas = {**_foxglove_schemas(), **_aisle_schemas()}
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
