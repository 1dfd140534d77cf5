"""A robot's task queue as named points: what the agent visits and the log reports."""

from __future__ import annotations

from dataclasses import dataclass

from worlds.scenario import RobotConfig, Scenario


@dataclass(frozen=True)
class Task:
    """One place to visit: the station's name (or ``x,y`` for a bare point) and where it is."""

    name: str
    point: tuple[float, float]


def task_queue(robot: RobotConfig, scenario: Scenario) -> list[Task]:
    """The robot's tasks in order, resolved by :meth:`Scenario.task_points`."""
    points = scenario.task_points(robot)
    return [
        Task(t if isinstance(t, str) else f"{t[0]:g},{t[1]:g}", (float(p[0]), float(p[1])))
        for t, p in zip(robot.tasks, points, strict=True)
    ]
