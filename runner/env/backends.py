"""Where a fleet environment's bodies live: PyBullet, or a plane with a geometric lidar.

Both backends hold the same things (robots, moving obstacles) and answer the same calls;
the fleet environment integrates the unicycle model itself, so in the kinematic drive both
move robots exactly alike and differ only in how a lidar sees: PyBullet's batched ray test
against the meshes, or :class:`robots.lidar.LidarModel` against the obstacles' footprints.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Literal, Protocol

import numpy as np

from planners.local_types import Command
from robots.lidar import LidarModel, Scan, static_ranges
from robots.ray_shapes import nearest_hits
from robots.spec import RobotSpec
from runner.sim import DriveMode, Sim
from runner.sim.simulation import LIDAR_HEIGHTS
from worlds.errors import AisleError
from worlds.scenario import BoxShape, MovingObstacle, Pose2D
from worlds.world import World

BackendName = Literal["pybullet", "planar"]
BACKENDS: tuple[BackendName, ...] = ("pybullet", "planar")


class BackendError(AisleError):
    """A backend asked for something it cannot do."""


class Backend(Protocol):
    """The bodies of one episode and the sensing over them."""

    def add_robot(self, robot_id: str, spec: RobotSpec, pose: Pose2D) -> None:
        """Put a robot on the floor at ``pose``."""

    def add_mover(self, ob: MovingObstacle, pose: Pose2D) -> None:
        """Put a moving obstacle on the floor at ``pose``."""

    def set_robot_pose(self, robot_id: str, pose: Pose2D) -> None:
        """Place a robot at ``pose``, at rest (kinematic drive)."""

    def set_mover_pose(self, name: str, pose: Pose2D) -> None:
        """Place a moving obstacle at ``pose``."""

    def remove_robot(self, robot_id: str) -> None:
        """Take a robot off the floor: nothing senses it after."""

    def command_wheels(self, robot_id: str, cmd: Command) -> None:
        """Drive a robot's wheel motors (wheels drive only)."""

    def robot_motion(self, robot_id: str) -> tuple[Pose2D, Command]:
        """Where the robot is and how it moves, as the backend has it (wheels drive)."""

    def step(self, n: int) -> None:
        """Advance physics by ``n`` steps."""

    def scan(
        self, robot_ids: Sequence[str], specs: Sequence[RobotSpec], poses: Sequence[Pose2D]
    ) -> list[Scan]:
        """Each listed robot's lidar sweep from its pose; ranges inf without a hit."""

    def close(self) -> None:
        """Release what the backend holds."""


class PybulletBackend:
    """The PyBullet simulation (:class:`runner.sim.Sim`) as a backend."""

    def __init__(
        self,
        world: World,
        physics_dt: float,
        drive: DriveMode = "kinematic",
        gui: bool = False,
        specs: Sequence[RobotSpec] = (),
    ) -> None:
        """Start a PyBullet client with the world's floor, fence and static mesh; ``specs``
        are the fleet's (their lidars' heights decide which robots rays see in closed form)."""
        # In the kinematic drive FCL judges every contact, so robots skip physics contacts.
        heights = {float(s.lidar.mount_height) for s in specs} if specs else LIDAR_HEIGHTS
        self.sim = Sim(
            world, gui=gui, physics_dt=physics_dt, drive=drive, contacts=drive == "wheels",
            lidar_heights=heights,
        )  # fmt: skip

    def add_robot(self, robot_id: str, spec: RobotSpec, pose: Pose2D) -> None:
        """Load the robot's URDF at ``pose``."""
        self.sim.add_robot(robot_id, spec, pose)

    def add_mover(self, ob: MovingObstacle, pose: Pose2D) -> None:
        """A kinematic body for the moving obstacle."""
        self.sim.add_moving(ob, pose)

    def set_robot_pose(self, robot_id: str, pose: Pose2D) -> None:
        """At rest between ticks: the body stays exactly where the unicycle model put it."""
        self.sim.set_robot_pose(robot_id, pose)

    def set_mover_pose(self, name: str, pose: Pose2D) -> None:
        """Teleport the moving obstacle."""
        self.sim.set_moving_pose(name, pose)

    def remove_robot(self, robot_id: str) -> None:
        """Remove the robot's body."""
        self.sim.remove_robot(robot_id)

    def command_wheels(self, robot_id: str, cmd: Command) -> None:
        """Set the wheel motors' targets."""
        self.sim.command_wheels(robot_id, cmd)

    def robot_motion(self, robot_id: str) -> tuple[Pose2D, Command]:
        """The body's pose and unicycle velocity."""
        return self.sim.robot_pose(robot_id), self.sim.robot_velocity(robot_id)

    def step(self, n: int) -> None:
        """Step PyBullet ``n`` times."""
        self.sim.step(n)

    def scan(
        self, robot_ids: Sequence[str], specs: Sequence[RobotSpec], poses: Sequence[Pose2D]
    ) -> list[Scan]:
        """One batched ray test for every listed robot."""
        return self.sim.scan(robot_ids, specs, poses, 0)

    def close(self) -> None:
        """Disconnect the client."""
        self.sim.close()


