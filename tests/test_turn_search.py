"""The search over (cell, heading): fewest turns among shortest paths, and the turn-cost
variant, against an independent brute-force oracle on grids drawn by hypothesis."""

from __future__ import annotations

import decimal
import heapq
import itertools
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from planners.metrics import count_turns
from planners.registry import UnknownPlannerError, make_planner
from planners.turn_search import TurnSearchConfig, turn_search
from planners.turn_search_kernel import length_cmp, turn_search_kernel
from planners.types import PlanStatus
from worlds.grid import OccupancyGrid
from worlds.layouts import WarehouseGridSpec, random_grid, warehouse_grid
from worlds.mapfiles import load_movingai, load_scen

DATA = Path(__file__).parent / "data"
SQ2 = math.sqrt(2.0)
#: The oracle's lengths: sqrt(2) to 60 digits, far finer than the smallest gap between
#: distinct lengths on these grids (about 1 / (2 * length)).
CTX = decimal.Context(prec=60)
DSQ2 = CTX.sqrt(decimal.Decimal(2))
MOVES = [(dx, dy) for dx in (-1, 0, 1) for dy in (-1, 0, 1) if dx or dy]


def exact_length(straight: int, diagonal: int) -> decimal.Decimal:
    """A path's length to 60 digits, a function of the two counts alone (summing steps one
    by one could round equal lengths apart in the last digit)."""
    return CTX.add(decimal.Decimal(straight), CTX.multiply(DSQ2, diagonal))


def oracle(
    occ: np.ndarray, start: tuple[int, int], goal: tuple[int, int], turn_cost: float | None
) -> tuple[decimal.Decimal, int] | None:
    """The optimum (length, turns) by plain Dijkstra over (cell, last move), or None.

    Written apart from the kernel: tuples of Decimal and int ordered by heapq, lengths to 60
    digits, the weighted key as length + turn_cost * turns in Decimal.
    """
    h, w = occ.shape

    def free(x: int, y: int) -> bool:
        return 0 <= x < w and 0 <= y < h and not occ[y, x]

    def key(straight: int, diagonal: int, turns: int) -> tuple:
        length = exact_length(straight, diagonal)
        if weight is None:
            return (length, turns)
        return (CTX.add(length, CTX.multiply(weight, turns)), length, turns)

    weight = None if turn_cost is None else decimal.Decimal(turn_cost)
    done: set[tuple[int, int, tuple[int, int] | None]] = set()
    order = itertools.count()  # equal keys pop in push order; moves are never compared
    heap: list[tuple] = [(key(0, 0, 0), 0, (0, 0, 0), start, None)]
    while heap:
        _, _, (straight, diagonal, turns), cell, move = heapq.heappop(heap)
        if (cell[0], cell[1], move) in done:
            continue
        done.add((cell[0], cell[1], move))
        if cell == goal:
            return exact_length(straight, diagonal), turns
        for dx, dy in MOVES:
            nx, ny = cell[0] + dx, cell[1] + dy
            if not free(nx, ny) or (nx, ny, (dx, dy)) in done:
                continue
            if dx and dy and not (free(cell[0] + dx, cell[1]) and free(cell[0], cell[1] + dy)):
                continue
            counts = (
                straight + (not (dx and dy)),
                diagonal + bool(dx and dy),
                turns + (move is not None and move != (dx, dy)),
            )
            heapq.heappush(heap, (key(*counts), next(order), counts, (nx, ny), (dx, dy)))
    return None


def step_counts(grid: OccupancyGrid, cells: np.ndarray) -> tuple[int, int, int]:
    """(straight, diagonal, turns) of a valid path; fails on a bad step or a cut corner."""
    straight = diagonal = turns = 0
    last = None
    assert grid.is_free(tuple(int(v) for v in cells[0]))
    for (x0, y0), (x1, y1) in itertools.pairwise(cells.tolist()):
        dx, dy = x1 - x0, y1 - y0
        assert max(abs(dx), abs(dy)) == 1, "steps go to a neighbour"
        assert grid.is_free((x1, y1))
        if dx and dy:
            assert grid.is_free((x0 + dx, y0)) and grid.is_free((x0, y0 + dy)), "corner cut"
            diagonal += 1
        else:
            straight += 1
        turns += last is not None and last != (dx, dy)
        last = (dx, dy)
    return straight, diagonal, turns


