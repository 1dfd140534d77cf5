"""The improved potential-field local planner of the paper, as a small state machine.

Modes: ``APF`` follows the resultant force toward the target. When the robot is in a local
minimum (near-zero force, or no progress toward the goal over a window, away from the
goal) it tries, if enabled, simulated annealing: a Metropolis search from the trapped point
for a nearby point out of the basin, which becomes a temporary target (``ESCAPE``). If
annealing is off or fails, a virtual target point beside the robot (``VIRTUAL``) leads it
out: on the freer side, ``R_c + phi`` away, across the goal direction (Fig. 6); when the robot
is caught again near a known minimum the next virtual target turns further round. The
virtual target then moves along the blocking obstacle's boundary (Aisle's addition); a
robot that stalls along it turns round and follows the boundary the other way.
Then back to ``APF``. Every transition is a :class:`LocalEvent`.

The same class is every APF variant of the registry: classic or improved repulsion, with or
without annealing and the virtual target.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from enum import StrEnum

import numpy as np

from planners.apf.escape import anneal_escape, lead
from planners.apf.params import ApfParams
from planners.apf.plain_step import (
    DRIVE,
    GOAL,
    PlainStepState,
    plain_step_kernel,
    watch_params,
)
from planners.apf.scan_geometry import EPS, densified, norm
from planners.apf.shaping import braked_command, shaped_force, stop_command
from planners.apf.tick_kernel import PARAM_NAMES, apf_tick_kernel
from planners.apf.virtual_target import BoundaryFollower, Trap, virtual_target
from planners.fields import nearest_per_obstacle
from planners.local_types import Command, LocalEvent, LocalObservation
from planners.outcomes import EventKind
from planners.time_window import TimeWindow
from robots.kinematics import UnicycleLimits

#: A temporary target is timed as if driven at this share of the top speed: the robot
#: slows round obstacles, so the full speed would release targets before they are reached.
HOLD_SPEED_SHARE = 0.5


class Mode(StrEnum):
    """What the planner is doing; the value is what the episode log shows."""

    APF = "apf"
    ESCAPE = "escape"
    VIRTUAL = "virtual"
    DONE = "done"
    GAVE_UP = "gave_up"


@dataclass(eq=False, slots=True)
class _Tick:
    """One control tick as the machine's steps share it: the observation (its surface
    filled in), the robot's position and goal, the obstacles' nearest points, the events."""

    obs: LocalObservation
    x: np.ndarray
    goal: np.ndarray
    nearest: np.ndarray
    events: list[LocalEvent]

    def emit(self, kind: EventKind, detail: dict[str, float] | None = None) -> None:
        """Log an event of this tick at the robot's position."""
        here = (float(self.x[0]), float(self.x[1]))
        self.events.append(LocalEvent(kind, self.obs.time, here, detail or {}))


