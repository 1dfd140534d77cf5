"""Line-of-sight shortcutting: free segments only, never longer, endpoints kept."""

from __future__ import annotations

import itertools

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from planners.metrics import path_length
from planners.registry import make_planner
from planners.smoothing import line_of_sight, shortcut
from worlds.grid import OccupancyGrid


def _dense_visible(grid: OccupancyGrid, a, b) -> bool:
    """Reference: sample the segment finely; a sample on a cell corner needs all four free."""
    p0 = np.array(a, float) + 0.5
    p1 = np.array(b, float) + 0.5
    for t in np.linspace(0.0, 1.0, 4001):
        x, y = p0 + t * (p1 - p0)
        xs = {int(np.floor(x))} | ({int(x) - 1} if abs(x - round(x)) < 1e-9 else set())
        ys = {int(np.floor(y))} | ({int(y) - 1} if abs(y - round(y)) < 1e-9 else set())
        for cx in xs:
            for cy in ys:
                if grid.in_bounds((cx, cy)) and grid.occupied[cy, cx]:
                    return False
    return True


@st.composite
def grid_and_cells(draw):
    w, h = draw(st.integers(2, 12)), draw(st.integers(2, 12))
    seed = draw(st.integers(0, 2**16))
    occ = np.random.default_rng(seed).random((h, w)) < 0.3
    a = (draw(st.integers(0, w - 1)), draw(st.integers(0, h - 1)))
    b = (draw(st.integers(0, w - 1)), draw(st.integers(0, h - 1)))
    occ[a[1], a[0]] = False
    occ[b[1], b[0]] = False
    return OccupancyGrid(occ), a, b


@given(grid_and_cells())
def test_line_of_sight_matches_a_dense_reference(case):
    grid, a, b = case
    assert line_of_sight(grid, a, b) == _dense_visible(grid, a, b)


def test_line_of_sight_refuses_corner_cutting_and_off_grid():
    occ = np.zeros((2, 2), dtype=bool)
    occ[0, 1] = True
    grid = OccupancyGrid(occ)
    assert not line_of_sight(grid, (0, 0), (1, 1))
    assert line_of_sight(grid, (0, 0), (0, 1))
    assert not line_of_sight(grid, (0, 0), (5, 5))


@given(grid_and_cells())
def test_shortcut_keeps_endpoints_is_free_and_never_longer(case):
    grid, a, b = case
    result = make_planner("astar-improved").plan(grid, a, b)
    if not result.ok:
        return
    cut = shortcut(grid, result.cells)
    assert tuple(cut[0]) == tuple(result.cells[0])
    assert tuple(cut[-1]) == tuple(result.cells[-1])
    for p, q in itertools.pairwise(cut):
        assert line_of_sight(grid, tuple(p), tuple(q))
    kept = {tuple(c) for c in result.cells}
    assert all(tuple(c) in kept for c in cut)
    assert path_length(grid.cell_to_world(cut)) <= result.cost + 1e-9


def test_shortcut_straightens_an_open_field_path():
    grid = OccupancyGrid(np.zeros((10, 30), dtype=bool))
    r = make_planner("astar-improved").plan(grid, (0, 0), (29, 9))
    cut = shortcut(grid, r.cells)
    assert len(cut) == 2
    assert path_length(grid.cell_to_world(cut)) < r.cost
