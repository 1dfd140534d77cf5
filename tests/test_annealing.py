"""Simulated annealing: the Metropolis rule, both cooling schedules, escapes and determinism."""

from __future__ import annotations

import math

import numpy as np
import pytest

from planners.annealing import (
    AdaptiveCooling,
    AnnealParams,
    CoolingSchedule,
    GeometricCooling,
    anneal,
    metropolis_accept,
)


def double_well(q: np.ndarray) -> float:
    """Wells near x = -1 (deeper) and x = +1, a barrier of about 0.7 near x = 0; y^2 across."""
    x = float(q[0])
    y = float(q[1]) if len(q) > 1 else 0.0
    return (x * x - 1.0) ** 2 + 0.3 * x + y * y


def shallow_minimum() -> float:
    """The x of the shallow well's bottom, by Newton's method on E'(x) = 4x^3 - 4x + 0.3."""
    x = 1.0
    for _ in range(50):
        x -= (4 * x**3 - 4 * x + 0.3) / (12 * x**2 - 4)
    return x


def over_the_barrier(q: np.ndarray) -> bool:
    return float(q[0]) < -0.5


ESCAPING = AnnealParams(step=0.5, max_iterations=300, moves_per_temperature=5)


# --------------------------------------------------------------------------- Metropolis
@pytest.mark.parametrize(
    ("delta_u", "temperature"), [(0.1, 1.0), (0.5, 1.0), (1.0, 0.5), (0.05, 0.02), (2.0, 1.0)]
)
def test_metropolis_acceptance_rate_is_exp_minus_du_over_t(delta_u, temperature):
    rng = np.random.default_rng(1234)
    n = 20_000
    accepted = sum(metropolis_accept(delta_u, temperature, rng) for _ in range(n))
    p = math.exp(-delta_u / temperature)
    sd = math.sqrt(p * (1 - p) / n)
    assert abs(accepted / n - p) < 5 * sd


@pytest.mark.parametrize("delta_u", [0.0, -1e-12, -0.5, -math.inf])
@pytest.mark.parametrize("temperature", [0.0, 1e-6, 1.0])
def test_metropolis_always_accepts_a_drop_without_drawing(delta_u, temperature):
    rng = np.random.default_rng(5)
    before = rng.bit_generator.state
    assert metropolis_accept(delta_u, temperature, rng)
    assert rng.bit_generator.state == before


def test_metropolis_edge_cases():
    rng = np.random.default_rng(5)
    assert not metropolis_accept(1e-9, 0.0, rng)
    assert not metropolis_accept(math.inf, 10.0, rng)
    with pytest.raises(ValueError, match="NaN"):
        metropolis_accept(float("nan"), 1.0, rng)
    with pytest.raises(ValueError, match="temperature"):
        metropolis_accept(0.5, -1.0, rng)


# --------------------------------------------------------------------------- schedules
def test_geometric_cooling_multiplies_by_the_rate():
    s = GeometricCooling(t0=2.0, rate=0.5, t_min=1e-3)
    assert s.next(2.0, ()) == 1.0
    assert s.next(1.0, [5.0, 1.0, 0.0]) == 0.5
    assert GeometricCooling().next(1.0, ()) == 0.9
    assert isinstance(s, CoolingSchedule)
    assert isinstance(AdaptiveCooling(), CoolingSchedule)


def test_adaptive_cooling_is_fast_while_improving_and_slow_while_stuck():
    s = AdaptiveCooling(fast_rate=0.8, slow_rate=0.97, window=5)
    improving = [6.0, 5.0, 4.0, 4.0, 3.0, 2.0]
    stuck = [2.0, 2.0, 2.0, 2.0, 2.0, 2.0]
    climbing = [1.0, 1.2, 1.5, 1.5, 1.7, 2.0]
    assert s.improving(improving)
    assert not s.improving(stuck)
    assert not s.improving(climbing)
    assert s.next(1.0, improving) == 0.8
    assert s.next(1.0, stuck) == 0.97
    assert s.next(1.0, climbing) == 0.97
    assert s.next(1.0, improving) < s.next(1.0, stuck)
    assert s.next(1.0, [3.0, 2.0]) == 0.97  # too short a history counts as stuck
    # only the window matters: an old drop followed by a plateau is stuck
    assert not s.improving([9.0, *stuck])
    strict = AdaptiveCooling(window=5, min_drop=1.0)
    assert not strict.improving(improving)  # 0.8 per iteration is not enough
    assert strict.improving([6.0, 5.0, 4.0, 3.0, 2.0, 0.0])  # 1.2 per iteration is


