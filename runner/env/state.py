"""Per-episode state of each robot, owned by the fleet environment: where it is, what it is
doing for which task, how it ended, and the events of its run."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from planners.local_types import STOP, Command
from planners.outcomes import RUNNING, EventKind, Outcome
from robots.kinematics import UnicycleLimits
from robots.spec import RobotSpec
from runner.env.tasks import Task
from worlds.scenario import Pose2D, RobotConfig

#: The event each ending is logged with (a collision logs its own, with what was hit).
_END_EVENTS = {
    Outcome.REACHED: EventKind.GOAL_REACHED,
    Outcome.STUCK: EventKind.STUCK,
    Outcome.TIMEOUT: EventKind.TIMEOUT,
}


@dataclass(frozen=True)
class RobotEvent:
    """Something that happened to one robot, for the log: kind, time, place and numbers."""

    kind: str
    robot: str
    time: float
    position: tuple[float, float]
    detail: dict[str, float | str] = field(default_factory=dict)


@dataclass
class RobotState:
    """One robot in one episode: pose, motion, task progress and outcome."""

    config: RobotConfig
    spec: RobotSpec
    limits: UnicycleLimits
    tasks: list[Task]
    pose: Pose2D
    velocity: Command = STOP
    #: The last command asked of the robot (before its acceleration limits).
    command: Command = STOP
    outcome: Outcome | None = None
    task_index: int = 0
    end_time: float | None = None
    task_times: list[float] = field(default_factory=list)
    min_clearance: float = math.inf
    collisions: int = 0
    events: list[RobotEvent] = field(default_factory=list)
    #: True once an ended robot's body was stopped or taken away (see ``on_done``).
    parked: bool = False
    #: True once the robot has left the floor (its tasks done, ``on_done: leave``).
    left: bool = False

    @property
    def id(self) -> str:
        """The robot's id as in the scenario."""
        return self.config.id

    @property
    def active(self) -> bool:
        """True until the robot has ended."""
        return self.outcome is None

    @property
    def status(self) -> str:
        """``running``, or the outcome it ended with."""
        return RUNNING if self.outcome is None else str(self.outcome)

    @property
    def goal(self) -> tuple[float, float] | None:
        """The current task's point, or None when every task is done."""
        if self.task_index >= len(self.tasks):
            return None
        return self.tasks[self.task_index].point

    def emit(self, kind: str, t: float, detail: dict[str, float | str] | None = None) -> None:
        """Record an event at the robot's current position."""
        self.events.append(RobotEvent(kind, self.id, t, (self.pose.x, self.pose.y), detail or {}))

    def end(self, outcome: Outcome, t: float) -> None:
        """End the robot with an outcome (once): it stops where it is."""
        if not self.active:
            return
        self.outcome = outcome
        self.end_time = t
        self.velocity = STOP
        self.command = STOP
        kind = _END_EVENTS.get(outcome)
        if kind is not None:
            self.emit(kind, t)

    def task_done(self, t: float) -> None:
        """Log the current task as done and move on; reached after the last."""
        task = self.tasks[self.task_index]
        self.task_times.append(t)
        self.emit(EventKind.TASK_DONE, t, {"task": task.name, "index": float(self.task_index)})
        self.task_index += 1
        if self.task_index >= len(self.tasks):
            self.end(Outcome.REACHED, t)
