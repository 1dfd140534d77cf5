"""One robot's pilot: its global path, its local planner and its recoveries.

Each control tick :meth:`RobotPilot.act` turns the robot's observation into a command. The
pilot follows a lookahead point on its global path; it plans when the environment hands it
a new task, replans when sensed obstacles lie on the path ahead or when it has stalled,
and gives up (the robot ends as stuck) after too many recoveries on one task.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from planners.apf import ApfPlanner
from planners.apf.plain_step import DRIVE
from planners.interfaces import LocalPlanner
from planners.local_types import STOP, Command, LocalEvent, LocalObservation
from planners.lookahead import PathTracker
from planners.outcomes import EventKind
from planners.time_window import TimeWindow
from robots.kinematics import UnicycleLimits, heading_command
from robots.lidar import cluster_points
from robots.spec import RobotSpec
from runner.env.state import RobotEvent
from runner.policy.pilot_tick import BLOCKED, ROOM, STALLED, MapCells, pilot_tick_kernel
from runner.policy.routing import Route, plan_route
from worlds.scenario import Pose2D
from worlds.world import World

#: How far ahead on the global path (m) the local planner's target sits.
LOOKAHEAD = 1.0
#: Sensed points further apart than this along the scan belong to different obstacles.
CLUSTER_GAP = 0.5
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
class Sensed:
    """What the robot senses this tick: obstacle points (world frame), their cluster labels,
    and whether the scan is new."""

    points: np.ndarray
    clusters: np.ndarray
    fresh: bool

    @classmethod
    def of(cls, info: dict, beams: int) -> Sensed:
        """From the environment's info for the robot: its latest scan, clustered."""
        scan = info["scan"]
        points = np.ascontiguousarray(scan.points, dtype=np.float64).reshape(-1, 2)
        labels = cluster_points(points, scan.beam_index, beams, CLUSTER_GAP)
        return cls(points, labels, bool(info["scan_fresh"]))

    def only(self, keep: np.ndarray) -> Sensed:
        """The points where ``keep`` (K,) is True, with their cluster labels."""
        if keep.all():
            return self
        return Sensed(self.points[keep], self.clusters[keep], self.fresh)


