"""Simulated annealing to leave a local minimum of a potential field (Fig. 4 of the paper).

From the trapped point, draw a candidate one step away in a uniformly random direction;
accept it if the energy drops, else with probability exp(-dU/T) (the Metropolis criterion);
cool; stop when the current point is out of the basin, when the temperature falls below
``t_min``, or after ``max_iterations``. Every random draw comes from the generator passed in,
so a seed fixes the whole run.

The temperature is lowered after every ``moves_per_temperature`` iterations (default 1),
accepted or not. Fig. 4's text lowers it only after an acceptance; cooling on iterations
bounds a run by its schedule, so a cold, stuck search ends instead of spinning until
``max_iterations``. Several moves per temperature make escapes much likelier for the same
schedule (on a 2-D double well with a 0.7 barrier and 0.5 m steps, 5 moves escape in about
70 % of seeds against 20 % for one).

Two schedules: :class:`GeometricCooling` (``T <- rate * T``) and :class:`AdaptiveCooling`,
our reading of the paper's undefined "Doppler cooling strategy". Doppler cooling of atoms
slows them with a friction that depends on their velocity; here the cooling speed depends on
how fast the energy is changing. While the current energy is falling (the search is leaving
the minimum or descending the far side) it cools fast, to converge; while it is not (stuck
in the basin or climbing its wall) it cools slowly, to stay hot long enough to get out.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Literal, Protocol, runtime_checkable

import numpy as np

StopReason = Literal["escaped", "cold", "max_iterations"]


def metropolis_accept(delta_u: float, temperature: float, rng: np.random.Generator) -> bool:
    """The Metropolis criterion: always accept a drop, a rise with probability exp(-dU/T).

    A rise is never accepted at temperature 0 or when ``delta_u`` is ``inf``; neither draws
    from ``rng``, and neither does a drop.
    """
    if delta_u != delta_u:
        raise ValueError("delta_u is NaN")
    if not temperature >= 0:
        raise ValueError(f"temperature must be >= 0, got {temperature!r}")
    if delta_u <= 0:
        return True
    if temperature == 0 or delta_u == math.inf:
        return False
    return bool(rng.random() < math.exp(-delta_u / temperature))


@runtime_checkable
class CoolingSchedule(Protocol):
    """How the temperature falls: a start, a floor, and the next temperature."""

    @property
    def t0(self) -> float:
        """Starting temperature."""
        ...

    @property
    def t_min(self) -> float:
        """The search stops once the temperature is below this."""
        ...

    def next(self, temperature: float, energies: Sequence[float]) -> float:
        """The temperature after this one, given the current state's energies so far."""
        ...


def _check(owner: str, name: str, value: object, low: float, high: float = math.inf) -> float:
    """A finite real in the open interval (low, high), or a ValueError naming the parameter."""
    if (
        isinstance(value, bool)
        or not isinstance(value, numbers.Real)
        or not math.isfinite(value)
        or not low < value < high
    ):
        span = f"> {low}" if high == math.inf else f"in ({low}, {high})"
        raise ValueError(f"{owner}.{name} must be a finite number {span}, got {value!r}")
    return float(value)


def _check_temperatures(owner: str, t0: float, t_min: float) -> None:
    """Both temperatures positive and finite, the floor below the start."""
    _check(owner, "t0", t0, 0.0)
    _check(owner, "t_min", t_min, 0.0)
    if not t_min < t0:
        raise ValueError(f"{owner}.t_min must be below t0 ({t0!r}), got {t_min!r}")


@dataclass(frozen=True)
class GeometricCooling:
    """Plain geometric cooling, ``T_{k+1} = rate * T_k``."""

    t0: float = 1.0
    rate: float = 0.9
    t_min: float = 1e-3

    def __post_init__(self) -> None:
        """Reject temperatures and a rate that make no schedule."""
        _check_temperatures("GeometricCooling", self.t0, self.t_min)
        _check("GeometricCooling", "rate", self.rate, 0.0, 1.0)

    def next(self, temperature: float, energies: Sequence[float] = ()) -> float:
        """``rate * temperature``; the energies are not used."""
        return self.rate * temperature


