"""The :class:`Sim` class: one PyBullet client and the bodies in it, by name.

It owns the client's lifetime, adds robots and moving obstacles, sets and reads their poses,
drives wheels, steps physics, casts the lidar rays and reports contacts.
"""

from __future__ import annotations

import math
import operator
import weakref
from collections.abc import Collection, Mapping, Sequence
from types import MappingProxyType, TracebackType

import numpy as np

from robots.kinematics import Command
from robots.lidar import Scan
from robots.ray_shapes import nearest_hits
from robots.spec import SPECS, RobotSpec
from runner.sim import bodies, overlay, scenery
from runner.sim.bodies import DriveMode, LoadedRobot, RayProfile, ray_profile, wheel_speeds
from runner.sim.bullet import (
    RAY_BATCH,
    RAYS_ONLY_GROUP,
    RAYS_ONLY_MASK,
    ROBOT_GROUP,
    ROBOT_MASK,
    SCENERY_GROUP,
    SCENERY_MASK,
    disconnect,
    pb,
    quaternion,
    rotate,
    set_groups,
    yaw_of,
)
from runner.sim.errors import SimError
from runner.sim.rays import Rays, outlines
from runner.sim.scenery import FENCE, FLOOR, STATIC
from worlds.scenario import BoxShape, MovingObstacle, Pose2D
from worlds.world import World

