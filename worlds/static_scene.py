"""A world's static obstacles in python-fcl: built once, shared by every episode of it.

Static obstacles live in one FCL broadphase tree (boxes as ``fcl.Box``, cylinders as
``fcl.Cylinder``, polygons and meshes as ``fcl.BVHModel``); every geometry maps back to its
obstacle name. Robots and moving obstacles are not here: each episode keeps them in its own
:class:`worlds.collision.CollisionScene` over this one, so a world carries nothing from one
episode into the next.

A BVH model is a surface: a robot wholly inside a polygon or mesh obstacle touches no triangle.
Such obstacles are therefore also tested for containing the robot's centre (a generalised
winding number), which makes every obstacle behave as a solid.
"""

from __future__ import annotations

import math
import sys
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import fcl
import numpy as np
import trimesh

from worlds.scenario import BoxShape, CylinderShape, StaticObstacle
from worlds.shapes import obstacle_mesh

#: The "no distance yet" start of a distance query.
BIG = sys.float_info.max
#: Most contacts one collide query collects (robots and obstacles meet in few places).
MAX_CONTACTS = 1 << 20
#: Query cylinders kept, one per robot size asked about.
_QUERY_CACHE = 64


@dataclass(frozen=True)
class Nearest:
    """The closest static obstacle to a robot disc: surface distance (0 on contact), the
    point on the obstacle in metres, and its name (None when there are no obstacles)."""

    distance: float
    point: tuple[float, float]
    name: str | None


@dataclass(frozen=True)
class _Hollow:
    """A BVH obstacle's triangles and bounds, for the robot-centre containment test."""

    name: str
    triangles: np.ndarray  # (F, 3, 3)
    lo: np.ndarray  # (3,)
    hi: np.ndarray  # (3,)


def yaw_matrix(yaw: float) -> np.ndarray:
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