@dataclass(frozen=True)
class AdaptiveCooling:
    """Energy-rate ("Doppler") cooling: fast while the energy falls, slow while it does not.

    Over the last ``window`` iterations, the energy is falling when its mean drop per
    iteration, ``(E[-1-window] - E[-1]) / window``, exceeds ``min_drop``; then the rate is
    ``fast_rate``, otherwise ``slow_rate``. With fewer than ``window + 1`` energies the search
    has only just left the minimum, which counts as stuck.
    """

    t0: float = 1.0
    fast_rate: float = 0.8
    slow_rate: float = 0.97
    window: int = 5
    #: Mean energy drop per iteration that counts as improving (energy units).
    min_drop: float = 0.0
    t_min: float = 1e-3

    def __post_init__(self) -> None:
        """Reject temperatures, rates and a window that make no schedule."""
        _check_temperatures("AdaptiveCooling", self.t0, self.t_min)
        _check("AdaptiveCooling", "fast_rate", self.fast_rate, 0.0, 1.0)
        _check("AdaptiveCooling", "slow_rate", self.slow_rate, 0.0, 1.0)
        if self.fast_rate > self.slow_rate:
            raise ValueError(
                f"AdaptiveCooling.fast_rate must be <= slow_rate ({self.slow_rate!r}), "
                f"got {self.fast_rate!r}"
            )
        if isinstance(self.window, bool) or not isinstance(self.window, int) or self.window < 1:
            raise ValueError(f"AdaptiveCooling.window must be an integer >= 1, got {self.window!r}")
        if (
            isinstance(self.min_drop, bool)
            or not isinstance(self.min_drop, numbers.Real)
            or not math.isfinite(self.min_drop)
            or self.min_drop < 0
        ):
            raise ValueError(f"AdaptiveCooling.min_drop must be >= 0, got {self.min_drop!r}")

    def improving(self, energies: Sequence[float]) -> bool:
        """True when the energy fell by more than ``min_drop`` per iteration over the window."""
        w = self.window
        if len(energies) <= w:
            return False
        return (energies[-1 - w] - energies[-1]) / w > self.min_drop

    def next(self, temperature: float, energies: Sequence[float]) -> float:
        """``fast_rate * T`` while improving, ``slow_rate * T`` otherwise."""
        rate = self.fast_rate if self.improving(energies) else self.slow_rate
        return rate * temperature


