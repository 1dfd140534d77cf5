"""The virtual target point of Fig. 6: where it goes beside a trap, and how it then moves
along the blocking obstacle's boundary until the way to the goal is free."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from planners.apf.params import ApfParams
from planners.apf.scan_geometry import CLEAR_MARGIN, EPS, free_along, norm, room_within
from planners.local_types import LocalObservation

#: Each time the same trap catches the robot again its virtual target tilts back toward the
#: trap's mouth by this much (22.5 degrees) ...
VT_TILT = math.pi / 8
#: ... up to this many times (45 degrees in all: further back would aim into the pocket) ...
VT_MAX_TILTS = 2
#: ... and moves out one more ``vt_radius + vt_offset`` step, up to this many steps.
VT_MAX_STEPS = 3
#: A side with room for at least this share of a step is taken; otherwise the roomier one.
VT_MIN_ROOM = 0.5
#: A virtual target is at least this many release distances away, so it is not released
#: the moment it is set.
VT_MIN_RELEASES = 2
#: While following a boundary, an obstacle nearer than ``follow_clearance`` plus this (m)
#: is the one followed; with none that near the robot is rounding a corner.
FOLLOW_SENSE = 0.6
#: Round a corner the followed direction turns 60 degrees toward the obstacle's side.
FOLLOW_CORNER_TURN = math.pi / 3
#: The followed direction keeps this share of itself each tick ...
FOLLOW_KEEP = 0.7
#: ... and takes this share of the new one: smooth, yet it turns a corner in a few ticks.
FOLLOW_TAKE = 0.3
#: Leaving a boundary needs the way toward the goal free for this far (m), or to the goal.
LEAVE_REACH = 1.0


@dataclass
class Trap:
    """A remembered local minimum, how often it caught the robot, and the side and
    distance its virtual targets use (0 until the first one is placed)."""

    position: np.ndarray
    visits: int = 1
    side: float = 0.0
    reach: float = 0.0
    first_vt_visit: int = 0


def virtual_target(
    p: ApfParams, obs: LocalObservation, x: np.ndarray, goal: np.ndarray, trap: Trap
) -> np.ndarray:
    """The virtual target X_f of Fig. 6, across the goal direction from the trap.

    R_c is read from the scan: how far the obstacle blocking the way to the goal reaches
    to each side of the robot. X_f goes R_c + robot radius + phi out on the side where
    it ends sooner (the shorter way round), unless a wall or the map's bounds are closer
    there. Each time the same trap catches the robot again X_f moves out a further
    step and tilts back by 22.5 degrees (up to 45), so pockets are left by their mouth.
    """
    radius = p.field_params.radius
    g = goal - trap.position
    base = math.atan2(g[1], g[0])
    step = p.vt_radius + p.vt_offset
    if trap.side == 0.0:
        trap.side, trap.reach = shorter_side(p, obs, x, base)
        trap.first_vt_visit = trap.visits
    turn = trap.side
    rounds = trap.visits - trap.first_vt_visit
    tilt = min(rounds, VT_MAX_TILTS) * VT_TILT
    want = trap.reach + step * min(rounds, VT_MAX_STEPS)
    best = (-1.0, 0.0)
    for sign in (turn, -turn):
        ang = base + sign * (math.pi / 2 + tilt)
        room = room_within(trap.position, ang, want, obs.bounds, radius)
        if room >= VT_MIN_ROOM * step:
            trap.side = sign
            best = (room, ang)
            break
        if room > best[0]:
            best = (room, ang)
    reach, ang = max(best[0], VT_MIN_RELEASES * p.release_distance), best[1]
    return trap.position + reach * np.array([math.cos(ang), math.sin(ang)])


def shorter_side(
    p: ApfParams, obs: LocalObservation, x: np.ndarray, base: float
) -> tuple[float, float]:
    """(side sign, distance) for the virtual target: +1 is left of the goal direction."""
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
    free_left = free_along(x, base + math.pi / 2, reach_left + radius, obs.points, radius)
    free_right = free_along(x, base - math.pi / 2, reach_right + radius, obs.points, radius)
    options = []
    for sign, reach, free in ((1.0, reach_left, free_left), (-1.0, reach_right, free_right)):
        room = room_within(x, base + sign * math.pi / 2, reach, obs.bounds, radius)
        open_way = free >= reach and room >= reach - EPS
        options.append((not open_way, reach, sign))
    _, reach, sign = min(options)
    return sign, max(reach, p.release_distance * VT_MIN_RELEASES)


@dataclass
class BoundaryFollower:
    """The moving virtual target's state: the side the obstacle is kept on (0 when not
    following), the direction followed, and how near the goal the robot must get to leave."""

    side: float = 0.0
    direction: np.ndarray = field(default_factory=lambda: np.zeros(2))
    leave_gap: float = 0.0
    contact: np.ndarray | None = None

    def start(
        self, p: ApfParams, x: np.ndarray, vt: np.ndarray, goal: np.ndarray, trap: Trap
    ) -> None:
        """Follow from x toward the first virtual target vt, on the trap's side."""
        # The virtual target is on the trap's side of the goal direction, so the blocking
        # obstacle is on the other side of the way to it.
        self.side = -trap.side
        self.contact = None
        self.direction = (vt - x) / max(norm(vt - x), EPS)
        self.leave_gap = norm(goal - trap.position) - p.leave_margin

    def turn(self) -> None:
        """Follow the same boundary the other way round."""
        self.side = -self.side
        self.direction = -self.direction

    def target(self, p: ApfParams, obs: LocalObservation, x: np.ndarray) -> np.ndarray:
        """The moving virtual target: ahead along the followed boundary with the obstacle on
        the chosen side, steering to ``follow_clearance`` off it; round a corner (the
        boundary no longer near) it turns toward that side."""
        side = self.side
        radius = p.field_params.radius
        k = self._contact(p, obs, x)
        d = norm(x - obs.points[k]) if k >= 0 else math.inf
        if d - radius < p.follow_clearance + FOLLOW_SENSE:
            n = (x - obs.points[k]) / max(d, EPS)
            # The obstacle on the left of the tangent for side +1, on the right for -1.
            t = np.array([-side * n[1], side * n[0]])
            correction = (p.follow_clearance - (d - radius)) * n
            direction = t + correction
        else:
            a = side * FOLLOW_CORNER_TURN
            c, s_ = math.cos(a), math.sin(a)
            f = self.direction
            direction = np.array([c * f[0] - s_ * f[1], s_ * f[0] + c * f[1]])
        direction = direction / max(norm(direction), EPS)
        self.direction = FOLLOW_KEEP * self.direction + FOLLOW_TAKE * direction
        self.direction /= max(norm(self.direction), EPS)
        return x + p.follow_lookahead * direction

    def _contact(self, p: ApfParams, obs: LocalObservation, x: np.ndarray) -> int:
        """Index of the followed boundary's point nearest the robot (-1 when none): the
        nearest point within a robot's width of the last contact, so the robot keeps to one
        boundary (a wall across a corridor is another); without one, the nearest point on
        the followed side of the heading."""
        if len(obs.points) == 0:
            return -1
        rel = obs.points - x
        dist = np.hypot(rel[:, 0], rel[:, 1])
        if self.contact is not None:
            c = self.contact
            near = np.hypot(obs.points[:, 0] - c[0], obs.points[:, 1] - c[1])
            linked = near < 2.0 * p.field_params.radius
            if linked.any():
                k = int(np.argmin(np.where(linked, dist, math.inf)))
                self.contact = obs.points[k].copy()
                return k
        cross = self.direction[0] * rel[:, 1] - self.direction[1] * rel[:, 0]
        on_side = self.side * cross >= 0.0
        if not on_side.any():
            return -1
        k = int(np.argmin(np.where(on_side, dist, math.inf)))
        self.contact = obs.points[k].copy()
        return k

    def may_leave(
        self, p: ApfParams, obs: LocalObservation, x: np.ndarray, goal: np.ndarray
    ) -> bool:
        """Boundary following ends nearer the goal than the trap, with the way to it free."""
        gap = norm(goal - x)
        if gap >= self.leave_gap:
            return False
        heading = math.atan2(goal[1] - x[1], goal[0] - x[0])
        need = min(gap, LEAVE_REACH)
        free = free_along(x, heading, need, obs.points, p.field_params.radius + CLEAR_MARGIN)
        return free >= need - EPS
