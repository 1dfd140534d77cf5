"""The compiled pilot pieces against the interpreted steps they replace, bit for bit on
random inputs: the path tracker, the time windows, the stall and minimum watches, the map
lookup and the fleet's safety check."""

from __future__ import annotations

import bisect
import math
from collections import deque

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from planners.apf.params import ApfParams
from planners.apf.plain_step import is_minimum_kernel, watch_params
from planners.local_types import Command
from planners.lookahead import PathTracker
from planners.safety import FleetSafety, SafetyLayer, SafetyMap, verdict_of
from planners.time_window import TimeWindow
from robots.kinematics import UnicycleLimits
from runner.policy.pilot_tick import MapCells, stall_kernel, unmapped_kernel
from runner.scenarios import load
from worlds.scenario import Pose2D

coords = st.floats(-6.0, 6.0, allow_nan=False)


def reference_target(path, arc, progress, lookahead, window, x, y):
    """The interpreted PathTracker.target this round replaced: (progress, target)."""
    p = [(float(a), float(b)) for a, b in path]
    s = list(arc)
    if len(p) == 1:
        return progress, p[0]
    last = len(p) - 2
    lo = min(max(bisect.bisect_right(s, progress) - 1, 0), last)
    hi = min(max(bisect.bisect_right(s, progress + window), lo + 1), last + 1)
    best, along = math.inf, progress
    for k in range(lo, hi):
        (ax, ay), (bx, by) = p[k], p[k + 1]
        dx, dy = bx - ax, by - ay
        length2 = max(dx * dx + dy * dy, 1e-18)
        t = min(max(((x - ax) * dx + (y - ay) * dy) / length2, 0.0), 1.0)
        d = math.hypot(ax + t * dx - x, ay + t * dy - y)
        if d < best:
            best, along = d, s[k] + t * math.sqrt(length2)
    progress = max(progress, along)
    a = min(progress + lookahead, s[-1])
    k = min(max(bisect.bisect_right(s, a) - 1, 0), len(p) - 2)
    seg = s[k + 1] - s[k]
    t = 0.0 if seg <= 0 else min(max((a - s[k]) / seg, 0.0), 1.0)
    (ax, ay), (bx, by) = p[k], p[k + 1]
    return progress, (ax + t * (bx - ax), ay + t * (by - ay))


@settings(max_examples=200, deadline=None)
@given(
    vertices=st.lists(st.tuples(coords, coords), min_size=1, max_size=12),
    positions=st.lists(st.tuples(coords, coords), min_size=1, max_size=15),
    lookahead=st.floats(0.1, 3.0),
)
def test_tracker_matches_the_interpreted_loop(vertices, positions, lookahead):
    tracker = PathTracker(np.array(vertices, dtype=float), lookahead)
    progress = 0.0
    for x, y in positions:
        progress, want = reference_target(
            tracker.path, tracker.arc.tolist(), progress, lookahead, tracker.window, x, y
        )
        assert tracker.target((x, y)) == want
        assert tracker.progress == progress


@settings(max_examples=200, deadline=None)
@given(steps=st.lists(st.floats(0.0, 0.6), min_size=1, max_size=200), span=st.floats(0.1, 5))
def test_time_window_keeps_what_a_deque_keeps(steps, span):
    window, d, t = TimeWindow(), deque(), 0.0
    for k, dt in enumerate(steps):
        t += dt
        window.append(t, float(k), -float(k), 0.5, span)
        d.append((t, float(k), -float(k), 0.5))
        while d and d[0][0] < t - span:
            d.popleft()
        assert window.as_list() == list(d)
        assert window.first() == d[0]


@settings(max_examples=200, deadline=None)
@given(moves=st.lists(st.tuples(st.floats(-0.05, 0.05), st.floats(-0.05, 0.05)), max_size=300))
def test_stall_kernel_matches_the_deque_watch(moves):
    window, d = TimeWindow(), deque()
    x = y = 0.0
    for k, (dx, dy) in enumerate(moves):
        t, x, y = 0.05 * k, x + dx, y + dy
        d.append((t, x, y))
        while d and d[0][0] < t - 8.0:
            d.popleft()
        t0, x0, y0 = d[0]
        want = t - t0 >= 8.0 - 1e-9 and math.hypot(x - x0, y - y0) < 0.3
        if window.full:
            window.grow()
        assert stall_kernel(window.rows, window.meta, t, x, y, 8.0, 0.3) == want


