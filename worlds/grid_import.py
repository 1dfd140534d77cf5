"""Grid maps as worlds: blocked cells of a MovingAI or ASCII map become merged box obstacles.

Runs of blocked cells along x are found row by row; a run with exactly the same columns as an
open rectangle in the row below extends it, so each box is a maximal stack of identical runs.
A 256 x 256 warehouse map gives hundreds of boxes instead of tens of thousands of cells, and
the boxes cover exactly the blocked cells (cell edges, so rasterising by centres gives the grid
back).
"""

from __future__ import annotations

import numpy as np

from worlds.grid import OccupancyGrid
from worlds.scenario import BoxShape, Pose2D, StaticObstacle


def _row_runs(row: np.ndarray) -> list[tuple[int, int]]:
    """Half-open column ranges [start, stop) of the blocked runs in one row."""
    padded = np.concatenate(([False], row, [False])).astype(np.int8)
    edges = np.flatnonzero(np.diff(padded))
    return [(int(a), int(b)) for a, b in zip(edges[::2], edges[1::2], strict=True)]


def blocked_rectangles(occupied: np.ndarray) -> list[tuple[int, int, int, int]]:
    """Blocked cells as rectangles (ix0, iy0, width, height) in cells, disjoint and covering.

    Ordered by their lowest row, then by column, so the result is deterministic.
    """
    occ = np.asarray(occupied, dtype=bool)
    done: list[tuple[int, int, int, int]] = []
    open_rects: dict[tuple[int, int], int] = {}  # (x0, x1) -> first row
    for iy in range(occ.shape[0]):
        runs = set(_row_runs(occ[iy]))
        for span in [s for s in open_rects if s not in runs]:
            y0 = open_rects.pop(span)
            done.append((span[0], y0, span[1] - span[0], iy - y0))
        for span in runs:
            open_rects.setdefault(span, iy)
    for span, y0 in open_rects.items():
        done.append((span[0], y0, span[1] - span[0], occ.shape[0] - y0))
    done.sort(key=lambda r: (r[1], r[0]))
    return done


def grid_obstacles(
    grid: OccupancyGrid, height: float = 1.0, prefix: str = "cell"
) -> tuple[StaticObstacle, ...]:
    """The grid's blocked cells as axis-aligned boxes ``height`` tall, named ``prefix_1``, ...

    Boxes span whole cells in the grid's metric frame (resolution and origin), so a cell is
    blocked exactly when its centre lies inside one of them.
    """
    if not height > 0:
        raise ValueError(f"box height must be > 0, got {height}")
    res = grid.resolution
    ox, oy = grid.origin
    out: list[StaticObstacle] = []
    for i, (ix, iy, w, h) in enumerate(blocked_rectangles(grid.occupied), start=1):
        out.append(
            StaticObstacle(
                name=f"{prefix}_{i}",
                shape=BoxShape((w * res, h * res, height)),
                pose=Pose2D(ox + (ix + w / 2) * res, oy + (iy + h / 2) * res, 0.0),
                kind="grid",
            )
        )
    return tuple(out)
