"""The map of an episode from its own /scene: static obstacles as floor-plane footprints.

Only world-frame entities count (robots and moving obstacles are drawn in their own frames);
cubes become rotated rectangles, cylinders circles, and triangle lists their triangles
projected onto the floor, which is all a top-down plot needs.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from runner.log.topics import WORLD_FRAME


@dataclass(frozen=True, eq=False)
class MapShapes:
    """Static obstacle footprints: boxes (cx, cy, yaw, sx, sy), circles (cx, cy, r) and
    triangles (M, 3, 2), with the entity names in scene order."""

    names: tuple[str, ...]
    boxes: np.ndarray
    circles: np.ndarray
    triangles: np.ndarray

    @property
    def empty(self) -> bool:
        """True when the log has no static obstacles (or no /scene)."""
        return not (len(self.boxes) or len(self.circles) or len(self.triangles))


EMPTY_MAP = MapShapes((), np.zeros((0, 5)), np.zeros((0, 3)), np.zeros((0, 3, 2)))


def _yaw(pose: Mapping[str, Any]) -> float:
    """Heading of a Foxglove pose's orientation about +z."""
    q = pose["orientation"]
    return math.atan2(
        2.0 * (q["w"] * q["z"] + q["x"] * q["y"]), 1.0 - 2.0 * (q["y"] ** 2 + q["z"] ** 2)
    )


def _xy(pose: Mapping[str, Any]) -> tuple[float, float]:
    """The position of a Foxglove pose on the floor plane."""
    p = pose["position"]
    return float(p["x"]), float(p["y"])


def _placed(pose: Mapping[str, Any], pts: np.ndarray) -> np.ndarray:
    """Points (N, 2) given in ``pose``'s frame, in the world frame."""
    c, s = math.cos(_yaw(pose)), math.sin(_yaw(pose))
    x0, y0 = _xy(pose)
    return np.column_stack([x0 + c * pts[:, 0] - s * pts[:, 1], y0 + s * pts[:, 0] + c * pts[:, 1]])


def apply_update(entities: dict[str, Mapping[str, Any]], update: Mapping[str, Any]) -> None:
    """Apply one SceneUpdate to world-frame entities by id (deletions first, as Foxglove)."""
    for d in update.get("deletions", []):
        if d.get("type") == 1:
            entities.clear()
        else:
            entities.pop(d.get("id", ""), None)
    for e in update.get("entities", []):
        if e.get("frame_id") == WORLD_FRAME and not e.get("frame_locked", False):
            entities[e["id"]] = {k: e.get(k, []) for k in ("cubes", "cylinders", "triangles")}


def map_shapes(entities: Mapping[str, Mapping[str, Any]]) -> MapShapes:
    """Footprints of world-frame entities kept by :func:`apply_update`."""
    boxes: list[tuple[float, float, float, float, float]] = []
    circles: list[tuple[float, float, float]] = []
    triangles: list[np.ndarray] = []
    for entity in entities.values():
        for cube in entity["cubes"]:
            x, y = _xy(cube["pose"])
            boxes.append((x, y, _yaw(cube["pose"]), cube["size"]["x"], cube["size"]["y"]))
        for cyl in entity["cylinders"]:
            x, y = _xy(cyl["pose"])
            circles.append((x, y, 0.5 * max(cyl["size"]["x"], cyl["size"]["y"])))
        for tri in entity["triangles"]:
            pts = np.array([[p["x"], p["y"]] for p in tri["points"]], dtype=float).reshape(-1, 2)
            idx = np.asarray(tri.get("indices") or range(len(pts)), dtype=int)
            pts = _placed(tri["pose"], pts)[idx]
            triangles.append(pts[: len(pts) // 3 * 3].reshape(-1, 3, 2))
    return MapShapes(
        tuple(entities),
        np.array(boxes, dtype=float).reshape(-1, 5),
        np.array(circles, dtype=float).reshape(-1, 3),
        np.concatenate(triangles) if triangles else np.zeros((0, 3, 2)),
    )


def box_corners(boxes: np.ndarray) -> np.ndarray:
    """The four floor corners (N, 4, 2) of boxes given as (cx, cy, yaw, sx, sy)."""
    b = np.asarray(boxes, dtype=float).reshape(-1, 5)
    half = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]], dtype=float)[None] * 0.5
    local = half * b[:, None, 3:5]
    c, s = np.cos(b[:, 2])[:, None], np.sin(b[:, 2])[:, None]
    x = b[:, None, 0] + c * local[..., 0] - s * local[..., 1]
    y = b[:, None, 1] + s * local[..., 0] + c * local[..., 1]
    return np.stack([x, y], axis=-1)


def extent(shapes: MapShapes, points: Iterable[np.ndarray] = ()) -> tuple[float, ...]:
    """(xmin, xmax, ymin, ymax) around every footprint and any extra (N, 2) point sets."""
    parts = [box_corners(shapes.boxes).reshape(-1, 2), shapes.triangles.reshape(-1, 2)]
    c = shapes.circles
    parts += [c[:, :2] - c[:, 2:3], c[:, :2] + c[:, 2:3]]
    parts += [np.asarray(p, dtype=float).reshape(-1, 2) for p in points]
    allp = np.concatenate(parts)
    allp = allp[np.isfinite(allp).all(axis=1)]
    if not len(allp):
        return (0.0, 1.0, 0.0, 1.0)
    return (allp[:, 0].min(), allp[:, 0].max(), allp[:, 1].min(), allp[:, 1].max())
