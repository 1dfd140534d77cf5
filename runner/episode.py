"""An episode: a scenario's fleet in the fleet environment, driven by the planner stack,
checked by FCL and logged.

The loop is the environment's: every control tick the stack turns observations into one
command per robot, the environment moves robots and movers and checks every contact, and
the log records the tick. Time is simulation time, randomness one generator per episode
split per robot, so a seed fixes the log's content.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from planners.episode_metrics import (
    FleetMetrics,
    RobotMetrics,
    fleet_metrics,
    robot_metrics,
    run_samples,
    running_samples,
    sampled,
)
from planners.fleet_metrics import EventLike, RobotTicks, plain_events
from planners.outcomes import Outcome
from runner.env import FleetEnv
from runner.env.backends import BackendName
from runner.env.state import RobotEvent, RobotState
from runner.env.timing import StageTimes
from runner.episode_log import EpisodeLog
from runner.episode_view import EpisodeView
from runner.policy.stack import Decision, PlannerStack, StackOptions, robot_generators
from runner.sim import DriveMode
from runner.stop import StopOnInterrupt
from worlds.scenario import LogDetail
from worlds.world import World

#: One per-tick sample of a robot, as the log holds it: time, x, y, speed, clearance, mode.
Sample = tuple[float, float, float, float, float, str]
Observations = dict[str, dict[str, np.ndarray]]
Infos = dict[str, dict[str, Any]]


@dataclass(frozen=True)
class EpisodeOptions:
    """How to run an episode; None keeps the scenario's own value."""

    seed: int | None = None
    max_time: float | None = None
    global_planner: str | None = None
    local_planner: str | None = None
    gui: bool = False
    drive: DriveMode = "kinematic"
    #: Off, robots drive straight at their goals and nothing avoids anything (for tests
    #: that need a collision).
    planning: bool = True
    #: Right of way between robots (see planners.traffic); off, robots meet as obstacles.
    traffic: bool = True
    #: Real-time pacing for the GUI (sleep so sim time runs no faster than wall time).
    realtime: bool = False
    #: The safety layer between local planners and wheels; None keeps the scenario's.
    safety: bool | None = None
    #: The simulation: PyBullet, or the planar backend (geometric lidar, kinematic drive,
    #: no GUI), which runs large fleets faster.
    backend: BackendName = "pybullet"
    #: What the log holds (full, fleet, summary); None keeps the scenario's ``episode.log``.
    log_detail: LogDetail | None = None


@dataclass(frozen=True)
class Progress:
    """Where a running episode is, for a progress display."""

    sim_time: float
    max_time: float
    done: int
    robots: int
    wall_s: float


@dataclass(frozen=True)
class EpisodeResult:
    """What an episode did: per-robot and fleet metrics, where the log is, how long it took."""

    scenario: str
    seed: int
    robots: tuple[RobotMetrics, ...]
    fleet: FleetMetrics
    sim_time: float
    ticks: int
    physics_steps: int
    wall_s: float
    log_path: Path | None
    interrupted: bool
    stages: StageTimes = field(default_factory=StageTimes)
    messages: int = 0

    @property
    def success(self) -> bool:
        """True when every robot reached all its goals without a collision; in a lifelong
        episode, when every robot worked to the end of the shift without one and no
        deadlock was left unresolved."""
        if self.fleet.lifelong:
            ok = all(r.outcome == Outcome.SHIFT_END and r.collisions == 0 for r in self.robots)
            return ok and not self.fleet.unresolved_deadlocks
        return all(r.arrived for r in self.robots)


def _mode(env: FleetEnv, stack: PlannerStack, s: RobotState) -> str:
    """What the robot does now, for the log: the pilot's mode, or how it ended."""
    return stack.mode(s.id) if s.active else s.status


def _sample(env: FleetEnv, stack: PlannerStack, history: dict[str, list[Sample]]) -> None:
    """Every robot's sample of this tick, from the same numbers the log writes (positions,
    speeds and clearances to the millimetre)."""
    t = env.time
    for s, gap in zip(env.states, env.clearance, strict=True):
        sample = (t, sampled(s.pose.x), sampled(s.pose.y), sampled(s.velocity.v),
                  sampled(gap), _mode(env, stack, s))  # fmt: skip
        history[s.id].append(sample)


def run_episode(
    world: World,
    options: EpisodeOptions = EpisodeOptions(),
    out: Path | None = None,
    scenario_text: str = "",
    progress: Callable[[Progress], None] | None = None,
) -> EpisodeResult:
    """Run one episode of ``world``'s scenario; with ``out``, log it there as MCAP."""
    env = FleetEnv(world, options.backend, max_time=options.max_time, drive=options.drive,
                   gui=options.gui)  # fmt: skip
    seed = world.scenario.seed if options.seed is None else int(options.seed)
    safety = world.scenario.episode.safety if options.safety is None else options.safety
    stack_options = StackOptions(
        options.global_planner, options.local_planner, planning=options.planning,
        traffic=options.traffic, safety=safety,
    )  # fmt: skip
    stack = PlannerStack(env, stack_options, robot_generators(seed, len(env.possible_agents)))
    stack.warm_up()
    wall0 = time.perf_counter()
    try:
        obs, infos = env.reset(seed=seed)
        detail = world.scenario.episode.log if options.log_detail is None else options.log_detail
        with StopOnInterrupt() as stop, EpisodeLog(out, env, stack, scenario_text, detail) as log:
            return _loop(env, stack, log, (obs, infos), options, progress, wall0, out, stop)
    finally:
        env.close()


