"""The order stream: Poisson arrivals at the asked rate, count mode, uniform stations,
determinism from the episode's seed."""

from __future__ import annotations

from collections import Counter

import numpy as np
import pytest

from planners.orders import (
    ORDER_STREAM_KEY,
    Order,
    OrderStreamError,
    order_generator,
    order_id,
    order_stream,
)
from runner.policy.stack import robot_generators
from worlds.scenario import OrderSpec, Station

STATIONS = (
    *(Station(f"pick_{i}", "pick", (float(i), 0.0)) for i in range(1, 5)),
    Station("drop_1", "drop", (0.0, 5.0)),
    Station("drop_2", "drop", (1.0, 5.0)),
    Station("park_1", "park", (2.0, 5.0)),
)


def _stream(spec: OrderSpec, horizon: float = 3600.0, seed: int = 0) -> list[Order]:
    return order_stream(spec, STATIONS, horizon, order_generator(seed))


def test_poisson_arrivals_come_at_the_asked_rate_with_exponential_gaps():
    rate, hours = 1200.0, 20.0
    orders = _stream(OrderSpec(rate_per_hour=rate), horizon=hours * 3600.0, seed=4)
    expected = rate * hours
    # The count is Poisson(24000): its standard deviation is 155; 4 % is over 6 of them.
    assert abs(len(orders) - expected) < 0.04 * expected
    times = np.array([o.released_s for o in orders])
    assert np.all(np.diff(times) >= 0) and times[0] > 0 and times[-1] < hours * 3600.0
    gaps = np.diff(np.concatenate([[0.0], times]))
    assert gaps.mean() == pytest.approx(3600.0 / rate, rel=0.04)
    # Exponential gaps: the standard deviation equals the mean; counts per minute have
    # their variance equal to their mean.
    assert gaps.std() / gaps.mean() == pytest.approx(1.0, abs=0.05)
    per_minute = np.bincount((times // 60).astype(int), minlength=int(hours * 60))
    assert per_minute.var() / per_minute.mean() == pytest.approx(1.0, abs=0.1)


def test_picks_and_drops_are_drawn_uniformly_from_their_kinds():
    orders = _stream(OrderSpec(rate_per_hour=6000.0), horizon=4 * 3600.0, seed=1)
    picks, drops = Counter(o.pick for o in orders), Counter(o.drop for o in orders)
    assert set(picks) == {"pick_1", "pick_2", "pick_3", "pick_4"}
    assert set(drops) == {"drop_1", "drop_2"}
    n = len(orders)
    for count in picks.values():
        assert count == pytest.approx(n / 4, rel=0.05)
    for count in drops.values():
        assert count == pytest.approx(n / 2, rel=0.05)


def test_count_mode_releases_every_order_at_t0_with_numbered_ids():
    orders = _stream(OrderSpec(count=12))
    assert len(orders) == 12
    assert [o.id for o in orders] == [f"o{k:05d}" for k in range(1, 13)]
    assert all(o.released_s == 0.0 for o in orders)
    assert order_id(17) == "o00017"


def test_named_stations_are_the_only_ones_drawn_and_a_drop_is_never_its_own_pick():
    spec = OrderSpec(count=300, pick=("pick_2", "drop_1"), drop=("drop_1", "park_1"))
    orders = _stream(spec, seed=2)
    assert {o.pick for o in orders} == {"pick_2", "drop_1"}
    assert {o.drop for o in orders} <= {"drop_1", "park_1"}
    assert all(o.pick != o.drop for o in orders)
    only = _stream(OrderSpec(count=5, pick=("drop_1",), drop=("drop_1",)))
    assert all(o.pick == o.drop == "drop_1" for o in only)


def test_the_same_generator_seed_gives_the_same_stream_and_another_seed_another():
    spec = OrderSpec(rate_per_hour=900.0)
    assert _stream(spec, seed=5) == _stream(spec, seed=5)
    assert _stream(spec, seed=5) != _stream(spec, seed=6)


def test_a_longer_horizon_only_adds_orders_after_those_of_a_shorter_one():
    spec = OrderSpec(rate_per_hour=900.0)
    short, long = _stream(spec, horizon=600.0), _stream(spec, horizon=1800.0)
    assert long[: len(short)] == short and len(long) > len(short)


def test_the_order_generator_is_a_child_of_the_seed_apart_from_every_robots_child():
    seed = 11
    ours = order_generator(seed).random(4)
    spawned = np.random.SeedSequence(seed, spawn_key=(ORDER_STREAM_KEY,))
    np.testing.assert_array_equal(ours, np.random.default_rng(spawned).random(4))
    for n in (1, 3, 50):
        for rng in robot_generators(seed, n):
            assert not np.array_equal(rng.random(4), ours)


def test_an_order_stream_without_stations_or_rate_is_one_clear_error():
    no_picks = (Station("drop_1", "drop", (0.0, 0.0)),)
    with pytest.raises(OrderStreamError, match=r"orders\.pick: no pick stations"):
        order_stream(OrderSpec(count=1), no_picks, 60.0, order_generator(0))
    no_drops = (Station("pick_1", "pick", (0.0, 0.0)),)
    with pytest.raises(OrderStreamError, match=r"orders\.drop: no drop stations"):
        order_stream(OrderSpec(count=1), no_drops, 60.0, order_generator(0))
    with pytest.raises(OrderStreamError, match="rate_per_hour or a count"):
        _stream(OrderSpec())
    with pytest.raises(OrderStreamError, match="rate_per_hour or a count"):
        _stream(OrderSpec(rate_per_hour=0.0))
