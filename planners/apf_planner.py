"""The improved potential-field local planner of the paper, as a small state machine.

Modes: ``APF`` follows the resultant force toward the target. When the robot is in a local
minimum (near-zero force, or no progress toward the goal over a window, away from the
goal) it tries, if enabled, simulated annealing: a Metropolis search from the trapped point
for a nearby point out of the basin, which becomes a temporary target (``ESCAPE``). If
annealing is off or fails, a virtual target point beside the robot (``VIRTUAL``) leads it
out: on the freer side, ``R_c + phi`` away, across the goal direction (Fig. 6); when the robot
is caught again near a known minimum the next virtual target turns further round.
Then back to ``APF``. Every transition is a :class:`LocalEvent`.

The same class is every APF variant of the registry: classic or improved repulsion, with or
without annealing and the virtual target.
"""

from __future__ import annotations

import dataclasses
import enum
import math
from collections import deque
from dataclasses import dataclass, field

import numba
import numpy as np

from planners.annealing import AdaptiveCooling, AnnealParams, anneal
from planners.fields import (
    FieldParams,
    attractive_force,
    nearest_per_obstacle,
    repulsive_force,
    repulsive_potential,
)
from planners.local_types import STOP, Command, LocalEvent, LocalObservation
from robots.kinematics import UnicycleLimits, heading_command, limit_command

#: Repulsion as tuned on the paper's 10 m maps: eq. (15) with sigma = 1 m (the paper's
#: unit scale) repels from a metre away and closes one-metre aisles, so Aisle's default is a
#: short-range field (sigma 0.25 m, range 0.6 m, k_rep 0.5) and the sliding and braking below
#: keep the robot off obstacles. The paper's scale stays available as parameters.
DEFAULT_K_REP = 0.5
DEFAULT_SIGMA = 0.25
DEFAULT_INFLUENCE = 0.6
#: Annealing as tuned on the traps: 0.6 m candidate steps, two per temperature, adaptive
#: cooling from T0 = 2 (escapes the single-obstacle trap in about 5 iterations).
DEFAULT_ANNEAL = AnnealParams(step=0.6, moves_per_temperature=2, schedule=AdaptiveCooling(t0=2.0))


class Mode(enum.Enum):
    """What the planner is doing."""

    APF = "apf"
    ESCAPE = "escape"
    VIRTUAL = "virtual"
    DONE = "done"
    GAVE_UP = "gave_up"


