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


def _dense(rule: RightOfWay, t, xy, yaw, radius, active, speed, accel):
    """The rule over every pair, as an N x N matrix: the reference for the near pairs."""
    p, n = rule.params, len(xy)
    diff = xy[None, :, :] - xy[:, None, :]
    gap = np.hypot(diff[..., 0], diff[..., 1]) - radius[:, None] - radius[None, :]
    ahead = np.cos(np.arctan2(diff[..., 1], diff[..., 0]) - yaw[:, None]) > math.cos(p.cone)
    bold = rule._bold_until > t
    rank = np.arange(n) - np.where(bold, n, 0)
    brake = np.abs(speed) ** 2 / (2.0 * accel) + np.abs(speed) * p.reaction
    horizon = p.margin + brake[:, None] + brake[None, :]
    close = (gap < horizon) & ahead & (rank[None, :] < rank[:, None])
    close &= active[None, :] & active[:, None]
    np.fill_diagonal(close, False)
    wait = close.any(axis=1) & active & ~bold
    return wait, np.where(wait, np.where(close, gap, np.inf).argmin(axis=1), -1)


@given(st.integers(2, 60), st.integers(0, 2**31), st.floats(3.0, 40.0))
def test_near_pairs_give_the_dense_rule_s_waits_and_blockers(n: int, seed: int, size: float):
    rng = np.random.default_rng(seed)
    xy = rng.uniform(0, size, (n, 2))
    xy[rng.random(n) < 0.1] = xy[0]  # robots on top of each other: gap ties
    yaw = rng.uniform(-math.pi, math.pi, n)
    radius, accel = rng.uniform(0.15, 0.55, n), rng.uniform(0.5, 2.0, n)
    speed, active = rng.uniform(-0.3, 1.5, n), rng.random(n) < 0.85
    rule = RightOfWay(TrafficParams(), n)
    rule._bold_until = np.where(rng.random(n) < 0.2, 1.0, -math.inf)
    expected = _dense(rule, 0.0, xy, yaw, radius, active, speed, accel)
    wait = rule.waits(0.0, 0.05, xy, yaw, radius, active, speed, accel)
    assert wait.tolist() == expected[0].tolist()
    assert rule.blocker is not None and rule.blocker.tolist() == expected[1].tolist()