class PlanarBackend:
    """A plane: the lidar model over the obstacles' footprints and the floor's edge, other
    robots as discs and moving obstacles as discs or boxes. No physics. A robot does not see
    a body its own centre is inside (as PyBullet's ray test does not)."""

    def __init__(self, world: World) -> None:
        """The lidar model of the world's static obstacles and the floor's four edges."""
        self.lidar = lidar_for(world)
        self._robots: dict[str, tuple[float, Pose2D]] = {}  # id -> (radius, pose)
        self._movers: dict[str, tuple[MovingObstacle, Pose2D]] = {}

    def add_robot(self, robot_id: str, spec: RobotSpec, pose: Pose2D) -> None:
        """A disc of the robot's radius."""
        if robot_id in self._robots:
            raise BackendError(f"a robot called {robot_id!r} is already on the floor")
        self._robots[robot_id] = (float(spec.radius), pose)

    def add_mover(self, ob: MovingObstacle, pose: Pose2D) -> None:
        """The mover's footprint at ``pose``."""
        self._movers[ob.name] = (ob, pose)

    def set_robot_pose(self, robot_id: str, pose: Pose2D) -> None:
        """Move the robot's disc."""
        self._robots[robot_id] = (self._robots[robot_id][0], pose)

    def set_mover_pose(self, name: str, pose: Pose2D) -> None:
        """Move the mover's footprint."""
        self._movers[name] = (self._movers[name][0], pose)

    def remove_robot(self, robot_id: str) -> None:
        """Forget the robot's disc."""
        del self._robots[robot_id]

    def command_wheels(self, robot_id: str, cmd: Command) -> None:
        """There are no wheels on the plane."""
        raise BackendError("the planar backend has no wheels: use drive='kinematic'")

    def robot_motion(self, robot_id: str) -> tuple[Pose2D, Command]:
        """There is no physics on the plane to ask."""
        raise BackendError("the planar backend has no physics: use drive='kinematic'")

    def step(self, n: int) -> None:
        """Nothing moves on its own on the plane."""

    def scan(
        self, robot_ids: Sequence[str], specs: Sequence[RobotSpec], poses: Sequence[Pose2D]
    ) -> list[Scan]:
        """Each robot's sweep against the static outlines plus everything else on the floor:
        the outlines per robot, the discs and boxes for the whole batch in closed form
        (:mod:`robots.ray_shapes`, each robot testing only what is within its range)."""
        if not poses:
            return []
        statics = static_ranges(self.lidar, poses, [s.lidar for s in specs])
        discs, boxes = self._moving_shapes()
        beams = np.array([len(r) for r in statics])
        offsets = np.concatenate([[0], np.cumsum(beams)])
        owner = np.repeat(np.arange(len(statics)), beams)
        angles = (np.arange(offsets[-1]) - offsets[owner]) * (2.0 * math.pi / beams[owner])
        pose = np.array([(p.x, p.y, p.yaw) for p in poses])[owner]
        world = pose[:, 2] + angles
        far = np.array([float(s.lidar.range) for s in specs])[owner]
        t = nearest_hits(
            offsets, pose[:, :2], np.column_stack([np.cos(world), np.sin(world)]),
            np.zeros(len(angles)), far, np.zeros(len(angles)), discs, boxes,
        )  # fmt: skip
        return [
            _sweep(ranges, t[lo:hi], angles[lo:hi], p)
            for ranges, lo, hi, p in zip(statics, offsets[:-1], offsets[1:], poses, strict=True)
        ]

    def _moving_shapes(self) -> tuple[np.ndarray, np.ndarray]:
        """Robots and round movers as discs (x, y, r, z span); box movers as boxes."""
        discs = [(p.x, p.y, r, 0.0, 1.0) for r, p in self._robots.values()]
        boxes = []
        for ob, p in self._movers.values():
            if isinstance(ob.shape, BoxShape):
                hx, hy = 0.5 * ob.shape.size[0], 0.5 * ob.shape.size[1]
                boxes.append((p.x, p.y, p.yaw, hx, hy, 0.0, 1.0))
            else:
                discs.append((p.x, p.y, float(ob.shape.radius), 0.0, 1.0))
        return np.array(discs, dtype=float).reshape(-1, 5), np.array(boxes).reshape(-1, 7)

    def close(self) -> None:
        """Nothing to release."""


