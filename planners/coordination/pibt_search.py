"""PIBT's one-step search, compiled: priority inheritance with backtracking over the
roadmap's places for every ready robot, in priority order.

:class:`~planners.coordination.pibt.PibtCoordinator` describes the rules and gathers what
they read (held places, routes, distances, people's ways) into arrays; this module only
searches. As Python the search was half of PIBT's cost per tick at 150 robots.

A candidate place is ranked by one integer, compared as the tuple (mover's way, lanes to
go, taken by another robot, off the route, not straight on, staying, lane slot), so the
order is the plain lexicographic one.
"""

from __future__ import annotations

import numba
import numpy as np

#: Nobody holds, or is promised, the place (as :data:`planners.coordination.holds.FREE`).
FREE = -1
#: A dead end with more than one robot in it.
MANY = -2
#: Where a place is in a mover's way (as in :mod:`planners.coordination.pibt`).
IN_WAY = 2
#: Bit offsets of the ranking fields; lanes to go use the 31 bits below the way's.
_WAY, _DIST, _TAKEN, _OFF, _BENT, _STAY = 39, 8, 7, 6, 5, 4
#: The ranking without the mover's way.
_NO_WAY = (1 << _WAY) - 1
_SLOT = 15


@numba.njit(cache=True, inline="always")
def _rank(way: int, dist: int, taken: bool, off: bool, bent: bool, stay: bool, slot: int) -> int:
    """One candidate's rank: smaller is better."""
    return (
        (way << _WAY) | (dist << _DIST) | (int(taken) << _TAKEN) | (int(off) << _OFF)
        | (int(bent) << _BENT) | (int(stay) << _STAY) | slot
    )  # fmt: skip


@numba.njit(cache=True)
def _candidates(
    a: int, u: int, goal_place: np.ndarray, dist_row: np.ndarray, table: np.ndarray,
    route_next: np.ndarray, heading: np.ndarray, nb: np.ndarray, holder: np.ndarray,
    bubble: np.ndarray, want: np.ndarray, out: np.ndarray,
) -> int:  # fmt: skip
    """Robot ``a``'s places from ``u``, best first, into ``out``; their count. A robot never
    steps further into a mover's way than it stands. Sets ``want[a]``: its best
    neighbour as if no mover were near."""
    lanes = nb.shape[1]
    goal = goal_place[a]
    row = dist_row[a]
    nxt = route_next[a] if goal >= 0 else -1
    straight = nb[u, heading[a]] if heading[a] >= 0 else -1
    ranks = np.empty(lanes + 1, dtype=np.int64)
    places = np.empty(lanes + 1, dtype=np.int64)
    best, best_rank = -1, np.int64(-1)
    m = 0
    for k in range(lanes):
        v = nb[u, k]
        if v < 0:
            continue
        d = table[row, v] if goal >= 0 else 1
        h = holder[v]
        r = _rank(bubble[v], d, h != FREE and h != a, v != nxt, v != straight, False, k)
        if best < 0 or (r & _NO_WAY) < best_rank:
            best, best_rank = v, r & _NO_WAY
        ranks[m], places[m] = r, v
        m += 1
    want[a] = best
    h = holder[u]
    stay = table[row, u] if goal >= 0 else 0
    ranks[m] = _rank(bubble[u], stay, h != FREE and h != a, u != nxt, u != straight, True, lanes)
    places[m] = u
    m += 1
    here = bubble[u]
    n = 0
    for i in np.argsort(ranks[:m]):
        if (ranks[i] >> _WAY) <= here:
            out[n] = places[i]
            n += 1
    return n


@numba.njit(cache=True)
def _diagonal_open(
    a: int, u: int, k: int, v: int, corners: np.ndarray, around: np.ndarray,
    around_at: np.ndarray, holder: np.ndarray, reserved: np.ndarray, on_stack: np.ndarray,
    sparse: bool,
) -> bool:  # fmt: skip
    """The diagonal from ``u`` along slot ``k`` into ``v`` may be taken: ``v`` free, its
    corners free, promised to nobody and not being left; and a sparse floor, or no other
    robot near the lane (lane ``u * slots + k`` has ``around[around_at[lane]:
    around_at[lane + 1]]`` about it)."""
    if holder[v] != FREE:
        return False
    for c in corners[u, k]:
        if c >= 0 and (holder[c] != FREE or reserved[c] != FREE or on_stack[c]):
            return False
    if sparse:
        return True
    lane = u * corners.shape[1] + k
    for j in range(around_at[lane], around_at[lane + 1]):
        h = holder[around[j]]
        if h != FREE and h != a:
            return False
    return True


@numba.njit(cache=True)
def _slot(nb: np.ndarray, u: int, v: int) -> int:
    """The lane slot from ``u`` to its neighbour ``v``."""
    for k in range(nb.shape[1]):
        if nb[u, k] == v:
            return k
    return -1


