"""The ideal of a shift: the same orders and coordinator as the episode, on the roadmap
alone (:func:`planners.coordination.ideal.run_lockstep`'s lockstep hops). Orders done per
hour here are what the roadmap allows; the continuous fleet is reported as a share of it.

Assignment follows the episode's rule (the idle robot nearest the pick, in release order)
with the roadmap's own distance, lanes from the robot's place to the pick's place."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from planners.coordination.ideal import run_lockstep
from planners.coordination.pibt import PibtCoordinator
from planners.dispatch import nearest_idle
from planners.orders import Order
from worlds.roadmap import Roadmap


@dataclass(frozen=True)
class ShiftIdeal:
    """What the lockstep fleet served over the horizon."""

    orders_released: int
    orders_done: int
    duration_s: float
    step_s: float
    #: Median release-to-drop time of the orders done (s); None when none was.
    service_median_s: float | None

    @property
    def throughput_per_hour(self) -> float:
        """Orders done per hour of the horizon."""
        return self.orders_done * 3600.0 / self.duration_s if self.duration_s > 0 else 0.0


@dataclass
class _OrderGoals:
    """The lockstep's goal source: releases orders, marks picks and drops, assigns."""

    roadmap: Roadmap
    orders: Sequence[Order]
    place_of: dict[str, int]
    count: int
    order_of: list[int] = field(init=False)
    #: 0 idle, 1 to the pick, 2 to the drop.
    stage: np.ndarray = field(init=False)
    waiting: list[int] = field(default_factory=list)
    done: list[tuple[float, float]] = field(default_factory=list)
    released: int = 0

    def __post_init__(self) -> None:
        """Every robot idle, no order released."""
        self.order_of = [-1] * self.count
        self.stage = np.zeros(self.count, dtype=np.int64)

    def __call__(self, t: float, xy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The goals at ``t`` for robots standing at ``xy``."""
        self.update(t, xy)
        goals = np.full((self.count, 2), np.nan)
        for i in np.nonzero(self.stage > 0)[0]:
            o = self.orders[self.order_of[i]]
            place = self.place_of[o.pick if self.stage[i] == 1 else o.drop]
            goals[i] = self.roadmap.centres[place]
        return goals, self.stage > 0

    def update(self, t: float, xy: np.ndarray) -> None:
        """Release what is due, count arrivals, give waiting orders to idle robots."""
        while self.released < len(self.orders) and self.orders[self.released].released_s <= t:
            self.waiting.append(self.released)
            self.released += 1
        here = np.array([self.roadmap.nearest(p) for p in xy])
        self._arrive(here, t)
        self._assign(here)

    def _arrive(self, here: np.ndarray, t: float) -> None:
        """Robots on their pick move on to the drop; robots on their drop are done."""
        for i in np.nonzero(self.stage > 0)[0]:
            o = self.orders[self.order_of[i]]
            if self.stage[i] == 1 and here[i] == self.place_of[o.pick]:
                self.stage[i] = 2
            if self.stage[i] == 2 and here[i] == self.place_of[o.drop]:
                self.done.append((t, o.released_s))
                self.stage[i], self.order_of[i] = 0, -1

    def _assign(self, here: np.ndarray) -> None:
        """Waiting orders, in release order, to the idle robots nearest their picks."""
        idle = self.stage == 0
        if not self.waiting or not idle.any():
            return
        picks = sorted({self.orders[k].pick for k in self.waiting})
        rows = {name: r for r, name in enumerate(picks)}
        dist = np.array(
            [self.roadmap.distances(self.place_of[p])[here] for p in picks], dtype=float
        )
        dist[dist < 0] = np.inf
        pairs = nearest_idle([rows[self.orders[k].pick] for k in self.waiting], dist, idle)
        taken = set()
        for w, robot in pairs:
            self.order_of[robot], self.stage[robot] = self.waiting[w], 1
            taken.add(w)
        self.waiting = [k for w, k in enumerate(self.waiting) if w not in taken]


def ideal_shift(
    roadmap: Roadmap,
    coordinator: PibtCoordinator,
    starts: np.ndarray,
    stations: dict[str, tuple[float, float]],
    orders: Sequence[Order],
    horizon_s: float,
    step_s: float,
    radius: float,
) -> ShiftIdeal:
    """Serve ``orders`` with robots starting at ``starts`` for ``horizon_s`` seconds of
    lockstep hops of ``step_s``: idle robots take waiting orders nearest first, drive to
    the pick, then the drop."""
    place_of = {name: roadmap.station_places[name] for name in stations}
    goals = _OrderGoals(roadmap, orders, place_of, len(starts))
    steps = int(horizon_s / step_s)
    result = run_lockstep(roadmap, coordinator, starts, goals, steps, step_s, radius)
    end = result.positions[-1] if steps else np.asarray(starts, dtype=float)
    goals.update(steps * step_s, end)
    service = [d - r for d, r in goals.done]
    return ShiftIdeal(
        goals.released, len(goals.done), float(steps * step_s), step_s,
        float(np.median(service)) if service else None,
    )  # fmt: skip
