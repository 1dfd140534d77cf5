"""Fleet coordinators behind one interface (:mod:`planners.coordination.base`), by name."""

from __future__ import annotations

import numpy as np

from planners.coordination.base import CoordinationStep, Coordinator, FleetView
from planners.coordination.free import NoCoordination
from planners.coordination.pibt import PibtCoordinator, PibtParams
from planners.coordination.right_of_way import RightOfWayCoordinator
from worlds.errors import AisleError
from worlds.roadmap import Roadmap
from worlds.scenario import COORDINATORS

__all__ = [
    "COORDINATORS",
    "CoordinationStep",
    "Coordinator",
    "FleetView",
    "UnknownCoordinatorError",
    "make_coordinator",
]


class UnknownCoordinatorError(AisleError):
    """A coordinator name that is not registered."""


def make_coordinator(
    name: str, dt: float, roadmap: Roadmap | None, rng: np.random.Generator
) -> Coordinator:
    """The coordinator called ``name`` (see :data:`COORDINATORS`); ``pibt`` needs the
    roadmap."""
    if name == "none":
        return NoCoordination()
    if name == "right-of-way":
        return RightOfWayCoordinator(dt)
    if name == "pibt":
        if roadmap is None:
            raise UnknownCoordinatorError("the pibt coordinator needs a roadmap")
        return PibtCoordinator(roadmap, rng, PibtParams())
    raise UnknownCoordinatorError(
        f"unknown coordinator {name!r} (known: {', '.join(COORDINATORS)})"
    )
