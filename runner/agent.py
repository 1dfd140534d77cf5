"""One robot in an episode: its tasks, global path, local planner, recoveries and outcome.

Each control tick :meth:`RobotAgent.step` turns what the robot senses into a command. The
agent follows a lookahead point on its global path; it replans when sensed obstacles lie on
the path ahead or when it has stalled, moves to its next station when the local planner
reports the goal reached, and ends as ``reached``, ``collided``, ``stuck`` or ``timeout``.
"""

from __future__ import annotations

import math
import time
from collections import deque
from dataclasses import dataclass, field

import numpy as np

from planners.interfaces import LocalPlanner
from planners.local_types import STOP, Command, LocalObservation
from planners.lookahead import PathTracker
from planners.outcomes import RUNNING
from robots.kinematics import UnicycleLimits, heading_command, limit_command
from robots.spec import RobotSpec
from runner.routing import Route, plan_route
from runner.tasks import Task
from worlds.scenario import Pose2D, RobotConfig
from worlds.world import World

#: How far ahead on the global path (m) the local planner's target sits.
LOOKAHEAD = 1.0
#: Sensed points this close (m, beyond the robot's radius) to the path ahead block it ...
BLOCK_CLEARANCE = 0.05
#: ... within this distance (m) ahead of the robot's progress along the path.
BLOCK_LOOKAHEAD = 2.0
#: Replans for a blocked path are at least this far apart (s).
REPLAN_INTERVAL = 3.0
#: A robot that moved less than STALL_DISTANCE (m) over STALL_WINDOW (s) has stalled ...
STALL_WINDOW = 8.0
STALL_DISTANCE = 0.3
#: ... and after this many recoveries (replan after a stall or a give-up) on one task, stuck.
MAX_RECOVERIES = 3



@dataclass(frozen=True)
class RobotEvent:
    """Something that happened to one robot, for the log: kind, time, place and numbers."""

    kind: str
    robot: str
    time: float
    position: tuple[float, float]
    detail: dict[str, float | str] = field(default_factory=dict)


