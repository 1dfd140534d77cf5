"""The seed paper's maps as box obstacles: experiment 1, the Table II scales and two traps.

Every set is deterministic. Experiment 1 uses the 30 m x 30 m stand-in of
:func:`worlds.layouts.paper_exp1_grid` (the paper shows its map only as a figure). Table II
places 6, 10 or 16 rectangles 1.5 m wide on a 10 m x 10 m floor from a fixed seed. The traps
are the local-minimum cases of the potential-field planner.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np

from worlds.grid import inflate
from worlds.layouts import _PAPER_EXP1_BLOCKS, PAPER_EXP1_PAIRS
from worlds.scenario import BoxShape, Pose2D, StaticObstacle

Point = tuple[float, float]
Table2Scale = Literal["minor", "moderate", "multiple"]

#: Rectangle counts of the paper's Table II obstacle scales.
TABLE2_COUNTS: dict[str, int] = {"minor": 6, "moderate": 10, "multiple": 16}
#: Width of every Table II rectangle (metres).
TABLE2_WIDTH = 1.5
#: Range of Table II rectangle lengths (metres); fewer obstacles may be longer.
TABLE2_LENGTHS: dict[str, tuple[float, float]] = {
    "minor": (2.0, 4.0),
    "moderate": (1.5, 3.5),
    "multiple": (1.5, 2.0),
}
#: Fixed seed per scale, so each scale is one map.
TABLE2_SEEDS: dict[str, int] = {"minor": 1, "moderate": 2, "multiple": 4}
TABLE2_SIZE: Point = (10.0, 10.0)
TABLE2_START: Point = (1.0, 1.0)
TABLE2_GOAL: Point = (9.0, 9.0)
#: Radius kept free round the Table II start and goal (metres).
TABLE2_FREE_RADIUS = 0.8
#: Robot radius the Table II goal must stay reachable for (metres).
TABLE2_ROBOT_RADIUS = 0.3
#: Least gap between two Table II rectangles (metres): separate, never touching.
TABLE2_GAP = 0.1
#: Placement lattice (metres): sizes and corners are multiples of it, like the 0.05 m grid.
TABLE2_STEP = 0.05
#: Height of the paper maps' boxes (metres).
BOX_HEIGHT = 1.0


@dataclass(frozen=True)
class PaperMap:
    """One of the paper's maps: floor size, box obstacles, and a start and goal in metres."""

    name: str
    size: Point
    obstacles: tuple[StaticObstacle, ...]
    start: Point
    goal: Point


def _box(name: str, cx: float, cy: float, sx: float, sy: float) -> StaticObstacle:
    """An axis-aligned box of :data:`BOX_HEIGHT` centred at (cx, cy)."""
    return StaticObstacle(name, BoxShape((sx, sy, BOX_HEIGHT)), Pose2D(cx, cy, 0.0))


def exp1_obstacles() -> tuple[StaticObstacle, ...]:
    """Experiment 1's stand-in blocks as boxes ``block_1``, ... on the 30 m x 30 m floor.

    Block (x, y, w, h) is 1-based in 1 m cells like the paper's axes: cell (x, y) spans
    [x - 1, x] x [y - 1, y] metres, so the box spans [x - 1, x - 1 + w] x [y - 1, y - 1 + h].
    """
    return tuple(
        _box(f"block_{i}", x - 1 + w / 2, y - 1 + h / 2, float(w), float(h))
        for i, (x, y, w, h) in enumerate(_PAPER_EXP1_BLOCKS, start=1)
    )


def exp1_pairs_m() -> tuple[tuple[Point, Point], ...]:
    """Experiment 1's four start/goal pairs at their cell centres, in metres."""
    return tuple(((s[0] - 0.5, s[1] - 0.5), (g[0] - 0.5, g[1] - 0.5)) for s, g in PAPER_EXP1_PAIRS)