#: Gravity (m/s^2), switched on in the wheels drive only.
GRAVITY = 9.81
#: Contact points closer than this (m) count as touching; Bullet also keeps near misses.
CONTACT_DEPTH = 1e-4
#: The hit body and the hit fraction of one of PyBullet's ray answers.
_BODY, _FRACTION = operator.itemgetter(0), operator.itemgetter(2)
#: How far (m) before the static world's floor outline a ray is cast from, and how far the
#: outline's edges are drawn out at their ends, so a ray through a corner is never skipped.
OUTLINE_MARGIN = 0.01
#: The heights every known spec's lidar scans at.
LIDAR_HEIGHTS = frozenset(float(s.lidar.mount_height) for s in SPECS.values())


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
        lidar_heights: Collection[float] = LIDAR_HEIGHTS,
    ) -> None:
        """Connect, set the step and gravity, and load the floor and the static mesh.

        With ``contacts`` off (kinematic drive only) robots take part in no physics contact:
        rays still see them, FCL remains the judge of collisions, and nothing needs stepping.
        Robots and moving obstacles are then loaded to be drawn only, without collision
        shapes, and rays hit their upright cylinders and boxes in closed form: Bullet's ray
        test pays a convex cast for every body a ray passes near, even one filtered out.
        A robot with any other shape at one of ``lidar_heights`` (where the fleet's lidars
        scan; by default every known spec's) keeps its shapes for Bullet's ray test.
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
        self._finalizer = weakref.finalize(self, disconnect, client)
        self.world = world
        self.gui = bool(gui)
        self.drive: DriveMode = drive
        self.physics_dt = float(physics_dt)
        self.contacts = bool(contacts)
        self._robot_filter = (
            (ROBOT_GROUP, ROBOT_MASK) if contacts else (RAYS_ONLY_GROUP, RAYS_ONLY_MASK)
        )
        self._bodies: dict[str, int] = {}
        self._names: dict[int, str] = {}
        self._robots: dict[str, LoadedRobot] = {}
        self._moving: dict[str, tuple[int, float]] = {}  # name -> (body, centre height)
        #: Where each robot and moving obstacle was last put, for the closed-form ray hits.
        self._robot_poses: dict[str, Pose2D] = {}
        self._mover_shapes: dict[str, tuple[MovingObstacle, Pose2D]] = {}
        self._profiles: dict[str, RayProfile] = {}
        self._stale: set[str] = set()  # robots drawn only whose body is not yet at its pose
        self._lidar_heights = frozenset(float(z) for z in lidar_heights)
        self._outlines = outlines(world, fence)
        #: A GUI's window shows the floor from the first step on, after the bodies it starts
        #: with are loaded.
        self._drawing_paused = self.gui
        pb.setPhysicsEngineParameter(fixedTimeStep=self.physics_dt, physicsClientId=client)
        pb.setGravity(0.0, 0.0, -GRAVITY if drive == "wheels" else 0.0, physicsClientId=client)
        self._add_scenery(fence, gui)

    def _add_scenery(self, fence: bool, gui: bool) -> None:
        """Ready a GUI's window, then load the floor, the fence when asked and the static mesh
        if any."""
        if gui:
            overlay.prepare_window(self._client)
        size = self.world.scenario.floor.size
        self._floor = self._register(FLOOR, scenery.add_floor(self._client, size))
        if fence:
            self._register(FENCE, scenery.add_fence(self._client, size))
        if self.world.static_mesh is not None:
            self._register(STATIC, scenery.add_static(self._client, self.world.static_mesh))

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

    def add_robot(self, robot_id: str, spec: RobotSpec, pose: Pose2D) -> int:
        """Load the spec's URDF standing at ``pose``; returns its body id."""
        c = self.client_id
        self._check_new(robot_id)
        profile = self._profiles.get(spec.name) or ray_profile(c, spec)
        self._profiles[spec.name] = profile
        drawn_only = not self.contacts and all(profile.plain_at(z) for z in self._lidar_heights)
        robot = bodies.load_robot(
            c, spec, pose, self.drive, self._floor, self._robot_filter, profile, drawn_only
        )
        self._robots[robot_id] = robot
        self._robot_poses[robot_id] = pose
        return self._register(robot_id, robot.body)

    def add_moving(self, ob: MovingObstacle, pose: Pose2D) -> int:
        """A kinematic box or cylinder for a moving obstacle, standing at ``pose``."""
        c = self.client_id
        self._check_new(ob.name)
        body, z = bodies.add_moving(c, ob, pose, drawn_only=not self.contacts)
        self._moving[ob.name] = (body, z)
        self._mover_shapes[ob.name] = (ob, pose)
        return self._register(ob.name, body)

    # ----------------------------------------------------------------------- poses

    def _robot(self, robot_id: str) -> LoadedRobot:
        """The loaded robot called ``robot_id`` (SimError when there is none)."""
        robot = self._robots.get(robot_id)
        if robot is None:
            raise SimError(f"no robot {robot_id!r} in the simulation")
        return robot

    def set_robot_pose(self, robot_id: str, pose: Pose2D, velocity: Command | None = None) -> None:
        """Put a robot at ``pose`` moving as the unicycle ``velocity`` (at rest when None).

        Contacts cached at the old pose are dropped; in the wheels mode the wheels spin to match.
        Without contacts nothing is stepped, so a body at rest keeps no velocity to reset; and
        a body drawn only in a client without a window has nobody to draw it and no shape to
        meet, so it is moved when it is next read (:meth:`robot_pose`), not at every tick.
        """
        c, robot = self.client_id, self._robot(robot_id)
        self._robot_poses[robot_id] = pose
        if robot.drawn_only and not self.gui and velocity is None:
            self._stale.add(robot_id)
            return
        self._stale.discard(robot_id)
        self._put(robot, pose)
        if self.contacts:
            set_groups(c, robot.body, robot.links, ROBOT_GROUP, ROBOT_MASK)
        elif velocity is None:
            return
        arm = rotate(quaternion(pose.yaw), robot.com)
        v, omega = (0.0, 0.0) if velocity is None else (velocity.v, velocity.omega)
        cy, sy = math.cos(pose.yaw), math.sin(pose.yaw)
        linear = (v * cy - omega * arm[1], v * sy + omega * arm[0], 0.0)
        pb.resetBaseVelocity(robot.body, linear, (0.0, 0.0, omega), physicsClientId=c)
        if self.drive == "wheels":
            for joint, speed in zip(robot.joints, wheel_speeds(robot, v, omega), strict=True):
                pb.resetJointState(robot.body, joint, 0.0, speed, physicsClientId=c)

    def _put(self, robot: LoadedRobot, pose: Pose2D) -> None:
        """Teleport the robot's body so its URDF frame stands at ``pose``."""
        q = quaternion(pose.yaw)
        arm = rotate(q, robot.com)
        pb.resetBasePositionAndOrientation(
            robot.body, (pose.x + arm[0], pose.y + arm[1], arm[2]), q, physicsClientId=self._client
        )

    def _fresh(self, robot_id: str) -> LoadedRobot:
        """The loaded robot, its body moved to its last pose if that was put off."""
        robot = self._robot(robot_id)
        if robot_id in self._stale:
            self._stale.discard(robot_id)
            self._put(robot, self._robot_poses[robot_id])
        return robot

    def remove_robot(self, robot_id: str) -> None:
        """Take a robot's body out of the world (it left the floor): nothing sees it after."""
        robot = self._robot(robot_id)
        pb.removeBody(robot.body, physicsClientId=self.client_id)
        del self._robots[robot_id]
        del self._robot_poses[robot_id]
        self._stale.discard(robot_id)
        body = self._bodies.pop(robot_id)
        self._names.pop(body, None)

    def set_moving_pose(self, name: str, pose: Pose2D) -> None:
        """Teleport a moving obstacle to ``pose``."""
        c = self.client_id
        entry = self._moving.get(name)
        if entry is None:
            raise SimError(f"no moving obstacle {name!r} in the simulation")
        body, z = entry
        self._mover_shapes[name] = (self._mover_shapes[name][0], pose)
        pb.resetBasePositionAndOrientation(
            body, (pose.x, pose.y, z), quaternion(pose.yaw), physicsClientId=c
        )
        if self.contacts:
            set_groups(c, body, (-1,), SCENERY_GROUP, SCENERY_MASK)

    def robot_pose(self, robot_id: str) -> Pose2D:
        """Where PyBullet has the robot: its URDF frame's floor position and heading."""
        c, robot = self.client_id, self._fresh(robot_id)
        position, q = pb.getBasePositionAndOrientation(robot.body, physicsClientId=c)
        arm = rotate(q, robot.com)
        return Pose2D(position[0] - arm[0], position[1] - arm[1], yaw_of(q))

    def robot_velocity(self, robot_id: str) -> Command:
        """The robot's unicycle velocity as PyBullet has it: speed along heading, turn rate."""
        c, robot = self.client_id, self._fresh(robot_id)
        _, q = pb.getBasePositionAndOrientation(robot.body, physicsClientId=c)
        (vx, vy, _), (wx, wy, wz) = pb.getBaseVelocity(robot.body, physicsClientId=c)
        ax, ay, az = rotate(q, robot.com)
        # The frame origin's velocity: the centre of mass's, less omega x arm.
        ox, oy = vx - (wy * az - wz * ay), vy - (wz * ax - wx * az)
        yaw = yaw_of(q)
        return Command(ox * math.cos(yaw) + oy * math.sin(yaw), wz)

    # ----------------------------------------------------------------------- driving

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
            targetVelocities=wheel_speeds(robot, cmd.v, cmd.omega),
            forces=(force, force),
            physicsClientId=c,
        )

    def step(self, n: int = 1) -> None:
        """Advance physics by ``n`` steps of ``physics_dt``.

        Without contacts (kinematic drive) no body is moved by physics: robots are posed,
        moving obstacles are massless and rays see bodies where they were put, so there is
        nothing to step and the call only readies a GUI's window.
        """
        c = self.client_id
        if isinstance(n, bool) or not isinstance(n, int) or n < 0:
            raise SimError(f"step count must be a non-negative integer, got {n!r}")
        if self._drawing_paused:
            overlay.show_floor(c, self.world)
            self._drawing_paused = False
        if not self.contacts:
            return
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

        Robots and movers drawn only (without contacts) are hit in closed form
        (:mod:`robots.ray_shapes`), PyBullet's cast seeing the floor, the fence and the static
        mesh; so every body in the world is still seen, each by its own shapes. When nothing
        but the static world is left to PyBullet, a ray is cast only where it can meet it: from
        just before the static world's floor outline (:func:`runner.sim.rays.outlines`) to
        the nearest robot or mover (first 2 cm of it, where a shelf's side is, then the rest
        for rays that passed), and not at all where it meets no outline or a robot first.
        """
        if not len(robot_ids) == len(specs) == len(poses):
            raise SimError(
                f"scan needs one spec and pose per robot, got {len(robot_ids)} ids, "
                f"{len(specs)} specs and {len(poses)} poses"
            )
        for robot_id in robot_ids:
            self._robot(robot_id)
        if not robot_ids:
            return []
        rays = Rays.of(robot_ids, specs, poses)
        n = len(rays.starts)
        discs, boxes = self._drawn_shapes({float(s.lidar.mount_height) for s in specs})
        moving = np.full(n, np.inf)
        if len(discs) or len(boxes):
            moving = nearest_hits(
                rays.offsets, rays.centres, rays.directions, rays.near, rays.far,
                rays.starts[:, 2], discs, boxes,
            )  # fmt: skip
        begin, end = rays.near, np.minimum(rays.far, moving)
        prefilter = self._outlines is not None and all(r.drawn_only for r in self._robots.values())
        if prefilter:
            first = rays.centres[rays.offsets[:-1]]
            edge = self._outlines.first_hits(
                rays.offsets, first, rays.directions[:, 0], rays.directions[:, 1],
                rays.far[rays.offsets[:-1]], OUTLINE_MARGIN,
            )  # fmt: skip
            begin = np.maximum(begin, edge - OUTLINE_MARGIN)
        static = np.full(n, np.inf)
        if prefilter:
            # Most rays meet a shelf's side where they cross its outline: a short ray there
            # first, the rest of the way only for those that pass over or under.
            near_end = np.minimum(end, begin + 2 * OUTLINE_MARGIN)
            cast = np.flatnonzero(begin < near_end)
            static[cast] = self._cast(rays, cast, begin[cast], near_end[cast], num_threads)
            begin = np.where(np.isfinite(static), end, near_end)
        cast = np.flatnonzero(begin < end)
        static[cast] = self._cast(rays, cast, begin[cast], end[cast], num_threads)
        return rays.sweeps(np.minimum(static, moving))

    def _cast(
        self, rays: Rays, index: np.ndarray, begin: np.ndarray, end: np.ndarray, threads: int
    ) -> np.ndarray:
        """PyBullet's batched ray test of rays ``index`` from ``begin`` to ``end`` metres off
        their centres: the distance from the centre of each first hit, inf where none."""
        c = self.client_id
        centres, directions = rays.centres[index], rays.directions[index]
        z = rays.starts[index, 2:3]
        starts = np.hstack([centres + begin[:, None] * directions, z])
        ends = np.hstack([centres + end[:, None] * directions, z])
        n = len(index)
        answers = np.empty((n, 2))  # (hit body id, hit fraction) per ray
        for lo in range(0, n, RAY_BATCH):
            hi = min(lo + RAY_BATCH, n)
            results = pb.rayTestBatch(
                starts[lo:hi],  # numpy rows: faster than building lists of them
                ends[lo:hi],
                numThreads=threads,
                physicsClientId=c,
            )
            if len(results) != hi - lo:
                raise SimError(f"PyBullet answered {len(results)} of {hi - lo} rays")
            answers[lo:hi, 0] = np.fromiter(map(_BODY, results), float, hi - lo)
            answers[lo:hi, 1] = np.fromiter(map(_FRACTION, results), float, hi - lo)
        return np.where(answers[:, 0] >= 0, begin + answers[:, 1] * (end - begin), np.inf)

    def _drawn_shapes(self, heights: set[float]) -> tuple[np.ndarray, np.ndarray]:
        """The discs (K, 5) and boxes (M, 7) of every body drawn only, where they stand now."""
        drawn = [(rid, r) for rid, r in self._robots.items() if r.drawn_only]
        for one in {r.spec.name: r for _, r in drawn}.values():
            if not all(one.profile.plain_at(z) for z in heights):
                name = one.spec.name
                raise SimError(f"{name} robots have shapes at a lidar's height that only "
                               "PyBullet's ray test can see: scan with contacts on")  # fmt: skip
        discs = [self._robot_discs(drawn)] if drawn else []
        boxes = []
        if not self.contacts:
            for ob, pose in self._mover_shapes.values():
                shape = ob.shape
                if isinstance(shape, BoxShape):
                    hx, hy, h = 0.5 * shape.size[0], 0.5 * shape.size[1], shape.size[2]
                    boxes.append((pose.x, pose.y, pose.yaw, hx, hy, 0.0, float(h)))
                else:
                    r, h = float(shape.radius), float(shape.height)
                    discs.append(np.array([[pose.x, pose.y, r, 0.0, h]]))
        return (
            np.vstack(discs) if discs else np.empty((0, 5)),
            np.array(boxes, dtype=float).reshape(-1, 7),
        )

    def _robot_discs(self, drawn: list[tuple[str, LoadedRobot]]) -> np.ndarray:
        """Every drawn robot's discs in the world frame, turned and moved in one pass."""
        local = np.vstack([r.profile.discs for _, r in drawn])
        counts = [len(r.profile.discs) for _, r in drawn]
        at = self._robot_poses
        poses = np.array([(at[rid].x, at[rid].y, at[rid].yaw) for rid, _ in drawn], dtype=float)
        x, y, yaw = (np.repeat(poses[:, k], counts) for k in range(3))
        c, s = np.cos(yaw), np.sin(yaw)
        out = local.copy()
        out[:, 0] = x + c * local[:, 0] - s * local[:, 1]
        out[:, 1] = y + s * local[:, 0] + c * local[:, 1]
        return out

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
