"""Deterministic layouts: parametric warehouses, random fields and the paper's stand-in map."""

from __future__ import annotations

from collections import deque

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from worlds.grid import Cell, OccupancyGrid
from worlds.layouts import (
    PAPER_EXP1_PAIRS,
    WarehouseGridSpec,
    paper_exp1_cell,
    paper_exp1_grid,
    random_grid,
    warehouse_grid,
)

FAST = settings(derandomize=True, max_examples=100, deadline=None)


def picture(rows: list[str]) -> list[list[bool]]:
    """Rows drawn top row first ('#' blocked) as occupied[iy, ix] rows, iy = 0 first."""
    return [[ch == "#" for ch in row] for row in reversed(rows)]


def runs(values: np.ndarray) -> list[tuple[bool, int, int]]:
    """Maximal runs of equal values as (value, start, length)."""
    out: list[tuple[bool, int, int]] = []
    start = 0
    for i in range(1, len(values) + 1):
        if i == len(values) or values[i] != values[start]:
            out.append((bool(values[start]), start, i - start))
            start = i
    return out


def reachable(grid: OccupancyGrid, start: Cell) -> set[Cell]:
    """Free cells 4-connected to ``start``."""
    seen = {start}
    todo = deque([start])
    while todo:
        x, y = todo.popleft()
        for nxt in ((x + 1, y), (x - 1, y), (x, y + 1), (x, y - 1)):
            if nxt not in seen and grid.is_free(nxt):
                seen.add(nxt)
                todo.append(nxt)
    return seen


# --------------------------------------------------------------------------- warehouse


def test_small_warehouse_exact() -> None:
    spec = WarehouseGridSpec(
        width=16, height=12, shelf_depth=2, aisle=1, block_length=4, cross_aisle=2, margin=1
    )
    g = warehouse_grid(spec, resolution=0.5)
    assert (g.width, g.height, g.resolution, g.name) == (16, 12, 0.5, "warehouse-16x12")
    assert g.occupied.tolist() == picture(
        [
            "................",
            "................",
            "................",
            ".####..####..##.",
            ".####..####..##.",
            "................",
            ".####..####..##.",
            ".####..####..##.",
            "................",
            ".####..####..##.",
            ".####..####..##.",
            "................",
        ]
    )


def test_default_warehouse_counts() -> None:
    g = warehouse_grid(WarehouseGridSpec(width=60, height=40))
    # Rows start at y = 3, 8, ..., 33 (seven of them, 2 deep); along x the blocks are
    # 3..22, 26..45 and 49..56 (20 + 20 + 8 cells, cut at the 3-cell margin).
    assert int(g.occupied.sum()) == 7 * 2 * (20 + 20 + 8)
    assert [y for y in range(40) if g.occupied[y].any()] == [
        y for start in range(3, 34, 5) for y in (start, start + 1)
    ]
    assert [x for x in range(60) if g.occupied[:, x].any()] == [
        *range(3, 23),
        *range(26, 46),
        *range(49, 57),
    ]
    for corner in ((0, 0), (59, 0), (0, 39), (59, 39)):
        assert g.is_free(corner)


specs = st.builds(
    WarehouseGridSpec,
    width=st.integers(1, 70),
    height=st.integers(1, 50),
    shelf_depth=st.integers(1, 4),
    aisle=st.integers(1, 4),
    block_length=st.integers(1, 25),
    cross_aisle=st.integers(1, 4),
    margin=st.integers(0, 4),
)


