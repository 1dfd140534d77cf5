"""Following a global path: the local planner's target is a point a little ahead on it."""

from __future__ import annotations

from dataclasses import dataclass, field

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
    _progress: float = field(default=0.0, init=False)

    def __post_init__(self) -> None:
        p = np.asarray(self.path, dtype=float)
        if p.ndim != 2 or p.shape[1] != 2 or len(p) == 0:
            raise ValueError(f"a path is a non-empty (N, 2) array, got shape {p.shape}")
        if not self.lookahead > 0:
            raise ValueError(f"lookahead must be > 0, got {self.lookahead}")
        self.path = p
        seg = np.linalg.norm(np.diff(p, axis=0), axis=1)
        self._s = np.concatenate([[0.0], np.cumsum(seg)])

    @property
    def length(self) -> float:
        """Arc length of the path (m)."""
        return float(self._s[-1])

    @property
    def progress(self) -> float:
        """Arc length (m) of the point on the path nearest the robot, as last tracked."""
        return self._progress

    def points_ahead(self, distance: float, count: int) -> np.ndarray:
        """``count`` points evenly along the path from the tracked progress to ``distance``
        metres past it (clipped at the path's end), ``(count, 2)``."""
        s = np.linspace(self._progress, min(self._progress + distance, self.length), count)
        p = self.path
        return np.stack([np.interp(s, self._s, p[:, 0]), np.interp(s, self._s, p[:, 1])], axis=1)

    def target(self, xy: tuple[float, float] | np.ndarray) -> tuple[float, float]:
        """Update progress from the robot's position and return the lookahead point."""
        x = np.asarray(xy, dtype=float)
        p, s = self.path, self._s
        if len(p) == 1:
            return (float(p[0, 0]), float(p[0, 1]))
        last = len(p) - 2  # index of the last segment
        lo = min(max(int(np.searchsorted(s, self._progress, side="right")) - 1, 0), last)
        hi = min(
            max(int(np.searchsorted(s, self._progress + self.window, side="right")), lo + 1),
            last + 1,
        )
        a = p[lo:hi]
        b = p[lo + 1 : hi + 1]
        d = b - a
        length2 = np.maximum((d * d).sum(axis=1), 1e-18)
        t = np.clip(((x - a) * d).sum(axis=1) / length2, 0.0, 1.0)
        closest = a + t[:, None] * d
        k = int(np.argmin(np.hypot(*(closest - x).T)))
        along = s[lo + k] + t[k] * np.sqrt(length2[k])
        self._progress = max(self._progress, float(along))
        goal_s = min(self._progress + self.lookahead, self.length)
        tx = float(np.interp(goal_s, s, p[:, 0]))
        ty = float(np.interp(goal_s, s, p[:, 1]))
        return (tx, ty)
