"""Fleet figures of a lifelong episode, defined once: orders rebuilt from the event stream,
service times, utilisation, waiting, deadlock cycles, and the series the plots draw.

The runner feeds these its own events and per-tick samples at the end of an episode, the
analysis the events and ``/aisle/state`` of a log; both go through the same functions, so
the figures agree exactly. Events are plain ``(kind, robot, time, detail)`` tuples
(:func:`plain_events` converts the runner's and the log reader's event objects).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np

from planners.outcomes import EventKind

#: One event as the fleet figures read it: kind, robot ("" for the fleet), time (s), detail.
Event = tuple[str, str, float, Mapping[str, Any]]

#: A robot slower than this (m/s) while it holds an order is waiting.
WAIT_SPEED = 0.05

_ORDER_KINDS = frozenset(
    {
        EventKind.ORDER_RELEASED,
        EventKind.ORDER_ASSIGNED,
        EventKind.ORDER_PICKED,
        EventKind.ORDER_DONE,
    }
)


class EventLike(Protocol):
    """What the runner's RobotEvent and the analysis' LoggedEvent have in common."""

    @property
    def kind(self) -> str: ...
    @property
    def robot(self) -> str: ...
    @property
    def time(self) -> float: ...
    @property
    def detail(self) -> Mapping[str, Any]: ...


def plain_events(events: Iterable[EventLike]) -> tuple[Event, ...]:
    """Events as (kind, robot, time, detail) tuples, sorted by time, robot and kind (a
    stable order, so the runner's and the log's event lists give the same figures)."""
    out = [(str(e.kind), str(e.robot), float(e.time), e.detail) for e in events]
    return tuple(sorted(out, key=lambda e: (e[2], e[1], e[0])))


def has_orders(events: Iterable[Event]) -> bool:
    """True when the episode had an order stream (any order event): a lifelong episode."""
    return any(kind in _ORDER_KINDS for kind, _, _, _ in events)


# ----------------------------------------------------------------------------- orders
@dataclass(frozen=True)
class OrderRecord:
    """One order's life: released, given to a robot, picked, dropped (None: not yet)."""

    order: str
    pick: str
    drop: str
    released_s: float
    robot: str | None = None
    assigned_s: float | None = None
    picked_s: float | None = None
    done_s: float | None = None

    @property
    def service_s(self) -> float | None:
        """Release to drop, for a done order."""
        return None if self.done_s is None else self.done_s - self.released_s


def _float(detail: Mapping[str, Any], key: str) -> float | None:
    """A numeric detail, None when absent or not a number."""
    value = detail.get(key)
    if isinstance(value, bool) or not isinstance(value, int | float):
        return None
    return float(value)


def orders_from_events(events: Iterable[Event]) -> tuple[OrderRecord, ...]:
    """Every order of the episode from its order_* events, by release time then id.

    The release time is the ``released_s`` the assignment or the drop carries (the order
    stream's own number), else the order_released event's time; the robot and assignment
    time are the order's last assignment; picked and done are their events' times.
    """
    fields: dict[str, dict[str, Any]] = {}
    for kind, robot, t, detail in sorted(events, key=lambda e: (e[2], e[1], e[0])):
        if kind not in _ORDER_KINDS:
            continue
        order = str(detail.get("order", ""))
        rec = fields.setdefault(order, {"order": order, "pick": "", "drop": ""})
        for key in ("pick", "drop"):
            if key in detail:
                rec[key] = str(detail[key])
        released = _float(detail, "released_s")
        if released is not None:
            rec["released_detail"] = released
        if kind == EventKind.ORDER_RELEASED:
            rec.setdefault("released_event", t)
        elif kind == EventKind.ORDER_ASSIGNED:
            rec["robot"], rec["assigned_s"] = robot, t
        elif kind == EventKind.ORDER_PICKED:
            rec["picked_s"] = t
            rec.setdefault("robot", robot)
        elif kind == EventKind.ORDER_DONE:
            rec["done_s"] = t
            rec.setdefault("robot", robot)
    out = []
    for rec in fields.values():
        released = rec.pop("released_detail", None)
        event_time = rec.pop("released_event", None)
        if released is None:
            released = event_time if event_time is not None else rec.get("assigned_s", 0.0)
        out.append(OrderRecord(released_s=float(released), **rec))
    return tuple(sorted(out, key=lambda o: (o.released_s, o.order)))


def service_times(orders: Iterable[OrderRecord]) -> np.ndarray:
    """Release-to-drop seconds of every done order."""
    return np.array([o.service_s for o in orders if o.service_s is not None], dtype=float)


def service_stats(orders: Iterable[OrderRecord]) -> tuple[float | None, float | None]:
    """Median and 95th percentile (numpy's linear interpolation) of the service times;
    (None, None) when no order was done."""
    s = service_times(orders)
    if not len(s):
        return None, None
    median, p95 = np.percentile(s, [50.0, 95.0])
    return float(median), float(p95)


