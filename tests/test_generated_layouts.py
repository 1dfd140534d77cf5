"""Layouts nobody tuned on: generated warehouses with other block counts, aisle widths from
1.8 to 3 m and 30 to 150 robots keep the roadmap's and the coordinators' promises."""

from __future__ import annotations

import numpy as np
import pytest

from planners.coordination.ideal import hop_seconds
from planners.coordination.pibt import PibtCoordinator
from planners.coordination.shift_ideal import ideal_shift
from planners.orders import order_generator, order_stream
from runner.env import FleetEnv
from runner.policy.stack import PlannerStack, StackOptions, fleet_roadmap, robot_generators
from runner.scenarios import load
from worlds.roadmap import PLACE_MARGIN, bridges, hop_distances


def _draws(count: int, seed: int) -> list[dict[str, object]]:
    """Layouts drawn with a fixed seed: blocks, aisle width, fleet size, scenario seed."""
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(count):
        blocks = [int(rng.integers(2, 5)), int(rng.integers(1, 3))]
        out.append(
            {
                "warehouse.blocks": blocks,
                "warehouse.stations.pick": 7 * blocks[0] * blocks[1],
                "warehouse.aisle": round(float(rng.uniform(1.8, 3.0)), 2),
                "fleet.count": int(rng.integers(30, 151)),
                "seed": int(rng.integers(0, 10_000)),
            }
        )
    return out


LAYOUTS = _draws(5, 2026)


@pytest.mark.parametrize("overrides", LAYOUTS, ids=lambda o: str(o["warehouse.aisle"]))
def test_the_roadmap_of_a_generated_layout_reaches_every_station(overrides) -> None:
    world = load("warehouse_shift", overrides=overrides)
    sc = world.scenario
    rm = fleet_roadmap(world, np.full(len(sc.robots), 0.3))
    assert (hop_distances(rm.neighbours, 0) >= 0).all(), "the roadmap is in pieces"
    assert bridges(rm.neighbours) == []
    for s in sc.stations:
        centre = rm.centres[rm.station_places[s.name]]
        assert np.hypot(*(centre - s.position)) < 2 * (0.3 + PLACE_MARGIN), s.name


@pytest.mark.parametrize("overrides", LAYOUTS[:3], ids=lambda o: str(o["fleet.count"]))
def test_pibt_serves_orders_on_a_generated_layout(overrides) -> None:
    world = load("warehouse_shift", overrides=overrides)
    sc = world.scenario
    rm = fleet_roadmap(world, np.full(len(sc.robots), 0.3))
    assert sc.orders is not None
    orders = order_stream(sc.orders, sc.stations, 240.0, order_generator(sc.seed))
    starts = np.array([[r.start.x, r.start.y] for r in sc.robots])
    coord = PibtCoordinator(rm, np.random.default_rng(sc.seed))
    stations = {s.name: s.position for s in sc.stations}
    ideal = ideal_shift(rm, coord, starts, stations, orders, 240.0, hop_seconds(rm, 1.2), 0.3)
    assert ideal.orders_done >= len(sc.robots) // 3
    held = np.concatenate([np.asarray(h) for h in coord.holds.held if h])
    assert len(np.unique(held)) == len(held), "two robots hold one place"


@pytest.mark.slow
@pytest.mark.parametrize("coordination", ["none", "right-of-way", "pibt"])
def test_a_generated_shift_runs_without_collisions(coordination) -> None:
    overrides = {**LAYOUTS[0], "fleet.count": 30, "coordination": coordination}
    env = FleetEnv(load("warehouse_shift", overrides=overrides), backend="planar", max_time=90)
    obs, infos = env.reset()
    stack = PlannerStack(env, StackOptions(), robot_generators(env.seed, len(env.possible_agents)))
    while env.agents:
        decision = stack.act(obs, infos)
        obs, _, _, _, infos = env.step(decision.actions)
    events = [e.kind for s in env.states for e in s.events]
    assert events.count("collision") == 0
    assert events.count("order_done") > 0
    assert stack.watch.unresolved() == 0
