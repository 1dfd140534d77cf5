"""A sweep's rows by grid point: the ok episodes' mean of each fleet metric with a t-based
95 % confidence interval over seeds, and the error rows counted apart.

A metric is taken only from the episodes it means something for: the order figures
(throughput, service time, utilisation, ...) from lifelong episodes, the arrival figures
(arrived, makespan, sum of costs, tasks per hour) from episodes with a fixed set of tasks;
a metric no episode has is left out, not shown as NaN.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field, fields

from scipy import stats

from analysis.sweep_table import Row, SweepTable
from planners.episode_metrics import FleetMetrics

#: The confidence level of the intervals.
LEVEL = 0.95
#: Figures of an episode with an order stream only.
ORDER_METRICS = (
    "orders_released",
    "orders_done",
    "throughput_per_hour",
    "service_median_s",
    "service_p95_s",
    "utilisation",
    "wait_share",
    "idle_while_waiting_s",
)
#: Figures of an episode with a fixed set of tasks only (a lifelong fleet never finishes).
TASK_METRICS = ("arrived", "arrival_rate", "makespan_s", "sum_of_costs_s", "tasks_per_hour")
#: Fleet fields that are a setting of the episode, not a result of it.
SETTINGS = ("robots",)
#: The fleet metrics a report shows, in FleetMetrics' order.
METRICS: tuple[str, ...] = tuple(f.name for f in fields(FleetMetrics) if f.name not in SETTINGS)
STATUS_OK = "ok"


@dataclass(frozen=True)
class Interval:
    """The mean of n values and its confidence interval (None below two values)."""

    n: int
    mean: float
    low: float | None
    high: float | None


def mean_ci(values: Sequence[float], level: float = LEVEL) -> Interval:
    """The mean and the t-based interval mean +- t(1 - (1 - level) / 2, n - 1) * s / sqrt(n)."""
    n = len(values)
    if n == 0:
        return Interval(0, math.nan, None, None)
    mean = math.fsum(values) / n
    if n < 2:
        return Interval(n, mean, None, None)
    s = math.sqrt(math.fsum((v - mean) ** 2 for v in values) / (n - 1))
    half = float(stats.t.ppf(1 - (1 - level) / 2, n - 1)) * s / math.sqrt(n)
    return Interval(n, mean, mean - half, mean + half)


def lifelong(row: Row) -> bool:
    """True for an episode with an order stream (its utilisation is set)."""
    return row.get("utilisation") is not None


def applies(metric: str, row: Row) -> bool:
    """True when ``metric`` means something for the row's episode."""
    if metric in ORDER_METRICS:
        return lifelong(row)
    if metric in TASK_METRICS:
        return not lifelong(row)
    return True


def value_of(metric: str, row: Row) -> float | None:
    """The row's value of a metric it has, as a float (None: it has none)."""
    value = row.get(metric)
    if not applies(metric, row) or isinstance(value, bool) or not isinstance(value, int | float):
        return None
    return float(value) if math.isfinite(value) else None


@dataclass(frozen=True)
class PointRows:
    """One grid point (scenario and grid values) and its rows: ok ones and errors."""

    scenario: str
    values: tuple[object, ...]
    ok: list[Row] = field(default_factory=list)
    errors: list[Row] = field(default_factory=list)

    @property
    def episodes(self) -> int:
        """Rows of the point."""
        return len(self.ok) + len(self.errors)

    def values_of(self, metric: str) -> list[float]:
        """The metric's values over the point's ok episodes that have it."""
        out = (value_of(metric, r) for r in self.ok)
        return [v for v in out if v is not None]

    def interval(self, metric: str) -> Interval:
        """The metric's mean and confidence interval over the point's ok episodes."""
        return mean_ci(self.values_of(metric))


def group(table: SweepTable) -> list[PointRows]:
    """The rows by grid point, points in the order of their first row."""
    points: dict[tuple[object, ...], PointRows] = {}
    for row in table.rows:
        values = tuple(row.get(k) for k in table.grid_keys)
        key = (row.get("scenario"), *(repr(v) for v in values))
        point = points.setdefault(key, PointRows(str(row.get("scenario")), values))
        (point.ok if row.get("status") == STATUS_OK else point.errors).append(row)
    return list(points.values())


def shown_metrics(points: Sequence[PointRows]) -> tuple[str, ...]:
    """The metrics some ok episode of the sweep has a value of."""
    return tuple(m for m in METRICS if any(p.values_of(m) for p in points))
