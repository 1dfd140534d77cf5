"""Path metrics: length, turns and smoothness with known answers and properties."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from planners.metrics import count_turns, path_length, resample, smoothness

SQUARE = np.array([[0, 0], [2, 0], [2, 2], [0, 2], [0, 0]], dtype=float)


def test_square_has_three_turns_and_known_length():
    assert count_turns(SQUARE) == 3
    assert path_length(SQUARE) == 8.0


def test_collinear_and_repeated_points_do_not_count():
    p = np.array([[0, 0], [1, 0], [1, 0], [2, 0], [3, 0], [3, 1], [3, 2]], dtype=float)
    assert count_turns(p) == 1
    assert path_length(p) == 5.0


def test_grid_staircase_counts_every_heading_change():
    stairs = np.array([[0, 0], [1, 0], [2, 1], [3, 1], [4, 2]], dtype=float)
    assert count_turns(stairs) == 3


def test_degenerate_paths():
    assert path_length(np.zeros((0, 2))) == 0.0
    assert path_length(np.array([[1.0, 2.0]])) == 0.0
    assert count_turns(np.array([[0.0, 0.0], [1.0, 1.0]])) == 0
    assert smoothness(np.array([[0.0, 0.0]])) == 1.0
    with pytest.raises(ValueError, match=r"\(N, 2\)"):
        path_length(np.zeros((3, 3)))


def test_smoothness_is_one_for_a_line_and_lower_for_a_corner():
    line = np.array([[0.0, 0.0], [10.0, 0.0]])
    corner = np.array([[0.0, 0.0], [5.0, 0.0], [5.0, 5.0]])
    assert smoothness(line) == pytest.approx(1.0)
    s = smoothness(corner, spacing=0.5)
    # 19 interior points of the 0.5 m resampling, one of them turning 90 degrees.
    assert s == pytest.approx(1.0 - 0.5 / 19)


def test_resample_spacing_and_endpoints():
    p = resample(np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.05]]), 0.25)
    np.testing.assert_allclose(p[0], [0, 0])
    np.testing.assert_allclose(p[-1], [1.0, 1.05])
    steps = np.linalg.norm(np.diff(p, axis=0), axis=1)
    assert np.all(steps <= 0.25 + 1e-9)


def test_jitter_is_ignored_with_spacing():
    t = np.linspace(0, 10, 400)
    rng = np.random.default_rng(3)
    noisy = np.stack([t, 0.002 * rng.standard_normal(t.size)], axis=1)
    assert count_turns(noisy) > 10
    assert count_turns(noisy, min_angle=math.radians(10), spacing=0.5) == 0


points = st.lists(st.tuples(st.floats(-50, 50), st.floats(-50, 50)), min_size=0, max_size=30).map(
    lambda xs: np.array(xs, dtype=float).reshape(-1, 2)
)


@given(points, st.floats(-20, 20), st.floats(-20, 20), st.floats(0, 2 * math.pi))
def test_metrics_are_invariant_under_rigid_motion(p, dx, dy, angle):
    c, s = math.cos(angle), math.sin(angle)
    q = p @ np.array([[c, s], [-s, c]]) + np.array([dx, dy])
    assert path_length(q) == pytest.approx(path_length(p), rel=1e-9, abs=1e-9)
    assert 0.0 <= smoothness(p) <= 1.0


@given(points)
def test_length_is_at_least_the_chord_and_reversal_keeps_it(p):
    if len(p) >= 2:
        assert path_length(p) >= np.linalg.norm(p[-1] - p[0]) - 1e-9
    assert path_length(p[::-1]) == pytest.approx(path_length(p), abs=1e-9)
