"""The PyBullet simulation of a world: the one owner of a physics client in Aisle.

A :class:`Sim` holds one PyBullet client (DIRECT, or GUI to watch) with a ground plane, the
world's static obstacles as one concave triangle-mesh body, robots loaded from their URDFs and
moving obstacles as kinematic (massless, teleported) boxes and cylinders. Every call passes
the client id, so several simulations can live in one process.

Two drive modes: ``"kinematic"`` (no gravity, no robot-floor contact; the caller integrates
the unicycle and sets each robot's pose and velocity) and ``"wheels"`` (gravity on; velocity
motors on the two wheel joints drive the robot and PyBullet says where it went). The lidar is
one batched ray cast for many robots; contacts are reported for cross-checking only, as FCL
stays the authority on collisions. Bodies that overlap push apart when physics steps, in
either mode; in the kinematic mode the caller's next pose wins.
"""

from __future__ import annotations

import contextlib
import importlib
import math
import os
import weakref
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from itertools import pairwise
from types import MappingProxyType, TracebackType
from typing import Literal

import numpy as np

from robots.kinematics import Command
from robots.lidar import Scan
from robots.spec import RobotSpec
from robots.urdf_paths import WHEEL_JOINTS, WheelGeometry, urdf_path, wheel_geometry
from worlds.errors import AisleError
from worlds.scenario import BoxShape, CylinderShape, MovingObstacle, Pose2D
from worlds.world import World


def _quiet_import(name: str):
    """Import a module with file descriptor 2 closed off: pybullet prints its build time to
    stderr on import, which would land in every user's terminal and CI log."""
    saved, devnull = os.dup(2), os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, 2)
        return importlib.import_module(name)
    finally:
        os.dup2(saved, 2)
        os.close(saved)
        os.close(devnull)


pb = _quiet_import("pybullet")

DriveMode = Literal["kinematic", "wheels"]

#: Names of the two bodies every simulation has, beside robots and moving obstacles.
STATIC = "static"
FLOOR = "floor"
FENCE = "floor_edge"
#: The low wall along the floor's edge: thickness and height (m).
FENCE_THICKNESS = 0.05
FENCE_HEIGHT = 0.5
#: Rays start this far (m) outside the scanning robot's radius, so they never hit it.
RAY_START_GAP = 0.02
#: Most rays PyBullet casts in one batch: one fewer than its stated limit, as a batch of
#: exactly MAX_RAY_INTERSECTION_BATCH_SIZE rays silently comes back one result short.
RAY_BATCH = int(pb.MAX_RAY_INTERSECTION_BATCH_SIZE) - 1
GRAVITY = 9.81
#: Contact points closer than this (m) count as touching; Bullet also keeps near misses.
CONTACT_DEPTH = 1e-4
#: Collision groups: robots meet everything, the other bodies meet robots only.
_ROBOT_GROUP, _ROBOT_MASK = 1, -1
#: Without physics contacts a robot is in a group of its own that only rays (Bullet's default
#: filter group, 1) test against: it collides with nothing but is still seen by every lidar.
_RAYS_ONLY_GROUP, _RAYS_ONLY_MASK = 4, 1
_SCENERY_GROUP, _SCENERY_MASK = 2, 1

_STATIC_RGBA = (0.62, 0.58, 0.52, 1.0)
_MOVING_RGBA = (0.9, 0.5, 0.1, 1.0)
_FLOOR_RGBA = (0.85, 0.85, 0.85, 1.0)
_FENCE_RGBA = (0.95, 0.8, 0.1, 1.0)
_FLOOR_FRICTION = 1.0
_WHEELS_DAMPING = 0.04  # PyBullet's default


class SimError(AisleError):
    """Misuse of the simulation: an unknown or repeated name, a wrong mode, a closed client."""


@dataclass(frozen=True)
class _Robot:
    """A loaded robot: body, spec, wheels, wheel joints, links with shapes, centre of mass."""

    body: int
    spec: RobotSpec
    wheels: WheelGeometry
    joints: tuple[int, int]
    links: tuple[int, ...]  # links with a collision shape, -1 for the base
    com: tuple[float, float, float]  # the base's centre of mass in its URDF frame


