"""Moving obstacles over an episode: people and forklifts that follow their routes and,
as people and drivers do, pause while a robot stands close in front of them.

Each mover has its own route clock (seconds of walking done). Every tick the clock runs on
unless a robot's surface is within ``GIVE_WAY_GAP`` inside the cone ahead of the mover;
everything is a function of the episode's state, so a seed still fixes the run.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from worlds.routes import route_pose
from worlds.scenario import BoxShape, MovingObstacle, Pose2D

#: A mover never takes a step that brings it closer than this (m, surface to surface) to
#: a robot: people and drivers do not walk into a robot, wherever it stands.
STEP_GAP = 0.05
#: A mover waits while a robot's surface is this close (m) in front of it ...
GIVE_WAY_GAP = 0.5
#: ... anywhere in the half-plane ahead of it (a robot coming in from the side counts: with
#: a 60 degree cone a person walked into a robot crossing its way on warehouse_large).
GIVE_WAY_CONE = math.radians(90.0)
#: A mover that has given way this long (s) to robots standing still walks on past them
#: (never closer than STEP_GAP), as people do round a robot that waits for them.
GIVE_WAY_PATIENCE = 3.0


def mover_radius(ob: MovingObstacle) -> float:
    """The radius of the disc that covers the mover's footprint."""
    if isinstance(ob.shape, BoxShape):
        return 0.5 * math.hypot(ob.shape.size[0], ob.shape.size[1])
    return float(ob.shape.radius)


@dataclass
class Movers:
    """Every moving obstacle's route clock and pose."""

    obstacles: tuple[MovingObstacle, ...]
    clocks: dict[str, float] = field(default_factory=dict)
    waiting: dict[str, bool] = field(default_factory=dict)
    #: How long (s) each mover has given way to robots standing still.
    waited: dict[str, float] = field(default_factory=dict)

    def __post_init__(self) -> None:
        self.clocks = {ob.name: 0.0 for ob in self.obstacles}
        self.waiting = {ob.name: False for ob in self.obstacles}
        self.waited = {ob.name: 0.0 for ob in self.obstacles}

    def poses(self) -> dict[str, Pose2D]:
        """Where each mover is now."""
        return {ob.name: route_pose(ob, self.clocks[ob.name]) for ob in self.obstacles}

    def _step_too_close(
        self,
        ob: MovingObstacle,
        robots_xy: np.ndarray,
        robots_radius: np.ndarray,
        gap: np.ndarray,
        dt: float,
    ) -> bool:
        """True when the mover's next step would bring it within :data:`STEP_GAP` of a
        robot it is not already moving away from."""
        nxt = route_pose(ob, self.clocks[ob.name] + dt)
        d = robots_xy - np.array([nxt.x, nxt.y])
        after = np.hypot(d[:, 0], d[:, 1]) - robots_radius - mover_radius(ob)
        return bool(((after < STEP_GAP) & (after < gap)).any())

    def advance(
        self,
        dt: float,
        robots_xy: np.ndarray,
        robots_radius: np.ndarray,
        robots_braking: np.ndarray | None = None,
    ) -> None:
        """Walk each mover on by ``dt`` unless a robot stands close in front of it: within
        :data:`GIVE_WAY_GAP` plus the distance the robot needs to stop (``robots_braking``,
        m; a person steps aside for a robot that is coming fast), or, after
        :data:`GIVE_WAY_PATIENCE` of giving way to robots standing still, when only a
        step would bring it too close."""
        reach = GIVE_WAY_GAP if robots_braking is None else GIVE_WAY_GAP + robots_braking
        now = self.poses()
        for ob in self.obstacles:
            pose = now[ob.name]
            blocked = False
            if len(robots_xy):
                d = robots_xy - np.array([pose.x, pose.y])
                dist = np.hypot(d[:, 0], d[:, 1])
                gap = dist - robots_radius - mover_radius(ob)
                bearing = np.arctan2(d[:, 1], d[:, 0]) - pose.yaw
                ahead = np.cos(bearing) > math.cos(GIVE_WAY_CONE)
                close = (gap < reach) & ahead
                blocked = bool(close.any())
                still = robots_braking is None or bool((robots_braking[close] < 1e-6).all())
                patient = blocked and still
                self.waited[ob.name] = self.waited[ob.name] + dt if patient else 0.0
                if patient and self.waited[ob.name] >= GIVE_WAY_PATIENCE - 1e-9:
                    blocked = False
                blocked = blocked or self._step_too_close(ob, robots_xy, robots_radius, gap, dt)
            self.waiting[ob.name] = blocked
            if not blocked:
                self.clocks[ob.name] += dt