def test_anneal_runs_one_iteration_per_temperature_until_cold():
    # A steep bowl from its bottom: every candidate is rejected, so the energy never falls.
    def bowl(q: np.ndarray) -> float:
        return 1000.0 * float(q @ q)

    geometric = anneal(
        bowl, np.zeros(2), np.random.default_rng(0), AnnealParams(max_iterations=999)
    )
    expected = [1.0]
    while expected[-1] * 0.9 >= 1e-3:
        expected.append(expected[-1] * 0.9)
    assert geometric.stop == "cold"
    assert geometric.iterations == len(expected) == 66
    assert geometric.temperatures == tuple(expected)
    assert geometric.accepted == 0
    np.testing.assert_array_equal(geometric.position, [0.0, 0.0])

    adaptive = anneal(
        bowl,
        np.zeros(2),
        np.random.default_rng(0),
        AnnealParams(max_iterations=999, schedule=AdaptiveCooling()),
    )
    assert adaptive.stop == "cold"
    assert adaptive.iterations == math.floor(math.log(1e-3) / math.log(0.97)) + 1 == 227

    chained = anneal(
        bowl,
        np.zeros(2),
        np.random.default_rng(0),
        AnnealParams(max_iterations=999, moves_per_temperature=3),
    )
    assert chained.iterations == 3 * 66
    assert chained.temperatures[:7] == (1.0, 1.0, 1.0, 0.9, 0.9, 0.9, 0.9 * 0.9)


def test_adaptive_cooling_cools_fast_on_a_downhill_run():
    # A tilted plane: most accepted moves go downhill, so the energy keeps falling.
    def slope(q: np.ndarray) -> float:
        return -5.0 * float(q[0])

    params = AnnealParams(max_iterations=999, schedule=AdaptiveCooling())
    run = anneal(slope, np.zeros(2), np.random.default_rng(3), params, lambda q: False)
    assert run.stop == "cold"
    assert run.iterations < 66  # faster than geometric at 0.9, let alone 0.97 while stuck
    assert run.best_energy < -10.0


# --------------------------------------------------------------------------- anneal
@pytest.mark.parametrize("dims", [1, 2])
def test_anneal_escapes_the_shallow_well(dims):
    x0 = np.zeros(dims)
    x0[0] = shallow_minimum()
    result = anneal(double_well, x0, np.random.default_rng(2024), ESCAPING, over_the_barrier)
    assert result.escaped and result.stop == "escaped"
    assert result.position[0] < -0.5
    assert result.energy == double_well(result.position) == result.energies[-1]
    assert result.best_energy <= result.energy
    assert len(result.energies) == result.iterations + 1
    assert len(result.temperatures) == result.iterations
    assert 0 < result.accepted <= result.iterations
    # and does so from most seeds, not just this one
    escapes = sum(
        anneal(double_well, x0, np.random.default_rng(s), ESCAPING, over_the_barrier).escaped
        for s in range(40)
    )
    assert escapes >= 24


def test_default_escape_test_is_lower_energy_far_enough_away():
    x0 = np.array([shallow_minimum(), 0.0])
    params = AnnealParams(
        step=0.5, max_iterations=300, moves_per_temperature=5, escape_distance=1.0
    )
    e0 = double_well(x0)
    for seed in range(10):
        r = anneal(double_well, x0, np.random.default_rng(seed), params)
        if r.escaped:
            assert r.energy < e0
            assert np.linalg.norm(r.position - x0) >= 1.0
            assert r.position[0] < 0.2  # near the shallow well no point is lower than its bottom
    assert sum(anneal(double_well, x0, np.random.default_rng(s), params).escaped for s in range(10))


def test_anneal_stays_put_when_too_cold_to_climb():
    x0 = np.array([shallow_minimum(), 0.0])
    params = AnnealParams(step=0.5, schedule=GeometricCooling(t0=0.01, t_min=1e-4))
    r = anneal(double_well, x0, np.random.default_rng(0), params, over_the_barrier)
    assert not r.escaped and r.stop == "cold"
    assert r.best_energy <= double_well(x0)
    assert r.position[0] > 0.3


