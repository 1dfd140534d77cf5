"""Compiled per-tick loops of the roadmap coordinators: freeing the places robots have left
and marking the places in the way of people and forklifts.

Both run every tick over many robots or places; as plain Python they were a third of PIBT's
cost per tick at 150 robots. They compute what :class:`~planners.coordination.holds.Holds`
and :class:`~planners.coordination.pibt.PibtCoordinator` describe, no more.
"""

from __future__ import annotations

import math

import numba
import numpy as np


@numba.njit(cache=True, inline="always")
def to_segment(x: float, y: float, ax: float, ay: float, bx: float, by: float) -> float:
    """Distance from (x, y) to the segment from a to b (compiled, and callable from Python)."""
    dx, dy = bx - ax, by - ay
    length2 = dx * dx + dy * dy
    f = 0.0
    if length2 > 0.0:
        f = min(1.0, max(0.0, ((x - ax) * dx + (y - ay) * dy) / length2))
    return math.hypot(x - ax - f * dx, y - ay - f * dy)


@numba.njit(cache=True)
def places_left_behind(
    flat: np.ndarray, offsets: np.ndarray, xy: np.ndarray, clear: np.ndarray,
    centres: np.ndarray,
) -> np.ndarray:  # fmt: skip
    """(len(flat),) True for each held place to keep. Robot k holds ``flat[offsets[k]:
    offsets[k + 1]]``, oldest first, and stands at ``xy[k]``: a place it has passed (before
    the stretch it is on) goes once every point of its way on, from where it stands through
    the places still ahead, is at least ``clear[k]`` from the place's centre. The target is
    always kept."""
    keep = np.ones(len(flat), dtype=np.bool_)
    for k in range(len(offsets) - 1):
        s, e = offsets[k], offsets[k + 1]
        x, y = xy[k, 0], xy[k, 1]
        best, at = math.inf, 0
        for j in range(e - s - 1):
            a, b = flat[s + j], flat[s + j + 1]
            d = to_segment(x, y, centres[a, 0], centres[a, 1], centres[b, 0], centres[b, 1])
            if d <= best + 1e-9:
                best, at = d, j
        for j in range(min(at + 1, e - s - 1)):
            px, py = centres[flat[s + j], 0], centres[flat[s + j], 1]
            ok = True
            if at + 1 >= e - s:
                ok = math.hypot(px - x, py - y) >= clear[k]
            else:
                ax, ay = x, y
                for m in range(s + at + 1, e):
                    bx, by = centres[flat[m], 0], centres[flat[m], 1]
                    if to_segment(px, py, ax, ay, bx, by) < clear[k]:
                        ok = False
                        break
                    ax, ay = bx, by
            keep[s + j] = not ok
    return keep


@numba.njit(cache=True)
def mover_bubbles(
    movers: np.ndarray, xs: np.ndarray, ys: np.ndarray, ids: np.ndarray, centres: np.ndarray,
    radius: float, near_gap: float, block_gap: float, ahead: float, samples: int,
    size: int,
) -> np.ndarray:  # fmt: skip
    """(size,) for each place: 2 where a robot of ``radius`` on it would be within
    ``block_gap`` of a mover (x, y, yaw, radius) at one of ``samples`` points evenly along
    its next ``ahead`` m (one: where it stands), 1 where within ``near_gap``, 0 elsewhere."""
    out = np.zeros(size, dtype=np.int64)
    px = np.empty(samples)
    py = np.empty(samples)
    for m in range(len(movers)):
        x, y, yaw, r = movers[m, 0], movers[m, 1], movers[m, 2], movers[m, 3]
        step = ahead / (samples - 1) if samples > 1 else 0.0
        for k in range(samples):
            s = ahead if k == samples - 1 and samples > 1 else k * step
            px[k] = x + s * math.cos(yaw)
            py[k] = y + s * math.sin(yaw)
        reach = radius + r + near_gap
        block = radius + r + block_gap
        window = max(reach, block)
        i0 = np.searchsorted(xs, px.min() - window)
        i1 = np.searchsorted(xs, px.max() + window)
        j0 = np.searchsorted(ys, py.min() - window)
        j1 = np.searchsorted(ys, py.max() + window)
        for j in range(j0, j1):
            for i in range(i0, i1):
                p = ids[j, i]
                if p < 0:
                    continue
                d = math.inf
                for k in range(samples):
                    d = min(d, math.hypot(centres[p, 0] - px[k], centres[p, 1] - py[k]))
                if d < block:
                    out[p] = 2
                elif d < reach and out[p] < 1:
                    out[p] = 1
    return out


def warm_up() -> None:
    """Compile (or load) these loops now, with the argument types the coordinators pass, so
    no timed tick pays for it."""
    centres = np.zeros((2, 2))
    held = np.array([0, 1], dtype=np.int64)
    places_left_behind(held, held, np.zeros((1, 2)), np.ones(1), centres)
    ids = np.array([[0, 1]], dtype=np.int64)
    axis = np.array([0.0, 1.0])
    mover_bubbles(np.zeros((1, 4)), axis, axis[:1], ids, centres, 0.3, 0.5, 0.1, 1.5, 4, 2)
    to_segment(0.0, 0.0, 0.0, 0.0, 1.0, 0.0)