@dataclass(frozen=True)
class ApfParams:
    """Parameters of the potential-field planner and its escape strategies."""

    field_params: FieldParams = field(
        default_factory=lambda: FieldParams(
            k_rep=DEFAULT_K_REP,
            influence=DEFAULT_INFLUENCE,
            sigma=DEFAULT_SIGMA,
            repulsion="improved",
        )
    )
    annealing: bool = True
    virtual_target: bool = True
    anneal: AnnealParams = field(default_factory=lambda: DEFAULT_ANNEAL)
    goal_tolerance: float = 0.2
    #: The attraction grows like k_att * d only up to this distance (m) and stays at that
    #: strength beyond (conic): eq. (8)'s unbounded pull would overwhelm any bounded
    #: repulsion, and eq. (15)'s repulsion is bounded by about 0.43 * k_rep / sigma.
    attraction_range: float = 1.0
    #: Within this distance (m) of the goal the repulsion fades linearly to zero.
    goal_fade: float = 1.0
    #: A resultant force below this (N per unit gain) counts as a minimum.
    min_force: float = 0.05
    #: No progress of ``progress_min`` metres toward the goal over ``progress_window`` s.
    progress_window: float = 3.0
    progress_min: float = 0.25
    #: Minima closer than this to the goal are not minima (the goal is the minimum).
    minimum_clearance: float = 0.5
    #: Virtual target: distance R_c + phi from the robot.
    vt_radius: float = 1.0
    vt_offset: float = 0.5
    #: The virtual target moves with the robot along the blocking obstacle's boundary
    #: (``follow_lookahead`` m ahead, ``follow_clearance`` m off it) until the robot is
    #: ``leave_margin`` m nearer the goal than the trap with a free way to it, for at most
    #: ``follow_time`` s; off, it stays a fixed point beside the trap.
    follow_boundary: bool = True
    follow_lookahead: float = 0.8
    follow_clearance: float = 0.3
    leave_margin: float = 0.3
    follow_time: float = 40.0
    #: A temporary target is released within this distance, or after ``hold_time`` s.
    release_distance: float = 0.3
    hold_time: float = 6.0
    #: Closer than this (m, surface to footprint) a spring pushes the robot off, with a
    #: full-depth strength of ``bumper_gain`` times the attraction gain.
    bumper: float = 0.1
    bumper_gain: float = 2.0
    #: Closer than this (m, surface to footprint) the force may not point into an obstacle.
    slide_distance: float = 0.4
    #: Between neighbouring scan points of one obstacle the surface is filled in every
    #: this many metres, so a corner between two beams still brakes and repels.
    surface_spacing: float = 0.05
    #: Braking may treat the robot as this much (m) wider than it is (scan points are
    #: sparse, and a box corner between two beams is nearer than the filled-in surface).
    brake_margin: float = 0.0
    #: The robot keeps this much free space (m) ahead when it brakes.
    stop_margin: float = 0.15
    #: Braking allows for obstacles coming toward the robot at up to this speed (m/s):
    #: 0 treats everything sensed as still (the paper's maps); a fleet among people and
    #: other robots needs their speed, or two that meet head-on brake too late.
    approach_speed: float = 0.0
    #: Minima within this distance of an earlier one count as the same trap.
    trap_radius: float = 1.0
    max_escapes: int = 12
    #: Escape test of annealing: far enough from the minimum, and the field there leads on.
    escape_distance: float = 0.6
    #: ... and following the field from there (a walk of up to ``descent_steps`` steps of
    #: ``descent_step`` m) ends in another basin nearer the goal.
    descent_steps: int = 80
    descent_step: float = 0.1
    #: After an escape the robot heads this far (m) down the field's walk from the escape
    #: point before the plain field takes over again.
    escape_lead: float = 1.5

    def __post_init__(self) -> None:
        positive = (
            "goal_tolerance",
            "attraction_range",
            "min_force",
            "progress_window",
            "progress_min",
            "vt_radius",
            "release_distance",
            "hold_time",
            "trap_radius",
            "escape_distance",
            "descent_step",
            "goal_fade",
            "slide_distance",
            "escape_lead",
            "bumper",
            "bumper_gain",
            "follow_lookahead",
            "follow_clearance",
            "leave_margin",
            "follow_time",
        )
        for name in positive:
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise ValueError(f"ApfParams.{name} must be a positive number, got {value!r}")
        if self.vt_offset < 0 or not math.isfinite(self.vt_offset):
            raise ValueError(f"ApfParams.vt_offset must be >= 0, got {self.vt_offset!r}")
        if self.approach_speed < 0 or not math.isfinite(self.approach_speed):
            raise ValueError(
                f"ApfParams.approach_speed must be >= 0, got {self.approach_speed!r}"
            )
        if self.brake_margin < 0 or not math.isfinite(self.brake_margin):
            raise ValueError(f"ApfParams.brake_margin must be >= 0, got {self.brake_margin!r}")
        for name in ("max_escapes", "descent_steps"):
            if getattr(self, name) < 1:
                raise ValueError(f"ApfParams.{name} must be >= 1, got {getattr(self, name)!r}")


@dataclass
class _Trap:
    """A remembered local minimum, how often it caught the robot, and the side and
    distance its virtual targets use (0 until the first one is placed)."""

    position: np.ndarray
    visits: int = 1
    side: float = 0.0
    reach: float = 0.0
    first_vt_visit: int = 0


