"""The dynamic window approach (Fox, Burgard and Thrun 1997), the local-planner baseline.

Each tick the planner samples the velocities the robot can reach within one control period
(the dynamic window, inside its speed and turn limits: ``v_samples`` x ``omega_samples``,
plus v = 0 and omega = 0 when inside) and rolls each forward as a constant unicycle command
with the exact arc of :func:`robots.kinematics.rollout`. Obstacles are the sensed points and,
where neighbouring points share a cluster label, the chords between them.

A sample is admissible when the robot, holding it for one tick and then braking along the
same curve, stops before it comes within ``radius + safety_margin`` of an obstacle: Fox et
al.'s ``v <= sqrt(2 * dist(v, w) * max_accel)`` with the tick added. Turning on the spot is
admissible unless the robot touches a point, but is chosen only when no moving sample is.
A robot found inside its margin may make moves that come no closer, down to half the margin.

Among the admissible samples it picks the best
``G(v, w) = heading_weight * heading + clearance_weight * clearance + velocity_weight * speed``:

- heading: ``1 - |bearing error| / pi`` of the target seen from the pose after holding the
  sample for ``horizon`` seconds (Fox et al. look from where the robot would stop after one
  tick; the longer look tells turns apart at low speed, where that pose barely moves);
- clearance: ``min(dist(v, w), clearance_range) / clearance_range``, where ``dist`` is how far
  the robot runs along the curve before the first collision (Fox et al.'s distance to the
  closest obstacle on the curvature); each curve is followed for at least ``clearance_range``
  metres and the braking distance, so slow samples see obstacles as early as fast ones;
- speed: ``v / max_speed`` (``(v + max_speed) / (2 max_speed)`` when reversing is allowed).

Fox et al. normalise the three terms; here each is divided by its mean over the candidates,
so that in a narrow window small differences (in speed, say) still count. Near the goal the
window's top speed is held to ``sqrt(2 * max_accel * distance)`` so the robot can stop on it.
With no admissible sample it takes the one with the most room to brake.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from planners.dwa_geometry import sensed_surface, surface_distance
from planners.local_types import STOP, Command, LocalEvent, LocalObservation
from planners.outcomes import EventKind
from robots.kinematics import UnicycleLimits, limit_command, rollout, wrap_angles

#: Speeds (m/s) at or below this count as turning on the spot.
_STILL = 1e-9
#: Near the goal the window's top speed lets the robot stop this share of the goal
#: tolerance short of the goal, so braking ends inside the tolerance, not at its edge.
_STOP_SHORT = 0.5
#: A robot found inside its margin may make moves that come no closer than now, down to
#: this share of the margin: coarse sensing should not freeze it, touching should.
_MIN_MARGIN_SHARE = 0.5
#: What the runner logs as this planner's mode: DWA has no modes.
MODE = "dwa"


@dataclass(frozen=True)
class DwaParams:
    """Parameters of the dynamic window approach.

    ``radius`` is the robot's disc radius; a trajectory that comes within ``radius +
    safety_margin`` of an obstacle collides there. Each sample is checked at
    ``rollout_steps`` poses over ``horizon`` seconds, or over ``clearance_range`` metres when
    that is further. The planner brakes and gives up after ``give_up_after`` seconds with no
    admissible sample, or ``no_progress_after`` seconds without getting ``progress_distance``
    nearer the goal; ``max_chord`` is the longest gap between lidar hits of one cluster that
    is treated as solid surface.
    """

    radius: float = 0.3
    horizon: float = 2.0
    rollout_steps: int = 20
    v_samples: int = 7
    omega_samples: int = 11
    heading_weight: float = 1.0
    clearance_weight: float = 1.0
    velocity_weight: float = 0.4
    safety_margin: float = 0.1
    clearance_range: float = 1.5
    max_chord: float = 0.6
    goal_tolerance: float = 0.2
    give_up_after: float = 3.0
    no_progress_after: float = 10.0
    progress_distance: float = 0.2

    def __post_init__(self) -> None:
        """Reject values that make no sense, naming the field."""
        positive = (
            "radius",
            "horizon",
            "clearance_range",
            "max_chord",
            "goal_tolerance",
            "give_up_after",
            "no_progress_after",
            "progress_distance",
        )
        non_negative = ("heading_weight", "clearance_weight", "velocity_weight", "safety_margin")
        for name in (*positive, *non_negative):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int | float):
                raise ValueError(f"{name} must be a number, got {value!r}")
            if not math.isfinite(value) or value < 0 or (name in positive and value == 0):
                kind = "positive" if name in positive else "non-negative"
                raise ValueError(f"{name} must be {kind} and finite, got {value!r}")
        for name, least in (("rollout_steps", 1), ("v_samples", 2), ("omega_samples", 2)):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < least:
                raise ValueError(f"{name} must be an integer of at least {least}, got {value!r}")
        if self.heading_weight + self.clearance_weight + self.velocity_weight <= 0:
            raise ValueError(
                "at least one of heading_weight, clearance_weight, velocity_weight > 0"
            )


@dataclass(frozen=True, eq=False)
class _Rollout:
    """The sampled commands of one tick and their rollouts: poses (S, K) along each curve at
    ``times``, each curve's ``reach`` (m), and the pose after ``horizon`` seconds."""

    v: np.ndarray
    omega: np.ndarray
    speed: np.ndarray
    moving: np.ndarray
    reach: np.ndarray
    times: np.ndarray
    x: np.ndarray
    y: np.ndarray
    x_end: np.ndarray
    y_end: np.ndarray
    yaw_end: np.ndarray


