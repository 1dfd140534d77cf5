"""Following a global path: the lookahead target and monotone progress."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from planners.lookahead import PathTracker

L_PATH = np.array([[0.0, 0.0], [4.0, 0.0], [4.0, 4.0]])


def test_target_is_lookahead_metres_ahead_round_corners():
    t = PathTracker(L_PATH, lookahead=1.0)
    assert t.target((0.0, 0.0)) == pytest.approx((1.0, 0.0))
    assert t.target((3.9, 0.2)) == pytest.approx((4.0, 0.9))
    assert t.progress == pytest.approx(3.9)
    assert t.target((4.1, 3.5)) == pytest.approx((4.0, 4.0))  # clamped at the end


def test_progress_never_goes_back_and_a_hairpin_is_not_skipped():
    hairpin = np.array([[0.0, 0.0], [5.0, 0.0], [5.0, 0.5], [0.0, 0.5]])
    t = PathTracker(hairpin, lookahead=0.5, window=3.0)
    t.target((1.0, 0.25))
    assert t.progress == pytest.approx(1.0)  # the return leg is beyond the window
    t.target((4.0, 0.0))
    t.target((0.0, 0.0))
    assert t.progress == pytest.approx(4.0)


@given(st.lists(st.tuples(st.floats(-5, 5), st.floats(-5, 5)), min_size=2, max_size=20))
def test_progress_is_monotone_and_target_on_the_path(positions):
    t = PathTracker(L_PATH, lookahead=0.7)
    last = 0.0
    for xy in positions:
        tx, ty = t.target(xy)
        assert t.progress >= last - 1e-12
        last = t.progress
        on_first = abs(ty) < 1e-9 and -1e-9 <= tx <= 4 + 1e-9
        on_second = abs(tx - 4) < 1e-9 and -1e-9 <= ty <= 4 + 1e-9
        assert on_first or on_second


def test_single_point_and_bad_input():
    assert PathTracker(np.array([[1.0, 2.0]])).target((0.0, 0.0)) == (1.0, 2.0)
    with pytest.raises(ValueError, match=r"\(N, 2\)"):
        PathTracker(np.zeros((3, 3)))
    with pytest.raises(ValueError, match="lookahead"):
        PathTracker(L_PATH, lookahead=0.0)


@given(
    st.lists(st.tuples(st.floats(-5, 5), st.floats(-5, 5)), min_size=2, max_size=6),
    st.lists(st.tuples(st.floats(-6, 6), st.floats(-6, 6)), min_size=1, max_size=8),
    st.floats(0.1, 8.0),
    st.floats(0.0, 1.0),
)
def test_clearance_ahead_is_the_distance_to_the_path_section_ahead(path, points, reach, where):
    tracker = PathTracker(np.array(path), 1.0)
    tracker.target(np.array(path[0]) * (1 - where) + np.array(path[-1]) * where)
    pts = np.array(points)
    s = np.linspace(tracker.progress, min(tracker.progress + reach, tracker.length), 4001)
    arc = tracker._s
    xs, ys = np.interp(s, arc, tracker.path[:, 0]), np.interp(s, arc, tracker.path[:, 1])
    brute = np.hypot(xs[:, None] - pts[None, :, 0], ys[:, None] - pts[None, :, 1]).min()
    step = max(tracker.length, 1e-9) / 4000
    assert tracker.clearance_ahead(pts, reach) == pytest.approx(brute, abs=step + 1e-9)
    assert tracker.clearance_ahead(np.empty((0, 2)), reach) == math.inf
