"""Per-episode state of each robot, owned by the fleet environment: where it is, what it is
doing for which task, how it ended, and the events of its run.

A robot of a fixed task queue ends as reached after its last task. A robot of a lifelong
episode does not: it begins an idle spell (see :mod:`runner.env.tasks`) and stays on, until
work is given to it or the shift ends."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

from planners.local_types import STOP, Command
from planners.outcomes import RUNNING, EventKind, Outcome
from robots.kinematics import UnicycleLimits
from robots.spec import RobotSpec
from runner.env.tasks import ORDER_KINDS, STANDBY_KINDS, Task, idle_spell
from worlds.scenario import Pose2D, RobotConfig

#: The event each ending is logged with (a collision logs its own, with what was hit).
_END_EVENTS = {
    Outcome.REACHED: EventKind.GOAL_REACHED,
    Outcome.STUCK: EventKind.STUCK,
    Outcome.TIMEOUT: EventKind.TIMEOUT,
    Outcome.SHIFT_END: EventKind.SHIFT_END,
}

#: What a robot works on (``RobotState.work``): an order's pick or drop, the drive to a
#: park station, nothing, or a task of its own from the scenario.
WORK_KINDS: tuple[str, ...] = ("order", "park", "idle", "task")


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
    #: A robot of a lifelong episode: it stays on when its queue runs out (idle).
    lifelong: bool = False

    def __post_init__(self) -> None:
        """A lifelong robot without tasks of its own starts idle."""
        if self.lifelong and not self.tasks:
            self.tasks.append(idle_spell(self.pose.x, self.pose.y))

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
    def task(self) -> Task | None:
        """The current task, or None when every task is done."""
        return self.tasks[self.task_index] if self.task_index < len(self.tasks) else None

    @property
    def goal(self) -> tuple[float, float] | None:
        """The current task's point, or None when every task is done or the robot is idle."""
        task = self.task
        return None if task is None or task.kind == "idle" else task.point

    @property
    def work(self) -> str:
        """What the robot works on (see :data:`WORK_KINDS`); a robot without tasks is idle."""
        task = self.task
        if task is None or task.kind == "idle":
            return "idle"
        if task.kind in ORDER_KINDS:
            return "order"
        return task.kind

    @property
    def order(self) -> str:
        """The id of the order the robot holds, or ``""``."""
        task = self.task
        return task.order if task is not None and task.kind in ORDER_KINDS else ""

    @property
    def standing_by(self) -> bool:
        """True when the robot is idle or heading to park: new work may replace that."""
        task = self.task
        return task is not None and task.kind in STANDBY_KINDS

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

    def task_done(self, t: float) -> Task:
        """Log the current task as done and move on; after the last, reached (or, lifelong,
        an idle spell here). Returns the task done."""
        task = self.tasks[self.task_index]
        self.task_times.append(t)
        self.emit(EventKind.TASK_DONE, t, {"task": task.name, "index": float(self.task_index)})
        self.task_index += 1
        if self.task_index >= len(self.tasks):
            if self.lifelong:
                self.tasks.append(idle_spell(self.pose.x, self.pose.y))
            else:
                self.end(Outcome.REACHED, t)
        return task

    def give(self, tasks: Sequence[Task]) -> None:
        """Replace the robot's idle spell or park drive with ``tasks``: they take the next
        indices, so the robot's task index changes (the stack plans for the new task)."""
        if not self.standing_by:
            raise ValueError(f"robot {self.id!r} is busy ({self.work}); it takes no new work")
        if self.task_index != len(self.tasks) - 1:
            raise ValueError(f"robot {self.id!r}: a standby task must be last in its queue")
        self.task_index += 1
        self.tasks.extend(tasks)