@dataclass(frozen=True)
class _Window:
    """The scored samples of one tick: commands, which are admissible, and the best one."""

    v: np.ndarray
    omega: np.ndarray
    admissible: np.ndarray
    best: int | None


def _reachable(value: float, lo: float, hi: float, step: float) -> tuple[float, float]:
    """The values within ``step`` of ``value`` (itself clamped to [lo, hi]) inside [lo, hi]."""
    start = min(max(value, lo), hi)
    return max(lo, start - step), min(hi, start + step)


def _samples(lo: float, hi: float, n: int) -> np.ndarray:
    """``n`` values evenly over [lo, hi], with 0 added when it lies inside."""
    values = np.linspace(lo, hi, n)
    if lo < 0.0 < hi:
        values = np.append(values, 0.0)
    return np.unique(values)


class DwaPlanner:
    """Dynamic window local planner: one :meth:`step` per control period ``dt``."""

    def __init__(self, params: DwaParams, limits: UnicycleLimits, dt: float) -> None:
        """Set up with parameters, the robot's limits and the control period (s)."""
        dt = float(dt)
        if not (math.isfinite(dt) and dt > 0):
            raise ValueError(f"dt must be positive, got {dt!r}")
        self.params = params
        self.limits = limits
        self.dt = dt
        self._fractions = np.arange(1, params.rollout_steps + 1) / params.rollout_steps
        self.path: np.ndarray | None = None
        self.reset()

    def reset(self, path: np.ndarray | None = None) -> None:
        """Forget the previous episode (a planner that gave up stays stopped until reset).

        ``path`` (N, 2), the global path, is kept for reference; DWA steers by the target.
        """
        if path is not None:
            path = np.asarray(path, dtype=float)
            if path.ndim != 2 or path.shape[1] != 2:
                raise ValueError(f"path must be an (N, 2) array, got shape {path.shape}")
        self.path = path
        self._blocked_for = 0.0
        self._still_for = 0.0
        self._best: float | None = None
        self._stopping = False
        self._given_up = False
        self._goal: tuple[float, float] | None = None
        self._reached: tuple[float, float] | None = None

    @property
    def mode(self) -> str:
        """Always ``"dwa"``: the dynamic window has no modes to log."""
        return MODE

    @property
    def force(self) -> tuple[float, float]:
        """Always zero: the dynamic window has no force field."""
        return (0.0, 0.0)

    def _brake(self, obs: LocalObservation) -> Command:
        """The hardest stop the limits allow from the current velocity."""
        return limit_command(STOP, obs.velocity, self.limits, self.dt)

    def step(self, obs: LocalObservation) -> tuple[Command, list[LocalEvent]]:
        """The best admissible command for this tick, and any events (goal reached, gave up)."""
        _check_observation(obs)
        position = (float(obs.pose.x), float(obs.pose.y))
        events: list[LocalEvent] = []
        if self._given_up:
            return self._brake(obs), events
        goal = (float(obs.goal[0]), float(obs.goal[1]))
        if goal != self._goal:
            self._goal, self._reached, self._best, self._still_for = goal, None, None, 0.0
        to_goal = math.dist(position, goal)
        if to_goal <= self.params.goal_tolerance:
            if self._reached is None:
                self._reached = goal
                detail = {"distance": to_goal}
                events.append(LocalEvent(EventKind.GOAL_REACHED, obs.time, position, detail))
            return self._brake(obs), events

        window = None
        if not self._stopping:
            window = self._evaluate(obs, to_goal)
            self._track_progress(to_goal, bool(window.admissible.any()))
            self._stopping = (
                self._blocked_for >= self.params.give_up_after - 1e-9
                or self._still_for >= self.params.no_progress_after - 1e-9
            )
        # Once stuck, brake; give up when stopped, so the STOP that follows is within limits.
        lim = self.limits
        stopped = abs(obs.velocity.v) <= lim.max_accel * self.dt and (
            abs(obs.velocity.omega) <= lim.max_yaw_accel * self.dt
        )
        if self._stopping and stopped:
            self._given_up = True
            detail = {"blocked_s": self._blocked_for, "still_s": self._still_for}
            events.append(LocalEvent(EventKind.GAVE_UP, obs.time, position, detail))
            return STOP, events
        if window is None or window.best is None:
            return self._brake(obs), events
        cmd = Command(float(window.v[window.best]), float(window.omega[window.best]))
        return limit_command(cmd, obs.velocity, self.limits, self.dt), events

    def _track_progress(self, to_goal: float, any_admissible: bool) -> None:
        """Time without an admissible sample, and time without getting nearer the goal."""
        self._blocked_for = 0.0 if any_admissible else self._blocked_for + self.dt
        if self._best is None or to_goal < self._best - self.params.progress_distance:
            self._best = to_goal
            self._still_for = 0.0
        else:
            self._still_for += self.dt

    def _evaluate(self, obs: LocalObservation, to_goal: float) -> _Window:
        """Sample the dynamic window, roll every sample out, and score the admissible ones."""
        p, lim = self.params, self.limits
        r = self._roll_out(obs, *self._window(obs, to_goal))
        free_run, now = self._free_run(obs, r)
        # Fox et al.: admissible when the robot, holding the sample for one tick and then
        # braking along the same curve, stops before the first collision.
        needed = r.speed * self.dt + r.v * r.v / (2.0 * lim.max_accel)
        slack = free_run - needed
        admissible = (slack >= 0.0) & (now >= p.radius)
        if not admissible.any():
            fallback = int(np.argmax(slack)) if now >= p.radius else None
            return _Window(r.v, r.omega, admissible, fallback)
        return _Window(r.v, r.omega, admissible, self._pick(obs, r, free_run, admissible))

    def _window(self, obs: LocalObservation, to_goal: float) -> tuple[np.ndarray, np.ndarray]:
        """The sampled (v, omega) pairs of the dynamic window, flattened: what the robot can
        reach within one tick, inside its limits and slow enough to stop on the goal."""
        p, lim = self.params, self.limits
        accel_step = lim.max_accel * self.dt
        v_lo, v_hi = _reachable(obs.velocity.v, lim.min_speed, lim.max_speed, accel_step)
        short = max(0.0, to_goal - _STOP_SHORT * p.goal_tolerance)
        v_top = math.sqrt(2.0 * lim.max_accel * short)
        v_hi = min(v_hi, max(v_lo, v_top))
        v_lo = max(v_lo, min(v_hi, -v_top))
        w_lo, w_hi = _reachable(
            obs.velocity.omega, -lim.max_yaw_rate, lim.max_yaw_rate, lim.max_yaw_accel * self.dt
        )
        vs, ws = _samples(v_lo, v_hi, p.v_samples), _samples(w_lo, w_hi, p.omega_samples)
        return np.repeat(vs, len(ws)), np.tile(ws, len(vs))

    def _roll_out(self, obs: LocalObservation, v: np.ndarray, omega: np.ndarray) -> _Rollout:
        """Roll every sample out along its exact arc."""
        p, lim = self.params, self.limits
        speed = np.abs(v)
        moving = speed > _STILL
        # Each sample is followed for its horizon, or further when that covers less than the
        # clearance range or the braking distance, so slow samples see as far as fast ones.
        reach = np.maximum(
            np.maximum(speed * p.horizon, p.clearance_range), v * v / (2.0 * lim.max_accel)
        )
        span = np.where(moving, reach / np.where(moving, speed, 1.0), p.horizon)
        times = span[:, None] * self._fractions[None, :]
        # One more pose per sample, after ``horizon`` seconds, for the heading term.
        at_horizon = np.full(len(v), p.horizon)
        x, y, yaw = rollout(obs.pose, v, omega, np.column_stack([times, at_horizon]))
        return _Rollout(
            v, omega, speed, moving, reach, times,
            x[:, :-1], y[:, :-1], x[:, -1], y[:, -1], yaw[:, -1],
        )  # fmt: skip

    def _free_run(self, obs: LocalObservation, r: _Rollout) -> tuple[np.ndarray, float]:
        """How far (m) each sample runs along its curve before it comes within the margin of
        an obstacle (inf when it never does), and the clearance of the robot now."""
        p = self.params
        pose = obs.pose
        threshold = p.radius + p.safety_margin
        reach = float(r.reach[r.moving].max(initial=0.0)) + threshold
        rel, chords = sensed_surface(obs, reach, p.max_chord)
        free_run = np.full(len(r.v), np.inf)
        if not len(rel):
            return free_run, math.inf
        # The robot's own position first, then every rollout pose.
        poses = np.hstack(
            [np.zeros((2, 1)), np.vstack([(r.x - pose.x).ravel(), (r.y - pose.y).ravel()])]
        )
        least = surface_distance(rel, chords, poses, threshold)
        now, least = float(least[0]), least[1:].reshape(r.x.shape)
        # Found inside the margin (sensing is coarse): allow moves that come no closer
        # than now, and never within part of the margin; moves away always pass.
        threshold = min(threshold, max(p.radius + _MIN_MARGIN_SHARE * p.safety_margin, now))
        hit = (least < threshold) & r.moving[:, None]
        rows = np.flatnonzero(hit.any(axis=1))
        if len(rows):
            # Free run: arc length to where the clearance first drops below the threshold,
            # interpolated between the last clear pose and the first colliding one.
            k = np.argmax(hit[rows], axis=1)
            before = np.maximum(k - 1, 0)
            d_in = least[rows, k]
            d_out = np.where(k > 0, least[rows, before], now)
            t_out = np.where(k > 0, r.times[rows, before], 0.0)
            t_in = r.times[rows, k]
            frac = np.clip((d_out - threshold) / np.maximum(d_out - d_in, 1e-12), 0.0, 1.0)
            free_run[rows] = r.speed[rows] * (t_out + frac * (t_in - t_out))
        return free_run, now

    def _pick(
        self, obs: LocalObservation, r: _Rollout, free_run: np.ndarray, admissible: np.ndarray
    ) -> int:
        """The index of the best-scoring sample among the admissible ones."""
        p, lim = self.params, self.limits
        # Turning on the spot is kept for when no moving sample is admissible.
        pool = admissible & r.moving if (admissible & r.moving).any() else admissible
        bearing = wrap_angles(
            np.arctan2(obs.target[1] - r.y_end, obs.target[0] - r.x_end) - r.yaw_end
        )
        heading = 1.0 - np.abs(bearing) / math.pi
        clearance = np.minimum(free_run, p.clearance_range) / p.clearance_range
        speed_term = (r.v - lim.min_speed) / (lim.max_speed - lim.min_speed)
        score = (
            p.heading_weight * _normalised(heading, pool)
            + p.clearance_weight * _normalised(clearance, pool)
            + p.velocity_weight * _normalised(speed_term, pool)
        )
        return int(np.argmax(np.where(pool, score, -np.inf)))


def _check_observation(obs: LocalObservation) -> None:
    """Reject an observation with NaN or infinite numbers, naming the field."""
    pose, vel = obs.pose, obs.velocity
    fields = {
        "pose": (pose.x, pose.y, pose.yaw),
        "velocity": (vel.v, vel.omega),
        "target": tuple(obs.target),
        "goal": tuple(obs.goal),
    }
    for name, values in fields.items():
        if len(values) < 2 or not all(math.isfinite(float(value)) for value in values):
            raise ValueError(f"observation {name} must be finite numbers, got {values!r}")
    if not np.all(np.isfinite(np.asarray(obs.points, dtype=float))):
        raise ValueError("observation points must be finite")


def _normalised(term: np.ndarray, pool: np.ndarray) -> np.ndarray:
    """``term`` divided by its mean over the pool, so the weights compare relative spreads."""
    total = float(term[pool].sum())
    if total <= 1e-12:
        return np.zeros_like(term)
    return term * (np.count_nonzero(pool) / total)
