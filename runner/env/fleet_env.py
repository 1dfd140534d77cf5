"""The fleet environment: one warehouse episode behind PettingZoo's parallel API.

``reset`` puts the scenario's robots and moving obstacles on the floor; every ``step``
takes one ``(v, omega)`` command per robot, holds it within the robot's acceleration limits
for one control tick, moves people and forklifts along their routes, lets FCL judge every
contact and clearance, advances each robot's task queue when it stands on its goal, and
returns what each robot senses. Time is simulation time, so a scenario and seed fix every
observation. The planner stack (:mod:`runner.policy`), `aisle run`, `aisle local` and RL
users all drive robots through this one loop.

A scenario with orders is lifelong: the environment's shift (:mod:`runner.env.work`)
releases orders, gives them to idle robots and sends idle robots to park; robots stay on
when their queues run out, and those still on at the time limit end with ``shift_end``.
"""

from __future__ import annotations

import functools
import math
import time
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any, ClassVar

import numpy as np
from gymnasium import spaces
from pettingzoo import ParallelEnv

from planners.local_types import STOP, Command
from planners.outcomes import Outcome
from robots.kinematics import UnicycleLimits, integrate, limit_command, wrap_angle
from robots.lidar import Scan
from robots.spec import get_spec
from runner.env.backends import BACKENDS, Backend, BackendName, PybulletBackend, make_backend
from runner.env.checks import check_fleet, positions
from runner.env.movers import Movers, mover_radius
from runner.env.orders import OrderBook
from runner.env.render import top_down
from runner.env.spaces import action_space, observation_space
from runner.env.state import RobotEvent, RobotState
from runner.env.tasks import task_queue
from runner.env.timing import StageTimes
from runner.env.work import Shift
from runner.scenarios import load
from runner.sim import DriveMode, Sim
from worlds.collision import CollisionScene
from worlds.errors import AisleError
from worlds.scenario import MovingObstacle, RobotConfig, Scenario
from worlds.world import World, build_world

#: A robot whose centre is this close (m) to its task's point has done the task (the local
#: planners' own arrival distance, so they and the environment agree on when).
GOAL_TOLERANCE = 0.2
#: Rewards: per metre of progress toward the current goal, per task done, per collision.
REWARD_PROGRESS = 1.0
REWARD_TASK = 10.0
PENALTY_COLLISION = 100.0
#: Sim time is compared with the limit to this slack, so float steps do not add a tick.
TIME_SLACK = 1e-9

#: Outcomes of robots the time limit ended (truncated, not terminated).
_TIME_UP = (Outcome.TIMEOUT, Outcome.SHIFT_END)

#: The columns of the fleet array in every robot's info: pose, speed, disc radius, whether
#: the robot is on the floor (it has not left) and whether it still runs.
FLEET_COLUMNS = ("x", "y", "yaw", "v", "radius", "on_floor", "active")

_EMPTY_SCAN = Scan(np.empty(0), np.empty(0), np.empty((0, 2)), np.empty(0, dtype=np.int64))


class EnvError(AisleError):
    """The environment was used out of order or given an impossible command."""


def as_world(scenario: World | Scenario | str | Path) -> World:
    """A built world from a world, a scenario, a scenario file or a shipped name."""
    if isinstance(scenario, World):
        return scenario
    if isinstance(scenario, Scenario):
        return build_world(scenario)
    return load(scenario)


