"""The bodies every simulation starts with: the floor, the fence along its edge, the static mesh.

Each is one massless body in the scenery collision group, so it meets robots only.
"""

from __future__ import annotations

import numpy as np
import trimesh

from runner.sim.bullet import (
    FENCE_RGBA,
    FLOOR_RGBA,
    SCENERY_GROUP,
    SCENERY_MASK,
    STATIC_RGBA,
    pb,
    set_groups,
)

#: Names of the bodies every simulation has, beside robots and moving obstacles.
STATIC = "static"
FLOOR = "floor"
FENCE = "floor_edge"
#: The low wall along the floor's edge: thickness and height (m).
FENCE_THICKNESS = 0.05
FENCE_HEIGHT = 0.5
#: Friction of the floor under wheeled robots.
FLOOR_FRICTION = 1.0
#: Half the thickness (m) of the box the floor is drawn as, just below z = 0.
_FLOOR_HALF_DEPTH = 0.0005


def add_floor(client: int, size: tuple[float, float]) -> int:
    """An infinite ground plane at z = 0, drawn as the floor rectangle; returns its body id."""
    w, h = size
    shape = pb.createCollisionShape(pb.GEOM_PLANE, physicsClientId=client)
    visual = pb.createVisualShape(
        pb.GEOM_BOX,
        halfExtents=(w / 2, h / 2, _FLOOR_HALF_DEPTH),
        visualFramePosition=(w / 2, h / 2, -_FLOOR_HALF_DEPTH),
        rgbaColor=FLOOR_RGBA,
        physicsClientId=client,
    )
    body = pb.createMultiBody(0.0, shape, visual, physicsClientId=client)
    pb.changeDynamics(body, -1, lateralFriction=FLOOR_FRICTION, physicsClientId=client)
    set_groups(client, body, (-1,), SCENERY_GROUP, SCENERY_MASK)
    return body


def add_fence(client: int, size: tuple[float, float]) -> int:
    """The floor's edge as a low wall just outside it, one static body of four boxes:
    the floor ends there, so lidars see it (as the 2-D lidar model's edge segments do)
    and wheeled robots stop at it."""
    w, h = size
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
        physicsClientId=client,
    )  # fmt: skip
    visual = pb.createVisualShapeArray(
        [pb.GEOM_BOX] * 4, halfExtents=halves, visualFramePositions=centres,
        rgbaColors=[FENCE_RGBA] * 4, physicsClientId=client,
    )  # fmt: skip
    body = pb.createMultiBody(0.0, shape, visual, physicsClientId=client)
    set_groups(client, body, (-1,), SCENERY_GROUP, SCENERY_MASK)
    return body


def add_static(client: int, mesh: trimesh.Trimesh) -> int:
    """The world's merged static mesh as one massless concave triangle-mesh body."""
    vertices = np.asarray(mesh.vertices, dtype=float).tolist()
    indices = np.asarray(mesh.faces, dtype=int).reshape(-1).tolist()
    shape = pb.createCollisionShape(
        pb.GEOM_MESH,
        vertices=vertices,
        indices=indices,
        flags=pb.GEOM_FORCE_CONCAVE_TRIMESH,
        physicsClientId=client,
    )
    visual = pb.createVisualShape(
        pb.GEOM_MESH,
        vertices=vertices,
        indices=indices,
        rgbaColor=STATIC_RGBA,
        physicsClientId=client,
    )
    body = pb.createMultiBody(0.0, shape, visual, physicsClientId=client)
    set_groups(client, body, (-1,), SCENERY_GROUP, SCENERY_MASK)
    return body
