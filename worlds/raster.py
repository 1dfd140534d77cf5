"""Rasterise obstacle footprints into an occupancy grid, conservatively.

A cell is blocked when an obstacle's footprint overlaps the inside of the cell's square (a
footprint edge lying on a grid line does not block the cell beyond it), so every footprint
still lies inside the union of blocked squares. Inflating that grid by a robot radius
then blocks every centre where the robot's disc could touch an obstacle: the grid and the
exact geometry in :mod:`worlds.collision` agree on which centres are safe.
"""

from __future__ import annotations

import math
from collections import defaultdict
from collections.abc import Mapping, Sequence

import numpy as np
import trimesh

from worlds.grid import OccupancyGrid
from worlds.scenario import Floor, StaticObstacle
from worlds.shapes import footprint_polygons

CIRCLE_TOLERANCE_CELLS = 0.05
"""How far (in cells) a cylinder's footprint polygon may reach outside the true circle."""

TOUCH_EPS = 1e-9
"""Metres by which squares are shrunk in the test, so mere touching (also after rounding)
does not block a cell."""

_CHUNK_ELEMENTS = 1 << 22  # candidate cells x polygon sides per vectorised pass


def grid_shape(floor: Floor) -> tuple[int, int]:
    """(height, width) in cells: the floor size over the resolution, rounded up."""
    res = floor.resolution
    nx = max(1, math.ceil(floor.size[0] / res - 1e-9))
    ny = max(1, math.ceil(floor.size[1] / res - 1e-9))
    return ny, nx


def rasterise(
    obstacles: Sequence[StaticObstacle],
    floor: Floor,
    meshes: Mapping[str, trimesh.Trimesh] | None = None,
) -> OccupancyGrid:
    """Block every cell whose square's inside meets an obstacle's footprint; origin (0, 0).

    ``meshes`` may hold world-frame meshes by obstacle name, so mesh files are not read
    again. Footprints are split into convex polygons and tested against all cells of their
    bounding box at once with the separating-axis test.
    """
    res = float(floor.resolution)
    occupied = np.zeros(grid_shape(floor), dtype=bool)
    tolerance = CIRCLE_TOLERANCE_CELLS * res
    by_sides: dict[int, list[np.ndarray]] = defaultdict(list)
    for ob in obstacles:
        mesh = meshes.get(ob.name) if meshes is not None else None
        for poly in footprint_polygons(ob, tolerance, mesh):
            by_sides[len(poly)].append(poly)
    for polys in by_sides.values():
        mark_convex_polygons(occupied, np.asarray(polys, dtype=float), res)
    return OccupancyGrid(occupied, res, (0.0, 0.0), name="raster")


def mark_convex_polygons(occupied: np.ndarray, polys: np.ndarray, res: float) -> None:
    """Set every cell of ``occupied`` whose square's inside meets one of (K, V, 2) convex polygons.

    Cells are squares ``[ix*res, (ix+1)*res] x [iy*res, (iy+1)*res]``. The candidates are the
    cells of each polygon's bounding box (which settles the x and y axes); the remaining
    separating axes are the polygon's edge normals.
    """
    height, width = occupied.shape
    lo = polys.min(axis=1)
    hi = polys.max(axis=1)
    ix0 = np.maximum(np.floor((lo[:, 0] + TOUCH_EPS) / res).astype(np.int64), 0)
    iy0 = np.maximum(np.floor((lo[:, 1] + TOUCH_EPS) / res).astype(np.int64), 0)
    ix1 = np.minimum(np.ceil((hi[:, 0] - TOUCH_EPS) / res).astype(np.int64) - 1, width - 1)
    iy1 = np.minimum(np.ceil((hi[:, 1] - TOUCH_EPS) / res).astype(np.int64) - 1, height - 1)
    nx = ix1 - ix0 + 1
    ny = iy1 - iy0 + 1
    keep = (nx > 0) & (ny > 0)
    if not keep.any():
        return
    polys, ix0, iy0, nx, ny = polys[keep], ix0[keep], iy0[keep], nx[keep], ny[keep]

    # Edge normals (not normalised) and the polygon's extent along each.
    edges = np.roll(polys, -1, axis=1) - polys
    normals = np.stack([edges[..., 1], -edges[..., 0]], axis=-1)  # (K, V, 2)
    proj = np.einsum("kvd,kwd->kvw", normals, polys)  # (K, V normals, V vertices)
    pmin = proj.min(axis=2)
    pmax = proj.max(axis=2)
    half = 0.5 * res * np.abs(normals).sum(axis=2)  # the square's half-extent per normal
    slack = TOUCH_EPS * np.hypot(normals[..., 0], normals[..., 1])
    pmin = pmin - half + slack
    pmax = pmax + half - slack

    counts = nx * ny
    for start, stop in _chunks(counts, max(1, _CHUNK_ELEMENTS // polys.shape[1])):
        c = counts[start:stop]
        k = np.repeat(np.arange(start, stop), c)
        offsets = np.cumsum(c) - c
        local = np.arange(int(c.sum())) - np.repeat(offsets, c)
        cx = ix0[k] + local % nx[k]
        cy = iy0[k] + local // nx[k]
        px = (cx + 0.5) * res
        py = (cy + 0.5) * res
        centre = normals[k, :, 0] * px[:, None] + normals[k, :, 1] * py[:, None]  # (T, V)
        hit = np.all((centre > pmin[k]) & (centre < pmax[k]), axis=1)
        occupied[cy[hit], cx[hit]] = True


def _chunks(counts: np.ndarray, limit: int) -> list[tuple[int, int]]:
    """Split polygons into consecutive runs of about ``limit`` candidate cells each."""
    cum = np.cumsum(counts)
    cuts = np.searchsorted(cum, np.arange(limit, int(cum[-1]), limit), side="right")
    bounds = np.unique(np.concatenate([[0], cuts, [len(counts)]]))
    return list(zip(bounds[:-1].tolist(), bounds[1:].tolist(), strict=True))
