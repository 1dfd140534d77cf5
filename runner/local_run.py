"""Running a local planner alone: a unicycle robot, a lidar model, FCL collision checks.

The fleet environment's planar backend with one robot and nothing else moving: the pose is
integrated from the commands within the robot's limits, it senses the static obstacles
through the planar lidar model every tick, and FCL says whether its footprint touches an
obstacle. This is what `aisle local` measures.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy import ndimage

from planners.metrics import path_length, trajectory_turns
from planners.outcomes import EventKind, Outcome
from robots.spec import RobotSpec
from runner.env import FleetEnv
from runner.env.checks import on_floor
from runner.env.state import RobotEvent
from runner.policy.stack import PlannerStack, StackOptions
from worlds.scenario import Pose2D, RobotConfig
from worlds.world import World

#: The id of the one robot of a local run.
LOCAL_ROBOT = "robot"


@dataclass(frozen=True)
class LocalRun:
    """One start-to-goal drive of one local planner."""

    planner: str
    start: Pose2D
    goal: tuple[float, float]
    outcome: str  # reached, collided, gave_up, timeout, no_path
    trajectory: np.ndarray
    sim_time_s: float
    steps: int
    annealing_iterations: int
    escapes: int
    wall_s: float
    events: tuple[RobotEvent, ...] = field(default=(), repr=False)

    @property
    def arrived(self) -> bool:
        """True when the robot reached its goal without touching anything."""
        return self.outcome == "reached"

    @property
    def length_m(self) -> float:
        """Driven path length."""
        return path_length(self.trajectory)

    @property
    def turns(self) -> int:
        """Turns of the driven path (shared metric, resampled so jitter does not count)."""
        return trajectory_turns(self.trajectory)


def drive(
    world: World,
    spec: RobotSpec,
    planner_name: str,
    start: Pose2D,
    goal: tuple[float, float],
    rng: np.random.Generator,
    max_time: float = 60.0,
    global_planner: str | None = None,
    safety: bool = True,
    **overrides: object,
) -> LocalRun:
    """Drive from ``start`` to ``goal`` with one local planner until it ends or time runs out.

    The robot is alone on the planar backend of the fleet environment and senses every
    control tick. With ``global_planner`` it first plans on the grid inflated by its radius
    and the local planner's target is a lookahead point on that path; otherwise it heads
    straight for the goal. A local planner that gives up ends the run. With ``safety``
    the safety layer stands between the planner and the wheels.
    """
    robot = RobotConfig(LOCAL_ROBOT, spec.name, start, (goal,))
    env = FleetEnv(world, "planar", robots=(robot,), moving=(), max_time=max_time, scan_every=1)
    options = StackOptions(
        global_planner, planner_name, overrides, follow_path=global_planner is not None,
        traffic=False, recover=False, approach_speed=None, safety=safety,
    )  # fmt: skip
    stack = PlannerStack(env, options, [rng])
    pilot = stack.pilots[LOCAL_ROBOT]
    obs, infos = env.reset()
    trajectory = [(start.x, start.y)]
    steps, wall = 0, 0.0
    while env.agents:
        decision = stack.act(obs, infos)
        local = [sec for kind, sec in pilot.timings if kind == "local"]
        steps, wall = steps + len(local), wall + sum(local)
        if decision.give_up:
            env.retire(LOCAL_ROBOT, Outcome.STUCK)
        moves = env.state_of(LOCAL_ROBOT).active
        obs, _, _, _, infos = env.step(decision.actions)
        if moves:
            pose = env.state_of(LOCAL_ROBOT).pose
            trajectory.append((pose.x, pose.y))
    env.close()
    state = env.state_of(LOCAL_ROBOT)
    events = tuple(sorted([*pilot.events, *state.events], key=lambda e: e.time))
    iterations, escapes = _annealing(events)
    return LocalRun(
        planner=planner_name,
        start=start,
        goal=goal,
        outcome=_outcome(state.outcome, pilot.path is None and global_planner is not None),
        trajectory=np.asarray(trajectory),
        sim_time_s=state.end_time if state.end_time is not None else env.time,
        steps=steps,
        annealing_iterations=iterations,
        escapes=escapes,
        wall_s=wall,
        events=events,
    )


def _annealing(events: tuple[RobotEvent, ...]) -> tuple[int, int]:
    """Annealing iterations over every escape and failure, and the escapes."""
    ends = [
        e for e in events if e.kind in (EventKind.ANNEALING_ESCAPED, EventKind.ANNEALING_FAILED)
    ]
    iterations = int(sum(float(e.detail.get("iterations", 0.0)) for e in ends))
    return iterations, sum(e.kind == EventKind.ANNEALING_ESCAPED for e in ends)


def _outcome(outcome: Outcome | None, no_path: bool) -> str:
    """The run's outcome word: an environment outcome, ``gave_up`` or ``no_path``."""
    if outcome is Outcome.STUCK:
        return "no_path" if no_path else "gave_up"
    return str(outcome or Outcome.TIMEOUT)