@dataclass
class RobotAgent:
    """The episode state of one robot."""

    config: RobotConfig
    spec: RobotSpec
    limits: UnicycleLimits
    planner: LocalPlanner
    planner_name: str
    local_params: dict[str, object]
    global_planner: str
    global_params: dict[str, object]
    tasks: list[Task]
    world: World
    dt: float
    planning: bool = True
    pose: Pose2D = field(default_factory=lambda: Pose2D(0.0, 0.0, 0.0))
    velocity: Command = STOP
    command: Command = STOP
    outcome: str = RUNNING
    task_index: int = 0
    path: np.ndarray | None = None
    tracker: PathTracker | None = None
    end_time: float | None = None
    task_times: list[float] = field(default_factory=list)
    min_clearance: float = math.inf
    collisions: int = 0
    events: list[RobotEvent] = field(default_factory=list)
    logged_events: int = 0
    timings: list[tuple[str, float]] = field(default_factory=list)
    new_path: bool = False
    stalled: bool = False
    holding: bool = False
    parked: bool = False
    #: True once the robot has left the floor (its tasks done, ``on_done: leave``).
    left: bool = False
    _recoveries: int = 0
    _last_replan: float = -math.inf
    _history: deque[tuple[float, float, float]] = field(default_factory=deque)

    def __post_init__(self) -> None:
        self.pose = self.config.start

    # ----------------------------------------------------------------- state
    @property
    def id(self) -> str:
        """The robot's id as in the scenario."""
        return self.config.id

    @property
    def active(self) -> bool:
        """True until the robot has ended."""
        return self.outcome == RUNNING

    @property
    def goal(self) -> tuple[float, float] | None:
        """The current task's point, or None when every task is done."""
        if self.task_index >= len(self.tasks):
            return None
        return self.tasks[self.task_index].point

    @property
    def mode(self) -> str:
        """What the robot is doing, for the log: the local planner's mode or the outcome."""
        if not self.active:
            return self.outcome
        if self.holding:
            return "yield"
        return str(self.planner.mode)

    @property
    def force(self) -> tuple[float, float]:
        """The local planner's last resultant force (zero for planners without one)."""
        return self.planner.force

    def emit(self, kind: str, t: float, detail: dict[str, float | str] | None = None) -> None:
        """Record an event at the robot's current position."""
        self.events.append(RobotEvent(kind, self.id, t, (self.pose.x, self.pose.y), detail or {}))

    def end(self, outcome: str, t: float) -> None:
        """End the robot with an outcome (once)."""
        if self.active:
            self.outcome = outcome
            self.end_time = t
            self.velocity = STOP
            self.command = STOP
            kind = {"reached": "goal_reached", "stuck": "stuck", "timeout": "timeout"}.get(outcome)
            if kind is not None:
                self.emit(kind, t)

    # ----------------------------------------------------------------- planning
    def start(self, t: float) -> None:
        """Plan toward the first task (or end at once when there is none)."""
        if not self.tasks:
            self.end("reached", t)
            return
        self._plan(t, "start")

    def _plan(
        self, t: float, reason: str, sensed: np.ndarray | None = None, all_sensed: bool = False
    ) -> bool:
        """Plan from here to the current task and hand the path to the local planner. The
        sensed points the map does not explain are stamped in; with ``all_sensed`` every
        sensed point is, so a tight gap the robot could not get through is closed too."""
        goal = self.goal
        assert goal is not None
        unmapped = sensed if sensed is None or all_sensed else self._unmapped(sensed)
        route: Route = plan_route(
            self.world, self.global_planner, self.spec.radius, (self.pose.x, self.pose.y), goal,
            unmapped, **self.global_params,
        )  # fmt: skip
        self.timings.append(("global", route.wall_s))
        self._last_replan = t
        self._history.clear()
        kind = "plan" if reason in ("start", "next_task") else "replan"
        if not route.ok:
            self.emit(kind, t, {"reason": reason, "status": route.status.value, "ok": 0.0})
            if self.path is None:
                self.end("stuck", t)
            return False
        self.path = route.path
        self.tracker = PathTracker(route.path, LOOKAHEAD)
        self.planner.reset(route.path)
        self.new_path = True
        self.emit(kind, t, {"reason": reason, "ok": 1.0, "length_m": route.cost})
        return True

    def _blocked(self, points: np.ndarray) -> bool:
        """True when sensed points lie on the path within :data:`BLOCK_LOOKAHEAD` ahead."""
        if self.tracker is None:
            return False
        gap = self.tracker.clearance_ahead(self._unmapped(points), BLOCK_LOOKAHEAD)
        return gap < self.spec.radius + BLOCK_CLEARANCE

    def _unmapped(self, points: np.ndarray) -> np.ndarray:
        """The sensed points the map does not explain: only these can block a path planned
        on the map, and only these are stamped into the grid when the robot replans."""
        if len(points) == 0:
            return points
        return points[~self.world.on_the_map(points)]

    def _recover(self, t: float, reason: str, points: np.ndarray) -> None:
        """Replan round everything the robot senses (so the gap it stalled in is closed);
        after too many tries on one task, stuck."""
        self._recoveries += 1
        if self._recoveries > MAX_RECOVERIES:
            self.end("stuck", t)
            return
        self._plan(t, reason, points, all_sensed=True)

    def _check_stall(self, t: float) -> bool:
        """Track displacement over :data:`STALL_WINDOW`; True when the robot has stalled."""
        h = self._history
        h.append((t, self.pose.x, self.pose.y))
        while h and h[0][0] < t - STALL_WINDOW:
            h.popleft()
        t0, x0, y0 = h[0]
        moved = math.hypot(self.pose.x - x0, self.pose.y - y0)
        self.stalled = t - t0 >= STALL_WINDOW - 1e-9 and moved < STALL_DISTANCE
        return self.stalled

    # ----------------------------------------------------------------- one tick
    def step(
        self,
        t: float,
        points: np.ndarray,
        clusters: np.ndarray,
        bounds: tuple[float, float, float, float],
        fresh_scan: bool,
        hold: bool = False,
    ) -> Command:
        """One control tick: recoveries, the local planner's command within the limits.
        With ``hold`` the robot gives way: it brakes to a stop and waits (no stall counts)."""
        if not self.active:
            return STOP
        goal = self.goal
        assert goal is not None
        self.holding = hold and self.planning
        if self.holding:
            self._history.clear()
            self.command = STOP
            return limit_command(STOP, self.velocity, self.limits, self.dt)
        if not self.planning:
            cmd = heading_command(
                self.pose, self.velocity, math.atan2(goal[1] - self.pose.y, goal[0] - self.pose.x),
                1.0, self.limits, self.dt,
            )  # fmt: skip
            self.command = cmd
            return limit_command(cmd, self.velocity, self.limits, self.dt)
        if self._check_stall(t):
            self.emit("stalled", t, {"window_s": STALL_WINDOW})
            self._recover(t, "stall", points)
        elif fresh_scan and t - self._last_replan >= REPLAN_INTERVAL and self._blocked(points):
            self._plan(t, "blocked", points)
        if not self.active:
            return STOP
        xy = (self.pose.x, self.pose.y)
        target = goal if self.tracker is None else self.tracker.target(xy)
        obs = LocalObservation(t, self.pose, self.velocity, target, goal, points, clusters, bounds)
        t0 = time.perf_counter()
        cmd, events = self.planner.step(obs)
        self.timings.append(("local", time.perf_counter() - t0))
        done = False
        for e in events:
            if e.kind == "goal_reached":
                done = True
            elif e.kind == "gave_up":
                self.emit("gave_up", t, {k: float(v) for k, v in e.detail.items()})
            else:
                self.events.append(RobotEvent(e.kind, self.id, e.time, e.position, dict(e.detail)))
        if done:
            self._task_done(t)
            return limit_command(STOP, self.velocity, self.limits, self.dt)
        if any(e.kind == "gave_up" for e in events):
            self._recover(t, "gave_up", points)
            return limit_command(STOP, self.velocity, self.limits, self.dt)
        self.command = cmd
        return limit_command(cmd, self.velocity, self.limits, self.dt)

    def _task_done(self, t: float) -> None:
        """Log the task, then plan to the next one or end as reached."""
        task = self.tasks[self.task_index]
        self.task_times.append(t)
        self.emit("task_done", t, {"task": task.name, "index": float(self.task_index)})
        self.task_index += 1
        self._recoveries = 0
        if self.task_index >= len(self.tasks):
            self.end("reached", t)
        else:
            self._plan(t, "next_task")