@st.composite
def small_grids(draw, max_side: int = 9):
    """A random grid of up to ``max_side`` squared cells and two free cells on it."""
    w = draw(st.integers(1, max_side))
    h = draw(st.integers(1, max_side))
    density = draw(st.sampled_from([0.0, 0.1, 0.2, 0.3, 0.45]))
    seed = draw(st.integers(0, 2**32 - 1))
    occ = np.random.default_rng(seed).random((h, w)) < density
    free = np.argwhere(~occ)
    if len(free) == 0:
        occ[0, 0] = False
        free = np.array([[0, 0]])
    i = draw(st.integers(0, len(free) - 1))
    j = draw(st.integers(0, len(free) - 1))
    return (
        OccupancyGrid(occ),
        (int(free[i][1]), int(free[i][0])),
        (int(free[j][1]), int(free[j][0])),
    )


@settings(max_examples=300)
@given(small_grids())
def test_fewest_turns_matches_the_oracle_and_its_path_is_valid(case):
    grid, start, goal = case
    result = make_planner("astar-fewest-turns").plan(grid, start, goal)
    want = oracle(grid.occupied, start, goal, None)
    if want is None:
        assert result.status is PlanStatus.NO_PATH
        return
    assert result.ok
    assert tuple(result.cells[0]) == start and tuple(result.cells[-1]) == goal
    straight, diagonal, turns = step_counts(grid, result.cells)
    assert (exact_length(straight, diagonal), turns) == want
    assert count_turns(result.path) == turns
    assert result.cost == pytest.approx(straight + SQ2 * diagonal, abs=1e-12)


@settings(max_examples=300)
@given(small_grids(), st.sampled_from([0.0, 0.05, 0.3, 1.0, SQ2 - 1.0, 2.5, 10.0]))
def test_turn_cost_minimises_length_plus_weighted_turns_as_the_oracle(case, turn_cost):
    grid, start, goal = case
    result = make_planner("astar-turn-cost", turn_cost=turn_cost).plan(grid, start, goal)
    want = oracle(grid.occupied, start, goal, turn_cost)
    if want is None:
        assert result.status is PlanStatus.NO_PATH
        return
    assert result.ok
    assert tuple(result.cells[0]) == start and tuple(result.cells[-1]) == goal
    straight, diagonal, turns = step_counts(grid, result.cells)
    weight = decimal.Decimal(turn_cost)
    got = exact_length(straight, diagonal) + weight * turns
    best = want[0] + weight * want[1]
    assert abs(got - best) <= decimal.Decimal("1e-9")


@given(small_grids(max_side=14))
def test_shortest_as_dijkstra_and_never_more_turns_than_improved(case):
    grid, start, goal = case
    fewest = make_planner("astar-fewest-turns").plan(grid, start, goal)
    improved = make_planner("astar-improved").plan(grid, start, goal)
    reference = make_planner("dijkstra").plan(grid, start, goal)
    assert fewest.status is reference.status is improved.status
    if not fewest.ok:
        return
    assert fewest.cost == pytest.approx(reference.cost, abs=1e-9)
    assert count_turns(fewest.path) <= count_turns(improved.path)
    assert count_turns(fewest.path) <= count_turns(reference.path)


@given(small_grids(max_side=14))
def test_a_turn_cost_never_lengthens_more_than_it_saves(case):
    grid, start, goal = case
    fewest = make_planner("astar-fewest-turns").plan(grid, start, goal)
    weighted = make_planner("astar-turn-cost", turn_cost=2.0).plan(grid, start, goal)
    assert weighted.status is fewest.status
    if fewest.ok:
        saved = count_turns(fewest.path) - count_turns(weighted.path)
        assert weighted.cost >= fewest.cost - 1e-9
        assert weighted.cost - fewest.cost <= 2.0 * saved + 1e-9
    zero = make_planner("astar-turn-cost", turn_cost=0.0).plan(grid, start, goal)
    if fewest.ok:
        assert zero.cost == pytest.approx(fewest.cost, abs=1e-9)
        assert count_turns(zero.path) == count_turns(fewest.path)