def _loop(
    env: FleetEnv,
    stack: PlannerStack,
    log: EpisodeLog,
    first: tuple[Observations, Infos],
    options: EpisodeOptions,
    progress: Callable[[Progress], None] | None,
    wall0: float,
    out: Path | None,
    stop: StopOnInterrupt,
) -> EpisodeResult:
    """Tick until every robot has ended, time is up or Ctrl-C asks to stop (at a tick's
    end); the metrics of what happened."""
    history: dict[str, list[Sample]] = {rid: [] for rid in env.possible_agents}
    timings = env.timings
    interrupted = False
    obs, infos = first
    view = EpisodeView.of(env, stack) if options.gui else None
    paced_from = time.perf_counter()  # real time counts from the first tick, not from reset
    timings.setup = paced_from - wall0
    try:
        decision = _decide(env, stack, obs, infos)
        _sample(env, stack, history)
        log.start()
        while env.agents:
            if stop.requested:
                raise KeyboardInterrupt
            if env.tick > 0:
                decision = _decide(env, stack, obs, infos)
            if view is not None:
                view.update()
            obs, _, _, _, infos = env.step(decision.actions)
            _sample(env, stack, history)
            c2 = time.perf_counter()
            log.tick()
            timings.logging += time.perf_counter() - c2
            if progress is not None and env.tick % max(1, round(1.0 / env.dt)) == 0:
                done = sum(not s.active for s in env.states)
                wall = time.perf_counter() - wall0
                progress(Progress(env.time, env.max_time, done, len(env.states), wall))
            if options.realtime:
                lag = env.time - (time.perf_counter() - paced_from)
                if lag > 0:
                    time.sleep(lag)
    except KeyboardInterrupt:
        interrupted = True
        for samples in history.values():  # a tick checked but not logged is dropped
            del samples[log.ticks :]
        for s in env.states:
            s.end(Outcome.TIMEOUT, env.time)
        _sample(env, stack, history)
        log.tick()
    t = env.time
    timings.safety = stack.safety_seconds
    timings.coordination = stack.coordination_seconds
    robots = tuple(_metrics(s, stack, history[s.id], t) for s in env.states)
    fleet = episode_fleet_metrics(robots, history, _episode_events(env, stack), t)
    c5 = time.perf_counter()
    log.finish(t, robots, fleet, interrupted)
    timings.logging += time.perf_counter() - c5
    return EpisodeResult(
        scenario=env.world.scenario.name, seed=env.seed, robots=robots, fleet=fleet,
        sim_time=t, ticks=env.tick, physics_steps=env.tick * env.substeps,
        wall_s=time.perf_counter() - wall0, log_path=out, interrupted=interrupted,
        stages=timings, messages=log.messages,
    )  # fmt: skip


def _decide(env: FleetEnv, stack: PlannerStack, obs: Observations, infos: Infos) -> Decision:
    """The stack's commands for this tick; the robots it gave up on end as stuck."""
    c0 = time.perf_counter()
    decision = stack.act(obs, infos)
    for rid in decision.give_up:
        env.retire(rid, Outcome.STUCK)
    env.timings.planning += time.perf_counter() - c0
    return decision


def _metrics(s: RobotState, stack: PlannerStack, samples: list[Sample], t: float) -> RobotMetrics:
    """The robot's metrics from the same per-tick samples the log holds."""
    _, xs, ys, _, gaps, modes = zip(*samples, strict=True)
    keep = run_samples(modes)
    xy = np.column_stack([xs, ys])[keep]
    events = sorted([*s.events, *stack.pilots[s.id].events], key=lambda e: e.time)
    return robot_metrics(
        s.id, s.status, xy, s.end_time if s.end_time is not None else t, s.task_times,
        0 if s.lifelong else len(s.tasks), np.asarray(gaps)[keep],
        [(e.kind, e.detail) for e in events],
    )  # fmt: skip


def _episode_events(env: FleetEnv, stack: PlannerStack) -> list[RobotEvent]:
    """Every event of the episode as the log holds it: the fleet's (orders released), then
    each robot's, from the environment and from its pilot."""
    robots = [e for s in env.states for e in (*s.events, *stack.pilots[s.id].events)]
    return [*env.fleet_events, *robots]


def robot_ticks(robot: str, samples: Sequence[Sample]) -> RobotTicks:
    """A robot's per-tick samples as the fleet figures read them."""
    if not samples:
        empty = np.zeros(0)
        return RobotTicks(robot, empty, empty, empty, empty, np.zeros(0, dtype=bool))
    t, x, y, v, _, modes = zip(*samples, strict=True)
    return RobotTicks(robot, *(np.asarray(c, dtype=float) for c in (t, x, y, v)),
                      running_samples(modes))  # fmt: skip


def episode_fleet_metrics(
    robots: Sequence[RobotMetrics],
    history: Mapping[str, Sequence[Sample]],
    events: Sequence[EventLike],
    t: float,
) -> FleetMetrics:
    """The fleet's metrics from the robots' metrics, the per-tick samples and every event of
    the episode, as the analysis recomputes them from the log."""
    ticks = [robot_ticks(r.robot, history.get(r.robot, ())) for r in robots]
    return fleet_metrics(robots, t, plain_events(events), ticks)
