"""The one pybullet import in Aisle, and the small helpers every part of the simulation shares.

pybullet is imported here with stderr closed off; the collision groups, colours, quaternion
helpers and the client's teardown sit beside it so the other modules take pybullet from one place.
"""

from __future__ import annotations

import contextlib
import importlib
import math
import os
from collections.abc import Sequence
from types import ModuleType


def _quiet_import(name: str) -> ModuleType:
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


#: The pybullet module, imported without its banner on stderr.
pb = _quiet_import("pybullet")

#: Most rays PyBullet casts in one batch: one fewer than its stated limit, as a batch of
#: exactly MAX_RAY_INTERSECTION_BATCH_SIZE rays silently comes back one result short.
RAY_BATCH = int(pb.MAX_RAY_INTERSECTION_BATCH_SIZE) - 1

#: Collision groups: robots meet everything, the other bodies meet robots only.
ROBOT_GROUP, ROBOT_MASK = 1, -1
#: Without physics contacts a robot is in a group of its own that only rays (Bullet's default
#: filter group, 1) test against: it collides with nothing but is still seen by every lidar.
RAYS_ONLY_GROUP, RAYS_ONLY_MASK = 4, 1
#: The floor, the fence, the static mesh and the moving obstacles: they meet robots only.
SCENERY_GROUP, SCENERY_MASK = 2, 1

#: Colour (RGBA) of the static mesh.
STATIC_RGBA = (0.62, 0.58, 0.52, 1.0)
#: Colour (RGBA) of the moving obstacles.
MOVING_RGBA = (0.9, 0.5, 0.1, 1.0)
#: Colour (RGBA) of the floor rectangle.
FLOOR_RGBA = (0.85, 0.85, 0.85, 1.0)
#: Colour (RGBA) of the fence along the floor's edge.
FENCE_RGBA = (0.95, 0.8, 0.1, 1.0)


def quaternion(yaw: float) -> tuple[float, float, float, float]:
    """The quaternion (x, y, z, w) of a turn by ``yaw`` about z."""
    return (0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2))


def yaw_of(q: Sequence[float]) -> float:
    """The heading of a quaternion (x, y, z, w): its rotation about z."""
    x, y, z, w = q
    return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def rotate(q: Sequence[float], v: Sequence[float]) -> tuple[float, float, float]:
    """Vector ``v`` turned by quaternion ``q`` (x, y, z, w); plain floats, as it runs per call."""
    x, y, z, w = q
    vx, vy, vz = v
    tx, ty, tz = 2.0 * (y * vz - z * vy), 2.0 * (z * vx - x * vz), 2.0 * (x * vy - y * vx)
    return (
        vx + w * tx + (y * tz - z * ty),
        vy + w * ty + (z * tx - x * tz),
        vz + w * tz + (x * ty - y * tx),
    )


def set_groups(client: int, body: int, links: Sequence[int], group: int, mask: int) -> None:
    """Put a body's links in a collision group; this also drops their cached contacts.

    Bullet keeps a contact point while the bodies move along its normal, so a body that is
    teleported away from a contact would otherwise carry it along, ever deeper; re-filing the
    body in the broadphase discards its contact manifolds.
    """
    for link in links:
        pb.setCollisionFilterGroupMask(body, link, group, mask, physicsClientId=client)


def disconnect(client: int) -> None:
    """Disconnect a client that may already be gone."""
    with contextlib.suppress(pb.error):
        pb.disconnect(physicsClientId=client)
