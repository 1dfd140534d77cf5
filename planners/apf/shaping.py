"""The field as the APF planner drives by: capped attraction, repulsion faded near the goal,
a contact bumper and sliding along obstacles; and braking to the free space ahead."""

from __future__ import annotations

import math

import numpy as np

from planners.apf.params import ApfParams
from planners.apf.scan_geometry import EPS, free_along, norm
from planners.fields import attractive_force, repulsive_force, repulsive_potential
from planners.local_types import STOP, Command, LocalObservation
from robots.kinematics import UnicycleLimits, heading_command, limit_command

#: Braking looks this far (m) ahead for obstacles: beyond the stopping distance from top
#: speed toward still obstacles (0.72 m for the diffbot, 1.9 m for the tugger), so points
#: farther away need not be looked at.
BRAKE_LOOKAHEAD = 3.0


def pull_point(p: ApfParams, x: np.ndarray, target: np.ndarray) -> np.ndarray:
    """The target as the attraction sees it: at most ``attraction_range`` away."""
    d = target - x
    n = norm(d)
    reach = p.attraction_range
    return target if n <= reach else x + d * (reach / n)


def fade(p: ApfParams, x: np.ndarray, goal: np.ndarray) -> float:
    """Repulsion fades within ``goal_fade`` of the goal, so a goal beside a wall or a
    shelf stays reachable (goals non-reachable with obstacles nearby)."""
    return min(1.0, norm(goal - x) / p.goal_fade)


def shaped_force(
    p: ApfParams, x: np.ndarray, target: np.ndarray, nearest: np.ndarray, goal: np.ndarray
) -> np.ndarray:
    """Capped attraction toward ``target`` plus the repulsion, faded near the goal."""
    fp = p.field_params
    pull = attractive_force(x, pull_point(p, x, target), fp)
    if len(nearest) == 0:
        return pull
    f = pull + fade(p, x, goal) * repulsive_force(x, nearest, fp)
    return slide(p, x, f + bumper(p, x, nearest), nearest)


def bumper(p: ApfParams, x: np.ndarray, nearest: np.ndarray) -> np.ndarray:
    """A spring push off any obstacle closer than ``bumper`` (m, surface to footprint):
    eq. (15)'s force vanishes at contact, so without it a robot pressed sideways onto
    a wall stays there."""
    d = np.hypot(nearest[:, 0] - x[0], nearest[:, 1] - x[1])
    gap = d - p.field_params.radius
    near = (gap < p.bumper) & (d > EPS)
    if not near.any():
        return np.zeros(2)
    depth = (p.bumper - gap[near]) / p.bumper
    away = (x - nearest[near]) / d[near, None]
    return p.bumper_gain * p.field_params.k_att * (depth[:, None] * away).sum(axis=0)


def slide(p: ApfParams, x: np.ndarray, f: np.ndarray, nearest: np.ndarray) -> np.ndarray:
    """Within ``slide_distance`` of the nearest obstacle, drop the part of the force that
    points into it, so the robot slides along it instead of pressing on (eq. 15's
    repulsion is weakest at contact). A head-on approach leaves a near-zero force."""
    gap = p.slide_distance + p.field_params.radius
    d = np.hypot(nearest[:, 0] - x[0], nearest[:, 1] - x[1])
    k = int(np.argmin(d))
    if d[k] >= gap or d[k] < EPS:
        return f
    n = (x - nearest[k]) / d[k]
    inward = float(f @ n)
    if inward < 0:
        f = f - inward * n
    return f


def energy(p: ApfParams, q: np.ndarray, goal: np.ndarray, nearest: np.ndarray) -> float:
    """The potential behind :func:`shaped_force`: quadratic, then conic, attraction plus the
    faded repulsion (the fade makes the force only nearly its gradient)."""
    fp = p.field_params
    d = norm(goal - q)
    reach = p.attraction_range
    att = 0.5 * fp.k_att * d * d if d <= reach else fp.k_att * reach * (d - 0.5 * reach)
    return att + fade(p, q, goal) * repulsive_potential(q, nearest, fp)


def stop_command(obs: LocalObservation, limits: UnicycleLimits, dt: float) -> Command:
    """Brake toward standstill as fast as the limits allow."""
    return limit_command(STOP, obs.velocity, limits, dt)


def braked_command(
    p: ApfParams, obs: LocalObservation, f: np.ndarray, limits: UnicycleLimits, dt: float
) -> Command:
    """Head along the force ``f`` (not near zero); never faster than the robot can stop in
    the free space ahead (eq. 15's repulsion fades near contact, so the field alone cannot
    brake)."""
    n = norm(f)
    direction = f / n
    scale = min(1.0, n / max(p.field_params.k_att, EPS))
    heading = math.atan2(direction[1], direction[0])
    x = np.array([obs.pose.x, obs.pose.y])
    body = p.field_params.radius + p.brake_margin
    ahead = min(
        free_along(x, obs.pose.yaw, BRAKE_LOOKAHEAD, obs.points, body),
        free_along(x, heading, BRAKE_LOOKAHEAD, obs.points, body),
    )
    room = max(ahead - p.stop_margin, 0.0)
    a, u = limits.max_accel, p.approach_speed
    # Stop within ``room`` while the obstacle closes in at u: v^2/2a + u v / a = room.
    v_safe = math.sqrt(u * u + 2.0 * a * room) - u
    scale = min(scale, v_safe / limits.max_speed)
    return heading_command(obs.pose, obs.velocity, heading, scale, limits, dt)
