"""Running a local planner alone: a unicycle robot, a lidar model, FCL collision checks.

No physics simulator: the robot's pose is integrated from the commands within its limits,
it senses the static obstacles through the planar lidar model, and every tick FCL says
whether its footprint touches an obstacle. This is what `aisle local` measures.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np
from scipy import ndimage

from planners.local_registry import make_local_planner
from planners.local_types import Command, LocalEvent, LocalObservation
from planners.lookahead import PathTracker
from planners.metrics import path_length, trajectory_turns
from robots.kinematics import UnicycleLimits, integrate, limit_command
from robots.lidar import LidarModel, cluster_points
from robots.spec import RobotSpec
from runner.routing import plan_route
from worlds.scenario import Pose2D
from worlds.world import World

#: How far ahead on the global path (m) the local planner's target sits.
LOOKAHEAD = 1.0
#: Sensed points further apart than this along the scan belong to different obstacles.
CLUSTER_GAP = 0.5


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
    events: tuple[LocalEvent, ...] = field(default=(), repr=False)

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
    lidar: LidarModel,
    spec: RobotSpec,
    planner_name: str,
    start: Pose2D,
    goal: tuple[float, float],
    rng: np.random.Generator,
    dt: float = 0.05,
    max_time: float = 60.0,
    global_planner: str | None = None,
    **overrides: object,
) -> LocalRun:
    """Drive from ``start`` to ``goal`` with one local planner until it ends or time runs out.

    With ``global_planner`` the robot first plans on the grid inflated by its radius and the
    local planner's target is a lookahead point on that path; otherwise it heads straight
    for the goal.
    """
    limits = UnicycleLimits.from_spec(spec)
    tracker = None
    if global_planner is not None:
        path = global_path(world, global_planner, spec.radius, start, goal)
        if path is None:
            return LocalRun(planner_name, start, goal, "no_path", np.array([[start.x, start.y]]),
                            0.0, 0, 0, 0, 0.0)  # fmt: skip
        tracker = PathTracker(path, LOOKAHEAD)
    bounds = (0.0, 0.0, *world.scenario.floor.size)
    planner = make_local_planner(planner_name, limits, dt, rng, spec.radius, **overrides)
    planner.reset()
    pose = start
    velocity = Command(0.0, 0.0)
    trajectory = [(pose.x, pose.y)]
    events: list[LocalEvent] = []
    wall = 0.0
    outcome = "timeout"
    steps = 0
    t = 0.0
    while t < max_time - 1e-9:
        scan = lidar.scan(pose, spec.lidar)
        clusters = cluster_points(scan.points, scan.beam_index, spec.lidar.beams, CLUSTER_GAP)
        target = goal if tracker is None else tracker.target((pose.x, pose.y))
        obs = LocalObservation(t, pose, velocity, target, goal, scan.points, clusters, bounds)
        t0 = time.perf_counter()
        cmd, new_events = planner.step(obs)
        wall += time.perf_counter() - t0
        steps += 1
        events.extend(new_events)
        kinds = {e.kind for e in new_events}
        if "goal_reached" in kinds:
            outcome = "reached"
            break
        if "gave_up" in kinds:
            outcome = "gave_up"
            break
        velocity = limit_command(cmd, velocity, limits, dt)
        pose = integrate(pose, velocity, dt)
        t += dt
        trajectory.append((pose.x, pose.y))
        xy = (pose.x, pose.y)
        if not on_floor(world, xy, spec.radius) or world.collision.static_hits(
            spec.radius, spec.height, xy
        ):
            outcome = "collided"
            break
    kinds = [e.kind for e in events]
    return LocalRun(
        planner=planner_name,
        start=start,
        goal=goal,
        outcome=outcome,
        trajectory=np.asarray(trajectory),
        sim_time_s=t,
        steps=steps,
        annealing_iterations=int(
            sum(
                e.detail.get("iterations", 0.0)
                for e in events
                if e.kind in ("annealing_escaped", "annealing_failed")
            )
        ),
        escapes=kinds.count("annealing_escaped"),
        wall_s=wall,
        events=tuple(events),
    )


def global_path(
    world: World, planner: str, radius: float, start: Pose2D, goal: tuple[float, float]
) -> np.ndarray | None:
    """A global path in metres from start to goal (endpoints exact), or None (see
    :func:`runner.routing.plan_route`)."""
    return plan_route(world, planner, radius, (start.x, start.y), goal).path


def floor_edges(world: World) -> np.ndarray:
    """The floor's four edges as lidar segments (x0, y0, x1, y1): its boundary is a wall."""
    w, h = world.scenario.floor.size
    return np.array([[0, 0, w, 0], [w, 0, w, h], [w, h, 0, h], [0, h, 0, 0]], dtype=float)


def lidar_for(world: World) -> LidarModel:
    """A lidar model of the world's static obstacles and the floor's edges."""
    obstacles = LidarModel.from_obstacles(world.scenario.obstacles)
    return LidarModel(np.vstack([obstacles.segments, floor_edges(world)]))


def on_floor(world: World, xy: tuple[float, float], radius: float) -> bool:
    """True when a disc of ``radius`` at ``xy`` lies on the floor."""
    w, h = world.scenario.floor.size
    return radius <= xy[0] <= w - radius and radius <= xy[1] <= h - radius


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
    inside = np.array([on_floor(world, (float(x), float(y)), margin) for x, y in centres])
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