@FAST
@given(spec=specs)
def test_warehouse_structure(spec: WarehouseGridSpec) -> None:
    g = warehouse_grid(spec)
    occ = g.occupied
    w, h, m = spec.width, spec.height, spec.margin
    assert occ.shape == (h, w)
    assert g.name == f"warehouse-{w}x{h}"
    # The free margin all round, so the corners are reachable.
    assert not occ[:m].any()
    assert not occ[h - m :].any()
    assert not occ[:, :m].any()
    assert not occ[:, w - m :].any()
    if m:
        for corner in ((0, 0), (w - 1, 0), (0, h - 1), (w - 1, h - 1)):
            assert g.is_free(corner)
    # Shelf rows start at margin + k * (depth + aisle) while the row fits inside the margin.
    pitch_y = spec.shelf_depth + spec.aisle
    n_rows = 0
    while m + n_rows * pitch_y + spec.shelf_depth <= h - m:
        n_rows += 1
    row_starts = [m + k * pitch_y for k in range(n_rows)]
    # Columns inside a block carry every shelf row, exactly shelf_depth thick and with
    # aisle-wide gaps between them; cross-aisle columns are free from bottom to top.
    pitch_x = spec.block_length + spec.cross_aisle
    for x in range(w):
        in_block = m <= x < w - m and (x - m) % pitch_x < spec.block_length
        column = occ[:, x]
        if not in_block or n_rows == 0:
            assert not column.any(), x
            continue
        blocked_runs = [(s, n) for v, s, n in runs(column) if v]
        assert blocked_runs == [(s, spec.shelf_depth) for s in row_starts], x
        free_runs = [(s, n) for v, s, n in runs(column) if not v]
        inner_gaps = [n for s, n in free_runs if s > 0 and s + n < h]
        assert inner_gaps == [spec.aisle] * (n_rows - 1), x
    # Along each shelf row the blocks are block_length long (the last may be cut short by the
    # margin) with cross aisles exactly cross_aisle wide between them.
    for y in row_starts:
        blocked_runs = [(s, n) for v, s, n in runs(occ[y]) if v]
        assert [s for s, _ in blocked_runs] == list(range(m, w - m, pitch_x))
        if not blocked_runs:
            continue
        assert all(n == spec.block_length for _, n in blocked_runs[:-1])
        assert blocked_runs[-1][1] == min(spec.block_length, w - m - blocked_runs[-1][0])
    # The blocked cells are exactly the rows times the block columns.
    assert int(occ.sum()) == n_rows * spec.shelf_depth * int(
        sum(1 for x in range(m, w - m) if (x - m) % pitch_x < spec.block_length)
    )


def test_warehouse_is_deterministic() -> None:
    spec = WarehouseGridSpec(width=50, height=33, shelf_depth=3, aisle=2, block_length=7)
    a = warehouse_grid(spec)
    b = warehouse_grid(spec)
    assert a.occupied.tolist() == b.occupied.tolist()
    assert a.occupied is not b.occupied
    assert warehouse_grid(spec, resolution=0.1).occupied.tolist() == a.occupied.tolist()


def test_warehouse_too_small_for_shelves_is_free() -> None:
    # height 6 with margin 3: a 2-deep row would need y = 3..4 <= 6 - 3 = 3, which fails.
    g = warehouse_grid(WarehouseGridSpec(width=30, height=6))
    assert not g.occupied.any()
    assert g.occupied.shape == (6, 30)


# --------------------------------------------------------------------------- random


def test_random_grid_same_seed_same_grid() -> None:
    a = random_grid(23, 17, 0.3, np.random.default_rng(7))
    b = random_grid(23, 17, 0.3, np.random.default_rng(7))
    c = random_grid(23, 17, 0.3, np.random.default_rng(8))
    assert a.occupied.shape == (17, 23)
    assert a.occupied.tolist() == b.occupied.tolist()
    assert a.occupied.tolist() != c.occupied.tolist()
    assert a.name == "random-23x17-0.3"
    assert a.resolution == 1.0


def test_random_grid_density_extremes_and_keep_free() -> None:
    keep = ((4, 0), (0, 2), (2, 1))
    g = random_grid(5, 3, 1.0, np.random.default_rng(0), keep_free=keep)
    expected = np.ones((3, 5), dtype=bool)
    expected[0, 4] = expected[2, 0] = expected[1, 2] = False  # occupied[iy, ix]
    assert g.occupied.tolist() == expected.tolist()
    assert all(g.is_free(c) for c in keep)
    assert not g.is_free((0, 4))  # the transposed cell is not kept free
    empty = random_grid(5, 3, 0.0, np.random.default_rng(0))
    assert not empty.occupied.any()


