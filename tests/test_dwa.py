"""The dynamic window baseline: reaching goals, avoiding boxes, limits and giving up."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from planners.dwa import DwaParams, DwaPlanner
from planners.local_types import STOP, Command, LocalEvent, LocalObservation
from robots.kinematics import UnicycleLimits, integrate, limit_command
from robots.lidar import LidarModel, cluster_points
from robots.spec import get_spec
from tests.box_helpers import distance
from worlds.scenario import BoxShape, Pose2D, StaticObstacle

DT = 0.05
SPEC = get_spec("diffbot")
LIMITS = UnicycleLimits.from_spec(SPEC)
CLUSTER_GAP = 0.5
EPS = 1e-9


def box(x: float, y: float, sx: float, sy: float) -> StaticObstacle:
    """An axis-aligned box obstacle of footprint sx x sy centred at (x, y)."""
    return StaticObstacle("box", BoxShape((sx, sy, 1.0)), Pose2D(x, y))


def within_limits(cmd: Command, previous: Command, limits: UnicycleLimits = LIMITS) -> bool:
    """True when ``cmd`` keeps to the bounds and is reachable from ``previous`` in one tick."""
    return (
        limits.min_speed - EPS <= cmd.v <= limits.max_speed + EPS
        and abs(cmd.omega) <= limits.max_yaw_rate + EPS
        and limit_command(cmd, previous, limits, DT) == pytest.approx(cmd, abs=EPS)
    )


@dataclass
class Run:
    """What happened in one closed-loop drive."""

    outcome: str = "timeout"
    clearance: float = math.inf
    path: list[tuple[float, float]] = field(default_factory=list)
    events: list[LocalEvent] = field(default_factory=list)
    last: Command = STOP


def drive(
    obstacles: list[StaticObstacle],
    start: Pose2D,
    goal: tuple[float, float],
    max_time: float = 30.0,
    params: DwaParams | None = None,
) -> Run:
    """Sense with the lidar model, plan, check limits, move exactly and measure clearance."""
    planner = DwaPlanner(params or DwaParams(radius=SPEC.radius), LIMITS, DT)
    planner.reset()
    lidar = LidarModel.from_obstacles(obstacles)
    pose, velocity, run = start, STOP, Run()
    for tick in range(round(max_time / DT)):
        scan = lidar.scan(pose, SPEC.lidar)
        labels = cluster_points(scan.points, scan.beam_index, SPEC.lidar.beams, CLUSTER_GAP)
        obs = LocalObservation(tick * DT, pose, velocity, goal, goal, scan.points, labels)
        cmd, events = planner.step(obs)
        assert within_limits(cmd, velocity), (cmd, velocity)
        run.events += events
        run.last = cmd
        kinds = {e.kind for e in events}
        if kinds & {"goal_reached", "gave_up"}:
            run.outcome = "reached" if "goal_reached" in kinds else "gave_up"
            return run
        velocity = cmd
        pose = integrate(pose, velocity, DT)
        run.path.append((pose.x, pose.y))
        for ob in obstacles:
            run.clearance = min(run.clearance, distance((pose.x, pose.y), ob))
        if run.clearance < SPEC.radius:
            run.outcome = "collided"
            return run
    return run


# --------------------------------------------------------------------------- behaviour


@pytest.mark.parametrize(
    ("start", "goal"),
    [(Pose2D(0.0, 0.0, 0.0), (4.0, 2.0)), (Pose2D(0.0, 0.0, 0.0), (-3.0, 1.0))],
)
def test_drives_to_a_goal_in_free_space(start: Pose2D, goal: tuple[float, float]) -> None:
    run = drive([], start, goal)
    assert run.outcome == "reached"
    assert math.dist(run.path[-1], goal) <= DwaParams().goal_tolerance
    (event,) = run.events
    assert event.kind == "goal_reached" and event.detail["distance"] <= 0.2


@pytest.mark.parametrize(
    "obstacle", [box(2.5, 0.0, 1.0, 1.0), box(2.5, 0.2, 1.0, 1.0), box(2.5, 0.0, 0.6, 2.0)]
)
def test_goes_round_a_box_between_start_and_goal(obstacle: StaticObstacle) -> None:
    run = drive([obstacle], Pose2D(0.0, 0.0, 0.0), (5.0, 0.0))
    assert run.outcome == "reached"
    assert run.clearance >= SPEC.radius
    assert max(abs(y) for _, y in run.path) > 0.5  # it went round, not through


def test_gives_up_and_stops_when_boxed_in() -> None:
    walls = [
        box(0.0, 0.5, 1.1, 0.1),
        box(0.0, -0.5, 1.1, 0.1),
        box(0.5, 0.0, 0.1, 1.1),
        box(-0.5, 0.0, 0.1, 1.1),
    ]
    run = drive(walls, Pose2D(0.0, 0.0, 0.0), (5.0, 0.0))
    assert run.outcome == "gave_up"
    assert run.last == STOP
    assert run.clearance >= SPEC.radius


def test_gives_up_when_no_sample_is_admissible() -> None:
    planner = DwaPlanner(DwaParams(radius=0.3, give_up_after=0.5), LIMITS, DT)
    touching = np.array([[0.2, 0.0], [0.0, 0.25]])  # inside the robot's disc
    velocity, events = Command(0.3, 0.0), []
    for tick in range(40):
        obs = LocalObservation(tick * DT, Pose2D(0, 0, 0), velocity, (5, 0), (5, 0), touching)
        cmd, new = planner.step(obs)
        assert within_limits(cmd, velocity)
        assert cmd.v < velocity.v or cmd.v == 0.0  # brakes all the way
        events += new
        velocity = cmd
        if new:
            break
    assert [e.kind for e in events] == ["gave_up"] and velocity == STOP
    # It stays stopped until reset.
    obs = LocalObservation(9.0, Pose2D(0, 0, 0), STOP, (5, 0), (5, 0))
    assert planner.step(obs) == (STOP, [])
    planner.reset()
    assert planner.step(obs)[0].v > 0


def test_goal_reached_is_reported_once_per_goal() -> None:
    planner = DwaPlanner(DwaParams(), LIMITS, DT)
    obs = LocalObservation(0.0, Pose2D(1.0, 1.0), STOP, (1.1, 1.0), (1.1, 1.0))
    cmd, events = planner.step(obs)
    assert cmd == STOP and [e.kind for e in events] == ["goal_reached"]
    assert events[0].position == (1.0, 1.0)
    assert planner.step(obs) == (STOP, [])
    moved = LocalObservation(0.1, Pose2D(1.0, 1.0), STOP, (1.0, 1.1), (1.0, 1.1))
    assert [e.kind for e in planner.step(moved)[1]] == ["goal_reached"]


def test_comes_to_rest_within_the_goal_tolerance() -> None:
    planner = DwaPlanner(DwaParams(radius=SPEC.radius), LIMITS, DT)
    goal = (3.0, 0.0)
    pose, velocity, kinds = Pose2D(0.0, 0.0, 0.0), STOP, []
    for tick in range(round(20.0 / DT)):
        cmd, events = planner.step(LocalObservation(tick * DT, pose, velocity, goal, goal))
        assert within_limits(cmd, velocity)
        kinds += [e.kind for e in events]
        velocity = cmd
        pose = integrate(pose, velocity, DT)
    assert kinds == ["goal_reached"]
    assert velocity == STOP
    assert math.dist((pose.x, pose.y), goal) <= DwaParams().goal_tolerance


# --------------------------------------------------------------------------- limits


points_st = st.lists(st.tuples(st.floats(-4, 4), st.floats(-4, 4)), max_size=40)


@given(
    st.floats(-5, 5),
    st.floats(-5, 5),
    st.floats(-math.pi, math.pi),
    st.floats(-2.0, 2.0),
    st.floats(-3.0, 3.0),
    st.tuples(st.floats(-8, 8), st.floats(-8, 8)),
    points_st,
    st.booleans(),
)
def test_commands_never_exceed_limits(
    x: float,
    y: float,
    yaw: float,
    v: float,
    omega: float,
    goal: tuple[float, float],
    offsets: list[tuple[float, float]],
    reverse: bool,
) -> None:
    limits = UnicycleLimits.from_spec(SPEC, allow_reverse=reverse)
    planner = DwaPlanner(DwaParams(radius=SPEC.radius), limits, DT)
    points = np.array(offsets, dtype=float).reshape(-1, 2) + np.array([x, y])
    labels = np.arange(len(points)) // 3  # neighbours in threes
    velocity = Command(v, omega)
    for tick in range(3):
        obs = LocalObservation(tick * DT, Pose2D(x, y, yaw), velocity, goal, goal, points, labels)
        cmd, events = planner.step(obs)
        assert within_limits(cmd, velocity, limits)
        assert all(e.kind in ("goal_reached", "gave_up") for e in events)
        velocity = cmd


def test_planner_rejects_bad_inputs() -> None:
    with pytest.raises(ValueError, match="dt"):
        DwaPlanner(DwaParams(), LIMITS, 0.0)
    planner = DwaPlanner(DwaParams(), LIMITS, DT)
    with pytest.raises(ValueError, match="path"):
        planner.reset(np.zeros((3, 3)))
    bad = LocalObservation(0.0, Pose2D(math.nan, 0.0), STOP, (1, 1), (1, 1))
    with pytest.raises(ValueError, match="pose"):
        planner.step(bad)
    bad_points = LocalObservation(0.0, Pose2D(0, 0), STOP, (1, 1), (1, 1), np.full((1, 2), np.inf))
    with pytest.raises(ValueError, match="points"):
        planner.step(bad_points)
