"""The compiled (numba) kernel of the search over (cell, heading): shortest paths that turn least.

A state is a cell and the heading of the move that entered it (one of the eight moves, or
none at the start). A path's cost is the triple (straight moves, diagonal moves, turns), all
integers, where a turn is a move in another direction than the one before (the first move
turns nothing), the same vertices :func:`planners.metrics.count_turns` counts on the cells.

Two orders on costs, one search:

- lexicographic: length first, then turns. Lengths ``a + b*sqrt(2)`` are compared exactly
  from the integers (:func:`length_cmp`), so "shortest" never depends on rounding;
- weighted: ``length + w * turns`` (``w`` in cells per turn) within a relative
  :data:`KEY_TIE`, ties then by the lexicographic order.

:mod:`planners.turn_search` builds the configuration and the result around it.
"""

from __future__ import annotations

import math

import numba
import numpy as np

SQRT2 = math.sqrt(2.0)
#: Headings are the eight moves 0..7; this one is the start's, which has none.
NO_HEADING = 8
HEADINGS = 9
#: Weighted keys within this fraction of their size count as equal. Each key is computed
#: afresh from integers, so its rounding error is a few ulp (about 1e-16 of it).
KEY_TIE = 1e-12


@numba.njit(cache=True, inline="always")
def length_cmp(a1: int, b1: int, a2: int, b2: int) -> int:
    """Sign of ``(a1 + b1*sqrt2) - (a2 + b2*sqrt2)``, exactly.

    With ``da = a1 - a2`` and ``db = b1 - b2`` of opposite signs the sign is that of
    ``da`` when ``da**2 > 2 * db**2``; the two are never equal, as sqrt(2) is irrational, and
    the squares of counts below 2**31 fit an int64.
    """
    da = np.int64(a1) - np.int64(a2)
    db = np.int64(b1) - np.int64(b2)
    if da == 0 and db == 0:
        return 0
    if db == 0 or (da != 0 and (da > 0) == (db > 0)):
        return 1 if da > 0 else -1
    if da == 0:
        return 1 if db > 0 else -1
    sign_a = 1 if da > 0 else -1
    return sign_a if da * da > 2 * db * db else -sign_a


@numba.njit(cache=True, inline="always")
def cost_before(
    a1: int, b1: int, t1: int, a2: int, b2: int, t2: int, w: float, weighted: bool
) -> int:
    """-1, 0 or 1 as cost 1 comes before, ties with or comes after cost 2 in the search's order."""
    if weighted:
        k1 = a1 + b1 * SQRT2 + w * t1
        k2 = a2 + b2 * SQRT2 + w * t2
        tol = KEY_TIE * (1.0 + abs(k1))
        if k1 < k2 - tol:
            return -1
        if k1 > k2 + tol:
            return 1
    c = length_cmp(a1, b1, a2, b2)
    if c != 0:
        return c
    if t1 == t2:
        return 0
    return 1 if t1 > t2 else -1


@numba.njit(cache=True, inline="always")
def turns_bound(x: int, y: int, hd: int, gx: int, gy: int, n_moves: int) -> int:
    """A lower bound on the turns left from (x, y) entered with heading ``hd``: 0 when the goal
    lies straight ahead (anywhere on one of the move rays, without a heading), else 1.

    Admissible in both orders (any path to a goal off the ray turns), and consistent: a
    straight move keeps the ray, and a turning move pays the 1 it can remove.
    """
    dx = gx - x
    dy = gy - y
    if dx == 0 and dy == 0:
        return 0
    if hd == NO_HEADING:
        if dx == 0 or dy == 0:
            return 0
        return 0 if n_moves == 8 and abs(dx) == abs(dy) else 1
    mx = (1, -1, 0, 0, 1, 1, -1, -1)[hd]
    my = (0, 0, 1, -1, 1, -1, 1, -1)[hd]
    if mx == 0:
        return 0 if dx == 0 and dy * my > 0 else 1
    if my == 0:
        return 0 if dy == 0 and dx * mx > 0 else 1
    return 0 if dx * mx > 0 and dx * mx == dy * my else 1


