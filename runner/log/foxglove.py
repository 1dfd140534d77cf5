"""Foxglove's well-known message schemas: the subset Aisle writes, faithful to Foxglove's own
JSON Schemas, so a log opens in Foxglove's 3-D panel as it is."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from runner.log.schema_parts import Schema, array_schema, object_schema, time_schema, typed

LOG_LEVELS: dict[str, int] = {
    "unknown": 0,
    "debug": 1,
    "info": 2,
    "warning": 3,
    "error": 4,
    "fatal": 5,
}
"""foxglove.Log's levels by name."""


def _duration(description: str) -> Schema:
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


def _xyz(title: str, description: str, noun: str) -> Schema:
    """A Vector3 or Point3."""
    return object_schema(
        title, description, {a: typed("number", f"{a} coordinate {noun}") for a in "xyz"}
    )


def _vector3(description: str) -> Schema:
    """``foxglove.Vector3``."""
    return _xyz("foxglove.Vector3", description, "length")


def _point3() -> Schema:
    """``foxglove.Point3``."""
    return _xyz("foxglove.Point3", "A point representing a position in 3D space", "position")


def _quaternion(description: str) -> Schema:
    """``foxglove.Quaternion``."""
    return object_schema(
        "foxglove.Quaternion", description, {a: typed("number", f"{a} value") for a in "xyzw"}
    )


def _pose(description: str) -> Schema:
    """``foxglove.Pose``."""
    return object_schema(
        "foxglove.Pose",
        description,
        {
            "position": _vector3("Point denoting position in 3D space"),
            "orientation": _quaternion("Quaternion denoting orientation in 3D space"),
        },
    )


def _color(description: str) -> Schema:
    """``foxglove.Color``."""
    names = {"r": "Red", "g": "Green", "b": "Blue", "a": "Alpha"}
    return object_schema(
        "foxglove.Color",
        description,
        {k: typed("number", f"{v} value between 0 and 1") for k, v in names.items()},
    )


def _colour() -> Schema:
    """The single colour of a primitive."""
    return _color("Color of the primitive")


def _colours() -> Schema:
    """The per-point colours of a primitive."""
    return array_schema(_color("A color in RGBA format"), "Per-point colors")


def _enum(title: str, description: str, values: Sequence[tuple[str, str]]) -> Schema:
    """A Foxglove enum: ``oneOf`` constants numbered in order."""
    options = [{"title": t, "const": i, "description": d} for i, (t, d) in enumerate(values)]
    return {"title": title, "description": description, "oneOf": options}


def _indices() -> Schema:
    """Index arrays of line and triangle primitives."""
    return array_schema(
        {"type": "integer", "minimum": 0},
        "Indices into the `points` and `colors` attribute arrays",
    )


def _primitive(title: str, description: str, pose: str, **fields: Any) -> Schema:
    """A scene primitive: a pose first, then its own fields."""
    return object_schema(title, description, {"pose": _pose(pose), **fields})


def _solid_primitives() -> dict[str, Schema]:
    """The arrow, cube, sphere and cylinder lists of a scene entity."""
    size = _vector3("Size along each axis")
    arrow = _primitive(
        "foxglove.ArrowPrimitive",
        "A primitive representing an arrow",
        "Position of the arrow's tail and orientation of the arrow",
        shaft_length=typed("number", "Length of the arrow shaft"),
        shaft_diameter=typed("number", "Diameter of the arrow shaft"),
        head_length=typed("number", "Length of the arrow head"),
        head_diameter=typed("number", "Diameter of the arrow head"),
        color=_colour(),
    )
    cube = _primitive(
        "foxglove.CubePrimitive",
        "A primitive representing a cube or rectangular prism",
        "Position of the center of the cube and orientation of the cube",
        size=size,
        color=_colour(),
    )
    sphere = _primitive(
        "foxglove.SpherePrimitive",
        "A primitive representing a sphere or ellipsoid",
        "Position of the center of the sphere and orientation of the sphere",
        size=size,
        color=_colour(),
    )
    cylinder = _primitive(
        "foxglove.CylinderPrimitive",
        "A primitive representing a cylinder, elliptic cylinder, or truncated cone",
        "Position of the center of the cylinder and orientation of the cylinder",
        size=_vector3("Size of the cylinder's bounding box"),
        bottom_scale=typed("number", "0-1, ratio of the bottom face diameter"),
        top_scale=typed("number", "0-1, ratio of the top face diameter"),
        color=_colour(),
    )
    return {
        "arrows": array_schema(arrow, "Arrow primitives"),
        "cubes": array_schema(cube, "Cube primitives"),
        "spheres": array_schema(sphere, "Sphere primitives"),
        "cylinders": array_schema(cylinder, "Cylinder primitives"),
    }


