"""Which roadmap places each robot holds, and the corridor that clears it to drive.

A robot holds the places its body may be on: the one it stands on, the ones it is cleared
to drive into (the last is its target), those behind it until it is far enough from
them that a robot entering one cannot touch it, and, while it stands at a station off the
roadmap or while it crosses a diagonal lane, the places beside it that a robot could not
stand on without touching it. Nobody else enters a held place, so robots driving between
held places cannot meet (the execution rule of an action dependency graph:
enter a place only after the robot before you has left it).
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field

import numpy as np

from planners.coordination.kernels import places_left_behind, to_segment
from worlds.roadmap import Roadmap

#: Nobody holds the place.
FREE = -1
#: A robot this far (m) off the line of the lane it drives is steered back onto it (robots on
#: neighbouring lanes pass 0.2 m apart where places are packed tightest; robots drifting
#: further than this toward each other stopped each other for good).
LANE_TOLERANCE = 0.08


@dataclass
class Holds:
    """Every robot's held places, oldest first, and each place's holder."""

    roadmap: Roadmap
    count: int
    holder: np.ndarray = field(init=False)
    held: list[list[int]] = field(init=False)
    #: Places held beside the robot's lane (round a station off the roadmap).
    side: list[list[int]] = field(init=False)
    #: Bumped when a robot's held places grow: its corridor has changed.
    revision: np.ndarray = field(init=False)
    #: (N,) how many places each robot holds, and its target (-1: none).
    counts: np.ndarray = field(init=False)
    targets: np.ndarray = field(init=False)

    def __post_init__(self) -> None:
        """Nobody holds anything yet."""
        self.holder = np.full(self.roadmap.size, FREE, dtype=np.int64)
        self.held = [[] for _ in range(self.count)]
        self.side = [[] for _ in range(self.count)]
        self.revision = np.zeros(self.count, dtype=np.int64)
        self.counts = np.zeros(self.count, dtype=np.int64)
        self.targets = np.full(self.count, -1, dtype=np.int64)
        self._centres: list[tuple[float, float]] = [
            (float(x), float(y)) for x, y in self.roadmap.centres
        ]

    def target(self, robot: int) -> int:
        """The last place the robot is cleared to (-1 when it holds none)."""
        return int(self.targets[robot])

    def grant(self, robot: int, place: int) -> None:
        """Clear the robot to drive into a free place."""
        assert self.holder[place] == FREE, "a held place cannot be granted"
        self.held[robot].append(place)
        self.holder[place] = robot
        self.revision[robot] += 1
        self.counts[robot] += 1
        self.targets[robot] = place

    def turn_back(self, robot: int, place: int) -> None:
        """The robot, holding two places, turns back along the lane between them: the one
        behind it is its target again, the one it was cleared into is behind it and freed
        once it is clear of it."""
        h = self.held[robot]
        assert len(h) == 2 and h[0] == place, "a robot turns back only along its one lane"
        h.reverse()
        self.revision[robot] += 1
        self.targets[robot] = place

    def grant_side(self, robot: int, place: int) -> None:
        """Let the robot's body reach into a free place beside its lane; its target stays."""
        assert self.holder[place] == FREE, "a held place cannot be granted"
        self.side[robot].append(place)
        self.holder[place] = robot
        self.revision[robot] += 1

    def release_side(self, robot: int, xy: np.ndarray, clear: float) -> None:
        """Free the places beside the robot's lane that it is ``clear`` (m, centre to
        centre) of."""
        c, x, y = self._centres, float(xy[0]), float(xy[1])
        kept = []
        for p in self.side[robot]:
            if math.hypot(x - c[p][0], y - c[p][1]) < clear:
                kept.append(p)
            else:
                self.holder[p] = FREE
        self.side[robot] = kept

    def release_all(self, robot: int) -> None:
        """The robot left the floor: every place it held is free."""
        for p in self.held[robot] + self.side[robot]:
            self.holder[p] = FREE
        self.held[robot] = []
        self.side[robot] = []
        self.counts[robot] = 0
        self.targets[robot] = -1

    def progress(self, robot: int, xy: np.ndarray) -> int:
        """Where the robot is along its held places: the index of the place that starts the
        stretch (between two consecutive places) nearest to it."""
        h, c = self.held[robot], self._centres
        x, y = float(xy[0]), float(xy[1])
        best, at = math.inf, 0
        for k in range(len(h) - 1):
            d = to_segment(x, y, *c[h[k]], *c[h[k + 1]])
            if d <= best + 1e-9:
                best, at = d, k
        return at

    def release_behind(self, robot: int, xy: np.ndarray, clear: float) -> None:
        """Free the places the robot has left that it is ``clear`` (m, centre to centre)
        from and stays clear of all the way along the places still ahead of it."""
        self.release_behind_many(
            np.array([robot]), np.asarray(xy, dtype=float)[None], np.array([clear])
        )

    def release_behind_many(self, robots: np.ndarray, xy: np.ndarray, clear: np.ndarray) -> None:
        """:meth:`release_behind` for each of ``robots``, standing at ``xy`` (K, 2) with
        ``clear`` (K,), in one compiled pass."""
        if len(robots) == 0:
            return
        held = [self.held[i] for i in robots.tolist()]
        offsets = np.zeros(len(held) + 1, dtype=np.int64)
        np.cumsum([len(h) for h in held], out=offsets[1:])
        flat = np.fromiter(itertools.chain.from_iterable(held), np.int64, int(offsets[-1]))
        keep = places_left_behind(flat, offsets, xy, clear, self.roadmap.centres)
        gone = np.nonzero(~keep)[0]
        if len(gone) == 0:
            return
        self.holder[flat[gone]] = FREE
        for k in np.unique(np.searchsorted(offsets, gone, side="right") - 1).tolist():
            i, s, e = int(robots[k]), int(offsets[k]), int(offsets[k + 1])
            self.held[i] = [p for p, ok in zip(held[k], keep[s:e].tolist(), strict=True) if ok]
            self.counts[i] = len(self.held[i])

    def corridor(self, robot: int, xy: np.ndarray, goal: np.ndarray | None) -> np.ndarray:
        """(K, 2) the path the robot is cleared along: from where it is through the centres
        of the places ahead of it, and on to ``goal`` when it stands off the roadmap's
        target place (a station a little away from every place)."""
        h, c = self.held[robot], self._centres
        at = self.progress(robot, xy)
        x, y = float(xy[0]), float(xy[1])
        pts = [(x, y)]
        if len(h) > 1:
            # Back onto the lane it is on first: a robot off its lane's line would cut
            # toward places it does not hold.
            (ax, ay), (bx, by) = c[h[at]], c[h[at + 1]]
            dx, dy = bx - ax, by - ay
            f = min(1.0, max(0.0, ((x - ax) * dx + (y - ay) * dy) / max(dx * dx + dy * dy, 1e-12)))
            on_lane = (ax + f * dx, ay + f * dy)
            if math.hypot(x - on_lane[0], y - on_lane[1]) > LANE_TOLERANCE:
                pts.append(on_lane)
        pts += [c[p] for p in (h[at + 1 :] or h[-1:])]
        if goal is not None:
            pts.append((float(goal[0]), float(goal[1])))
        return np.asarray(pts, dtype=float)
