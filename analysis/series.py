"""What the fleet plots draw, computed from a log: distributions over robots per time,
throughput over time and where robots waited (numpy only, so tests check the numbers).

A robot's samples count while it is on the floor, the ticks that
:func:`planners.episode_metrics.run_samples` keeps: once it has ended (and perhaps left the
floor) its logged pose, speed and clearance say nothing about the fleet. Long episodes are
drawn in time bins: each point of a band is the distribution over every robot-tick in its bin.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from analysis.episode import Episode
from analysis.metrics import robot_ticks
from planners.episode_metrics import run_samples
from planners.fleet_metrics import (
    WAIT_SPEED,
    Holding,
    OrderRecord,
    has_orders,
    holdings,
    orders_from_events,
    plain_events,
    throughput_series,
    wait_positions,
)

#: A band has at most this many points; longer episodes are binned in time.
MAX_POINTS = 2000

#: Bin widths (s) a throughput plot may use: the first that gives about ten bins or more.
_THROUGHPUT_BINS = (1.0, 2.0, 5.0, 10.0, 15.0, 30.0, 60.0)


@dataclass(frozen=True, eq=False)
class FleetBand:
    """A figure's distribution over the robots on the floor, per time bin: the bin's mean
    time (s), the 5th, 25th, 50th, 75th and 95th percentiles (NaN for a bin with no
    sample), and how many robots a tick of the bin had on average."""

    t: np.ndarray
    p5: np.ndarray
    p25: np.ndarray
    median: np.ndarray
    p75: np.ndarray
    p95: np.ndarray
    count: np.ndarray


@dataclass(frozen=True, eq=False)
class FleetCounts:
    """Robots on the floor and robots moving (|v| >= WAIT_SPEED), per time bin (means)."""

    t: np.ndarray
    on_floor: np.ndarray
    moving: np.ndarray


@dataclass(frozen=True, eq=False)
class Throughput:
    """Orders done per time bin: the bin edges (s), orders per minute in each bin and the
    cumulative count at each bin's end."""

    edges: np.ndarray
    per_minute: np.ndarray
    cumulative: np.ndarray
    bin_s: float


@dataclass(frozen=True, eq=False)
class WaitMap:
    """Robot-seconds spent waiting per floor cell: cell edges in x and y (m) and the
    seconds (nx, ny); ``with_orders`` says whether work meant holding an order (a lifelong
    log) or running with tasks left (a fixed-task log)."""

    x_edges: np.ndarray
    y_edges: np.ndarray
    seconds: np.ndarray
    points: int
    with_orders: bool


def _quantiles(rows: np.ndarray, qs: Sequence[float]) -> list[np.ndarray]:
    """Per row, numpy's linear-interpolation quantiles of the finite values (NaN elsewhere)."""
    a = np.sort(rows, axis=1)  # NaN last
    n = np.isfinite(a).sum(axis=1)
    out = []
    idx = np.arange(len(a))
    for q in qs:
        pos = q * np.maximum(n - 1, 0)
        lo = np.floor(pos).astype(np.int64)
        hi = np.minimum(lo + 1, np.maximum(n - 1, 0))
        frac = pos - lo
        va, vb = a[idx, lo], a[idx, hi]
        value = va + (vb - va) * frac
        out.append(np.where(n > 0, value, np.nan))
    return out


def _bins(ticks: int, max_points: int) -> int:
    """Ticks per time bin so that there are at most ``max_points`` bins."""
    return max(1, math.ceil(ticks / max(1, max_points)))


