"""One grid search that is A* and Dijkstra both, parameterised by heuristic and tie-break.

The search runs on an 8-connected grid without corner cutting (a diagonal step needs both
orthogonal neighbours free; the MovingAI convention) or a 4-connected one. The open list is
an indexed binary heap with decrease-key, compiled with numba (cached to disk).
"""

from __future__ import annotations

import enum
import functools
import math
import time
from dataclasses import dataclass

import numba
import numpy as np

from planners.types import PlanResult, PlanStatus
from worlds.grid import Cell, OccupancyGrid

SQRT2 = math.sqrt(2.0)
_EPS = 1e-9


class Heuristic(enum.IntEnum):
    """h(x) to the goal: eqs. (2), (3), (4) of the paper, zero for Dijkstra, eq. (6) literally."""

    ZERO = 0
    MANHATTAN = 1
    EUCLIDEAN = 2
    OCTILE = 3
    PAPER_ANGLE = 4


class TieBreak(enum.IntEnum):
    """Order among open nodes of equal f.

    ``CROSS_TRACK`` is the paper's "draw" rule read literally: nearest the start-goal line
    first, then smaller h. ``DEPTH_CROSS_TRACK`` puts smaller h (the deeper node) first and
    uses the line only among equal h; on our maps it turns less, since hugging the line on
    an 8-grid makes staircases. With the bucket queue the order holds among the queue heads
    and successors that keep f; within one bucket nodes leave in arrival order.
    """

    NONE = 0
    CROSS_TRACK = 1
    DEPTH_CROSS_TRACK = 2


HEURISTIC_NAMES = {
    "zero": Heuristic.ZERO,
    "manhattan": Heuristic.MANHATTAN,
    "euclidean": Heuristic.EUCLIDEAN,
    "octile": Heuristic.OCTILE,
    "paper-angle": Heuristic.PAPER_ANGLE,
}
TIE_BREAK_NAMES = {
    "none": TieBreak.NONE,
    "cross-track": TieBreak.CROSS_TRACK,
    "depth-cross-track": TieBreak.DEPTH_CROSS_TRACK,
}


@dataclass(frozen=True)
class SearchConfig:
    """The parameters that make one grid search a particular planner.

    ``alpha`` weighs the paper's angle heuristic (eq. 5); ``max_expansions`` of 0 means no
    budget. ``reopen`` puts closed nodes back on the open list when a cheaper route reaches
    them, which keeps an admissible but inconsistent heuristic (eq. 6) optimal.
    """

    heuristic: Heuristic = Heuristic.OCTILE
    tie_break: TieBreak = TieBreak.DEPTH_CROSS_TRACK
    connectivity: int = 8
    alpha: float = 0.5
    max_expansions: int = 0
    reopen: bool = False

    def __post_init__(self) -> None:
        if self.connectivity not in (4, 8):
            raise ValueError(f"connectivity must be 4 or 8, got {self.connectivity}")
        if not 0.0 <= self.alpha <= 1.0:
            raise ValueError(f"alpha must lie in [0, 1], got {self.alpha}")
        if self.max_expansions < 0:
            raise ValueError(f"max_expansions must be >= 0, got {self.max_expansions}")


#: Heuristics consistent on the 8-grid with finitely many reduced step costs: bucket queue.
_CONSISTENT = frozenset({Heuristic.ZERO, Heuristic.OCTILE})


@numba.njit(cache=True, inline="always")
def _heuristic(x, y, gx, gy, sx, sy, kind, alpha):
    dx = abs(x - gx)
    dy = abs(y - gy)
    if kind == 0:
        return 0.0
    if kind == 1:
        return float(dx + dy)
    if kind == 2:
        return math.sqrt(float(dx * dx + dy * dy))
    lo = min(dx, dy)
    octile = float(dx + dy) + (SQRT2 - 2.0) * lo
    if kind == 3:
        return octile
    ux = gx - sx
    uy = gy - sy
    vx = x - sx
    vy = y - sy
    if vx == 0 and vy == 0:
        return 0.0
    theta = math.atan2(abs(ux * vy - uy * vx), ux * vx + uy * vy)
    return alpha * theta * octile


