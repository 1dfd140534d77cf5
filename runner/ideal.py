"""The roadmap's ideal for a lifelong scenario: its orders served by PIBT on the roadmap in
lockstep, with no physics or local planning (:mod:`planners.coordination.shift_ideal`)."""

from __future__ import annotations

import numpy as np

from planners.coordination.ideal import hop_seconds
from planners.coordination.pibt import PibtCoordinator
from planners.coordination.shift_ideal import ShiftIdeal, ideal_shift
from planners.orders import order_generator, order_stream
from robots.spec import get_spec
from runner.policy.stack import coordinator_generator, fleet_roadmap
from worlds.errors import AisleError
from worlds.world import World


class NoOrdersError(AisleError):
    """The scenario has no order stream, so it has no throughput to compare with."""


def fleet_ideal(
    world: World, seed: int | None = None, horizon_s: float | None = None
) -> ShiftIdeal:
    """What the scenario's fleet could serve on its roadmap over the episode (or
    ``horizon_s``), from the same orders (the same seed) and the same assignment rule."""
    sc = world.scenario
    if sc.orders is None:
        raise NoOrdersError(f"{sc.name} has no orders: section, so no throughput to compare with")
    seed = sc.seed if seed is None else seed
    horizon = sc.episode.max_time if horizon_s is None else horizon_s
    specs = [get_spec(r.spec) for r in sc.robots]
    radii = np.array([s.radius for s in specs])
    roadmap = fleet_roadmap(world, radii)
    orders = order_stream(sc.orders, sc.stations, horizon, order_generator(seed))
    starts = np.array([[r.start.x, r.start.y] for r in sc.robots], dtype=float)
    coordinator = PibtCoordinator(roadmap, coordinator_generator(seed))
    speed = min(s.max_speed for s in specs)
    stations = {s.name: s.position for s in sc.stations}
    return ideal_shift(
        roadmap, coordinator, starts, stations, orders, horizon, hop_seconds(roadmap, speed),
        float(radii.max()),
    )  # fmt: skip
