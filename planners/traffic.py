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
from scipy.spatial import cKDTree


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
        bold = self._bold_until > t
        rank = np.arange(n) - np.where(bold, n, 0)
        brake = np.abs(speed) ** 2 / (2.0 * accel) + np.abs(speed) * p.reaction
        # No robot farther than this from another can be in its way: a pair is close only
        # within its gap horizon, at most the margin, both brakes and both radii.
        reach = p.margin + 2.0 * float(brake.max()) + 2.0 * float(radius.max())
        i, j = _ordered_pairs(xy, reach)
        diff = xy[j] - xy[i]
        gap = np.hypot(diff[:, 0], diff[:, 1]) - radius[i] - radius[j]
        bearing = np.arctan2(diff[:, 1], diff[:, 0]) - yaw[i]
        ahead = np.cos(bearing) > math.cos(p.cone)
        horizon = p.margin + brake[i] + brake[j]
        close = (gap < horizon) & ahead & (rank[j] < rank[i]) & active[j] & active[i]
        wait = np.zeros(n, dtype=bool)
        wait[i[close]] = True
        wait &= active & ~bold
        # Each waiting robot's blocker: the nearest robot it gives way to (ties: the first).
        ci, cj, cg = i[close], j[close], gap[close]
        order = np.lexsort((cj, cg, ci))
        first = order[np.r_[True, ci[order][1:] != ci[order][:-1]]] if len(order) else order
        self.blocker = np.full(n, -1)
        self.blocker[ci[first]] = cj[first]
        self.blocker[~wait] = -1
        self._waited = np.where(wait, self._waited + dt, 0.0)
        tired = self._waited >= p.patience
        self._bold_until = np.where(tired, t + p.patience, self._bold_until)
        self._waited[tired] = 0.0
        self.tired = tired
        return wait


def _ordered_pairs(xy: np.ndarray, reach: float) -> tuple[np.ndarray, np.ndarray]:
    """Every ordered pair (i, j), i != j, of points at most ``reach`` apart, sorted by i then
    j: the fleet's near pairs from a k-d tree instead of all N x N of them."""
    n = len(xy)
    if not math.isfinite(reach):
        i, j = np.nonzero(~np.eye(n, dtype=bool))
        return i, j
    pairs = cKDTree(xy).query_pairs(reach, output_type="ndarray")
    i = np.concatenate([pairs[:, 0], pairs[:, 1]]).astype(np.int64)
    j = np.concatenate([pairs[:, 1], pairs[:, 0]]).astype(np.int64)
    order = np.lexsort((j, i))
    return i[order], j[order]