@numba.njit(cache=True, inline="always")
def _before(fa, ta, fb, tb):
    """Heap order: smaller f first (f within 1e-9 counts as equal), then smaller tie key."""
    if fa < fb - 1e-9:
        return True
    if fa > fb + 1e-9:
        return False
    return ta < tb


#: Most distinct reduced step costs the bucket queue keeps before asking for the heap.
_MAX_CLASSES = 24


@numba.njit(cache=True)
def _search_kernel(
    occ, sx, sy, gx, gy, kind, tie, diagonal, alpha, budget, reopen, buckets, capacity
):
    """Run the search; return (path node ids goal->start, cost, expansions, closed, status).

    The grid is padded with a blocked border so neighbours need no bounds checks. Stale
    open entries are skipped when popped (lazy deletion). The open list is one of:

    - a binary heap on (f, tie key), for any heuristic;
    - with ``buckets``, one FIFO per distinct reduced step cost c + h(child) - h(parent).
      With a consistent heuristic (zero, octile) there are only a handful of those, each
      FIFO receives keys in non-decreasing order, and the minimum is the least FIFO head:
      an exact priority queue in O(1) per operation. Equal f at the heads goes by tie key.

    With the depth tie-break, a successor whose f equals the f being expanded (the minimum)
    goes on a LIFO and is expanded before the open list is touched again: the deepest tie
    first. Arrays have a fixed ``capacity`` (growing them in the loop is slow); status 3 asks
    for a retry with more, status 4 for the heap (too many cost classes). Otherwise status
    is 0 found, 1 no path, 2 budget exhausted.
    """
    height, width = occ.shape
    stride = width + 2
    n = (height + 2) * stride
    blocked = np.ones(n, np.uint8)
    for y in range(height):
        row = (y + 1) * stride + 1
        for x in range(width):
            blocked[row + x] = occ[y, x]
    closed = np.zeros(n, np.uint8)
    g = np.full(n, np.inf)
    parent = np.empty(n, np.int32)
    ddx = np.array([1, -1, 0, 0, 1, 1, -1, -1])
    ddy = np.array([0, 0, 1, -1, 1, -1, 1, -1])
    offs = ddy * stride + ddx
    # Orthogonal neighbours a diagonal step passes between (no corner cutting).
    side_a = np.array([0, 0, 0, 0, 1, 1, -1, -1])
    side_b = np.array([0, 0, 0, 0, stride, -stride, stride, -stride])
    ux = gx - sx
    uy = gy - sy
    # The tie key packs cross-track distance (an integer) and h below it ...
    h_scale = 1.0 / (4.0 * (width + height) + 4.0)
    # ... or h and, far below it, the cross-track distance.
    xt_scale = 1e-5 / (float(width + height) ** 2 + 1.0)
    n_moves = 8 if diagonal else 4
    use_stack = tie == 2 and not reopen

    start = (sy + 1) * stride + sx + 1
    goal = (gy + 1) * stride + gx + 1
    heap_cap = 1 if buckets else capacity
    hf = np.empty(heap_cap, np.float64)
    ht = np.empty(heap_cap, np.float64)
    hn = np.empty(heap_cap, np.int32)
    n_rows = _MAX_CLASSES if buckets else 1
    fifo_cap = capacity if buckets else 1
    qf = np.empty((n_rows, fifo_cap), np.float64)
    qt = np.empty((n_rows, fifo_cap), np.float64)
    qn = np.empty((n_rows, fifo_cap), np.int32)
    q_head = np.zeros(n_rows, np.int64)
    q_end = np.zeros(n_rows, np.int64)
    q_cost = np.empty(n_rows, np.float64)
    classes = 0
    stack = np.empty(n if use_stack else 1, np.int32)
    tie_node = np.empty(8, np.int32)
    tie_key = np.empty(8, np.float64)
    g[start] = 0.0
    parent[start] = -1
    fnode = _heuristic(sx, sy, gx, gy, sx, sy, kind, alpha)
    top = 0
    size = 0
    # The start goes on the LIFO so both open lists begin empty.
    if use_stack:
        stack[0] = start
        top = 1
    elif buckets:
        q_cost[0] = 0.0
        qf[0, 0] = fnode
        qt[0, 0] = 0.0
        qn[0, 0] = start
        q_end[0] = 1
        classes = 1
    else:
        hf[0] = fnode
        ht[0] = 0.0
        hn[0] = start
        size = 1
    expansions = 0
    status = 1
    while True:
        if top > 0:
            top -= 1
            node = stack[top]
        elif buckets:
            best = -1
            for j in range(classes):
                h_at = q_head[j]
                if h_at < q_end[j] and (
                    best < 0
                    or _before(
                        qf[j, h_at], qt[j, h_at], qf[best, q_head[best]], qt[best, q_head[best]]
                    )
                ):
                    best = j
            if best < 0:
                break
            h_at = q_head[best]
            node = qn[best, h_at]
            fnode = qf[best, h_at]
            q_head[best] = h_at + 1
        else:
            if size == 0:
                break
            node = hn[0]
            fnode = hf[0]
            size -= 1
            if size > 0:
                lf = hf[size]
                lt = ht[size]
                ln = hn[size]
                i = 0
                while True:
                    child = 2 * i + 1
                    if child >= size:
                        break
                    right = child + 1
                    if right < size and _before(hf[right], ht[right], hf[child], ht[child]):
                        child = right
                    if not _before(hf[child], ht[child], lf, lt):
                        break
                    hf[i] = hf[child]
                    ht[i] = ht[child]
                    hn[i] = hn[child]
                    i = child
                hf[i] = lf
                ht[i] = lt
                hn[i] = ln
        gn = g[node]
        x = node % stride - 1
        y = node // stride - 1
        if closed[node]:
            if not reopen:
                continue
            if fnode > gn + _heuristic(x, y, gx, gy, sx, sy, kind, alpha) + 1e-9:
                continue
        closed[node] = 1
        expansions += 1
        if node == goal:
            status = 0
            break
        if budget > 0 and expansions >= budget:
            status = 2
            break
        ties = 0
        for m in range(n_moves):
            nb = node + offs[m]
            if blocked[nb]:
                continue
            if m >= 4:
                if blocked[node + side_a[m]] or blocked[node + side_b[m]]:
                    continue
                cand = gn + SQRT2
            else:
                cand = gn + 1.0
            if cand >= g[nb] - 1e-12:
                continue
            if closed[nb]:
                if not reopen:
                    continue
                closed[nb] = 0
            g[nb] = cand
            parent[nb] = node
            nx = x + ddx[m]
            ny = y + ddy[m]
            h = _heuristic(nx, ny, gx, gy, sx, sy, kind, alpha)
            t = 0.0
            if tie == 1:
                t = abs((nx - sx) * uy - (ny - sy) * ux) + h * h_scale
            elif tie == 2:
                t = h + abs((nx - sx) * uy - (ny - sy) * ux) * xt_scale
            fn = cand + h
            if use_stack and fn <= fnode + 1e-9:
                # Keep this node's f-ties sorted by descending key: the best ends on top.
                j = ties
                while j > 0 and tie_key[j - 1] < t:
                    tie_key[j] = tie_key[j - 1]
                    tie_node[j] = tie_node[j - 1]
                    j -= 1
                tie_key[j] = t
                tie_node[j] = nb
                ties += 1
                continue
            if buckets:
                step = fn - fnode
                j = 0
                while j < classes and abs(q_cost[j] - step) > 1e-9:
                    j += 1
                if j == classes:
                    if classes == _MAX_CLASSES:
                        status = 4
                        break
                    q_cost[j] = step
                    classes += 1
                e = q_end[j]
                if e == capacity:
                    status = 3
                    break
                qf[j, e] = fn
                qt[j, e] = t
                qn[j, e] = nb
                q_end[j] = e + 1
                continue
            if size == capacity:
                status = 3
                break
            i = size
            while i > 0:
                up = (i - 1) >> 1
                if not _before(fn, t, hf[up], ht[up]):
                    break
                hf[i] = hf[up]
                ht[i] = ht[up]
                hn[i] = hn[up]
                i = up
            hf[i] = fn
            ht[i] = t
            hn[i] = nb
            size += 1
        if status >= 3:
            break
        for j in range(ties):
            stack[top] = tie_node[j]
            top += 1
    visited = np.empty((height, width), np.bool_)
    for y in range(height):
        row = (y + 1) * stride + 1
        for x in range(width):
            visited[y, x] = closed[row + x] != 0
    if status != 0:
        return np.empty(0, np.int64), math.inf, expansions, visited, status
    count = 0
    cur = goal
    while cur != -1:
        count += 1
        cur = parent[cur]
    path = np.empty(count, np.int64)
    cur = goal
    for i in range(count):
        path[i] = (cur // stride - 1) * width + (cur % stride - 1)
        cur = parent[cur]
    return path, g[goal], expansions, visited, status


@functools.cache
def warm_up() -> None:
    """Compile (or load from the disk cache) the kernel once, outside any timed region."""
    occ = np.zeros((2, 2), dtype=np.uint8)
    occ.setflags(write=False)
    _search_kernel(occ, 0, 0, 1, 1, 3, 2, True, 0.5, 0, False, True, 16)


def _empty_result(name: str, status: PlanStatus) -> PlanResult:
    none = np.empty((0, 2))
    return PlanResult(name, status, none.astype(np.int64), none, math.inf, 0, 0.0)


def grid_search(
    grid: OccupancyGrid, start: Cell, goal: Cell, config: SearchConfig, name: str = "search"
) -> PlanResult:
    """Plan from ``start`` to ``goal`` cells; failures come back as a status, not an error."""
    start = (int(start[0]), int(start[1]))
    goal = (int(goal[0]), int(goal[1]))
    if not (grid.in_bounds(start) and grid.in_bounds(goal)):
        return _empty_result(name, PlanStatus.OUT_OF_BOUNDS)
    if not grid.is_free(start):
        return _empty_result(name, PlanStatus.START_OCCUPIED)
    if not grid.is_free(goal):
        return _empty_result(name, PlanStatus.GOAL_OCCUPIED)
    warm_up()
    occ = grid.occupied.view(np.uint8)
    t0 = time.perf_counter()
    # Untouched pages of np.empty cost nothing, so start with room for every cell.
    capacity = (grid.width + 2) * (grid.height + 2) + 8
    # The literal draw rule orders all equal-f nodes by cross-track distance: heap only.
    buckets = (
        config.heuristic in _CONSISTENT
        and config.tie_break is not TieBreak.CROSS_TRACK
        and not config.reopen
    )
    while True:
        nodes, cost, expansions, expanded, code = _search_kernel(
            occ,
            start[0],
            start[1],
            goal[0],
            goal[1],
            int(config.heuristic),
            int(config.tie_break),
            config.connectivity == 8,
            float(config.alpha),
            int(config.max_expansions),
            bool(config.reopen),
            buckets,
            capacity,
        )
        if code == 3:
            capacity *= 4
        elif code == 4:
            buckets = False
        else:
            break
    elapsed = time.perf_counter() - t0
    if code != 0:
        status = PlanStatus.BUDGET if code == 2 else PlanStatus.NO_PATH
        empty = np.empty((0, 2))
        return PlanResult(
            name,
            status,
            empty.astype(np.int64),
            empty,
            math.inf,
            int(expansions),
            elapsed,
            expanded,
        )
    nodes = nodes[::-1]
    cells = np.stack([nodes % grid.width, nodes // grid.width], axis=1)
    return PlanResult(
        planner=name,
        status=PlanStatus.OK,
        cells=cells,
        path=grid.cell_to_world(cells),
        cost=float(cost) * grid.resolution,
        expansions=int(expansions),
        time_s=elapsed,
        expanded=expanded,
    )
