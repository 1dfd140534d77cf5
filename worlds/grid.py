"""The occupancy grid: cells, resolution and origin, world<->cell conversion, inflation.

Cells follow the ROS convention: ``occupied[iy, ix]``, cell (0, 0) has its lower-left corner at
``origin`` and y grows with the row index. A cell is addressed as ``(ix, iy)`` everywhere.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

Cell = tuple[int, int]


@dataclass(frozen=True, eq=False)
class OccupancyGrid:
    """A 2-D boolean grid of blocked cells with a metric frame; it owns a read-only copy."""

    occupied: np.ndarray
    resolution: float = 1.0
    origin: tuple[float, float] = (0.0, 0.0)
    name: str = field(default="grid", compare=False)

    def __post_init__(self) -> None:
        occ = np.array(self.occupied, dtype=bool, copy=True, order="C")
        if occ.ndim != 2 or occ.shape[0] < 1 or occ.shape[1] < 1:
            raise ValueError(f"occupancy must be a non-empty 2-D array, got shape {occ.shape}")
        if not (self.resolution > 0 and math.isfinite(self.resolution)):
            raise ValueError(f"resolution must be a positive number, got {self.resolution}")
        occ.setflags(write=False)
        object.__setattr__(self, "occupied", occ)
        origin = tuple(float(v) for v in self.origin)
        if len(origin) != 2 or not all(math.isfinite(v) for v in origin):
            raise ValueError(f"origin must be two finite numbers, got {self.origin}")
        object.__setattr__(self, "origin", origin)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, OccupancyGrid):
            return NotImplemented
        return (
            self.resolution == other.resolution
            and self.origin == other.origin
            and np.array_equal(self.occupied, other.occupied)
        )

    def __hash__(self) -> int:
        return hash((self.occupied.shape, self.resolution, self.origin, self.occupied.tobytes()))

    @property
    def width(self) -> int:
        """Number of columns (cells along x)."""
        return int(self.occupied.shape[1])

    @property
    def height(self) -> int:
        """Number of rows (cells along y)."""
        return int(self.occupied.shape[0])

    def in_bounds(self, cell: Cell) -> bool:
        """True when ``(ix, iy)`` lies on the grid."""
        ix, iy = cell
        return 0 <= ix < self.width and 0 <= iy < self.height

    def is_free(self, cell: Cell) -> bool:
        """True when the cell is on the grid and not blocked."""
        return self.in_bounds(cell) and not bool(self.occupied[cell[1], cell[0]])

    def cell_to_world(self, cells: np.ndarray | Cell) -> np.ndarray:
        """Centres in metres of one cell ``(ix, iy)`` or an ``(N, 2)`` array of them."""
        c = np.asarray(cells, dtype=float)
        return (c + 0.5) * self.resolution + np.asarray(self.origin)

    def world_to_cell(self, xy: np.ndarray | tuple[float, float]) -> np.ndarray:
        """The integer cell ``(ix, iy)`` holding each world point (not clipped to the grid)."""
        p = (np.asarray(xy, dtype=float) - np.asarray(self.origin)) / self.resolution
        return np.floor(p).astype(np.int64)

    def from_top_left(self, x: int, y: int) -> Cell:
        """Convert map-file coordinates (column, row from the top-left, as MovingAI) to a cell."""
        return (int(x), self.height - 1 - int(y))

    def to_top_left(self, cell: Cell) -> tuple[int, int]:
        """Inverse of :meth:`from_top_left`."""
        return (int(cell[0]), self.height - 1 - int(cell[1]))

    def inflated(self, radius: float) -> OccupancyGrid:
        """Block every cell whose centre is closer than ``radius`` metres to a blocked cell.

        Distance is true Euclidean distance from the cell centre to the nearest point of a
        blocked cell's square, so a disc of that radius at any free centre touches no
        blocked square. A radius of zero returns the grid unchanged.
        """
        if radius < 0 or not math.isfinite(radius):
            raise ValueError(f"inflation radius must be >= 0, got {radius}")
        if radius == 0:
            return self
        return OccupancyGrid(
            inflate(self.occupied, radius / self.resolution),
            self.resolution,
            self.origin,
            name=self.name,
        )


def _row_dilate(occ: np.ndarray, half_width: int) -> np.ndarray:
    """Dilate each row by ``half_width`` cells to both sides (a sliding-window max)."""
    if half_width <= 0:
        return occ.copy()
    width = occ.shape[1]
    csum = np.zeros((occ.shape[0], width + 1), dtype=np.int32)
    np.cumsum(occ, axis=1, out=csum[:, 1:])
    lo = np.clip(np.arange(width) - half_width, 0, width)
    hi = np.clip(np.arange(width) + half_width + 1, 0, width)
    return (csum[:, hi] - csum[:, lo]) > 0


def inflate(occupied: np.ndarray, radius_cells: float) -> np.ndarray:
    """Euclidean inflation of a boolean grid by ``radius_cells`` (centre-to-square distance).

    A cell at offset (dx, dy) from a blocked cell is within reach when
    ``max(|dx| - 1/2, 0)**2 + max(|dy| - 1/2, 0)**2 < radius**2``. For each row offset the
    reachable columns form one interval, so the disc is a stack of row dilations: O(r * N).
    """
    occ = np.asarray(occupied, dtype=bool)
    out = occ.copy()
    if radius_cells <= 0:
        return out
    reach = math.ceil(radius_cells + 0.5)
    r2 = radius_cells * radius_cells
    height = occ.shape[0]
    for dy in range(-reach, reach + 1):
        if abs(dy) >= height:
            continue
        ey = max(abs(dy) - 0.5, 0.0)
        rest = r2 - ey * ey
        if rest <= 0:
            continue
        half = math.ceil(math.sqrt(rest) + 0.5) - 1
        if half < 0:
            continue
        rows = _row_dilate(occ, half)
        if dy >= 0:
            out[dy:height] |= rows[0 : height - dy]
        else:
            out[0 : height + dy] |= rows[-dy:height]
    return out
