"""Costs of the search over (cell, heading) as integer triples, their order and the heuristic.

A cost is (straight moves, diagonal moves, turns). Both orders of the search are one:
the key ``a + b*sqrt(2) + w*t`` first, keys within a relative :data:`KEY_TIE` counting as
equal, then length (exactly, :func:`length_cmp`), then turns. The lexicographic order
(length, then turns) is the case ``w = 0``: there the keys are lengths whose rounding error
is far below the tie, so the exact comparison decides whenever they are close.

These are numba helpers inlined into :mod:`planners.turn_search_kernel`.
"""

from __future__ import annotations

import math

import numba
import numpy as np

SQRT2 = math.sqrt(2.0)
#: Headings are the eight moves 0..7; this one is the start's, which has none.
NO_HEADING = 8
HEADINGS = 9
#: Keys within this fraction of their size count as equal. Each key is computed afresh from
#: integers, so its rounding error is a few ulp (about 1e-16 of it).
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
def cost_key(a: int, b: int, t: int, w: float) -> float:
    """The float key of cost (a, b, t): its length plus ``w`` per turn."""
    return a + b * SQRT2 + w * t


@numba.njit(cache=True, inline="always")
def order(k1: float, a1: int, b1: int, t1: int, k2: float, a2: int, b2: int, t2: int) -> int:
    """-1, 0 or 1 as cost 1 (with key k1) comes before, ties with or comes after cost 2."""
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
def move_index(sx: int, sy: int) -> int:
    """The move (0..7) of unit step (sx, sy), each of -1, 0 or 1 and not both 0."""
    if sy == 0:
        return 0 if sx > 0 else 1
    if sx == 0:
        return 2 if sy > 0 else 3
    return 4 + (2 if sx < 0 else 0) + (1 if sy < 0 else 0)


@numba.njit(cache=True, inline="always")
def heuristic(dx: int, dy: int, hd: int, w: float, diagonal: bool) -> tuple[int, int, int]:
    """A lower bound on the cost from a state of heading ``hd`` to the goal at offset
    (dx, dy), as the (straight, diagonal, turns) of a path on the grid without obstacles.

    Shortest free paths use only the straight and the diagonal move toward the goal (on the
    4-grid, the two straight ones): they turn 0 times when the goal lies on the heading's
    ray, else once if the heading is one of those moves (or none), else twice; any other
    path is longer. Lexicographically that is the exact cost-to-go without obstacles, so
    consistent. Weighted (w > 0) on the 8-grid a longer path may turn once where shortest
    ones turn twice, so there the bound is one turn, as it was; on the 4-grid no 1-turn path
    reaches a goal that needs two.
    """
    ex = abs(dx)
    ey = abs(dy)
    if ex == 0 and ey == 0:
        return 0, 0, 0
    sx = 1 if dx > 0 else (-1 if dx < 0 else 0)
    sy = 1 if dy > 0 else (-1 if dy < 0 else 0)
    if not diagonal:
        if ex == 0 or ey == 0:
            turns = 0 if hd == NO_HEADING or hd == move_index(sx, sy) else 1
        elif hd == NO_HEADING or hd == move_index(sx, 0) or hd == move_index(0, sy):
            turns = 1
        else:
            turns = 2
        return ex + ey, 0, turns
    lo = min(ex, ey)
    ha = max(ex, ey) - lo
    if lo == 0 or ha == 0:
        return ha, lo, 0 if hd == NO_HEADING or hd == move_index(sx, sy) else 1
    straight = move_index(sx, 0) if ex > ey else move_index(0, sy)
    if hd in (NO_HEADING, straight, move_index(sx, sy)):
        return ha, lo, 1
    return ha, lo, 1 if w > 0.0 else 2