def rasterise_boxes(
    obstacles: Sequence[StaticObstacle], size: Point, resolution: float
) -> np.ndarray:
    """``occupied[iy, ix]`` of a floor from (0, 0) to ``size``: a cell is blocked when its
    centre lies inside an axis-aligned box (only yaw-0 boxes are supported)."""
    nx = round(size[0] / resolution)
    ny = round(size[1] / resolution)
    cx = (np.arange(nx) + 0.5) * resolution
    cy = (np.arange(ny) + 0.5) * resolution
    occ = np.zeros((ny, nx), dtype=bool)
    for ob in obstacles:
        if not isinstance(ob.shape, BoxShape) or ob.pose.yaw != 0.0:
            raise ValueError(f"{ob.name}: only axis-aligned boxes can be rasterised here")
        hx, hy = ob.shape.size[0] / 2, ob.shape.size[1] / 2
        in_x = np.abs(cx - ob.pose.x) < hx
        in_y = np.abs(cy - ob.pose.y) < hy
        occ |= in_y[:, None] & in_x[None, :]
    return occ


def reachable(
    obstacles: Sequence[StaticObstacle],
    size: Point,
    start: Point,
    goal: Point,
    radius: float,
    resolution: float = TABLE2_STEP,
) -> bool:
    """True when a disc of ``radius`` can go from ``start`` to ``goal`` on the floor.

    Boxes are rasterised by cell centres, the floor's edge counts as a wall, the grid is
    inflated by ``radius`` and a 4-connected flood fill runs from the start cell (8-connected
    moves without corner cutting reach the same cells).
    """
    occ = rasterise_boxes(obstacles, size, resolution)
    walled = np.pad(occ, 1, constant_values=True)
    free = ~inflate(walled, radius / resolution)[1:-1, 1:-1]
    s = (int(start[1] / resolution), int(start[0] / resolution))
    g = (int(goal[1] / resolution), int(goal[0] / resolution))
    if not (free[s] and free[g]):
        return False
    seen = np.zeros_like(free)
    seen[s] = True
    while True:
        grown = seen.copy()
        grown[1:, :] |= seen[:-1, :]
        grown[:-1, :] |= seen[1:, :]
        grown[:, 1:] |= seen[:, :-1]
        grown[:, :-1] |= seen[:, 1:]
        grown &= free
        if grown[g]:
            return True
        if np.array_equal(grown, seen):
            return False
        seen = grown


def _rect_gap(a: tuple[float, ...], b: tuple[float, ...]) -> float:
    """Distance between two axis-aligned rectangles (x0, y0, x1, y1); 0 when they meet."""
    dx = max(a[0] - b[2], b[0] - a[2], 0.0)
    dy = max(a[1] - b[3], b[1] - a[3], 0.0)
    return float(np.hypot(dx, dy))


def _point_rect(p: Point, r: tuple[float, ...]) -> float:
    """Distance from a point to an axis-aligned rectangle (x0, y0, x1, y1)."""
    dx = max(r[0] - p[0], p[0] - r[2], 0.0)
    dy = max(r[1] - p[1], p[1] - r[3], 0.0)
    return float(np.hypot(dx, dy))


def _lattice(v: float) -> float:
    """Round to the placement lattice, so values print short and rasterise exactly."""
    return round(round(v / TABLE2_STEP) * TABLE2_STEP, 4)


