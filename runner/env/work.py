"""Work in a lifelong episode: orders released by sim time, given to the nearest idle robot,
picked and dropped; idle robots sent to free park stations.

Each tick the environment calls :meth:`Shift.update` after it has moved the robots and
checked arrivals: due orders are released (a fleet event), orders of robots that ended
before their drop wait again, waiting orders go in release order to the idle robot nearest
their pick station by free-path distance (see :mod:`planners.dispatch`), and with
``on_done: park`` each idle robot not on a park station heads for the nearest free one.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from planners.dispatch import DistanceFields, nearest_idle
from planners.dispatch import warm_up as warm_up_dispatch
from planners.orders import order_generator, order_stream
from planners.outcomes import FLEET_EVENT, EventKind
from runner.env.orders import OrderBook, OrderRecord
from runner.env.state import RobotEvent, RobotState
from runner.env.tasks import Task
from worlds.scenario import OnDone, Station
from worlds.world import World

#: Dispatch distances run over the grid inflated by a robot's radius and this margin (m),
#: the widest margin the robots' routes keep (runner.policy.routing.PATH_MARGINS).
DISPATCH_MARGIN = 0.15


class Shift:
    """A lifelong episode's order book and the rules that hand out work; the distance fields
    are kept from one episode to the next (the world does not change)."""

    def __init__(self, world: World, on_done: OnDone, goal_tolerance: float) -> None:
        """``on_done: park`` sends idle robots to park stations; stay and leave keep them
        where they are (an idle robot of a lifelong episode never leaves the floor)."""
        sc = world.scenario
        if sc.orders is None:
            raise ValueError(f"scenario {sc.name!r} has no orders: it is not lifelong")
        self.world = world
        self.spec = sc.orders
        self.park = on_done == "park"
        self.goal_tolerance = goal_tolerance
        self.stations = {s.name: s for s in sc.stations}
        self.parks: tuple[Station, ...] = tuple(s for s in sc.stations if s.kind == "park")
        self._fields: dict[float, DistanceFields] = {}
        self.book = OrderBook()
        #: Fleet events (robot = FLEET_EVENT) in the order they happened.
        self.events: list[RobotEvent] = []

    def reset(self, states: Sequence[RobotState], seed: int, horizon_s: float) -> None:
        """A new episode's order stream (the seed's order generator) over ``horizon_s``, and
        the distance fields of its pick stations ready before the first tick."""
        stream = order_stream(self.spec, tuple(self.stations.values()), horizon_s,
                              order_generator(seed))  # fmt: skip
        self.book = OrderBook(stream)
        self.events = []
        warm_up_dispatch()
        points = sorted({self.stations[o.pick].position for o in stream})
        for radius in {s.spec.radius for s in states}:
            self._fields_for(radius).prepare(points)

    def _fields_for(self, radius: float) -> DistanceFields:
        """The distance fields of robots of this radius (built on first use)."""
        fields = self._fields.get(radius)
        if fields is None:
            fields = DistanceFields(self.world.inflated_grid(radius + DISPATCH_MARGIN))
            self._fields[radius] = fields
        return fields

    # ----------------------------------------------------------------- per tick
    def release(self, t: float) -> list[OrderRecord]:
        """Release the orders due by ``t``, each logged as an ``order_released`` fleet event."""
        out = self.book.release(t)
        for rec in out:
            o = rec.order
            self.events.append(
                RobotEvent(
                    EventKind.ORDER_RELEASED, FLEET_EVENT, t, self.stations[o.pick].position,
                    {"order": o.id, "pick": o.pick, "drop": o.drop},
                )
            )  # fmt: skip
        return out

    def update(self, t: float, states: Sequence[RobotState]) -> None:
        """After this tick's arrivals and releases: orders of ended robots wait again, waiting
        orders go to idle robots, idle robots head for park."""
        for s in states:
            if not s.active and s.order and self.book.records[s.order].robot == s.id:
                self.book.give_back(s.order)
        self._assign(t, states)
        if self.park and self.parks:
            self._send_to_park(states)

    def arrived(self, s: RobotState, task: Task, t: float) -> None:
        """A robot has done ``task``: an order's pick or drop is logged and booked."""
        if task.kind == "pick":
            self.book.picked(task.order, t)
            s.emit(EventKind.ORDER_PICKED, t, {"order": task.order, "pick": task.name})
        elif task.kind == "drop":
            released = self.book.done(task.order, t).order.released_s
            detail = {"order": task.order, "drop": task.name, "released_s": released,
                      "service_s": t - released}  # fmt: skip
            s.emit(EventKind.ORDER_DONE, t, detail)

    # ----------------------------------------------------------------- rules
    def _distances(self, point: tuple[float, float], robots: Sequence[RobotState]) -> np.ndarray:
        """(R,) free-path distance from ``point`` to each robot, on its radius's grid."""
        out = np.empty(len(robots))
        for radius in {s.spec.radius for s in robots}:
            idx = [i for i, s in enumerate(robots) if s.spec.radius == radius]
            xy = np.array([(robots[i].pose.x, robots[i].pose.y) for i in idx])
            out[idx] = self._fields_for(radius).distances(point, xy)
        return out

    def _assign(self, t: float, states: Sequence[RobotState]) -> None:
        """Waiting orders, in release order, each to the idle robot nearest its pick."""
        waiting = self.book.waiting
        free = [s for s in states if s.active and not s.left and s.standing_by]
        if not waiting or not free:
            return
        picks = sorted({rec.order.pick for rec in waiting})
        row = {name: i for i, name in enumerate(picks)}
        d = np.array([self._distances(self.stations[p].position, free) for p in picks])
        orders = list(waiting)
        pairs = nearest_idle([row[rec.order.pick] for rec in orders], d, np.ones(len(free)))
        for k, i in pairs:
            self._give(orders[k], free[i], t)

    def _give(self, rec: OrderRecord, s: RobotState, t: float) -> None:
        """The order's pick and drop replace what the robot stood by for."""
        o = rec.order
        self.book.assign(o.id, s.id, t)
        s.give(
            [
                Task(o.pick, self.stations[o.pick].position, "pick", o.id),
                Task(o.drop, self.stations[o.drop].position, "drop", o.id),
            ]
        )
        detail = {"order": o.id, "pick": o.pick, "drop": o.drop, "released_s": o.released_s}
        s.emit(EventKind.ORDER_ASSIGNED, t, detail)

    def _send_to_park(self, states: Sequence[RobotState]) -> None:
        """Idle robots off the park stations head for free ones, nearest pairs first by
        free path; with none free (or none reachable) a robot stays where it is. A robot
        stands on a station when the station lies within its diameter: it is parked there,
        and the station is not free for another."""
        if not any(s.active and s.work == "idle" for s in states):
            return
        points = np.array([p.position for p in self.parks])
        on_floor = [s for s in states if not s.left]
        xy = np.array([(s.pose.x, s.pose.y) for s in on_floor])
        reach = 2.0 * np.array([s.spec.radius for s in on_floor])
        #: (P, R): robot r stands on park station p.
        stands = np.hypot(points[:, None, 0] - xy[None, :, 0],
                          points[:, None, 1] - xy[None, :, 1]) < reach[None, :]  # fmt: skip
        heading = self._heading(states)
        free = ~stands.any(axis=1) & np.array([p.name not in heading for p in self.parks])
        idle = [
            i for i, s in enumerate(on_floor)
            if s.active and s.work == "idle" and not stands[:, i].any()
        ]  # fmt: skip
        while idle and free.any():
            options = []
            for radius in sorted({on_floor[i].spec.radius for i in idle}):
                group = [i for i in idle if on_floor[i].spec.radius == radius]
                label, dist = self._fields_for(radius).nearest(xy[group], points, free)
                options += [(d, i, int(k)) for i, k, d in zip(group, label, dist, strict=True)
                            if k >= 0]  # fmt: skip
            if not options:
                return
            _, i, k = min(options)
            station = self.parks[k]
            on_floor[i].give([Task(station.name, station.position, "park")])
            free[k] = False
            idle.remove(i)

    @staticmethod
    def _heading(states: Sequence[RobotState]) -> set[str]:
        """The park stations running robots are heading to."""
        return {
            s.task.name for s in states
            if s.active and s.task is not None and s.task.kind == "park"
        }  # fmt: skip
