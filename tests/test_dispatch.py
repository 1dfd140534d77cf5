"""Dispatch: free-path distance fields on the inflated grid, nearest-idle assignment, and
the nearest free place."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from planners.dispatch import DistanceFields, nearest_idle
from worlds.grid import OccupancyGrid

RES = 0.5


def _grid(occ: np.ndarray) -> OccupancyGrid:
    return OccupancyGrid(occ, RES, (0.0, 0.0))


def _centre(ix: int, iy: int) -> tuple[float, float]:
    return ((ix + 0.5) * RES, (iy + 0.5) * RES)


def _walled() -> OccupancyGrid:
    """20 x 20 cells with a wall along x = 10 from the bottom up to row 17: the way round
    is over its top."""
    occ = np.zeros((20, 20), dtype=bool)
    occ[:18, 10] = True
    return _grid(occ)


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 14), st.integers(0, 9), st.integers(0, 14), st.integers(0, 9))
def test_on_an_open_floor_the_field_is_the_octile_distance(sx, sy, tx, ty):
    fields = DistanceFields(_grid(np.zeros((10, 15), dtype=bool)))
    dx, dy = abs(sx - tx), abs(sy - ty)
    octile = (max(dx, dy) - min(dx, dy) + math.sqrt(2.0) * min(dx, dy)) * RES
    got = fields.distances(_centre(sx, sy), np.array([_centre(tx, ty)]))[0]
    assert got == pytest.approx(octile, abs=1e-4)


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_a_field_is_symmetric_and_never_shorter_than_the_straight_line(seed):
    rng = np.random.default_rng(seed)
    occ = rng.random((12, 12)) < 0.25
    free = np.argwhere(~occ)
    if len(free) < 2:
        return
    (ay, ax), (by, bx) = free[rng.choice(len(free), 2, replace=False)]
    fields = DistanceFields(_grid(occ))
    a, b = _centre(int(ax), int(ay)), _centre(int(bx), int(by))
    ab = fields.distances(a, np.array([b]))[0]
    ba = fields.distances(b, np.array([a]))[0]
    assert ab == pytest.approx(ba, abs=1e-4) or (math.isinf(ab) and math.isinf(ba))
    assert ab >= math.dist(a, b) - 1e-4


def test_a_diagonal_step_does_not_cut_between_two_blocked_cells():
    occ = np.zeros((3, 3), dtype=bool)
    occ[0, 1] = occ[1, 0] = True
    occ[2, :] = True
    occ[:, 2] = True
    fields = DistanceFields(_grid(occ))
    assert np.isinf(fields.distances(_centre(0, 0), np.array([_centre(1, 1)]))[0])


def test_the_robot_nearest_by_path_takes_the_order_not_the_nearest_by_straight_line():
    fields = DistanceFields(_walled())
    station = _centre(8, 2)
    across = _centre(12, 2)  # 2 m away, behind the wall
    same_side = _centre(2, 12)  # 6.7 m away in a straight line, on the station's side
    xy = np.array([across, same_side])
    straight = np.hypot(*(xy - station).T)
    assert straight[0] < straight[1]
    d = fields.distances(station, xy)
    assert d[1] < d[0]
    assert nearest_idle([0], d[None, :], np.array([True, True])) == [(0, 1)]


def test_blocked_cells_are_read_at_their_nearest_free_cell():
    fields = DistanceFields(_walled())
    on_wall = _centre(10, 2)
    beside = _centre(9, 2)
    d = fields.distances(_centre(2, 2), np.array([on_wall, beside]))
    assert d[0] == pytest.approx(d[1] + RES, abs=1e-4)
    assert fields.field(on_wall)[2, 2] == pytest.approx(fields.field(beside)[2, 2] + RES, abs=1e-4)


def test_a_field_is_computed_once_per_source_cell():
    fields = DistanceFields(_walled())
    fields.prepare([_centre(3, 3), _centre(3, 3), _centre(4, 4)])
    assert len(fields._fields) == 2


def test_orders_go_in_release_order_to_distinct_idle_robots():
    # Rows: two stations; columns: four robots (robot 2 is busy).
    d = np.array([[5.0, 1.0, 0.5, 3.0], [2.0, 1.5, 9.0, 4.0]])
    idle = np.array([True, True, False, True])
    assert nearest_idle([1, 0, 0], d, idle) == [(0, 1), (1, 3), (2, 0)]
    assert nearest_idle([0, 1, 0, 1], d, idle) == [(0, 1), (1, 0), (2, 3)]
    assert nearest_idle([0], d, np.zeros(4, dtype=bool)) == []


def test_ties_go_to_the_lower_robot_and_unreachable_orders_wait():
    d = np.array([[2.0, 2.0, 2.0], [math.inf, math.inf, 1.0]])
    assert nearest_idle([0], d, np.array([False, True, True])) == [(0, 1)]
    assert nearest_idle([1, 0], d, np.array([True, True, False])) == [(1, 0)]


def test_the_nearest_free_place_is_found_by_path_and_busy_places_are_skipped():
    fields = DistanceFields(_walled())
    robots = np.array([_centre(8, 2), _centre(12, 2)])
    places = np.array([_centre(12, 4), _centre(2, 12), _centre(8, 6)])
    label, dist = fields.nearest(robots, places, np.array([True, True, True]))
    assert list(label) == [2, 0]
    np.testing.assert_allclose(dist, [2.0, 1.0], atol=1e-4)
    label, dist = fields.nearest(robots, places, np.array([True, True, False]))
    assert list(label) == [1, 0]
    expected = fields.distances(_centre(8, 2), places[1:2])[0]
    assert dist[0] == pytest.approx(expected, abs=1e-4)
    label, dist = fields.nearest(robots, places, np.zeros(3, dtype=bool))
    assert list(label) == [-1, -1] and np.isinf(dist).all()


def test_a_place_walled_off_from_the_robot_is_never_the_nearest():
    occ = np.zeros((10, 10), dtype=bool)
    occ[:, 5] = True
    fields = DistanceFields(_grid(occ))
    robot = np.array([_centre(4, 0)])
    places = np.array([_centre(6, 0), _centre(0, 9)])
    label, dist = fields.nearest(robot, places, np.array([True, False]))
    assert label[0] == -1 and np.isinf(dist[0])
    assert fields.nearest(robot, places, np.array([True, True]))[0][0] == 1
    assert np.isinf(fields.distances(_centre(4, 0), places[:1])[0])


@settings(max_examples=30, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_the_nearest_place_agrees_with_each_places_own_field(seed):
    rng = np.random.default_rng(seed)
    occ = rng.random((12, 12)) < 0.2
    fields = DistanceFields(_grid(occ))
    places = rng.uniform(0.0, 6.0, (4, 2))
    free = rng.random(4) < 0.7
    robots = rng.uniform(0.0, 6.0, (5, 2))
    label, dist = fields.nearest(robots, places, free)
    each = np.array([fields.distances(p, robots) for p in places])
    each[~free] = np.inf
    np.testing.assert_allclose(dist, each.min(axis=0), atol=1e-4)
    for r in range(len(robots)):
        if np.isfinite(dist[r]):
            assert each[label[r], r] == pytest.approx(dist[r], abs=1e-4)
        else:
            assert label[r] == -1