@numba.njit(cache=True)
def _pibt(
    a: int, target: np.ndarray, goal_place: np.ndarray, dist_row: np.ndarray,
    table: np.ndarray, route_next: np.ndarray, heading: np.ndarray, back: np.ndarray,
    nb: np.ndarray, corners: np.ndarray, has_corners: np.ndarray, around: np.ndarray,
    around_at: np.ndarray, holder: np.ndarray, bubble: np.ndarray, zone: np.ndarray,
    zone_owner: np.ndarray, sparse: bool, nxt: np.ndarray, want: np.ndarray,
    reserved: np.ndarray, on_stack: np.ndarray,
) -> bool:  # fmt: skip
    """Give robot ``a`` its next place, pushing the robot on it first (priority
    inheritance); False when every choice failed and ``a`` stays."""
    u = target[a]
    on_stack[u] = True
    out = np.empty(nb.shape[1] + 1, dtype=np.int64)
    n = _candidates(
        a, u, goal_place, dist_row, table, route_next, heading, nb, holder, bubble, want, out
    )
    for i in range(n):
        v = out[i]
        if reserved[v] != FREE or (v != u and on_stack[v]):
            continue
        k = _slot(nb, u, v) if v != u else -1
        diagonal = k >= 0 and has_corners[u, k]
        if diagonal and not _diagonal_open(
            a, u, k, v, corners, around, around_at, holder, reserved, on_stack, sparse
        ):
            continue
        h = holder[v]
        # A robot keeps to the place it was cleared into, unless it stands in a mover's
        # way and turns back along its one lane to a place less in the way.
        turns_back = not diagonal and bubble[u] == IN_WAY and bubble[v] < IN_WAY and back[a] == v
        if v != u and h == a and not turns_back:
            continue
        if v != u and h != FREE and h != a and target[h] != v:
            continue  # a place behind a moving robot
        z = zone[v]
        if z >= 0 and z != zone[u] and zone_owner[z] != FREE and zone_owner[z] != a:
            continue  # a dead end takes one robot at a time
        reserved[v] = a
        nxt[a] = v
        if diagonal:
            for c in corners[u, k]:
                if c >= 0:
                    reserved[c] = a
        if v != u and h != FREE and h != a and nxt[h] < 0:
            pushed = _pibt(
                h, target, goal_place, dist_row, table, route_next, heading, back, nb,
                corners, has_corners, around, around_at, holder, bubble, zone, zone_owner,
                sparse, nxt, want, reserved, on_stack,
            )  # fmt: skip
            if not pushed:
                if diagonal:
                    for c in corners[u, k]:
                        if c >= 0 and reserved[c] == a:
                            reserved[c] = FREE
                continue
        if z >= 0:
            zone_owner[z] = a
        on_stack[u] = False
        return True
    nxt[a] = u
    reserved[u] = a
    on_stack[u] = False
    return False


@numba.njit(cache=True)
def pibt_step(
    order: np.ndarray, moving: np.ndarray, target: np.ndarray, goal_place: np.ndarray,
    dist_row: np.ndarray, table: np.ndarray, route_next: np.ndarray, heading: np.ndarray,
    back: np.ndarray, nb: np.ndarray, corners: np.ndarray, has_corners: np.ndarray,
    around: np.ndarray, around_at: np.ndarray, holder: np.ndarray, bubble: np.ndarray,
    zone: np.ndarray, zone_owner: np.ndarray, beside: np.ndarray, sparse: bool,
    nxt: np.ndarray, want: np.ndarray, reserved: np.ndarray,
) -> None:  # fmt: skip
    """One PIBT step for the robots in ``order`` (highest priority first): a moving robot
    searches for its next place; one at its goal stays and pushes the robots off the
    places ``beside`` it (-1 padded) that it must hold to drive onto its station.

    ``nxt`` and ``reserved`` come in with the robots that are not ready already placed;
    ``nxt``, ``want``, ``reserved`` and ``zone_owner`` are updated in place. Per robot:
    ``dist_row`` its goal's row of ``table`` (lanes to go from every place), ``route_next``
    the next place of its route, ``heading`` its last lane slot (-1: none), ``back`` the
    place behind it when it holds exactly two (-1 otherwise)."""
    on_stack = np.zeros(len(holder), dtype=np.bool_)
    for a in order:
        if nxt[a] >= 0:
            continue
        if moving[a]:
            _pibt(
                a, target, goal_place, dist_row, table, route_next, heading, back, nb,
                corners, has_corners, around, around_at, holder, bubble, zone, zone_owner,
                sparse, nxt, want, reserved, on_stack,
            )  # fmt: skip
            continue
        u = target[a]
        nxt[a] = u
        reserved[u] = a
        pushed = np.empty(beside.shape[1], dtype=np.int64)
        m = 0
        for p in beside[a]:
            if p >= 0 and holder[p] != a and reserved[p] == FREE:
                reserved[p] = a
                pushed[m] = p
                m += 1
        on_stack[u] = True
        for j in range(m):
            p = pushed[j]
            h = holder[p]
            if h != FREE and nxt[h] < 0 and target[h] == p:
                _pibt(
                    h, target, goal_place, dist_row, table, route_next, heading, back, nb,
                    corners, has_corners, around, around_at, holder, bubble, zone,
                    zone_owner, sparse, nxt, want, reserved, on_stack,
                )  # fmt: skip
        on_stack[u] = False


def warm_up() -> None:
    """Compile (or load) the search now, with the argument types the coordinator passes,
    so no timed tick pays for it: one robot on a roadmap of two places, heading for the
    other."""
    one = np.zeros(1, dtype=np.int64)
    nb = np.array([[1, -1], [-1, 0]], dtype=np.int64)
    corners = np.full((2, 2, 2), -1, dtype=np.int64)
    table = np.array([[1, 0]], dtype=np.int64)
    pibt_step(
        one, np.ones(1, dtype=np.bool_), one.copy(), one + 1, one.copy(), table, one + 1,
        one - 1, one - 1, nb, corners, np.zeros((2, 2), dtype=np.bool_),
        np.zeros(0, dtype=np.int64), np.zeros(5, dtype=np.int64), np.full(2, FREE),
        np.zeros(2, dtype=np.int64), np.full(2, -1), np.zeros(0, dtype=np.int64),
        np.full((1, 1), -1), False, one - 1, one - 1, np.full(2, FREE),
    )  # fmt: skip
