"""Right of way between robots, and movers that pause for a robot in front of them."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from planners.traffic import RightOfWay, TrafficParams
from runner.env.movers import Movers
from worlds.scenario import CylinderShape, MovingObstacle


def _waits(xy, yaw, speed=(1.0, 1.0), active=(True, True), rule=None, t=0.0):
    rule = rule or RightOfWay(TrafficParams(), len(xy))
    n = len(xy)
    return rule.waits(
        t, 0.05, np.array(xy, float), np.array(yaw, float), np.full(n, 0.3),
        np.array(active), np.array(speed, float), np.full(n, 1.0),
    )  # fmt: skip


def test_of_two_robots_meeting_head_on_only_the_second_waits():
    assert _waits([(0, 0), (2.0, 0)], [0.0, math.pi]).tolist() == [False, True]


def test_nobody_waits_for_a_robot_behind_it_or_far_away():
    assert not _waits([(0, 0), (2.0, 0)], [0.0, 0.0]).any()  # 0 is behind 1
    assert not _waits([(0, 0), (9.0, 0)], [0.0, math.pi]).any()
    assert not _waits([(0, 0), (2.0, 0)], [0.0, math.pi], active=(False, True)).any()


def test_the_horizon_grows_with_speed():
    at_rest = _waits([(0, 0), (1.5, 0)], [0.0, math.pi], speed=(0.0, 0.0))
    moving = _waits([(0, 0), (1.5, 0)], [0.0, math.pi], speed=(1.2, 1.2))
    assert not at_rest.any() and moving.tolist() == [False, True]


def test_a_robot_out_of_patience_takes_the_way():
    rule = RightOfWay(TrafficParams(patience=1.0), 2)
    history = [
        _waits([(0, 0), (1.0, 0)], [0.0, math.pi], rule=rule, t=k * 0.05)[1] for k in range(40)
    ]
    assert history[0] and not all(history)
    assert history.index(False) == 20  # after 1 s of waiting


ROBOTS = st.tuples(st.floats(0, 20), st.floats(0, 20), st.floats(-4, 4))


@given(st.lists(ROBOTS, min_size=2, max_size=12))
def test_the_robot_with_top_priority_never_waits(robots):
    xy = [(x, y) for x, y, _ in robots]
    yaw = [h for _, _, h in robots]
    waits = _waits(xy, yaw, speed=[1.0] * len(robots), active=[True] * len(robots))
    assert not waits[0]


def test_a_mover_pauses_while_a_robot_stands_in_front_of_it():
    person = MovingObstacle("p", CylinderShape(0.3, 1.8), ((0.0, 0.0), (10.0, 0.0)), 1.0, "once")
    movers = Movers((person,))
    for _ in range(20):
        movers.advance(0.05, np.array([[3.0, 0.0]]), np.array([0.3]))
    assert movers.poses()["p"].x == pytest.approx(1.0)  # walked 1 m, then...
    for _ in range(20):
        movers.advance(0.05, np.array([[3.0, 0.0]]), np.array([0.3]))
    assert movers.poses()["p"].x < 2.4 + 1e-9 and movers.waiting["p"]
    for _ in range(20):
        movers.advance(0.05, np.array([[3.0, 2.0]]), np.array([0.3]))  # the robot moved aside
    assert not movers.waiting["p"] and movers.poses()["p"].x > 2.4


def test_a_person_gives_way_earlier_to_a_robot_coming_fast():
    person = MovingObstacle("p", CylinderShape(0.25, 1.7), ((0.0, 0.0), (10.0, 0.0)), 1.0)
    robot = np.array([[1.6, 0.0]])  # 1.05 m of free floor between them, dead ahead
    slow, fast = Movers((person,)), Movers((person,))
    slow.advance(0.05, robot, np.array([0.3]), np.array([0.0]))
    fast.advance(0.05, robot, np.array([0.3]), np.array([1.2**2 / 2.0]))
    assert not slow.waiting["p"] and fast.waiting["p"]