@dataclass
class RobotPilot:
    """The planning state of one robot; the environment owns where it is."""

    robot: str
    spec: RobotSpec
    limits: UnicycleLimits
    planner: LocalPlanner
    world: World
    dt: float
    #: The global planner and its parameters; None heads straight for the goal.
    global_planner: str | None
    global_params: dict[str, object] = field(default_factory=dict)
    #: Off, the robot drives straight at its goal and avoids nothing (tests of collisions).
    planning: bool = True
    #: Off, the local planner runs alone: no stall watch, no replans, and a planner that
    #: gives up ends the robot at once.
    recover: bool = True
    bounds: tuple[float, float, float, float] | None = None
    path: np.ndarray | None = None
    tracker: PathTracker | None = None
    stalled: bool = False
    holding: bool = False
    #: The pilot has given up: the robot is to end as stuck.
    gave_up: bool = False
    events: list[RobotEvent] = field(default_factory=list)
    #: (planner layer, wall seconds) of this tick's planner calls.
    timings: list[tuple[str, float]] = field(default_factory=list)
    #: True on the tick a new global path was made.
    new_path: bool = False
    _task: int = -1
    #: Where the robot was last seen (events are logged there).
    position: tuple[float, float] = (0.0, 0.0)
    _recoveries: int = 0
    _last_replan: float = -math.inf
    #: (t, x, y) over the last :data:`STALL_WINDOW`.
    _history: TimeWindow = field(default_factory=TimeWindow)
    #: The fleet's coordinator routes this robot: it follows the corridors it is cleared
    #: along (:meth:`follow`) and plans no path of its own.
    routed: bool = False
    #: The coordinator keeps the robot waiting where it stands.
    waiting: bool = False
    #: The world's map as the compiled tick checks sensed points against it (shared by a
    #: fleet's pilots; built on first use when not given).
    map_cells: MapCells | None = None
    _rules: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        """Lay the pilot's rules out for the compiled tick."""
        gap = self.spec.radius + BLOCK_CLEARANCE
        self._rules = np.array(
            [STALL_WINDOW, STALL_DISTANCE, REPLAN_INTERVAL, BLOCK_LOOKAHEAD, gap], dtype=float
        )

    @property
    def mode(self) -> str:
        """What the robot is doing, for the log: giving way, waiting for a place, or its
        local planner's mode."""
        if self.holding:
            return "yield"
        return "wait" if self.waiting else self.planner.mode

    def follow(self, corridor: np.ndarray) -> None:
        """A new clearance from the coordinator: follow this path (to its end, then stop)."""
        self.path = corridor
        self.tracker = PathTracker(corridor, LOOKAHEAD)
        self.planner.reset(corridor)
        self.new_path = True

    def emit(self, kind: str, t: float, detail: dict[str, float | str] | None = None) -> None:
        """Record an event at the robot's current position."""
        self.events.append(RobotEvent(kind, self.robot, t, self.position, detail or {}))

    # ----------------------------------------------------------------- planning
    def _plan(
        self, t: float, pose: Pose2D, goal: tuple[float, float], reason: str,
        sensed: np.ndarray | None = None, all_sensed: bool = False,
    ) -> bool:  # fmt: skip
        """Plan from here to the goal and hand the path to the local planner. The sensed
        points the map does not explain are stamped in; with ``all_sensed`` every sensed
        point is, so a tight gap the robot could not get through is closed too."""
        self._last_replan = t
        self._history.clear()
        if self.global_planner is None:
            self.planner.reset()
            return True
        unmapped = sensed if sensed is None or all_sensed else self._unmapped(sensed)
        route: Route = plan_route(
            self.world, self.global_planner, self.spec.radius, (pose.x, pose.y), goal,
            unmapped, **self.global_params,
        )  # fmt: skip
        self.timings.append(("global", route.wall_s))
        kind = EventKind.PLAN if reason in ("start", "next_task") else EventKind.REPLAN
        if not route.ok:
            self.emit(kind, t, {"reason": reason, "status": route.status.value, "ok": 0.0})
            if self.path is None:
                self.gave_up = True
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

    def _unmapped_mask(self, sensed: Sensed) -> np.ndarray:
        """(K,) True for the sensed points the map does not explain."""
        if len(sensed.points) == 0:
            return np.zeros(0, dtype=bool)
        return ~self.world.on_the_map(sensed.points)

    def _unmapped(self, points: np.ndarray) -> np.ndarray:
        """The sensed points the map does not explain: only these can block a path planned
        on the map, and only these are stamped into the grid when the robot replans."""
        if len(points) == 0:
            return points
        return points[~self.world.on_the_map(points)]

    def _recover(
        self, t: float, pose: Pose2D, goal: tuple[float, float], reason: str, points: np.ndarray
    ) -> None:
        """Replan round everything the robot senses (so the gap it stalled in is closed);
        after too many tries on one task, or when recovering is off, give up."""
        self._recoveries += 1
        if not self.recover or self._recoveries > MAX_RECOVERIES:
            self.gave_up = True
            return
        self._plan(t, pose, goal, reason, points, all_sensed=True)

    def find_another_way(
        self, t: float, pose: Pose2D, goal: tuple[float, float], points: np.ndarray
    ) -> None:
        """Out of patience while giving way: replan round everything it senses (the robot it
        waits for among them), instead of driving on into it."""
        self._plan(t, pose, goal, "give_way", points, all_sensed=True)

    def _check_stall(self, t: float, pose: Pose2D) -> bool:
        """Track displacement over :data:`STALL_WINDOW`; True when the robot has stalled."""
        self._history.append(t, pose.x, pose.y, 0.0, STALL_WINDOW)
        t0, x0, y0, _ = self._history.first()
        moved = math.hypot(pose.x - x0, pose.y - y0)
        self.stalled = t - t0 >= STALL_WINDOW - 1e-9 and moved < STALL_DISTANCE
        return self.stalled

    # ----------------------------------------------------------------- one tick
    def act(
        self, t: float, pose: Pose2D, velocity: Command, goal: tuple[float, float],
        task: int, sensed: Sensed, hold: bool = False,
    ) -> Command:  # fmt: skip
        """One control tick's command. A new task is planned for (the robot brakes that
        tick); with ``hold`` the robot gives way: it brakes to a stop and waits (no stall
        counts)."""
        self.position = (pose.x, pose.y)
        if self.routed:
            return self._routed_step(t, pose, velocity, sensed)
        if task != self._task:
            first = self._task < 0
            self._task, self._recoveries = task, 0
            self._plan(t, pose, goal, "start" if first else "next_task")
            if not first:
                return STOP
        self.holding = hold and self.planning
        if self.holding:
            self._history.clear()
            return STOP
        if not self.planning:
            heading = math.atan2(goal[1] - pose.y, goal[0] - pose.x)
            return heading_command(pose, velocity, heading, 1.0, self.limits, self.dt)
        if not self.recover:
            return self._local_step(t, pose, velocity, goal, sensed)
        planner = self.planner
        if isinstance(planner, ApfPlanner) and planner.plain and not self.gave_up:
            return self._compiled_step(t, pose, velocity, goal, sensed, planner)
        if self._check_stall(t, pose):
            self.emit(EventKind.STALLED, t, {"window_s": STALL_WINDOW})
            self._recover(t, pose, goal, "stall", sensed.points)
        elif (
            sensed.fresh
            and t - self._last_replan >= REPLAN_INTERVAL
            and self._blocked(sensed.points)
        ):
            self._plan(t, pose, goal, "blocked", sensed.points)
        if self.gave_up:
            return STOP
        return self._local_step(t, pose, velocity, goal, sensed)

    def _routed_step(self, t: float, pose: Pose2D, velocity: Command, sensed: Sensed) -> Command:
        """Drive along the corridor the coordinator cleared, to its end; a local planner
        that gives up starts again (the coordinator, not the robot, finds other ways).

        The corridor runs between place centres the roadmap keeps clear of every mapped
        obstacle, so the potential field is repelled only by what the map does not hold
        (people, forklifts, things left on the floor, other robots). Repelled by shelves and
        walls too, robots at stations by a wall fell into the field's local minima, and its
        escape modes drove them off their lanes into places other robots held (150 robots
        on warehouse_shift: 116 orders in 4 minutes against 147 without). Blind to other
        robots, the field left braking for the robot ahead to the safety layer, which then
        stopped robots 1.3 to 3 times as often, and the fleet served 19 to 40 % fewer
        orders (warehouse_shift, 50 to 100 robots, 600 s)."""
        self.holding = False
        if self.path is None or not self.planning:
            return STOP
        end = (float(self.path[-1][0]), float(self.path[-1][1]))
        cmd = self._local_step(
            t, pose, velocity, end, sensed.only(self._unmapped_mask(sensed)), routed=True
        )
        return cmd

    def _compiled_step(
        self, t: float, pose: Pose2D, velocity: Command, goal: tuple[float, float],
        sensed: Sensed, planner: ApfPlanner,
    ) -> Command:  # fmt: skip
        """:meth:`act`'s stall watch, blocked check and plain APF step in one compiled call
        (:mod:`runner.policy.pilot_tick`); what it stops at goes on as :meth:`act` would."""
        if self.map_cells is None:
            self.map_cells = MapCells.of(self.world)
        m, c, tr = self.map_cells, planner.compiled, self.tracker
        path, arc, progress = (tr.path, tr.arc, tr.state) if tr is not None else _NO_PATH
        lookahead, reach = (tr.lookahead, tr.window) if tr is not None else (1.0, 1.0)
        t0 = time.perf_counter()
        code, a, b = pilot_tick_kernel(
            t, pose.x, pose.y, pose.yaw, velocity.v, velocity.omega, goal[0], goal[1],
            sensed.points, sensed.clusters, sensed.fresh, self._last_replan, self._rules,
            self._history.rows, self._history.meta, m.mapped, m.origin[0], m.origin[1],
            m.resolution, tr is not None, path, arc, progress, lookahead, reach,
            c.params, c.limits, c.dt, c.watch, c.window.rows, c.window.meta, c.force,
        )  # fmt: skip
        if code == DRIVE:
            self.timings.append(("local", time.perf_counter() - t0))
            self.stalled = False
            return Command(a, b)
        if code == ROOM:
            for window in (self._history, c.window):
                if window.full:
                    window.grow()
            return self._compiled_step(t, pose, velocity, goal, sensed, planner)
        self.stalled = code == STALLED
        if code == STALLED:
            self.emit(EventKind.STALLED, t, {"window_s": STALL_WINDOW})
            self._recover(t, pose, goal, "stall", sensed.points)
        elif code == BLOCKED:
            self._plan(t, pose, goal, "blocked", sensed.points)
        if code in (STALLED, BLOCKED):
            return STOP if self.gave_up else self._local_step(t, pose, velocity, goal, sensed)
        obs = LocalObservation(
            t, pose, velocity, (a, b), goal, sensed.points, sensed.clusters, self.bounds
        )
        events: list[LocalEvent] = []
        cmd = planner.after_plain(obs, code, events)
        self.timings.append(("local", time.perf_counter() - t0))
        return self._after_local(t, pose, goal, sensed, cmd, events, False)

    def _local_step(
        self, t: float, pose: Pose2D, velocity: Command, goal: tuple[float, float],
        sensed: Sensed, routed: bool = False,
    ) -> Command:  # fmt: skip
        """The local planner's command toward the lookahead point; its events logged."""
        target = goal if self.tracker is None else self.tracker.target((pose.x, pose.y))
        obs = LocalObservation(
            t, pose, velocity, target, goal, sensed.points, sensed.clusters, self.bounds
        )
        t0 = time.perf_counter()
        cmd, events = self.planner.step(obs)
        self.timings.append(("local", time.perf_counter() - t0))
        return self._after_local(t, pose, goal, sensed, cmd, events, routed)

    def _after_local(
        self, t: float, pose: Pose2D, goal: tuple[float, float], sensed: Sensed, cmd: Command,
        events: list[LocalEvent], routed: bool,
    ) -> Command:  # fmt: skip
        """The local planner's events logged; a goal reached stops the robot, a planner
        that gave up starts a recovery (or, routed, starts again)."""
        gave_up = False
        for e in events:
            if e.kind == EventKind.GOAL_REACHED:
                continue  # the environment says when a task is done
            if e.kind == EventKind.GAVE_UP:
                gave_up = True
                self.emit(EventKind.GAVE_UP, t, {k: float(v) for k, v in e.detail.items()})
            else:
                self.events.append(RobotEvent(e.kind, self.robot, e.time, e.position, e.detail))
        if any(e.kind == EventKind.GOAL_REACHED for e in events):
            return STOP
        if gave_up and routed:
            self.planner.reset(self.path)
            return STOP
        if gave_up:
            self._recover(t, pose, goal, "gave_up", sensed.points)
            return STOP
        return cmd


_NO_PATH = (np.zeros((1, 2)), np.zeros(1), np.zeros(1))