# ----------------------------------------------------------------------------- holding
@dataclass(frozen=True)
class Holding:
    """A robot holding an order: from its assignment to its drop, to the next assignment of
    the order to another robot, or to the robot's end (end_s)."""

    robot: str
    order: str
    start_s: float
    end_s: float


def holdings(events: Iterable[Event], ends: Mapping[str, float]) -> tuple[Holding, ...]:
    """Every time a robot held an order; ``ends`` is when each robot's run ended (the
    episode's end for a robot still working)."""
    assigned: dict[str, tuple[str, float]] = {}
    out: list[Holding] = []

    def close(order: str, t: float) -> None:
        robot, start = assigned.pop(order)
        end = min(t, ends.get(robot, t))
        out.append(Holding(robot, order, start, max(end, start)))

    for kind, robot, t, detail in sorted(events, key=lambda e: (e[2], e[1], e[0])):
        order = str(detail.get("order", ""))
        if kind == EventKind.ORDER_ASSIGNED:
            if order in assigned:
                close(order, t)
            assigned[order] = (robot, t)
        elif kind == EventKind.ORDER_DONE and order in assigned:
            close(order, t)
    for order in list(assigned):
        robot, start = assigned[order]
        close(order, ends.get(robot, start))
    return tuple(sorted(out, key=lambda h: (h.robot, h.start_s, h.order)))


def _merged(spans: Iterable[tuple[float, float]]) -> list[tuple[float, float]]:
    """Overlapping [start, end) spans joined."""
    out: list[tuple[float, float]] = []
    for start, end in sorted(spans):
        if out and start <= out[-1][1]:
            out[-1] = (out[-1][0], max(out[-1][1], end))
        else:
            out.append((start, end))
    return out


def utilisation(held: Iterable[Holding], robots: int, duration_s: float) -> float:
    """Time robots held an order (each robot's spans joined), over robots x duration."""
    if robots <= 0 or duration_s <= 0:
        return 0.0
    by_robot: dict[str, list[tuple[float, float]]] = {}
    for h in held:
        by_robot.setdefault(h.robot, []).append((h.start_s, h.end_s))
    busy = sum(e - s for spans in by_robot.values() for s, e in _merged(spans))
    return busy / (robots * duration_s)


def idle_while_waiting(
    orders: Iterable[OrderRecord], held: Iterable[Holding], ends: Mapping[str, float],
    duration_s: float,
) -> float:  # fmt: skip
    """The longest stretch (s) in which an order waited for a robot (released, not yet
    given to one) while a robot still running (``ends``: when each robot's run ended) held
    no order. Orders go out every tick, so this stays at a tick unless assignment fails."""
    waiting = [(o.released_s, duration_s if o.assigned_s is None else o.assigned_s) for o in orders]
    waiting = _merged((a, b) for a, b in waiting if b > a)
    if not waiting:
        return 0.0
    by_robot: dict[str, list[tuple[float, float]]] = {r: [] for r in ends}
    for h in held:
        by_robot.setdefault(h.robot, []).append((h.start_s, h.end_s))
    idle: list[tuple[float, float]] = []
    for robot, end in ends.items():
        t = 0.0
        for start, stop in _merged(by_robot[robot]):
            if start > t:
                idle.append((t, min(start, end)))
            t = max(t, stop)
        if end > t:
            idle.append((t, end))
    idle = _merged((a, b) for a, b in idle if b > a)
    longest, k = 0.0, 0
    for a, b in waiting:
        while k < len(idle) and idle[k][1] <= a:
            k += 1
        for c, d in idle[k:]:
            if c >= b:
                break
            longest = max(longest, min(b, d) - max(a, c))
    return longest


# ----------------------------------------------------------------------------- ticks
@dataclass(frozen=True, eq=False)
class RobotTicks:
    """One robot's per-tick samples as the fleet figures read them: time (s), position
    (m), speed (m/s) and whether it was running on the floor (parallel arrays)."""

    robot: str
    t: np.ndarray
    x: np.ndarray
    y: np.ndarray
    v: np.ndarray
    running: np.ndarray


def work_mask(ticks: RobotTicks, held: Iterable[Holding]) -> np.ndarray:
    """The robot's running ticks at which it held an order (start <= t < end)."""
    t = np.asarray(ticks.t, dtype=float)
    steps = np.zeros(len(t) + 1, dtype=np.int64)
    for h in held:
        if h.robot == ticks.robot:
            steps[np.searchsorted(t, h.start_s, "left")] += 1
            steps[np.searchsorted(t, h.end_s, "left")] -= 1
    return (np.cumsum(steps[:-1]) > 0) & np.asarray(ticks.running, dtype=bool)


def _waiting(ticks: RobotTicks, work: np.ndarray) -> np.ndarray:
    """Ticks with work at which the robot was slower than WAIT_SPEED."""
    return work & (np.abs(np.nan_to_num(np.asarray(ticks.v, dtype=float))) < WAIT_SPEED)


