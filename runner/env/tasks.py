"""A robot's task queue as named points: what the agent visits and the log reports.

A scenario's own tasks have kind ``task``. In a lifelong episode the queue grows: an order
adds its ``pick`` then its ``drop`` (with the order's id), a robot with nothing to do gets
a ``park`` task or an ``idle`` spell. Idle spells and park tasks only ever stand last in a
queue, and new work replaces them by taking the next index, so every new task has an index
the robot has not had (the planner stack plans whenever the index changes).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from worlds.scenario import RobotConfig, Scenario

TaskKind = Literal["task", "pick", "drop", "park", "idle"]
TASK_KINDS: tuple[str, ...] = ("task", "pick", "drop", "park", "idle")
#: The kinds of an order's two tasks.
ORDER_KINDS: frozenset[str] = frozenset({"pick", "drop"})
#: The kinds that stand last in a queue and give way to new work.
STANDBY_KINDS: frozenset[str] = frozenset({"park", "idle"})


@dataclass(frozen=True)
class Task:
    """One place to visit: the station's name (or ``x,y`` for a bare point), where it is,
    what kind of task it is, and the order it serves (pick and drop tasks; else ``""``).
    An ``idle`` spell has no place to reach: its point is where the robot stood when its
    spell began."""

    name: str
    point: tuple[float, float]
    kind: TaskKind = "task"
    order: str = ""


def task_queue(robot: RobotConfig, scenario: Scenario) -> list[Task]:
    """The robot's tasks in order, resolved by :meth:`Scenario.task_points`."""
    points = scenario.task_points(robot)
    return [
        Task(t if isinstance(t, str) else f"{t[0]:g},{t[1]:g}", (float(p[0]), float(p[1])))
        for t, p in zip(robot.tasks, points, strict=True)
    ]


def idle_spell(x: float, y: float) -> Task:
    """An idle spell beginning at (x, y): the robot has nothing to do."""
    return Task("idle", (float(x), float(y)), "idle")
