"""The episode loop: a scenario's fleet in PyBullet, planned, checked by FCL and logged.

Per control tick: moving obstacles follow their routes; robots whose lidar is due scan
(one batched ray test); each robot's agent turns its scan into a command; robots move
(integrated unicycle by default, or wheel motors); physics steps; FCL checks every
robot's contacts and clearance; the recorder logs the tick. Time is simulation time,
randomness one generator per episode split per robot, so a seed fixes the log's content.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal

import numpy as np

from planners import grid_search, smoothing
from planners.episode_metrics import (
    FleetMetrics,
    RobotMetrics,
    fleet_metrics,
    robot_metrics,
    run_samples,
)
from planners.local_registry import make_local_planner, warm_up_local_planner
from planners.local_types import STOP
from planners.traffic import RightOfWay, TrafficParams
from robots.kinematics import UnicycleLimits, integrate
from robots.lidar import cluster_points
from robots.spec import get_spec
from runner.agent import RUNNING, RobotAgent
from runner.episode_log import EpisodeLog
from runner.movers import Movers
from runner.sim import Sim
from runner.tasks import task_queue
from worlds.scenario import PlannerChoice
from worlds.world import World

#: Sensed points further apart than this along the scan belong to different obstacles.
CLUSTER_GAP = 0.5
#: Potential-field robots in a fleet brake for things coming at them this fast (m/s).
FLEET_APPROACH_SPEED = 1.0
#: Two stalled robots whose surfaces are closer than this (m) are in a deadlock.
DEADLOCK_GAP = 1.0


@dataclass(frozen=True)
class EpisodeOptions:
    """How to run an episode; None keeps the scenario's own value."""

    seed: int | None = None
    max_time: float | None = None
    global_planner: str | None = None
    local_planner: str | None = None
    gui: bool = False
    drive: Literal["kinematic", "wheels"] = "kinematic"
    #: Off, robots drive straight at their goals and nothing avoids anything (for tests
    #: that need a collision).
    planning: bool = True
    #: Right of way between robots (see planners.traffic); off, robots meet as obstacles.
    traffic: bool = True
    #: Real-time pacing for the GUI (sleep so sim time runs no faster than wall time).
    realtime: bool = False


@dataclass(frozen=True)
class Progress:
    """Where a running episode is, for a progress display."""

    sim_time: float
    max_time: float
    done: int
    robots: int
    wall_s: float


@dataclass
class StageTimes:
    """Wall time (s) the loop spent in each stage, for the benchmark's breakdown."""

    physics: float = 0.0
    sensing: float = 0.0
    planning: float = 0.0
    checks: float = 0.0
    logging: float = 0.0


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
        """True when every robot reached all its goals without a collision."""
        return all(r.arrived for r in self.robots)


def _agents(world: World, options: EpisodeOptions, seed: int, dt: float) -> list[RobotAgent]:
    """One agent per robot, each with its own generator split from the episode's seed."""
    scenario = world.scenario
    streams = np.random.SeedSequence(seed).spawn(len(scenario.robots))
    agents = []
    for robot, stream in zip(scenario.robots, streams, strict=True):
        choice = robot.planner or scenario.planner
        spec = get_spec(robot.spec)
        limits = UnicycleLimits.from_spec(spec)
        local = options.local_planner or choice.local_planner
        params = dict(choice.local_params) if options.local_planner is None else {}
        if local.startswith("apf"):
            params = {"approach_speed": FLEET_APPROACH_SPEED, **params}
        planner = make_local_planner(
            local, limits, dt, np.random.default_rng(stream), spec.radius, **params
        )
        agents.append(
            RobotAgent(
                config=robot,
                spec=spec,
                limits=limits,
                planner=planner,
                planner_name=local,
                local_params=params,
                global_planner=options.global_planner or choice.global_planner,
                global_params=dict(choice.global_params) if options.global_planner is None else {},
                tasks=task_queue(robot, scenario),
                world=world,
                dt=dt,
                planning=options.planning,
            )
        )
    return agents


