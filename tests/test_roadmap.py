"""The fleet roadmap: places clear of obstacles, lanes clear, stations on places, dead ends."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from runner.scenarios import load
from worlds.grid import OccupancyGrid
from worlds.roadmap import (
    DIAGONALS,
    ON_PLACE,
    PLACE_MARGIN,
    bridges,
    build_roadmap,
    dead_ends,
    hop_distances,
    lattice_lines,
)
from worlds.scenario import Station

RADIUS = 0.3


def _free_at(grid: OccupancyGrid, pts: np.ndarray) -> np.ndarray:
    c = grid.world_to_cell(pts)
    return ~grid.occupied[c[:, 1], c[:, 0]]


@pytest.fixture(scope="module")
def large():
    world = load("warehouse_large")
    grid = world.inflated_grid(RADIUS + PLACE_MARGIN)
    sc = world.scenario
    return world, grid, build_roadmap(grid, sc.floor.size, sc.stations, RADIUS)


def test_every_place_and_lane_is_clear(large) -> None:
    _, grid, rm = large
    assert rm.size > 1000
    assert _free_at(grid, rm.centres).all()
    a, d = np.nonzero(rm.neighbours >= 0)
    b = rm.neighbours[a, d]
    for f in np.linspace(0.0, 1.0, 9):
        assert _free_at(grid, rm.centres[a] * (1 - f) + rm.centres[b] * f).all()


def test_lanes_are_symmetric_and_keep_robots_apart(large) -> None:
    _, _, rm = large
    a, d = np.nonzero(rm.neighbours >= 0)
    b = rm.neighbours[a, d]
    back = rm.neighbours[b, (d + 2) % 4]
    assert np.array_equal(back, a)
    spacing = np.hypot(*(rm.centres[a] - rm.centres[b]).T)
    assert spacing.min() >= 2 * RADIUS + 0.1


def test_diagonal_lanes_are_clear_and_name_their_corner_places(large) -> None:
    _, grid, rm = large
    a, d = np.nonzero(rm.diagonals >= 0)
    assert len(a) > 1000
    b = rm.diagonals[a, d]
    for f in np.linspace(0.0, 1.0, 9):
        assert _free_at(grid, rm.centres[a] * (1 - f) + rm.centres[b] * f).all()
    step = np.array(DIAGONALS)[d]
    assert np.array_equal(rm.cells[b] - rm.cells[a], step)
    # The corners are the places one step along x and one along y, where there are any.
    for k, offset in enumerate((step * [1, 0], step * [0, 1])):
        corner = rm.corners[a, d, k]
        has = corner >= 0
        assert np.array_equal(rm.cells[corner[has]], rm.cells[a[has]] + offset[has])
    # Back along the same diagonal is a lane too.
    assert np.array_equal(rm.diagonals[b, (d + 2) % 4], a)


def test_stations_of_the_warehouse_are_on_places(large) -> None:
    world, _, rm = large
    assert not rm.off_roadmap
    for s in world.scenario.stations:
        c = rm.centres[rm.station_places[s.name]]
        assert np.hypot(*(c - s.position)) <= ON_PLACE


def test_the_warehouse_roadmap_is_one_piece_with_no_dead_end(large) -> None:
    _, _, rm = large
    assert (hop_distances(rm.neighbours, 0) >= 0).all()
    assert bridges(rm.neighbours) == []
    assert (dead_ends(rm.neighbours) < 0).all()


def test_a_spur_is_a_dead_end() -> None:
    # A ring of free cells round a block, with a one-lane spur off its east side.
    occ = np.ones((30, 40), dtype=bool)
    occ[5:25, 5:20] = False
    occ[10:20, 10:15] = True
    occ[14:16, 20:35] = False
    grid = OccupancyGrid(occ, 0.1).inflated(0.0)
    rm = build_roadmap(grid, (4.0, 3.0), [Station("end", "pick", (3.2, 1.5))], 0.05, 0.0, 0.05)
    zone = dead_ends(rm.neighbours)
    end = rm.station_places["end"]
    assert zone[end] >= 0
    assert len(bridges(rm.neighbours)) >= 1
    ring = rm.nearest((0.7, 0.7))
    assert zone[ring] < 0


@given(
    needed=st.lists(st.floats(0.5, 19.5), max_size=8),
    widest=st.floats(0.6, 1.2),
)
@settings(max_examples=80, deadline=None)
def test_lattice_lines_cover_the_span_through_the_stations(needed, widest) -> None:
    narrowest = widest * 0.85
    lines = lattice_lines(0.5, 19.5, needed, widest, narrowest)
    assert np.all(np.diff(lines) > 0)
    assert np.diff(lines).min(initial=narrowest) >= narrowest - 1e-9
    assert lines[0] - 0.5 <= widest + 1e-9 and 19.5 - lines[-1] <= widest + 1e-9
    # Each needed coordinate has a line, unless a line within `narrowest` took its place.
    for v in needed:
        assert np.abs(lines - v).min() < narrowest + 1e-9
