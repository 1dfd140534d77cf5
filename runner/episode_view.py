"""What the GUI window shows of a running episode, so a person can follow what robots plan.

Each robot's id floats above it; while it runs, its current global path is drawn as a
dotted line and its current goal as a ring, in a colour of its own, both redrawn when it
replans or moves on to a new task; a status line gives sim time, robots done and the
real-time factor. The view only reads the fleet environment's robot states and the planner
stack's pilots; the drawing itself is :class:`runner.sim.Overlay`'s.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from runner.env import FleetEnv
from runner.env.state import RobotState
from runner.policy.stack import PlannerStack
from runner.sim import Overlay
from runner.sim.overlay import RGB

#: How often (per second of sim time) the drawings are brought up to date: often enough to
#: see a replan as it happens, seldom enough that drawing stays a small part of a tick.
VIEW_RATE = 4.0
#: The robots' colours, in scenario order (repeated past the last): apart from each other,
#: from the grey floor and shelves, and from the robots' own blue.
PALETTE: tuple[RGB, ...] = (
    (0.85, 0.10, 0.10),
    (0.10, 0.60, 0.20),
    (0.60, 0.20, 0.75),
    (0.00, 0.55, 0.65),
    (0.80, 0.45, 0.00),
    (0.90, 0.10, 0.60),
)


@dataclass
class _Drawn:
    """What is in the window for one robot, to redraw only what changed."""

    label: str | None = None
    path: np.ndarray | None = None
    goal: tuple[float, float] | None = None


class EpisodeView:
    """Keeps a GUI episode's drawings in step with its robots and their pilots."""

    def __init__(self, env: FleetEnv, stack: PlannerStack, overlay: Overlay) -> None:
        """Draw ``env``'s robots and ``stack``'s plans with ``overlay``."""
        self.env, self.stack, self.overlay = env, stack, overlay
        self._every = max(1, round(1.0 / (VIEW_RATE * env.dt)))
        self._drawn = {s.id: _Drawn() for s in env.states}
        self._colours = {s.id: PALETTE[i % len(PALETTE)] for i, s in enumerate(env.states)}
        self._wall0 = time.perf_counter()

    @classmethod
    def of(cls, env: FleetEnv, stack: PlannerStack) -> EpisodeView | None:
        """The view of an environment with a PyBullet window; None without one."""
        sim = env.sim
        if sim is None or not sim.gui:
            return None
        return cls(env, stack, Overlay(sim))

    def update(self) -> None:
        """Redraw what changed since the last update and the status line; between updates
        (see :data:`VIEW_RATE`) this does nothing."""
        if self.env.tick % self._every:
            return
        for s in self.env.states:
            self._robot(s)
        self.overlay.status(self.status_line())

    def status_line(self) -> str:
        """Sim time, robots done of all, and how fast sim time runs against wall time."""
        env = self.env
        done = sum(not s.active for s in env.states)
        wall = time.perf_counter() - self._wall0
        speed = f"{env.time / wall:.1f}x real time" if wall > 0 else "-"
        return f"t = {env.time:.1f} s   robots done {done}/{len(env.states)}   {speed}"

    def _robot(self, s: RobotState) -> None:
        """One robot's label, path and goal marker, each redrawn only when it changed."""
        drawn, rgb = self._drawn[s.id], self._colours[s.id]
        label = None if s.left else s.id if s.active else f"{s.id} {s.status}"
        if label != drawn.label:
            self.overlay.label(s.id, label, rgb)
            drawn.label = label
        path = self.stack.pilots[s.id].path if s.active else None
        if path is not drawn.path:
            self.overlay.path(s.id, path, rgb)
            drawn.path = path
        goal = s.goal if s.active else None
        if goal != drawn.goal:
            self.overlay.goal(s.id, goal, rgb)
            drawn.goal = goal
