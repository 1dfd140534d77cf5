"""The bodies that come and go: robots loaded from URDFs, moving obstacles as kinematic shapes.

A robot's collision filter, damping, wheel brakes and floor contact depend on the drive mode;
a moving obstacle is a massless box or cylinder in the scenery group, teleported by the caller.
Either can be loaded to be drawn only, with no collision shape, when rays see it in closed
form; a robot's ray profile says what a horizontal lidar ray meets of it at each height.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np

from robots.spec import RobotSpec
from robots.urdf_paths import WHEEL_JOINTS, WheelGeometry, urdf_path, wheel_geometry
from runner.sim.bullet import (
    MOVING_RGBA,
    SCENERY_GROUP,
    SCENERY_MASK,
    pb,
    quaternion,
    set_groups,
)
from runner.sim.errors import SimError
from worlds.scenario import BoxShape, CylinderShape, MovingObstacle, Pose2D

#: How robots move: ``"kinematic"`` (the caller sets poses) or ``"wheels"`` (motors drive them).
DriveMode = Literal["kinematic", "wheels"]

#: Linear and angular damping of wheeled robots: PyBullet's default.
WHEELS_DAMPING = 0.04
#: A cylinder whose axis is this close to vertical (cosine) is upright: a disc to a lidar ray.
UPRIGHT_COSINE = 1.0 - 1e-9


@dataclass(frozen=True)
class RayProfile:
    """What a horizontal ray meets of a robot, in the robot's frame: upright cylinders as
    discs (rows dx, dy, radius, z_low, z_high) and the height spans of every other shape."""

    discs: np.ndarray
    others: tuple[tuple[float, float], ...]

    def plain_at(self, z: float) -> bool:
        """True when a ray at height ``z`` meets nothing of the robot but its discs."""
        return not any(lo <= z <= hi for lo, hi in self.others)

    def discs_at(self, pose: Pose2D) -> np.ndarray:
        """(K, 5) the discs in the world frame with the robot at ``pose``."""
        c, s = math.cos(pose.yaw), math.sin(pose.yaw)
        d = self.discs.copy()
        d[:, 0] = pose.x + c * self.discs[:, 0] - s * self.discs[:, 1]
        d[:, 1] = pose.y + s * self.discs[:, 0] + c * self.discs[:, 1]
        return d


@dataclass(frozen=True)
class LoadedRobot:
    """A loaded robot: body, spec, wheels, wheel joints, links with shapes, centre of mass."""

    body: int
    spec: RobotSpec
    wheels: WheelGeometry
    joints: tuple[int, int]
    links: tuple[int, ...]  # links with a collision shape, -1 for the base
    com: tuple[float, float, float]  # the base's centre of mass in its URDF frame
    profile: RayProfile  # what a lidar ray meets of it
    drawn_only: bool  # loaded without collision shapes: rays see it in closed form


def wheel_speeds(robot: LoadedRobot, v: float, omega: float) -> tuple[float, float]:
    """Left and right wheel rates (rad/s) of a unicycle command."""
    half = 0.5 * omega * robot.wheels.track
    return ((v - half) / robot.wheels.radius, (v + half) / robot.wheels.radius)


def load_robot(
    client: int,
    spec: RobotSpec,
    pose: Pose2D,
    drive: DriveMode,
    floor: int,
    robot_filter: tuple[int, int],
    profile: RayProfile,
    drawn_only: bool = False,
) -> LoadedRobot:
    """Load the spec's URDF standing at ``pose``, set up for the drive mode; ``drawn_only``
    leaves its collision shapes out (``profile`` then stands for them)."""
    wheels = wheel_geometry(spec.name)
    body = _load_urdf(client, spec, pose, drawn_only)
    by_name = {
        pb.getJointInfo(body, j, physicsClientId=client)[1].decode(): j
        for j in range(pb.getNumJoints(body, physicsClientId=client))
    }
    joints = (by_name[WHEEL_JOINTS[0]], by_name[WHEEL_JOINTS[1]])
    links = tuple(
        link
        for link in range(-1, len(by_name))
        if pb.getCollisionShapeData(body, link, physicsClientId=client)
    )
    set_groups(client, body, links, *robot_filter)
    # A robot at rest must wake when its motors get a new target; a kinematic one keeps
    # the velocity it is given between poses.
    damping = 0.0 if drive == "kinematic" else WHEELS_DAMPING
    pb.changeDynamics(
        body,
        -1,
        activationState=pb.ACTIVATION_STATE_DISABLE_SLEEPING,
        linearDamping=damping,
        angularDamping=damping,
        physicsClientId=client,
    )
    cx, cy, cz = pb.getDynamicsInfo(body, -1, physicsClientId=client)[3]
    # Kinematic robots float: no floor contact and free wheels. Wheeled ones brake.
    force = wheels.max_torque if drive == "wheels" else 0.0
    pb.setJointMotorControlArray(
        body,
        joints,
        pb.VELOCITY_CONTROL,
        targetVelocities=(0.0, 0.0),
        forces=(force, force),
        physicsClientId=client,
    )
    if drive == "kinematic":
        for link in links:
            pb.setCollisionFilterPair(body, floor, link, -1, 0, physicsClientId=client)
    return LoadedRobot(body, spec, wheels, joints, links, (cx, cy, cz), profile, drawn_only)


def _load_urdf(client: int, spec: RobotSpec, pose: Pose2D, drawn_only: bool) -> int:
    """The spec's URDF as a body at ``pose``, with or without its collision shapes (the
    visual shapes of the file's earlier loads are reused: loading a fleet takes half as
    long)."""
    flags = pb.URDF_USE_INERTIA_FROM_FILE | pb.URDF_USE_IMPLICIT_CYLINDER
    flags |= pb.URDF_ENABLE_CACHED_GRAPHICS_SHAPES
    return pb.loadURDF(
        str(urdf_path(spec.name)),
        basePosition=(pose.x, pose.y, 0.0),
        baseOrientation=quaternion(pose.yaw),
        flags=flags | pb.URDF_IGNORE_COLLISION_SHAPES if drawn_only else flags,
        physicsClientId=client,
    )


def ray_profile(client: int, spec: RobotSpec) -> RayProfile:
    """The spec's shapes as a ray sees them, read from a body loaded and removed again:
    implicit upright cylinders become discs, every other shape its height span."""
    body = _load_urdf(client, spec, Pose2D(0.0, 0.0, 0.0), drawn_only=False)
    try:
        return _profile_of(client, body)
    finally:
        pb.removeBody(body, physicsClientId=client)


def _profile_of(client: int, body: int) -> RayProfile:
    """The profile of a body standing at the origin, heading along x."""
    discs, others = [], []
    links = range(-1, pb.getNumJoints(body, physicsClientId=client))
    for link in links:
        if link == -1:
            frame = pb.getBasePositionAndOrientation(body, physicsClientId=client)
        else:
            frame = pb.getLinkState(body, link, physicsClientId=client)[:2]
        for shape in pb.getCollisionShapeData(body, link, physicsClientId=client):
            kind, dims, local_pos, local_orn = shape[2], shape[3], shape[5], shape[6]
            (x, y, z), q = pb.multiplyTransforms(*frame, local_pos, local_orn)
            axis_z = pb.getMatrixFromQuaternion(q)[8]
            if kind == pb.GEOM_CYLINDER and abs(axis_z) >= UPRIGHT_COSINE:
                half = 0.5 * dims[0]
                discs.append((x, y, dims[1], z - half, z + half))
            else:
                lo, hi = pb.getAABB(body, link, physicsClientId=client)
                others.append((float(lo[2]), float(hi[2])))
    return RayProfile(np.array(discs, dtype=float).reshape(-1, 5), tuple(others))


def add_moving(
    client: int, ob: MovingObstacle, pose: Pose2D, drawn_only: bool = False
) -> tuple[int, float]:
    """A kinematic box or cylinder for a moving obstacle at ``pose``: body id, centre height.
    ``drawn_only`` gives it no collision shape (rays then see it in closed form)."""
    shape = ob.shape
    if isinstance(shape, BoxShape):
        half = tuple(float(v) / 2 for v in shape.size)
        kind, size, z = pb.GEOM_BOX, {"halfExtents": half}, half[2]
        visual = pb.createVisualShape(kind, **size, rgbaColor=MOVING_RGBA, physicsClientId=client)
    elif isinstance(shape, CylinderShape):
        r, h = float(shape.radius), float(shape.height)
        kind, size, z = pb.GEOM_CYLINDER, {"radius": r, "height": h}, h / 2
        visual = pb.createVisualShape(
            kind, radius=r, length=h, rgbaColor=MOVING_RGBA, physicsClientId=client
        )
    else:
        raise SimError(f"moving obstacle {ob.name!r} must be a box or a cylinder")
    collision = -1 if drawn_only else pb.createCollisionShape(kind, **size, physicsClientId=client)
    body = pb.createMultiBody(
        0.0,
        collision,
        visual,
        basePosition=(pose.x, pose.y, z),
        baseOrientation=quaternion(pose.yaw),
        physicsClientId=client,
    )
    if not drawn_only:
        set_groups(client, body, (-1,), SCENERY_GROUP, SCENERY_MASK)
    return body, z
