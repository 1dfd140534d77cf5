"""Unicycle kinematics: exact motion, wrapping, limits and the heading controller."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from planners.local_types import STOP, Command
from robots.kinematics import (
    UnicycleLimits,
    heading_command,
    integrate,
    limit_command,
    rollout,
    wrap_angle,
    wrap_angles,
)
from robots.spec import get_spec
from worlds.scenario import Pose2D

EPS = 1e-9

LIMITS = UnicycleLimits(max_speed=1.2, max_accel=1.0, max_yaw_rate=2.0, max_yaw_accel=4.0)


def within_limits(cmd: Command, previous: Command, limits: UnicycleLimits, dt: float) -> bool:
    """True when ``cmd`` respects the bounds and the rate limits from ``previous`` (clamped)."""
    lo = limits.min_speed
    prev_v = min(max(previous.v, lo), limits.max_speed)
    prev_w = min(max(previous.omega, -limits.max_yaw_rate), limits.max_yaw_rate)
    return (
        lo - EPS <= cmd.v <= limits.max_speed + EPS
        and abs(cmd.omega) <= limits.max_yaw_rate + EPS
        and abs(cmd.v - prev_v) <= limits.max_accel * dt + EPS
        and abs(cmd.omega - prev_w) <= limits.max_yaw_accel * dt + EPS
    )


positive = st.floats(0.05, 10.0)
limits_st = st.builds(UnicycleLimits, positive, positive, positive, positive, st.booleans())
speeds = st.floats(-20.0, 20.0)
commands = st.builds(Command, speeds, speeds)
dts = st.floats(0.001, 1.0)
angles = st.floats(-4 * math.pi, 4 * math.pi)


# --------------------------------------------------------------------------- limits


def test_limits_from_spec() -> None:
    spec = get_spec("diffbot")
    limits = UnicycleLimits.from_spec(spec)
    assert (limits.max_speed, limits.max_accel) == (spec.max_speed, spec.max_accel)
    assert (limits.max_yaw_rate, limits.max_yaw_accel) == (spec.max_yaw_rate, spec.max_yaw_accel)
    assert not limits.allow_reverse and limits.min_speed == 0.0
    assert UnicycleLimits.from_spec(spec, allow_reverse=True).min_speed == -spec.max_speed


@pytest.mark.parametrize("field", ["max_speed", "max_accel", "max_yaw_rate", "max_yaw_accel"])
@pytest.mark.parametrize("bad", [0.0, -1.0, math.nan, math.inf, "1", True])
def test_limits_reject_bad_values_naming_the_field(field: str, bad: object) -> None:
    values = {"max_speed": 1.0, "max_accel": 1.0, "max_yaw_rate": 1.0, "max_yaw_accel": 1.0}
    values[field] = bad
    with pytest.raises(ValueError, match=field):
        UnicycleLimits(**values)


def test_limits_reject_non_bool_reverse() -> None:
    with pytest.raises(ValueError, match="allow_reverse"):
        UnicycleLimits(1.0, 1.0, 1.0, 1.0, allow_reverse=1)  # type: ignore[arg-type]


def test_limit_command_clamps_bounds_and_rates() -> None:
    dt = 0.1
    assert limit_command(Command(5.0, 9.0), STOP, LIMITS, dt) == Command(0.1, 0.4)
    fast = Command(1.2, 2.0)
    assert limit_command(Command(5.0, 9.0), fast, LIMITS, dt) == fast
    assert limit_command(Command(-1.0, 0.0), Command(0.05, 0.0), LIMITS, dt) == Command(0.0, 0.0)
    back = UnicycleLimits(1.2, 1.0, 2.0, 4.0, allow_reverse=True)
    assert limit_command(Command(-1.0, 0.0), STOP, back, dt).v == pytest.approx(-0.1)
    # A command inside the window passes unchanged.
    assert limit_command(Command(0.55, 0.1), Command(0.5, 0.0), LIMITS, dt) == Command(0.55, 0.1)


@given(commands, commands, limits_st, dts)
def test_limit_command_never_exceeds_limits(
    cmd: Command, previous: Command, limits: UnicycleLimits, dt: float
) -> None:
    out = limit_command(cmd, previous, limits, dt)
    assert within_limits(out, previous, limits, dt)
    # Limiting twice changes nothing: the result is reachable.
    assert limit_command(out, previous, limits, dt) == out


@pytest.mark.parametrize(
    ("cmd", "previous", "dt", "match"),
    [
        (Command(math.nan, 0.0), STOP, 0.1, "cmd"),
        (Command(0.0, math.inf), STOP, 0.1, "cmd"),
        (STOP, Command(0.0, math.nan), 0.1, "previous"),
        (STOP, STOP, 0.0, "dt"),
        (STOP, STOP, -0.1, "dt"),
        (STOP, STOP, math.nan, "dt"),
    ],
)
def test_limit_command_rejects_bad_values(
    cmd: Command, previous: Command, dt: float, match: str
) -> None:
    with pytest.raises(ValueError, match=match):
        limit_command(cmd, previous, LIMITS, dt)


# --------------------------------------------------------------------------- motion


def test_integrate_straight_line_is_exact() -> None:
    pose = integrate(Pose2D(1.0, 2.0, 0.3), Command(0.5, 0.0), 2.0)
    assert pose.x == pytest.approx(1.0 + math.cos(0.3), abs=1e-12)
    assert pose.y == pytest.approx(2.0 + math.sin(0.3), abs=1e-12)
    assert pose.yaw == pytest.approx(0.3, abs=1e-15)


@pytest.mark.parametrize("omega", [0.5, -0.7, 2.0])
@pytest.mark.parametrize("t", [0.1, 1.0, 3.0])
def test_integrate_arc_matches_closed_form(omega: float, t: float) -> None:
    v, yaw0 = 0.8, 0.4
    radius = v / omega
    pose = integrate(Pose2D(1.0, -1.0, yaw0), Command(v, omega), t)
    # The circle's centre sits one radius to the left of the start heading.
    cx, cy = 1.0 - radius * math.sin(yaw0), -1.0 + radius * math.cos(yaw0)
    yaw = yaw0 + omega * t
    assert pose.x == pytest.approx(cx + radius * math.sin(yaw), abs=1e-12)
    assert pose.y == pytest.approx(cy - radius * math.cos(yaw), abs=1e-12)
    assert pose.yaw == pytest.approx(wrap_angle(yaw), abs=1e-12)


def test_full_circle_returns_to_start() -> None:
    omega = 0.5
    pose = integrate(Pose2D(2.0, 3.0, 1.0), Command(1.0, omega), 2 * math.pi / omega)
    assert (pose.x, pose.y) == (pytest.approx(2.0, abs=1e-9), pytest.approx(3.0, abs=1e-9))
    assert wrap_angle(pose.yaw - 1.0) == pytest.approx(0.0, abs=1e-9)


def test_turning_on_the_spot_and_zero_dt() -> None:
    pose = integrate(Pose2D(1.0, 1.0, 0.0), Command(0.0, 1.0), 0.5)
    assert (pose.x, pose.y, pose.yaw) == (1.0, 1.0, 0.5)
    assert integrate(Pose2D(1.0, 1.0, 0.2), Command(1.0, 1.0), 0.0) == Pose2D(1.0, 1.0, 0.2)


def test_tiny_turn_rate_is_continuous_with_a_line() -> None:
    straight = integrate(Pose2D(0.0, 0.0, 0.7), Command(1.0, 0.0), 1.0)
    nearly = integrate(Pose2D(0.0, 0.0, 0.7), Command(1.0, 1e-12), 1.0)
    assert nearly.x == pytest.approx(straight.x, abs=1e-11)
    assert nearly.y == pytest.approx(straight.y, abs=1e-11)


@given(st.floats(-5, 5), st.floats(-5, 5), angles, st.floats(-2, 2), st.floats(-3, 3), dts)
def test_integrate_composes_over_half_steps(
    x: float, y: float, yaw: float, v: float, omega: float, dt: float
) -> None:
    cmd = Command(v, omega)
    whole = integrate(Pose2D(x, y, yaw), cmd, dt)
    halves = integrate(integrate(Pose2D(x, y, yaw), cmd, dt / 2), cmd, dt / 2)
    assert halves.x == pytest.approx(whole.x, abs=1e-9)
    assert halves.y == pytest.approx(whole.y, abs=1e-9)
    assert wrap_angle(halves.yaw - whole.yaw) == pytest.approx(0.0, abs=1e-9)
    assert -math.pi < whole.yaw <= math.pi


def test_integrate_rejects_bad_values() -> None:
    with pytest.raises(ValueError, match="dt"):
        integrate(Pose2D(0, 0, 0), Command(1.0, 0.0), -0.1)
    with pytest.raises(ValueError, match="cmd"):
        integrate(Pose2D(0, 0, 0), Command(math.nan, 0.0), 0.1)


def test_rollout_matches_integrate() -> None:
    pose = Pose2D(0.5, -0.2, 2.9)
    v = np.array([0.0, 0.5, 1.0, 1.0])
    omega = np.array([1.0, 0.0, -0.8, 1e-13])
    times = np.array([0.1, 0.7, 2.0])
    x, y, yaw = rollout(pose, v, omega, times)
    assert x.shape == y.shape == yaw.shape == (4, 3)
    for i in range(4):
        for j, t in enumerate(times):
            expected = integrate(pose, Command(v[i], omega[i]), t)
            assert (x[i, j], y[i, j]) == (pytest.approx(expected.x), pytest.approx(expected.y))
            assert wrap_angle(yaw[i, j]) == pytest.approx(expected.yaw)
    per_row = rollout(pose, v, omega, np.tile(times, (4, 1)))
    np.testing.assert_allclose(per_row[0], x)


# --------------------------------------------------------------------------- wrapping


@pytest.mark.parametrize(
    ("angle", "wrapped"),
    [
        (0.0, 0.0),
        (math.pi, math.pi),
        (-math.pi, math.pi),
        (3 * math.pi, math.pi),
        (-3 * math.pi / 2, math.pi / 2),
        (2 * math.pi + 0.1, 0.1),
        (-0.1, -0.1),
    ],
)
def test_wrap_angle(angle: float, wrapped: float) -> None:
    assert wrap_angle(angle) == pytest.approx(wrapped, abs=1e-12)
    assert wrap_angles(np.array([angle]))[0] == pytest.approx(wrapped, abs=1e-12)


@given(angles)
def test_wrap_angle_range_and_equivalence(angle: float) -> None:
    w = wrap_angle(angle)
    assert -math.pi < w <= math.pi
    assert math.cos(w) == pytest.approx(math.cos(angle), abs=1e-9)
    assert math.sin(w) == pytest.approx(math.sin(angle), abs=1e-9)


# --------------------------------------------------------------------------- heading control


@given(
    angles,
    commands,
    st.one_of(angles, st.tuples(st.floats(-1, 1), st.floats(-1, 1)).filter(lambda d: any(d))),
    st.floats(0.0, 1.0),
    limits_st,
    dts,
)
def test_heading_command_within_limits(
    yaw: float,
    velocity: Command,
    direction: float | tuple[float, float],
    scale: float,
    limits: UnicycleLimits,
    dt: float,
) -> None:
    out = heading_command(Pose2D(0.0, 0.0, yaw), velocity, direction, scale, limits, dt)
    assert within_limits(out, velocity, limits, dt)


@pytest.mark.parametrize(
    ("direction", "sign"),
    [(math.pi / 2, 1.0), (-math.pi / 2, -1.0), ((0.0, 1.0), 1.0), ((1.0, -1.0), -1.0)],
)
def test_heading_command_turns_toward_the_target(direction: object, sign: float) -> None:
    cmd = heading_command(Pose2D(0.0, 0.0, 0.0), STOP, direction, 1.0, LIMITS, 0.05)
    assert math.copysign(1.0, cmd.omega) == sign and abs(cmd.omega) > 0


def test_heading_command_speed_law() -> None:
    fast = Command(1.2, 0.0)
    aligned = heading_command(Pose2D(0, 0, 0.0), fast, 0.0, 1.0, LIMITS, 0.05)
    assert aligned == Command(1.2, 0.0)
    half = heading_command(Pose2D(0, 0, 0.0), fast, 0.0, 0.5, LIMITS, 0.05)
    assert half.v == pytest.approx(1.15)  # heading for 0.6 m/s, one step of deceleration
    slow = Command(0.3, 0.0)
    tilted = heading_command(Pose2D(0, 0, 0.0), slow, math.pi / 3, 1.0, LIMITS, 1.0)
    assert tilted.v == pytest.approx(1.2 * math.cos(math.pi / 3))
    behind = heading_command(Pose2D(0, 0, 0.0), slow, 2.0, 1.0, LIMITS, 1.0)
    assert behind.v == 0.0  # beyond 90 degrees: turn on the spot
    # A vector need not be unit length.
    assert heading_command(Pose2D(0, 0, 0), STOP, (0.0, 5.0), 1.0, LIMITS, 0.05) == (
        heading_command(Pose2D(0, 0, 0), STOP, math.pi / 2, 1.0, LIMITS, 0.05)
    )


@pytest.mark.parametrize("target", [2.5, -1.0, math.pi])
def test_heading_command_settles_on_the_target_without_overshoot(target: float) -> None:
    pose, velocity, dt = Pose2D(0.0, 0.0, 0.0), STOP, 0.05
    worst = 0.0
    for _ in range(200):
        velocity = heading_command(pose, velocity, target, 0.0, LIMITS, dt)
        pose = integrate(pose, velocity, dt)
        error = wrap_angle(target - pose.yaw)
        if abs(target) < math.pi:
            worst = max(worst, -math.copysign(1.0, target) * error)  # past the target
    assert abs(wrap_angle(target - pose.yaw)) < 1e-3
    assert worst < 0.02


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"speed_scale": 1.5}, "speed_scale"),
        ({"speed_scale": -0.1}, "speed_scale"),
        ({"speed_scale": math.nan}, "speed_scale"),
        ({"gain": 0.0}, "gain"),
        ({"target_direction": (0.0, 0.0)}, "target_direction"),
        ({"target_direction": (1.0, 0.0, 0.0)}, "target_direction"),
        ({"target_direction": math.nan}, "target_direction"),
        ({"dt": 0.0}, "dt"),
    ],
)
def test_heading_command_rejects_bad_values(kwargs: dict[str, object], match: str) -> None:
    args: dict[str, object] = {
        "pose": Pose2D(0, 0, 0),
        "velocity": STOP,
        "target_direction": 0.5,
        "speed_scale": 1.0,
        "limits": LIMITS,
        "dt": 0.05,
    }
    args.update(kwargs)
    with pytest.raises(ValueError, match=match):
        heading_command(**args)  # type: ignore[arg-type]
