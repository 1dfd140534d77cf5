"""The roadmap alone: a coordinator's robots hop from place to place in lockstep, with no
physics, no local planning and no acceleration, each hop taking one place spacing at full
speed. What this fleet serves is the ideal the continuous fleet is measured against."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from planners.coordination.base import FleetView
from planners.coordination.pibt import PibtCoordinator
from worlds.roadmap import Roadmap

#: Goals for the robots at a step: (time, positions (N, 2)) -> ((N, 2) goals, NaN for
#: none; (N,) busy).
GoalSource = Callable[[float, np.ndarray], tuple[np.ndarray, np.ndarray]]


@dataclass(frozen=True)
class LockstepResult:
    """Where every robot stood after each step, and the step's length (s)."""

    positions: np.ndarray
    step_s: float
    #: The most robots that ever held one place at once (1 when nothing overlapped).
    most_on_one_place: int


def hop_seconds(roadmap: Roadmap, speed: float) -> float:
    """One hop of the lockstep: the median lane's length at ``speed`` (m/s)."""
    a, d = np.nonzero(roadmap.neighbours >= 0)
    if len(a) == 0:
        return 0.0
    b = roadmap.neighbours[a, d]
    lengths = np.hypot(*(roadmap.centres[a] - roadmap.centres[b]).T)
    return float(np.median(lengths)) / speed


def run_lockstep(
    roadmap: Roadmap,
    coordinator: PibtCoordinator,
    starts: np.ndarray,
    goals: GoalSource,
    steps: int,
    step_s: float,
    radius: float,
) -> LockstepResult:
    """Step the coordinator ``steps`` times; after each step every robot stands on the last
    place it was cleared to."""
    n = len(starts)
    xy = np.asarray(starts, dtype=float).copy()
    ones = np.ones(n, dtype=bool)
    radii = np.full(n, radius)
    trail = np.empty((steps, n, 2))
    most = 0
    for k in range(steps):
        t = k * step_s
        g, busy = goals(t, xy)
        view = FleetView(t, xy, np.zeros(n), np.zeros(n), radii, np.ones(n), ones, ones, g, busy)
        if k == 0:
            coordinator.reset(view)
        coordinator.step(view)
        holds = coordinator.holds
        for i in range(n):
            target = holds.target(i)
            if target >= 0:
                xy[i] = roadmap.centres[target]
        counts = np.bincount(
            np.concatenate(
                [np.asarray(h, dtype=np.int64) for h in holds.held] or [np.zeros(0, np.int64)]
            ),
            minlength=roadmap.size,
        )
        most = max(most, int(counts.max(initial=0)))
        trail[k] = xy
    return LockstepResult(trail, step_s, most)
