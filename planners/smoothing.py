"""Line-of-sight shortcutting of grid paths (not in the paper; reported beside it).

A shortcut between two cell centres is taken only when every cell the segment passes
through is free, and where it crosses a cell corner both side cells must be free too, the
same no-corner-cutting rule as the search. Vertices of the result are cells of the input.
"""

from __future__ import annotations

import numba
import numpy as np

from worlds.grid import OccupancyGrid


@numba.njit(cache=True)
def _visible(occ: np.ndarray, x0: int, y0: int, x1: int, y1: int) -> bool:
    """True when the segment between the centres of two cells touches no blocked cell."""
    height, width = occ.shape
    dx = x1 - x0
    dy = y1 - y0
    sx = 1 if dx > 0 else -1
    sy = 1 if dy > 0 else -1
    ax = abs(dx)
    ay = abs(dy)
    x = x0
    y = y0
    if occ[y, x]:
        return False
    ix = 0
    iy = 0
    while ix < ax or iy < ay:
        d = (1 + 2 * ix) * ay - (1 + 2 * iy) * ax
        if d == 0:
            if occ[y, x + sx] or occ[y + sy, x]:
                return False
            x += sx
            y += sy
            ix += 1
            iy += 1
        elif d < 0:
            x += sx
            ix += 1
        else:
            y += sy
            iy += 1
        if x < 0 or y < 0 or x >= width or y >= height or occ[y, x]:
            return False
    return True


@numba.njit(cache=True)
def _shortcut_indices(occ: np.ndarray, cells: np.ndarray) -> np.ndarray:
    """Indices of the cells kept by the greedy shortcut: from each kept cell, the farthest
    later cell still in line of sight."""
    n = cells.shape[0]
    keep = np.empty(n, np.int64)
    keep[0] = 0
    count = 1
    i = 0
    while i < n - 1:
        j = i + 1
        while j + 1 < n and _visible(
            occ, cells[i, 0], cells[i, 1], cells[j + 1, 0], cells[j + 1, 1]
        ):
            j += 1
        keep[count] = j
        count += 1
        i = j
    return keep[:count]


def line_of_sight(grid: OccupancyGrid, a: tuple[int, int], b: tuple[int, int]) -> bool:
    """True when the straight segment between the centres of cells ``a`` and ``b`` is free."""
    if not (grid.in_bounds(a) and grid.in_bounds(b)):
        return False
    return bool(_visible(grid.occupied.view(np.uint8), int(a[0]), int(a[1]), int(b[0]), int(b[1])))


def shortcut(grid: OccupancyGrid, cells: np.ndarray) -> np.ndarray:
    """Drop path vertices that a straight, free segment can skip; returns a subset of cells."""
    cells = np.ascontiguousarray(cells, dtype=np.int64)
    if len(cells) < 3:
        return cells.copy()
    keep = _shortcut_indices(grid.occupied.view(np.uint8), cells)
    return cells[keep]


def warm_up() -> None:
    """Compile (or load from the disk cache) the shortcut kernels outside any timed region."""
    grid = OccupancyGrid(np.zeros((3, 3), dtype=bool))
    shortcut(grid, np.array([[0, 0], [1, 1], [2, 2]]))
