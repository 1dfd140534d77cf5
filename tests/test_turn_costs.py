"""The turn search's cost order and heuristic, and its dominance pruning on the 4-grid,
against a brute-force Dijkstra over (cell, heading) that may start with a heading."""

from __future__ import annotations

import decimal
import heapq
import itertools
import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from planners.registry import make_planner
from planners.turn_costs import NO_HEADING, cost_key, heuristic, length_cmp, order
from planners.types import PlanStatus
from worlds.grid import OccupancyGrid

CTX = decimal.Context(prec=60)
DSQ2 = CTX.sqrt(decimal.Decimal(2))
#: The kernel's move numbering: move m is the step (MOVE_X[m], MOVE_Y[m]).
MOVE_X = (1, -1, 0, 0, 1, 1, -1, -1)
MOVE_Y = (0, 0, 1, -1, 1, -1, 1, -1)
WEIGHTS = [0.0, 0.05, 0.3, 1.0, math.sqrt(2.0) - 1.0, 2.0 - math.sqrt(2.0), 2.5, 10.0]


def exact_key(straight: int, diagonal: int, turns: int, w: float | None) -> tuple:
    """The order of the search in Decimal: (length, turns), or weighted key first."""
    length = CTX.add(decimal.Decimal(straight), CTX.multiply(DSQ2, diagonal))
    if w is None:
        return (length, turns)
    return (CTX.add(length, CTX.multiply(decimal.Decimal(w), turns)), length, turns)


def brute_force(
    occ: np.ndarray,
    start: tuple[int, int],
    heading: int,
    goal: tuple[int, int],
    w: float | None,
    n_moves: int,
) -> tuple | None:
    """The least exact key of a path from ``start`` entered with ``heading`` (NO_HEADING for
    none) to ``goal``, by plain Dijkstra with heapq over (cell, last move), or None."""
    h, wd = occ.shape

    def free(x: int, y: int) -> bool:
        return 0 <= x < wd and 0 <= y < h and not occ[y, x]

    done = set()
    order_no = itertools.count()
    heap = [(exact_key(0, 0, 0, w), next(order_no), (0, 0, 0), start, heading)]
    while heap:
        key, _, (a, b, t), cell, hd = heapq.heappop(heap)
        if (cell, hd) in done:
            continue
        done.add((cell, hd))
        if cell == goal:
            return key
        for m in range(n_moves):
            dx, dy = MOVE_X[m], MOVE_Y[m]
            nx, ny = cell[0] + dx, cell[1] + dy
            if not free(nx, ny) or ((nx, ny), m) in done:
                continue
            if dx and dy and not (free(cell[0] + dx, cell[1]) and free(cell[0], cell[1] + dy)):
                continue
            cost = (a + (m < 4), b + (m >= 4), t + (hd != NO_HEADING and hd != m))
            heapq.heappush(heap, (exact_key(*cost, w), next(order_no), cost, (nx, ny), m))
    return None


def cost_to_go(side: int, goal: tuple[int, int], w: float | None, n_moves: int) -> dict:
    """The least exact key from every (cell, heading) of an empty ``side`` squared grid to
    ``goal``: Dijkstra backwards from the goal, whose states all cost nothing."""
    best: dict[tuple[tuple[int, int], int], tuple] = {}
    order_no = itertools.count()
    heap = [(exact_key(0, 0, 0, w), next(order_no), (0, 0, 0), goal, hd) for hd in range(9)]
    while heap:
        key, _, (a, b, t), cell, m = heapq.heappop(heap)
        if (cell, m) in best:
            continue
        best[(cell, m)] = key
        if m == NO_HEADING or m >= n_moves:
            continue
        # State (cell, m) is entered by move m from the cell behind it, in any heading.
        x, y = cell[0] - MOVE_X[m], cell[1] - MOVE_Y[m]
        if not (0 <= x < side and 0 <= y < side):
            continue
        for hd in range(9):
            if ((x, y), hd) not in best:
                cost = (a + (m < 4), b + (m >= 4), t + (hd != NO_HEADING and hd != m))
                heapq.heappush(heap, (exact_key(*cost, w), next(order_no), cost, (x, y), hd))
    return best