def _line_primitive() -> Schema:
    """``foxglove.LinePrimitive``: its type comes before its pose, unlike the others."""
    line_type = _enum(
        "foxglove.LineType",
        "Drawing primitive to use for lines",
        [
            ("LINE_STRIP", "Connected line segments"),
            ("LINE_LOOP", "Closed polygon"),
            ("LINE_LIST", "Individual line segments"),
        ],
    )
    return object_schema(
        "foxglove.LinePrimitive",
        "A primitive representing a series of points connected by lines",
        {
            "type": line_type,
            "pose": _pose("Origin of lines relative to reference frame"),
            "thickness": typed("number", "Line thickness"),
            "scale_invariant": typed("boolean", "Thickness in screen pixels"),
            "points": array_schema(_point3(), "Points"),
            "color": _colour(),
            "colors": _colours(),
            "indices": _indices(),
        },
    )


def _drawn_primitives() -> dict[str, Schema]:
    """The triangle, text and model lists of a scene entity."""
    triangles = _primitive(
        "foxglove.TriangleListPrimitive",
        "A primitive representing a set of triangles or a surface tiled by triangles",
        "Origin of triangles relative to reference frame",
        points=array_schema(_point3(), "Vertices, interpreted as a list of triples"),
        color=_colour(),
        colors=_colours(),
        indices=_indices(),
    )
    text = _primitive(
        "foxglove.TextPrimitive",
        "A primitive representing a text label",
        "Position of the center of the text box and orientation of the text",
        billboard=typed("boolean", "Whether the text always faces the camera"),
        font_size=typed("number", "Font size (height of one line of text)"),
        scale_invariant=typed("boolean", "Font size in screen pixels"),
        color=_colour(),
        text=typed("string", "Text"),
    )
    model = _primitive(
        "foxglove.ModelPrimitive",
        "A primitive representing a 3D model file",
        "Origin of model relative to reference frame",
        scale=_vector3("Scale factor to apply to the model along each axis"),
        color=_colour(),
        override_color=typed("boolean", "Whether to use `color` over materials"),
        url=typed("string", "URL pointing to model file"),
        media_type=typed("string", "Media type of embedded model"),
        data=typed("string", "Embedded model", contentEncoding="base64"),
    )
    return {
        "triangles": array_schema(triangles, "Triangle list primitives"),
        "texts": array_schema(text, "Text primitives"),
        "models": array_schema(model, "Model primitives"),
    }


def _scene_entity() -> Schema:
    """``foxglove.SceneEntity`` with every primitive list Foxglove defines."""
    key_value = object_schema(
        "foxglove.KeyValuePair",
        "A key with its associated value",
        {"key": typed("string", "Key"), "value": typed("string", "Value")},
    )
    return object_schema(
        "foxglove.SceneEntity",
        "A visual element in a 3D scene. An entity may be composed of multiple primitives "
        "which all share the same frame of reference.",
        {
            "timestamp": time_schema("Timestamp of the entity"),
            "frame_id": typed("string", "Frame of reference"),
            "id": typed("string", "Identifier for the entity"),
            "lifetime": _duration("Length of time after which the entity is removed; 0 never"),
            "frame_locked": typed("boolean", "Whether the entity follows its frame"),
            "metadata": array_schema(
                key_value, "Additional user-provided metadata associated with the entity"
            ),
            **_solid_primitives(),
            "lines": array_schema(_line_primitive(), "Line primitives"),
            **_drawn_primitives(),
        },
    )


