"""Exact contact and distance queries over python-fcl for robots among obstacles.

Static obstacles live in one FCL broadphase tree (boxes as ``fcl.Box``, cylinders as
``fcl.Cylinder``, polygons and meshes as ``fcl.BVHModel``); robots (upright cylinders standing
on the floor) and moving obstacles in a second, dynamic one. Every geometry maps back to its
obstacle name or robot id. The per-tick queries (robot-to-obstacle distances, broadphase
contacts) reuse their FCL request and result objects and use FCL's compiled callbacks.

A BVH model is a surface: a robot wholly inside a polygon or mesh obstacle touches no triangle.
Such obstacles are therefore also tested for containing the robot's centre (a generalised
winding number), which makes every obstacle behave as a solid.
"""

from __future__ import annotations

import math
import sys
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import NamedTuple

import fcl
import numpy as np
import trimesh

from worlds.scenario import (
    BoxShape,
    CylinderShape,
    MovingObstacle,
    RobotFootprint,
    StaticObstacle,
)
from worlds.shapes import obstacle_mesh

_BIG = sys.float_info.max
_MAX_CONTACTS = 1 << 20
_QUERY_CACHE = 64


@dataclass(frozen=True)
class Nearest:
    """The closest static obstacle to a robot disc: surface distance (0 on contact), the
    point on the obstacle in metres, and its name (None when there are no obstacles)."""

    distance: float
    point: tuple[float, float]
    name: str | None


class StaticDistances(NamedTuple):
    """Every robot's clearance to the static obstacles: the potential field's rho."""

    ids: list[str]
    distances: np.ndarray  # (N,) metres, 0 on contact, inf without obstacles
    points: np.ndarray  # (N, 2) nearest point on an obstacle, NaN without obstacles


@dataclass(frozen=True)
class _Hollow:
    """A BVH obstacle's triangles and bounds, for the robot-centre containment test."""

    name: str
    triangles: np.ndarray  # (F, 3, 3)
    lo: np.ndarray  # (3,)
    hi: np.ndarray  # (3,)


def _yaw_matrix(yaw: float) -> np.ndarray:
    """Rotation about z by ``yaw`` radians."""
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _bvh(mesh: trimesh.Trimesh) -> fcl.BVHModel:
    """An FCL BVH model of a world-frame mesh."""
    model = fcl.BVHModel()
    model.beginModel(len(mesh.vertices), len(mesh.faces))
    model.addSubModel(np.asarray(mesh.vertices, dtype=float), np.asarray(mesh.faces, dtype=int))
    model.endModel()
    return model


def winding_inside(triangles: np.ndarray, point: np.ndarray) -> bool:
    """True when ``point`` is inside the closed triangle surface (generalised winding number)."""
    a = triangles[:, 0] - point
    b = triangles[:, 1] - point
    c = triangles[:, 2] - point
    la = np.linalg.norm(a, axis=1)
    lb = np.linalg.norm(b, axis=1)
    lc = np.linalg.norm(c, axis=1)
    det = np.einsum("ij,ij->i", a, np.cross(b, c))
    den = (
        la * lb * lc
        + np.einsum("ij,ij->i", a, b) * lc
        + np.einsum("ij,ij->i", b, c) * la
        + np.einsum("ij,ij->i", c, a) * lb
    )
    winding = np.arctan2(det, den).sum() / (2 * math.pi)
    return abs(winding) > 0.5  # either orientation of the surface


