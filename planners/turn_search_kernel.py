"""The compiled (numba) kernel of the search over (cell, heading): shortest paths that turn least.

A state is a cell and the heading of the move that entered it (one of the eight moves, or
none at the start). A path's cost is the triple (straight moves, diagonal moves, turns), all
integers, where a turn is a move in another direction than the one before (the first move
turns nothing), the same vertices :func:`planners.metrics.count_turns` counts on the cells.

Two orders on costs, one search (:func:`planners.turn_costs.order`):

- lexicographic: length first, then turns. Lengths ``a + b*sqrt(2)`` are compared exactly
  from the integers (:func:`length_cmp`), so "shortest" never depends on rounding;
- weighted: ``length + w * turns`` (``w`` in cells per turn) within a relative
  :data:`KEY_TIE`, ties then by the lexicographic order.

:mod:`planners.turn_search` builds the configuration and the result around it.
"""

from __future__ import annotations

import numba
import numpy as np

from planners.turn_costs import (
    HEADINGS,
    NO_HEADING,
    cost_key,
    heuristic,
    length_cmp,
    order,
)

__all__ = ["length_cmp", "turn_search_kernel"]

#: A state's byte: 1 + its parent's heading (HEADINGS + 1 at the start) in the low bits,
#: 0 while unreached, and this bit once closed.
CLOSED = 16
#: A cell's byte: some state of it was reached (its dominance bound is set), or expanded.
REACHED = 1
EXPANDED = 2
#: A reduced step cost ``f(child) - f(parent)`` has counts within +-CLASS_MID of 0 (a step
#: changes the octile counts by at most 2 and the turn bound by at most 2, plus the step
#: itself), so CLASS_SIDE**3 slots index every class and MAX_CLASSES bounds their number.
CLASS_MID = 4
CLASS_SIDE = 2 * CLASS_MID + 1
MAX_CLASSES = CLASS_SIDE**3


