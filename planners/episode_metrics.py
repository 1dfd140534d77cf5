"""Episode metrics, defined once: per robot from its trajectory and events, per fleet.

The runner computes these live at the end of an episode and the analysis recomputes them
from a log with the same functions, so the two agree by construction.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from planners.metrics import path_length, smoothness, trajectory_turns
from planners.outcomes import OUTCOMES, EventKind, Outcome


def run_samples(modes: Sequence[str]) -> np.ndarray:
    """Which of a robot's per-tick samples belong to its run: every sample while it runs,
    and the first one that shows its outcome (the pose where it ended)."""
    ended = np.isin(np.asarray(modes, dtype=object), OUTCOMES)
    keep = ~ended
    first = int(np.argmax(ended)) if ended.any() else -1
    if first >= 0:
        keep[first] = True
        keep[first + 1 :] = False
    return keep


@dataclass(frozen=True)
class RobotMetrics:
    """What one robot did in an episode."""

    robot: str
    outcome: str
    tasks_done: int
    tasks_total: int
    length_m: float
    turns: int
    smoothness: float
    time_s: float
    task_times_s: tuple[float, ...]
    collisions: int
    min_clearance_m: float
    mean_clearance_m: float
    local_minima: int
    escapes: int
    annealing_iterations: int
    virtual_targets: int
    replans: int
    #: The safety layer's interventions: commands slowed, and commands stopped.
    safety_slowdowns: int = 0
    safety_stops: int = 0

    @property
    def arrived(self) -> bool:
        """True when the robot did every task without a collision."""
        return self.outcome == Outcome.REACHED and self.collisions == 0


def robot_metrics(
    robot: str,
    outcome: str,
    trajectory: np.ndarray,
    end_time: float,
    task_times: Sequence[float],
    tasks_total: int,
    clearances: np.ndarray,
    events: Sequence[tuple[str, Mapping[str, object]]],
) -> RobotMetrics:
    """Metrics of one robot from its sampled trajectory (N, 2), per-tick clearances and its
    events as (kind, detail) (``plan`` is a task's first path, ``replan`` a later one;
    annealing iterations add up the ``iterations`` of every annealing run)."""
    xy = np.asarray(trajectory, dtype=float).reshape(-1, 2)
    c = np.asarray(clearances, dtype=float)
    finite = c[np.isfinite(c)]
    kinds = [kind for kind, _ in events]
    annealing_iterations = sum(
        int(float(detail.get("iterations", 0)))  # type: ignore[arg-type]
        for kind, detail in events
        if kind in ("annealing_escaped", "annealing_failed")
    )
    return RobotMetrics(
        robot=robot,
        outcome=outcome,
        tasks_done=len(task_times),
        tasks_total=tasks_total,
        length_m=path_length(xy),
        turns=trajectory_turns(xy),
        smoothness=smoothness(xy) if len(xy) >= 2 else 1.0,
        time_s=float(end_time),
        task_times_s=tuple(float(v) for v in task_times),
        collisions=kinds.count("collision"),
        min_clearance_m=float(finite.min()) if len(finite) else math.inf,
        mean_clearance_m=float(finite.mean()) if len(finite) else math.inf,
        local_minima=kinds.count("local_minimum"),
        escapes=kinds.count("annealing_escaped"),
        annealing_iterations=int(annealing_iterations),
        virtual_targets=kinds.count("virtual_target_set"),
        replans=kinds.count("replan"),
        safety_slowdowns=kinds.count(EventKind.SAFETY_SLOW),
        safety_stops=kinds.count(EventKind.SAFETY_STOP),
    )


@dataclass(frozen=True)
class FleetMetrics:
    """What the fleet did: arrivals, makespan, sum of costs, throughput, safety."""

    robots: int
    arrived: int
    arrival_rate: float
    makespan_s: float
    sum_of_costs_s: float
    tasks_done: int
    tasks_per_hour: float
    collisions: int
    deadlocks: int
    duration_s: float
    #: The safety layer's interventions over the fleet (slowdowns and stops).
    interventions: int = 0


def fleet_metrics(
    robots: Sequence[RobotMetrics], duration_s: float, deadlocks: int
) -> FleetMetrics:
    """Fleet figures: makespan is when the last arrived robot finished (the episode's length
    when any robot did not arrive); sum of costs adds every robot's time."""
    n = len(robots)
    arrived = sum(r.arrived for r in robots)
    done = sum(r.tasks_done for r in robots)
    makespan = max((r.time_s for r in robots), default=0.0) if arrived == n else duration_s
    return FleetMetrics(
        robots=n,
        arrived=arrived,
        arrival_rate=arrived / n if n else 1.0,
        makespan_s=float(makespan),
        sum_of_costs_s=float(sum(r.time_s for r in robots)),
        tasks_done=done,
        tasks_per_hour=done * 3600.0 / duration_s if duration_s > 0 else 0.0,
        collisions=sum(r.collisions for r in robots),
        deadlocks=int(deadlocks),
        duration_s=float(duration_s),
        interventions=sum(r.safety_slowdowns + r.safety_stops for r in robots),
    )