def _deadlocks(agents: list[RobotAgent], seen: set[tuple[str, str]], t: float) -> int:
    """Log each new pair of stalled robots next to each other as a deadlock; how many."""
    stalled = [a for a in agents if a.active and a.stalled]
    found = 0
    for i, a in enumerate(stalled):
        for b in stalled[i + 1 :]:
            gap = (
                math.hypot(a.pose.x - b.pose.x, a.pose.y - b.pose.y) - a.spec.radius - b.spec.radius
            )
            pair = (min(a.id, b.id), max(a.id, b.id))
            if gap < DEADLOCK_GAP and pair not in seen:
                seen.add(pair)
                found += 1
                for x, y in ((a, b), (b, a)):
                    x.emit("deadlock", t, {"with": y.id, "gap_m": gap})
    return found


def run_episode(
    world: World,
    options: EpisodeOptions = EpisodeOptions(),
    out: Path | None = None,
    scenario_text: str = "",
    progress: Callable[[Progress], None] | None = None,
) -> EpisodeResult:
    """Run one episode of ``world``'s scenario; with ``out``, log it there as MCAP."""
    scenario = world.scenario
    seed = scenario.seed if options.seed is None else int(options.seed)
    settings = scenario.episode
    max_time = settings.max_time if options.max_time is None else float(options.max_time)
    dt = 1.0 / settings.control_rate
    substeps = max(1, round(dt / settings.physics_dt))
    agents = _agents(world, options, seed, dt)
    bounds = (0.0, 0.0, *scenario.floor.size)
    scan_every = {a.id: max(1, round(settings.control_rate / a.spec.lidar.rate_hz)) for a in agents}
    collision = world.collision
    for a in agents:
        if a.id not in collision.robot_ids:
            collision.add_robot(a.id, a.spec.footprint, a.pose.x, a.pose.y)
    if collision.robot_ids != [a.id for a in agents]:
        raise ValueError("the collision scene holds robots the scenario does not")
    movers = {ob.name: ob for ob in scenario.moving}
    stages = StageTimes()
    scans: dict[str, tuple[np.ndarray, np.ndarray]] = {
        a.id: (np.empty((0, 2)), np.empty(0, dtype=np.int64)) for a in agents
    }
    right_of_way = RightOfWay(TrafficParams(), len(agents))
    radii = np.array([a.spec.radius for a in agents])
    accels = np.array([a.spec.max_accel for a in agents])
    deadlock_pairs: set[tuple[str, str]] = set()
    deadlocks = 0
    history: dict[str, list[tuple[float, float, float, str]]] = {a.id: [] for a in agents}
    grid_search.warm_up()
    smoothing.warm_up()
    for first in {(a.planner_name, a.spec.name): a for a in agents}.values():
        warm_up_local_planner(first.planner_name, first.limits, first.spec.radius)
    tick = 0
    interrupted = False
    wall0 = time.perf_counter()
    log = EpisodeLog(out, world, agents, seed, _choices(agents), scenario_text, dt, max_time)
    with (
        log,
        Sim(
            world,
            gui=options.gui,
            physics_dt=settings.physics_dt,
            drive=options.drive,
            contacts=options.drive == "wheels",
        ) as sim,
    ):
        for a in agents:
            sim.add_robot(a.id, a.spec, a.pose)
        walkers = Movers(scenario.moving)
        poses = walkers.poses()
        for name, pose in poses.items():
            if name not in collision.moving_names:
                collision.add_moving(movers[name], pose.x, pose.y, pose.yaw)
            sim.add_moving(movers[name], pose)
            collision.set_moving_pose(name, pose.x, pose.y, pose.yaw)
        for a in agents:
            a.start(0.0)
        log.start(poses, _check(world, agents, 0.0, history))
        try:
            t = 0.0
            while any(a.active for a in agents) and t < max_time - 1e-9:
                fresh = _sense(sim, log, agents, tick, t, scan_every, scans, stages)
                c1 = time.perf_counter()
                waits = np.zeros(len(agents), dtype=bool)
                if options.traffic:
                    waits = _right_of_way(right_of_way, agents, t, dt, radii, accels)
                _act(sim, agents, t, dt, bounds, scans, fresh, waits, options.drive)
                c2 = time.perf_counter()
                stages.planning += c2 - c1
                sim.step(substeps)
                log.left(tick * dt, _park(sim, agents, options.drive, settings.on_done))
                tick += 1
                t = tick * dt
                walkers.advance(dt, _where(agents), radii)
                poses = walkers.poses()
                for name, pose in poses.items():
                    sim.set_moving_pose(name, pose)
                    collision.set_moving_pose(name, pose.x, pose.y, pose.yaw)
                if options.drive == "wheels":
                    for a in agents:
                        a.pose = sim.robot_pose(a.id)
                        a.velocity = sim.robot_velocity(a.id)
                c3 = time.perf_counter()
                stages.physics += c3 - c2
                deadlocks += _deadlocks(agents, deadlock_pairs, t)
                clearance = _check(world, agents, t, history)
                c4 = time.perf_counter()
                stages.checks += c4 - c3
                log.tick(t, poses, clearance)
                stages.logging += time.perf_counter() - c4
                if progress is not None and tick % max(1, round(1.0 / dt)) == 0:
                    done = sum(not a.active for a in agents)
                    progress(Progress(t, max_time, done, len(agents), time.perf_counter() - wall0))
                if options.realtime:
                    lag = t - (time.perf_counter() - wall0)
                    if lag > 0:
                        time.sleep(lag)
        except KeyboardInterrupt:
            interrupted = True
            for samples in history.values():  # a tick checked but not logged is dropped
                del samples[log.ticks :]
        t = tick * dt
        if any(a.active for a in agents):
            for a in agents:
                a.end("timeout", t)
            log.tick(t, poses, _check(world, agents, t, history))
        robots = tuple(_metrics(a, history[a.id], t) for a in agents)
        fleet = fleet_metrics(robots, t, deadlocks)
        c5 = time.perf_counter()
        log.finish(t, robots, fleet, interrupted)
        stages.logging += time.perf_counter() - c5
    wall = time.perf_counter() - wall0
    return EpisodeResult(
        scenario=scenario.name,
        seed=seed,
        robots=robots,
        fleet=fleet,
        sim_time=t,
        ticks=tick,
        physics_steps=tick * substeps,
        wall_s=wall,
        log_path=out,
        interrupted=interrupted,
        stages=stages,
        messages=log.messages,
    )