def _binned(a: np.ndarray, k: int, fill: float | bool) -> np.ndarray:
    """(T, ...) rows grouped k at a time: (B, k, ...), the last group padded with ``fill``."""
    b = -(-len(a) // k)
    pad = b * k - len(a)
    if pad:
        a = np.concatenate([a, np.full((pad, *a.shape[1:]), fill, dtype=a.dtype)])
    return a.reshape(b, k, *a.shape[1:])


def fleet_band(
    t: np.ndarray, values: np.ndarray, mask: np.ndarray, max_points: int = MAX_POINTS
) -> FleetBand:
    """The distribution of ``values`` (T, N) over the samples ``mask`` keeps (and that are
    finite), per time bin of at most ``max_points`` bins."""
    t = np.asarray(t, dtype=float)
    v = np.asarray(values, dtype=float).reshape(len(t), -1)
    keep = np.asarray(mask, dtype=bool).reshape(v.shape) & np.isfinite(v)
    if not len(t):
        empty = np.zeros(0)
        return FleetBand(empty, empty, empty, empty, empty, empty, empty)
    k = _bins(len(t), max_points)
    tb = _binned(t, k, np.nan)
    rows = _binned(np.where(keep, v, np.nan), k, np.nan).reshape(len(tb), -1)
    quantiles = _quantiles(rows, (0.05, 0.25, 0.5, 0.75, 0.95))
    per_tick = _binned(keep.sum(axis=1).astype(float), k, np.nan)
    return FleetBand(np.nanmean(tb, axis=1), *quantiles, np.nanmean(per_tick, axis=1))


def _columns(episode: Episode, name: str) -> np.ndarray:
    """One logged field of every robot as a (T, N) array in the fleet's order."""
    tracks = [episode.trajectories[r] for r in episode.robots if r in episode.trajectories]
    if not tracks:
        return np.zeros((0, 0))
    return np.column_stack([getattr(tr, name) for tr in tracks])


def floor_mask(episode: Episode) -> np.ndarray:
    """(T, N): the samples of each robot while it is on the floor (its run)."""
    tracks = [episode.trajectories[r] for r in episode.robots if r in episode.trajectories]
    if not tracks:
        return np.zeros((0, 0), dtype=bool)
    return np.column_stack([run_samples(tr.modes) for tr in tracks])


def _times(episode: Episode) -> np.ndarray:
    """The logged tick times (s)."""
    for r in episode.robots:
        if r in episode.trajectories:
            return episode.trajectories[r].t
    return np.zeros(0)


def speed_band(episode: Episode, max_points: int = MAX_POINTS) -> FleetBand:
    """Speed |v| (m/s) of the robots on the floor over time."""
    return fleet_band(
        _times(episode), np.abs(_columns(episode, "v")), floor_mask(episode), max_points
    )


def clearance_band(episode: Episode, max_points: int = MAX_POINTS) -> FleetBand:
    """Clearance (m) of the robots on the floor over time (ticks with nothing in range
    are left out, as in the clearance figures)."""
    return fleet_band(
        _times(episode), _columns(episode, "clearance"), floor_mask(episode), max_points
    )


def fleet_counts(episode: Episode, max_points: int = MAX_POINTS) -> FleetCounts:
    """How many robots were on the floor, and how many of them moving, over time."""
    t = _times(episode)
    on = floor_mask(episode)
    if not len(t):
        empty = np.zeros(0)
        return FleetCounts(empty, empty, empty)
    moving = on & (np.abs(np.nan_to_num(_columns(episode, "v"))) >= WAIT_SPEED)
    k = _bins(len(t), max_points)
    tb = np.nanmean(_binned(t, k, np.nan), axis=1)
    mean = [
        np.nanmean(_binned(m.sum(axis=1).astype(float), k, np.nan), axis=1) for m in (on, moving)
    ]
    return FleetCounts(tb, *mean)


def orders(episode: Episode) -> tuple[OrderRecord, ...]:
    """The log's orders, rebuilt from its events."""
    return orders_from_events(plain_events(episode.events))


def throughput_bin(duration_s: float) -> float:
    """A throughput bin: a minute for ten minutes or more, else a round width giving about
    ten bins."""
    for width in _THROUGHPUT_BINS:
        if duration_s / width <= 12.0:
            return width
    return _THROUGHPUT_BINS[-1]


def throughput(episode: Episode, bin_s: float | None = None) -> Throughput | None:
    """Orders done per minute and cumulatively over time; None for a log without orders."""
    events = plain_events(episode.events)
    if not has_orders(events):
        return None
    width = throughput_bin(episode.end_time_s) if bin_s is None else float(bin_s)
    edges, counts = throughput_series(orders_from_events(events), episode.end_time_s, width)
    widths = np.diff(edges)
    per_minute = np.where(widths > 0, counts * 60.0 / np.where(widths > 0, widths, 1.0), 0.0)
    return Throughput(edges, per_minute, np.cumsum(counts), width)


def work(episode: Episode, ends: Mapping[str, float]) -> tuple[tuple[Holding, ...], bool]:
    """When each robot had work: its orders in a lifelong log, its whole run otherwise
    (True in the second place for orders)."""
    events = plain_events(episode.events)
    if has_orders(events):
        return holdings(events, ends), True
    return tuple(Holding(r, "", -math.inf, math.inf) for r in episode.robots), False


def _cells(lo: float, hi: float, cell: float) -> np.ndarray:
    """Cell edges from ``lo`` to at least ``hi``, ``cell`` wide."""
    n = max(1, math.ceil((hi - lo) / cell - 1e-9))
    return lo + np.arange(n + 1) * cell


def wait_map(episode: Episode, ends: Mapping[str, float], cell_m: float = 0.5) -> WaitMap:
    """Robot-seconds of waiting (|v| < WAIT_SPEED with work) per floor cell; ``ends`` is
    when each robot's run ended. Cells grow so no side has more than 200."""
    held, with_orders = work(episode, ends)
    points = wait_positions(robot_ticks(episode), held)
    if episode.floor is not None:
        x0, y0, (x1, y1) = 0.0, 0.0, episode.floor
    elif len(points):
        (x0, y0), (x1, y1) = points.min(axis=0), points.max(axis=0)
    else:
        x0, y0, x1, y1 = 0.0, 0.0, 1.0, 1.0
    cell = max(cell_m, (x1 - x0) / 200.0, (y1 - y0) / 200.0, 1e-3)
    xe, ye = _cells(x0, x1, cell), _cells(y0, y1, cell)
    if len(points):
        px = np.clip(points[:, 0], xe[0], xe[-1])
        py = np.clip(points[:, 1], ye[0], ye[-1])
        counts, _, _ = np.histogram2d(px, py, bins=[xe, ye])
    else:
        counts = np.zeros((len(xe) - 1, len(ye) - 1))
    dt = episode.control_dt or _tick(episode)
    return WaitMap(xe, ye, counts * dt, len(points), with_orders)


def _tick(episode: Episode) -> float:
    """The log's tick length from its times, for a log without control_dt."""
    t = _times(episode)
    return float(np.median(np.diff(t))) if len(t) > 1 else 0.0
