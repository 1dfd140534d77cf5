"""The bodies that come and go: robots loaded from URDFs, moving obstacles as kinematic shapes.

A robot's collision filter, damping, wheel brakes and floor contact depend on the drive mode;
a moving obstacle is a massless box or cylinder in the scenery group, teleported by the caller.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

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


@dataclass(frozen=True)
class LoadedRobot:
    """A loaded robot: body, spec, wheels, wheel joints, links with shapes, centre of mass."""

    body: int
    spec: RobotSpec
    wheels: WheelGeometry
    joints: tuple[int, int]
    links: tuple[int, ...]  # links with a collision shape, -1 for the base
    com: tuple[float, float, float]  # the base's centre of mass in its URDF frame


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
) -> LoadedRobot:
    """Load the spec's URDF standing at ``pose``, set up for the drive mode."""
    path, wheels = urdf_path(spec.name), wheel_geometry(spec.name)
    body = pb.loadURDF(
        str(path),
        basePosition=(pose.x, pose.y, 0.0),
        baseOrientation=quaternion(pose.yaw),
        flags=pb.URDF_USE_INERTIA_FROM_FILE | pb.URDF_USE_IMPLICIT_CYLINDER,
        physicsClientId=client,
    )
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
    return LoadedRobot(body, spec, wheels, joints, links, (cx, cy, cz))


def add_moving(client: int, ob: MovingObstacle, pose: Pose2D) -> tuple[int, float]:
    """A kinematic box or cylinder for a moving obstacle at ``pose``: body id, centre height."""
    shape = ob.shape
    if isinstance(shape, BoxShape):
        half = tuple(float(v) / 2 for v in shape.size)
        collision = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=half, physicsClientId=client)
        visual = pb.createVisualShape(
            pb.GEOM_BOX, halfExtents=half, rgbaColor=MOVING_RGBA, physicsClientId=client
        )
        z = half[2]
    elif isinstance(shape, CylinderShape):
        r, h = float(shape.radius), float(shape.height)
        collision = pb.createCollisionShape(
            pb.GEOM_CYLINDER, radius=r, height=h, physicsClientId=client
        )
        visual = pb.createVisualShape(
            pb.GEOM_CYLINDER, radius=r, length=h, rgbaColor=MOVING_RGBA, physicsClientId=client
        )
        z = h / 2
    else:
        raise SimError(f"moving obstacle {ob.name!r} must be a box or a cylinder")
    body = pb.createMultiBody(
        0.0,
        collision,
        visual,
        basePosition=(pose.x, pose.y, z),
        baseOrientation=quaternion(pose.yaw),
        physicsClientId=client,
    )
    set_groups(client, body, (-1,), SCENERY_GROUP, SCENERY_MASK)
    return body, z
