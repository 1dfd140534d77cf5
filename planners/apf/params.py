"""Every tuning value of the APF planner, in one place: the defaults and :class:`ApfParams`.

The registry builds each APF variant from these defaults and repeats none of them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from planners.annealing import AdaptiveCooling, AnnealParams
from planners.fields import FieldParams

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

#: Fields that must be positive finite numbers.
_POSITIVE = (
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
    "surface_join",
    "bumper",
    "bumper_gain",
    "follow_lookahead",
    "follow_clearance",
    "leave_margin",
    "follow_time",
)


def _positive(value: object) -> bool:
    """A finite number above zero."""
    return isinstance(value, (int, float)) and math.isfinite(value) and value > 0


def _non_negative(value: float) -> bool:
    """A finite number, zero or above."""
    return value >= 0 and math.isfinite(value)


def _count(value: int) -> bool:
    """Not below one."""
    return not value < 1


#: Each rule: the fields it holds for, the test, and what the error says they must be.
_RULES = (
    (_POSITIVE, _positive, "a positive number"),
    (("vt_offset", "approach_speed", "brake_margin"), _non_negative, ">= 0"),
    (("max_escapes", "descent_steps"), _count, ">= 1"),
)


def default_field_params() -> FieldParams:
    """The APF planner's field: the improved repulsion at Aisle's short range (above)."""
    return FieldParams(
        k_rep=DEFAULT_K_REP,
        influence=DEFAULT_INFLUENCE,
        sigma=DEFAULT_SIGMA,
        repulsion="improved",
    )


@dataclass(frozen=True)
class ApfParams:
    """Parameters of the potential-field planner and its escape strategies."""

    #: Gains and ranges of the field (see :func:`default_field_params`).
    field_params: FieldParams = field(default_factory=default_field_params)
    #: Try simulated annealing at a new minimum (the paper's first escape).
    annealing: bool = True
    #: Place a virtual target point when annealing is off or fails (the paper's second).
    virtual_target: bool = True
    #: Step, budget and cooling of the annealing search (see :data:`DEFAULT_ANNEAL`).
    anneal: AnnealParams = field(default_factory=lambda: DEFAULT_ANNEAL)
    #: The goal is reached within this distance (m): the same 0.2 m as DWA's, so the
    #: planners are compared on one arrival test.
    goal_tolerance: float = 0.2
    #: The attraction grows like k_att * d only up to this distance (m) and stays at that
    #: strength beyond (conic): eq. (8)'s unbounded pull would overwhelm any bounded
    #: repulsion, and eq. (15)'s repulsion is bounded by about 0.43 * k_rep / sigma.
    attraction_range: float = 1.0
    #: Within this distance (m) of the goal the repulsion fades linearly to zero, so a goal
    #: beside a shelf stays reachable; a metre is about the field's range plus the radius.
    goal_fade: float = 1.0
    #: A resultant force below this (N per unit gain) counts as a minimum: 5 % of the full
    #: pull, well below what a robot still making its way round an obstacle feels.
    min_force: float = 0.05
    #: No progress of ``progress_min`` metres toward the goal over ``progress_window`` s is
    #: a minimum too: a robot circling in a basin never sees a zero force. A robot at 1 m/s
    #: covers metres in three seconds, so a quarter metre is standing still; a shorter
    #: window would take a slow turn round a corner for a trap.
    progress_window: float = 3.0
    progress_min: float = 0.25
    #: Minima closer than this to the goal are not minima (the goal is the minimum).
    minimum_clearance: float = 0.5
    #: Virtual target: distance R_c + phi from the robot (Fig. 6), R_c read from the scan
    #: (this is the step each later visit adds) and phi the margin beyond the obstacle.
    vt_radius: float = 1.0
    vt_offset: float = 0.5
    #: The virtual target moves with the robot along the blocking obstacle's boundary
    #: (``follow_lookahead`` m ahead, ``follow_clearance`` m off it) until the robot is
    #: ``leave_margin`` m nearer the goal than the trap with a free way to it, for at most
    #: ``follow_time`` s; off, it stays a fixed point beside the trap (which sent robots
    #: back into concave corners). The boundary is kept on the side away from the virtual
    #: target and is one boundary: the point followed is the nearest within a robot's width
    #: of the last one, so a wall across a corridor is never taken for it (taking the
    #: nearest obstacle instead looped robots round pockets). A robot that moves less than
    #: ``progress_min`` over ``progress_window`` while following (a gap it does not fit)
    #: turns round and follows the boundary the other way, as Bug-style followers do.
    follow_boundary: bool = True
    follow_lookahead: float = 0.8
    follow_clearance: float = 0.3
    leave_margin: float = 0.3
    follow_time: float = 40.0
    #: A temporary target is released within this distance (m), or after ``hold_time`` s
    #: plus the time to drive to it: long enough to pass an obstacle, short enough that a
    #: target that cannot be reached does not hold the robot.
    release_distance: float = 0.3
    hold_time: float = 6.0
    #: Closer than this (m, surface to footprint) a spring pushes the robot off, with a
    #: full-depth strength of ``bumper_gain`` times the attraction gain (so it beats the pull).
    bumper: float = 0.1
    bumper_gain: float = 2.0
    #: Closer than this (m, surface to footprint) the force may not point into an obstacle.
    slide_distance: float = 0.4
    #: Between neighbouring scan points of one obstacle the surface is filled in every
    #: this many metres, so a corner between two beams still brakes and repels.
    surface_spacing: float = 0.05
    #: ... but only between neighbours less than this (m) apart: the lidar's clusters join
    #: hits under 0.5 m apart, so a longer step between two scan neighbours of one label
    #: is where an obstacle seen from inside (a U round the robot) wraps round its open
    #: side, and filling it in would close the way out.
    surface_join: float = 0.5
    #: Braking may treat the robot as this much (m) wider than it is (scan points are
    #: sparse, and a box corner between two beams is nearer than the filled-in surface).
    brake_margin: float = 0.0
    #: The robot keeps this much free space (m) ahead when it brakes.
    stop_margin: float = 0.15
    #: Braking allows for obstacles coming toward the robot at up to this speed (m/s):
    #: 0 treats everything sensed as still (the paper's maps); a fleet among people and
    #: other robots needs their speed, or two that meet head-on brake too late.
    approach_speed: float = 0.0
    #: Minima within this distance (m) of an earlier one count as the same trap.
    trap_radius: float = 1.0
    #: After this many escapes toward one goal the planner gives up (and the runner may
    #: replan): a bound on how long one goal can hold a robot among traps.
    max_escapes: int = 12
    #: Escape test of annealing: far enough (m) from the minimum, and the field there leads
    #: on; the annealing step (0.6 m) reaches that in one move.
    escape_distance: float = 0.6
    #: ... and following the field from there (a walk of up to ``descent_steps`` steps of
    #: ``descent_step`` m, 8 m in all: across a paper map's obstacles) ends in another
    #: basin nearer the goal.
    descent_steps: int = 80
    descent_step: float = 0.1
    #: After an escape the robot heads this far (m) down the field's walk from the escape
    #: point before the plain field takes over again, so it passes the obstacle rather than
    #: stopping beside it.
    escape_lead: float = 1.5

    def __post_init__(self) -> None:
        """Reject values that make no sense, naming the field."""
        for names, ok, must in _RULES:
            for name in names:
                value = getattr(self, name)
                if not ok(value):
                    raise ValueError(f"ApfParams.{name} must be {must}, got {value!r}")