@dataclass(frozen=True)
class AnnealParams:
    """Step, budget, cooling schedule and the default escape test of :func:`anneal`."""

    #: Distance of every candidate from the current point, metres.
    step: float = 0.25
    max_iterations: int = 200
    schedule: CoolingSchedule = field(default_factory=GeometricCooling)
    #: Iterations at each temperature (the Markov chain length) before the schedule cools.
    moves_per_temperature: int = 1
    #: Default escape test (when ``anneal`` gets no ``escaped``): at least this far from the
    #: start, metres, ...
    escape_distance: float = 0.5
    #: ... with an energy at least this much below the start's.
    escape_drop: float = 0.0

    def __post_init__(self) -> None:
        """Reject values that make no search, naming the field."""
        _check("AnnealParams", "step", self.step, 0.0)
        for name in ("max_iterations", "moves_per_temperature"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise ValueError(f"AnnealParams.{name} must be an integer >= 1, got {value!r}")
        if not isinstance(self.schedule, CoolingSchedule):
            raise ValueError(
                f"AnnealParams.schedule must have t0, t_min and next(), got {self.schedule!r}"
            )
        for name in ("escape_distance", "escape_drop"):
            value = getattr(self, name)
            if (
                isinstance(value, bool)
                or not isinstance(value, numbers.Real)
                or not math.isfinite(value)
                or value < 0
            ):
                raise ValueError(f"AnnealParams.{name} must be a finite number >= 0, got {value!r}")


@dataclass(frozen=True, eq=False)
class AnnealResult:
    """One annealing run: where it ended, the best point seen, and its traces.

    ``energies[0]`` is the start's energy and ``energies[k]`` the current point's after
    iteration k; ``temperatures[k - 1]`` is the temperature iteration k ran at.
    """

    position: np.ndarray
    energy: float
    best_position: np.ndarray
    best_energy: float
    iterations: int
    accepted: int
    escaped: bool
    stop: StopReason
    temperature: float
    energies: tuple[float, ...]
    temperatures: tuple[float, ...]


def _escape_test(
    start: np.ndarray,
    e0: float,
    params: AnnealParams,
    escaped: Callable[[np.ndarray], bool] | None,
) -> Callable[[np.ndarray, float], bool]:
    """The test asked of each accepted point: ``escaped``, or the default of :func:`anneal`."""
    if escaped is None:
        limit = e0 - params.escape_drop
        reach = params.escape_distance

        def out(q: np.ndarray, e_q: float) -> bool:
            """Far enough from the start, and lower than it by ``escape_drop``."""
            return e_q < limit and float(np.linalg.norm(q - start)) >= reach

        return out
    test = escaped

    def given_test(q: np.ndarray, e_q: float) -> bool:
        """The caller's own test (it needs no energy)."""
        return bool(test(q))

    return given_test


def _candidate(x: np.ndarray, step: float, rng: np.random.Generator) -> np.ndarray:
    """A point ``step`` from x in a uniformly random direction (a zero draw is redrawn)."""
    direction = rng.standard_normal(x.size)
    norm = float(np.linalg.norm(direction))
    while norm == 0.0:
        direction = rng.standard_normal(x.size)
        norm = float(np.linalg.norm(direction))
    return x + (step / norm) * direction


@dataclass(eq=False)
class _Chain:
    """The state of one annealing run as it goes: where it is, the best point, the traces."""

    x: np.ndarray
    e: float
    best_x: np.ndarray
    best_e: float
    temperature: float
    energies: list[float]
    temperatures: list[float] = field(default_factory=list)
    accepted: int = 0

    def move(self, candidate: np.ndarray, e_new: float, rng: np.random.Generator) -> bool:
        """One Metropolis step to ``candidate`` at the current temperature; True if taken."""
        self.temperatures.append(self.temperature)
        moved = metropolis_accept(e_new - self.e, self.temperature, rng)
        if moved:
            self.x = candidate
            self.e = e_new
            self.accepted += 1
            if self.e < self.best_e:
                self.best_x = self.x.copy()
                self.best_e = self.e
        self.energies.append(self.e)
        return moved

    def result(self, stop: StopReason) -> AnnealResult:
        """The run as an :class:`AnnealResult`, ended for ``stop``."""
        return AnnealResult(
            position=self.x,
            energy=self.e,
            best_position=self.best_x,
            best_energy=self.best_e,
            iterations=len(self.temperatures),
            accepted=self.accepted,
            escaped=stop == "escaped",
            stop=stop,
            temperature=self.temperature,
            energies=tuple(self.energies),
            temperatures=tuple(self.temperatures),
        )


def _run(
    chain: _Chain,
    energy: Callable[[np.ndarray], float],
    out: Callable[[np.ndarray, float], bool],
    rng: np.random.Generator,
    params: AnnealParams,
) -> StopReason:
    """Iterate the chain until it escapes, goes cold or runs out of iterations."""
    schedule = params.schedule
    for _ in range(params.max_iterations):
        candidate = _candidate(chain.x, params.step, rng)
        e_new = float(energy(candidate))
        if e_new != e_new:
            raise ValueError(f"the energy at {candidate.tolist()} is NaN")
        moved = chain.move(candidate, e_new, rng)
        if moved and out(chain.x, chain.e):
            return "escaped"
        if len(chain.temperatures) % params.moves_per_temperature:
            continue
        chain.temperature = float(schedule.next(chain.temperature, chain.energies))
        if chain.temperature < schedule.t_min:
            return "cold"
    return "max_iterations"


def anneal(
    energy: Callable[[np.ndarray], float],
    x0: np.ndarray,
    rng: np.random.Generator,
    params: AnnealParams = AnnealParams(),
    escaped: Callable[[np.ndarray], bool] | None = None,
) -> AnnealResult:
    """Metropolis search from x0 until ``escaped(x)``, cold, or out of iterations.

    ``energy`` may return ``inf`` for forbidden points (they are never accepted), not NaN.
    ``escaped`` is asked about each newly accepted point (and x0 first). Without it the test
    is: at least ``escape_distance`` from x0 with an energy below ``E(x0) - escape_drop``;
    descent never climbs, so if x0 is the minimum such a point lies outside its basin, and the
    distance guards against x0 being only near the minimum.
    """
    start = np.array(x0, dtype=np.float64)
    if start.ndim != 1 or start.size == 0:
        raise ValueError(f"x0 must be a non-empty vector, got shape {start.shape}")
    e0 = float(energy(start))
    if not math.isfinite(e0):
        raise ValueError(f"the energy at x0 must be finite, got {e0!r}")
    out = _escape_test(start, e0, params, escaped)
    chain = _Chain(start.copy(), e0, start.copy(), e0, float(params.schedule.t0), [e0])
    if out(chain.x, chain.e):
        return chain.result("escaped")
    if chain.temperature < params.schedule.t_min:
        return chain.result("cold")
    return chain.result(_run(chain, energy, out, rng, params))
