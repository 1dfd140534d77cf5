"""Right of way between robots of one fleet: who waits when two robots close in.

A potential field treats another robot as a still obstacle, so two robots heading at each
other both brake late, and nose into each other. A fleet manager knows every robot's pose,
so it can give way cleanly: a robot waits while a robot of higher priority is in the cone
ahead of it, closer (surface to surface) than both need to stop plus a margin. The robot
with the right of way drives on and its local planner steers round the one that waits. A
robot that has waited ``patience`` seconds is told to find another way (its pilot replans
round the robots it senses) and is let go for as long again, so no pair waits forever;
it never pushes: the safety layer still keeps it from driving into anyone.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class TrafficParams:
    """The right-of-way rule's distances and times."""

    #: A robot of higher priority ahead makes a robot wait within this surface gap (m) plus
    #: both robots' braking distances and ``reaction`` seconds of their closing speed.
    margin: float = 0.5
    reaction: float = 0.2
    #: Half-angle (rad) of the cone ahead of the robot that counts as "in its way".
    cone: float = math.radians(70.0)
    #: Seconds a robot waits before it takes the way itself, for as long again.
    patience: float = 5.0

    def __post_init__(self) -> None:
        """Reject values that make no rule, naming the field."""
        for name in ("margin", "reaction", "cone", "patience"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"TrafficParams.{name} must be a positive number, got {value!r}")


@dataclass
class RightOfWay:
    """The rule's state over an episode: how long each robot has waited."""

    params: TrafficParams
    count: int
    _waited: np.ndarray | None = None
    _bold_until: np.ndarray | None = None
    #: (N,) True for the robots that ran out of patience at the last call.
    tired: np.ndarray | None = None
    #: (N,) the nearest robot each waiting robot gave way to at the last call (-1: none).
    blocker: np.ndarray | None = None

    def __post_init__(self) -> None:
        """Start with no robot having waited or been given way."""
        self._waited = np.zeros(self.count)
        self._bold_until = np.full(self.count, -math.inf)

    def waits(
        self,
        t: float,
        dt: float,
        xy: np.ndarray,
        yaw: np.ndarray,
        radius: np.ndarray,
        active: np.ndarray,
        speed: np.ndarray,
        accel: np.ndarray,
    ) -> np.ndarray:
        """(N,) True for each robot that must wait this tick. Priority is the robot's order
        (the first robot has it), except that a robot out of patience goes first."""
        p = self.params
        n = len(xy)
        assert self._waited is not None and self._bold_until is not None
        if n < 2:
            self.tired, self.blocker = np.zeros(n, dtype=bool), np.full(n, -1)
            return np.zeros(n, dtype=bool)
        diff = xy[None, :, :] - xy[:, None, :]  # [i, j] = j - i
        dist = np.hypot(diff[..., 0], diff[..., 1])
        gap = dist - radius[:, None] - radius[None, :]
        bearing = np.arctan2(diff[..., 1], diff[..., 0]) - yaw[:, None]
        ahead = np.cos(bearing) > math.cos(p.cone)
        bold = self._bold_until > t
        rank = np.arange(n) - np.where(bold, n, 0)
        higher = rank[None, :] < rank[:, None]  # [i, j]: j goes before i
        brake = np.abs(speed) ** 2 / (2.0 * accel) + np.abs(speed) * p.reaction
        horizon = p.margin + brake[:, None] + brake[None, :]
        close = (gap < horizon) & ahead & higher & active[None, :] & active[:, None]
        np.fill_diagonal(close, False)
        wait = close.any(axis=1) & active & ~bold
        self.blocker = np.where(wait, np.where(close, gap, np.inf).argmin(axis=1), -1)
        self._waited = np.where(wait, self._waited + dt, 0.0)
        tired = self._waited >= p.patience
        self._bold_until = np.where(tired, t + p.patience, self._bold_until)
        self._waited[tired] = 0.0
        self.tired = tired
        return wait
