"""Moving obstacles' routes: on the polyline, at constant speed, periodic loops, once stops."""

from __future__ import annotations

import math
from itertools import pairwise

import pytest
from hypothesis import assume, given
from hypothesis import strategies as st

from worlds.errors import AisleError
from worlds.routes import RouteError, route_length, route_pose
from worlds.scenario import CylinderShape, MovingObstacle

PERSON = CylinderShape(0.3, 1.8)

coords = st.integers(-40, 40).map(lambda v: v / 4) | st.floats(-20, 20, allow_nan=False)
points = st.lists(st.tuples(coords, coords), min_size=2, max_size=6)
speeds = st.floats(0.1, 5.0)
modes = st.sampled_from(["loop", "once"])


def _obstacle(waypoints: list[tuple[float, float]], speed: float, mode: str) -> MovingObstacle:
    """A person on the given route."""
    return MovingObstacle("walker", PERSON, tuple(waypoints), speed, mode)  # type: ignore[arg-type]


def _legs(ob: MovingObstacle) -> list[tuple[tuple[float, float], tuple[float, float]]]:
    """The route's legs, closed for a loop: an independent reading of the waypoints."""
    pts = list(ob.waypoints) + ([ob.waypoints[0]] if ob.mode == "loop" else [])
    return [(a, b) for a, b in pairwise(pts) if a != b]


def _length(ob: MovingObstacle) -> float:
    """Total leg length."""
    return sum(math.dist(a, b) for a, b in _legs(ob))


def _to_segment(p: tuple[float, float], a: tuple[float, float], b: tuple[float, float]) -> float:
    """Distance from p to segment ab."""
    ax, ay, bx, by = *a, *b
    ex, ey = bx - ax, by - ay
    u = ((p[0] - ax) * ex + (p[1] - ay) * ey) / (ex * ex + ey * ey)
    u = min(max(u, 0.0), 1.0)
    return math.hypot(p[0] - ax - u * ex, p[1] - ay - u * ey)


def _angle_gap(a: float, b: float) -> float:
    """Absolute difference of two angles, wrapped."""
    return abs(math.remainder(a - b, 2 * math.pi))


def _near_waypoint(p: tuple[float, float], ob: MovingObstacle, tol: float) -> bool:
    """True when p is within tol of any waypoint, where the facing leg may change."""
    return any(math.dist(p, w) <= tol for w in ob.waypoints)


@given(points, speeds, modes, st.floats(0.0, 500.0))
def test_pose_is_on_a_leg_and_faces_along_it(pts, speed, mode, t) -> None:
    ob = _obstacle(pts, speed, mode)
    assume(_legs(ob))
    pose = route_pose(ob, t)
    p = (pose.x, pose.y)
    tol = 1e-9 * max(1.0, speed * t)
    on = [(a, b) for a, b in _legs(ob) if _to_segment(p, a, b) <= tol]
    assert on, f"{p} is off the route"
    headings = [math.atan2(b[1] - a[1], b[0] - a[0]) for a, b in on]
    assert min(_angle_gap(pose.yaw, h) for h in headings) < 1e-9


@given(points, speeds, modes, st.floats(0.0, 1.0), st.floats(0.01, 1.0))
def test_travel_along_the_route_is_speed_times_dt(pts, speed, mode, start, fraction) -> None:
    ob = _obstacle(pts, speed, mode)
    assume(_legs(ob))
    length = _length(ob)
    # At most one pass, and for "once" ending before the stop.
    travel = fraction * length * (1.0 - start if mode == "once" else 1.0)
    t0, dt = start * length / speed, travel / speed
    assume(travel > 1e-6)
    steps = 400
    poses = [route_pose(ob, t0 + dt * k / steps) for k in range(steps + 1)]
    walked = sum(math.dist((a.x, a.y), (b.x, b.y)) for a, b in pairwise(poses))
    # Chords of sub-steps that round a corner are shorter than the path: one sub-step per
    # waypoint passed at most, as the interval is at most one pass.
    corner_loss = (len(ob.waypoints) + 1) * travel / steps
    assert walked <= travel * (1 + 1e-9) + 1e-9
    assert walked >= travel - corner_loss - 1e-9