def test_anneal_is_deterministic_for_a_seed():
    x0 = np.array([shallow_minimum(), 0.0])
    for schedule in (GeometricCooling(), AdaptiveCooling()):
        params = AnnealParams(step=0.5, schedule=schedule, moves_per_temperature=2)
        a = anneal(double_well, x0, np.random.default_rng(99), params, over_the_barrier)
        b = anneal(double_well, x0, np.random.default_rng(99), params, over_the_barrier)
        c = anneal(double_well, x0, np.random.default_rng(100), params, over_the_barrier)
        assert a.energies == b.energies and a.temperatures == b.temperatures
        np.testing.assert_array_equal(a.position, b.position)
        np.testing.assert_array_equal(a.best_position, b.best_position)
        assert (a.iterations, a.accepted, a.stop) == (b.iterations, b.accepted, b.stop)
        assert a.energies != c.energies


def test_anneal_stops_at_max_iterations_and_at_an_escaped_start():
    x0 = np.array([shallow_minimum()])
    r = anneal(double_well, x0, np.random.default_rng(0), AnnealParams(max_iterations=3))
    assert (r.iterations, r.stop, r.escaped) == (3, "max_iterations", False)
    r = anneal(double_well, x0, np.random.default_rng(0), AnnealParams(), lambda q: True)
    assert (r.iterations, r.stop, r.escaped) == (0, "escaped", True)
    np.testing.assert_array_equal(r.position, x0)


def test_forbidden_points_are_never_accepted():
    def walled(q: np.ndarray) -> float:
        return math.inf if q[0] > 1.2 else double_well(q)

    x0 = np.array([shallow_minimum(), 0.0])
    r = anneal(walled, x0, np.random.default_rng(1), AnnealParams(step=0.3, max_iterations=200))
    assert all(math.isfinite(e) for e in r.energies)
    assert r.position[0] <= 1.2


def test_anneal_rejects_bad_inputs():
    rng = np.random.default_rng(0)
    with pytest.raises(ValueError, match="x0"):
        anneal(double_well, np.zeros((2, 2)), rng)
    with pytest.raises(ValueError, match="finite"):
        anneal(lambda q: math.inf, np.zeros(2), rng)
    with pytest.raises(ValueError, match="NaN"):
        anneal(lambda q: 0.0 if not q.any() else float("nan"), np.zeros(2), rng)


@pytest.mark.parametrize(
    ("make", "name"),
    [
        (lambda: AnnealParams(step=0.0), "step"),
        (lambda: AnnealParams(step=float("nan")), "step"),
        (lambda: AnnealParams(step=math.inf), "step"),
        (lambda: AnnealParams(max_iterations=0), "max_iterations"),
        (lambda: AnnealParams(max_iterations=2.5), "max_iterations"),
        (lambda: AnnealParams(max_iterations=True), "max_iterations"),
        (lambda: AnnealParams(moves_per_temperature=0), "moves_per_temperature"),
        (lambda: AnnealParams(schedule=0.9), "schedule"),
        (lambda: AnnealParams(escape_distance=-1.0), "escape_distance"),
        (lambda: AnnealParams(escape_drop=float("nan")), "escape_drop"),
        (lambda: GeometricCooling(rate=1.0), "rate"),
        (lambda: GeometricCooling(rate=0.0), "rate"),
        (lambda: GeometricCooling(t0=float("nan")), "t0"),
        (lambda: GeometricCooling(t0=-1.0), "t0"),
        (lambda: GeometricCooling(t_min=0.0), "t_min"),
        (lambda: GeometricCooling(t0=1.0, t_min=2.0), "t_min"),
        (lambda: AdaptiveCooling(fast_rate=0.99, slow_rate=0.9), "fast_rate"),
        (lambda: AdaptiveCooling(slow_rate=1.5), "slow_rate"),
        (lambda: AdaptiveCooling(window=0), "window"),
        (lambda: AdaptiveCooling(min_drop=-0.1), "min_drop"),
    ],
)
def test_bad_parameters_are_rejected_by_name(make, name):
    with pytest.raises(ValueError, match=rf"\.{name} "):
        make()
