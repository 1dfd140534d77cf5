"""Following a global path: the local planner's target is a point a little ahead on it."""

from __future__ import annotations

import bisect
import math
from dataclasses import dataclass, field

import numba
import numpy as np


@dataclass
class PathTracker:
    """Tracks progress along a polyline and gives the point ``lookahead`` metres ahead.

    Progress only moves forward, and only within ``window`` metres of the last progress,
    so a path that doubles back past the robot is not skipped.
    """

    path: np.ndarray
    lookahead: float = 1.0
    window: float = 3.0
    _s: np.ndarray = field(init=False, repr=False)
    _arc: list[float] = field(init=False, repr=False)
    _points: list[tuple[float, float]] = field(init=False, repr=False)
    _progress: float = field(default=0.0, init=False)

    def __post_init__(self) -> None:
        """Check the path and lookahead, and precompute the arc length at each vertex."""
        p = np.asarray(self.path, dtype=float)
        if p.ndim != 2 or p.shape[1] != 2 or len(p) == 0:
            raise ValueError(f"a path is a non-empty (N, 2) array, got shape {p.shape}")
        if not self.lookahead > 0:
            raise ValueError(f"lookahead must be > 0, got {self.lookahead}")
        self.path = p
        seg = np.linalg.norm(np.diff(p, axis=0), axis=1)
        self._s = np.concatenate([[0.0], np.cumsum(seg)])
        self._arc = self._s.tolist()
        self._points = [(float(a), float(b)) for a, b in p]

    @property
    def length(self) -> float:
        """Arc length of the path (m)."""
        return float(self._s[-1])

    @property
    def progress(self) -> float:
        """Arc length (m) of the point on the path nearest the robot, as last tracked."""
        return self._progress

    def section_ahead(self, distance: float) -> np.ndarray:
        """The path from the tracked progress to ``distance`` metres past it (clipped at
        its end), as a polyline ``(K, 2)``: the exact vertices in between, ends interpolated."""
        s0 = self._progress
        s1 = min(s0 + distance, self.length)
        inner = [self._points[k] for k in range(len(self._arc)) if s0 < self._arc[k] < s1]
        return np.array([self._at(s0), *inner, self._at(s1)], dtype=float)

    def clearance_ahead(self, points: np.ndarray, distance: float) -> float:
        """Smallest distance from any of ``points`` (N, 2) to the path within ``distance``
        metres ahead (inf without points): is something sensed lying on the way?"""
        if len(points) == 0 or len(self._points) == 1:
            return math.inf
        pts = np.ascontiguousarray(points, dtype=np.float64)
        return float(_polyline_clearance(self.section_ahead(distance), pts))

    def target(self, xy: tuple[float, float] | np.ndarray) -> tuple[float, float]:
        """Update progress from the robot's position and return the lookahead point.

        Plain floats over the few segments in the window: this runs every control tick for
        every robot, and numpy's per-call cost dominates on arrays this small.
        """
        x, y = float(xy[0]), float(xy[1])
        p, s = self._points, self._arc
        if len(p) == 1:
            return p[0]
        last = len(p) - 2  # index of the last segment
        lo = min(max(bisect.bisect_right(s, self._progress) - 1, 0), last)
        hi = min(max(bisect.bisect_right(s, self._progress + self.window), lo + 1), last + 1)
        best, along = math.inf, self._progress
        for k in range(lo, hi):
            (ax, ay), (bx, by) = p[k], p[k + 1]
            dx, dy = bx - ax, by - ay
            length2 = max(dx * dx + dy * dy, 1e-18)
            t = min(max(((x - ax) * dx + (y - ay) * dy) / length2, 0.0), 1.0)
            d = math.hypot(ax + t * dx - x, ay + t * dy - y)
            if d < best:
                best, along = d, s[k] + t * math.sqrt(length2)
        self._progress = max(self._progress, along)
        return self._at(min(self._progress + self.lookahead, self.length))

    def _at(self, arc: float) -> tuple[float, float]:
        """The point ``arc`` metres along the path."""
        s, p = self._arc, self._points
        k = min(max(bisect.bisect_right(s, arc) - 1, 0), len(p) - 2)
        seg = s[k + 1] - s[k]
        t = 0.0 if seg <= 0 else min(max((arc - s[k]) / seg, 0.0), 1.0)
        (ax, ay), (bx, by) = p[k], p[k + 1]
        return (ax + t * (bx - ax), ay + t * (by - ay))


@numba.njit(cache=True)
def _polyline_clearance(line: np.ndarray, points: np.ndarray) -> float:
    """Smallest distance from any point to any segment of the polyline (compiled: every robot
    asks this every scan)."""
    best = np.inf
    for i in range(points.shape[0]):
        px, py = points[i, 0], points[i, 1]
        for k in range(line.shape[0] - 1):
            ax, ay = line[k, 0], line[k, 1]
            dx, dy = line[k + 1, 0] - ax, line[k + 1, 1] - ay
            length2 = dx * dx + dy * dy
            t = 0.0 if length2 <= 1e-18 else ((px - ax) * dx + (py - ay) * dy) / length2
            t = min(max(t, 0.0), 1.0)
            ex, ey = ax + t * dx - px, ay + t * dy - py
            d = math.sqrt(ex * ex + ey * ey)
            if d < best:
                best = d
    return best