def wait_share(fleet: Sequence[RobotTicks], held: Sequence[Holding]) -> float | None:
    """Share of robot-ticks with work in which the robot stood (|v| < WAIT_SPEED); None
    when no robot ever held an order."""
    work = [work_mask(r, held) for r in fleet]
    total = sum(int(w.sum()) for w in work)
    if not total:
        return None
    waited = sum(int(_waiting(r, w).sum()) for r, w in zip(fleet, work, strict=True))
    return waited / total


def wait_positions(fleet: Sequence[RobotTicks], held: Sequence[Holding]) -> np.ndarray:
    """(M, 2) x, y of every robot-tick with work in which the robot waited."""
    parts = []
    for r in fleet:
        waiting = _waiting(r, work_mask(r, held))
        parts.append(np.column_stack([np.asarray(r.x)[waiting], np.asarray(r.y)[waiting]]))
    return np.concatenate(parts).astype(float) if parts else np.zeros((0, 2))


# ----------------------------------------------------------------------------- deadlocks
@dataclass(frozen=True)
class DeadlockRecord:
    """One wait-for cycle: its id, members, where and when it began, why, and how long it
    lasted (None while unresolved). ``timed`` is False for the pairwise deadlock events of
    older logs, which log no resolution: they count, but have no duration."""

    cycle: str
    members: tuple[str, ...]
    start_s: float
    x: float | None
    y: float | None
    reason: str
    duration_s: float | None
    timed: bool = True


def deadlocks_from_events(events: Iterable[Event]) -> tuple[DeadlockRecord, ...]:
    """Every deadlock cycle by its id (one event per member), with its resolution; an event
    without a cycle id (older logs: ``with`` the other robot) is the cycle of its pair."""
    starts: dict[str, dict[str, Any]] = {}
    resolved: dict[str, float] = {}
    for kind, robot, t, detail in sorted(events, key=lambda e: (e[2], e[1], e[0])):
        if kind == EventKind.DEADLOCK:
            timed = "cycle" in detail
            members = (
                str(detail.get("members", robot)).split(",")
                if timed
                else [robot, str(detail.get("with", ""))]
            )
            cycle = str(detail["cycle"]) if timed else "pair:" + ",".join(sorted(members))
            rec = starts.setdefault(
                cycle,
                {"start": t, "members": set(), "x": _float(detail, "x"), "y": _float(detail, "y"),
                 "reason": str(detail.get("reason", "")), "timed": timed},
            )  # fmt: skip
            rec["members"].update(m for m in members if m)
        elif kind == EventKind.DEADLOCK_RESOLVED and "cycle" in detail:
            cycle = str(detail["cycle"])
            if cycle in starts and cycle not in resolved:
                took = _float(detail, "duration_s")
                resolved[cycle] = took if took is not None else t - starts[cycle]["start"]
    return tuple(
        DeadlockRecord(
            cycle, tuple(sorted(r["members"])), r["start"], r["x"], r["y"], r["reason"],
            resolved.get(cycle) if r["timed"] else None, r["timed"],
        )
        for cycle, r in sorted(starts.items(), key=lambda kv: (kv[1]["start"], kv[0]))
    )  # fmt: skip


def deadlock_time(records: Iterable[DeadlockRecord], end_s: float) -> float:
    """Seconds robots spent in deadlock cycles: resolved ones their duration, unresolved
    ones counted to ``end_s`` (older pairwise events have no time)."""
    return float(
        sum(
            r.duration_s if r.duration_s is not None else max(end_s - r.start_s, 0.0)
            for r in records
            if r.timed
        )
    )


def unresolved(records: Iterable[DeadlockRecord]) -> int:
    """Cycles that never resolved (older pairwise events are not counted)."""
    return sum(1 for r in records if r.timed and r.duration_s is None)


# ----------------------------------------------------------------------------- series
def throughput_series(
    orders: Iterable[OrderRecord], duration_s: float, bin_s: float = 60.0
) -> tuple[np.ndarray, np.ndarray]:
    """Orders done per time bin: bin edges from 0 (the last bin ends at ``duration_s``)
    and the count of orders done in each [edge, next edge)."""
    if not (bin_s > 0 and math.isfinite(bin_s)):
        raise ValueError(f"bin_s must be a positive number, got {bin_s!r}")
    end = max(float(duration_s), 0.0)
    n = max(1, math.ceil(end / bin_s - 1e-9))
    edges = np.minimum(np.arange(n + 1, dtype=float) * bin_s, end if end > 0 else bin_s)
    done = np.array([o.done_s for o in orders if o.done_s is not None], dtype=float)
    idx = np.clip(np.floor(done / bin_s).astype(np.int64), 0, n - 1)
    return edges, np.bincount(idx, minlength=n)[:n]