def test_fewest_turns_on_fresh_seeded_warehouse_and_random_grids():
    """Grids generated here, with seeds the planner was never tuned on: the oracle agrees."""
    rng = np.random.default_rng(20260514)
    grids = [warehouse_grid(WarehouseGridSpec(24, 17, block_length=6, cross_aisle=2))]
    grids += [random_grid(18, 14, 0.25, np.random.default_rng(s)) for s in (9001, 9002, 9003)]
    planner = make_planner("astar-fewest-turns")
    checked = 0
    for grid in grids:
        free = np.argwhere(~grid.occupied)
        for _ in range(6):
            (ay, ax), (by, bx) = free[rng.integers(len(free), size=2)]
            a, b = (int(ax), int(ay)), (int(bx), int(by))
            want = oracle(grid.occupied, a, b, None)
            got = planner.plan(grid, a, b)
            if want is None:
                assert got.status is PlanStatus.NO_PATH
                continue
            straight, diagonal, turns = step_counts(grid, got.cells)
            assert (exact_length(straight, diagonal), turns) == want
            checked += 1
    assert checked >= 15


def test_an_open_field_takes_one_turn_where_improved_takes_more():
    grid = OccupancyGrid(np.zeros((20, 40), dtype=bool))
    fewest = make_planner("astar-fewest-turns").plan(grid, (0, 0), (39, 13))
    assert fewest.cost == pytest.approx(26 + 13 * SQ2)
    assert count_turns(fewest.path) == 1


def v_grid(resolution: float = 1.0) -> OccupancyGrid:
    """9 x 5 cells with (4, 0) blocked: from (0, 0) to (8, 0) the shortest way steps up round
    the block and down again (6 + 2 sqrt2, 2 turns); a V of diagonals turns once (8 sqrt2)."""
    occ = np.zeros((5, 9), dtype=bool)
    occ[0, 4] = True
    return OccupancyGrid(occ, resolution)


def test_a_high_turn_cost_takes_a_longer_way_with_fewer_turns():
    grid = v_grid()
    short = make_planner("astar-fewest-turns").plan(grid, (0, 0), (8, 0))
    assert short.cost == pytest.approx(6 + 2 * SQ2) and count_turns(short.path) == 2
    # 6 + 2 sqrt2 + 2 * 3 = 14.83 against 8 sqrt2 + 3 = 14.31.
    v = make_planner("astar-turn-cost", turn_cost=3.0).plan(grid, (0, 0), (8, 0))
    assert v.cost == pytest.approx(8 * SQ2) and count_turns(v.path) == 1
    assert tuple(v.cells[4]) == (4, 4)
    cheap = make_planner("astar-turn-cost", turn_cost=0.3).plan(grid, (0, 0), (8, 0))
    assert cheap.cost == pytest.approx(short.cost)


def test_turn_cost_is_in_metres_so_resolution_scales_it():
    # At 0.1 m a cell, 0.3 m per turn weighs as 3 cells: the V again.
    fine = make_planner("astar-turn-cost", turn_cost=0.3).plan(v_grid(0.1), (0, 0), (8, 0))
    assert count_turns(fine.path) == 1 and fine.cost == pytest.approx(0.8 * SQ2)


@pytest.mark.parametrize(
    ("start", "goal", "status"),
    [
        ((0, 0), (3, 0), PlanStatus.OK),
        ((1, 1), (3, 0), PlanStatus.START_OCCUPIED),
        ((0, 0), (1, 1), PlanStatus.GOAL_OCCUPIED),
        ((-1, 0), (3, 0), PlanStatus.OUT_OF_BOUNDS),
        ((0, 0), (3, 3), PlanStatus.NO_PATH),
    ],
)
@pytest.mark.parametrize("name", ["astar-fewest-turns", "astar-turn-cost"])
def test_every_status(name, start, goal, status):
    occ = np.zeros((4, 4), dtype=bool)
    occ[1, 1] = True
    occ[2, :] = True
    result = make_planner(name).plan(OccupancyGrid(occ), start, goal)
    assert result.status is status
    if not result.ok:
        assert len(result.cells) == 0 and math.isinf(result.cost)


