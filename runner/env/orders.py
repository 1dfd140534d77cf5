"""The order book of a lifelong episode: every order of the stream and what became of it.

Orders wait in the book until their release time; once released they wait for a robot,
are assigned, picked and done. The environment writes the book (see :mod:`runner.env.work`)
and the runner reads it for the fleet's metrics; an order whose robot ended before its drop
goes back to the waiting line.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from planners.orders import Order

#: The states of an order, in the order they come.
ORDER_STATES: tuple[str, ...] = ("pending", "waiting", "assigned", "picked", "done")


@dataclass
class OrderRecord:
    """One order and its progress: the robot that holds it and when each step happened."""

    order: Order
    robot: str = ""
    released: bool = False
    assigned_s: float | None = None
    picked_s: float | None = None
    done_s: float | None = None
    #: Times the order was given to a robot (more than one when a robot ended holding it).
    assignments: int = 0

    @property
    def id(self) -> str:
        """The order's id."""
        return self.order.id

    @property
    def state(self) -> str:
        """Where the order is (see :data:`ORDER_STATES`)."""
        if self.done_s is not None:
            return "done"
        if self.picked_s is not None:
            return "picked"
        if self.robot:
            return "assigned"
        return "waiting" if self.released else "pending"

    @property
    def service_s(self) -> float | None:
        """Release to drop (s) of a done order; None before."""
        return None if self.done_s is None else self.done_s - self.order.released_s


class OrderBook:
    """Every order of an episode by id, the released ones in release order."""

    def __init__(self, orders: Sequence[Order] = ()) -> None:
        """``orders`` in release order (as :func:`planners.orders.order_stream` draws them)."""
        self.records = {o.id: OrderRecord(o) for o in orders}
        self._pending = [self.records[o.id] for o in orders]
        self._next = 0
        self.released: list[OrderRecord] = []
        #: Released orders no robot holds, in release order (a returned order rejoins here).
        self.waiting: list[OrderRecord] = []

    def __len__(self) -> int:
        return len(self.records)

    def release(self, t: float) -> list[OrderRecord]:
        """Release every order due by ``t``; the newly released ones."""
        out = []
        while self._next < len(self._pending) and self._pending[self._next].order.released_s <= t:
            rec = self._pending[self._next]
            rec.released = True
            self._next += 1
            out.append(rec)
        self.released.extend(out)
        self.waiting.extend(out)
        return out

    def assign(self, order: str, robot: str, t: float) -> OrderRecord:
        """Give a waiting order to a robot."""
        rec = self.records[order]
        self.waiting.remove(rec)
        rec.robot, rec.assigned_s, rec.picked_s = robot, t, None
        rec.assignments += 1
        return rec

    def picked(self, order: str, t: float) -> OrderRecord:
        """The order's robot is at its pick station."""
        rec = self.records[order]
        rec.picked_s = t
        return rec

    def done(self, order: str, t: float) -> OrderRecord:
        """The order's robot is at its drop station: the order is served."""
        rec = self.records[order]
        rec.done_s = t
        return rec

    def give_back(self, order: str) -> OrderRecord:
        """The order's robot ended before the drop: the order waits again, in release order."""
        rec = self.records[order]
        rec.robot, rec.assigned_s, rec.picked_s = "", None, None
        self.waiting.append(rec)
        self.waiting.sort(key=lambda r: (r.order.released_s, r.id))
        return rec

    @property
    def held(self) -> list[OrderRecord]:
        """Released orders a robot holds now (assigned or picked, not done)."""
        return [r for r in self.released if r.robot and r.done_s is None]

    @property
    def completed(self) -> list[OrderRecord]:
        """Done orders, in release order."""
        return [r for r in self.released if r.done_s is not None]
