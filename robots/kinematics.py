"""Unicycle kinematics: speed and turn limits, exact motion over a step, and heading control.

A differential-drive robot moves as a unicycle: forward speed ``v`` along its heading and
turn rate ``omega``. :func:`limit_command` keeps a command within a robot's limits,
:func:`integrate` (and its vectorised form :func:`rollout`) moves a pose exactly under a
constant command, and :func:`heading_command` turns a desired direction of motion, such as a
potential-field force, into a command within the limits.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from robots.spec import RobotSpec
from worlds.scenario import Pose2D

TWO_PI = 2.0 * math.pi


@dataclass(frozen=True)
class Command:
    """A unicycle command: forward speed (m/s) and turn rate (rad/s)."""

    v: float
    omega: float


@dataclass(frozen=True)
class UnicycleLimits:
    """Speed, acceleration, turn-rate and turn-acceleration bounds of a unicycle robot.

    Speeds are m/s and rad/s, accelerations m/s^2 and rad/s^2, all positive; without
    ``allow_reverse`` the forward speed stays in [0, max_speed].
    """

    max_speed: float
    max_accel: float
    max_yaw_rate: float
    max_yaw_accel: float
    allow_reverse: bool = False

    def __post_init__(self) -> None:
        """Reject non-positive or non-finite bounds, naming the field."""
        for name in ("max_speed", "max_accel", "max_yaw_rate", "max_yaw_accel"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int | float):
                raise ValueError(f"{name} must be a number, got {value!r}")
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"{name} must be positive and finite, got {value!r}")
        if not isinstance(self.allow_reverse, bool):
            raise ValueError(f"allow_reverse must be True or False, got {self.allow_reverse!r}")

    @classmethod
    def from_spec(cls, spec: RobotSpec, allow_reverse: bool = False) -> UnicycleLimits:
        """The limits a robot spec declares."""
        return cls(
            float(spec.max_speed),
            float(spec.max_accel),
            float(spec.max_yaw_rate),
            float(spec.max_yaw_accel),
            allow_reverse,
        )

    @property
    def min_speed(self) -> float:
        """The lowest forward speed allowed: -max_speed with reverse, else 0."""
        return -self.max_speed if self.allow_reverse else 0.0


def wrap_angle(angle: float) -> float:
    """The angle in (-pi, pi], so headings compare without 2*pi jumps."""
    wrapped = math.remainder(angle, TWO_PI)
    return wrapped + TWO_PI if wrapped <= -math.pi else wrapped


def wrap_angles(angles: np.ndarray) -> np.ndarray:
    """Element-wise :func:`wrap_angle` for arrays (to within rounding)."""
    a = np.asarray(angles, dtype=float)
    wrapped = a - TWO_PI * np.round(a / TWO_PI)
    return np.where(wrapped <= -math.pi, wrapped + TWO_PI, wrapped)


def _check_dt(dt: float, allow_zero: bool = False) -> float:
    """A time step as a float: finite and positive (or zero when allowed)."""
    dt = float(dt)
    if not math.isfinite(dt) or dt < 0 or (dt == 0 and not allow_zero):
        raise ValueError(f"dt must be {'non-negative' if allow_zero else 'positive'}, got {dt}")
    return dt


def _check_command(cmd: Command, name: str) -> None:
    """Reject a command with a NaN or infinite component, naming the argument."""
    if not (math.isfinite(cmd.v) and math.isfinite(cmd.omega)):
        raise ValueError(f"{name} must be finite, got v={cmd.v!r}, omega={cmd.omega!r}")


def _step_toward(value: float, previous: float, lo: float, hi: float, step: float) -> float:
    """``value`` clamped to [lo, hi] and to within ``step`` of ``previous`` (itself clamped)."""
    start = min(max(previous, lo), hi)
    return min(max(value, max(lo, start - step)), min(hi, start + step))


def limit_command(cmd: Command, previous: Command, limits: UnicycleLimits, dt: float) -> Command:
    """The command nearest ``cmd`` that the robot can reach from ``previous`` within ``dt``.

    Speed is clamped to [min_speed, max_speed] and turn rate to +-max_yaw_rate; each then
    changes from ``previous`` by at most max_accel*dt and max_yaw_accel*dt. A ``previous``
    outside the bounds is first clamped into them, so the result always respects the bounds.
    """
    dt = _check_dt(dt)
    _check_command(cmd, "cmd")
    _check_command(previous, "previous")
    v = _step_toward(cmd.v, previous.v, limits.min_speed, limits.max_speed, limits.max_accel * dt)
    omega = _step_toward(
        cmd.omega,
        previous.omega,
        -limits.max_yaw_rate,
        limits.max_yaw_rate,
        limits.max_yaw_accel * dt,
    )
    return Command(v, omega)


def _chord(v: np.ndarray | float, theta: np.ndarray | float, t: np.ndarray | float) -> np.ndarray:
    """Length of the chord a unicycle sweeps in time ``t`` while turning by ``theta``.

    ``2 (v / omega) sin(theta / 2)`` written as ``v t sinc(theta / 2)``, exact and smooth
    through omega = 0 where the arc becomes a straight line of length ``v t``.
    """
    return np.asarray(v) * t * np.sinc(np.asarray(theta) / TWO_PI)


def integrate(pose: Pose2D, cmd: Command, dt: float) -> Pose2D:
    """The pose after holding ``cmd`` for ``dt`` seconds: exact arc, or a line when omega = 0.

    The robot sweeps a circular arc of radius v / omega; its chord, of length
    ``2 (v / omega) sin(omega dt / 2)``, points along the mean heading ``yaw + omega dt / 2``.
    The new yaw is wrapped to (-pi, pi].
    """
    dt = _check_dt(dt, allow_zero=True)
    _check_command(cmd, "cmd")
    theta = cmd.omega * dt
    half = 0.5 * theta
    # sin(h) / h, with its series near zero where the division loses accuracy.
    sinc = math.sin(half) / half if abs(half) > 1e-4 else 1.0 - half * half / 6.0
    chord = cmd.v * dt * sinc
    mid = pose.yaw + half
    return Pose2D(
        pose.x + chord * math.cos(mid),
        pose.y + chord * math.sin(mid),
        wrap_angle(pose.yaw + theta),
    )


def rollout(
    pose: Pose2D, v: np.ndarray, omega: np.ndarray, times: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Poses under each constant command (K,) at ``times``: x, y, yaw, each (K, T).

    The closed form of :func:`integrate` for many commands at once, for trajectory
    sampling. ``times`` is (T,) shared by all commands or (K, T) per command; yaw is not
    wrapped.
    """
    v = np.asarray(v, dtype=float).reshape(-1, 1)
    omega = np.asarray(omega, dtype=float).reshape(-1, 1)
    t = np.asarray(times, dtype=float)
    t = t.reshape(1, -1) if t.ndim <= 1 else t
    theta = omega * t
    chord = _chord(v, theta, t)
    mid = pose.yaw + 0.5 * theta
    return pose.x + chord * np.cos(mid), pose.y + chord * np.sin(mid), pose.yaw + theta