def test_start_is_goal_and_budget_and_four_connectivity():
    grid = OccupancyGrid(np.zeros((30, 30), dtype=bool))
    same = make_planner("astar-fewest-turns").plan(grid, (4, 4), (4, 4))
    assert same.ok and same.cost == 0.0 and len(same.cells) == 1
    budget = make_planner("astar-fewest-turns", max_expansions=5).plan(grid, (0, 0), (29, 17))
    assert budget.status is PlanStatus.BUDGET and budget.expansions == 5
    four = make_planner("astar-fewest-turns", connectivity=4).plan(grid, (0, 0), (29, 17))
    assert four.cost == 46.0 and count_turns(four.path) == 1
    step_counts(grid, four.cells)


def test_kernel_asks_for_a_larger_heap_and_the_wrapper_retries():
    occ = np.zeros((30, 30), dtype=np.uint8)
    occ.setflags(write=False)
    *_, status = turn_search_kernel(occ, 0, 0, 29, 17, 0.0, False, True, 0, 4)
    assert status == 3
    grid = OccupancyGrid(occ.astype(bool))
    r = turn_search(grid, (0, 0), (29, 17), TurnSearchConfig(weighted=False))
    assert r.ok and count_turns(r.path) == 1


def test_exact_length_comparison():
    # 99 + 70 sqrt2 = 197.9949..., 198 + 0 sqrt2: a near tie the integers still order.
    assert length_cmp(99, 70, 198, 0) == -1
    assert length_cmp(198, 0, 99, 70) == 1
    assert length_cmp(3, 2, 3, 2) == 0
    assert length_cmp(0, 1, 1, 0) == 1
    assert length_cmp(5, 0, 0, 4) == -1
    for a1, b1, a2, b2 in itertools.product(range(6), repeat=4):
        want = (a1 + b1 * SQ2 > a2 + b2 * SQ2) - (a1 + b1 * SQ2 < a2 + b2 * SQ2)
        assert length_cmp(a1, b1, a2, b2) == want


def test_registry_parameters_and_their_errors():
    assert not make_planner("astar-fewest-turns").config.weighted
    with pytest.raises(UnknownPlannerError, match="'astar-fewest-turns' has no parameter 'turn_"):
        make_planner("astar-fewest-turns", turn_cost=1.0)
    with pytest.raises(UnknownPlannerError, match="no parameter 'weighted'"):
        make_planner("astar-turn-cost", weighted=False)
    assert make_planner("astar-turn-cost").config.turn_cost == 1.0
    assert make_planner("astar-turn-cost", turn_cost=0.25).config.turn_cost == 0.25
    for bad in (-1.0, math.inf, math.nan, "fast", True):
        with pytest.raises(UnknownPlannerError, match="'astar-turn-cost': turn_cost must be"):
            make_planner("astar-turn-cost", turn_cost=bad)
    with pytest.raises(UnknownPlannerError, match="no parameter 'alpha'"):
        make_planner("astar-turn-cost", alpha=0.5)
    with pytest.raises(UnknownPlannerError, match="no parameter 'turn_cost'"):
        make_planner("astar-improved", turn_cost=1.0)


@pytest.mark.parametrize(
    "scen", ["warehouse-10-20-10-2-1-random-1.scen", "warehouse-20-40-10-2-2-random-1.scen"]
)
def test_fewest_turns_is_optimal_on_movingai_benchmarks(scen):
    entries = load_scen(DATA / scen)[::25]
    grid = load_movingai(DATA / entries[0].map_name)
    fewest = make_planner("astar-fewest-turns")
    improved = make_planner("astar-improved")
    for e in entries:
        a, b = grid.from_top_left(*e.start), grid.from_top_left(*e.goal)
        r = fewest.plan(grid, a, b)
        assert r.ok and abs(r.cost - e.optimal_length) <= 1e-6, (e.start, e.goal, r.cost)
        assert count_turns(r.path) <= count_turns(improved.plan(grid, a, b).path)
