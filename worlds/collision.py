"""One episode's robots and moving obstacles in python-fcl, over the world's static scene.

The world's static obstacles are one shared, unchanging :class:`StaticScene`; each episode
builds a :class:`CollisionScene` over it for its robots (upright cylinders standing on the
floor) and moving obstacles, in a dynamic broadphase tree of their own. Every geometry maps
back to its robot id or obstacle name. The per-tick queries (robot-to-obstacle distances,
broadphase contacts) reuse their FCL request and result objects and use FCL's compiled
callbacks.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import fcl
import numpy as np

from worlds.scenario import BoxShape, MovingObstacle, RobotFootprint
from worlds.static_scene import BIG, StaticScene, yaw_matrix


class StaticDistances(NamedTuple):
    """Every robot's clearance to the static obstacles: the potential field's rho."""

    ids: list[str]
    distances: np.ndarray  # (N,) metres, 0 on contact, inf without obstacles
    points: np.ndarray  # (N, 2) nearest point on an obstacle, NaN without obstacles


class CollisionScene:
    """Robots and moving obstacles of one episode, with the per-tick queries against each
    other and the world's static scene."""

    def __init__(self, static: StaticScene) -> None:
        """An empty dynamic tree over ``static`` (which it never changes)."""
        self.static = static
        self._dynamic = fcl.DynamicAABBTreeCollisionManager()
        self._dynamic.setup()
        self._dirty = False
        self._dynamic_owner: dict[int, tuple[bool, str]] = {}  # id(geometry) -> (robot?, name)
        self._robot_ids: list[str] = []
        self._robot_index: dict[str, int] = {}
        self._robot_objects: list[fcl.CollisionObject] = []
        self._robot_geoms: list[fcl.CollisionGeometry] = []
        self._robot_xyz = np.zeros((0, 3))  # centres; z is half the robot's height
        #: Per robot, its centre at its last static distance query and that query's answer.
        self._static_seen: list[tuple[list[float], float, object] | None] = []
        self._robot_radius = np.zeros(0)
        self._moving: dict[str, tuple[fcl.CollisionObject, float]] = {}  # name -> (obj, centre z)
        # name -> [x, y, yaw, half x, half y] of a box, or [x, y, yaw, radius, -1] of a cylinder
        self._moving_plan: dict[str, list[float]] = {}
        self._dist_data = fcl.DistanceData(
            fcl.DistanceRequest(enable_nearest_points=True), fcl.DistanceResult()
        )

    # ----------------------------------------------------------------------- membership

    @property
    def static_names(self) -> list[str]:
        """Names of the static obstacles, in the order they were given."""
        return self.static.names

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
        obj = fcl.CollisionObject(geom, fcl.Transform(yaw_matrix(yaw), np.array([x, y, z])))
        self._moving[ob.name] = (obj, z)
        half = (
            (float(shape.size[0]) / 2, float(shape.size[1]) / 2)
            if isinstance(shape, BoxShape)
            else (float(shape.radius), -1.0)
        )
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
        moved = np.flatnonzero((xyz[:, :2] != xy).any(axis=1)).tolist()
        if not moved:
            return
        xyz[:, :2] = xy
        objects = self._robot_objects
        for i in moved:
            objects[i].setTranslation(xyz[i])
        self._dirty = True

    def set_moving_pose(self, name: str, x: float, y: float, yaw: float = 0.0) -> None:
        """Move a moving obstacle to (x, y) with heading ``yaw``."""
        obj, z = self._moving[name]
        self._moving_plan[name][:3] = [x, y, yaw]
        obj.setTransform(fcl.Transform(yaw_matrix(yaw), np.array([x, y, z])))
        self._dirty = True

    def _refresh(self) -> None:
        """Refit the dynamic tree after moves, once, before a query that walks it."""
        if self._dirty:
            self._dynamic.update()
            self._dirty = False

    # ----------------------------------------------------------------------- per-tick queries

    def robot_static_distances(self) -> StaticDistances:
        """Every robot's surface distance to the nearest static obstacle, and that point.

        One FCL broadphase distance query per robot against the static tree, made again only
        for robots that moved since their last one (a robot waiting in a queue keeps its
        answer: the static tree never changes). Robots in contact get distance 0; their point
        comes from a second, signed query (penetration witness) or, inside a polygon or mesh,
        is the robot's centre.
        """
        n = len(self._robot_objects)
        static = self.static
        if n == 0 or static.empty:
            return StaticDistances(self.robot_ids, np.full(n, np.inf), np.full((n, 2), np.nan))
        data = self._dist_data
        result = data.result
        callback = fcl.defaultDistanceCallback
        distance = static.tree.distance
        dists = [0.0] * n
        pts: list[object] = [None] * n
        contacts = []
        seen = self._static_seen
        seen.extend([None] * (n - len(seen)))
        xy = self._robot_xyz[:, :2].tolist()
        for i, (obj, geom) in enumerate(zip(self._robot_objects, self._robot_geoms, strict=True)):
            last = seen[i]
            if last is not None and last[0] == xy[i]:
                dists[i], pts[i] = last[1], last[2]
                continue
            data.done = False
            result.min_distance = BIG
            distance(obj, data, callback)
            d = result.min_distance
            dists[i] = d
            pts[i] = result.nearest_points[1] if result.o1 is geom else result.nearest_points[0]
            if d <= 0:
                contacts.append(i)
                seen[i] = None
            else:
                seen[i] = (xy[i], d, pts[i])
        distances = np.array(dists)
        points = np.array(pts).reshape(n, 3)[:, :2]
        for i in contacts:
            obj, geom = self._robot_objects[i], self._robot_geoms[i]
            res = static.distance(obj, signed=True)
            points[i] = (res.nearest_points[1] if res.o1 is geom else res.nearest_points[0])[:2]
            distances[i] = 0.0
        if static.has_hollow:
            for i, _ in static.inside_hollow(self._robot_xyz):
                distances[i] = 0.0
                points[i] = self._robot_xyz[i, :2]
        return StaticDistances(self.robot_ids, distances, points)

    def robot_static_contacts(self) -> list[tuple[str, str]]:
        """(robot id, obstacle name) pairs in contact, sorted: one tree-vs-tree FCL collide."""
        self._refresh()
        static = self.static
        data = static.fresh_collision()
        static.tree.collide(self._dynamic, data, fcl.defaultCollisionCallback)
        pairs = set()
        owner = self._dynamic_owner
        for c in data.result.contacts:
            who = owner.get(id(c.o1)) or owner.get(id(c.o2))
            if who is not None and who[0]:
                pairs.add((who[1], static.name_of(c.o1) or static.name_of(c.o2)))
        if static.has_hollow:
            ids = self._robot_ids
            pairs.update((ids[i], name) for i, name in static.inside_hollow(self._robot_xyz))
        return sorted(pairs)

    def robot_contacts(self) -> list[tuple[str, str]]:
        """Robot-robot and robot-moving pairs in contact, sorted; the dynamic tree's self-collide.

        A robot-robot pair is ordered by id; a robot-moving pair has the robot first.
        """
        self._refresh()
        data = self.static.fresh_collision()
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