def table2_obstacles(scale: Table2Scale, seed: int | None = None) -> PaperMap:
    """A Table II map: 6, 10 or 16 rectangles 1.5 m wide on a 10 m x 10 m floor.

    Lengths are drawn from :data:`TABLE2_LENGTHS` and each rectangle lies along x or y at
    random, on a 0.05 m lattice, inside the floor and at least :data:`TABLE2_GAP` from the
    others. Discs of 0.8 m round the start (1, 1) and goal (9, 9) stay free, and the goal stays
    reachable for a 0.3 m robot (else the whole draw is repeated). ``seed`` defaults to the
    scale's fixed seed. Obstacles are ``rect_1``, ...
    """
    if scale not in TABLE2_COUNTS:
        raise ValueError(f"unknown obstacle scale {scale!r} (allowed: minor, moderate, multiple)")
    rng = np.random.default_rng(TABLE2_SEEDS[scale] if seed is None else seed)
    count = TABLE2_COUNTS[scale]
    lo, hi = TABLE2_LENGTHS[scale]
    w_floor, h_floor = TABLE2_SIZE
    for _ in range(200):
        rects: list[tuple[float, float, float, float]] = []
        tries = 0
        while len(rects) < count and tries < 5000:
            tries += 1
            length = _lattice(rng.uniform(lo, hi))
            sx, sy = (length, TABLE2_WIDTH) if rng.random() < 0.5 else (TABLE2_WIDTH, length)
            x0 = _lattice(rng.uniform(0.0, w_floor - sx))
            y0 = _lattice(rng.uniform(0.0, h_floor - sy))
            r = (x0, y0, round(x0 + sx, 4), round(y0 + sy, 4))
            if r[2] > w_floor or r[3] > h_floor:
                continue
            if min(_point_rect(TABLE2_START, r), _point_rect(TABLE2_GOAL, r)) < TABLE2_FREE_RADIUS:
                continue
            if any(_rect_gap(r, q) < TABLE2_GAP for q in rects):
                continue
            rects.append(r)
        if len(rects) < count:
            continue
        obstacles = tuple(
            _box(
                f"rect_{i}",
                round((r[0] + r[2]) / 2, 4),
                round((r[1] + r[3]) / 2, 4),
                round(r[2] - r[0], 4),
                round(r[3] - r[1], 4),
            )
            for i, r in enumerate(rects, start=1)
        )
        if reachable(obstacles, TABLE2_SIZE, TABLE2_START, TABLE2_GOAL, TABLE2_ROBOT_RADIUS):
            return PaperMap(f"paper_{scale}", TABLE2_SIZE, obstacles, TABLE2_START, TABLE2_GOAL)
    raise ValueError(f"could not place {count} reachable rectangles for scale {scale!r}")


def trap_single() -> PaperMap:
    """One wall squarely across the straight line from start to goal: a local minimum.

    Start (1, 5), goal (9, 5) on a 10 m x 10 m floor; the box ``wall`` is 0.5 m along x and
    2.0 m along y, centred at (5, 5), the midpoint of the line. The map is mirror-symmetric
    about y = 5, so on that line the attraction and the classic repulsion are both along x and
    cancel where they balance, in front of the wall: a robot on the line stops there.
    """
    return PaperMap(
        "trap_single",
        (10.0, 10.0),
        (_box("wall", 5.0, 5.0, 0.5, 2.0),),
        (1.0, 5.0),
        (9.0, 5.0),
    )


def trap_multi() -> PaperMap:
    """A U-shaped pocket open toward the start with the goal behind it: a concave minimum.

    Start (1, 5), goal (9, 5) on a 10 m x 10 m floor. The back wall ``u_back`` spans
    x 6.5..7.0, y 3.5..6.5; the arms ``u_south`` and ``u_north`` span x 4.5..6.5 at
    y 3.5..4.0 and 6.0..6.5, touching the back wall. The pocket inside is 2 m x 2 m and opens
    west, mirror-symmetric about the start-goal line y = 5. A robot drawn toward the goal
    enters it and is held by the walls on three sides; random annealing steps stay inside, so
    leaving needs a virtual target beside the pocket. The goal is 2 m behind the back wall and
    reachable round either arm.
    """
    return PaperMap(
        "trap_multi",
        (10.0, 10.0),
        (
            _box("u_back", 6.75, 5.0, 0.5, 3.0),
            _box("u_south", 5.5, 3.75, 2.0, 0.5),
            _box("u_north", 5.5, 6.25, 2.0, 0.5),
        ),
        (1.0, 5.0),
        (9.0, 5.0),
    )
