"""The safety layer: whatever a planner asks for, a robot that starts clear never touches
what it knows about."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from planners.local_types import STOP, Command
from planners.outcomes import EventKind
from planners.safety import SafetyLayer, SafetyMap, SafetyParams, bisectors
from robots.kinematics import UnicycleLimits, integrate, limit_command
from worlds.scenario import Pose2D

DT = 0.05
LIMITS = UnicycleLimits(1.2, 1.0, 2.0, 4.0)
RADIUS = 0.3


def _gap(pose: Pose2D, points: np.ndarray) -> float:
    """Surface distance from the robot's disc to the nearest point."""
    return float(np.min(np.hypot(points[:, 0] - pose.x, points[:, 1] - pose.y))) - RADIUS


def _drive(layer: SafetyLayer, pose: Pose2D, commands, points: np.ndarray) -> list[float]:
    """Each tick: the asked command through the layer, then the limits and the move; the
    robot's gap to the points after every tick."""
    velocity = STOP
    gaps = []
    for cmd in commands:
        verdict = layer.check(pose, velocity, cmd, points)
        velocity = limit_command(verdict.command, velocity, LIMITS, DT)
        pose = integrate(pose, velocity, DT)
        gaps.append(_gap(pose, points))
    return gaps


def _wall(x: float) -> np.ndarray:
    """A wall across the robot's way at x, as sensed points 2 cm apart."""
    ys = np.arange(-3.0, 3.0, 0.02)
    return np.column_stack([np.full(len(ys), x), ys])


@given(
    distance=st.floats(0.1, 6.0),
    heading=st.floats(-0.5, 0.5),
    turn=st.floats(-2.0, 2.0),
)
def test_full_speed_at_a_wall_stops_short_of_it(distance, heading, turn):
    wall = _wall(RADIUS + distance)
    layer = SafetyLayer(RADIUS, LIMITS, DT)
    gaps = _drive(layer, Pose2D(0.0, 0.0, heading), [Command(1.2, turn)] * 200, wall)
    assert min(gaps) > 0.0


@given(
    seed=st.integers(0, 2**32 - 1),
    count=st.integers(1, 40),
    asks=st.lists(st.tuples(st.floats(0.0, 1.2), st.floats(-2.0, 2.0)), min_size=1, max_size=80),
)
def test_any_commands_among_scattered_obstacles_never_touch(seed, count, asks):
    rng = np.random.default_rng(seed)
    points = rng.uniform(-4.0, 4.0, size=(count, 2))
    points = points[np.hypot(points[:, 0], points[:, 1]) > RADIUS + 0.05]
    if len(points) == 0:
        return
    layer = SafetyLayer(RADIUS, LIMITS, DT)
    commands = [Command(v, w) for v, w in asks for _ in range(3)]
    gaps = _drive(layer, Pose2D(0.0, 0.0, 0.0), commands, points)
    assert min(gaps) > 0.0


def test_a_clear_way_and_turning_on_the_spot_pass_untouched():
    layer = SafetyLayer(RADIUS, LIMITS, DT)
    far = _wall(20.0)
    ask = Command(1.0, 0.3)
    assert layer.check(Pose2D(0, 0, 0), Command(1.0, 0.3), ask, far).command == ask
    spin = Command(0.0, 2.0)
    near = _wall(RADIUS + 0.01)
    verdict = layer.check(Pose2D(0, 0, 0), STOP, spin, near)
    assert verdict.command == spin and verdict.kind is None


def test_an_intervention_says_what_it_did_and_why():
    layer = SafetyLayer(RADIUS, LIMITS, DT)
    # At 0.5 m/s, 0.22 m from a wall: speeding up to 0.55 m/s would need 0.18 m to stop.
    slow = layer.check(Pose2D(0, 0, 0), Command(0.5, 0.0), Command(1.2, 0.0), _wall(0.52))
    assert slow.kind is EventKind.SAFETY_SLOW
    assert 0.45 <= slow.command.v < 0.55 and 0.1 < slow.free < 0.25
    assert slow.asked == 0.55
    # At 1 m/s, 0.5 m from it: even braking from now needs more room than the margin leaves.
    stop = layer.check(Pose2D(0, 0, 0), Command(1.0, 0.0), Command(1.2, 0.0), _wall(0.8))
    assert stop.kind is EventKind.SAFETY_STOP and stop.command.v == 0.0


