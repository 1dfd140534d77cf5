"""The compiled safety check against the plain numpy check it replaced, on random scenes:
the same command, intervention and free distance, bit for bit."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from planners.local_types import Command
from planners.outcomes import EventKind
from planners.safety import STILL, SafetyLayer, SafetyMap, Verdict, bisectors
from planners.safety_kernel import free_distance_kernel
from robots.kinematics import UnicycleLimits, limit_command
from worlds.scenario import Pose2D

DT = 0.05
LIMITS = UnicycleLimits(1.2, 1.0, 2.0, 4.0)


def _reference(
    layer: SafetyLayer, pose: Pose2D, velocity: Command, cmd: Command, points: np.ndarray,
    discs: np.ndarray, planes: np.ndarray, segments: np.ndarray,
) -> Verdict:  # fmt: skip
    """The numpy safety check: filter what is in reach, walk the arc, slow or brake."""
    lim, dt, step, margin, radius = layer.limits, layer.dt, 0.05, 0.03, layer.radius
    reached = limit_command(cmd, velocity, lim, dt)
    if reached.v <= STILL:
        return Verdict(cmd)
    reach = layer.stopping_distance(reached.v) + step
    reach_all = reach + radius + margin
    close = np.hypot(points[:, 0] - pose.x, points[:, 1] - pose.y) <= reach_all
    parts = [np.column_stack([points[close], np.zeros(int(close.sum()))])]
    close = np.hypot(discs[:, 0] - pose.x, discs[:, 1] - pose.y) <= reach_all + discs[:, 2]
    parts.append(discs[close])
    found = np.vstack(parts)
    lo = np.minimum(segments[:, :2], segments[:, 2:])
    hi = np.maximum(segments[:, :2], segments[:, 2:])
    keep = (
        (lo[:, 0] <= pose.x + reach_all) & (hi[:, 0] >= pose.x - reach_all)
        & (lo[:, 1] <= pose.y + reach_all) & (hi[:, 1] >= pose.y - reach_all)
    )  # fmt: skip
    segs = np.ascontiguousarray(segments[keep])
    gaps = ((planes[:, :2] - np.array([pose.x, pose.y])) * planes[:, 2:]).sum(axis=1)
    near_planes = np.ascontiguousarray(planes[gaps <= reach_all])

    def free(c: Command) -> float:
        if len(found) == 0 and len(segs) == 0 and len(near_planes) == 0:
            return math.inf
        return free_distance_kernel(pose.x, pose.y, pose.yaw, c.omega / c.v, step, reach,
                                    radius, margin, found, segs, near_planes)  # fmt: skip

    room = free(reached)
    if layer.stopping_distance(reached.v) <= room:
        return Verdict(cmd)
    a = lim.max_accel
    safe = a * (math.sqrt(dt * dt + 2.0 * room / a) - dt) if room > 0 else 0.0
    braking = max(lim.min_speed, velocity.v - a * dt)
    if safe >= max(braking, STILL):
        slowed = Command(safe, cmd.omega)
        driven = limit_command(slowed, velocity, lim, dt)
        if layer.stopping_distance(driven.v) <= free(driven):
            return Verdict(slowed, EventKind.SAFETY_SLOW, room, reached.v)
    if velocity.v <= STILL or braking <= STILL:
        stop = Command(0.0, 0.0)
    else:
        stop = Command(0.0, velocity.omega * braking / velocity.v)
    return Verdict(stop, EventKind.SAFETY_STOP, room, reached.v)


def _scene(rng: np.random.Generator, count: int) -> tuple[np.ndarray, np.ndarray]:
    """Random points and wall segments round the origin."""
    points = rng.uniform(-2.5, 2.5, (count, 2))
    starts = rng.uniform(-3.0, 3.0, (count // 2 + 1, 2))
    segments = np.hstack([starts, starts + rng.uniform(-1.0, 1.0, starts.shape)])
    return points, segments


@settings(max_examples=300, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    count=st.integers(0, 30),
    v=st.floats(0.0, 1.2),
    omega=st.floats(-2.0, 2.0),
    ask_v=st.floats(0.0, 1.2),
    ask_omega=st.floats(-2.0, 2.0),
    yaw=st.floats(-math.pi, math.pi),
)
def test_check_matches_the_numpy_check(seed, count, v, omega, ask_v, ask_omega, yaw):
    rng = np.random.default_rng(seed)
    points, segments = _scene(rng, count)
    k = count // 3
    discs = np.column_stack([rng.uniform(-3, 3, (k, 2)), rng.uniform(0.2, 0.5, k)])
    planes = bisectors(np.zeros(2), rng.uniform(-3, 3, (k, 2)))
    layer = SafetyLayer(0.3, LIMITS, DT, static=SafetyMap(segments))
    pose, velocity, cmd = Pose2D(0.0, 0.0, yaw), Command(v, omega), Command(ask_v, ask_omega)
    got = layer.check(pose, velocity, cmd, points, discs, planes)
    want = _reference(layer, pose, velocity, cmd, points, discs, planes, segments)
    assert got == want


@settings(max_examples=200, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), robots=st.integers(1, 12))
def test_fleet_check_matches_the_check_with_its_neighbours(seed, robots):
    rng = np.random.default_rng(seed)
    points, segments = _scene(rng, 10)
    fleet = np.column_stack([
        rng.uniform(-4, 4, (robots, 2)), rng.uniform(-3, 3, robots), rng.uniform(0, 1, robots),
        rng.uniform(0.2, 0.5, robots), rng.integers(0, 2, robots), rng.integers(0, 2, robots),
    ])  # fmt: skip
    layer = SafetyLayer(0.3, LIMITS, DT, static=SafetyMap(segments))
    pose = Pose2D(float(fleet[0, 0]), float(fleet[0, 1]), float(fleet[0, 2]))
    velocity, cmd = Command(float(fleet[0, 3]), 0.3), Command(1.0, -0.5)
    d = np.hypot(fleet[:, 0] - fleet[0, 0], fleet[:, 1] - fleet[0, 1])
    near = (d <= 2.0) & (fleet[:, 5] > 0)
    near[0] = False
    discs = fleet[near & (fleet[:, 6] == 0)][:, [0, 1, 4]]
    planes = bisectors(fleet[0, :2], fleet[near & (fleet[:, 6] > 0), :2])
    got = layer.check_in_fleet(pose, velocity, cmd, points, fleet, 0, 2.0)
    assert got == _reference(layer, pose, velocity, cmd, points, discs, planes, segments)
