"""Deterministic grid layouts: parametric warehouses, random fields, the paper's stand-in map.

These build plain :class:`OccupancyGrid` values; scenario files (meshes, robots) build on them.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from worlds.grid import Cell, OccupancyGrid


@dataclass(frozen=True)
class WarehouseGridSpec:
    """Shelf rows along x, ``shelf_depth`` cells thick, split by ``aisle``-wide aisles.

    Every ``block_length`` cells a cross aisle ``cross_aisle`` wide cuts the rows, and a free
    ``margin`` runs round the whole floor so its corners are reachable.
    """

    width: int
    height: int
    shelf_depth: int = 2
    aisle: int = 3
    block_length: int = 20
    cross_aisle: int = 3
    margin: int = 3


def warehouse_grid(spec: WarehouseGridSpec, resolution: float = 1.0) -> OccupancyGrid:
    """Rasterise a warehouse floor of parallel shelf rows with aisles and cross aisles."""
    occ = np.zeros((spec.height, spec.width), dtype=bool)
    x0, x1 = spec.margin, spec.width - spec.margin
    y = spec.margin
    pitch_x = spec.block_length + spec.cross_aisle
    while y + spec.shelf_depth <= spec.height - spec.margin:
        x = x0
        while x < x1:
            occ[y : y + spec.shelf_depth, x : min(x + spec.block_length, x1)] = True
            x += pitch_x
        y += spec.shelf_depth + spec.aisle
    name = f"warehouse-{spec.width}x{spec.height}"
    return OccupancyGrid(occ, resolution, name=name)


def random_grid(
    width: int,
    height: int,
    density: float,
    rng: np.random.Generator,
    keep_free: tuple[Cell, ...] = (),
) -> OccupancyGrid:
    """Blocked cells drawn independently with probability ``density``; ``keep_free`` stay free."""
    occ = rng.random((height, width)) < density
    for ix, iy in keep_free:
        occ[iy, ix] = False
    return OccupancyGrid(occ, name=f"random-{width}x{height}-{density:g}")


def random_rectangles_grid(
    width: int,
    height: int,
    count: int,
    max_side: int,
    rng: np.random.Generator,
    keep_free: tuple[Cell, ...] = (),
) -> OccupancyGrid:
    """``count`` axis-aligned rectangles with sides 1..``max_side`` cells, placed at random."""
    occ = np.zeros((height, width), dtype=bool)
    for _ in range(count):
        w, h = rng.integers(1, max_side + 1, size=2)
        x, y = rng.integers(0, width), rng.integers(0, height)
        occ[y : y + h, x : x + w] = True
    for ix, iy in keep_free:
        occ[iy, ix] = False
    return OccupancyGrid(occ, name=f"rectangles-{width}x{height}-{count}")


def paper_exp1_cells() -> tuple[Cell, ...]:
    """The eight start and goal cells of experiment 1, 0-based."""
    return tuple(paper_exp1_cell(xy) for pair in PAPER_EXP1_PAIRS for xy in pair)


#: Experiment 1 of the paper: start/goal pairs in its 1-based (x, y) cell numbering.
PAPER_EXP1_PAIRS: tuple[tuple[tuple[int, int], tuple[int, int]], ...] = (
    ((4, 4), (29, 27)),
    ((3, 12), (29, 3)),
    ((6, 21), (29, 23)),
    ((8, 29), (28, 4)),
)

#: Rectangles (x, y, width, height) of the stand-in map, 1-based like the paper's axes.
_PAPER_EXP1_BLOCKS: tuple[tuple[int, int, int, int], ...] = (
    (6, 6, 3, 5),
    (12, 3, 2, 8),
    (17, 5, 5, 3),
    (24, 6, 2, 9),
    (7, 14, 6, 2),
    (15, 11, 3, 7),
    (20, 17, 7, 2),
    (3, 17, 2, 7),
    (9, 19, 4, 4),
    (15, 22, 2, 6),
    (20, 23, 4, 3),
    (26, 25, 2, 4),
    (11, 26, 3, 2),
    (21, 9, 2, 5),
    (27, 19, 2, 2),
)


def paper_exp1_cell(xy: tuple[int, int]) -> Cell:
    """Convert the paper's 1-based (x, y) cell numbering to a 0-based grid cell."""
    return (xy[0] - 1, xy[1] - 1)


def paper_exp1_grid() -> OccupancyGrid:
    """A deterministic 30 m x 30 m stand-in for the paper's experiment-1 map (1 m cells).

    The paper shows its map only as a figure; this keeps its size and its four start/goal
    cells free, with rectangular obstacles of similar scale. It is a stand-in, not a copy.
    """
    occ = np.zeros((30, 30), dtype=bool)
    for x, y, w, h in _PAPER_EXP1_BLOCKS:
        occ[y - 1 : y - 1 + h, x - 1 : x - 1 + w] = True
    return OccupancyGrid(occ, 1.0, name="paper-exp1-standin")