def test_random_grid_density_is_respected() -> None:
    g = random_grid(100, 80, 0.3, np.random.default_rng(1234))
    assert 0.27 < g.occupied.mean() < 0.33


@FAST
@given(
    seed=st.integers(0, 2**32 - 1),
    w=st.integers(1, 15),
    h=st.integers(1, 15),
    density=st.floats(0.0, 1.0),
    data=st.data(),
)
def test_random_grid_keep_free_only_clears_those_cells(
    seed: int, w: int, h: int, density: float, data: st.DataObject
) -> None:
    cells = st.tuples(st.integers(0, w - 1), st.integers(0, h - 1))
    keep = tuple(data.draw(st.lists(cells, max_size=6)))
    plain = random_grid(w, h, density, np.random.default_rng(seed))
    kept = random_grid(w, h, density, np.random.default_rng(seed), keep_free=keep)
    expected = plain.occupied.copy()
    for ix, iy in keep:
        expected[iy, ix] = False
    assert kept.occupied.tolist() == expected.tolist()
    assert all(kept.is_free(c) for c in keep)


# --------------------------------------------------------------------------- paper


def test_paper_exp1_cell() -> None:
    assert paper_exp1_cell((1, 1)) == (0, 0)
    assert paper_exp1_cell((4, 4)) == (3, 3)
    assert paper_exp1_cell((29, 27)) == (28, 26)
    assert paper_exp1_cell((30, 1)) == (29, 0)


def test_paper_exp1_grid_size_and_pairs_free() -> None:
    g = paper_exp1_grid()
    assert (g.width, g.height, g.resolution) == (30, 30, 1.0)
    assert g.origin == (0.0, 0.0)
    assert g.name == "paper-exp1-standin"
    assert len(PAPER_EXP1_PAIRS) == 4
    cells = [paper_exp1_cell(p) for pair in PAPER_EXP1_PAIRS for p in pair]
    assert cells == [(3, 3), (28, 26), (2, 11), (28, 2), (5, 20), (28, 22), (7, 28), (27, 3)]
    assert len(set(cells)) == 8
    for c in cells:
        assert g.is_free(c), c


def test_paper_exp1_grid_obstacles() -> None:
    g = paper_exp1_grid()
    # Fifteen rectangles that do not overlap, 193 cells in all.
    assert int(g.occupied.sum()) == 193
    # The rectangle at paper (6, 6), 3 wide and 5 high, in 0-based cells x 5..7, y 5..9.
    assert not g.is_free(paper_exp1_cell((6, 6)))
    assert not g.is_free(paper_exp1_cell((8, 10)))
    assert g.is_free(paper_exp1_cell((9, 6)))
    assert g.is_free(paper_exp1_cell((6, 11)))
    assert g.is_free(paper_exp1_cell((5, 6)))
    # The tall one at paper (3, 17), 2 wide and 7 high: y grows upwards.
    assert not g.is_free(paper_exp1_cell((3, 17)))
    assert not g.is_free(paper_exp1_cell((4, 23)))
    assert g.is_free(paper_exp1_cell((3, 24)))
    assert g.is_free(paper_exp1_cell((3, 16)))
    # The outer ring is free.
    occ = g.occupied
    assert not occ[0].any() and not occ[-1].any()
    assert not occ[:, 0].any() and not occ[:, -1].any()


@pytest.mark.parametrize("pair", PAPER_EXP1_PAIRS)
def test_paper_exp1_pairs_are_connected(pair: tuple[tuple[int, int], tuple[int, int]]) -> None:
    g = paper_exp1_grid()
    start, goal = (paper_exp1_cell(p) for p in pair)
    assert goal in reachable(g, start)


def test_paper_exp1_grid_is_deterministic() -> None:
    assert paper_exp1_grid().occupied.tolist() == paper_exp1_grid().occupied.tolist()