def _sense(
    sim: Sim,
    log: EpisodeLog,
    agents: list[RobotAgent],
    tick: int,
    t: float,
    scan_every: dict[str, int],
    scans: dict[str, tuple[np.ndarray, np.ndarray]],
    stages: StageTimes,
) -> set[str]:
    """Scan with every running robot whose lidar is due (one batched ray cast), cluster
    each sweep into obstacles and log it; the ids of the robots that scanned."""
    c0 = time.perf_counter()
    due = [a for a in agents if a.active and tick % scan_every[a.id] == 0]
    if not due:
        return set()
    got = sim.scan([a.id for a in due], [a.spec for a in due], [a.pose for a in due], 0)
    for a, scan in zip(due, got, strict=True):
        labels = cluster_points(scan.points, scan.beam_index, a.spec.lidar.beams, CLUSTER_GAP)
        scans[a.id] = (scan.points, labels)
    c1 = time.perf_counter()
    for a, scan in zip(due, got, strict=True):
        log.scan(t, a, scan)
    c2 = time.perf_counter()
    stages.sensing += c1 - c0
    stages.logging += c2 - c1
    return {a.id for a in due}


def _right_of_way(
    rule: RightOfWay,
    agents: list[RobotAgent],
    t: float,
    dt: float,
    radii: np.ndarray,
    accels: np.ndarray,
) -> np.ndarray:
    """Which robots give way this tick (see planners.traffic)."""
    return rule.waits(
        t, dt, np.array([[a.pose.x, a.pose.y] for a in agents]),
        np.array([a.pose.yaw for a in agents]), radii, np.array([a.active for a in agents]),
        np.array([a.velocity.v for a in agents]), accels,
    )  # fmt: skip