class CollisionScene:
    """Static obstacles, robots and moving obstacles in FCL, with the queries the sim needs."""

    def __init__(
        self,
        obstacles: Sequence[StaticObstacle] = (),
        meshes: Mapping[str, trimesh.Trimesh] | None = None,
    ) -> None:
        """Build the static tree; ``meshes`` may hold world-frame meshes by obstacle name."""
        self._static = fcl.DynamicAABBTreeCollisionManager()
        self._static_objects: list[fcl.CollisionObject] = []
        self._static_name: dict[int, str] = {}  # id(geometry) -> obstacle name
        hollow: list[_Hollow] = []
        for ob in obstacles:
            geom, tf, mesh = self._static_geometry(ob, meshes)
            obj = fcl.CollisionObject(geom, tf)
            self._static_objects.append(obj)
            self._static_name[id(geom)] = ob.name
            if mesh is not None:
                tris = np.asarray(mesh.triangles, dtype=float)
                hollow.append(_Hollow(ob.name, tris, tris.min(axis=(0, 1)), tris.max(axis=(0, 1))))
        self._static.registerObjects(self._static_objects)
        self._static.setup()
        self._hollow = hollow
        self._hollow_lo = np.array([h.lo for h in hollow]).reshape(-1, 3)
        self._hollow_hi = np.array([h.hi for h in hollow]).reshape(-1, 3)

        self._dynamic = fcl.DynamicAABBTreeCollisionManager()
        self._dynamic.setup()
        self._dirty = False
        self._dynamic_owner: dict[int, tuple[bool, str]] = {}  # id(geometry) -> (robot?, name)
        self._robot_ids: list[str] = []
        self._robot_index: dict[str, int] = {}
        self._robot_objects: list[fcl.CollisionObject] = []
        self._robot_geoms: list[fcl.CollisionGeometry] = []
        self._robot_xyz = np.zeros((0, 3))  # centres; z is half the robot's height
        self._robot_radius = np.zeros(0)
        self._moving: dict[str, tuple[fcl.CollisionObject, float]] = {}  # name -> (obj, centre z)
        # name -> [x, y, yaw, half x, half y] of a box, or [x, y, yaw, radius, -1] of a cylinder
        self._moving_plan: dict[str, list[float]] = {}

        self._dist_request = fcl.DistanceRequest(enable_nearest_points=True)
        self._dist_data = fcl.DistanceData(self._dist_request, fcl.DistanceResult())
        self._signed_data = fcl.DistanceData(
            fcl.DistanceRequest(enable_nearest_points=True, enable_signed_distance=True),
            fcl.DistanceResult(),
        )
        self._coll_request = fcl.CollisionRequest(num_max_contacts=_MAX_CONTACTS)
        self._coll_data = fcl.CollisionData(self._coll_request, fcl.CollisionResult())
        self._queries: dict[tuple[float, float], tuple[fcl.CollisionObject, fcl.Cylinder]] = {}

    @staticmethod
    def _static_geometry(
        ob: StaticObstacle, meshes: Mapping[str, trimesh.Trimesh] | None
    ) -> tuple[fcl.CollisionGeometry, fcl.Transform, trimesh.Trimesh | None]:
        """The FCL geometry and placement of one obstacle, and its mesh when it is a BVH."""
        shape, pose = ob.shape, ob.pose
        if isinstance(shape, BoxShape):
            sx, sy, sz = (float(v) for v in shape.size)
            tf = fcl.Transform(_yaw_matrix(pose.yaw), np.array([pose.x, pose.y, sz / 2]))
            return fcl.Box(sx, sy, sz), tf, None
        if isinstance(shape, CylinderShape):
            tf = fcl.Transform(np.array([pose.x, pose.y, shape.height / 2]))
            return fcl.Cylinder(float(shape.radius), float(shape.height)), tf, None
        mesh = meshes.get(ob.name) if meshes is not None else None
        if mesh is None:
            mesh = obstacle_mesh(ob)
        return _bvh(mesh), fcl.Transform(), mesh

    # ----------------------------------------------------------------------- membership

    @property
    def static_names(self) -> list[str]:
        """Names of the static obstacles, in the order they were given."""
        return list(self._static_name.values())

    @property
    def robot_ids(self) -> list[str]:
        """Ids of the robots, in the order they were added."""
        return list(self._robot_ids)

    @property
    def moving_names(self) -> list[str]:
        """Names of the moving obstacles, in the order they were added."""
        return list(self._moving)

    @property
    def robot_positions(self) -> np.ndarray:
        """(N, 2) robot centres in metres, in :attr:`robot_ids` order (a copy)."""
        return self._robot_xyz[:, :2].copy()

    def add_robot(self, robot_id: str, footprint: RobotFootprint, x: float, y: float) -> None:
        """Add a robot: an upright cylinder of the footprint, standing on the floor at (x, y)."""
        if robot_id in self._robot_index:
            raise ValueError(f"robot {robot_id!r} is already in the scene")
        z = footprint.height / 2
        geom = fcl.Cylinder(float(footprint.radius), float(footprint.height))
        obj = fcl.CollisionObject(geom, fcl.Transform(np.array([x, y, z], dtype=float)))
        self._robot_index[robot_id] = len(self._robot_ids)
        self._robot_ids.append(robot_id)
        self._robot_objects.append(obj)
        self._robot_geoms.append(geom)
        self._robot_xyz = np.vstack([self._robot_xyz, [x, y, z]])
        self._robot_radius = np.append(self._robot_radius, float(footprint.radius))
        self._dynamic_owner[id(geom)] = (True, robot_id)
        self._dynamic.registerObject(obj)
        self._dirty = True

    def add_moving(self, ob: MovingObstacle, x: float, y: float, yaw: float = 0.0) -> None:
        """Add a moving obstacle (box or cylinder standing on the floor) at a pose."""
        if ob.name in self._moving:
            raise ValueError(f"moving obstacle {ob.name!r} is already in the scene")
        shape = ob.shape
        if isinstance(shape, BoxShape):
            geom = fcl.Box(*(float(v) for v in shape.size))
            z = float(shape.size[2]) / 2
        else:
            geom = fcl.Cylinder(float(shape.radius), float(shape.height))
            z = float(shape.height) / 2
        obj = fcl.CollisionObject(geom, fcl.Transform(_yaw_matrix(yaw), np.array([x, y, z])))
        self._moving[ob.name] = (obj, z)
        half = (float(shape.size[0]) / 2, float(shape.size[1]) / 2) if isinstance(
            shape, BoxShape
        ) else (float(shape.radius), -1.0)
        self._moving_plan[ob.name] = [x, y, yaw, *half]
        self._dynamic_owner[id(geom)] = (False, ob.name)
        self._dynamic.registerObject(obj)
        self._dirty = True

    def set_robot_pose(self, robot_id: str, x: float, y: float) -> None:
        """Move a robot's centre to (x, y); its disc has no heading."""
        i = self._robot_index[robot_id]
        centre = self._robot_xyz[i]
        centre[0], centre[1] = x, y
        self._robot_objects[i].setTranslation(centre)
        self._dirty = True

    def set_robot_poses(self, xy: np.ndarray) -> None:
        """Move every robot at once: (N, 2) centres in :attr:`robot_ids` order."""
        xy = np.asarray(xy, dtype=float)
        xyz = self._robot_xyz
        if xy.shape != (len(xyz), 2):
            raise ValueError(f"expected ({len(xyz)}, 2) positions, got {xy.shape}")
        xyz[:, :2] = xy
        for obj, p in zip(self._robot_objects, xyz, strict=True):
            obj.setTranslation(p)
        self._dirty = True

    def set_moving_pose(self, name: str, x: float, y: float, yaw: float = 0.0) -> None:
        """Move a moving obstacle to (x, y) with heading ``yaw``."""
        obj, z = self._moving[name]
        self._moving_plan[name][:3] = [x, y, yaw]
        obj.setTransform(fcl.Transform(_yaw_matrix(yaw), np.array([x, y, z])))
        self._dirty = True

    def _refresh(self) -> None:
        """Refit the dynamic tree after moves, once, before a query that walks it."""
        if self._dirty:
            self._dynamic.update()
            self._dirty = False

    # ----------------------------------------------------------------------- containment

    def _inside_hollow(self, xyz: np.ndarray) -> list[tuple[int, str]]:
        """(point index, obstacle name) for points inside a polygon or mesh obstacle."""
        if not self._hollow:
            return []
        pts = xyz.reshape(-1, 3)
        near = np.all(
            (pts[:, None, :] >= self._hollow_lo) & (pts[:, None, :] <= self._hollow_hi), axis=2
        )
        return [
            (int(i), self._hollow[k].name)
            for i, k in zip(*np.nonzero(near), strict=True)
            if winding_inside(self._hollow[k].triangles, pts[i])
        ]

    # ----------------------------------------------------------------------- single queries

    def _query(
        self, radius: float, height: float, xy: Sequence[float]
    ) -> tuple[fcl.CollisionObject, fcl.Cylinder]:
        """A reusable robot cylinder of this size placed at xy, and its geometry."""
        key = (float(radius), float(height))
        entry = self._queries.get(key)
        if entry is None:
            if len(self._queries) >= _QUERY_CACHE:
                self._queries.clear()
            geom = fcl.Cylinder(*key)
            entry = (fcl.CollisionObject(geom, fcl.Transform()), geom)
            self._queries[key] = entry
        obj, geom = entry
        obj.setTranslation(np.array([xy[0], xy[1], key[1] / 2], dtype=float))
        return obj, geom

    def _fresh_collision(self) -> fcl.CollisionData:
        """The shared collision data, emptied for the next query."""
        data = self._coll_data
        data.result.is_collision = False
        data.result.contacts = []
        data.done = False
        return data

    def _collide_names(self, contacts: list) -> set[str]:
        """Static obstacle names among FCL contacts' geometries."""
        names = set()
        for c in contacts:
            name = self._static_name.get(id(c.o1)) or self._static_name.get(id(c.o2))
            if name is not None:
                names.add(name)
        return names

    def static_hits(self, radius: float, height: float, xy: Sequence[float]) -> list[str]:
        """Names (sorted) of static obstacles a robot cylinder at xy touches or penetrates.

        Touching is decided by FCL (libccd): exact grazing contact may count either way.
        """
        obj, _ = self._query(radius, height, xy)
        data = self._fresh_collision()
        self._static.collide(obj, data, fcl.defaultCollisionCallback)
        names = self._collide_names(data.result.contacts)
        centre = np.array([xy[0], xy[1], height / 2], dtype=float)
        names.update(name for _, name in self._inside_hollow(centre))
        return sorted(names)

    def nearest_static(self, radius: float, height: float, xy: Sequence[float]) -> Nearest:
        """The static obstacle nearest to a robot cylinder at xy, with distance and point."""
        if not self._static_objects:
            return Nearest(math.inf, (math.nan, math.nan), None)
        centre = np.array([xy[0], xy[1], height / 2], dtype=float)
        inside = self._inside_hollow(centre)
        if inside:
            return Nearest(0.0, (float(xy[0]), float(xy[1])), inside[0][1])
        obj, geom = self._query(radius, height, xy)
        result = self._distance(obj, self._dist_data)
        if result.min_distance <= 0:
            result = self._distance(obj, self._signed_data)
            distance = 0.0
        else:
            distance = float(result.min_distance)
        query_first = result.o1 is geom
        other = result.o2 if query_first else result.o1
        point = result.nearest_points[1 if query_first else 0]
        return Nearest(distance, (float(point[0]), float(point[1])), self._static_name[id(other)])

    def _distance(self, obj: fcl.CollisionObject, data: fcl.DistanceData) -> fcl.DistanceResult:
        """Run one distance query of ``obj`` against the static tree into reused ``data``."""
        data.done = False
        data.result.min_distance = _BIG
        self._static.distance(obj, data, fcl.defaultDistanceCallback)
        return data.result

    # ----------------------------------------------------------------------- per-tick queries

    def robot_static_distances(self) -> StaticDistances:
        """Every robot's surface distance to the nearest static obstacle, and that point.

        One FCL broadphase distance query per robot against the static tree. Robots in
        contact get distance 0; their point comes from a second, signed query (penetration
        witness) or, inside a polygon or mesh, is the robot's centre.
        """
        n = len(self._robot_objects)
        if n == 0 or not self._static_objects:
            return StaticDistances(self.robot_ids, np.full(n, np.inf), np.full((n, 2), np.nan))
        data = self._dist_data
        result = data.result
        callback = fcl.defaultDistanceCallback
        distance = self._static.distance
        dists = [0.0] * n
        pts: list[object] = [None] * n
        contacts = []
        for i, (obj, geom) in enumerate(zip(self._robot_objects, self._robot_geoms, strict=True)):
            data.done = False
            result.min_distance = _BIG
            distance(obj, data, callback)
            d = result.min_distance
            if d <= 0:
                contacts.append(i)
            dists[i] = d
            pts[i] = result.nearest_points[1] if result.o1 is geom else result.nearest_points[0]
        distances = np.array(dists)
        points = np.array(pts).reshape(n, 3)[:, :2]
        for i in contacts:
            obj, geom = self._robot_objects[i], self._robot_geoms[i]
            res = self._distance(obj, self._signed_data)
            points[i] = (res.nearest_points[1] if res.o1 is geom else res.nearest_points[0])[:2]
            distances[i] = 0.0
        if self._hollow:
            for i, _ in self._inside_hollow(self._robot_xyz):
                distances[i] = 0.0
                points[i] = self._robot_xyz[i, :2]
        return StaticDistances(self.robot_ids, distances, points)

    def robot_static_contacts(self) -> list[tuple[str, str]]:
        """(robot id, obstacle name) pairs in contact, sorted: one tree-vs-tree FCL collide."""
        self._refresh()
        data = self._fresh_collision()
        self._static.collide(self._dynamic, data, fcl.defaultCollisionCallback)
        pairs = set()
        owner, static = self._dynamic_owner, self._static_name
        for c in data.result.contacts:
            a, b = id(c.o1), id(c.o2)
            who = owner.get(a) or owner.get(b)
            if who is not None and who[0]:
                pairs.add((who[1], static.get(a) or static[b]))
        if self._hollow:
            ids = self._robot_ids
            pairs.update((ids[i], name) for i, name in self._inside_hollow(self._robot_xyz))
        return sorted(pairs)

    def robot_contacts(self) -> list[tuple[str, str]]:
        """Robot-robot and robot-moving pairs in contact, sorted; the dynamic tree's self-collide.

        A robot-robot pair is ordered by id; a robot-moving pair has the robot first.
        """
        self._refresh()
        data = self._fresh_collision()
        self._dynamic.collide(data, fcl.defaultCollisionCallback)
        pairs = set()
        owner = self._dynamic_owner
        for c in data.result.contacts:
            ra, a = owner[id(c.o1)]
            rb, b = owner[id(c.o2)]
            if ra and rb:
                pairs.add((min(a, b), max(a, b)))
            elif ra or rb:
                pairs.add((a, b) if ra else (b, a))
        return sorted(pairs)

    def min_robot_clearance(self) -> float:
        """Smallest surface distance between two robots (negative when they overlap).

        Robots are upright cylinders standing on the same floor, so their gap is exactly
        centre distance minus both radii; computed analytically over all pairs with numpy
        rather than with FCL. Infinite with fewer than two robots.
        """
        n = len(self._robot_ids)
        if n < 2:
            return math.inf
        xy = self._robot_xyz[:, :2]
        diff = xy[:, None, :] - xy[None, :, :]
        gap = np.hypot(diff[..., 0], diff[..., 1]) - (
            self._robot_radius[:, None] + self._robot_radius[None, :]
        )
        iu = np.triu_indices(n, 1)
        return float(gap[iu].min())

    def robot_clearances(self, static: np.ndarray | None = None) -> np.ndarray:
        """Each robot's surface distance to the nearest thing of any kind, (N,) in
        :attr:`robot_ids` order: static obstacles (FCL, or ``static`` when the caller has
        :meth:`robot_static_distances` already), other robots (negative when they overlap)
        and moving obstacles (0 in contact); robots, people and forklifts stand upright on
        one floor, so the last two are exact plane geometry rather than FCL queries."""
        n = len(self._robot_ids)
        if n == 0:
            return np.zeros(0)
        best = (
            np.asarray(static, dtype=float).copy()
            if static is not None
            else self.robot_static_distances().distances.copy()
        )
        if n > 1:
            xy = self._robot_xyz[:, :2]
            diff = xy[:, None, :] - xy[None, :, :]
            gap = np.hypot(diff[..., 0], diff[..., 1]) - (
                self._robot_radius[:, None] + self._robot_radius[None, :]
            )
            np.fill_diagonal(gap, np.inf)
            best = np.minimum(best, gap.min(axis=1))
        xy, r = self._robot_xyz[:, :2], self._robot_radius
        for mx, my, yaw, hx, hy in self._moving_plan.values():
            dx, dy = xy[:, 0] - mx, xy[:, 1] - my
            if hy < 0:  # an upright cylinder: exact, as for two robots
                gap = np.hypot(dx, dy) - r - hx
            else:  # an upright box: distance to its footprint rectangle
                c, s_ = math.cos(yaw), math.sin(yaw)
                lx, ly = np.abs(c * dx + s_ * dy) - hx, np.abs(-s_ * dx + c * dy) - hy
                gap = np.hypot(np.maximum(lx, 0.0), np.maximum(ly, 0.0)) - r
            best = np.minimum(best, np.maximum(gap, 0.0))
        return best
