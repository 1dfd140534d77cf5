"""Plain types of the local planners: commands, what a robot senses, and the events it emits."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from planners.outcomes import LOCAL_EVENT_KINDS, EventKind
from robots.kinematics import Command
from worlds.scenario import Pose2D

__all__ = ["EVENT_KINDS", "STOP", "Command", "LocalEvent", "LocalObservation"]


STOP = Command(0.0, 0.0)


@dataclass(frozen=True)
class LocalObservation:
    """What the local planner sees at one control tick.

    ``points`` are sensed obstacle points in the world frame, ``(N, 2)``; ``clusters`` gives
    each point's obstacle label (points of one obstacle share a label), ``(N,)`` ints.
    ``target`` is where the robot should head now (the goal, or a lookahead on its path).
    ``bounds`` (x0, y0, x1, y1) is the map's extent when the robot knows it.
    """

    time: float
    pose: Pose2D
    velocity: Command
    target: tuple[float, float]
    goal: tuple[float, float]
    points: np.ndarray = field(default_factory=lambda: np.empty((0, 2)))
    clusters: np.ndarray = field(default_factory=lambda: np.empty(0, dtype=np.int64))
    bounds: tuple[float, float, float, float] | None = None


@dataclass(frozen=True)
class LocalEvent:
    """Something the planner wants logged: a minimum met, annealing, a virtual target, ...

    ``kind`` is one of :data:`EVENT_KINDS` (an :class:`EventKind`, so a plain string in
    logs); ``detail`` carries numbers such as iterations.
    """

    kind: EventKind
    time: float
    position: tuple[float, float]
    detail: dict[str, float] = field(default_factory=dict)


EVENT_KINDS = LOCAL_EVENT_KINDS