class FleetEnv(ParallelEnv):
    """A scenario's fleet as a PettingZoo parallel environment; agents are robot ids."""

    metadata: ClassVar[dict[str, Any]] = {
        "name": "aisle_fleet_v0",
        "render_modes": ["rgb_array"],
        "render_fps": 10,
    }

    def __init__(
        self,
        scenario: World | Scenario | str | Path,
        backend: BackendName = "pybullet",
        *,
        robots: Sequence[RobotConfig] | None = None,
        moving: Sequence[MovingObstacle] | None = None,
        max_time: float | None = None,
        drive: DriveMode = "kinematic",
        gui: bool = False,
        scan_every: int | None = None,
        goal_tolerance: float = GOAL_TOLERANCE,
        render_mode: str | None = None,
    ) -> None:
        """``robots`` and ``moving`` replace the scenario's own; ``scan_every`` (ticks)
        overrides each lidar's own rate; the world is built once and shared by every
        episode of this environment."""
        if backend not in BACKENDS:
            raise EnvError(f"unknown backend {backend!r} (known: {', '.join(BACKENDS)})")
        if backend == "planar" and (drive != "kinematic" or gui):
            raise EnvError("the planar backend runs the kinematic drive only, without a GUI")
        self.world = as_world(scenario)
        sc = self.world.scenario
        self.backend_name: BackendName = backend
        self.drive: DriveMode = drive
        self.gui = gui
        self.robot_configs = tuple(sc.robots if robots is None else robots)
        self.moving = tuple(sc.moving if moving is None else moving)
        settings = sc.episode
        self.dt = 1.0 / settings.control_rate
        self.physics_dt = settings.physics_dt
        self.substeps = max(1, round(self.dt / settings.physics_dt))
        self.max_time = settings.max_time if max_time is None else float(max_time)
        #: What a robot does with nothing to do. With fixed task queues ``park`` is ``stay``
        #: once the robot has ended; parking is for idle robots of lifelong episodes.
        self.on_done = settings.on_done
        #: Orders give the robots work all episode long (the scenario has ``orders``).
        self.lifelong = sc.lifelong
        self._shift = Shift(self.world, self.on_done, goal_tolerance) if sc.lifelong else None
        self.goal_tolerance = float(goal_tolerance)
        if render_mode not in (None, *self.metadata["render_modes"]):
            raise EnvError(f"render_mode must be one of {self.metadata['render_modes']}")
        self.render_mode = render_mode
        self.possible_agents = [r.id for r in self.robot_configs]
        self.agents: list[str] = []
        self._specs = {r.id: get_spec(r.spec) for r in self.robot_configs}
        self._scan_every = {
            rid: scan_every or max(1, round(settings.control_rate / spec.lidar.rate_hz))
            for rid, spec in self._specs.items()
        }
        self.seed = sc.seed
        self.np_random = np.random.default_rng(self.seed)
        self._backend: Backend | None = None
        self.states: tuple[RobotState, ...] = ()
        self._by_id: dict[str, RobotState] = {}
        self.timings = StageTimes()

    # ----------------------------------------------------------------- spaces
    @functools.cache  # noqa: B019 - one space object per agent, as asked
    def observation_space(self, agent: str) -> spaces.Dict:
        """What ``agent`` observes (the same object on every call)."""
        return observation_space(self._specs[agent], self.world.scenario.floor.size)

    @functools.cache  # noqa: B019 - one space object per agent, as asked
    def action_space(self, agent: str) -> spaces.Box:
        """How ``agent`` is commanded (the same object on every call)."""
        return action_space(self._specs[agent])

    # ----------------------------------------------------------------- episode
    @property
    def time(self) -> float:
        """Simulation seconds since reset."""
        return self.tick * self.dt

    @property
    def sim(self) -> Sim | None:
        """The pybullet backend's simulation; None on the plane, before reset, once closed."""
        return self._backend.sim if isinstance(self._backend, PybulletBackend) else None

    @property
    def orders(self) -> OrderBook:
        """The episode's order book (empty when the episode is not lifelong)."""
        return self._shift.book if self._shift is not None else OrderBook()

    @property
    def fleet_events(self) -> list[RobotEvent]:
        """Events of the fleet, not of one robot (``robot`` is FLEET_EVENT): orders released."""
        return self._shift.events if self._shift is not None else []

    def state_of(self, agent: str) -> RobotState:
        """The episode state of one robot (read it, do not change it)."""
        return self._by_id[agent]

    def reset(
        self, seed: int | None = None, options: Mapping[str, Any] | None = None
    ) -> tuple[dict[str, dict[str, np.ndarray]], dict[str, dict[str, Any]]]:
        """A new episode at t = 0: robots at their starts, movers at their first waypoints."""
        self.close()
        if seed is not None:
            self.seed = int(seed)
        self.np_random = np.random.default_rng(self.seed)
        self.timings = StageTimes()
        self.tick = 0
        sc = self.world.scenario
        self.states = tuple(
            RobotState(
                r, self._specs[r.id], UnicycleLimits.from_spec(self._specs[r.id]),
                task_queue(r, sc), r.start, lifelong=self.lifelong,
            )
            for r in self.robot_configs
        )  # fmt: skip
        self._by_id = {s.id: s for s in self.states}
        self._index = {s.id: i for i, s in enumerate(self.states)}
        self._radii = np.array([s.spec.radius for s in self.states])
        self._backend = make_backend(
            self.backend_name, self.world, self.physics_dt, self.drive, self.gui,
            list(self._specs.values()),
        )  # fmt: skip
        self.scene = CollisionScene(self.world.collision)
        for s in self.states:
            self._backend.add_robot(s.id, s.spec, s.pose)
            self.scene.add_robot(s.id, s.spec.footprint, s.pose.x, s.pose.y)
        self._movers = Movers(self.moving)
        self.mover_poses = self._movers.poses()
        for ob in self.moving:
            pose = self.mover_poses[ob.name]
            self._backend.add_mover(ob, pose)
            self.scene.add_moving(ob, pose.x, pose.y, pose.yaw)
        for s in self.states:
            if not s.tasks:
                s.end(Outcome.REACHED, 0.0)
        self.clearance = check_fleet(self.scene, self.states, sc.floor.size, 0.0)
        if self._shift is not None:
            self._shift.reset(self.states, self.seed, self.max_time)
        self._arrivals(0.0)
        self._work(0.0)
        self.scans = {s.id: _EMPTY_SCAN for s in self.states}
        self.fresh: set[str] = set()
        self._sense()
        self.agents = [s.id for s in self.states if s.active]
        ids = [s.id for s in self.states]
        return self._observations(ids), self._infos(ids)

    def retire(self, agent: str, outcome: Outcome = Outcome.STUCK) -> None:
        """End a robot now (its pilot gave up on it); it is terminated at the next step."""
        self._by_id[agent].end(outcome, self.time)

    def step(self, actions: Mapping[str, Any]) -> tuple[
        dict[str, dict[str, np.ndarray]], dict[str, float], dict[str, bool], dict[str, bool],
        dict[str, dict[str, Any]],
    ]:  # fmt: skip
        """One control tick: each running robot holds its command (STOP when it has none)."""
        if self._backend is None:
            raise EnvError("step() before reset()")
        live = [s for s in self.states if s.id in self.agents]
        before = {s.id: self._to_goal(s) for s in live}
        done_before = {s.id: len(s.task_times) for s in live}
        c0 = time.perf_counter()
        self._move(actions)
        self._backend.step(self.substeps)
        self.tick += 1
        t = self.time
        self._movers.advance(self.dt, positions(self.states), self._radii, self._braking())
        self.mover_poses = self._movers.poses()
        for name, pose in self.mover_poses.items():
            self._backend.set_mover_pose(name, pose)
            self.scene.set_moving_pose(name, pose.x, pose.y, pose.yaw)
        if self.drive == "wheels":
            for s in self.states:
                if not s.left:
                    s.pose, s.velocity = self._backend.robot_motion(s.id)
        c1 = time.perf_counter()
        self.clearance = check_fleet(self.scene, self.states, self.world.scenario.floor.size, t)
        self._arrivals(t)
        if t >= self.max_time - TIME_SLACK:
            for s in self.states:
                s.end(Outcome.SHIFT_END if self.lifelong else Outcome.TIMEOUT, t)
        else:
            self._work(t)
        c2 = time.perf_counter()
        self._sense()
        self._park()
        self.timings.physics += c1 - c0
        self.timings.checks += c2 - c1
        ids = [s.id for s in live]
        rewards = {
            s.id: self._reward(s, before[s.id], len(s.task_times) - done_before[s.id]) for s in live
        }
        terminations = {s.id: not s.active and s.outcome not in _TIME_UP for s in live}
        truncations = {s.id: s.outcome in _TIME_UP for s in live}
        self.agents = [s.id for s in self.states if s.active]
        return self._observations(ids), rewards, terminations, truncations, self._infos(ids)

    def _braking(self) -> np.ndarray:
        """(N,) how far (m) each robot needs to stop from its speed now (0 once ended)."""
        return np.array(
            [s.velocity.v**2 / (2.0 * s.spec.max_accel) if s.active else 0.0 for s in self.states]
        )

    def _move(self, actions: Mapping[str, Any]) -> None:
        """Every running robot's command, within its limits: the unicycle integrated and the
        body posed at rest (kinematic), or the wheel motors set (wheels)."""
        assert self._backend is not None
        for s in self.states:
            if not s.active:
                continue
            cmd = _command(s.id, actions.get(s.id))
            s.command = cmd
            s.velocity = limit_command(cmd, s.velocity, s.limits, self.dt)
            if self.drive == "wheels":
                self._backend.command_wheels(s.id, s.velocity)
            else:
                s.pose = integrate(s.pose, s.velocity, self.dt)
                self._backend.set_robot_pose(s.id, s.pose)

    def _park(self) -> None:
        """Stop the wheels of robots that ended (a motor keeps its last target), and take
        robots that are done off the floor when the scenario says they leave (after this
        tick's scans, which saw them still there). A robot that ended stays where it is
        under ``on_done: park`` (parking is for idle robots of lifelong episodes, which
        never end as reached and so never leave either)."""
        assert self._backend is not None
        for s in self.states:
            if s.active or s.parked:
                continue
            s.parked = True
            if self.on_done == "leave" and s.outcome is Outcome.REACHED:
                self._backend.remove_robot(s.id)
                s.left = True
            elif self.drive == "wheels":
                self._backend.command_wheels(s.id, STOP)

    def _arrivals(self, t: float) -> None:
        """A running robot standing on its goal has done that task (an order's pick or drop
        is booked too)."""
        for s in self.states:
            if s.active and s.goal is not None and self._to_goal(s) <= self.goal_tolerance:
                task = s.task_done(t)
                if self._shift is not None:
                    self._shift.arrived(s, task, t)

    def _work(self, t: float) -> None:
        """A lifelong episode's orders due by ``t`` released and handed out, idle robots
        sent to park (see :class:`runner.env.work.Shift`)."""
        if self._shift is not None:
            self._shift.release(t)
            self._shift.update(t, self.states)

    def _to_goal(self, s: RobotState) -> float:
        """Distance from the robot to its current goal (0 when it has none)."""
        goal = s.goal
        return 0.0 if goal is None else math.hypot(goal[0] - s.pose.x, goal[1] - s.pose.y)

    def _reward(self, s: RobotState, before: float, tasks_done: int) -> float:
        """Progress toward the goal, tasks done, and a penalty for a collision."""
        progress = before - self._to_goal(s) if tasks_done == 0 else before
        penalty = PENALTY_COLLISION if s.outcome is Outcome.COLLIDED else 0.0
        return REWARD_PROGRESS * progress + REWARD_TASK * tasks_done - penalty

    def _sense(self) -> None:
        """Scan with every running robot whose lidar is due (one batched call)."""
        assert self._backend is not None
        c0 = time.perf_counter()
        due = [s for s in self.states if s.active and self.tick % self._scan_every[s.id] == 0]
        self.fresh = {s.id for s in due}
        if due:
            got = self._backend.scan(
                [s.id for s in due], [s.spec for s in due], [s.pose for s in due]
            )
            for s, scan in zip(due, got, strict=True):
                self.scans[s.id] = scan
        self.timings.sensing += time.perf_counter() - c0

    def _observations(self, ids: Sequence[str]) -> dict[str, dict[str, np.ndarray]]:
        """Each listed robot's observation (see :func:`runner.env.spaces.observation_space`)."""
        out = {}
        for rid in ids:
            s = self._by_id[rid]
            goal = s.goal or (s.pose.x, s.pose.y)
            ranges = self.scans[rid].ranges
            beams = int(s.spec.lidar.beams)
            out[rid] = {
                "scan": np.minimum(ranges, s.spec.lidar.range) if len(ranges) == beams
                else np.full(beams, float(s.spec.lidar.range)),
                "pose": np.array([s.pose.x, s.pose.y, wrap_angle(s.pose.yaw)]),
                "velocity": np.array([s.velocity.v, s.velocity.omega]),
                "goal": np.array(goal, dtype=float),
            }  # fmt: skip
        return out

    def _infos(self, ids: Sequence[str]) -> dict[str, dict[str, Any]]:
        """What a planner needs beyond the observation: the scan's world points and beams,
        whether it is new this tick, the task queue's progress, the robot's status, what it
        works on and the order it holds (``""``: none), and the fleet as the robots share it
        (one array for all, see :data:`FLEET_COLUMNS`)."""
        t = self.time
        fleet = self._fleet()
        movers = self._mover_array()
        return {
            rid: {
                "time": t,
                "scan": self.scans[rid],
                "scan_fresh": rid in self.fresh,
                "task": self._by_id[rid].task_index,
                "tasks": len(self._by_id[rid].tasks),
                "status": self._by_id[rid].status,
                "work": self._by_id[rid].work,
                "order": self._by_id[rid].order,
                "fleet": fleet,
                "movers": movers,
                "index": self._index[rid],
            }
            for rid in ids
        }

    def _fleet(self) -> np.ndarray:
        """(N, 7) every robot in ``possible_agents`` order: see :data:`FLEET_COLUMNS`."""
        return np.array(
            [
                (s.pose.x, s.pose.y, s.pose.yaw, s.velocity.v, s.spec.radius, not s.left,
                 s.active)
                for s in self.states
            ],
            dtype=float,
        ).reshape(-1, len(FLEET_COLUMNS))  # fmt: skip

    def _mover_array(self) -> np.ndarray:
        """(M, 4) every person and forklift now: x, y, yaw and the radius covering it."""
        return np.array(
            [(p.x, p.y, p.yaw, mover_radius(ob))
             for ob, p in ((ob, self.mover_poses[ob.name]) for ob in self.moving)],
            dtype=float,
        ).reshape(-1, 4)  # fmt: skip

    def render(self) -> np.ndarray | None:
        """A top-down RGB picture of the floor (``render_mode="rgb_array"``), else None."""
        if self.render_mode != "rgb_array" or not self.states:
            return None
        return top_down(self.world, self.states, self.mover_poses, self.moving)

    def close(self) -> None:
        """Release the backend (PyBullet's client); the world stays for the next reset."""
        if self._backend is not None:
            self._backend.close()
            self._backend = None


def _command(agent: str, action: Any) -> Command:
    """An action as a finite Command; STOP for a robot given none."""
    if action is None:
        return STOP
    if isinstance(action, Command):
        cmd = action
    else:
        a = np.asarray(action, dtype=float).reshape(-1)
        if a.shape != (2,):
            raise EnvError(f"robot {agent!r}: an action is (v, omega), got shape {a.shape}")
        cmd = Command(float(a[0]), float(a[1]))
    if not (math.isfinite(cmd.v) and math.isfinite(cmd.omega)):
        raise EnvError(f"robot {agent!r}: the command must be finite, got {cmd}")
    return cmd