@numba.njit(cache=True, inline="always")
def entry_before(
    k1: float, a1: int, b1: int, t1: int, h1: float, k2: float, a2: int, b2: int, t2: int, h2: float
) -> bool:
    """Queue order: f in the search's order, then smaller h (the deeper entry)."""
    c = order(k1, a1, b1, t1, k2, a2, b2, t2)
    return c < 0 or (c == 0 and h1 < h2)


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

    A* with lazy deletion. The heuristic (:func:`heuristic`) is consistent, so a state is
    closed once, and the f of expanded states never decreases. The open list is one FIFO
    per reduced step cost ``f(child) - f(parent)``, an integer triple that takes a dozen or
    two values: each FIFO receives f in order, so the least of their heads (then smaller h,
    the deeper) is the minimum, exactly and without a heap. Successors whose f equals the f
    being expanded go on a LIFO, expanded before the FIFOs are touched again (the deepest
    tie first). One function for the same reason as the grid search kernel: the open lists
    are arrays that every expansion reads and writes.

    Dominance: a path into a cell can continue like any other path into it, paying at most
    one turn more on its first move. So a state whose cost is no better than the least cost
    reached at its cell plus one turn is neither pushed nor expanded; in the lexicographic
    order that leaves only the cell's shortest arrivals with its fewest turns.

    The grid is padded with a blocked border. Per state only the parent's heading is kept (the
    parent's cell is one step back along the state's own heading), so the cost arrays can stay
    uninitialised. The open lists have a fixed ``capacity``; status 3 asks for a retry with
    more. Otherwise status is 0 found, 1 no path, 2 budget exhausted.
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
    info = np.zeros(n_states, np.uint8)
    g = np.empty(3 * n_states, np.int32)
    cell = np.zeros(n, np.uint8)
    best = np.empty(3 * n, np.int32)
    ddx = np.array([1, -1, 0, 0, 1, 1, -1, -1])
    ddy = np.array([0, 0, 1, -1, 1, -1, 1, -1])
    offs = ddy * stride + ddx
    side_a = np.array([0, 0, 0, 0, 1, 1, -1, -1])
    side_b = np.array([0, 0, 0, 0, stride, -stride, stride, -stride])
    n_moves = 8 if diagonal else 4
    wk = w if weighted else 0.0

    # The FIFOs, linked through one pool of entries (f counts, state, next) in push order.
    pool_k = np.empty(capacity, np.float64)
    pool_h = np.empty(capacity, np.float64)
    pool_i = np.empty(5 * capacity, np.int32)
    class_of = np.full(CLASS_SIDE**3, -1, np.int32)
    q_head = np.empty(MAX_CLASSES, np.int32)
    q_tail = np.empty(MAX_CLASSES, np.int32)
    q_k = np.empty(MAX_CLASSES, np.float64)
    q_h = np.empty(MAX_CLASSES, np.float64)
    q_f = np.empty(3 * MAX_CLASSES, np.int32)
    classes = 0
    used = 0
    stack = np.empty(capacity, np.int32)
    tie_state = np.empty(8, np.int32)
    tie_key = np.empty(8, np.float64)

    start_node = (sy + 1) * stride + sx + 1
    start = start_node * HEADINGS + NO_HEADING
    goal = (gy + 1) * stride + gx + 1
    g[3 * start] = 0
    g[3 * start + 1] = 0
    g[3 * start + 2] = 0
    info[start] = HEADINGS + 1
    cell[start_node] = REACHED
    best[3 * start_node] = 0
    best[3 * start_node + 1] = 0
    best[3 * start_node + 2] = 0
    fa_cur, fb_cur, ft_cur = heuristic(gx - sx, gy - sy, NO_HEADING, wk, diagonal)
    stack[0] = start
    top = 1
    expansions = 0
    status = 1
    found = -1
    while True:
        if top > 0:
            top -= 1
            state = stack[top]
        else:
            j = -1
            for c in range(classes):
                if q_head[c] >= 0 and (
                    j < 0
                    or entry_before(
                        q_k[c], q_f[3 * c], q_f[3 * c + 1], q_f[3 * c + 2], q_h[c],
                        q_k[j], q_f[3 * j], q_f[3 * j + 1], q_f[3 * j + 2], q_h[j],
                    )
                ):  # fmt: skip
                    j = c
            if j < 0:
                break
            e = q_head[j]
            state = pool_i[5 * e + 3]
            fa_cur = q_f[3 * j]
            fb_cur = q_f[3 * j + 1]
            ft_cur = q_f[3 * j + 2]
            e = pool_i[5 * e + 4]
            q_head[j] = e
            if e >= 0:
                q_k[j] = pool_k[e]
                q_h[j] = pool_h[e]
                q_f[3 * j] = pool_i[5 * e]
                q_f[3 * j + 1] = pool_i[5 * e + 1]
                q_f[3 * j + 2] = pool_i[5 * e + 2]
        flags = info[state]
        if flags & CLOSED:
            continue
        info[state] = flags | CLOSED
        node = state // HEADINGS
        hd = state - node * HEADINGS
        a0 = g[3 * state]
        b0 = g[3 * state + 1]
        t0 = g[3 * state + 2]
        pa = best[3 * node]
        pb = best[3 * node + 1]
        pt = best[3 * node + 2] + 1
        k0 = cost_key(a0, b0, t0, wk)
        if order(cost_key(pa, pb, pt, wk), pa, pb, pt, k0, a0, b0, t0) <= 0:
            continue
        cell[node] |= EXPANDED
        expansions += 1
        if node == goal:
            status = 0
            found = state
            break
        if budget > 0 and expansions >= budget:
            status = 2
            break
        x = node % stride - 1
        y = node // stride - 1
        ties = 0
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
            seen = info[ns]
            if seen & CLOSED:
                continue
            kc = cost_key(ca, cb, ct, wk)
            if seen != 0:
                oa = g[3 * ns]
                ob = g[3 * ns + 1]
                ot = g[3 * ns + 2]
                if order(kc, ca, cb, ct, cost_key(oa, ob, ot, wk), oa, ob, ot) >= 0:
                    continue
            if cell[nb] & REACHED:
                pa = best[3 * nb]
                pb = best[3 * nb + 1]
                pt = best[3 * nb + 2]
                if order(cost_key(pa, pb, pt + 1, wk), pa, pb, pt + 1, kc, ca, cb, ct) <= 0:
                    continue
                if order(kc, ca, cb, ct, cost_key(pa, pb, pt, wk), pa, pb, pt) < 0:
                    best[3 * nb] = ca
                    best[3 * nb + 1] = cb
                    best[3 * nb + 2] = ct
            else:
                cell[nb] |= REACHED
                best[3 * nb] = ca
                best[3 * nb + 1] = cb
                best[3 * nb + 2] = ct
            g[3 * ns] = ca
            g[3 * ns + 1] = cb
            g[3 * ns + 2] = ct
            info[ns] = hd + 1
            ha, hb, ht = heuristic(gx - x - ddx[m], gy - y - ddy[m], m, wk, diagonal)
            fa = ca + ha
            fb = cb + hb
            ft = ct + ht
            fh = cost_key(ha, hb, ht, wk)
            if fa == fa_cur and fb == fb_cur and ft == ft_cur:
                # Keep this state's f-ties sorted by descending h: the deepest ends on top.
                j = ties
                while j > 0 and tie_key[j - 1] < fh:
                    tie_key[j] = tie_key[j - 1]
                    tie_state[j] = tie_state[j - 1]
                    j -= 1
                tie_key[j] = fh
                tie_state[j] = ns
                ties += 1
                continue
            key = ((fa - fa_cur + CLASS_MID) * CLASS_SIDE + fb - fb_cur + CLASS_MID) * CLASS_SIDE
            key += ft - ft_cur + CLASS_MID
            j = class_of[key]
            if j < 0:
                j = classes
                class_of[key] = j
                q_head[j] = -1
                classes += 1
            if used == capacity:
                status = 3
                break
            fk = cost_key(fa, fb, ft, wk)
            pool_k[used] = fk
            pool_h[used] = fh
            pool_i[5 * used] = fa
            pool_i[5 * used + 1] = fb
            pool_i[5 * used + 2] = ft
            pool_i[5 * used + 3] = ns
            pool_i[5 * used + 4] = -1
            if q_head[j] < 0:
                q_head[j] = used
                q_k[j] = fk
                q_h[j] = fh
                q_f[3 * j] = fa
                q_f[3 * j + 1] = fb
                q_f[3 * j + 2] = ft
            else:
                pool_i[5 * q_tail[j] + 4] = used
            q_tail[j] = used
            used += 1
        if status == 3:
            break
        if top + ties > capacity:
            status = 3
            break
        for j in range(ties):
            stack[top] = tie_state[j]
            top += 1
    visited = np.empty((height, width), np.bool_)
    for y in range(height):
        row = (y + 1) * stride + 1
        for x in range(width):
            visited[y, x] = (cell[row + x] & EXPANDED) != 0
    if status != 0:
        return np.empty(0, np.int64), 0, 0, 0, expansions, visited, status
    count = 1
    state = found
    while state % HEADINGS != NO_HEADING:
        node = state // HEADINGS
        hd = state - node * HEADINGS
        state = (node - offs[hd]) * HEADINGS + (info[state] & 15) - 1
        count += 1
    path = np.empty(count, np.int64)
    state = found
    for i in range(count):
        node = state // HEADINGS
        path[i] = (node // stride - 1) * width + (node % stride - 1)
        hd = state - node * HEADINGS
        if hd != NO_HEADING:
            state = (node - offs[hd]) * HEADINGS + (info[state] & 15) - 1
    return (
        path, int(g[3 * found]), int(g[3 * found + 1]), int(g[3 * found + 2]),
        expansions, visited, status,
    )  # fmt: skip
