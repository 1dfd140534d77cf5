"""Episode figures recomputed from a log with the runner's own metric functions.

Per robot, :func:`planners.episode_metrics.robot_metrics` gets the logged samples that
:func:`~planners.episode_metrics.run_samples` selects, the outcome and end time of the robot's
first ending event, its task_done times and all its events, exactly as the runner's live
summary does; the fleet goes through :func:`~planners.episode_metrics.fleet_metrics` with
every logged event and each robot's ``/aisle/state`` samples. The log's own summary is never
copied: it is only compared with, to flag any disagreement.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass, fields
from typing import Any

import numpy as np

from analysis.episode import Episode, LoggedEvent
from planners.episode_metrics import (
    FleetMetrics,
    RobotMetrics,
    fleet_metrics,
    robot_metrics,
    run_samples,
    running_samples,
)
from planners.fleet_metrics import Event, RobotTicks, deadlocks_from_events, plain_events
from planners.outcomes import ENDINGS, RUNNING


@dataclass(frozen=True)
class PlanningTimes:
    """Wall-clock time of one robot's planning calls, global and local (s; NaN for none)."""

    robot: str
    global_calls: int
    global_median_s: float
    global_p99_s: float
    global_max_s: float
    local_calls: int
    local_median_s: float
    local_p99_s: float
    local_max_s: float


@dataclass(frozen=True)
class Analysis:
    """Everything `aisle analyse` reports about one log."""

    log: str
    scenario: str
    seed: int | None
    planners: Mapping[str, Any]
    robots: tuple[RobotMetrics, ...]
    planning: tuple[PlanningTimes, ...]
    fleet: FleetMetrics
    truncated: bool
    truncated_at_s: float | None
    live_differences: tuple[str, ...] | None


def outcome(events: Sequence[LoggedEvent]) -> tuple[str, float | None]:
    """The outcome and end time of a robot's first ending event, (running, None) without one."""
    for e in events:
        if e.kind in ENDINGS:
            return ENDINGS[e.kind], e.time
    return RUNNING, None


def deadlocks(events: Sequence[LoggedEvent]) -> int:
    """Deadlock cycles by cycle id (each member logs one; older logs: robot pairs)."""
    return len(deadlocks_from_events(plain_events(events)))


def fleet_events(episode: Episode) -> tuple[Event, ...]:
    """Every logged event as the fleet figures read them."""
    return plain_events(episode.events)


def robot_ticks(episode: Episode) -> list[RobotTicks]:
    """Each robot's logged per-tick time, position, speed and whether it was running."""
    out = []
    for robot in episode.robots:
        track = episode.trajectories.get(robot)
        if track is None:
            empty = np.zeros(0)
            out.append(RobotTicks(robot, empty, empty, empty, empty, np.zeros(0, dtype=bool)))
        else:
            running = running_samples(track.modes)
            out.append(RobotTicks(robot, track.t, track.x, track.y, track.v, running))
    return out


def robot_figures(episode: Episode, robot: str) -> RobotMetrics:
    """One robot's metrics from its logged samples and events."""
    events = episode.robot_events(robot)
    result, end = outcome(events)
    track = episode.trajectories.get(robot)
    if track is None or not len(track):
        xy, clearance, last = np.zeros((0, 2)), np.zeros(0), episode.end_time_s
    else:
        keep = run_samples(track.modes)
        xy, clearance, last = track.xy[keep], track.clearance[keep], float(track.t[-1])
    task_times = [e.time for e in events if e.kind == "task_done"]
    info = episode.infos.get(robot)
    total = len(info.tasks) if info is not None else len(task_times)
    return robot_metrics(
        robot,
        result,
        xy,
        last if end is None else end,
        task_times,
        total,
        clearance,
        [(e.kind, e.detail) for e in events],
    )


def _stats(seconds: np.ndarray) -> tuple[int, float, float, float]:
    """Count, median, 99th percentile and maximum; NaN figures when there are no calls."""
    s = np.asarray(seconds, dtype=float)
    if not len(s):
        return 0, math.nan, math.nan, math.nan
    median, p99 = np.percentile(s, [50.0, 99.0])
    return len(s), float(median), float(p99), float(s.max())


def planning_times(episode: Episode, robot: str) -> PlanningTimes:
    """Median, p99 and maximum wall time of one robot's global and local planning calls."""
    calls = episode.timings.get(robot)
    empty = np.zeros(0)
    g = _stats(calls.global_s if calls is not None else empty)
    loc = _stats(calls.local_s if calls is not None else empty)
    return PlanningTimes(robot, *g, *loc)


def _same(live: Any, ours: Any) -> bool:
    """True when a summary value (JSON: null for non-finite, lists for tuples) is ours."""
    if isinstance(ours, tuple):
        return (
            isinstance(live, list)
            and len(live) == len(ours)
            and all(_same(a, b) for a, b in zip(live, ours, strict=True))
        )
    if isinstance(ours, float) and not math.isfinite(ours):
        return live is None
    return live == ours


def live_differences(
    summary: Mapping[str, Any], robots: Sequence[RobotMetrics], fleet: FleetMetrics
) -> tuple[str, ...]:
    """Where the log's live summary disagrees with the recomputed figures (none expected)."""
    out: list[str] = []
    live_robots = {r.get("robot"): r for r in summary.get("robots", [])}
    for r in robots:
        live = live_robots.get(r.robot, {})
        for f in fields(r):
            ours = getattr(r, f.name)
            if not _same(live.get(f.name), ours):
                out.append(f"{r.robot}.{f.name}: live {live.get(f.name)!r}, log {ours!r}")
    live_fleet = summary.get("fleet", {})
    for key, ours in asdict(fleet).items():
        if key not in live_fleet:
            continue  # an older log, written before the figure existed
        if not _same(live_fleet.get(key), ours):
            out.append(f"fleet.{key}: live {live_fleet.get(key)!r}, log {ours!r}")
    return tuple(out)


def analyse(episode: Episode) -> Analysis:
    """Every figure of one episode, per robot and for the fleet."""
    robots = tuple(robot_figures(episode, r) for r in episode.robots)
    fleet = fleet_metrics(robots, episode.end_time_s, fleet_events(episode), robot_ticks(episode))
    summary = episode.live_summary
    return Analysis(
        log=str(episode.path),
        scenario=episode.scenario,
        seed=episode.seed,
        planners=episode.planners,
        robots=robots,
        planning=tuple(planning_times(episode, r) for r in episode.robots),
        fleet=fleet,
        truncated=episode.truncated,
        truncated_at_s=episode.end_time_s if episode.truncated else None,  # last whole tick
        live_differences=None if summary is None else live_differences(summary, robots, fleet),
    )
