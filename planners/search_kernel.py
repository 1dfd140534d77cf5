"""The compiled (numba) kernel of the grid search, cached to disk, and its two inlined helpers.

:mod:`planners.grid_search` builds the configuration and the result around it; this module
holds only what runs per expanded node.
"""

from __future__ import annotations

import math

import numba
import numpy as np

SQRT2 = math.sqrt(2.0)
#: f values within this count as equal: sums of unit and sqrt(2) steps differ by rounding.
F_TIE = 1e-9
#: A route to a node must be cheaper by more than this to replace the one it has.
G_IMPROVE = 1e-12
#: The cross-track distance is weighed this far below h in the depth tie key (after
#: dividing by the grid's squared size), so it only orders nodes of equal h.
CROSS_TRACK_WEIGHT = 1e-5
#: Most distinct reduced step costs the bucket queue keeps before asking for the heap: the
#: octile heuristic on the 8-grid makes a handful, so more means an inconsistent heuristic.
MAX_CLASSES = 24


@numba.njit(cache=True, inline="always")
def heuristic(x: int, y: int, gx: int, gy: int, sx: int, sy: int, kind: int, alpha: float) -> float:
    """h of cell (x, y) toward the goal (gx, gy) by ``Heuristic`` value ``kind``; the angle
    heuristic also needs the start (sx, sy) and its weight ``alpha``."""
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
def before(fa: float, ta: float, fb: float, tb: float) -> bool:
    """Heap order: smaller f first (f within F_TIE counts as equal), then smaller tie key."""
    if fa < fb - F_TIE:
        return True
    if fa > fb + F_TIE:
        return False
    return ta < tb


@numba.njit(cache=True, inline="always")
def put(
    hf: np.ndarray, ht: np.ndarray, hn: np.ndarray, i: int, f: float, t: float, node: int
) -> None:
    """Write heap entry i: its f, tie key and node (the heap keeps them in three arrays)."""
    hf[i] = f
    ht[i] = t
    hn[i] = node


@numba.njit(cache=True)
def search_kernel(
    occ: np.ndarray,
    sx: int,
    sy: int,
    gx: int,
    gy: int,
    kind: int,
    tie: int,
    diagonal: bool,
    alpha: float,
    budget: int,
    reopen: bool,
    buckets: bool,
    capacity: int,
) -> tuple[np.ndarray, float, int, np.ndarray, int]:
    """Run the search; return (path node ids goal->start, cost, expansions, closed, status).

    One function on purpose: the open lists (heap, FIFOs, tie LIFO) are a dozen arrays and
    counters that every expansion reads and writes; split into compiled helpers, each push
    and pop would pass them all in and hand the counters back, and the inner loop is what
    makes the search fast (helpers that need nothing back, h, the heap order and a heap write,
    are inlined).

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
    xt_scale = CROSS_TRACK_WEIGHT / (float(width + height) ** 2 + 1.0)
    n_moves = 8 if diagonal else 4
    use_stack = tie == 2 and not reopen

    start = (sy + 1) * stride + sx + 1
    goal = (gy + 1) * stride + gx + 1
    heap_cap = 1 if buckets else capacity
    hf = np.empty(heap_cap, np.float64)
    ht = np.empty(heap_cap, np.float64)
    hn = np.empty(heap_cap, np.int32)
    n_rows = MAX_CLASSES if buckets else 1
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
    fnode = heuristic(sx, sy, gx, gy, sx, sy, kind, alpha)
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
        put(hf, ht, hn, 0, fnode, 0.0, start)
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
                    or before(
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
                    if right < size and before(hf[right], ht[right], hf[child], ht[child]):
                        child = right
                    if not before(hf[child], ht[child], lf, lt):
                        break
                    put(hf, ht, hn, i, hf[child], ht[child], hn[child])
                    i = child
                put(hf, ht, hn, i, lf, lt, ln)
        gn = g[node]
        x = node % stride - 1
        y = node // stride - 1
        if closed[node]:
            if not reopen:
                continue
            if fnode > gn + heuristic(x, y, gx, gy, sx, sy, kind, alpha) + F_TIE:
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
            if cand >= g[nb] - G_IMPROVE:
                continue
            if closed[nb]:
                if not reopen:
                    continue
                closed[nb] = 0
            g[nb] = cand
            parent[nb] = node
            nx = x + ddx[m]
            ny = y + ddy[m]
            h = heuristic(nx, ny, gx, gy, sx, sy, kind, alpha)
            t = 0.0
            if tie == 1:
                t = abs((nx - sx) * uy - (ny - sy) * ux) + h * h_scale
            elif tie == 2:
                t = h + abs((nx - sx) * uy - (ny - sy) * ux) * xt_scale
            fn = cand + h
            if use_stack and fn <= fnode + F_TIE:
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
                while j < classes and abs(q_cost[j] - step) > F_TIE:
                    j += 1
                if j == classes:
                    if classes == MAX_CLASSES:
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
                if not before(fn, t, hf[up], ht[up]):
                    break
                put(hf, ht, hn, i, hf[up], ht[up], hn[up])
                i = up
            put(hf, ht, hn, i, fn, t, nb)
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
