"""The compiled APF tick against the interpreted steps it stands for, and the compiled
float helpers against the interpreter and numpy: equal bit for bit on random inputs."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from planners.apf import ApfParams
from planners.apf.machine import _labels, _points, tick_params
from planners.apf.scan_geometry import EPS, densified, norm
from planners.apf.shaping import braked_command, shaped_force, stop_command
from planners.apf.tick_kernel import apf_tick_kernel, wrap_angle
from planners.fields import nearest_per_obstacle
from planners.local_types import Command, LocalObservation
from planners.pyfloat import np_dot2, np_norm2, py_hypot
from robots.kinematics import UnicycleLimits
from robots.kinematics import wrap_angle as py_wrap_angle
from worlds.scenario import Pose2D

LIMITS = UnicycleLimits(1.2, 1.0, 2.0, 4.0)
LIMIT_ROW = np.array([0.0, 1.2, 1.0, 2.0, 4.0])
DT = 0.05
coords = st.floats(-50.0, 50.0, allow_nan=False)


@settings(max_examples=500, deadline=None)
@given(x=coords, y=coords)
def test_float_helpers_match_python_and_numpy(x, y):
    assert py_hypot(x, y) == math.hypot(x, y)
    assert np_norm2(x, y) == float(np.linalg.norm(np.array([x, y])))
    assert np_dot2(x, y, y, -x - 1.0) == float(np.array([x, y]) @ np.array([y, -x - 1.0]))
    assert wrap_angle(x) == py_wrap_angle(x)


@settings(max_examples=400, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    count=st.integers(0, 40),
    yaw=st.floats(-math.pi, math.pi),
    v=st.floats(0.0, 1.2),
    omega=st.floats(-2.0, 2.0),
    approach=st.floats(0.0, 1.0),
)
def test_tick_matches_the_interpreted_steps(seed, count, yaw, v, omega, approach):
    rng = np.random.default_rng(seed)
    params = ApfParams(approach_speed=approach)
    angles = np.sort(rng.uniform(0, 2 * math.pi, count))
    ranges = rng.uniform(0.2, 2.5, count)
    points = np.column_stack([ranges * np.cos(angles), ranges * np.sin(angles)])
    clusters = np.cumsum(rng.random(count) < 0.3).astype(np.int64)
    target, goal = tuple(rng.uniform(-4, 4, 2)), tuple(rng.uniform(-6, 6, 2))
    obs = LocalObservation(0.0, Pose2D(0.0, 0.0, yaw), Command(v, omega), target, goal,
                           points, clusters)  # fmt: skip
    out = apf_tick_kernel(0.0, 0.0, yaw, v, omega, target[0], target[1], goal[0], goal[1],
                          _points(points), _labels(clusters), tick_params(params), LIMIT_ROW,
                          DT)  # fmt: skip
    to_goal, fx, fy, stopped, got_v, got_omega, pts, labels, nearest = out
    x = np.zeros(2)
    assert to_goal == float(np.linalg.norm(np.asarray(goal) - x))
    dense = densified(obs, params.surface_spacing, params.surface_join)
    assert np.array_equal(pts, dense.points) and np.array_equal(labels, dense.clusters)
    want_near = nearest_per_obstacle(x, dense.points, dense.clusters)
    assert np.array_equal(nearest, want_near)
    f = shaped_force(params, x, np.asarray(target), want_near, np.asarray(goal))
    assert (fx, fy) == (float(f[0]), float(f[1]))
    assert stopped == (norm(f) < EPS)
    want = (
        stop_command(dense, LIMITS, DT) if stopped else braked_command(params, dense, f, LIMITS, DT)
    )
    assert Command(got_v, got_omega) == want
