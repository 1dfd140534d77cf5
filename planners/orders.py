"""The order stream of a lifelong episode: pick -> drop orders and when each is released.

Orders arrive as a Poisson process (exponential gaps at ``rate_per_hour``) over the
episode's horizon, or all ``count`` of them at t = 0. Pick and drop are drawn uniformly
from the allowed stations. Everything random comes from one generator, the episode seed's
child at :data:`ORDER_STREAM_KEY` (see :func:`order_generator`), so a seed fixes the stream
and the stream does not change with the fleet's size.
"""

from __future__ import annotations

import itertools
from collections.abc import Iterator, Sequence
from dataclasses import dataclass

import numpy as np

from worlds.errors import AisleError
from worlds.scenario import OrderSpec, Station

#: The spawn key of the order stream's generator under the episode's SeedSequence. Robots
#: take the children 0 .. n-1 (runner.policy.stack.robot_generators); this child is far
#: above any fleet size, so it is distinct from theirs and the same for every fleet size.
ORDER_STREAM_KEY = 2**31 - 1
#: Order ids are ``o`` and this many digits, counted from 1.
ID_DIGITS = 5


class OrderStreamError(AisleError):
    """The order stream cannot be drawn: no stations to pick from or drop at, or no rate."""


@dataclass(frozen=True)
class Order:
    """One order: carry a load from the ``pick`` station to the ``drop`` station; it can be
    given to a robot from ``released_s`` (sim seconds) on."""

    id: str
    pick: str
    drop: str
    released_s: float


def order_generator(seed: int) -> np.random.Generator:
    """The order stream's generator: the episode seed's child at :data:`ORDER_STREAM_KEY`."""
    return np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(ORDER_STREAM_KEY,)))


def order_id(number: int) -> str:
    """The id of the ``number``-th order (from 1): ``o00001``."""
    return f"o{number:0{ID_DIGITS}d}"


def allowed_stations(
    names: Sequence[str] | None, kind: str, stations: Sequence[Station]
) -> tuple[str, ...]:
    """The station names orders draw from: ``names`` as given, or every station of ``kind``."""
    if names is not None:
        return tuple(names)
    return tuple(s.name for s in stations if s.kind == kind)


def release_times(spec: OrderSpec, horizon_s: float, rng: np.random.Generator) -> Iterator[float]:
    """When orders are released, drawn lazily: ``count`` times t = 0, or Poisson arrivals
    (exponential gaps at ``rate_per_hour``) before ``horizon_s``."""
    if spec.count is not None:
        yield from itertools.repeat(0.0, int(spec.count))
        return
    if spec.rate_per_hour is None or not spec.rate_per_hour > 0:
        raise OrderStreamError("orders: give a positive rate_per_hour or a count")
    mean_gap = 3600.0 / float(spec.rate_per_hour)
    t = float(rng.exponential(mean_gap))
    while t < horizon_s:
        yield t
        t += float(rng.exponential(mean_gap))


def order_stream(
    spec: OrderSpec, stations: Sequence[Station], horizon_s: float, rng: np.random.Generator
) -> list[Order]:
    """Every order of an episode in release order. Each order draws its gap (Poisson mode),
    then its pick, then its drop (never its own pick when another drop is allowed), so a
    longer horizon only adds orders after those of a shorter one."""
    picks = allowed_stations(spec.pick, "pick", stations)
    drops = allowed_stations(spec.drop, "drop", stations)
    if not picks:
        raise OrderStreamError("orders.pick: no pick stations to draw orders from")
    if not drops:
        raise OrderStreamError("orders.drop: no drop stations to draw orders at")
    orders = []
    for k, t in enumerate(release_times(spec, horizon_s, rng)):
        pick = picks[int(rng.integers(len(picks)))]
        others = tuple(d for d in drops if d != pick) or drops
        drop = others[int(rng.integers(len(others)))]
        orders.append(Order(order_id(k + 1), pick, drop, t))
    return orders