@settings(max_examples=200, deadline=None)
@given(
    ticks=st.lists(st.tuples(coords, coords, st.floats(-1, 1), st.floats(-1, 1)), max_size=120),
    on_path=st.booleans(),
)
def test_minimum_watch_matches_the_interpreted_test(ticks, on_path):
    p = ApfParams()
    watch, window, d = watch_params(p), TimeWindow(), deque()
    gx, gy = 5.0, -3.0
    for k, (x, y, fx, fy) in enumerate(ticks):
        t = 0.05 * k
        to_goal = float(np.linalg.norm(np.array([gx, gy]) - np.array([x, y])))
        d.append((t, to_goal, x, y))
        while d and d[0][0] < t - p.progress_window:
            d.popleft()
        if to_goal < p.minimum_clearance:
            want = False
        elif math.hypot(fx, fy) < p.min_force * max(p.field_params.k_att, 1e-9):
            want = True
        else:
            t0, d0, x0, y0 = d[0]
            progress = math.hypot(x - x0, y - y0) if on_path else d0 - to_goal
            want = t - t0 >= p.progress_window - 1e-9 and progress < p.progress_min
        if window.full:
            window.grow()
        got = is_minimum_kernel(window.rows, window.meta, watch, t, x, y, fx, fy, to_goal, on_path)
        assert got == want


def test_map_cells_and_unmapped_points_match_the_world():
    world = load("warehouse_small")
    cells = MapCells.of(world)
    rng = np.random.default_rng(3)
    w, h = world.scenario.floor.size
    points = rng.uniform([-1.0, -1.0], [w + 1.0, h + 1.0], (4000, 2))
    want = points[~world.on_the_map(points)]
    got = unmapped_kernel(points, cells.mapped, *cells.origin, cells.resolution)
    assert np.array_equal(got, want)


@settings(max_examples=100, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), robots=st.integers(1, 6))
def test_fleet_safety_matches_each_layer(seed, robots):
    rng = np.random.default_rng(seed)
    segments = rng.uniform(-4, 4, (5, 4))
    shared = SafetyMap(segments)
    limits = UnicycleLimits(1.2, 1.0, 2.0, 4.0)
    layers = [SafetyLayer(float(rng.uniform(0.15, 0.4)), limits, 0.05, static=shared)
              for _ in range(robots)]  # fmt: skip
    fleet = np.column_stack([
        rng.uniform(-3, 3, (robots, 2)), rng.uniform(-3, 3, robots), rng.uniform(0, 1, robots),
        [layer.radius for layer in layers], np.ones(robots), rng.integers(0, 2, robots),
    ])  # fmt: skip
    clouds = [rng.uniform(-3, 3, (int(rng.integers(0, 8)), 2)) for _ in range(robots)]
    states = np.column_stack([
        fleet[:, :3], rng.uniform(0, 1.2, robots), rng.uniform(-1, 1, robots),
        rng.uniform(0, 1.2, robots), rng.uniform(-2, 2, robots),
    ])  # fmt: skip
    offsets = np.concatenate([[0], np.cumsum([len(c) for c in clouds])]).astype(np.int64)
    out = FleetSafety(layers).check(
        np.arange(robots, dtype=np.int64), states, np.concatenate(clouds), offsets, fleet, 5.0
    )
    for i, layer in enumerate(layers):
        s = states[i]
        cmd = Command(float(s[5]), float(s[6]))
        want = layer.check_in_fleet(Pose2D(*s[:3]), Command(*s[3:5]), cmd, clouds[i], fleet,
                                    i, 5.0)  # fmt: skip
        assert verdict_of(cmd, out[i]) == want