def _quaternion(yaw: float) -> tuple[float, float, float, float]:
    """The quaternion (x, y, z, w) of a turn by ``yaw`` about z."""
    return (0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2))


def _yaw(q: Sequence[float]) -> float:
    """The heading of a quaternion (x, y, z, w): its rotation about z."""
    x, y, z, w = q
    return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def _rotate(q: Sequence[float], v: Sequence[float]) -> tuple[float, float, float]:
    """Vector ``v`` turned by quaternion ``q`` (x, y, z, w); plain floats, as it runs per call."""
    x, y, z, w = q
    vx, vy, vz = v
    tx, ty, tz = 2.0 * (y * vz - z * vy), 2.0 * (z * vx - x * vz), 2.0 * (x * vy - y * vx)
    return (
        vx + w * tx + (y * tz - z * ty),
        vy + w * ty + (z * tx - x * tz),
        vz + w * tz + (x * ty - y * tx),
    )


def _set_groups(client: int, body: int, links: Sequence[int], group: int, mask: int) -> None:
    """Put a body's links in a collision group; this also drops their cached contacts.

    Bullet keeps a contact point while the bodies move along its normal, so a body that is
    teleported away from a contact would otherwise carry it along, ever deeper; re-filing the
    body in the broadphase discards its contact manifolds.
    """
    for link in links:
        pb.setCollisionFilterGroupMask(body, link, group, mask, physicsClientId=client)


def _disconnect(client: int) -> None:
    """Disconnect a client that may already be gone."""
    with contextlib.suppress(pb.error):
        pb.disconnect(physicsClientId=client)