@given(points, speeds, st.floats(0.0, 300.0), st.integers(1, 3))
def test_loop_repeats_every_perimeter_over_speed(pts, speed, t, laps) -> None:
    ob = _obstacle(pts, speed, "loop")
    assume(_legs(ob))
    period = _length(ob) / speed
    assert route_length(ob) == pytest.approx(_length(ob), rel=1e-12)
    a, b = route_pose(ob, t), route_pose(ob, t + laps * period)
    tol = 1e-9 * max(1.0, speed * (t + laps * period))
    assert math.dist((a.x, a.y), (b.x, b.y)) <= tol
    if not _near_waypoint((a.x, a.y), ob, 1e-6):
        assert _angle_gap(a.yaw, b.yaw) < 1e-9


@given(points, speeds, st.floats(1.0, 10.0))
def test_once_stops_at_the_last_waypoint(pts, speed, beyond) -> None:
    ob = _obstacle(pts, speed, "once")
    legs = _legs(ob)
    assume(legs)
    assert route_length(ob) == pytest.approx(_length(ob), rel=1e-12)
    end = route_pose(ob, beyond * _length(ob) / speed)
    # At exactly length / speed, speed * t may round a hair short of the end.
    assert (end.x, end.y) == pytest.approx(ob.waypoints[-1], abs=1e-9)
    (ax, ay), (bx, by) = legs[-1]
    assert end.yaw == pytest.approx(math.atan2(by - ay, bx - ax))
    later = route_pose(ob, 2 * beyond * _length(ob) / speed)
    assert (later.x, later.y) == ob.waypoints[-1]
    assert later.yaw == pytest.approx(end.yaw)


@given(points, speeds, modes)
def test_starts_at_the_first_waypoint_facing_the_next_distinct_one(pts, speed, mode) -> None:
    ob = _obstacle(pts, speed, mode)
    legs = _legs(ob)
    assume(legs)
    pose = route_pose(ob, 0.0)
    assert (pose.x, pose.y) == ob.waypoints[0]
    (ax, ay), (bx, by) = legs[0]
    assert pose.yaw == pytest.approx(math.atan2(by - ay, bx - ax))


SQUARE = [(0.0, 0.0), (2.0, 0.0), (2.0, 2.0), (0.0, 2.0)]


@pytest.mark.parametrize(
    ("mode", "t", "expected"),
    [
        ("loop", 1.0, (1.0, 0.0, 0.0)),
        ("loop", 3.0, (2.0, 1.0, math.pi / 2)),
        ("loop", 5.5, (0.5, 2.0, math.pi)),
        ("loop", 7.0, (0.0, 1.0, -math.pi / 2)),
        ("loop", 9.0, (1.0, 0.0, 0.0)),
        ("once", 5.5, (0.5, 2.0, math.pi)),
        ("once", 7.0, (0.0, 2.0, math.pi)),
    ],
)
def test_a_square_walked_at_one_metre_per_second(mode, t, expected) -> None:
    pose = route_pose(_obstacle(SQUARE, 1.0, mode), t)
    assert (pose.x, pose.y, pose.yaw) == pytest.approx(expected)


def test_repeated_waypoints_make_no_leg() -> None:
    ob = _obstacle([(0.0, 0.0), (0.0, 0.0), (3.0, 0.0), (3.0, 0.0)], 1.5, "loop")
    assert route_length(ob) == pytest.approx(6.0)
    back = route_pose(ob, 3.0)
    assert (back.x, back.y, back.yaw) == pytest.approx((1.5, 0.0, math.pi))


@pytest.mark.parametrize(
    ("ob", "t", "message"),
    [
        (_obstacle(SQUARE, 1.0, "loop"), -1.0, "time must be finite and >= 0"),
        (_obstacle(SQUARE, 1.0, "loop"), math.nan, "time must be finite"),
        (_obstacle(SQUARE, 0.0, "loop"), 1.0, "speed must be positive"),
        (_obstacle([(1.0, 1.0), (1.0, 1.0)], 1.0, "once"), 1.0, "two different waypoints"),
        (_obstacle(SQUARE, 1.0, "pingpong"), 1.0, "mode must be"),
        (_obstacle([(0.0, 0.0), (math.inf, 0.0)], 1.0, "once"), 1.0, "finite"),
    ],
)
def test_bad_routes_and_times_raise_one_clear_error(ob, t, message) -> None:
    with pytest.raises(RouteError, match=message) as info:
        route_pose(ob, t)
    assert isinstance(info.value, AisleError)
    assert "'walker'" in str(info.value)
