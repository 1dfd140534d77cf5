"""Who takes which order: the nearest idle robot by free-path distance; and the nearest free
place (a park station) for a robot with nothing to do.

Distances are shortest paths over an inflated occupancy grid (8-connected, octile step
costs, no corner cutting), not straight lines: a robot behind a shelf row is far from a
station just across it. One distance field per station is computed once, from the station's
cell, and cached; a robot's distance is then a lookup at its cell. The nearest free place is
one search from all free places at once, each cell labelled with the place it is nearest.
Cells that the inflation blocks (a robot standing close to a shelf, a station by its rack)
are read at their nearest free cell, plus the way there.
"""

from __future__ import annotations

import heapq
import math
from collections.abc import Sequence

import numba
import numpy as np
from scipy import ndimage

from worlds.grid import OccupancyGrid

SQRT2 = math.sqrt(2.0)
#: The grid's 8 neighbour offsets (dx, dy); the first four are orthogonal.
_STEPS = np.array(
    [(1, 0), (-1, 0), (0, 1), (0, -1), (1, 1), (1, -1), (-1, 1), (-1, -1)], dtype=np.int64
)


@numba.njit(cache=True)
def _dijkstra(
    blocked: np.ndarray, xs: np.ndarray, ys: np.ndarray, d0: np.ndarray, steps: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """(H, W) shortest 8-connected path lengths in cells from the nearest of the free source
    cells (xs[k], ys[k]), each starting at d0[k], and which source that is; inf and -1 where
    no path goes. A diagonal step needs both orthogonal cells beside it free."""
    h, w = blocked.shape
    dist = np.full((h, w), np.inf)
    label = np.full((h, w), -1, dtype=np.int64)
    heap = [(0.0, 0)]
    heap.pop()
    for k in range(len(xs)):
        if d0[k] < dist[ys[k], xs[k]]:
            dist[ys[k], xs[k]] = d0[k]
            label[ys[k], xs[k]] = k
            heapq.heappush(heap, (d0[k], ys[k] * w + xs[k]))
    while heap:
        d, node = heapq.heappop(heap)
        y, x = node // w, node % w
        if d > dist[y, x]:
            continue
        for k in range(8):
            dx, dy = steps[k, 0], steps[k, 1]
            nx, ny = x + dx, y + dy
            if nx < 0 or ny < 0 or nx >= w or ny >= h or blocked[ny, nx]:
                continue
            cost = 1.0
            if k >= 4:
                if blocked[y, nx] or blocked[ny, x]:
                    continue
                cost = SQRT2
            nd = d + cost
            if nd < dist[ny, nx]:
                dist[ny, nx] = nd
                label[ny, nx] = label[y, x]
                heapq.heappush(heap, (nd, ny * w + nx))
    return dist, label


def warm_up() -> None:
    """Compile (or load from the disk cache) the distance kernel once, outside timed ticks."""
    one = np.zeros(1, dtype=np.int64)
    _dijkstra(np.zeros((2, 2), dtype=np.uint8), one, one, np.zeros(1), _STEPS)


class DistanceFields:
    """Free-path distances (m) over one inflated grid from station points, each field
    computed on first use and kept (float32: a field is a few hundred kB)."""

    def __init__(self, grid: OccupancyGrid) -> None:
        """``grid`` is the occupancy grid inflated for the robots these distances serve."""
        self.grid = grid
        occ = grid.occupied
        self._blocked = occ.astype(np.uint8)
        self._none = np.zeros_like(self._blocked)
        self._any_free = bool((~occ).any())
        if self._any_free:
            gap, (iy, ix) = ndimage.distance_transform_edt(occ, return_indices=True)
        else:
            gap, iy, ix = np.zeros(occ.shape), *np.indices(occ.shape)
        #: Each cell's nearest free cell (itself when free) and how far that is (m).
        self._near_x, self._near_y = ix, iy
        self._near_m = gap * grid.resolution
        self._fields: dict[tuple[int, int], np.ndarray] = {}
        #: The last nearest-target search: its key (targets, free) and (distance, label).
        self._nearest: tuple[tuple[bytes, bytes], tuple[np.ndarray, np.ndarray]] | None = None

    def _cells(self, xy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The grid cells (ix, iy) of world points, clipped onto the grid."""
        cells = self.grid.world_to_cell(np.asarray(xy, dtype=float).reshape(-1, 2))
        ix = np.clip(cells[:, 0], 0, self.grid.width - 1)
        iy = np.clip(cells[:, 1], 0, self.grid.height - 1)
        return ix, iy

    def _snap(self, xy: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The free cells (ix, iy) nearest world points, and the way (m) to each."""
        ix, iy = self._cells(xy)
        return self._near_x[iy, ix], self._near_y[iy, ix], self._near_m[iy, ix]

    def _source(self, point: Sequence[float]) -> tuple[np.ndarray, float]:
        """The cached field of the free cell nearest ``point``, and the way (m) to it."""
        sx, sy, gap = self._snap(np.asarray(point, dtype=float))
        key = (int(sx[0]), int(sy[0]))
        field = self._fields.get(key)
        if field is None:
            if self._any_free:
                xs, ys = np.array([key[0]]), np.array([key[1]])
                cells, _ = _dijkstra(self._blocked, xs, ys, np.zeros(1), _STEPS)
                field = (cells * self.grid.resolution).astype(np.float32)
            else:
                field = np.full(self._blocked.shape, np.inf, dtype=np.float32)
            field.setflags(write=False)
            self._fields[key] = field
        return field, float(gap[0])

    def prepare(self, points: Sequence[Sequence[float]]) -> None:
        """Compute the fields of these points now (before an episode's first tick)."""
        for p in points:
            self._source(p)

    def field(self, point: Sequence[float]) -> np.ndarray:
        """(H, W) distance (m) from ``point`` to every cell over free cells; inf where none
        goes. A blocked source counts from its nearest free cell, plus the way there."""
        field, offset = self._source(point)
        return field.astype(float) + offset

    def distances(self, point: Sequence[float], xy: np.ndarray) -> np.ndarray:
        """(R,) free-path distance (m) from ``point`` to each of the (R, 2) points ``xy``."""
        field, offset = self._source(point)
        nx, ny, gap = self._snap(xy)
        return field[ny, nx].astype(float) + gap + offset

    def nearest(
        self, xy: np.ndarray, targets: np.ndarray, free: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """For each of the (R, 2) points ``xy``: the free target (an index into the (P, 2)
        ``targets``) nearest it by free path, -1 when none can be reached, and how far (m).
        One search runs from every free target at once; the last one is kept, so asking
        again with the same free targets costs only lookups."""
        free = np.asarray(free, dtype=bool).reshape(-1)
        targets = np.asarray(targets, dtype=float).reshape(-1, 2)
        key = (targets.tobytes(), free.tobytes())
        if self._nearest is None or self._nearest[0] != key:
            self._nearest = (key, self._labelled(targets, free))
        dist, label = self._nearest[1]
        nx, ny, gap = self._snap(xy)
        got = label[ny, nx]
        return got, np.where(got >= 0, dist[ny, nx] + gap, np.inf)

    def _labelled(self, targets: np.ndarray, free: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Distance (m) from the nearest free target to every cell, and which target."""
        index = np.flatnonzero(free)
        if not self._any_free or not len(index):
            return np.full(self._blocked.shape, np.inf), np.full(self._blocked.shape, -1)
        tx, ty, tgap = self._snap(targets[index])
        res = self.grid.resolution
        cells, label = _dijkstra(self._blocked, tx, ty, tgap / res, _STEPS)
        return cells * res, np.where(label >= 0, index[np.maximum(label, 0)], -1)


def nearest_idle(
    order_rows: Sequence[int] | np.ndarray, distances: np.ndarray, idle: np.ndarray
) -> list[tuple[int, int]]:
    """(order, robot) pairs: the orders, in the given (release) order, each take the idle
    robot with the smallest ``distances[order_rows[k], robot]`` (ties: the lower robot index).
    ``distances`` is (S, R), a row per pick station; an order that no idle robot can reach
    (every distance inf) takes none and waits."""
    d = np.asarray(distances, dtype=float)
    free = np.array(idle, dtype=bool, copy=True).reshape(-1)
    pairs: list[tuple[int, int]] = []
    for k, row in enumerate(order_rows):
        if not free.any():
            break
        cost = np.where(free, d[int(row)], np.inf)
        robot = int(np.argmin(cost))
        if not math.isfinite(cost[robot]):
            continue
        pairs.append((k, robot))
        free[robot] = False
    return pairs
