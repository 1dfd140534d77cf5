"""Deadlock watch over a wait-for graph: who waits for whom, and who has stopped getting on.

Every tick each robot waits for at most one other (the coordinator's reason, else the safety
layer's), so the graph is a set of chains and cycles. A cycle that lasts
:data:`CYCLE_MIN_S` is a deadlock: its members cannot move until one gives up its claim. A
robot with work that has not moved :data:`PROGRESS_DISTANCE` in :data:`NO_PROGRESS_S` is
reported too, whatever the graph says. Each report and its resolution is an event.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from planners.outcomes import EventKind

#: A wait-for cycle is a deadlock once it has lasted this long (s); shorter ones are robots
#: passing each other.
CYCLE_MIN_S = 1.0
#: A robot with work that moved less than PROGRESS_DISTANCE (m) in NO_PROGRESS_S (s) has
#: made no progress.
NO_PROGRESS_S = 20.0
PROGRESS_DISTANCE = 0.3


@dataclass(frozen=True)
class WatchEvent:
    """One report for one robot (``robot`` is its index), with the event's details."""

    kind: EventKind
    robot: int
    detail: dict[str, float | str]


def cycles(waits_for: np.ndarray) -> list[tuple[int, ...]]:
    """Every cycle of a graph where robot i waits for ``waits_for[i]`` (-1: nobody), each
    as its members from the lowest index on."""
    n = len(waits_for)
    state = np.zeros(n, dtype=np.int8)  # 0 unseen, 1 on the current walk, 2 done
    out: list[tuple[int, ...]] = []
    for start in range(n):
        walk: list[int] = []
        v = start
        while 0 <= v < n and state[v] == 0:
            state[v] = 1
            walk.append(v)
            v = int(waits_for[v])
        if 0 <= v < n and state[v] == 1:
            loop = walk[walk.index(v) :]
            k = loop.index(min(loop))
            out.append(tuple(loop[k:] + loop[:k]))
        for w in walk:
            state[w] = 2
    return out


@dataclass
class _Open:
    """A cycle being watched: its id, since when, and whether it was reported."""

    name: str
    since: float
    reported: bool = False


@dataclass
class DeadlockWatch:
    """The watch's state over one episode."""

    count: int
    ids: list[str]
    cycle_min_s: float = CYCLE_MIN_S
    no_progress_s: float = NO_PROGRESS_S
    _open: dict[tuple[int, ...], _Open] = field(default_factory=dict)
    _anchor: np.ndarray | None = None
    _anchor_t: np.ndarray | None = None
    _stuck_since: dict[int, float] = field(default_factory=dict)
    #: Deadlocks reported so far.
    deadlocks: int = 0

    def update(
        self, t: float, waits_for: np.ndarray, reasons: list[str], xy: np.ndarray,
        busy: np.ndarray,
    ) -> list[WatchEvent]:  # fmt: skip
        """This tick's graph and positions; the reports and resolutions they bring."""
        events = self._cycles(t, waits_for, reasons, xy)
        events += self._progress(t, xy, busy)
        return events

    def _cycles(
        self, t: float, waits_for: np.ndarray, reasons: list[str], xy: np.ndarray
    ) -> list[WatchEvent]:
        """Open, report and close cycles."""
        events: list[WatchEvent] = []
        now = set(cycles(waits_for))
        for members in now - set(self._open):
            self._open[members] = _Open(f"c{len(self._open) + self.deadlocks + 1}", t)
        for members, c in list(self._open.items()):
            names = ",".join(self.ids[i] for i in members)
            if members not in now:
                del self._open[members]
                if c.reported:
                    detail = {"members": names, "cycle": c.name, "duration_s": t - c.since}
                    events += [WatchEvent(EventKind.DEADLOCK_RESOLVED, i, detail) for i in members]
                continue
            if not c.reported and t - c.since >= self.cycle_min_s - 1e-9:
                c.reported = True
                self.deadlocks += 1
                c.name = f"c{self.deadlocks}"
                x, y = (float(v) for v in xy[list(members)].mean(axis=0))
                detail = {
                    "members": names, "cycle": c.name, "x": x, "y": y,
                    "reason": reasons[members[0]],
                }  # fmt: skip
                events += [WatchEvent(EventKind.DEADLOCK, i, dict(detail)) for i in members]
        return events

    def _progress(self, t: float, xy: np.ndarray, busy: np.ndarray) -> list[WatchEvent]:
        """Report robots with work that have not moved, and their moving again."""
        if self._anchor is None or self._anchor_t is None:
            self._anchor, self._anchor_t = xy.copy(), np.full(len(xy), t)
        moved = np.hypot(*(xy - self._anchor).T) >= PROGRESS_DISTANCE
        reset = moved | ~busy
        events: list[WatchEvent] = []
        for i in np.nonzero(reset)[0]:
            since = self._stuck_since.pop(int(i), None)
            if since is not None:
                events.append(
                    WatchEvent(EventKind.PROGRESS_RESUMED, int(i), {"duration_s": t - since})
                )
        self._anchor[reset] = xy[reset]
        self._anchor_t[reset] = t
        late = ~reset & (t - self._anchor_t >= self.no_progress_s - 1e-9)
        for i in np.nonzero(late)[0]:
            if int(i) not in self._stuck_since:
                self._stuck_since[int(i)] = float(self._anchor_t[i])
                detail = {
                    "threshold_s": self.no_progress_s,
                    "x": float(xy[i, 0]),
                    "y": float(xy[i, 1]),
                }
                events.append(WatchEvent(EventKind.NO_PROGRESS, int(i), detail))
        return events

    def unresolved(self) -> int:
        """Deadlocks still open."""
        return sum(c.reported for c in self._open.values())