class Sim:
    """One PyBullet client with a world's floor, static mesh, robots and moving obstacles."""

    def __init__(
        self,
        world: World,
        gui: bool = False,
        physics_dt: float = 1.0 / 240.0,
        drive: DriveMode = "kinematic",
        contacts: bool = True,
        fence: bool = True,
    ) -> None:
        """Connect, set the step and gravity, and load the floor and the static mesh.

        With ``contacts`` off (kinematic drive only) robots take part in no physics contact:
        rays still see them, FCL remains the judge of collisions, and a physics step no longer
        pays for the robots' contact manifolds with the static mesh.
        """
        if drive not in ("kinematic", "wheels"):
            raise SimError(f"drive must be 'kinematic' or 'wheels', got {drive!r}")
        if not (math.isfinite(physics_dt) and physics_dt > 0):
            raise SimError(f"physics_dt must be positive, got {physics_dt}")
        if not contacts and drive != "kinematic":
            raise SimError("robots need physics contacts in the wheels drive")
        client = pb.connect(pb.GUI if gui else pb.DIRECT)
        if client < 0:
            raise SimError(f"cannot start a PyBullet {'GUI' if gui else 'DIRECT'} client")
        self._client = client
        self._finalizer = weakref.finalize(self, _disconnect, client)
        self.world = world
        self.drive: DriveMode = drive
        self.physics_dt = float(physics_dt)
        self.contacts = bool(contacts)
        self._robot_filter = (
            (_ROBOT_GROUP, _ROBOT_MASK) if contacts else (_RAYS_ONLY_GROUP, _RAYS_ONLY_MASK)
        )
        self._bodies: dict[str, int] = {}
        self._names: dict[int, str] = {}
        self._robots: dict[str, _Robot] = {}
        self._moving: dict[str, tuple[int, float]] = {}  # name -> (body, centre height)
        pb.setPhysicsEngineParameter(fixedTimeStep=self.physics_dt, physicsClientId=client)
        pb.setGravity(0.0, 0.0, -GRAVITY if drive == "wheels" else 0.0, physicsClientId=client)
        self._floor = self._add_floor()
        if fence:
            self._add_fence()
        if world.static_mesh is not None:
            self._add_static()
        if gui:
            self._aim_camera()

    # ----------------------------------------------------------------------- lifetime

    def __enter__(self) -> Sim:
        """The simulation itself; it is closed on leaving the block."""
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        """Close the client."""
        self.close()

    def close(self) -> None:
        """Disconnect the client; closing again does nothing."""
        self._finalizer()

    @property
    def closed(self) -> bool:
        """True once :meth:`close` has run."""
        return not self._finalizer.alive

    @property
    def client_id(self) -> int:
        """The PyBullet client id (SimError once closed)."""
        if not self._finalizer.alive:
            raise SimError("the simulation is closed")
        return self._client

    @property
    def body_ids(self) -> Mapping[str, int]:
        """PyBullet body id by name: robot ids, moving obstacle names, "static", "floor"."""
        return MappingProxyType(dict(self._bodies))

    # ----------------------------------------------------------------------- building

    def _register(self, name: str, body: int) -> int:
        """Remember a body under its name."""
        self._bodies[name] = body
        self._names[body] = name
        return body

    def _check_new(self, name: str) -> None:
        """SimError when the name is taken."""
        if name in self._bodies:
            raise SimError(f"a body called {name!r} is already in the simulation")

    def _add_floor(self) -> int:
        """An infinite ground plane at z = 0, drawn as the floor rectangle."""
        c = self._client
        w, h = self.world.scenario.floor.size
        shape = pb.createCollisionShape(pb.GEOM_PLANE, physicsClientId=c)
        visual = pb.createVisualShape(
            pb.GEOM_BOX,
            halfExtents=(w / 2, h / 2, 0.0005),
            visualFramePosition=(w / 2, h / 2, -0.0005),
            rgbaColor=_FLOOR_RGBA,
            physicsClientId=c,
        )
        body = pb.createMultiBody(0.0, shape, visual, physicsClientId=c)
        pb.changeDynamics(body, -1, lateralFriction=_FLOOR_FRICTION, physicsClientId=c)
        _set_groups(c, body, (-1,), _SCENERY_GROUP, _SCENERY_MASK)
        return self._register(FLOOR, body)

    def _add_fence(self) -> int:
        """The floor's edge as a low wall just outside it, one static body of four boxes:
        the floor ends there, so lidars see it (as the 2-D lidar model's edge segments do)
        and wheeled robots stop at it."""
        c = self._client
        w, h = self.world.scenario.floor.size
        t, z = FENCE_THICKNESS, FENCE_HEIGHT
        boxes = [
            ((w / 2 + t, t / 2, z / 2), (w / 2, -t / 2, z / 2)),
            ((w / 2 + t, t / 2, z / 2), (w / 2, h + t / 2, z / 2)),
            ((t / 2, h / 2 + t, z / 2), (-t / 2, h / 2, z / 2)),
            ((t / 2, h / 2 + t, z / 2), (w + t / 2, h / 2, z / 2)),
        ]
        halves = [half for half, _ in boxes]
        centres = [centre for _, centre in boxes]
        shape = pb.createCollisionShapeArray(
            [pb.GEOM_BOX] * 4, halfExtents=halves, collisionFramePositions=centres,
            physicsClientId=c,
        )  # fmt: skip
        visual = pb.createVisualShapeArray(
            [pb.GEOM_BOX] * 4, halfExtents=halves, visualFramePositions=centres,
            rgbaColors=[_FENCE_RGBA] * 4, physicsClientId=c,
        )  # fmt: skip
        body = pb.createMultiBody(0.0, shape, visual, physicsClientId=c)
        _set_groups(c, body, (-1,), _SCENERY_GROUP, _SCENERY_MASK)
        return self._register(FENCE, body)

    def _add_static(self) -> int:
        """The world's merged static mesh as one massless concave triangle-mesh body."""
        c, mesh = self._client, self.world.static_mesh
        assert mesh is not None
        vertices = np.asarray(mesh.vertices, dtype=float).tolist()
        indices = np.asarray(mesh.faces, dtype=int).reshape(-1).tolist()
        shape = pb.createCollisionShape(
            pb.GEOM_MESH,
            vertices=vertices,
            indices=indices,
            flags=pb.GEOM_FORCE_CONCAVE_TRIMESH,
            physicsClientId=c,
        )
        visual = pb.createVisualShape(
            pb.GEOM_MESH,
            vertices=vertices,
            indices=indices,
            rgbaColor=_STATIC_RGBA,
            physicsClientId=c,
        )
        body = pb.createMultiBody(0.0, shape, visual, physicsClientId=c)
        _set_groups(c, body, (-1,), _SCENERY_GROUP, _SCENERY_MASK)
        return self._register(STATIC, body)

    def _aim_camera(self) -> None:
        """Look down on the middle of the floor from far enough to see all of it."""
        w, h = self.world.scenario.floor.size
        pb.resetDebugVisualizerCamera(
            max(w, h) * 0.9, 0.0, -60.0, (w / 2, h / 2, 0.0), physicsClientId=self._client
        )

    def add_robot(self, robot_id: str, spec: RobotSpec, pose: Pose2D) -> int:
        """Load the spec's URDF standing at ``pose``; returns its body id."""
        c = self.client_id
        self._check_new(robot_id)
        path, wheels = urdf_path(spec.name), wheel_geometry(spec.name)
        body = pb.loadURDF(
            str(path),
            basePosition=(pose.x, pose.y, 0.0),
            baseOrientation=_quaternion(pose.yaw),
            flags=pb.URDF_USE_INERTIA_FROM_FILE | pb.URDF_USE_IMPLICIT_CYLINDER,
            physicsClientId=c,
        )
        by_name = {
            pb.getJointInfo(body, j, physicsClientId=c)[1].decode(): j
            for j in range(pb.getNumJoints(body, physicsClientId=c))
        }
        joints = (by_name[WHEEL_JOINTS[0]], by_name[WHEEL_JOINTS[1]])
        links = tuple(
            link
            for link in range(-1, len(by_name))
            if pb.getCollisionShapeData(body, link, physicsClientId=c)
        )
        _set_groups(c, body, links, *self._robot_filter)
        # A robot at rest must wake when its motors get a new target; a kinematic one keeps
        # the velocity it is given between poses.
        damping = 0.0 if self.drive == "kinematic" else _WHEELS_DAMPING
        pb.changeDynamics(
            body,
            -1,
            activationState=pb.ACTIVATION_STATE_DISABLE_SLEEPING,
            linearDamping=damping,
            angularDamping=damping,
            physicsClientId=c,
        )
        cx, cy, cz = pb.getDynamicsInfo(body, -1, physicsClientId=c)[3]
        # Kinematic robots float: no floor contact and free wheels. Wheeled ones brake.
        force = wheels.max_torque if self.drive == "wheels" else 0.0
        pb.setJointMotorControlArray(
            body,
            joints,
            pb.VELOCITY_CONTROL,
            targetVelocities=(0.0, 0.0),
            forces=(force, force),
            physicsClientId=c,
        )
        if self.drive == "kinematic":
            for link in links:
                pb.setCollisionFilterPair(body, self._floor, link, -1, 0, physicsClientId=c)
        self._robots[robot_id] = _Robot(body, spec, wheels, joints, links, (cx, cy, cz))
        return self._register(robot_id, body)

    def add_moving(self, ob: MovingObstacle, pose: Pose2D) -> int:
        """A kinematic box or cylinder for a moving obstacle, standing at ``pose``."""
        c = self.client_id
        self._check_new(ob.name)
        shape = ob.shape
        if isinstance(shape, BoxShape):
            half = tuple(float(v) / 2 for v in shape.size)
            collision = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=half, physicsClientId=c)
            visual = pb.createVisualShape(
                pb.GEOM_BOX, halfExtents=half, rgbaColor=_MOVING_RGBA, physicsClientId=c
            )
            z = half[2]
        elif isinstance(shape, CylinderShape):
            r, h = float(shape.radius), float(shape.height)
            collision = pb.createCollisionShape(
                pb.GEOM_CYLINDER, radius=r, height=h, physicsClientId=c
            )
            visual = pb.createVisualShape(
                pb.GEOM_CYLINDER, radius=r, length=h, rgbaColor=_MOVING_RGBA, physicsClientId=c
            )
            z = h / 2
        else:
            raise SimError(f"moving obstacle {ob.name!r} must be a box or a cylinder")
        body = pb.createMultiBody(
            0.0,
            collision,
            visual,
            basePosition=(pose.x, pose.y, z),
            baseOrientation=_quaternion(pose.yaw),
            physicsClientId=c,
        )
        _set_groups(c, body, (-1,), _SCENERY_GROUP, _SCENERY_MASK)
        self._moving[ob.name] = (body, z)
        return self._register(ob.name, body)

    # ----------------------------------------------------------------------- poses

    def _robot(self, robot_id: str) -> _Robot:
        """The loaded robot called ``robot_id`` (SimError when there is none)."""
        robot = self._robots.get(robot_id)
        if robot is None:
            raise SimError(f"no robot {robot_id!r} in the simulation")
        return robot

    def set_robot_pose(self, robot_id: str, pose: Pose2D, velocity: Command | None = None) -> None:
        """Put a robot at ``pose`` moving as the unicycle ``velocity`` (at rest when None).

        Contacts cached at the old pose are dropped; in the wheels mode the wheels spin to match.
        """
        c, robot = self.client_id, self._robot(robot_id)
        q = _quaternion(pose.yaw)
        arm = _rotate(q, robot.com)
        pb.resetBasePositionAndOrientation(
            robot.body, (pose.x + arm[0], pose.y + arm[1], arm[2]), q, physicsClientId=c
        )
        if self.contacts:
            _set_groups(c, robot.body, robot.links, _ROBOT_GROUP, _ROBOT_MASK)
        v, omega = (0.0, 0.0) if velocity is None else (velocity.v, velocity.omega)
        cy, sy = math.cos(pose.yaw), math.sin(pose.yaw)
        linear = (v * cy - omega * arm[1], v * sy + omega * arm[0], 0.0)
        pb.resetBaseVelocity(robot.body, linear, (0.0, 0.0, omega), physicsClientId=c)
        if self.drive == "wheels":
            for joint, speed in zip(robot.joints, self._wheel_speeds(robot, v, omega), strict=True):
                pb.resetJointState(robot.body, joint, 0.0, speed, physicsClientId=c)

    def remove_robot(self, robot_id: str) -> None:
        """Take a robot's body out of the world (it left the floor): nothing sees it after."""
        robot = self._robot(robot_id)
        pb.removeBody(robot.body, physicsClientId=self.client_id)
        del self._robots[robot_id]
        body = self._bodies.pop(robot_id)
        self._names.pop(body, None)

    def set_moving_pose(self, name: str, pose: Pose2D) -> None:
        """Teleport a moving obstacle to ``pose``."""
        c = self.client_id
        entry = self._moving.get(name)
        if entry is None:
            raise SimError(f"no moving obstacle {name!r} in the simulation")
        body, z = entry
        pb.resetBasePositionAndOrientation(
            body, (pose.x, pose.y, z), _quaternion(pose.yaw), physicsClientId=c
        )
        _set_groups(c, body, (-1,), _SCENERY_GROUP, _SCENERY_MASK)

    def robot_pose(self, robot_id: str) -> Pose2D:
        """Where PyBullet has the robot: its URDF frame's floor position and heading."""
        c, robot = self.client_id, self._robot(robot_id)
        position, q = pb.getBasePositionAndOrientation(robot.body, physicsClientId=c)
        arm = _rotate(q, robot.com)
        return Pose2D(position[0] - arm[0], position[1] - arm[1], _yaw(q))

    def robot_velocity(self, robot_id: str) -> Command:
        """The robot's unicycle velocity as PyBullet has it: speed along heading, turn rate."""
        c, robot = self.client_id, self._robot(robot_id)
        _, q = pb.getBasePositionAndOrientation(robot.body, physicsClientId=c)
        (vx, vy, _), (wx, wy, wz) = pb.getBaseVelocity(robot.body, physicsClientId=c)
        ax, ay, az = _rotate(q, robot.com)
        # The frame origin's velocity: the centre of mass's, less omega x arm.
        ox, oy = vx - (wy * az - wz * ay), vy - (wz * ax - wx * az)
        yaw = _yaw(q)
        return Command(ox * math.cos(yaw) + oy * math.sin(yaw), wz)

    # ----------------------------------------------------------------------- driving

    @staticmethod
    def _wheel_speeds(robot: _Robot, v: float, omega: float) -> tuple[float, float]:
        """Left and right wheel rates (rad/s) of a unicycle command."""
        half = 0.5 * omega * robot.wheels.track
        return ((v - half) / robot.wheels.radius, (v + half) / robot.wheels.radius)

    def command_wheels(self, robot_id: str, cmd: Command) -> None:
        """Set the wheel motors' target rates to drive ``cmd`` (wheels mode only)."""
        c, robot = self.client_id, self._robot(robot_id)
        if self.drive != "wheels":
            raise SimError(f"command_wheels needs drive='wheels', not {self.drive!r}")
        if not (math.isfinite(cmd.v) and math.isfinite(cmd.omega)):
            raise SimError(f"robot {robot_id!r}: command must be finite, got {cmd}")
        force = robot.wheels.max_torque
        pb.setJointMotorControlArray(
            robot.body,
            robot.joints,
            pb.VELOCITY_CONTROL,
            targetVelocities=self._wheel_speeds(robot, cmd.v, cmd.omega),
            forces=(force, force),
            physicsClientId=c,
        )

    def step(self, n: int = 1) -> None:
        """Advance physics by ``n`` steps of ``physics_dt``."""
        c = self.client_id
        if isinstance(n, bool) or not isinstance(n, int) or n < 0:
            raise SimError(f"step count must be a non-negative integer, got {n!r}")
        for _ in range(n):
            pb.stepSimulation(physicsClientId=c)

    # ----------------------------------------------------------------------- sensing

    def scan(
        self,
        robot_ids: Sequence[str],
        specs: Sequence[RobotSpec],
        poses: Sequence[Pose2D],
        num_threads: int = 1,
    ) -> list[Scan]:
        """Every listed robot's lidar sweep from its pose, in one batched ray cast.

        Beam k of a robot points at ``yaw + k * 2 pi / beams`` at the lidar's mount height; its
        ray runs from ``radius + RAY_START_GAP`` to ``lidar.range`` from the centre, so the robot
        never sees itself (nor anything closer than that). Ranges are from the centre, inf
        without a hit. ``num_threads`` goes to PyBullet (0 lets Bullet choose).
        """
        c = self.client_id
        if not len(robot_ids) == len(specs) == len(poses):
            raise SimError(
                f"scan needs one spec and pose per robot, got {len(robot_ids)} ids, "
                f"{len(specs)} specs and {len(poses)} poses"
            )
        for robot_id in robot_ids:
            self._robot(robot_id)
        if not robot_ids:
            return []
        rays = _Rays.of(robot_ids, specs, poses)
        n = len(rays.starts)
        answers = np.empty((n, 2))  # (hit body id, hit fraction) per ray
        for lo in range(0, n, RAY_BATCH):
            hi = min(lo + RAY_BATCH, n)
            results = pb.rayTestBatch(
                rays.starts[lo:hi],  # numpy rows: faster than building lists of them
                rays.ends[lo:hi],
                numThreads=num_threads,
                physicsClientId=c,
            )
            if len(results) != hi - lo:
                raise SimError(f"PyBullet answered {len(results)} of {hi - lo} rays")
            answers[lo:hi] = [(r[0], r[2]) for r in results]
        return rays.scans(answers[:, 0] >= 0, answers[:, 1])

    # ----------------------------------------------------------------------- contacts

    def _rank(self, name: str) -> tuple[int, str]:
        """Order of names in a pair: robots, then moving obstacles, then the static mesh."""
        if name in self._robots:
            return (0, name)
        return (1, name) if name in self._moving else (2, name)

    def contact_pairs(self) -> list[tuple[str, str]]:
        """Pairs of bodies touching now, sorted, floor contacts left out.

        Robot ids come first in a pair (two robots by id), then moving obstacle names, then
        "static". Bullet reports no contact between two massless bodies, so moving obstacles
        touching the static mesh or each other are not seen; FCL is the authority.
        """
        c = self.client_id
        pb.performCollisionDetection(physicsClientId=c)
        pairs = set()
        names, floor = self._names, self._floor
        for point in pb.getContactPoints(physicsClientId=c):
            a, b, depth = point[1], point[2], point[8]
            if a == b or floor in (a, b) or depth > CONTACT_DEPTH:
                continue
            first, second = sorted((names[a], names[b]), key=self._rank)
            pairs.add((first, second))
        return sorted(pairs, key=lambda p: (self._rank(p[0]), self._rank(p[1])))


