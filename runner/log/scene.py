"""The world drawn for Foxglove's 3-D panel: SceneUpdates of obstacles, robots and movers.

Static obstacles are drawn in the world frame, boxes as cubes, cylinders as cylinders and any
other shape as the triangles of its world-frame mesh (the world's meshes, by name, save
rebuilding them); robots and moving obstacles are drawn in their own frames, which /tf moves.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import trimesh

from runner.log.encoding import Message
from runner.log.topics import WORLD_FRAME
from runner.log.values import floor_pose, stamp, vector3
from worlds.scenario import BoxShape, CylinderShape, MovingObstacle, StaticObstacle
from worlds.shapes import obstacle_mesh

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
    return {
        "pose": floor_pose(x, y, yaw, sz / 2),
        "size": vector3(sx, sy, sz),
        "color": _rgba(color),
    }


def _cylinder(x: float, y: float, radius: float, height: float, color: Sequence[float]) -> Message:
    """An upright cylinder resting on the floor, centred at (x, y)."""
    d = 2.0 * float(radius)
    return {
        "pose": floor_pose(x, y, 0.0, float(height) / 2),
        "size": vector3(d, d, height),
        "bottom_scale": 1.0,
        "top_scale": 1.0,
        "color": _rgba(color),
    }


def _triangles(mesh: trimesh.Trimesh, color: Sequence[float]) -> Message:
    """A triangle list of a world-frame mesh: three points per face, one colour."""
    corners = np.asarray(mesh.vertices, dtype=float)[np.asarray(mesh.faces)].reshape(-1, 3)
    return {
        "pose": floor_pose(0.0, 0.0),
        "points": [{"x": x, "y": y, "z": z} for x, y, z in corners.tolist()],
        "color": _rgba(color),
        "colors": [],
        "indices": [],
    }


def obstacle_entity(t_ns: int, ob: StaticObstacle, mesh: trimesh.Trimesh | None = None) -> Message:
    """A static obstacle: a cube, a cylinder, or its world-frame mesh (given, or built here)."""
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
        "pose": floor_pose(0.0, 0.0, 0.0, h + 0.02),
        "shaft_length": 0.6 * radius,
        "shaft_diameter": 0.1 * radius,
        "head_length": 0.4 * radius,
        "head_diameter": 0.3 * radius,
        "color": _rgba((1.0, 1.0, 1.0, 1.0)),
    }
    label = {
        "pose": floor_pose(0.0, 0.0, 0.0, h + 0.3),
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
    """The first SceneUpdate: obstacles, robots by id to (radius, height), moving obstacles."""
    meshes = meshes or {}
    entities = [obstacle_entity(t_ns, ob, meshes.get(ob.name)) for ob in obstacles]
    entities += [robot_entity(t_ns, rid, r, h) for rid, (r, h) in robots.items()]
    entities += [moving_entity(t_ns, ob) for ob in moving]
    return scene_update(t_ns, entities)
