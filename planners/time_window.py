"""A sliding time window of (t, a, b, c) rows in a ring of arrays, so compiled ticks can
add to it and trim it in place; rows older than the window are dropped from the front.

The progress and stall watches keep one each per robot: they are touched every control
tick, and a deque of tuples there meant Python work per robot per tick.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numba
import numpy as np

#: Rows a new window holds before it grows (a window of 8 s at 20 Hz needs 161).
INITIAL_CAPACITY = 64


@dataclass(eq=False)
class TimeWindow:
    """Rows (t, a, b, c) oldest first; ``meta`` is (index of the oldest row, row count)."""

    rows: np.ndarray = field(default_factory=lambda: np.zeros((INITIAL_CAPACITY, 4)))
    meta: np.ndarray = field(default_factory=lambda: np.zeros(2, dtype=np.int64))

    def __len__(self) -> int:
        """How many rows the window holds."""
        return int(self.meta[1])

    @property
    def full(self) -> bool:
        """True when one more row needs a larger ring (see :meth:`grow`)."""
        return int(self.meta[1]) >= self.rows.shape[0]

    def clear(self) -> None:
        """Forget every row."""
        self.meta[0] = 0
        self.meta[1] = 0

    def grow(self) -> None:
        """Twice the room, the rows kept in order from the start of the ring."""
        start, count = int(self.meta[0]), int(self.meta[1])
        cap = self.rows.shape[0]
        order = (start + np.arange(count)) % cap
        rows = np.zeros((2 * cap, 4))
        rows[:count] = self.rows[order]
        self.rows = rows
        self.meta[0] = 0

    def append(self, t: float, a: float, b: float, c: float, span: float) -> None:
        """Add a row at time ``t`` and drop the rows older than ``t - span``."""
        if self.full:
            self.grow()
        window_push(self.rows, self.meta, t, a, b, c, span)

    def first(self) -> tuple[float, float, float, float]:
        """The oldest row."""
        if int(self.meta[1]) == 0:
            raise IndexError("the window is empty")
        r = self.rows[int(self.meta[0])]
        return (float(r[0]), float(r[1]), float(r[2]), float(r[3]))

    def as_list(self) -> list[tuple[float, float, float, float]]:
        """Every row, oldest first."""
        start, count, cap = int(self.meta[0]), int(self.meta[1]), self.rows.shape[0]
        return [tuple(float(v) for v in self.rows[(start + k) % cap]) for k in range(count)]


@numba.njit(cache=True)
def window_push(
    rows: np.ndarray, meta: np.ndarray, t: float, a: float, b: float, c: float, span: float
) -> int:
    """Add a row (the ring must have room) and drop the rows older than ``t - span``, as a
    deque's append and ``while d and d[0][0] < t - span: d.popleft()``; the index of the
    oldest row left."""
    cap = rows.shape[0]
    start, count = meta[0], meta[1]
    k = (start + count) % cap
    rows[k, 0], rows[k, 1], rows[k, 2], rows[k, 3] = t, a, b, c
    count += 1
    while count > 0 and rows[start, 0] < t - span:
        start = (start + 1) % cap
        count -= 1
    meta[0], meta[1] = start, count
    return start