@dataclass(frozen=True)
class _Rays:
    """Every listed robot's beams as one batch of rays, and how to cut the answers per robot."""

    offsets: np.ndarray  # (R + 1,) where each robot's beams start in the batch
    angles: np.ndarray  # (N,) beam angles in each robot's frame
    directions: np.ndarray  # (N, 2) world frame
    centres: np.ndarray  # (N, 2) the scanning robot's centre, per ray
    near: np.ndarray  # (N,) distance of the ray's start from that centre
    far: np.ndarray  # (N,) the lidar range
    starts: np.ndarray  # (N, 3)
    ends: np.ndarray  # (N, 3)

    @classmethod
    def of(
        cls, robot_ids: Sequence[str], specs: Sequence[RobotSpec], poses: Sequence[Pose2D]
    ) -> _Rays:
        """The rays of every robot's lidar at its pose, built at once with numpy."""
        for robot_id, spec in zip(robot_ids, specs, strict=True):
            _check_lidar(robot_id, spec)
        beams = np.array([int(s.lidar.beams) for s in specs])
        offsets = np.concatenate([[0], np.cumsum(beams)])
        owner = np.repeat(np.arange(len(specs)), beams)
        angles = (np.arange(offsets[-1]) - offsets[owner]) * (2.0 * math.pi / beams[owner])
        pose = np.array([(p.x, p.y, p.yaw) for p in poses], dtype=float)[owner]
        world = pose[:, 2] + angles
        directions = np.column_stack([np.cos(world), np.sin(world)])
        centres = pose[:, :2]
        near = np.array([s.radius + RAY_START_GAP for s in specs], dtype=float)[owner]
        far = np.array([s.lidar.range for s in specs], dtype=float)[owner]
        z = np.array([s.lidar.mount_height for s in specs], dtype=float)[owner, None]
        starts = np.hstack([centres + near[:, None] * directions, z])
        ends = np.hstack([centres + far[:, None] * directions, z])
        return cls(offsets, angles, directions, centres, near, far, starts, ends)

    def scans(self, hit: np.ndarray, fraction: np.ndarray) -> list[Scan]:
        """One Scan per robot from the ray answers: ranges from the centre, world points."""
        ranges = np.where(hit, self.near + fraction * (self.far - self.near), np.inf)
        points = np.zeros_like(self.centres)
        points[hit] = self.centres[hit] + ranges[hit, None] * self.directions[hit]
        out = []
        for lo, hi in pairwise(self.offsets.tolist()):
            index = np.flatnonzero(hit[lo:hi])
            out.append(
                Scan(self.angles[lo:hi], ranges[lo:hi], points[lo + index], index.astype(np.int64))
            )
        return out


def _check_lidar(robot_id: str, spec: RobotSpec) -> None:
    """SimError unless the lidar has beams and reaches past the robot's own ray start."""
    lidar = spec.lidar
    start = float(spec.radius) + RAY_START_GAP
    if int(lidar.beams) <= 0:
        raise SimError(f"robot {robot_id!r}: lidar beams must be positive, got {lidar.beams}")
    if not (math.isfinite(lidar.range) and lidar.range > start):
        raise SimError(
            f"robot {robot_id!r}: lidar range must exceed radius + {RAY_START_GAP} m = "
            f"{start:g} m, got {lidar.range}"
        )