def _sweep(static: np.ndarray, moving: np.ndarray, angles: np.ndarray, pose: Pose2D) -> Scan:
    """One robot's scan: each beam's nearer of the static and the moving hits."""
    ranges = np.minimum(static, moving)
    index = np.flatnonzero(np.isfinite(ranges))
    world = pose.yaw + angles
    dx, dy = np.cos(world)[index], np.sin(world)[index]
    points = np.column_stack([pose.x + ranges[index] * dx, pose.y + ranges[index] * dy])
    return Scan(angles, ranges, points.reshape(-1, 2), index.astype(np.int64))


def floor_edges(world: World) -> np.ndarray:
    """The floor's four edges as lidar segments (x0, y0, x1, y1): its boundary is a wall."""
    w, h = world.scenario.floor.size
    return np.array([[0, 0, w, 0], [w, 0, w, h], [w, h, 0, h], [0, h, 0, 0]], dtype=float)


def lidar_for(world: World) -> LidarModel:
    """A lidar model of the world's static obstacles and the floor's edges."""
    obstacles = LidarModel.from_obstacles(world.scenario.obstacles)
    return LidarModel(np.vstack([obstacles.segments, floor_edges(world)]))


def box_edges(pose: Pose2D, length: float, width: float) -> np.ndarray:
    """The four edges (4, 4) of a ``length`` x ``width`` rectangle centred at ``pose``."""
    c, s = math.cos(pose.yaw), math.sin(pose.yaw)
    hx, hy = 0.5 * float(length), 0.5 * float(width)
    corners = [(pose.x + c * a - s * b, pose.y + s * a + c * b) for a, b in
               ((hx, hy), (-hx, hy), (-hx, -hy), (hx, -hy))]  # fmt: skip
    return np.array([[*corners[i], *corners[(i + 1) % 4]] for i in range(4)], dtype=float)


def make_backend(
    name: str,
    world: World,
    physics_dt: float,
    drive: DriveMode,
    gui: bool,
    specs: Sequence[RobotSpec] = (),
) -> Backend:
    """The named backend for ``world`` and a fleet of ``specs`` (BackendError for an unknown
    name or a mismatch)."""
    if name == "pybullet":
        return PybulletBackend(world, physics_dt, drive, gui, specs)
    if name == "planar":
        if drive != "kinematic" or gui:
            raise BackendError("the planar backend runs the kinematic drive only, without a GUI")
        return PlanarBackend(world)
    raise BackendError(f"unknown backend {name!r} (known: {', '.join(BACKENDS)})")
