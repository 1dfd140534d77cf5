"""The paper's maps as boxes: experiment 1, the Table II scales and the two traps."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from box_helpers import bounds, distance

from planners.registry import make_planner
from planners.types import PlanStatus
from worlds.grid import OccupancyGrid
from worlds.layouts import PAPER_EXP1_PAIRS, paper_exp1_grid
from worlds.paper_maps import (
    TABLE2_LENGTHS,
    PaperMap,
    exp1_obstacles,
    exp1_pairs_m,
    rasterise_boxes,
    table2_obstacles,
    trap_multi,
    trap_single,
)

SCALES = {"minor": 6, "moderate": 10, "multiple": 16}


def plans(m: PaperMap, radius: float, resolution: float = 0.05) -> bool:
    """The improved A* finds a path for a disc of ``radius`` with the floor edge as a wall."""
    occ = rasterise_boxes(m.obstacles, m.size, resolution)
    occ[0, :] = occ[-1, :] = occ[:, 0] = occ[:, -1] = True
    grid = OccupancyGrid(occ, resolution).inflated(radius)
    start = tuple(int(v) for v in grid.world_to_cell(m.start))
    goal = tuple(int(v) for v in grid.world_to_cell(m.goal))
    return make_planner("astar-improved").plan(grid, start=start, goal=goal).status is PlanStatus.OK


def test_exp1_boxes_rasterise_to_the_stand_in_grid() -> None:
    occ = rasterise_boxes(exp1_obstacles(), (30.0, 30.0), 1.0)
    assert np.array_equal(occ, paper_exp1_grid().occupied)
    fine = rasterise_boxes(exp1_obstacles(), (30.0, 30.0), 0.5)
    assert np.array_equal(fine[::2, ::2], paper_exp1_grid().occupied)


def test_exp1_pairs_are_free_cell_centres() -> None:
    pairs = exp1_pairs_m()
    assert len(pairs) == len(PAPER_EXP1_PAIRS) == 4
    assert pairs[0] == ((3.5, 3.5), (28.5, 26.5))
    for pair in pairs:
        for p in pair:
            assert min(distance(p, o) for o in exp1_obstacles()) >= 0.5


@pytest.mark.parametrize(("scale", "count"), SCALES.items())
def test_table2_counts_widths_and_free_ends(scale: str, count: int) -> None:
    m = table2_obstacles(scale)  # type: ignore[arg-type]
    assert len(m.obstacles) == count
    assert [o.name for o in m.obstacles] == [f"rect_{i}" for i in range(1, count + 1)]
    lo, hi = TABLE2_LENGTHS[scale]
    for o in m.obstacles:
        sx, sy, _ = o.shape.size  # type: ignore[union-attr]
        assert min(sx, sy) == pytest.approx(1.5)
        assert lo - 1e-9 <= max(sx, sy) <= hi + 1e-9
        x0, y0, x1, y1 = bounds(o)
        assert x0 >= 0.0 and x1 <= 10.0 and y0 >= 0.0 and y1 <= 10.0
    for a, b in itertools.combinations(m.obstacles, 2):
        ax0, ay0, ax1, ay1 = bounds(a)
        bx0, by0, bx1, by1 = bounds(b)
        assert ax1 <= bx0 or bx1 <= ax0 or ay1 <= by0 or by1 <= ay0, (a.name, b.name)
    assert (m.start, m.goal, m.size) == ((1.0, 1.0), (9.0, 9.0), (10.0, 10.0))
    for p in (m.start, m.goal):
        assert min(distance(p, o) for o in m.obstacles) >= 0.8
    assert plans(m, radius=0.3)


def test_table2_has_both_orientations_and_is_deterministic() -> None:
    m = table2_obstacles("multiple")
    assert table2_obstacles("multiple") == m
    assert table2_obstacles("multiple", seed=99) != m
    wide = {o.shape.size[0] > o.shape.size[1] for o in m.obstacles}  # type: ignore[union-attr]
    assert wide == {True, False}


def test_table2_rejects_unknown_scale() -> None:
    with pytest.raises(ValueError, match="scale"):
        table2_obstacles("huge")  # type: ignore[arg-type]


def test_trap_single_is_lined_up_and_symmetric() -> None:
    m = trap_single()
    (wall,) = m.obstacles
    assert m.start == (1.0, 5.0) and m.goal == (9.0, 5.0)
    # Squarely across the start-goal line, centred on its midpoint.
    assert (wall.pose.x, wall.pose.y) == ((m.start[0] + m.goal[0]) / 2, m.start[1])
    sx, sy, _ = wall.shape.size  # type: ignore[union-attr]
    assert (sx, sy) == (0.5, 2.0)
    # On the line the nearest point of the wall lies on the line too, so the repulsion points
    # straight back along it and can cancel the attraction.
    for x in np.linspace(1.0, 4.5, 8):
        above = distance((x, 5.0 + 1e-3), wall)
        below = distance((x, 5.0 - 1e-3), wall)
        assert above == pytest.approx(below)
        assert distance((x, 5.0), wall) == pytest.approx(4.75 - x)
    assert plans(m, radius=0.3)


def test_trap_multi_is_a_pocket_open_toward_the_start() -> None:
    m = trap_multi()
    assert m.start == (1.0, 5.0) and m.goal == (9.0, 5.0)
    assert 2 <= len(m.obstacles) <= 3
    boxes = {o.name: bounds(o) for o in m.obstacles}
    # Mirror-symmetric about the start-goal line y = 5.
    mirrored = {(x0, 10.0 - y1, x1, 10.0 - y0) for x0, y0, x1, y1 in boxes.values()}
    assert mirrored == set(boxes.values())
    back, south, north = boxes["u_back"], boxes["u_south"], boxes["u_north"]
    # The line hits only the back wall; the arms reach from it toward the start.
    assert back[1] < 5.0 < back[3]
    assert south[3] < 5.0 < north[1]
    assert south[0] < back[0] and north[0] < back[0]
    assert south[2] == pytest.approx(back[0]) and north[2] == pytest.approx(back[0])
    # The pocket is wide enough to enter, the goal is behind it and reachable round it.
    assert north[1] - south[3] >= 2 * 0.3 + 0.5
    assert m.goal[0] > back[2] and m.start[0] < south[0]
    assert plans(m, radius=0.3)