def _scene_update() -> Schema:
    """``foxglove.SceneUpdate``: entities to delete, then entities to add or replace."""
    deletion = object_schema(
        "foxglove.SceneEntityDeletion",
        "Command to remove previously published entities",
        {
            "timestamp": time_schema("Only matching entities earlier than this are deleted"),
            "type": _enum(
                "foxglove.SceneEntityDeletionType",
                "Type of deletion action to perform",
                [("MATCHING_ID", "Delete the entity with `id`"), ("ALL", "Delete all")],
            ),
            "id": typed("string", "Identifier which must match if `type` is `MATCHING_ID`."),
        },
    )
    return object_schema(
        "foxglove.SceneUpdate",
        "An update to the entities displayed in a 3D scene",
        {
            "deletions": array_schema(deletion, "Scene entities to delete"),
            "entities": array_schema(_scene_entity(), "Scene entities to add or replace"),
        },
    )


def _frame_transforms() -> Schema:
    """``foxglove.FrameTransforms``."""
    transform = object_schema(
        "foxglove.FrameTransform",
        "A transform between two reference frames in 3D space",
        {
            "timestamp": time_schema("Timestamp of transform"),
            "parent_frame_id": typed("string", "Name of the parent frame"),
            "child_frame_id": typed("string", "Name of the child frame"),
            "translation": _vector3("Translation component of the transform"),
            "rotation": _quaternion("Rotation component of the transform"),
        },
    )
    return object_schema(
        "foxglove.FrameTransforms",
        "An array of FrameTransform messages",
        {"transforms": array_schema(transform, "Array of transforms")},
    )


def _poses() -> list[Schema]:
    """``foxglove.PoseInFrame`` and ``foxglove.PosesInFrame``."""
    pose = object_schema(
        "foxglove.PoseInFrame",
        "A timestamped pose for an object or reference frame in 3D space",
        {
            "timestamp": time_schema("Timestamp of pose"),
            "frame_id": typed("string", "Frame of reference for pose position"),
            "pose": _pose("Pose in 3D space"),
        },
    )
    poses = object_schema(
        "foxglove.PosesInFrame",
        "An array of timestamped poses for an object or reference frame in 3D space",
        {
            "timestamp": time_schema("Timestamp of pose"),
            "frame_id": typed("string", "Frame of reference for pose position"),
            "poses": array_schema(_pose("A position and orientation"), "Poses in 3D space"),
        },
    )
    return [pose, poses]


def _laser_scan() -> Schema:
    """``foxglove.LaserScan``."""
    return object_schema(
        "foxglove.LaserScan",
        "A single scan from a planar laser range-finder",
        {
            "timestamp": time_schema("Timestamp of scan"),
            "frame_id": typed("string", "Frame of reference"),
            "pose": _pose("Origin of scan relative to frame of reference"),
            "start_angle": typed("number", "Bearing of first point, in radians"),
            "end_angle": typed("number", "Bearing of last point, in radians"),
            "ranges": array_schema({"type": "number"}, "Distance of detections from origin"),
            "intensities": array_schema({"type": "number"}, "Intensity of detections"),
        },
    )


def _log() -> Schema:
    """``foxglove.Log``."""
    levels = [(name.upper(), f"{name.capitalize()} log level") for name in LOG_LEVELS]
    return object_schema(
        "foxglove.Log",
        "A log message",
        {
            "timestamp": time_schema("Timestamp of log message"),
            "level": _enum("foxglove.LogLevel", "Log level", levels),
            "message": typed("string", "Log message"),
            "name": typed("string", "Process or node name"),
            "file": typed("string", "Filename"),
            "line": typed("integer", "Line number in the file", minimum=0),
        },
    )


def foxglove_schemas() -> dict[str, Schema]:
    """The Foxglove message schemas Aisle writes, by schema name."""
    schemas = [_frame_transforms(), *_poses(), _laser_scan(), _scene_update(), _log()]
    return {schema["title"]: schema for schema in schemas}
