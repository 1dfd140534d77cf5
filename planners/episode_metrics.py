"""Episode metrics, defined once: per robot from its trajectory and events, per fleet.

The runner computes these live at the end of an episode and the analysis recomputes them
from a log with the same functions, so the two agree by construction. The fleet's order,
waiting and deadlock figures come from :mod:`planners.fleet_metrics`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from planners.fleet_metrics import (
    Event,
    RobotTicks,
    deadlock_time,
    deadlocks_from_events,
    has_orders,
    holdings,
    idle_while_waiting,
    orders_from_events,
    service_stats,
    unresolved,
    utilisation,
    wait_share,
)
from planners.metrics import path_length, smoothness, trajectory_turns
from planners.outcomes import OUTCOMES, EventKind, Outcome

#: Steps per metre (per m/s) the fleet state keeps a robot's position, speed and clearance to.
SAMPLE_STEPS_PER_M = 1000


def sampled(value: float) -> float:
    """A position, speed or clearance as the fleet state keeps it, to the millimetre (inf and
    NaN as they are). The log stores whole millimetres and the runner computes its metrics
    from these same numbers, so the metrics of a log are the live ones, bit for bit."""
    v = float(value)
    return round(v * SAMPLE_STEPS_PER_M) / SAMPLE_STEPS_PER_M if math.isfinite(v) else v


def running_samples(modes: Sequence[str]) -> np.ndarray:
    """Which of a robot's per-tick samples it was running on the floor: every sample
    before the first one that shows its outcome (after that it stands, parks or has left
    the floor, and its pose and clearance say nothing about its run)."""
    ended = np.isin(np.asarray(modes, dtype=object), OUTCOMES)
    return ~np.logical_or.accumulate(ended)


def run_samples(modes: Sequence[str]) -> np.ndarray:
    """Which of a robot's per-tick samples belong to its run: every sample while it runs,
    and the first one that shows its outcome (the pose where it ended, still on the floor:
    a robot that leaves is taken off after that tick). Path and clearance figures use only
    these, so a robot that left the floor stops counting."""
    ended = ~running_samples(modes)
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
    done, total = len(task_times), tasks_total
    assigned = kinds.count(EventKind.ORDER_ASSIGNED)
    if assigned:
        # A robot working orders: its tasks are the picks and drops of the orders it got
        # (its trips to park, and the idle spells between, are no tasks).
        done = kinds.count(EventKind.ORDER_PICKED) + kinds.count(EventKind.ORDER_DONE)
        total = 2 * assigned
    return RobotMetrics(
        robot=robot,
        outcome=outcome,
        tasks_done=done,
        tasks_total=total,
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
    """What the fleet did: arrivals, makespan, sum of costs, throughput, safety, and for a
    lifelong episode its orders, service times, utilisation, waiting and deadlocks (0 or
    None for an episode without orders; see docs/analysis.md for each definition)."""

    robots: int
    arrived: int
    arrival_rate: float
    makespan_s: float
    sum_of_costs_s: float
    tasks_done: int
    tasks_per_hour: float
    collisions: int
    #: Deadlock cycles, counted by cycle id (older logs: by robot pair).
    deadlocks: int
    duration_s: float
    #: The safety layer's interventions over the fleet (slowdowns and stops).
    interventions: int = 0
    orders_released: int = 0
    orders_done: int = 0
    #: Orders done per hour of the episode.
    throughput_per_hour: float = 0.0
    #: Release to drop of the orders done: median and 95th percentile (None: none done).
    service_median_s: float | None = None
    service_p95_s: float | None = None
    #: Time robots held an order over robots x duration (None without orders).
    utilisation: float | None = None
    #: Share of robot-ticks with an order in which the robot stood (None: no such tick).
    wait_share: float | None = None
    #: Seconds in deadlock cycles (unresolved ones counted to the end), and how many never
    #: resolved.
    deadlock_time_s: float = 0.0
    unresolved_deadlocks: int = 0
    #: The longest stretch (s) in which an order waited for a robot while a robot on the
    #: floor held none (None without orders).
    idle_while_waiting_s: float | None = None

    @property
    def lifelong(self) -> bool:
        """True when the episode had an order stream (its order figures mean something)."""
        return self.utilisation is not None


def fleet_metrics(
    robots: Sequence[RobotMetrics],
    duration_s: float,
    events: Sequence[Event] = (),
    ticks: Sequence[RobotTicks] = (),
) -> FleetMetrics:
    """Fleet figures from the robots' metrics, every event of the episode (plain tuples,
    see :func:`planners.fleet_metrics.plain_events`) and each robot's per-tick samples.

    Makespan is when the last arrived robot finished (the episode's length when any robot
    did not arrive); sum of costs adds every robot's time; the order figures are those of
    :mod:`planners.fleet_metrics`, None or 0 for an episode without orders."""
    n = len(robots)
    arrived = sum(r.arrived for r in robots)
    done = sum(r.tasks_done for r in robots)
    makespan = max((r.time_s for r in robots), default=0.0) if arrived == n else duration_s
    cycles = deadlocks_from_events(events)
    lifelong = has_orders(events)
    orders = orders_from_events(events)
    ends = {r.robot: r.time_s for r in robots}
    held = holdings(events, ends)
    median, p95 = service_stats(orders)
    orders_done = sum(o.done_s is not None for o in orders)
    return FleetMetrics(
        robots=n,
        arrived=arrived,
        arrival_rate=arrived / n if n else 1.0,
        makespan_s=float(makespan),
        sum_of_costs_s=float(sum(r.time_s for r in robots)),
        tasks_done=done,
        tasks_per_hour=done * 3600.0 / duration_s if duration_s > 0 else 0.0,
        collisions=sum(r.collisions for r in robots),
        deadlocks=len(cycles),
        duration_s=float(duration_s),
        interventions=sum(r.safety_slowdowns + r.safety_stops for r in robots),
        orders_released=len(orders),
        orders_done=orders_done,
        throughput_per_hour=orders_done * 3600.0 / duration_s if duration_s > 0 else 0.0,
        service_median_s=median,
        service_p95_s=p95,
        utilisation=utilisation(held, n, duration_s) if lifelong else None,
        wait_share=wait_share(ticks, held) if lifelong else None,
        deadlock_time_s=deadlock_time(cycles, duration_s),
        unresolved_deadlocks=unresolved(cycles),
        idle_while_waiting_s=(
            idle_while_waiting(orders, held, ends, duration_s) if lifelong else None
        ),
    )
