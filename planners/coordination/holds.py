"""Which roadmap places each robot holds, and the corridor that clears it to drive.

A robot holds the places its body may be on: the one it stands on, the ones it is cleared
to drive into (the last is its target), and those behind it until it is far enough from
them that a robot entering one cannot touch it. Nobody else enters a held place, so robots
driving between held places cannot meet (the execution rule of an action dependency graph:
enter a place only after the robot before you has left it).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from worlds.roadmap import Roadmap

#: Nobody holds the place.
FREE = -1


@dataclass
class Holds:
    """Every robot's held places, oldest first, and each place's holder."""

    roadmap: Roadmap
    count: int
    holder: np.ndarray = field(init=False)
    held: list[list[int]] = field(init=False)
    #: Bumped when a robot's held places grow: its corridor has changed.
    revision: np.ndarray = field(init=False)

    def __post_init__(self) -> None:
        """Nobody holds anything yet."""
        self.holder = np.full(self.roadmap.size, FREE, dtype=np.int64)
        self.held = [[] for _ in range(self.count)]
        self.revision = np.zeros(self.count, dtype=np.int64)

    def target(self, robot: int) -> int:
        """The last place the robot is cleared to (-1 when it holds none)."""
        h = self.held[robot]
        return h[-1] if h else -1

    def grant(self, robot: int, place: int) -> None:
        """Clear the robot to drive into a free place."""
        assert self.holder[place] == FREE, "a held place cannot be granted"
        self.held[robot].append(place)
        self.holder[place] = robot
        self.revision[robot] += 1

    def turn_back(self, robot: int, place: int) -> None:
        """Clear the robot back into a place behind it that it still holds."""
        h = self.held[robot]
        h.remove(place)
        h.append(place)
        self.revision[robot] += 1

    def release_all(self, robot: int) -> None:
        """The robot left the floor: every place it held is free."""
        for p in self.held[robot]:
            self.holder[p] = FREE
        self.held[robot] = []

    def release_behind(self, robot: int, xy: np.ndarray, clear: float) -> None:
        """Free the places behind the robot that it has driven past and is at least
        ``clear`` (m, centre to centre) away from."""
        h, c = self.held[robot], self.roadmap.centres
        x, y = float(xy[0]), float(xy[1])
        while len(h) > 1:
            (ax, ay), (bx, by) = c[h[0]].tolist(), c[h[1]].tolist()
            past = math.hypot(x - bx, y - by) < math.hypot(ax - bx, ay - by)
            if not (past and math.hypot(x - ax, y - ay) >= clear):
                break
            self.holder[h.pop(0)] = FREE

    def corridor(self, robot: int, xy: np.ndarray, goal: np.ndarray | None) -> np.ndarray:
        """(K, 2) the path the robot is cleared along: from where it is through the centres
        of the places ahead of it, and on to ``goal`` when it stands off the roadmap's
        target place (a station a little away from every place)."""
        h, c = self.held[robot], self.roadmap.centres
        ahead = list(h)
        while len(ahead) > 1:
            first, second = c[ahead[0]], c[ahead[1]]
            if np.hypot(*(xy - second)) < np.hypot(*(first - second)):
                ahead.pop(0)
            else:
                break
        pts = [np.asarray(xy, dtype=float), *(c[p] for p in ahead)]
        if goal is not None:
            pts.append(np.asarray(goal, dtype=float))
        return np.asarray(pts, dtype=float)