@settings(max_examples=12)
@given(
    st.one_of(st.sampled_from([None, *WEIGHTS]), st.floats(0.0, 20.0)),
    st.booleans(),
)
def test_heuristic_is_a_lower_bound_and_exact_without_obstacles_lexicographically(w, diagonal):
    """Every state within 6 cells of the goal, on an empty grid 4 cells wider each side."""
    reach, margin = 6, 4
    side = 2 * (reach + margin) + 1
    goal = (side // 2, side // 2)
    n_moves = 8 if diagonal else 4
    want = cost_to_go(side, goal, w, n_moves)
    for dx, dy in itertools.product(range(-reach, reach + 1), repeat=2):
        cell = (goal[0] - dx, goal[1] - dy)
        for hd in [*range(n_moves), NO_HEADING]:
            got = exact_key(*heuristic(dx, dy, hd, 0.0 if w is None else w, diagonal), w)
            exact = want[(cell, hd)]
            if w is None:
                assert got == exact, (dx, dy, hd)
            else:
                assert got[0] <= exact[0] + decimal.Decimal("1e-12"), (dx, dy, hd, w)


@settings(max_examples=300)
@given(
    st.tuples(st.integers(0, 60), st.integers(0, 60), st.integers(0, 9)),
    st.tuples(st.integers(0, 60), st.integers(0, 60), st.integers(0, 9)),
    st.sampled_from(WEIGHTS),
)
def test_order_is_the_weighted_key_then_length_then_turns(c1, c2, w):
    k1, k2 = cost_key(*c1, w), cost_key(*c2, w)
    got = order(k1, *c1, k2, *c2)
    e1, e2 = exact_key(*c1, w), exact_key(*c2, w)
    if abs(e1[0] - e2[0]) > decimal.Decimal("1e-9"):
        assert got == (1 if e1[0] > e2[0] else -1)
    else:
        want_length = length_cmp(c1[0], c1[1], c2[0], c2[1])
        assert got == (want_length or (c1[2] > c2[2]) - (c1[2] < c2[2]))
    assert order(k2, *c2, k1, *c1) == -got


@st.composite
def four_grid_cases(draw, max_side: int = 10):
    """A random grid, two free cells on it, and a turn cost (None for fewest turns)."""
    w = draw(st.integers(1, max_side))
    h = draw(st.integers(1, max_side))
    density = draw(st.sampled_from([0.0, 0.15, 0.3, 0.45]))
    occ = np.random.default_rng(draw(st.integers(0, 2**32 - 1))).random((h, w)) < density
    free = np.argwhere(~occ)
    if len(free) == 0:
        occ[0, 0] = False
        free = np.array([[0, 0]])
    i, j = draw(st.integers(0, len(free) - 1)), draw(st.integers(0, len(free) - 1))
    start = (int(free[i][1]), int(free[i][0]))
    goal = (int(free[j][1]), int(free[j][0]))
    return OccupancyGrid(occ), start, goal, draw(st.sampled_from([None, *WEIGHTS]))


@settings(max_examples=300)
@given(four_grid_cases())
def test_four_connected_paths_are_optimal_as_brute_force(case):
    grid, start, goal, w = case
    if w is None:
        planner = make_planner("astar-fewest-turns", connectivity=4)
    else:
        planner = make_planner("astar-turn-cost", connectivity=4, turn_cost=w)
    result = planner.plan(grid, start, goal)
    want = brute_force(grid.occupied, start, NO_HEADING, goal, w, 4)
    if want is None:
        assert result.status is PlanStatus.NO_PATH
        return
    cells = result.cells.tolist()
    steps = [(x1 - x0, y1 - y0) for (x0, y0), (x1, y1) in itertools.pairwise(cells)]
    assert all(abs(dx) + abs(dy) == 1 and grid.is_free((x, y)) for (dx, dy), (x, y) in
               zip(steps, cells[1:], strict=True))  # fmt: skip
    turns = sum(s != r for s, r in itertools.pairwise(steps))
    got = exact_key(len(steps), 0, turns, w)
    if w is None:
        assert got == want
    else:
        assert abs(got[0] - want[0]) <= decimal.Decimal("1e-9")
