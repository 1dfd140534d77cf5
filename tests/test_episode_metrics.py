"""Episode metrics on hand-made trajectories and events with known answers."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from planners.episode_metrics import fleet_metrics, robot_metrics
from worlds.collision import CollisionScene
from worlds.scenario import BoxShape, CylinderShape, MovingObstacle, RobotFootprint
from worlds.static_scene import StaticScene


def _square(side: float = 2.0, step: float = 0.05) -> np.ndarray:
    """A densely sampled square round trip: three corners, length 4 * side."""
    s = np.arange(0.0, side, step)
    legs = [
        np.stack([s, np.zeros_like(s)], 1),
        np.stack([np.full_like(s, side), s], 1),
        np.stack([side - s, np.full_like(s, side)], 1),
        np.stack([np.zeros_like(s), side - s], 1),
        np.array([[0.0, 0.0]]),
    ]
    return np.vstack(legs)


def test_square_trajectory_has_three_turns_and_its_length():
    events = [
        ("plan", {}),
        ("local_minimum", {}),
        ("annealing_started", {}),
        ("annealing_escaped", {"iterations": 7.0}),
        ("annealing_failed", {"iterations": 3.0}),
        ("virtual_target_set", {}),
        ("replan", {"reason": "blocked"}),
        ("task_done", {}),
        ("goal_reached", {}),
    ]
    m = robot_metrics(
        "r1", "reached", _square(), 12.5, [12.5], 1, np.array([0.5, 0.2, math.inf]), events
    )
    assert m.turns == 3
    assert m.length_m == pytest.approx(8.0)
    assert m.min_clearance_m == pytest.approx(0.2)
    assert m.mean_clearance_m == pytest.approx(0.35)
    assert (m.local_minima, m.escapes, m.annealing_iterations) == (1, 1, 10)
    assert (m.virtual_targets, m.replans, m.collisions) == (1, 1, 0)
    assert m.arrived and m.tasks_done == 1


def test_a_collision_is_never_an_arrival_and_fleet_figures_add_up():
    a = robot_metrics("a", "reached", _square(), 10.0, [4.0, 10.0], 2, np.ones(3), [])
    b = robot_metrics("b", "collided", _square(), 3.0, [], 1, np.zeros(3), [("collision", {})])
    pair = [("deadlock", "a", 5.0, {"with": "b"}), ("deadlock", "b", 5.0, {"with": "a"})]
    f = fleet_metrics([a, b], 20.0, pair)
    assert not b.arrived and b.collisions == 1
    assert (f.arrived, f.arrival_rate, f.collisions, f.deadlocks) == (1, 0.5, 1, 1)
    assert f.makespan_s == 20.0  # not everyone arrived: the episode's length
    assert f.sum_of_costs_s == pytest.approx(13.0)
    assert f.tasks_per_hour == pytest.approx(2 * 3600 / 20.0)
    g = fleet_metrics([a], 20.0)
    assert g.makespan_s == 10.0 and g.arrival_rate == 1.0


def test_robot_clearances_take_the_nearest_thing_of_any_kind():
    scene = CollisionScene(StaticScene())
    scene.add_robot("a", RobotFootprint(0.3, 0.4), 0.0, 0.0)
    scene.add_robot("b", RobotFootprint(0.3, 0.4), 3.0, 0.0)
    box = MovingObstacle("cart", BoxShape((1.0, 1.0, 1.0)), ((3.0, 2.0), (4.0, 2.0)), 1.0)
    scene.add_moving(box, 3.0, 1.5)
    gaps = scene.robot_clearances()
    assert gaps[0] == pytest.approx(math.hypot(2.5, 1.0) - 0.3, abs=1e-3)  # the cart's corner
    assert gaps[1] == pytest.approx(1.0 - 0.3, abs=1e-6)  # the cart's face is 1.0 from b
    scene.set_moving_pose("cart", 3.0, 0.5)
    assert scene.robot_clearances()[1] == 0.0


@given(
    st.floats(-3, 3), st.floats(-3, 3), st.floats(-3.2, 3.2),
    st.sampled_from(["box", "cylinder"]),
)  # fmt: skip
def test_mover_clearance_agrees_with_fcl(x, y, yaw, kind):
    import fcl

    shape = BoxShape((1.2, 0.6, 1.0)) if kind == "box" else CylinderShape(0.35, 1.8)
    scene = CollisionScene(StaticScene())
    scene.add_robot("r", RobotFootprint(0.3, 0.4), x, y)
    scene.add_moving(MovingObstacle("m", shape, ((0, 0), (1, 0)), 1.0), 0.0, 0.0, yaw)
    ours = scene.robot_clearances()[0]
    robot = fcl.CollisionObject(fcl.Cylinder(0.3, 0.4), fcl.Transform(np.array([x, y, 0.2])))
    ((mover, _),) = scene._moving.values()
    theirs = max(fcl.distance(robot, mover, fcl.DistanceRequest(), fcl.DistanceResult()), 0.0)
    assert ours == pytest.approx(theirs, abs=2e-3)