@dataclass
class ApfPlanner:
    """The APF local planner: ``reset`` once per goal, ``step`` once per control tick."""

    params: ApfParams
    limits: UnicycleLimits
    dt: float
    rng: np.random.Generator
    mode: Mode = Mode.APF
    #: The resultant force of the last tick (for logs and plots).
    force: np.ndarray = field(default_factory=lambda: np.zeros(2))
    annealing_iterations: int = 0
    escapes: int = 0
    _temp_target: np.ndarray | None = None
    _temp_since: float = 0.0
    _temp_distance: float = 0.0
    _history: deque[tuple[float, float, float, float]] = field(default_factory=deque)
    _traps: list[_Trap] = field(default_factory=list)
    _turn_sign: float = 1.0
    _follow_side: float = 0.0
    _follow_dir: np.ndarray = field(default_factory=lambda: np.zeros(2))
    _leave_gap: float = 0.0

    def reset(self, path: np.ndarray | None = None) -> None:
        """Forget the previous goal's state (a new goal or a new global path)."""
        self.mode = Mode.APF
        self.annealing_iterations = 0
        self.escapes = 0
        self._temp_target = None
        self._history.clear()
        self._traps.clear()
        self._turn_sign = 1.0
        self._follow_side = 0.0

    # ----------------------------------------------------------------- one control tick
    def step(self, obs: LocalObservation) -> tuple[Command, list[LocalEvent]]:
        """One command toward the target, and the events of this tick."""
        x = np.array([obs.pose.x, obs.pose.y])
        goal = np.asarray(obs.goal, dtype=float)
        events: list[LocalEvent] = []
        here = (float(x[0]), float(x[1]))
        if self.mode in (Mode.DONE, Mode.GAVE_UP):
            return self._stop(obs), events
        to_goal = float(np.linalg.norm(goal - x))
        if to_goal <= self.params.goal_tolerance:
            self.mode = Mode.DONE
            events.append(LocalEvent("goal_reached", obs.time, here))
            return self._stop(obs), events
        obs = _densified(obs, self.params.surface_spacing)
        nearest = nearest_per_obstacle(x, obs.points, obs.clusters)
        target = np.asarray(obs.target, dtype=float)
        if self.mode is Mode.VIRTUAL and self._follow_side:
            self._temp_target = self._follow_target(obs, x)
        if self._temp_target is not None:
            released = self._release(x, obs.time) or self._may_leave(obs, x, goal)
            if released:
                if self.mode is Mode.VIRTUAL:
                    events.append(LocalEvent("virtual_target_released", obs.time, here))
                self._temp_target = None
                self._follow_side = 0.0
                self.mode = Mode.APF
                self._history.clear()
            else:
                target = self._temp_target
        f = self._force(x, target, nearest, goal)
        on_path = tuple(obs.target) != tuple(obs.goal)
        if self.mode is Mode.APF and self._is_minimum(obs.time, x, goal, f, to_goal, on_path):
            events.append(LocalEvent("local_minimum", obs.time, here, {"force": _norm(f)}))
            cmd = self._escape(obs, x, goal, nearest, events)
            return cmd, events
        return self._drive(obs, f), events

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
        self._history.append((t, to_goal, float(x[0]), float(x[1])))
        while self._history and self._history[0][0] < t - p.progress_window:
            self._history.popleft()
        if to_goal < p.minimum_clearance:
            return False
        if _norm(f) < p.min_force * max(p.field_params.k_att, 1e-9):
            return True
        t0, d0, x0, y0 = self._history[0]
        progress = math.hypot(x[0] - x0, x[1] - y0) if on_path else d0 - to_goal
        return t - t0 >= p.progress_window - 1e-9 and progress < p.progress_min

    # ----------------------------------------------------------------- escapes
    def _escape(
        self,
        obs: LocalObservation,
        x: np.ndarray,
        goal: np.ndarray,
        nearest: np.ndarray,
        events: list[LocalEvent],
    ) -> Command:
        p = self.params
        here = (float(x[0]), float(x[1]))
        trap = self._remember(x)
        self.escapes += 1
        self._history.clear()
        if self.escapes > p.max_escapes:
            self.mode = Mode.GAVE_UP
            events.append(LocalEvent("gave_up", obs.time, here, {"escapes": self.escapes - 1.0}))
            return self._stop(obs)
        if p.annealing and trap.visits == 1:
            events.append(LocalEvent("annealing_started", obs.time, here))
            result = self._anneal(obs, x, goal)
            self.annealing_iterations += result.iterations
            if result.escaped:
                events.append(
                    LocalEvent(
                        "annealing_escaped",
                        obs.time,
                        here,
                        {
                            "iterations": float(result.iterations),
                            "x": float(result.position[0]),
                            "y": float(result.position[1]),
                        },
                    )
                )
                lead = self._lead(result.position, goal, obs.points, obs.clusters)
                self._set_target(lead, Mode.ESCAPE, obs.time, x)
                return self._drive(obs, self._force(x, lead, nearest, goal))
            events.append(
                LocalEvent(
                    "annealing_failed", obs.time, here, {"iterations": float(result.iterations)}
                )
            )
        if p.virtual_target:
            vt = self._virtual_target(obs, x, goal, trap)
            events.append(
                LocalEvent(
                    "virtual_target_set", obs.time, here, {"x": float(vt[0]), "y": float(vt[1])}
                )
            )
            self._set_target(vt, Mode.VIRTUAL, obs.time, x)
            if p.follow_boundary:
                self._follow_side = trap.side
                self._follow_dir = (vt - x) / max(_norm(vt - x), 1e-9)
                self._leave_gap = _norm(goal - trap.position) - p.leave_margin
                self._temp_distance = p.follow_time * 0.5 * self.limits.max_speed
            return self._drive(obs, self._force(x, vt, nearest, goal))
        if not p.annealing:
            # Plain APF has no way out: it stays trapped and says so once.
            self.mode = Mode.GAVE_UP
            events.append(LocalEvent("gave_up", obs.time, here, {"escapes": 0.0}))
            return self._stop(obs)
        return self._drive(obs, self._force(x, goal, nearest, goal))

    def _pull(self, x: np.ndarray, target: np.ndarray) -> np.ndarray:
        """The target as the attraction sees it: at most ``attraction_range`` away."""
        d = target - x
        n = _norm(d)
        reach = self.params.attraction_range
        return target if n <= reach else x + d * (reach / n)

    def _fade(self, x: np.ndarray, goal: np.ndarray) -> float:
        """Repulsion fades within ``goal_fade`` of the goal, so a goal beside a wall or a
        shelf stays reachable (goals non-reachable with obstacles nearby)."""
        return min(1.0, _norm(goal - x) / self.params.goal_fade)

    def _force(
        self, x: np.ndarray, target: np.ndarray, nearest: np.ndarray, goal: np.ndarray
    ) -> np.ndarray:
        """Capped attraction toward ``target`` plus the repulsion, faded near the goal."""
        fp = self.params.field_params
        pull = attractive_force(x, self._pull(x, target), fp)
        if len(nearest) == 0:
            return pull
        f = pull + self._fade(x, goal) * repulsive_force(x, nearest, fp)
        return self._slide(x, f + self._bumper(x, nearest), nearest)

    def _bumper(self, x: np.ndarray, nearest: np.ndarray) -> np.ndarray:
        """A spring push off any obstacle closer than ``bumper`` (m, surface to footprint):
        eq. (15)'s force vanishes at contact, so without it a robot pressed sideways onto
        a wall stays there."""
        p = self.params
        d = np.hypot(nearest[:, 0] - x[0], nearest[:, 1] - x[1])
        gap = d - p.field_params.radius
        near = (gap < p.bumper) & (d > 1e-9)
        if not near.any():
            return np.zeros(2)
        depth = (p.bumper - gap[near]) / p.bumper
        away = (x - nearest[near]) / d[near, None]
        return p.bumper_gain * p.field_params.k_att * (depth[:, None] * away).sum(axis=0)

    def _slide(self, x: np.ndarray, f: np.ndarray, nearest: np.ndarray) -> np.ndarray:
        """Within ``slide_distance`` of the nearest obstacle, drop the part of the force that
        points into it, so the robot slides along it instead of pressing on (eq. 15's
        repulsion is weakest at contact). A head-on approach leaves a near-zero force."""
        gap = self.params.slide_distance + self.params.field_params.radius
        d = np.hypot(nearest[:, 0] - x[0], nearest[:, 1] - x[1])
        k = int(np.argmin(d))
        if d[k] >= gap or d[k] < 1e-9:
            return f
        n = (x - nearest[k]) / d[k]
        inward = float(f @ n)
        if inward < 0:
            f = f - inward * n
        return f

    def _energy(self, q: np.ndarray, goal: np.ndarray, nearest: np.ndarray) -> float:
        """The potential behind :meth:`_force`: quadratic, then conic, attraction plus the
        faded repulsion (the fade makes the force only nearly its gradient)."""
        fp = self.params.field_params
        d = _norm(goal - q)
        reach = self.params.attraction_range
        att = 0.5 * fp.k_att * d * d if d <= reach else fp.k_att * reach * (d - 0.5 * reach)
        return att + self._fade(q, goal) * repulsive_potential(q, nearest, fp)

    def _anneal(self, obs: LocalObservation, x: np.ndarray, goal: np.ndarray):
        """Metropolis search for a point whose descent ends somewhere other than the basin
        the robot is caught in (and nearer the goal), or at the goal."""
        p = self.params
        points, clusters = obs.points, obs.clusters
        bottom, _ = self._settle(x, goal, points, clusters)
        bottom_gap = _norm(goal - bottom)

        def energy(q: np.ndarray) -> float:
            near = nearest_per_obstacle(q, points, clusters)
            if _norm(q - x) > 1e-9 and not _clear(q, near, p.field_params.radius):
                return math.inf
            return self._energy(q, goal, near)

        def escaped(q: np.ndarray) -> bool:
            if _norm(q - x) < p.escape_distance:
                return False
            end, arrived = self._settle(q, goal, points, clusters)
            if arrived:
                return True
            return _norm(end - bottom) > p.trap_radius and _norm(goal - end) < bottom_gap - 0.1

        return anneal(energy, x.copy(), self.rng, p.anneal, escaped)

    def _lead(
        self, q: np.ndarray, goal: np.ndarray, points: np.ndarray, clusters: np.ndarray
    ) -> np.ndarray:
        """Where the robot heads after an escape: ``escape_lead`` metres down the field's
        walk from the escape point q, so it passes the obstacle rather than stopping at q."""
        p = self.params
        steps = max(1, round(p.escape_lead / p.descent_step))
        end, _ = self._settle(q, goal, points, clusters, max_steps=steps)
        return end

    def _settle(
        self,
        q: np.ndarray,
        goal: np.ndarray,
        points: np.ndarray,
        clusters: np.ndarray,
        max_steps: int | None = None,
    ) -> tuple[np.ndarray, bool]:
        """Follow the field from q in ``descent_step`` steps until it stalls; return where it
        ends and whether it reached the goal. Blocked steps end the walk."""
        p = self.params
        y = q.copy()
        trail = deque(maxlen=10)
        for _ in range(p.descent_steps if max_steps is None else max_steps):
            near = nearest_per_obstacle(y, points, clusters)
            f = self._force(y, goal, near, goal)
            n = _norm(f)
            if n < 1e-9:
                break
            nxt = y + (p.descent_step / n) * f
            if not _clear(nxt, nearest_per_obstacle(nxt, points, clusters), p.field_params.radius):
                break
            y = nxt
            if _norm(goal - y) <= p.goal_tolerance:
                return y, True
            trail.append(y)
            if len(trail) == trail.maxlen and _norm(trail[-1] - trail[0]) < 2 * p.descent_step:
                break
        return y, False

    def _virtual_target(
        self, obs: LocalObservation, x: np.ndarray, goal: np.ndarray, trap: _Trap
    ) -> np.ndarray:
        """The virtual target X_f of Fig. 6, across the goal direction from the trap.

        R_c is read from the scan: how far the obstacle blocking the way to the goal reaches
        to each side of the robot. X_f goes R_c + robot radius + phi out on the side where
        it ends sooner (the shorter way round), unless a wall or the map's bounds are closer
        there. Each time the same trap catches the robot again X_f moves out a further
        step and tilts back by 22.5 degrees (up to 45), so pockets are left by their mouth.
        """
        p = self.params
        radius = p.field_params.radius
        g = goal - trap.position
        base = math.atan2(g[1], g[0])
        step = p.vt_radius + p.vt_offset
        if trap.side == 0.0:
            trap.side, trap.reach = self._shorter_side(obs, x, base)
            trap.first_vt_visit = trap.visits
        self._turn_sign = trap.side
        rounds = trap.visits - trap.first_vt_visit
        tilt = min(rounds, 2) * math.pi / 8
        want = trap.reach + step * min(rounds, 3)
        best = (-1.0, 0.0)
        for sign in (self._turn_sign, -self._turn_sign):
            ang = base + sign * (math.pi / 2 + tilt)
            room = _room_within(trap.position, ang, want, obs.bounds, radius)
            if room >= 0.5 * step:
                trap.side = sign
                best = (room, ang)
                break
            if room > best[0]:
                best = (room, ang)
        reach, ang = max(best[0], 2 * p.release_distance), best[1]
        return trap.position + reach * np.array([math.cos(ang), math.sin(ang)])

    def _shorter_side(
        self, obs: LocalObservation, x: np.ndarray, base: float
    ) -> tuple[float, float]:
        """(side sign, distance) for the virtual target: +1 is left of the goal direction."""
        p = self.params
        radius = p.field_params.radius
        step = p.vt_radius + p.vt_offset
        left_u = np.array([math.cos(base + math.pi / 2), math.sin(base + math.pi / 2)])
        ahead_u = np.array([math.cos(base), math.sin(base)])
        if len(obs.points) == 0:
            return 1.0, step
        rel = obs.points - x
        along = rel @ ahead_u
        side = rel @ left_u
        # The blocking obstacle: the cluster of the nearest point ahead within +-45 degrees.
        ahead = (along > 0) & (np.abs(side) <= along)
        if not ahead.any():
            return 1.0, step
        idx = np.flatnonzero(ahead)[np.argmin(np.hypot(rel[ahead, 0], rel[ahead, 1]))]
        mine = obs.clusters == obs.clusters[idx]
        reach_left = max(float(side[mine].max()), 0.0) + radius + p.vt_offset
        reach_right = max(float(-side[mine].min()), 0.0) + radius + p.vt_offset
        free_left = _free_along(x, base + math.pi / 2, reach_left + radius, obs.points, radius)
        free_right = _free_along(x, base - math.pi / 2, reach_right + radius, obs.points, radius)
        options = []
        for sign, reach, free in ((1.0, reach_left, free_left), (-1.0, reach_right, free_right)):
            room = _room_within(x, base + sign * math.pi / 2, reach, obs.bounds, radius)
            open_way = free >= reach and room >= reach - 1e-9
            options.append((not open_way, reach, sign))
        _, reach, sign = min(options)
        return sign, max(reach, p.release_distance * 2)

    def _follow_target(self, obs: LocalObservation, x: np.ndarray) -> np.ndarray:
        """The moving virtual target: ahead along the nearest obstacle's boundary with the
        obstacle on the chosen side, steering to ``follow_clearance`` off it; round a
        corner (no obstacle near) it turns toward that side."""
        p = self.params
        side = self._follow_side
        radius = p.field_params.radius
        if len(obs.points):
            rel = x - obs.points
            d = np.hypot(rel[:, 0], rel[:, 1])
            k = int(np.argmin(d))
        if len(obs.points) and d[k] - radius < p.follow_clearance + 0.6:
            n = rel[k] / max(d[k], 1e-9)
            # Obstacle on the right when going left round it (side +1), and vice versa.
            t = np.array([-side * n[1], side * n[0]])
            if float(t @ self._follow_dir) < -0.5:
                t = -t
            correction = (p.follow_clearance - (d[k] - radius)) * n
            direction = t + correction
        else:
            a = -side * math.pi / 3
            c, s_ = math.cos(a), math.sin(a)
            f = self._follow_dir
            direction = np.array([c * f[0] - s_ * f[1], s_ * f[0] + c * f[1]])
        direction = direction / max(_norm(direction), 1e-9)
        self._follow_dir = 0.7 * self._follow_dir + 0.3 * direction
        self._follow_dir /= max(_norm(self._follow_dir), 1e-9)
        return x + p.follow_lookahead * direction

    def _may_leave(self, obs: LocalObservation, x: np.ndarray, goal: np.ndarray) -> bool:
        """Boundary following ends nearer the goal than the trap, with the way to it free."""
        if not (self.mode is Mode.VIRTUAL and self._follow_side):
            return False
        gap = _norm(goal - x)
        if gap >= self._leave_gap:
            return False
        heading = math.atan2(goal[1] - x[1], goal[0] - x[0])
        need = min(gap, 1.0)
        free = _free_along(x, heading, need, obs.points, self.params.field_params.radius + 0.05)
        return free >= need - 1e-9

    def _remember(self, x: np.ndarray) -> _Trap:
        for trap in self._traps:
            if np.linalg.norm(trap.position - x) < self.params.trap_radius:
                trap.visits += 1
                return trap
        trap = _Trap(x.copy())
        self._traps.append(trap)
        return trap

    def _set_target(self, target: np.ndarray, mode: Mode, t: float, x: np.ndarray) -> None:
        self._temp_target = np.asarray(target, dtype=float)
        self._temp_distance = _norm(self._temp_target - x)
        self._temp_since = t
        self.mode = mode

    def _release(self, x: np.ndarray, t: float) -> bool:
        """A temporary target is done when reached, or after its hold time (longer for far
        targets: ``hold_time`` plus the time to drive there at half the top speed)."""
        assert self._temp_target is not None
        gap = _norm(self._temp_target - x)
        hold = self.params.hold_time + self._temp_distance / (0.5 * self.limits.max_speed)
        return gap <= self.params.release_distance or t - self._temp_since >= hold

    # ----------------------------------------------------------------- motion
    def _stop(self, obs: LocalObservation) -> Command:
        """Brake toward standstill as fast as the limits allow."""
        self.force = np.zeros(2)
        return limit_command(STOP, obs.velocity, self.limits, self.dt)

    def _drive(self, obs: LocalObservation, f: np.ndarray) -> Command:
        """Head along the force; never faster than the robot can stop in the free space
        ahead (eq. 15's repulsion fades near contact, so the field alone cannot brake)."""
        self.force = f
        n = _norm(f)
        if n < 1e-9:
            return self._stop(obs)
        direction = f / n
        scale = min(1.0, n / max(self.params.field_params.k_att, 1e-9))
        heading = math.atan2(direction[1], direction[0])
        x = np.array([obs.pose.x, obs.pose.y])
        body = self.params.field_params.radius + self.params.brake_margin
        ahead = min(
            _free_along(x, obs.pose.yaw, 3.0, obs.points, body),
            _free_along(x, heading, 3.0, obs.points, body),
        )
        room = max(ahead - self.params.stop_margin, 0.0)
        a, u = self.limits.max_accel, self.params.approach_speed
        # Stop within ``room`` while the obstacle closes in at u: v^2/2a + u v / a = room.
        v_safe = math.sqrt(u * u + 2.0 * a * room) - u
        scale = min(scale, v_safe / self.limits.max_speed)
        return heading_command(obs.pose, obs.velocity, heading, scale, self.limits, self.dt)