def _direction_angle(target_direction: float | Sequence[float] | np.ndarray) -> float:
    """The heading of a direction given as an angle or as a non-zero 2-vector."""
    arr = np.asarray(target_direction, dtype=float)
    if arr.shape == ():
        angle = float(arr)
        if not math.isfinite(angle):
            raise ValueError(f"target_direction must be finite, got {angle!r}")
        return angle
    if arr.shape != (2,):
        raise ValueError(f"target_direction must be an angle or a 2-vector, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)) or not np.hypot(arr[0], arr[1]) > 0:
        raise ValueError(f"target_direction must be a finite non-zero 2-vector, got {arr}")
    return math.atan2(float(arr[1]), float(arr[0]))


def heading_command(
    pose: Pose2D,
    velocity: Command,
    target_direction: float | Sequence[float] | np.ndarray,
    speed_scale: float,
    limits: UnicycleLimits,
    dt: float,
    gain: float = 2.0,
) -> Command:
    """A command that turns the robot onto ``target_direction`` and moves along it.

    With heading error ``e = wrap(psi_target - yaw)`` in (-pi, pi]:

    - turn rate ``omega = sign(e) * min(gain*|e|, sqrt(2*max_yaw_accel*|e|), max_yaw_rate)``:
      proportional to the error, saturated, and never faster than the robot can stop
      turning by the time the error is zero (so it does not overshoot);
    - forward speed ``v = speed_scale * max_speed * max(0, cos e)``: full speed when aligned,
      slowing as the error grows and zero beyond 90 degrees, so the robot turns on the spot
      rather than driving away from the direction (this law never reverses).

    The result then passes through :func:`limit_command` from ``velocity`` over ``dt``.
    ``target_direction`` is an angle (rad) or a 2-vector, normalised if not unit length.
    """
    if not (math.isfinite(speed_scale) and 0.0 <= speed_scale <= 1.0):
        raise ValueError(f"speed_scale must be in [0, 1], got {speed_scale!r}")
    if not (math.isfinite(gain) and gain > 0):
        raise ValueError(f"gain must be positive, got {gain!r}")
    if not (math.isfinite(pose.yaw)):
        raise ValueError(f"pose yaw must be finite, got {pose.yaw!r}")
    error = wrap_angle(_direction_angle(target_direction) - pose.yaw)
    size = abs(error)
    rate = min(gain * size, math.sqrt(2.0 * limits.max_yaw_accel * size), limits.max_yaw_rate)
    omega = math.copysign(rate, error)
    v = speed_scale * limits.max_speed * max(0.0, math.cos(error))
    return limit_command(Command(v, omega), velocity, limits, dt)
