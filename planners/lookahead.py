"""Following a global path: the local planner's target is a point a little ahead on it."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numba
import numpy as np

from planners.pyfloat import py_hypot, py_max, py_min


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
    #: The progress (m) in a one-element array, which the compiled tick updates in place.
    state: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        """Check the path and lookahead, and precompute the arc length at each vertex."""
        p = np.ascontiguousarray(np.asarray(self.path, dtype=float))
        if p.ndim != 2 or p.shape[1] != 2 or len(p) == 0:
            raise ValueError(f"a path is a non-empty (N, 2) array, got shape {p.shape}")
        if not self.lookahead > 0:
            raise ValueError(f"lookahead must be > 0, got {self.lookahead}")
        self.path = p
        seg = np.linalg.norm(np.diff(p, axis=0), axis=1)
        self._s = np.ascontiguousarray(np.concatenate([[0.0], np.cumsum(seg)]))
        self.lookahead = float(self.lookahead)
        self.window = float(self.window)
        self.state = np.zeros(1)

    @property
    def arc(self) -> np.ndarray:
        """(N,) arc length (m) at each vertex."""
        return self._s

    @property
    def length(self) -> float:
        """Arc length of the path (m)."""
        return float(self._s[-1])

    @property
    def progress(self) -> float:
        """Arc length (m) of the point on the path nearest the robot, as last tracked."""
        return float(self.state[0])

    def section_ahead(self, distance: float) -> np.ndarray:
        """The path from the tracked progress to ``distance`` metres past it (clipped at
        its end), as a polyline ``(K, 2)``: the exact vertices in between, ends interpolated."""
        return section_kernel(self.path, self._s, self.progress, float(distance))

    def clearance_ahead(self, points: np.ndarray, distance: float) -> float:
        """Smallest distance from any of ``points`` (N, 2) to the path within ``distance``
        metres ahead (inf without points): is something sensed lying on the way?"""
        pts = np.ascontiguousarray(points, dtype=np.float64).reshape(-1, 2)
        return float(clearance_kernel(self.path, self._s, self.progress, float(distance), pts))

    def target(self, xy: tuple[float, float] | np.ndarray) -> tuple[float, float]:
        """Update progress from the robot's position and return the lookahead point (one
        compiled call: this runs every control tick for every robot)."""
        return track_kernel(
            self.path, self._s, self.state, self.lookahead, self.window,
            float(xy[0]), float(xy[1]),
        )  # fmt: skip


@numba.njit(cache=True)
def _bisect_right(s: np.ndarray, value: float) -> int:
    """Python's ``bisect.bisect_right`` on the sorted arc lengths."""
    lo, hi = 0, s.shape[0]
    while lo < hi:
        mid = (lo + hi) // 2
        if value < s[mid]:
            hi = mid
        else:
            lo = mid + 1
    return lo


@numba.njit(cache=True)
def point_at(p: np.ndarray, s: np.ndarray, arc: float) -> tuple[float, float]:
    """The point ``arc`` metres along the polyline ``p`` with vertex arc lengths ``s``."""
    k = min(max(_bisect_right(s, arc) - 1, 0), p.shape[0] - 2)
    seg = s[k + 1] - s[k]
    t = 0.0 if seg <= 0 else py_min(py_max((arc - s[k]) / seg, 0.0), 1.0)
    ax, ay, bx, by = p[k, 0], p[k, 1], p[k + 1, 0], p[k + 1, 1]
    return (ax + t * (bx - ax), ay + t * (by - ay))


@numba.njit(cache=True)
def track_kernel(
    p: np.ndarray, s: np.ndarray, state: np.ndarray, lookahead: float, window: float,
    x: float, y: float,
) -> tuple[float, float]:  # fmt: skip
    """:meth:`PathTracker.target` on the tracker's arrays: the progress in ``state[0]``
    moves to the nearest point within the window (never back); the lookahead point."""
    if p.shape[0] == 1:
        return (p[0, 0], p[0, 1])
    progress = state[0]
    last = p.shape[0] - 2
    lo = min(max(_bisect_right(s, progress) - 1, 0), last)
    hi = min(max(_bisect_right(s, progress + window), lo + 1), last + 1)
    best, along = math.inf, progress
    for k in range(lo, hi):
        ax, ay, bx, by = p[k, 0], p[k, 1], p[k + 1, 0], p[k + 1, 1]
        dx, dy = bx - ax, by - ay
        length2 = py_max(dx * dx + dy * dy, 1e-18)
        t = py_min(py_max(((x - ax) * dx + (y - ay) * dy) / length2, 0.0), 1.0)
        d = py_hypot(ax + t * dx - x, ay + t * dy - y)
        if d < best:
            best, along = d, s[k] + t * math.sqrt(length2)
    progress = py_max(progress, along)
    state[0] = progress
    return point_at(p, s, py_min(progress + lookahead, s[s.shape[0] - 1]))


@numba.njit(cache=True)
def section_kernel(p: np.ndarray, s: np.ndarray, s0: float, distance: float) -> np.ndarray:
    """The polyline from arc ``s0`` to ``distance`` past it (clipped at the end): the
    vertices strictly in between, the ends interpolated."""
    s1 = py_min(s0 + distance, s[s.shape[0] - 1])
    inner = 0
    for k in range(s.shape[0]):
        if s0 < s[k] < s1:
            inner += 1
    out = np.empty((inner + 2, 2), np.float64)
    out[0, 0], out[0, 1] = point_at(p, s, s0) if p.shape[0] > 1 else (p[0, 0], p[0, 1])
    j = 1
    for k in range(s.shape[0]):
        if s0 < s[k] < s1:
            out[j, 0], out[j, 1] = p[k, 0], p[k, 1]
            j += 1
    out[j, 0], out[j, 1] = point_at(p, s, s1) if p.shape[0] > 1 else (p[0, 0], p[0, 1])
    return out


@numba.njit(cache=True)
def clearance_kernel(
    p: np.ndarray, s: np.ndarray, s0: float, distance: float, points: np.ndarray
) -> float:
    """:meth:`PathTracker.clearance_ahead` from progress ``s0``: inf without points or for a
    one-point path."""
    if points.shape[0] == 0 or p.shape[0] == 1:
        return math.inf
    return _polyline_clearance(section_kernel(p, s, s0, distance), points)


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
