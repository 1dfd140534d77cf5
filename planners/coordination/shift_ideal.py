"""The ideal of a shift: the same orders, the same assignment rule and the same coordinator
as the episode, on the roadmap alone (:func:`planners.coordination.ideal.run_lockstep`'s
lockstep hops). Orders done per hour here are what the roadmap allows; the continuous fleet
is reported as a share of it."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from planners.coordination.base import Coordinator, FleetView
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


def ideal_shift(
    roadmap: Roadmap,
    coordinator: Coordinator,
    starts: np.ndarray,
    stations: dict[str, tuple[float, float]],
    orders: Sequence[Order],
    horizon_s: float,
    step_s: float,
    radius: float,
) -> ShiftIdeal:
    """Serve ``orders`` with robots starting at ``starts`` for ``horizon_s`` seconds of
    lockstep hops of ``step_s``: idle robots take waiting orders nearest first (by lanes
    from where they stand to the pick), drive to the pick, then the drop."""
    n = len(starts)
    xy = np.asarray(starts, dtype=float).copy()
    place_of = {name: roadmap.station_places[name] for name in stations}
    order_of = [-1] * n
    stage = np.zeros(n, dtype=np.int64)  # 0 idle, 1 to pick, 2 to drop
    waiting: list[int] = []
    done_times: list[float] = []
    released = 0
    ones, radii = np.ones(n, dtype=bool), np.full(n, radius)
    steps = int(horizon_s / step_s)
    for k in range(steps + 1):
        t = k * step_s
        while released < len(orders) and orders[released].released_s <= t:
            waiting.append(released)
            released += 1
        here = np.array([roadmap.nearest(p) for p in xy])
        _arrive(here, stage, order_of, orders, place_of, done_times, t)
        _assign(roadmap, here, stage, order_of, orders, place_of, waiting)
        if k == steps:
            break
        goals = np.full((n, 2), np.nan)
        for i in np.nonzero(stage > 0)[0]:
            o = orders[order_of[i]]
            goals[i] = roadmap.centres[place_of[o.pick if stage[i] == 1 else o.drop]]
        view = FleetView(t, xy, np.zeros(n), np.zeros(n), radii, np.ones(n), ones, ones,
                         goals, stage > 0)  # fmt: skip
        if k == 0:
            coordinator.reset(view)
        coordinator.step(view)
        holds = coordinator.holds  # type: ignore[attr-defined]
        for i in range(n):
            if holds.target(i) >= 0:
                xy[i] = roadmap.centres[holds.target(i)]
    service = [d - r for d, r in done_times]
    return ShiftIdeal(
        released, len(done_times), float(steps * step_s), step_s,
        float(np.median(service)) if service else None,
    )  # fmt: skip


def _arrive(
    here: np.ndarray, stage: np.ndarray, order_of: list[int], orders: Sequence[Order],
    place_of: dict[str, int], done: list[tuple[float, float]], t: float,
) -> None:  # fmt: skip
    """Robots on their pick move on to the drop; robots on their drop are done."""
    for i in np.nonzero(stage > 0)[0]:
        o = orders[order_of[i]]
        if stage[i] == 1 and here[i] == place_of[o.pick]:
            stage[i] = 2
        if stage[i] == 2 and here[i] == place_of[o.drop]:
            done.append((t, o.released_s))
            stage[i], order_of[i] = 0, -1


def _assign(
    roadmap: Roadmap, here: np.ndarray, stage: np.ndarray, order_of: list[int],
    orders: Sequence[Order], place_of: dict[str, int], waiting: list[int],
) -> None:  # fmt: skip
    """Waiting orders, in release order, to the idle robots nearest their picks."""
    idle = stage == 0
    if not waiting or not idle.any():
        return
    picks = sorted({orders[k].pick for k in waiting})
    rows = {name: r for r, name in enumerate(picks)}
    dist = np.array([roadmap.distances(place_of[p])[here] for p in picks], dtype=float)
    dist[dist < 0] = np.inf
    pairs = nearest_idle([rows[orders[k].pick] for k in waiting], dist, idle)
    taken = set()
    for w, robot in pairs:
        order_of[robot], stage[robot] = waiting[w], 1
        taken.add(w)
    waiting[:] = [k for w, k in enumerate(waiting) if w not in taken]
