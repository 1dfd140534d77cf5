"""Lidar rays against upright discs and boxes in closed form: robots, people and forklifts.

A lidar's rays are horizontal, so an upright cylinder is a disc and an upright box a rectangle
at the ray's height, and the first hit is a quadratic or a slab test instead of a physics
engine's iterative convex cast. Each scanning robot tests only the shapes within its range,
so a scan costs the same per robot however large the fleet. A ray that starts inside a shape
does not see it, as PyBullet's ray test does not; so a robot never sees itself, its rays
starting outside its own outline.
"""

from __future__ import annotations

import numba
import numpy as np

#: Columns of a disc row: centre, radius and the heights it spans.
DISC_COLUMNS = ("x", "y", "radius", "z_low", "z_high")
#: Columns of a box row: centre, heading, half length and width, and the heights it spans.
BOX_COLUMNS = ("x", "y", "yaw", "half_length", "half_width", "z_low", "z_high")


def nearest_hits(
    offsets: np.ndarray,
    centres: np.ndarray,
    directions: np.ndarray,
    near: np.ndarray,
    far: np.ndarray,
    heights: np.ndarray,
    discs: np.ndarray,
    boxes: np.ndarray,
) -> np.ndarray:
    """Distance from each ray's centre to its first disc or box, for rays from ``near`` to
    ``far`` along ``directions``.

    Rays come in groups, one per scanning robot: group ``k`` is rays ``offsets[k]`` to
    ``offsets[k + 1]``, all from the same centre and height. ``discs`` (K, 5) and ``boxes``
    (M, 7) are rows as in :data:`DISC_COLUMNS` and :data:`BOX_COLUMNS`; a shape is seen by
    rays at heights within its span. inf where a ray meets nothing.
    """
    return _nearest_hits(
        np.ascontiguousarray(offsets, dtype=np.int64),
        np.ascontiguousarray(centres, dtype=np.float64),
        np.ascontiguousarray(directions, dtype=np.float64),
        np.ascontiguousarray(near, dtype=np.float64),
        np.ascontiguousarray(far, dtype=np.float64),
        np.ascontiguousarray(heights, dtype=np.float64),
        np.ascontiguousarray(discs, dtype=np.float64).reshape(-1, len(DISC_COLUMNS)),
        np.ascontiguousarray(boxes, dtype=np.float64).reshape(-1, len(BOX_COLUMNS)),
    )


@numba.njit(cache=True)
def _disc_hit(ox: float, oy: float, dx: float, dy: float, cx: float, cy: float, r: float) -> float:
    """Distance along a unit ray from (ox, oy) to a disc's outline; inf when missed or inside."""
    fx, fy = ox - cx, oy - cy
    c = fx * fx + fy * fy - r * r
    if c <= 0.0:
        return np.inf
    b = dx * fx + dy * fy
    disc = b * b - c
    if disc < 0.0 or b >= 0.0:
        return np.inf
    return -b - np.sqrt(disc)


@numba.njit(cache=True)
def _box_hit(ox: float, oy: float, dx: float, dy: float, row: np.ndarray) -> float:
    """Distance along a unit ray to an upright box's outline (slab test in the box's frame)."""
    cos, sin = np.cos(row[2]), np.sin(row[2])
    px, py = ox - row[0], oy - row[1]
    lx, ly = cos * px + sin * py, -sin * px + cos * py
    ux, uy = cos * dx + sin * dy, -sin * dx + cos * dy
    hx, hy = row[3], row[4]
    if abs(lx) < hx and abs(ly) < hy:
        return np.inf
    t0, t1 = -np.inf, np.inf
    for p, u, h in ((lx, ux, hx), (ly, uy, hy)):
        if abs(u) < 1e-15:
            if abs(p) > h:
                return np.inf
            continue
        a, b = (-h - p) / u, (h - p) / u
        if a > b:
            a, b = b, a
        t0, t1 = max(t0, a), min(t1, b)
    if t0 > t1 or t0 < 0.0:
        return np.inf
    return t0


@numba.njit(cache=True)
def _nearest_hits(
    offsets: np.ndarray,
    centres: np.ndarray,
    directions: np.ndarray,
    near: np.ndarray,
    far: np.ndarray,
    heights: np.ndarray,
    discs: np.ndarray,
    boxes: np.ndarray,
) -> np.ndarray:
    """The compiled loop of :func:`nearest_hits`: per scanner, the shapes in reach, then rays."""
    out = np.full(len(near), np.inf)
    picked = np.empty(len(discs), dtype=np.int64)
    picked_boxes = np.empty(len(boxes), dtype=np.int64)
    for k in range(len(offsets) - 1):
        lo, hi = offsets[k], offsets[k + 1]
        if lo == hi:
            continue
        ox, oy, z, reach = centres[lo, 0], centres[lo, 1], heights[lo], far[lo]
        n = 0
        for j in range(len(discs)):
            d = discs[j]
            if z < d[3] or z > d[4]:
                continue
            gx, gy, g = d[0] - ox, d[1] - oy, reach + d[2]
            if gx * gx + gy * gy <= g * g:
                picked[n] = j
                n += 1
        m = 0
        for j in range(len(boxes)):
            b = boxes[j]
            if z < b[5] or z > b[6]:
                continue
            gx, gy = b[0] - ox, b[1] - oy
            g = reach + np.sqrt(b[3] * b[3] + b[4] * b[4])
            if gx * gx + gy * gy <= g * g:
                picked_boxes[m] = j
                m += 1
        if n == 0 and m == 0:
            continue
        for i in range(lo, hi):
            dx, dy = directions[i, 0], directions[i, 1]
            sx, sy = ox + near[i] * dx, oy + near[i] * dy
            best = np.inf
            for q in range(n):
                d = discs[picked[q]]
                best = min(best, _disc_hit(sx, sy, dx, dy, d[0], d[1], d[2]))
            for q in range(m):
                best = min(best, _box_hit(sx, sy, dx, dy, boxes[picked_boxes[q]]))
            if best <= far[i] - near[i]:
                out[i] = near[i] + best
    return out
