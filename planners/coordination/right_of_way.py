"""``right-of-way``: the pairwise rule of :mod:`planners.traffic` as a coordinator, kept as
the baseline: the lower-priority robot of two closing in waits, for ``patience`` seconds at
most, then plans another way round."""

from __future__ import annotations

from planners.coordination.base import CoordinationStep, FleetView
from planners.traffic import RightOfWay, TrafficParams


class RightOfWayCoordinator:
    """Robot order is priority; a robot out of patience goes first for a while."""

    name = "right-of-way"

    def __init__(self, dt: float, params: TrafficParams | None = None) -> None:
        """The control tick (s) and the rule's distances and times (defaults when None)."""
        self.dt = dt
        self.params = params or TrafficParams()
        self._rule: RightOfWay | None = None

    def warm_up(self) -> None:
        """Nothing is compiled."""

    def reset(self, view: FleetView) -> None:
        """No robot has waited yet."""
        self._rule = RightOfWay(self.params, view.count)

    def step(self, view: FleetView) -> CoordinationStep:
        """Who waits, whom for, and who ran out of patience."""
        if self._rule is None:
            self.reset(view)
        assert self._rule is not None
        active = view.active & view.on_floor
        wait = self._rule.waits(
            view.time, self.dt, view.xy, view.yaw, view.radius, active, view.speed, view.accel
        )
        step = CoordinationStep.free(view.count)
        step.hold = wait
        step.waiting = wait.copy()
        assert self._rule.blocker is not None and self._rule.tired is not None
        step.waits_for = self._rule.blocker.astype("int64")
        step.replan = self._rule.tired.copy()
        return step
