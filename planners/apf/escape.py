"""The annealing escape of the APF planner: walks down the shaped field, and the Metropolis
search for a point whose walk leaves the basin the robot is caught in."""

from __future__ import annotations

import math
from collections import deque

import numpy as np

from planners.annealing import AnnealResult, anneal
from planners.apf.params import ApfParams
from planners.apf.scan_geometry import EPS, clear, norm
from planners.apf.shaping import energy, shaped_force
from planners.fields import nearest_per_obstacle
from planners.local_types import LocalObservation

#: An escape's walk must end at least this much (m) nearer the goal than the bottom of the
#: basin, so a walk that ends on the same rim a few centimetres on is no escape.
ESCAPE_GAIN = 0.1
#: A walk has stalled when its last ``STALL_TRAIL`` points lie within ``STALL_SPAN`` descent
#: steps of each other: it is circling in a basin (ten steps cover a metre when it is not).
STALL_TRAIL = 10
STALL_SPAN = 2


def settle(
    p: ApfParams,
    q: np.ndarray,
    goal: np.ndarray,
    points: np.ndarray,
    clusters: np.ndarray,
    max_steps: int | None = None,
) -> tuple[np.ndarray, bool]:
    """Follow the field from q in ``descent_step`` steps until it stalls; return where it
    ends and whether it reached the goal. Blocked steps end the walk."""
    y = q.copy()
    trail: deque[np.ndarray] = deque(maxlen=STALL_TRAIL)
    for _ in range(p.descent_steps if max_steps is None else max_steps):
        near = nearest_per_obstacle(y, points, clusters)
        f = shaped_force(p, y, goal, near, goal)
        n = norm(f)
        if n < EPS:
            break
        nxt = y + (p.descent_step / n) * f
        if not clear(nxt, nearest_per_obstacle(nxt, points, clusters), p.field_params.radius):
            break
        y = nxt
        if norm(goal - y) <= p.goal_tolerance:
            return y, True
        trail.append(y)
        if len(trail) == trail.maxlen and norm(trail[-1] - trail[0]) < STALL_SPAN * p.descent_step:
            break
    return y, False


def lead(
    p: ApfParams, q: np.ndarray, goal: np.ndarray, points: np.ndarray, clusters: np.ndarray
) -> np.ndarray:
    """Where the robot heads after an escape: ``escape_lead`` metres down the field's
    walk from the escape point q, so it passes the obstacle rather than stopping at q."""
    steps = max(1, round(p.escape_lead / p.descent_step))
    end, _ = settle(p, q, goal, points, clusters, max_steps=steps)
    return end


def anneal_escape(
    p: ApfParams, obs: LocalObservation, x: np.ndarray, goal: np.ndarray, rng: np.random.Generator
) -> AnnealResult:
    """Metropolis search for a point whose descent ends somewhere other than the basin
    the robot is caught in (and nearer the goal), or at the goal."""
    points, clusters = obs.points, obs.clusters
    bottom, _ = settle(p, x, goal, points, clusters)
    bottom_gap = norm(goal - bottom)

    def candidate_energy(q: np.ndarray) -> float:
        """The shaped potential at q; infinite where the robot would touch an obstacle."""
        near = nearest_per_obstacle(q, points, clusters)
        if norm(q - x) > EPS and not clear(q, near, p.field_params.radius):
            return math.inf
        return energy(p, q, goal, near)

    def escaped(q: np.ndarray) -> bool:
        """Far enough from the minimum, and the walk from q arrives or ends in another
        basin nearer the goal."""
        if norm(q - x) < p.escape_distance:
            return False
        end, arrived = settle(p, q, goal, points, clusters)
        if arrived:
            return True
        return norm(end - bottom) > p.trap_radius and norm(goal - end) < bottom_gap - ESCAPE_GAIN

    return anneal(candidate_energy, x.copy(), rng, p.anneal, escaped)
