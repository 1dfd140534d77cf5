"""``none``: no coordination; robots meet as obstacles to each other's local planners and
only the safety layer keeps them apart."""

from __future__ import annotations

from planners.coordination.base import CoordinationStep, FleetView


class NoCoordination:
    """Every robot drives its own way."""

    name = "none"

    def warm_up(self) -> None:
        """Nothing is compiled."""

    def reset(self, view: FleetView) -> None:
        """Nothing to remember."""

    def step(self, view: FleetView) -> CoordinationStep:
        """Nobody waits for anybody."""
        return CoordinationStep.free(view.count)