@given(
    seed=st.integers(0, 2**32 - 1),
    asks=st.lists(
        st.tuples(st.floats(0.0, 1.2), st.floats(-2.0, 2.0), st.floats(0.0, 1.2),
                  st.floats(-2.0, 2.0)),
        min_size=1, max_size=40,
    ),
)  # fmt: skip
def test_robots_that_both_keep_to_their_bisectors_never_meet(seed, asks):
    rng = np.random.default_rng(seed)
    a = rng.uniform(-1.0, 1.0, size=2)
    b = a + rng.uniform(0.7, 2.5) * np.array([math.cos(t := rng.uniform(-3, 3)), math.sin(t)])
    poses = [Pose2D(*a, rng.uniform(-3, 3)), Pose2D(*b, rng.uniform(-3, 3))]
    velocity = [STOP, STOP]
    layers = [SafetyLayer(RADIUS, LIMITS, DT), SafetyLayer(RADIUS, LIMITS, DT)]
    for va, wa, vb, wb in asks:
        for _ in range(4):
            xy = np.array([[p.x, p.y] for p in poses])
            for i, cmd in enumerate((Command(va, wa), Command(vb, wb))):
                planes = bisectors(xy[i], xy[1 - i : 2 - i])
                verdict = layers[i].check(poses[i], velocity[i], cmd, np.empty((0, 2)),
                                          planes=planes)  # fmt: skip
                velocity[i] = limit_command(verdict.command, velocity[i], LIMITS, DT)
            poses = [integrate(p, v, DT) for p, v in zip(poses, velocity, strict=True)]
            gap = math.dist((poses[0].x, poses[0].y), (poses[1].x, poses[1].y)) - 2 * RADIUS
            assert gap > 0.0


def test_two_robots_head_on_both_stop_apart():
    layers = [SafetyLayer(RADIUS, LIMITS, DT), SafetyLayer(RADIUS, LIMITS, DT)]
    poses = [Pose2D(0.0, 0.0, 0.0), Pose2D(4.0, 0.0, math.pi)]
    velocity = [Command(1.2, 0.0), Command(1.2, 0.0)]
    for _ in range(120):
        xy = np.array([[p.x, p.y] for p in poses])
        for i in range(2):
            verdict = layers[i].check(
                poses[i], velocity[i], Command(1.2, 0.0), np.empty((0, 2)),
                planes=bisectors(xy[i], xy[1 - i : 2 - i]),
            )  # fmt: skip
            velocity[i] = limit_command(verdict.command, velocity[i], LIMITS, DT)
        poses = [integrate(p, v, DT) for p, v in zip(poses, velocity, strict=True)]
    gap = math.dist((poses[0].x, poses[0].y), (poses[1].x, poses[1].y)) - 2 * RADIUS
    assert 0.0 < gap < 0.2  # they stop face to face, keeping the margin between them
    assert all(v.v == 0.0 for v in velocity)


def test_bad_parameters_are_refused():
    for bad in ({"margin": -0.1}, {"step": 0.0}, {"margin": math.nan}):
        try:
            SafetyParams(**bad)
        except ValueError as exc:
            assert next(iter(bad)) in str(exc)
        else:
            raise AssertionError(f"accepted {bad}")


@given(
    seed=st.integers(0, 2**32 - 1),
    asks=st.lists(st.tuples(st.floats(0.0, 1.2), st.floats(-2.0, 2.0)), min_size=1, max_size=60),
)
def test_any_commands_inside_a_walled_room_never_touch_its_walls(seed, asks):
    rng = np.random.default_rng(seed)
    w, h = rng.uniform(1.0, 4.0, size=2)
    walls = np.array([[0, 0, w, 0], [w, 0, w, h], [w, h, 0, h], [0, h, 0, 0]], dtype=float)
    start = Pose2D(*rng.uniform([RADIUS + 0.05] * 2, [w - RADIUS - 0.05, h - RADIUS - 0.05]), 0.0)
    if w < 2 * RADIUS + 0.1 or h < 2 * RADIUS + 0.1:
        return
    layer = SafetyLayer(RADIUS, LIMITS, DT, static=SafetyMap(walls))
    velocity, pose = STOP, start
    for v, omega in asks:
        for _ in range(4):
            verdict = layer.check(pose, velocity, Command(v, omega), np.empty((0, 2)))
            velocity = limit_command(verdict.command, velocity, LIMITS, DT)
            pose = integrate(pose, velocity, DT)
            assert RADIUS <= pose.x <= w - RADIUS and RADIUS <= pose.y <= h - RADIUS