def _norm(v: np.ndarray) -> float:
    return math.hypot(float(v[0]), float(v[1]))


def _clear(q: np.ndarray, nearest: np.ndarray, radius: float) -> bool:
    """True when q is at least a robot radius (plus 5 cm) from every sensed obstacle."""
    if len(nearest) == 0:
        return True
    d = np.hypot(nearest[:, 0] - q[0], nearest[:, 1] - q[1])
    return bool(d.min() > radius + 0.05)


def _densified(obs: LocalObservation, spacing: float) -> LocalObservation:
    """The observation with points filled in along each obstacle's sensed surface
    (points in scan order; neighbours with the same label, wrapping round, are joined)."""
    if len(obs.points) < 2:
        return obs
    pts, labels = _densify_kernel(
        np.ascontiguousarray(obs.points, dtype=np.float64),
        np.ascontiguousarray(obs.clusters, dtype=np.int64),
        spacing,
    )
    return dataclasses.replace(obs, points=pts, clusters=labels)


@numba.njit(cache=True)
def _densify_kernel(points, labels, spacing):
    n = points.shape[0]
    total = n
    for i in range(n):
        j = (i + 1) % n
        if labels[i] == labels[j] and (j != 0 or n > 2):
            d = math.hypot(points[j, 0] - points[i, 0], points[j, 1] - points[i, 1])
            total += max(math.ceil(d / spacing) - 1, 0)
    out = np.empty((total, 2), np.float64)
    out_labels = np.empty(total, np.int64)
    k = 0
    for i in range(n):
        out[k, 0] = points[i, 0]
        out[k, 1] = points[i, 1]
        out_labels[k] = labels[i]
        k += 1
        j = (i + 1) % n
        if labels[i] == labels[j] and (j != 0 or n > 2):
            d = math.hypot(points[j, 0] - points[i, 0], points[j, 1] - points[i, 1])
            m = max(math.ceil(d / spacing) - 1, 0)
            for q in range(1, m + 1):
                t = q / (m + 1)
                out[k, 0] = points[i, 0] + t * (points[j, 0] - points[i, 0])
                out[k, 1] = points[i, 1] + t * (points[j, 1] - points[i, 1])
                out_labels[k] = labels[i]
                k += 1
    return out, out_labels