@dataclass
class ApfPlanner:
    """The APF local planner: ``reset`` once per goal, ``step`` once per control tick."""

    params: ApfParams
    limits: UnicycleLimits
    dt: float
    rng: np.random.Generator
    #: Annealing iterations and annealing escapes toward the current goal.
    annealing_iterations: int = field(default=0, init=False)
    escapes: int = field(default=0, init=False)
    _mode: Mode = field(default=Mode.APF, init=False)
    #: The last resultant force, updated in place (the compiled step writes it).
    _last_force: np.ndarray = field(default_factory=lambda: np.zeros(2), init=False)
    _temp_target: np.ndarray | None = field(default=None, init=False)
    _temp_since: float = field(default=0.0, init=False)
    _temp_distance: float = field(default=0.0, init=False)
    #: (t, distance to the goal, x, y) over the last ``progress_window``.
    _history: TimeWindow = field(default_factory=TimeWindow, init=False)
    _traps: list[Trap] = field(default_factory=list, init=False)
    _follower: BoundaryFollower = field(default_factory=BoundaryFollower, init=False)
    _follow_trap: Trap | None = field(default=None, init=False)
    #: The parameters and limits as the compiled tick reads them (see :meth:`_plain_step`).
    _tick_params: np.ndarray = field(init=False, repr=False)
    _limits: np.ndarray = field(init=False, repr=False)
    _watch: np.ndarray = field(init=False, repr=False)
    #: The plain step's arrays, for a caller that runs it inside a larger compiled step.
    compiled: PlainStepState = field(init=False, repr=False)

    def __post_init__(self) -> None:
        """Lay the parameters out for the compiled tick."""
        self._tick_params = tick_params(self.params)
        self._watch = watch_params(self.params)
        lim = self.limits
        self._limits = np.array(
            [lim.min_speed, lim.max_speed, lim.max_accel, lim.max_yaw_rate, lim.max_yaw_accel],
            dtype=np.float64,
        )
        self.compiled = PlainStepState(
            self._tick_params, self._limits, float(self.dt), self._watch, self._history,
            self._last_force,
        )  # fmt: skip

    @property
    def mode(self) -> Mode:
        """What the planner is doing now (a ``str``: the mode's log value)."""
        return self._mode

    @property
    def plain(self) -> bool:
        """True in ``APF`` mode with no temporary target: the next step is the compiled one."""
        return self._mode is Mode.APF and self._temp_target is None

    @property
    def force(self) -> tuple[float, float]:
        """The resultant force of the last tick (for logs and plots); zero when stopping."""
        return (float(self._last_force[0]), float(self._last_force[1]))

    def reset(self, path: np.ndarray | None = None) -> None:
        """Forget the previous goal's state (a new goal or a new global path)."""
        self._mode = Mode.APF
        self.annealing_iterations = 0
        self.escapes = 0
        self._temp_target = None
        self._history.clear()
        self._traps.clear()
        self._follower.side = 0.0
        self._follow_trap = None

    # ----------------------------------------------------------------- one control tick
    def step(self, obs: LocalObservation) -> tuple[Command, list[LocalEvent]]:
        """One command toward the target, and the events of this tick."""
        events: list[LocalEvent] = []
        if self._mode in (Mode.DONE, Mode.GAVE_UP):
            return self._stop(obs), events
        if self.plain:
            return self._plain_step(obs, events), events
        x = np.array([obs.pose.x, obs.pose.y])
        goal = np.asarray(obs.goal, dtype=float)
        to_goal = float(np.linalg.norm(goal - x))
        if to_goal <= self.params.goal_tolerance:
            self._mode = Mode.DONE
            events.append(LocalEvent(EventKind.GOAL_REACHED, obs.time, (float(x[0]), float(x[1]))))
            return self._stop(obs), events
        obs = densified(obs, self.params.surface_spacing, self.params.surface_join)
        nearest = nearest_per_obstacle(x, obs.points, obs.clusters)
        tick = _Tick(obs, x, goal, nearest, events)
        f = shaped_force(self.params, x, self._target(tick), nearest, goal)
        on_path = tuple(obs.target) != tuple(obs.goal)
        if self._mode is Mode.APF and self._is_minimum(obs.time, x, goal, f, to_goal, on_path):
            tick.emit(EventKind.LOCAL_MINIMUM, {"force": norm(f)})
            return self._escape(tick), events
        if self._mode is Mode.VIRTUAL and self._follower.side and self._stalled(obs.time, x):
            tick.emit(EventKind.LOCAL_MINIMUM, {"force": norm(f), "stalled": 1.0})
            return self._turn_round(tick), events
        return self._drive(obs, f), events

    def _plain_step(self, obs: LocalObservation, events: list[LocalEvent]) -> Command:
        """:meth:`step` in ``APF`` mode with no temporary target: the field, the braked
        command and the minimum watch in one compiled call; only a minimum goes on to the
        escapes."""
        if self._history.full:
            self._history.grow()
        h = self._history
        code, v, omega = plain_step_kernel(
            obs.time, obs.pose.x, obs.pose.y, obs.pose.yaw, obs.velocity.v, obs.velocity.omega,
            float(obs.target[0]), float(obs.target[1]), float(obs.goal[0]), float(obs.goal[1]),
            _points(obs.points), _labels(obs.clusters), self._tick_params, self._limits,
            self.dt, self._watch, h.rows, h.meta, self._last_force,
        )  # fmt: skip
        if code == DRIVE:
            return Command(v, omega)
        return self.after_plain(obs, code, events)

    def after_plain(self, obs: LocalObservation, code: int, events: list[LocalEvent]) -> Command:
        """The rest of a plain step whose compiled call said :data:`GOAL` (done) or
        ``MINIMUM`` (the tick recorded; the escapes, from the tick's field, take over)."""
        x = np.array([obs.pose.x, obs.pose.y])
        if code == GOAL:
            self._mode = Mode.DONE
            events.append(LocalEvent(EventKind.GOAL_REACHED, obs.time, (float(x[0]), float(x[1]))))
            return self._stop(obs)
        goal = np.asarray(obs.goal, dtype=float)
        out = apf_tick_kernel(
            obs.pose.x, obs.pose.y, obs.pose.yaw, obs.velocity.v, obs.velocity.omega,
            float(obs.target[0]), float(obs.target[1]), float(goal[0]), float(goal[1]),
            _points(obs.points), _labels(obs.clusters), self._tick_params, self._limits,
            self.dt,
        )  # fmt: skip
        _, fx, fy, _, _, _, points, clusters, nearest = out
        f = np.array((fx, fy))
        if len(obs.points) >= 2:
            obs = dataclasses.replace(obs, points=points, clusters=clusters)
        tick = _Tick(obs, x, goal, nearest, events)
        tick.emit(EventKind.LOCAL_MINIMUM, {"force": norm(f)})
        return self._escape(tick)

    def _target(self, tick: _Tick) -> np.ndarray:
        """Where to head this tick: the temporary target while it holds, else the
        observation's target; a released target sends the planner back to ``APF``."""
        obs, x = tick.obs, tick.x
        following = self._mode is Mode.VIRTUAL and bool(self._follower.side)
        if following:
            self._temp_target = self._follower.target(self.params, obs, x)
        if self._temp_target is None:
            return np.asarray(obs.target, dtype=float)
        released = self._release(x, obs.time) or (
            following and self._follower.may_leave(self.params, obs, x, tick.goal)
        )
        if not released:
            return self._temp_target
        if self._mode is Mode.VIRTUAL:
            tick.emit(EventKind.VIRTUAL_TARGET_RELEASED)
        self._temp_target = None
        self._follower.side = 0.0
        self._mode = Mode.APF
        self._history.clear()
        return np.asarray(obs.target, dtype=float)

    # ----------------------------------------------------------------- detection
    def _is_minimum(
        self,
        t: float,
        x: np.ndarray,
        goal: np.ndarray,
        f: np.ndarray,
        to_goal: float,
        on_path: bool,
    ) -> bool:
        """Near-zero resultant force, or no progress over ``progress_window``: toward the
        goal when heading for it, or in distance driven when following a global path
        (whose detours may lead away from the goal). Never within ``minimum_clearance``."""
        p = self.params
        self._record(t, x, to_goal)
        if to_goal < p.minimum_clearance:
            return False
        if norm(f) < p.min_force * max(p.field_params.k_att, EPS):
            return True
        t0, d0, x0, y0 = self._history.first()
        progress = math.hypot(x[0] - x0, x[1] - y0) if on_path else d0 - to_goal
        return t - t0 >= p.progress_window - EPS and progress < p.progress_min

    def _record(self, t: float, x: np.ndarray, to_goal: float) -> None:
        """Add this tick to the progress history and drop what is older than the window."""
        self._history.append(t, to_goal, float(x[0]), float(x[1]), self.params.progress_window)

    def _stalled(self, t: float, x: np.ndarray) -> bool:
        """Following a boundary, the robot moved less than ``progress_min`` over the last
        ``progress_window``: the way along the boundary is closed (a gap it does not fit)."""
        p = self.params
        self._record(t, x, 0.0)
        t0, _, x0, y0 = self._history.first()
        moved = math.hypot(x[0] - x0, x[1] - y0)
        return t - t0 >= p.progress_window - EPS and moved < p.progress_min

    # ----------------------------------------------------------------- escapes
    def _turn_round(self, tick: _Tick) -> Command:
        """Stalled along a boundary: follow it the other way, and place later virtual
        targets of this trap on that side (a Bug-style reversal; counts as an escape)."""
        self.escapes += 1
        self._history.clear()
        if self.escapes > self.params.max_escapes:
            self._mode = Mode.GAVE_UP
            tick.emit(EventKind.GAVE_UP, {"escapes": self.escapes - 1.0})
            return self._stop(tick.obs)
        if self._follow_trap is not None:
            self._follow_trap.side = -self._follow_trap.side
        self._follower.turn()
        self._temp_since = tick.obs.time
        vt = self._follower.target(self.params, tick.obs, tick.x)
        self._temp_target = vt
        tick.emit(EventKind.VIRTUAL_TARGET_SET, {"x": float(vt[0]), "y": float(vt[1])})
        return self._drive_to(tick, vt)

    def _escape(self, tick: _Tick) -> Command:
        """Leave a minimum: annealing on a trap's first visit, else (or when it fails) a
        virtual target; give up after ``max_escapes``, or at once for plain APF."""
        p = self.params
        obs, x = tick.obs, tick.x
        trap = self._remember(x)
        self.escapes += 1
        self._history.clear()
        if self.escapes > p.max_escapes:
            self._mode = Mode.GAVE_UP
            tick.emit(EventKind.GAVE_UP, {"escapes": self.escapes - 1.0})
            return self._stop(obs)
        if p.annealing and trap.visits == 1:
            lead_point = self._try_annealing(tick)
            if lead_point is not None:
                self._set_target(lead_point, Mode.ESCAPE, obs.time, x)
                return self._drive_to(tick, lead_point)
        if p.virtual_target:
            return self._drive_to(tick, self._place_virtual_target(tick, trap))
        if not p.annealing:
            # Plain APF has no way out: it stays trapped and says so once.
            self._mode = Mode.GAVE_UP
            tick.emit(EventKind.GAVE_UP, {"escapes": 0.0})
            return self._stop(obs)
        return self._drive_to(tick, tick.goal)

    def _try_annealing(self, tick: _Tick) -> np.ndarray | None:
        """Run the annealing search; the point to head for when it escaped, else None."""
        tick.emit(EventKind.ANNEALING_STARTED)
        result = anneal_escape(self.params, tick.obs, tick.x, tick.goal, self.rng)
        self.annealing_iterations += result.iterations
        iterations = float(result.iterations)
        if not result.escaped:
            tick.emit(EventKind.ANNEALING_FAILED, {"iterations": iterations})
            return None
        q = result.position
        tick.emit(
            EventKind.ANNEALING_ESCAPED,
            {"iterations": iterations, "x": float(q[0]), "y": float(q[1])},
        )
        return lead(self.params, q, tick.goal, tick.obs.points, tick.obs.clusters)

    def _place_virtual_target(self, tick: _Tick, trap: Trap) -> np.ndarray:
        """Set a virtual target beside the trap (and start following the boundary)."""
        p = self.params
        x = tick.x
        vt = virtual_target(p, tick.obs, x, tick.goal, trap)
        tick.emit(EventKind.VIRTUAL_TARGET_SET, {"x": float(vt[0]), "y": float(vt[1])})
        self._set_target(vt, Mode.VIRTUAL, tick.obs.time, x)
        if p.follow_boundary:
            self._follow_trap = trap
            self._follower.start(p, x, vt, tick.goal, trap)
            self._temp_distance = p.follow_time * HOLD_SPEED_SHARE * self.limits.max_speed
        return vt

    def _remember(self, x: np.ndarray) -> Trap:
        """The known trap within ``trap_radius`` of x (one more visit), or a new one."""
        for trap in self._traps:
            if np.linalg.norm(trap.position - x) < self.params.trap_radius:
                trap.visits += 1
                return trap
        trap = Trap(x.copy())
        self._traps.append(trap)
        return trap

    def _set_target(self, target: np.ndarray, mode: Mode, t: float, x: np.ndarray) -> None:
        """Head for a temporary target from time t on, in ``mode``."""
        self._temp_target = np.asarray(target, dtype=float)
        self._temp_distance = norm(self._temp_target - x)
        self._temp_since = t
        self._mode = mode

    def _release(self, x: np.ndarray, t: float) -> bool:
        """A temporary target is done when reached, or after its hold time (longer for far
        targets: ``hold_time`` plus the time to drive there at half the top speed)."""
        assert self._temp_target is not None
        gap = norm(self._temp_target - x)
        speed = HOLD_SPEED_SHARE * self.limits.max_speed
        hold = self.params.hold_time + self._temp_distance / speed
        return gap <= self.params.release_distance or t - self._temp_since >= hold

    # ----------------------------------------------------------------- motion
    def _stop(self, obs: LocalObservation) -> Command:
        """Brake toward standstill as fast as the limits allow (no force)."""
        self._last_force[:] = 0.0
        return stop_command(obs, self.limits, self.dt)

    def _drive_to(self, tick: _Tick, target: np.ndarray) -> Command:
        """Drive along the shaped force toward ``target`` this tick."""
        f = shaped_force(self.params, tick.x, target, tick.nearest, tick.goal)
        return self._drive(tick.obs, f)

    def _drive(self, obs: LocalObservation, f: np.ndarray) -> Command:
        """Head along the force, braked to the free space ahead; stop when it is zero."""
        if norm(f) < EPS:
            return self._stop(obs)
        self._last_force[:] = f
        return braked_command(self.params, obs, f, self.limits, self.dt)


def tick_params(p: ApfParams) -> np.ndarray:
    """The values :func:`planners.apf.tick_kernel.apf_tick_kernel` reads, in
    :data:`~planners.apf.tick_kernel.PARAM_NAMES` order."""
    fp = p.field_params
    values = {**{f.name: getattr(fp, f.name) for f in dataclasses.fields(fp)},
              **{f.name: getattr(p, f.name) for f in dataclasses.fields(p)}}  # fmt: skip
    values["improved"] = 1.0 if fp.repulsion == "improved" else 0.0
    return np.array([float(values[name]) for name in PARAM_NAMES], dtype=np.float64)


def _points(points: np.ndarray) -> np.ndarray:
    """Sensed points as the compiled tick takes them: C-contiguous float64 (N, 2)."""
    return np.ascontiguousarray(points, dtype=np.float64).reshape(-1, 2)


def _labels(clusters: np.ndarray) -> np.ndarray:
    """Cluster labels as the compiled tick takes them: C-contiguous int64."""
    return np.ascontiguousarray(clusters, dtype=np.int64)