def sample_pairs(
    world: World,
    radius: float,
    count: int,
    rng: np.random.Generator,
    min_distance: float = 3.0,
    clearance: float = 0.2,
) -> list[tuple[Pose2D, tuple[float, float]]]:
    """``count`` random start/goal pairs in free space, mutually reachable, ``min_distance``
    apart, each at least ``radius + clearance`` from obstacles; start headings random."""
    grid = world.inflated_grid(radius + clearance)
    centres = grid.cell_to_world(np.argwhere(np.ones(grid.occupied.shape, bool))[:, ::-1])
    margin = radius + clearance
    floor = world.scenario.floor.size
    inside = np.array([on_floor(floor, float(x), float(y), margin) for x, y in centres])
    free = ~grid.occupied & inside.reshape(grid.occupied.shape)
    labels, _ = ndimage.label(free)
    free = np.argwhere(labels > 0)
    if len(free) < 2:
        raise ValueError("the scenario has no free space for random start/goal pairs")
    pairs: list[tuple[Pose2D, tuple[float, float]]] = []
    attempts = 0
    while len(pairs) < count:
        attempts += 1
        if attempts > 10_000 * max(count, 1):
            raise ValueError(f"found only {len(pairs)} start/goal pairs {min_distance:g} m apart")
        a, b = free[rng.integers(len(free), size=2)]
        if labels[a[0], a[1]] != labels[b[0], b[1]]:
            continue
        sa = grid.cell_to_world((int(a[1]), int(a[0])))
        sb = grid.cell_to_world((int(b[1]), int(b[0])))
        if math.dist(sa, sb) < min_distance:
            continue
        yaw = float(rng.uniform(-math.pi, math.pi))
        pairs.append((Pose2D(float(sa[0]), float(sa[1]), yaw), (float(sb[0]), float(sb[1]))))
    return pairs


@dataclass(frozen=True)
class LocalTrial:
    """One start/goal pair of a local-planner comparison and the seed its runs draw from
    (every planner driving the pair starts from the same generator)."""

    start: Pose2D
    goal: tuple[float, float]
    seed: np.random.SeedSequence

    def rng(self) -> np.random.Generator:
        """A fresh generator for one run of the pair."""
        return np.random.default_rng(self.seed)


def local_trials(world: World, radius: float, runs: int | None, seed: int) -> list[LocalTrial]:
    """The pairs `aisle local` drives: the first robot's start and first goal (``runs``
    None), or ``runs`` random pairs from :func:`sample_pairs`; ``seed`` splits into one
    stream for the pairs and one seed per pair for the runs."""
    pair_seq, run_seq = np.random.SeedSequence(seed).spawn(2)
    if runs is None:
        robot = world.scenario.robots[0]
        pairs = [(robot.start, world.scenario.task_points(robot)[0])]
    else:
        pairs = sample_pairs(world, radius, runs, np.random.default_rng(pair_seq))
    seeds = run_seq.spawn(len(pairs))
    return [LocalTrial(start, goal, s) for (start, goal), s in zip(pairs, seeds, strict=True)]
