"""The fleet roadmap: places a robot can stand on, one robot each, and the lanes between them.

Places lie on a rectilinear lattice over the floor. Its lines run through every station (so
a robot at a station's place stands on the station) and are filled in between at most
``2 * (radius + margin)`` apart and, where the stations allow, at least ``2 * radius + gap``
apart, so robots on neighbouring places never touch. A place exists where a robot's disc,
grown by the margin, is clear of every obstacle; two neighbouring places are joined when the
straight lane between them is clear too. Coordinators (``planners.coordination``) move
robots from place to place; the lattice's index grid is also an occupancy grid, so the
global search plans routes on it.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from worlds.grid import OccupancyGrid
from worlds.scenario import Station

#: A robot's disc grows by this (m) when places and lanes are checked against obstacles.
PLACE_MARGIN = 0.15
#: Surface gap (m) between two robots standing on neighbouring places, where it fits.
PLACE_GAP = 0.2
#: Station coordinates closer than this (m) on one axis share a lattice line.
SNAP = 0.05
#: A station this close (m) to a place's centre is on it: a robot standing on the place has
#: arrived (within the environment's goal tolerance).
ON_PLACE = 0.15
#: The neighbour slots of a place: east, north, west, south.
DIRECTIONS: tuple[tuple[int, int], ...] = ((1, 0), (0, 1), (-1, 0), (0, -1))
#: The diagonal slots: north-east, north-west, south-west, south-east. A robot on a
#: diagonal lane passes closer than two radii to the two places at its corners, so a
#: coordinator clears it only while it holds those too.
DIAGONALS: tuple[tuple[int, int], ...] = ((1, 1), (-1, 1), (-1, -1), (1, -1))


@dataclass(frozen=True)
class Roadmap:
    """Places (``centres``, ids 0..P-1), their lattice cells and their neighbours."""

    xs: np.ndarray
    ys: np.ndarray
    #: (ny, nx) place id at lattice cell (i, j) as ``ids[j, i]``, -1 where there is none.
    ids: np.ndarray
    centres: np.ndarray
    #: (P, 2) lattice cell (i, j) of each place.
    cells: np.ndarray
    #: (P, 4) neighbour place ids along :data:`DIRECTIONS`, -1 where there is no lane.
    neighbours: np.ndarray
    #: The place nearest each station.
    station_places: dict[str, int]
    #: Stations further than :data:`ON_PLACE` from their place: a robot drives the rest of
    #: the way off the roadmap.
    off_roadmap: tuple[str, ...]
    #: The disc radius (m) the roadmap was built for.
    radius: float
    #: (P, 4) diagonal neighbour place ids along :data:`DIAGONALS`, -1 where there is no
    #: lane, and (P, 4, 2) the two places at each diagonal's corners (-1: no place there).
    diagonals: np.ndarray = field(default_factory=lambda: np.zeros((0, 4), dtype=np.int64))
    corners: np.ndarray = field(default_factory=lambda: np.zeros((0, 4, 2), dtype=np.int64))
    _cache: dict[int, np.ndarray] = field(default_factory=dict, repr=False, compare=False)

    @property
    def size(self) -> int:
        """The number of places."""
        return len(self.centres)

    def lattice_grid(self) -> OccupancyGrid:
        """The lattice as an occupancy grid (a cell per lattice point, free where there is
        a place), for planning routes over places with the grid search. Lanes missing
        between two free neighbours are not shown; routes are checked against them."""
        return OccupancyGrid(self.ids < 0, 1.0, (0.0, 0.0), name="roadmap")

    def place_at(self, cell: tuple[int, int]) -> int:
        """The place at lattice cell (i, j), or -1."""
        i, j = cell
        if 0 <= i < len(self.xs) and 0 <= j < len(self.ys):
            return int(self.ids[j, i])
        return -1

    def nearest(self, xy: Sequence[float] | np.ndarray) -> int:
        """The place whose centre is nearest a point (-1 on an empty roadmap)."""
        if self.size == 0:
            return -1
        d = np.hypot(self.centres[:, 0] - xy[0], self.centres[:, 1] - xy[1])
        return int(np.argmin(d))

    def nearest_free(self, points: np.ndarray) -> np.ndarray:
        """A distinct place for each point, nearest first in the points' order (a point
        whose nearest places are taken gets the nearest one left; -1 when none is)."""
        taken = np.zeros(self.size, dtype=bool)
        out = np.full(len(points), -1, dtype=np.int64)
        for k, (x, y) in enumerate(np.asarray(points, dtype=float).reshape(-1, 2)):
            d = np.hypot(self.centres[:, 0] - x, self.centres[:, 1] - y)
            d[taken] = np.inf
            if self.size and np.isfinite(d.min()):
                out[k] = int(np.argmin(d))
                taken[out[k]] = True
        return out

    def distances(self, goal: int) -> np.ndarray:
        """(P,) lanes from every place to ``goal`` (breadth first; -1 where unreachable),
        cached per goal."""
        got = self._cache.get(goal)
        if got is None:
            got = hop_distances(self.neighbours, goal)
            got.setflags(write=False)
            self._cache[goal] = got
        return got


def hop_distances(neighbours: np.ndarray, goal: int) -> np.ndarray:
    """(P,) the number of lanes from each place to ``goal``; -1 where it cannot be reached."""
    n = len(neighbours)
    dist = np.full(n, -1, dtype=np.int64)
    if not 0 <= goal < n:
        return dist
    dist[goal] = 0
    frontier = np.array([goal])
    level = 0
    while len(frontier):
        level += 1
        nxt = neighbours[frontier].reshape(-1)
        nxt = np.unique(nxt[nxt >= 0])
        nxt = nxt[dist[nxt] < 0]
        dist[nxt] = level
        frontier = nxt
    return dist


def lattice_lines(
    low: float, high: float, needed: Sequence[float], widest: float, narrowest: float
) -> np.ndarray:
    """Coordinates from ``low`` to ``high`` through every ``needed`` one (within
    :data:`SNAP`), evenly filled in at most ``widest`` apart. A needed coordinate closer than
    ``narrowest`` to the one before it is left out (its station shares the line before)."""
    anchors = _anchors([v for v in needed if low <= v <= high], narrowest)
    if not anchors:
        anchors = [low + ((high - low) % widest) / 2.0]
    lines: list[float] = []
    first, last = anchors[0], anchors[-1]
    lines.extend(first - k * widest for k in range(int((first - low) // widest), 0, -1))
    for a, b in itertools.pairwise(anchors):
        gap = b - a
        steps = max(1, min(math.ceil(gap / widest - 1e-9), math.floor(gap / narrowest + 1e-9)))
        lines.extend(a + (b - a) * k / steps for k in range(steps))
    lines.append(last)
    lines.extend(last + k * widest for k in range(1, int((high - last) // widest) + 1))
    return np.asarray(lines, dtype=float)


def _anchors(values: Sequence[float], narrowest: float) -> list[float]:
    """The coordinates lines must run through: values within :data:`SNAP` share one; where
    two are closer than ``narrowest``, the one more stations share wins."""
    groups: list[list[float]] = []
    for v in sorted(values):
        if groups and v - groups[-1][0] < SNAP:
            groups[-1].append(float(v))
        else:
            groups.append([float(v)])
    kept: list[float] = []
    for g in sorted(groups, key=lambda g: (-len(g), g[0])):
        centre = float(np.mean(g))
        if all(abs(centre - k) >= narrowest for k in kept):
            kept.append(centre)
    return sorted(kept)


def build_roadmap(
    inflated: OccupancyGrid,
    floor: tuple[float, float],
    stations: Sequence[Station],
    radius: float,
    margin: float = PLACE_MARGIN,
    gap: float = PLACE_GAP,
) -> Roadmap:
    """The roadmap over a grid already inflated by ``radius + margin`` (cells a robot's
    grown disc would overlap are blocked), through the stations."""
    widest = 2.0 * (radius + margin)
    narrowest = min(widest, 2.0 * radius + gap)
    reach = radius + margin
    pts = [s.position for s in stations]
    xs = lattice_lines(reach, floor[0] - reach, [p[0] for p in pts], widest, narrowest)
    ys = lattice_lines(reach, floor[1] - reach, [p[1] for p in pts], widest, narrowest)
    gx, gy = np.meshgrid(xs, ys)
    free = _free(inflated, np.stack([gx.ravel(), gy.ravel()], axis=1)).reshape(gx.shape)
    ids = np.full(gx.shape, -1, dtype=np.int64)
    jj, ii = np.nonzero(free)
    ids[jj, ii] = np.arange(len(jj))
    cells = np.stack([ii, jj], axis=1)
    centres = np.stack([xs[ii], ys[jj]], axis=1)
    neighbours = _lanes(inflated, ids, cells, centres)
    diagonals = _lanes(inflated, ids, cells, centres, DIAGONALS)
    corners = _corners(ids, cells)
    station_places: dict[str, int] = {}
    off: list[str] = []
    for s in stations:
        if len(centres) == 0:
            break
        d = np.hypot(centres[:, 0] - s.position[0], centres[:, 1] - s.position[1])
        station_places[s.name] = int(np.argmin(d))
        if d.min() > ON_PLACE:
            off.append(s.name)
    return Roadmap(
        xs,
        ys,
        ids,
        centres,
        cells,
        neighbours,
        station_places,
        tuple(off),
        float(radius),
        diagonals,
        corners,
    )


def _free(grid: OccupancyGrid, points: np.ndarray) -> np.ndarray:
    """(N,) True for points on free cells of the grid (off the grid is blocked)."""
    c = grid.world_to_cell(points)
    inside = (c[:, 0] >= 0) & (c[:, 0] < grid.width) & (c[:, 1] >= 0) & (c[:, 1] < grid.height)
    out = np.zeros(len(points), dtype=bool)
    out[inside] = ~grid.occupied[c[inside, 1], c[inside, 0]]
    return out


def _corners(ids: np.ndarray, cells: np.ndarray) -> np.ndarray:
    """(P, 4, 2) the places beside each diagonal: one step along x, one along y."""
    ny, nx = ids.shape
    out = np.full((len(cells), 4, 2), -1, dtype=np.int64)
    for d, (di, dj) in enumerate(DIAGONALS):
        for k, (ci, cj) in enumerate(((di, 0), (0, dj))):
            i2, j2 = cells[:, 0] + ci, cells[:, 1] + cj
            ok = (i2 >= 0) & (i2 < nx) & (j2 >= 0) & (j2 < ny)
            out[ok, d, k] = ids[j2[ok], i2[ok]]
    return out


def _lanes(
    grid: OccupancyGrid, ids: np.ndarray, cells: np.ndarray, centres: np.ndarray,
    directions: tuple[tuple[int, int], ...] = DIRECTIONS,
) -> np.ndarray:  # fmt: skip
    """(P, 4) neighbours along ``directions`` joined by a lane whose every point is on a
    free cell."""
    n = len(cells)
    out = np.full((n, 4), -1, dtype=np.int64)
    ny, nx = ids.shape
    for d, (di, dj) in enumerate(directions):
        i2, j2 = cells[:, 0] + di, cells[:, 1] + dj
        ok = (i2 >= 0) & (i2 < nx) & (j2 >= 0) & (j2 < ny)
        other = np.full(n, -1, dtype=np.int64)
        other[ok] = ids[j2[ok], i2[ok]]
        has = np.nonzero(other >= 0)[0]
        if len(has) == 0:
            continue
        a, b = centres[has], centres[other[has]]
        steps = max(2, int(np.ceil(np.max(np.hypot(*(b - a).T)) / (grid.resolution / 2))) + 1)
        f = np.linspace(0.0, 1.0, steps)
        samples = a[:, None, :] + (b - a)[:, None, :] * f[None, :, None]
        clear = _free(grid, samples.reshape(-1, 2)).reshape(len(has), steps).all(axis=1)
        out[has[clear], d] = other[has[clear]]
    return out


def bridges(neighbours: np.ndarray) -> list[tuple[int, int]]:
    """Lanes that lie on no cycle (removing one splits the roadmap): the places beyond a
    bridge are a dead end, where robots can block each other for good."""
    n = len(neighbours)
    disc = np.full(n, -1, dtype=np.int64)
    low = np.zeros(n, dtype=np.int64)
    out: list[tuple[int, int]] = []
    timer = 0
    for root in range(n):
        if disc[root] >= 0:
            continue
        disc[root] = low[root] = timer
        timer += 1
        stack: list[tuple[int, int, int]] = [(root, -1, 0)]
        while stack:
            v, parent, k = stack[-1]
            if k < 4:
                stack[-1] = (v, parent, k + 1)
                w = int(neighbours[v, k])
                if w < 0 or w == parent:
                    continue
                if disc[w] < 0:
                    disc[w] = low[w] = timer
                    timer += 1
                    stack.append((w, v, 0))
                else:
                    low[v] = min(low[v], disc[w])
                continue
            stack.pop()
            if parent >= 0:
                low[parent] = min(low[parent], low[v])
                if low[v] > disc[parent]:
                    out.append((parent, v))
    return out


def dead_ends(neighbours: np.ndarray) -> np.ndarray:
    """(P,) a zone id for each place beyond a bridge (-1 on the roadmap's cycles): each
    zone is a dead end that one robot at a time may enter."""
    n = len(neighbours)
    cut = {frozenset(b) for b in bridges(neighbours)}
    comp = np.full(n, -1, dtype=np.int64)
    sizes: list[int] = []
    for root in range(n):
        if comp[root] >= 0:
            continue
        label = len(sizes)
        comp[root] = label
        todo, size = [root], 0
        while todo:
            v = todo.pop()
            size += 1
            for w in neighbours[v]:
                w = int(w)
                if w >= 0 and comp[w] < 0 and frozenset((v, w)) not in cut:
                    comp[w] = label
                    todo.append(w)
        sizes.append(size)
    zone = np.full(n, -1, dtype=np.int64)
    if not sizes:
        return zone
    core = {i for i, s in enumerate(sizes) if s > 1 and s >= max(sizes) / 4}
    outside = ~np.isin(comp, list(core))
    # Places outside the cycles, joined only through other such places, form one zone.
    label = 0
    for root in np.nonzero(outside)[0]:
        if zone[root] >= 0:
            continue
        zone[root] = label
        todo = [int(root)]
        while todo:
            v = todo.pop()
            for w in neighbours[v]:
                w = int(w)
                if w >= 0 and outside[w] and zone[w] < 0:
                    zone[w] = label
                    todo.append(w)
        label += 1
    return zone