@numba.njit(cache=True)
def turn_search_kernel(
    occ: np.ndarray,
    sx: int,
    sy: int,
    gx: int,
    gy: int,
    w: float,
    weighted: bool,
    diagonal: bool,
    budget: int,
    capacity: int,
) -> tuple[np.ndarray, int, int, int, int, np.ndarray, int]:
    """Run the search; return (path node ids goal->start, straight moves, diagonal moves,
    turns, expansions, visited cells, status).

    A* on a binary heap with lazy deletion. The heuristic is the octile distance as
    (straight, diagonal) counts, ``(max - min, min)``, and :func:`turns_bound`; both are
    consistent, so a state is closed once. Heap order: f in the search's order, then smaller
    h (the deeper entry). One function for the same reason as the grid search kernel: the
    heap is six arrays that every expansion reads and writes.

    The grid is padded with a blocked border. Per state only the parent's heading is kept (the
    parent's cell is one step back along the state's own heading), 0 meaning unseen, so the
    cost arrays can stay uninitialised. The heap has a fixed ``capacity``; status 3 asks for a
    retry with more. Otherwise status is 0 found, 1 no path, 2 budget exhausted.
    """
    height, width = occ.shape
    stride = width + 2
    n = (height + 2) * stride
    blocked = np.ones(n, np.uint8)
    for y in range(height):
        row = (y + 1) * stride + 1
        for x in range(width):
            blocked[row + x] = occ[y, x]
    n_states = n * HEADINGS
    closed = np.zeros(n_states, np.uint8)
    # 1 + the parent's heading; 0 not reached yet; HEADINGS + 1 the start.
    prev = np.zeros(n_states, np.uint8)
    ga = np.empty(n_states, np.int32)
    gb = np.empty(n_states, np.int32)
    gt = np.empty(n_states, np.int32)
    ddx = np.array([1, -1, 0, 0, 1, 1, -1, -1])
    ddy = np.array([0, 0, 1, -1, 1, -1, 1, -1])
    offs = ddy * stride + ddx
    side_a = np.array([0, 0, 0, 0, 1, 1, -1, -1])
    side_b = np.array([0, 0, 0, 0, stride, -stride, stride, -stride])
    n_moves = 8 if diagonal else 4

    hfa = np.empty(capacity, np.int64)
    hfb = np.empty(capacity, np.int64)
    hft = np.empty(capacity, np.int64)
    hh = np.empty(capacity, np.float64)
    hs = np.empty(capacity, np.int64)

    start = ((sy + 1) * stride + sx + 1) * HEADINGS + NO_HEADING
    goal = (gy + 1) * stride + gx + 1
    ga[start] = 0
    gb[start] = 0
    gt[start] = 0
    prev[start] = HEADINGS + 1
    dx0 = abs(sx - gx)
    dy0 = abs(sy - gy)
    lo0 = min(dx0, dy0)
    if diagonal:
        hfa[0] = max(dx0, dy0) - lo0
        hfb[0] = lo0
    else:
        hfa[0] = dx0 + dy0
        hfb[0] = 0
    hft[0] = turns_bound(sx, sy, NO_HEADING, gx, gy, n_moves)
    hh[0] = 0.0
    hs[0] = start
    size = 1
    expansions = 0
    status = 1
    found = -1
    while size > 0:
        state = hs[0]
        size -= 1
        if size > 0:
            la, lb, lt, lh, ls = hfa[size], hfb[size], hft[size], hh[size], hs[size]
            i = 0
            while True:
                child = 2 * i + 1
                if child >= size:
                    break
                right = child + 1
                if right < size:
                    c = cost_before(
                        hfa[right], hfb[right], hft[right],
                        hfa[child], hfb[child], hft[child], w, weighted,
                    )  # fmt: skip
                    if c < 0 or (c == 0 and hh[right] < hh[child]):
                        child = right
                c = cost_before(hfa[child], hfb[child], hft[child], la, lb, lt, w, weighted)
                if c > 0 or (c == 0 and hh[child] >= lh):
                    break
                hfa[i], hfb[i], hft[i], hh[i], hs[i] = (
                    hfa[child], hfb[child], hft[child], hh[child], hs[child]
                )  # fmt: skip
                i = child
            hfa[i], hfb[i], hft[i], hh[i], hs[i] = la, lb, lt, lh, ls
        if closed[state]:
            continue
        closed[state] = 1
        expansions += 1
        node = state // HEADINGS
        hd = state - node * HEADINGS
        if node == goal:
            status = 0
            found = state
            break
        if budget > 0 and expansions >= budget:
            status = 2
            break
        a0 = ga[state]
        b0 = gb[state]
        t0 = gt[state]
        x = node % stride - 1
        y = node // stride - 1
        for m in range(n_moves):
            nb = node + offs[m]
            if blocked[nb]:
                continue
            ca = a0
            cb = b0
            if m >= 4:
                if blocked[node + side_a[m]] or blocked[node + side_b[m]]:
                    continue
                cb += 1
            else:
                ca += 1
            ct = t0 + (1 if hd != NO_HEADING and m != hd else 0)
            ns = nb * HEADINGS + m
            if closed[ns]:
                continue
            if prev[ns] != 0 and (
                cost_before(ca, cb, ct, ga[ns], gb[ns], gt[ns], w, weighted) >= 0
            ):
                continue
            ga[ns] = ca
            gb[ns] = cb
            gt[ns] = ct
            prev[ns] = hd + 1
            nx = x + ddx[m]
            ny = y + ddy[m]
            ex = abs(nx - gx)
            ey = abs(ny - gy)
            lo = min(ex, ey)
            if diagonal:
                ha = max(ex, ey) - lo
                hb = lo
            else:
                ha = ex + ey
                hb = 0
            fa = ca + ha
            fb = cb + hb
            ft = ct + turns_bound(nx, ny, m, gx, gy, n_moves)
            fh = ha + hb * SQRT2
            if size == capacity:
                status = 3
                break
            i = size
            while i > 0:
                up = (i - 1) >> 1
                c = cost_before(fa, fb, ft, hfa[up], hfb[up], hft[up], w, weighted)
                if c > 0 or (c == 0 and fh >= hh[up]):
                    break
                hfa[i], hfb[i], hft[i], hh[i], hs[i] = hfa[up], hfb[up], hft[up], hh[up], hs[up]
                i = up
            hfa[i], hfb[i], hft[i], hh[i], hs[i] = fa, fb, ft, fh, ns
            size += 1
        if status == 3:
            break
    visited = np.zeros((height, width), np.bool_)
    for y in range(height):
        row = (y + 1) * stride + 1
        for x in range(width):
            base = (row + x) * HEADINGS
            for k in range(HEADINGS):
                if closed[base + k]:
                    visited[y, x] = True
                    break
    if status != 0:
        return np.empty(0, np.int64), 0, 0, 0, expansions, visited, status
    count = 1
    state = found
    while state % HEADINGS != NO_HEADING:
        node = state // HEADINGS
        hd = state - node * HEADINGS
        state = (node - offs[hd]) * HEADINGS + prev[state] - 1
        count += 1
    path = np.empty(count, np.int64)
    state = found
    for i in range(count):
        node = state // HEADINGS
        path[i] = (node // stride - 1) * width + (node % stride - 1)
        hd = state - node * HEADINGS
        if hd != NO_HEADING:
            state = (node - offs[hd]) * HEADINGS + prev[state] - 1
    return path, int(ga[found]), int(gb[found]), int(gt[found]), expansions, visited, status
