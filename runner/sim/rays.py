"""The lidar's rays for a batched cast, and how to cut the answers back into scans; numpy only.

The simulation casts every listed robot's beams as one batch; :class:`Rays` builds that batch
and turns PyBullet's hit flags and fractions into one :class:`~robots.lidar.Scan` per robot.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from itertools import pairwise

import numpy as np

from robots.lidar import LidarModel, Scan
from robots.spec import RobotSpec
from runner.sim.errors import SimError
from worlds.scenario import MeshShape, Pose2D
from worlds.world import World

#: Rays start this far (m) outside the scanning robot's radius, so they never hit it.
RAY_START_GAP = 0.02


@dataclass(frozen=True)
class Rays:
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
    ) -> Rays:
        """The rays of every robot's lidar at its pose, built at once with numpy."""
        for robot_id, spec in zip(robot_ids, specs, strict=True):
            check_lidar(robot_id, spec)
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
        return self.sweeps(np.where(hit, self.near + fraction * (self.far - self.near), np.inf))

    def sweeps(self, ranges: np.ndarray) -> list[Scan]:
        """One Scan per robot from each ray's range from the centre (inf: no hit)."""
        hits = np.flatnonzero(np.isfinite(ranges))
        points = self.centres[hits] + ranges[hits, None] * self.directions[hits]
        cuts = np.searchsorted(hits, self.offsets).tolist()
        bounds = self.offsets.tolist()
        out = []
        for k, (lo, hi) in enumerate(pairwise(bounds)):
            a, b = cuts[k], cuts[k + 1]
            out.append(Scan(self.angles[lo:hi], ranges[lo:hi], points[a:b], hits[a:b] - lo))
        return out


def outlines(world: World, fence: bool) -> LidarModel | None:
    """The static world's floor outlines (and the floor's edge with a fence) as 2-D segments:
    a ray that meets none of them cannot meet the static mesh, whose shadow they cover. None
    for a world with mesh obstacles, whose faces seen edge-on have no shadow to cover them."""
    obstacles = world.scenario.obstacles
    if any(isinstance(ob.shape, MeshShape) for ob in obstacles):
        return None
    segments = [LidarModel.from_obstacles(obstacles).segments]
    if fence:
        w, h = world.scenario.floor.size
        segments.append(np.array([[0, 0, w, 0], [w, 0, w, h], [w, h, 0, h], [0, h, 0, 0]], float))
    return LidarModel(np.vstack(segments))


def check_lidar(robot_id: str, spec: RobotSpec) -> None:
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