def _act(
    sim: Sim,
    agents: list[RobotAgent],
    t: float,
    dt: float,
    bounds: tuple[float, float, float, float],
    scans: dict[str, tuple[np.ndarray, np.ndarray]],
    fresh: set[str],
    waits: np.ndarray,
    drive: str,
) -> None:
    """Every running robot's command from its agent, and the move: the unicycle model
    integrated and the body posed at rest (kinematic), or the wheel motors set (wheels)."""
    for a, hold in zip(agents, waits, strict=True):
        if not a.active:
            continue
        points, labels = scans[a.id]
        velocity = a.step(t, points, labels, bounds, a.id in fresh, bool(hold))
        a.velocity = velocity if a.active else STOP
        if drive == "wheels":
            sim.command_wheels(a.id, a.velocity)
        else:
            # At rest between ticks: a body stays exactly where the unicycle model put it,
            # so lidars see it there and an ended robot stays put.
            a.pose = integrate(a.pose, a.velocity, dt)
            sim.set_robot_pose(a.id, a.pose)


def _park(sim: Sim, agents: list[RobotAgent], drive: str, on_done: str) -> list[str]:
    """Stop the wheels of robots that ended (a motor would keep its last target), and take
    robots that are done off the floor when the scenario says they leave; who left now."""
    left = []
    for a in agents:
        if a.active or a.parked:
            continue
        a.parked = True
        if on_done == "leave" and a.outcome == "reached":
            sim.remove_robot(a.id)
            a.left = True
            left.append(a.id)
        elif drive == "wheels":
            sim.command_wheels(a.id, STOP)
    return left


def _where(agents: list[RobotAgent]) -> np.ndarray:
    """Where each robot physically is: its pose, or far off the floor once it has left
    (each in its own place, so robots that left meet nothing, not even each other)."""
    return np.array(
        [[-1e4 - 10.0 * i, -1e4] if a.left else [a.pose.x, a.pose.y] for i, a in enumerate(agents)]
    )


def _choices(agents: list[RobotAgent]) -> dict[str, PlannerChoice]:
    """The planners each robot runs, for the log's metadata."""
    return {
        a.id: PlannerChoice(
            a.global_planner, a.planner_name, dict(a.global_params), dict(a.local_params)
        )
        for a in agents
    }


def _metrics(a: RobotAgent, samples: list[tuple[float, float, float, str]], t: float):
    """The robot's metrics from the same per-tick samples the log holds."""
    xs, ys, gaps, modes = zip(*samples, strict=True)
    keep = run_samples(modes)
    xy = np.column_stack([xs, ys])[keep]
    return robot_metrics(
        a.id, a.outcome, xy, a.end_time if a.end_time is not None else t, a.task_times,
        len(a.tasks), np.asarray(gaps)[keep], [(e.kind, e.detail) for e in a.events],
    )  # fmt: skip


def _check(
    world: World,
    agents: list[RobotAgent],
    t: float,
    history: dict[str, list[tuple[float, float, float, str]]],
) -> list[float]:
    """FCL contacts and clearance for every robot (a contact ends it as collided); each
    robot's sample of this tick goes to ``history``; returns the clearances."""
    collision = world.collision
    collision.set_robot_poses(_where(agents))
    static = collision.robot_static_distances()
    gaps = [float(g) for g in collision.robot_clearances(static.distances)]
    by_id = {a.id: a for a in agents}
    for a, gap in zip(agents, gaps, strict=True):
        if a.active:
            a.min_clearance = min(a.min_clearance, gap)
    hits: dict[str, list[str]] = {}
    for robot, other in collision.robot_static_contacts():
        hits.setdefault(robot, []).append(other)
    for a_id, b_id in collision.robot_contacts():
        hits.setdefault(a_id, []).append(b_id)
        if b_id in by_id:
            hits.setdefault(b_id, []).append(a_id)
    w, h = world.scenario.floor.size
    for a in agents:
        r = a.spec.radius
        if a.active and not (r <= a.pose.x <= w - r and r <= a.pose.y <= h - r):
            hits.setdefault(a.id, []).append("floor_edge")
    for robot_id, others in hits.items():
        a = by_id[robot_id]
        if a.outcome != RUNNING:
            continue
        a.collisions += 1
        a.emit("collision", t, {"with": ",".join(sorted(set(others)))})
        a.end("collided", t)
    for a, gap in zip(agents, gaps, strict=True):
        history[a.id].append((a.pose.x, a.pose.y, gap, a.mode))
    return gaps