class StaticScene:
    """The static obstacles in one FCL tree, with the single-robot queries checks need."""

    def __init__(
        self,
        obstacles: Sequence[StaticObstacle] = (),
        meshes: Mapping[str, trimesh.Trimesh] | None = None,
    ) -> None:
        """Build the tree; ``meshes`` may hold world-frame meshes by obstacle name."""
        self.tree = fcl.DynamicAABBTreeCollisionManager()
        self._objects: list[fcl.CollisionObject] = []
        self._name: dict[int, str] = {}  # id(geometry) -> obstacle name
        hollow: list[_Hollow] = []
        for ob in obstacles:
            geom, tf, mesh = _static_geometry(ob, meshes)
            obj = fcl.CollisionObject(geom, tf)
            self._objects.append(obj)
            self._name[id(geom)] = ob.name
            if mesh is not None:
                tris = np.asarray(mesh.triangles, dtype=float)
                hollow.append(_Hollow(ob.name, tris, tris.min(axis=(0, 1)), tris.max(axis=(0, 1))))
        self.tree.registerObjects(self._objects)
        self.tree.setup()
        self._hollow = hollow
        self._hollow_lo = np.array([h.lo for h in hollow]).reshape(-1, 3)
        self._hollow_hi = np.array([h.hi for h in hollow]).reshape(-1, 3)
        self._dist_data = fcl.DistanceData(
            fcl.DistanceRequest(enable_nearest_points=True), fcl.DistanceResult()
        )
        self._signed_data = fcl.DistanceData(
            fcl.DistanceRequest(enable_nearest_points=True, enable_signed_distance=True),
            fcl.DistanceResult(),
        )
        self._coll_data = fcl.CollisionData(
            fcl.CollisionRequest(num_max_contacts=MAX_CONTACTS), fcl.CollisionResult()
        )
        self._queries: dict[tuple[float, float], tuple[fcl.CollisionObject, fcl.Cylinder]] = {}

    @property
    def names(self) -> list[str]:
        """Names of the static obstacles, in the order they were given."""
        return list(self._name.values())

    @property
    def empty(self) -> bool:
        """True when there are no static obstacles."""
        return not self._objects

    @property
    def has_hollow(self) -> bool:
        """True when some obstacle is a surface (polygon or mesh) needing the centre test."""
        return bool(self._hollow)

    def name_of(self, geometry: object) -> str | None:
        """The obstacle a geometry of this tree belongs to (None for any other geometry)."""
        return self._name.get(id(geometry))

    def inside_hollow(self, xyz: np.ndarray) -> list[tuple[int, str]]:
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

    def fresh_collision(self) -> fcl.CollisionData:
        """The shared collision data, emptied for the next query."""
        data = self._coll_data
        data.result.is_collision = False
        data.result.contacts = []
        data.done = False
        return data

    def distance(self, obj: fcl.CollisionObject, signed: bool = False) -> fcl.DistanceResult:
        """One distance query of ``obj`` against the tree, into reused data (signed: with
        the penetration witness, for objects in contact)."""
        data = self._signed_data if signed else self._dist_data
        data.done = False
        data.result.min_distance = BIG
        self.tree.distance(obj, data, fcl.defaultDistanceCallback)
        return data.result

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

    def static_hits(self, radius: float, height: float, xy: Sequence[float]) -> list[str]:
        """Names (sorted) of static obstacles a robot cylinder at xy touches or penetrates.

        Touching is decided by FCL (libccd): exact grazing contact may count either way.
        """
        obj, _ = self._query(radius, height, xy)
        data = self.fresh_collision()
        self.tree.collide(obj, data, fcl.defaultCollisionCallback)
        names = {n for c in data.result.contacts if (n := self.name_of(c.o1) or self.name_of(c.o2))}
        centre = np.array([xy[0], xy[1], height / 2], dtype=float)
        names.update(name for _, name in self.inside_hollow(centre))
        return sorted(names)

    def nearest_static(self, radius: float, height: float, xy: Sequence[float]) -> Nearest:
        """The static obstacle nearest to a robot cylinder at xy, with distance and point."""
        if not self._objects:
            return Nearest(math.inf, (math.nan, math.nan), None)
        centre = np.array([xy[0], xy[1], height / 2], dtype=float)
        inside = self.inside_hollow(centre)
        if inside:
            return Nearest(0.0, (float(xy[0]), float(xy[1])), inside[0][1])
        obj, geom = self._query(radius, height, xy)
        result = self.distance(obj)
        if result.min_distance <= 0:
            result = self.distance(obj, signed=True)
            distance = 0.0
        else:
            distance = float(result.min_distance)
        query_first = result.o1 is geom
        other = result.o2 if query_first else result.o1
        point = result.nearest_points[1 if query_first else 0]
        return Nearest(distance, (float(point[0]), float(point[1])), self._name[id(other)])


def _static_geometry(
    ob: StaticObstacle, meshes: Mapping[str, trimesh.Trimesh] | None
) -> tuple[fcl.CollisionGeometry, fcl.Transform, trimesh.Trimesh | None]:
    """The FCL geometry and placement of one obstacle, and its mesh when it is a BVH."""
    shape, pose = ob.shape, ob.pose
    if isinstance(shape, BoxShape):
        sx, sy, sz = (float(v) for v in shape.size)
        tf = fcl.Transform(yaw_matrix(pose.yaw), np.array([pose.x, pose.y, sz / 2]))
        return fcl.Box(sx, sy, sz), tf, None
    if isinstance(shape, CylinderShape):
        tf = fcl.Transform(np.array([pose.x, pose.y, shape.height / 2]))
        return fcl.Cylinder(float(shape.radius), float(shape.height)), tf, None
    mesh = meshes.get(ob.name) if meshes is not None else None
    if mesh is None:
        mesh = obstacle_mesh(ob)
    return _bvh(mesh), fcl.Transform(), mesh