def _room_within(
    x: np.ndarray,
    angle: float,
    reach: float,
    bounds: tuple[float, float, float, float] | None,
    radius: float,
) -> float:
    """How far (up to ``reach``) from x along ``angle`` a robot of ``radius`` stays inside
    ``bounds`` (x0, y0, x1, y1); ``reach`` when there are none."""
    if bounds is None:
        return reach
    x0, y0, x1, y1 = bounds[0] + radius, bounds[1] + radius, bounds[2] - radius, bounds[3] - radius
    u = (math.cos(angle), math.sin(angle))
    room = reach
    for pos, lo, hi, du in ((x[0], x0, x1, u[0]), (x[1], y0, y1, u[1])):
        if du > 1e-12:
            room = min(room, (hi - pos) / du)
        elif du < -1e-12:
            room = min(room, (lo - pos) / du)
    return max(room, 0.0)


def _free_along(
    x: np.ndarray, angle: float, reach: float, points: np.ndarray, radius: float
) -> float:
    """How far (up to ``reach``) a disc of ``radius`` can move from x along ``angle``
    before it touches a sensed point (moving along a wall it is closer than ``radius``
    to is not blocked)."""
    if len(points) == 0:
        return reach
    return float(
        _free_along_kernel(
            float(x[0]),
            float(x[1]),
            math.cos(angle),
            math.sin(angle),
            reach,
            np.ascontiguousarray(points, dtype=np.float64),
            radius,
        )
    )


@numba.njit(cache=True)
def _free_along_kernel(x, y, ux, uy, reach, points, radius):
    first = reach
    r2 = radius * radius
    for i in range(points.shape[0]):
        rx = points[i, 0] - x
        ry = points[i, 1] - y
        along = rx * ux + ry * uy
        if along <= 0.0:
            continue
        across = rx * uy - ry * ux
        a2 = across * across
        if a2 >= r2:
            continue
        d = along - math.sqrt(r2 - a2)
        if d < first:
            first = d
    return max(0.0, first)
