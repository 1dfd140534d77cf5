"""The APF local planner: the paper's trap claims, transitions, determinism, limits, params."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from planners.apf import ApfParams, Mode
from planners.apf.scan_geometry import densified
from planners.apf.virtual_target import BoundaryFollower
from planners.local_registry import (
    UnknownLocalPlannerError,
    local_planner_names,
    make_local_planner,
)
from planners.local_types import Command, LocalObservation
from robots.kinematics import UnicycleLimits
from robots.spec import get_spec
from runner.local_run import drive
from runner.scenarios import load
from worlds.errors import AisleError
from worlds.scenario import Pose2D

SPEC = get_spec("diffbot")
LIMITS = UnicycleLimits.from_spec(SPEC)


def _drive(scenario: str, planner: str, seed: int = 1):
    world = load(scenario)
    robot = world.scenario.robots[0]
    goal = world.scenario.task_points(robot)[0]
    rng = np.random.default_rng(seed)
    return drive(world, SPEC, planner, robot.start, goal, rng)


@pytest.mark.parametrize("planner", ["apf", "apf-improved"])
def test_plain_fields_are_trapped_by_a_single_obstacle(planner):
    run = _drive("trap_single", planner)
    kinds = [e.kind for e in run.events]
    assert run.outcome == "gave_up"
    assert kinds[0] == "local_minimum"
    minimum = run.events[0].position
    assert 2.5 < minimum[0] < 4.5 and abs(minimum[1] - 5.0) < 0.3  # in front of the wall


def test_annealing_escapes_the_single_obstacle_trap_in_a_few_iterations():
    run = _drive("trap_single", "apf-improved-sa")
    assert run.outcome == "reached"
    escapes = [e for e in run.events if e.kind == "annealing_escaped"]
    assert escapes and all(e.detail["iterations"] <= 30 for e in escapes)


def test_the_virtual_target_leads_out_of_the_multi_obstacle_pocket():
    run = _drive("trap_multi", "apf-improved-sa-vtp")
    assert run.outcome == "reached"
    assert "virtual_target_set" in [e.kind for e in run.events]


def test_same_seed_same_run_and_events_in_order():
    a = _drive("trap_single", "apf-improved-sa-vtp", seed=4)
    b = _drive("trap_single", "apf-improved-sa-vtp", seed=4)
    np.testing.assert_array_equal(a.trajectory, b.trajectory)
    assert [(e.kind, e.time, e.position) for e in a.events] == [
        (e.kind, e.time, e.position) for e in b.events
    ]
    kinds = [e.kind for e in a.events]
    first = kinds.index("local_minimum")
    assert kinds[first + 1] == "annealing_started"
    assert kinds[first + 2] in ("annealing_escaped", "annealing_failed")
    assert kinds[-1] == "goal_reached"


def test_done_planner_stops_and_emits_goal_once():
    planner = make_local_planner("apf-improved-sa-vtp", LIMITS, 0.05, np.random.default_rng(0), 0.3)
    obs = LocalObservation(0.0, Pose2D(1.0, 1.0), Command(0.0, 0.0), (1.05, 1.0), (1.05, 1.0))
    cmd, events = planner.step(obs)
    assert cmd == Command(0.0, 0.0) and [e.kind for e in events] == ["goal_reached"]
    moving = LocalObservation(0.0, Pose2D(1.0, 1.0), Command(1.0, 0.5), (1.05, 1.0), (1.05, 1.0))
    braking, _ = planner.step(moving)
    assert braking.v == pytest.approx(1.0 - LIMITS.max_accel * 0.05)
    assert planner.mode is Mode.DONE
    assert planner.step(obs) == (Command(0.0, 0.0), [])


@given(
    st.sampled_from(local_planner_names()),
    st.floats(-5, 5),
    st.floats(-5, 5),
    st.floats(-math.pi, math.pi),
    st.floats(0, 1.2),
    st.floats(-2, 2),
    st.lists(st.tuples(st.floats(-6, 6), st.floats(-6, 6)), max_size=20),
    st.tuples(st.floats(-6, 6), st.floats(-6, 6)),
)
def test_commands_respect_the_limits(name, x, y, yaw, v, w, pts, goal):
    planner = make_local_planner(name, LIMITS, 0.05, np.random.default_rng(0), SPEC.radius)
    points = np.array(pts, dtype=float).reshape(-1, 2)
    obs = LocalObservation(
        0.0, Pose2D(x, y, yaw), Command(v, w), goal, goal, points, np.arange(len(points))
    )
    cmd, _ = planner.step(obs)
    assert 0.0 <= cmd.v <= LIMITS.max_speed + 1e-9
    assert abs(cmd.omega) <= LIMITS.max_yaw_rate + 1e-9
    assert abs(cmd.v - v) <= LIMITS.max_accel * 0.05 + 1e-9
    assert abs(cmd.omega - w) <= LIMITS.max_yaw_accel * 0.05 + 1e-9


def test_bad_parameters_are_rejected_clearly():
    with pytest.raises(ValueError, match=r"ApfParams\.goal_tolerance"):
        ApfParams(goal_tolerance=-1.0)
    rng = np.random.default_rng(0)
    with pytest.raises(UnknownLocalPlannerError, match="k_rep"):
        make_local_planner("apf", LIMITS, 0.05, rng, 0.3, field_k_rep=-1.0)
    with pytest.raises(UnknownLocalPlannerError, match="no parameter 'speed'"):
        make_local_planner("apf", LIMITS, 0.05, rng, 0.3, speed=2)
    with pytest.raises(UnknownLocalPlannerError, match="unknown local planner 'rrt'"):
        make_local_planner("rrt", LIMITS, 0.05, rng, 0.3)
    assert issubclass(UnknownLocalPlannerError, AisleError)


def _scan(points: np.ndarray, labels: np.ndarray) -> LocalObservation:
    """An observation of these points, robot at the origin."""
    return LocalObservation(
        0.0, Pose2D(0.0, 0.0, 0.0), Command(0.0, 0.0), (5.0, 0.0), (5.0, 0.0), points, labels
    )


def test_the_surface_is_not_filled_in_across_the_open_side_of_a_u():
    # One label (a U seen from inside): the two arms' ends are scan neighbours 2 m apart.
    pts = np.array([[1.0, -1.0], [1.0, -0.8], [1.0, 0.8], [1.0, 1.0]])
    filled = densified(_scan(pts, np.zeros(4, dtype=np.int64)), 0.05, 0.5)
    between = filled.points[(filled.points[:, 1] > -0.75) & (filled.points[:, 1] < 0.75)]
    assert len(between) == 0
    assert len(filled.points) > len(pts)


def test_the_boundary_follower_keeps_to_one_wall_of_a_corridor():
    # A corridor along x between walls at y = 0 and y = 1.6; the robot follows the lower
    # wall eastward (the wall on its right), then drifts nearer the upper one.
    xs = np.arange(-3.0, 3.0, 0.05)
    lower = np.column_stack([xs, np.zeros_like(xs)])
    upper = np.column_stack([xs, np.full_like(xs, 1.6)])
    pts = np.vstack([lower, upper])
    labels = np.repeat([0, 1], len(xs))
    p = ApfParams()
    follower = BoundaryFollower(side=-1.0, direction=np.array([1.0, 0.0]))
    follower.target(p, _scan(pts, labels), np.array([0.0, 0.6]))
    target = follower.target(p, _scan(pts, labels), np.array([0.1, 1.0]))
    assert target[0] > 0.1  # still eastward, along the lower wall
    assert target[1] < 1.0  # and back toward it
