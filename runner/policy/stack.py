"""The planner stack as a fleet policy: observations in, one command per robot out.

Each robot has a pilot (its improved-A* route and local planner, see
:mod:`runner.policy.pilot`); over the fleet, the right-of-way rule says who gives way, and
pairs of stalled robots next to each other are logged as deadlocks. The stack reads only
what :class:`runner.env.FleetEnv` observes and reports, plus the world's map.

In a lifelong episode a robot's task queue grows as orders come: new work always arrives
under a new task index in the environment's info, and a pilot plans whenever the index
changes. An idle robot (info ``work`` is ``idle``) has nothing to plan for: it stands
still, and its pilot does not run (so standing idle is no stall).
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from planners import grid_search, safety, smoothing
from planners.local_registry import make_local_planner, warm_up_local_planner
from planners.local_types import STOP, Command
from planners.outcomes import EventKind
from planners.registry import make_planner
from planners.safety import SafetyLayer, SafetyMap, SafetyParams, bisectors
from planners.traffic import RightOfWay, TrafficParams
from robots.kinematics import UnicycleLimits
from robots.spec import get_spec
from runner.env import FleetEnv
from runner.env.backends import lidar_for
from runner.policy.pilot import RobotPilot, Sensed
from worlds.scenario import PlannerChoice, Pose2D

#: Potential-field robots in a fleet brake for things coming at them this fast (m/s).
FLEET_APPROACH_SPEED = 1.0
#: Two stalled robots whose surfaces are closer than this (m) are in a deadlock.
DEADLOCK_GAP = 1.0
#: Other robots within this (m, centre to centre) are checked by a robot's safety layer:
#: beyond the largest stopping reach of two robots (about 2 x 1.9 m for tuggers).
NEIGHBOUR_RANGE = 5.0


@dataclass(frozen=True)
class StackOptions:
    """Which planners every robot runs and which fleet rules apply; None keeps the
    scenario's own choice."""

    global_planner: str | None = None
    local_planner: str | None = None
    #: Local planner parameters; None takes the scenario's when its planner is kept.
    local_params: Mapping[str, object] | None = None
    #: Off, robots have no global path: the local planner heads straight for the goal.
    follow_path: bool = True
    #: Off, robots drive straight at their goals and avoid nothing (tests of collisions).
    planning: bool = True
    #: Right of way between robots (see planners.traffic); off, robots meet as obstacles.
    traffic: bool = True
    #: Off, each local planner runs alone: no stall watch or replans, and one that gives up
    #: ends its robot.
    recover: bool = True
    #: How fast (m/s) potential-field robots expect things to come at them; None keeps the
    #: planner's own default (still obstacles).
    approach_speed: float | None = FLEET_APPROACH_SPEED
    #: The safety layer between every local planner and the wheels (planners.safety); off,
    #: for studies of a planner's raw behaviour.
    safety: bool = True


@dataclass(frozen=True)
class Decision:
    """One tick of the stack: a command per running robot, and the robots it gives up on."""

    actions: dict[str, Command]
    give_up: list[str] = field(default_factory=list)


def robot_generators(seed: int, count: int) -> list[np.random.Generator]:
    """One generator per robot, split from the episode's seed."""
    return [np.random.default_rng(s) for s in np.random.SeedSequence(seed).spawn(count)]


class PlannerStack:
    """Every robot's pilot, and the rules between them."""

    def __init__(
        self, env: FleetEnv, options: StackOptions, rngs: Sequence[np.random.Generator]
    ) -> None:
        """Build each robot's planners from the scenario (or ``options``)."""
        sc = env.world.scenario
        self.ids = list(env.possible_agents)
        self.options = options
        self.choices: dict[str, PlannerChoice] = {}
        self.pilots: dict[str, RobotPilot] = {}
        bounds = (0.0, 0.0, *sc.floor.size)
        for robot, rng in zip(env.robot_configs, rngs, strict=True):
            spec = get_spec(robot.spec)
            choice = self._choice(robot.planner or sc.planner)
            # A bad global planner parameter is one clear error now, not a failed plan later.
            make_planner(choice.global_planner, **choice.global_params)
            self.choices[robot.id] = choice
            limits = UnicycleLimits.from_spec(spec)
            planner = make_local_planner(
                choice.local_planner, limits, env.dt, rng, spec.radius, **choice.local_params
            )
            self.pilots[robot.id] = RobotPilot(
                robot.id, spec, limits, planner, env.world, env.dt,
                choice.global_planner if options.follow_path else None,
                dict(choice.global_params), options.planning, options.recover, bounds,
            )  # fmt: skip
        self.safety: dict[str, SafetyLayer] = {}
        if options.safety:
            shared = SafetyMap(lidar_for(env.world).segments)
            self.safety = {
                rid: SafetyLayer(p.spec.radius, p.limits, env.dt, SafetyParams(), shared)
                for rid, p in self.pilots.items()
            }
        self._last_intervention: dict[str, EventKind | None] = dict.fromkeys(self.ids)
        #: What each robot works on, from the environment's last info (see ``mode``).
        self._work: dict[str, str] = dict.fromkeys(self.ids, "task")
        #: Wall seconds the safety layers have taken, for the benchmark's breakdown.
        self.safety_seconds = 0.0
        self._rule = RightOfWay(TrafficParams(), len(self.ids))
        self._radii = np.array([p.spec.radius for p in self.pilots.values()])
        self._accels = np.array([p.spec.max_accel for p in self.pilots.values()])
        self._seen: set[tuple[str, str]] = set()
        self.deadlocks = 0
        self._dt = env.dt

    def _choice(self, scenario: PlannerChoice) -> PlannerChoice:
        """The planners a robot runs: the scenario's, with the options' overrides."""
        o = self.options
        local = o.local_planner or scenario.local_planner
        if o.local_params is not None:
            params = dict(o.local_params)
        else:
            params = dict(scenario.local_params) if o.local_planner is None else {}
        if local.startswith("apf") and o.approach_speed is not None:
            params = {"approach_speed": o.approach_speed, **params}
        glob = o.global_planner or scenario.global_planner
        gparams = dict(scenario.global_params) if o.global_planner is None else {}
        return PlannerChoice(glob, local, gparams, params)

    def warm_up(self) -> None:
        """Load every compiled kernel now, so none compiles inside a timed tick."""
        grid_search.warm_up()
        smoothing.warm_up()
        safety.warm_up()
        seen = {(c.local_planner, p.spec.name): p for c, p in
                zip(self.choices.values(), self.pilots.values(), strict=True)}  # fmt: skip
        for (name, _), pilot in seen.items():
            warm_up_local_planner(name, pilot.limits, pilot.spec.radius)

    def mode(self, robot: str) -> str:
        """What a running robot is doing, for the log: ``idle`` with nothing to do, ``park``
        on its way to park (unless it gives way), else its pilot's mode."""
        pilot, work = self.pilots[robot], self._work[robot]
        if work == "idle" or (work == "park" and not pilot.holding):
            return work
        return pilot.mode

    def force(self, robot: str) -> tuple[float, float]:
        """The robot's local planner's last resultant force."""
        f = self.pilots[robot].planner.force
        return (float(f[0]), float(f[1]))

    def begin_tick(self) -> None:
        """Forget the last tick's planner timings and new paths (the log has read them)."""
        for p in self.pilots.values():
            p.timings.clear()
            p.new_path = False

    def act(self, obs: Mapping[str, dict[str, np.ndarray]], infos: Mapping[str, Any]) -> Decision:
        """Each observed robot's command for this tick."""
        self.begin_tick()
        live = [rid for rid in self.ids if rid in obs]
        if not live:
            return Decision({})
        t = float(infos[live[0]]["time"])
        poses = {rid: Pose2D(*(float(v) for v in obs[rid]["pose"])) for rid in live}
        self._find_deadlocks(poses, t)
        waits = self._waits(obs, poses, t)
        actions: dict[str, Command] = {}
        give_up: list[str] = []
        tired = self._tired()
        fleet = infos[live[0]]["fleet"]
        for rid in live:
            pilot, o, info = self.pilots[rid], obs[rid], infos[rid]
            self._work[rid] = str(info.get("work", "task"))
            if self._work[rid] == "idle":
                pilot.holding = pilot.stalled = False
                actions[rid] = STOP
                continue
            velocity = Command(float(o["velocity"][0]), float(o["velocity"][1]))
            goal = (float(o["goal"][0]), float(o["goal"][1]))
            sensed = Sensed.of(info, int(pilot.spec.lidar.beams))
            if rid in tired:
                pilot.find_another_way(t, poses[rid], goal, sensed.points)
            cmd = pilot.act(
                t, poses[rid], velocity, goal, int(info["task"]), sensed, waits.get(rid, False)
            )
            if rid in self.safety:
                cmd = self._guard(rid, t, poses[rid], velocity, cmd, sensed.points, fleet)
            actions[rid] = cmd
            if pilot.gave_up:
                give_up.append(rid)
        return Decision(actions, give_up)

    def _tired(self) -> set[str]:
        """The robots the right-of-way rule just let go after they ran out of patience."""
        tired = self._rule.tired
        if tired is None or not self.options.traffic:
            return set()
        return {rid for rid, flag in zip(self.ids, tired, strict=True) if flag}

    def _neighbours(self, rid: str, fleet: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The other robots on the floor near ``rid``: still ones as discs (x, y, r), moving
        ones as the bisectors both keep to (see planners.safety.bisectors)."""
        i = self.ids.index(rid)
        here = fleet[i, :2]
        near = np.hypot(fleet[:, 0] - here[0], fleet[:, 1] - here[1]) <= NEIGHBOUR_RANGE
        near &= fleet[:, 5] > 0
        near[i] = False
        still = near & (fleet[:, 6] == 0)
        moving = near & (fleet[:, 6] > 0)
        discs = fleet[still][:, [0, 1, 4]]
        return discs, bisectors(here, fleet[moving, :2])

    def _guard(
        self, rid: str, t: float, pose: Pose2D, velocity: Command, cmd: Command,
        points: np.ndarray, fleet: np.ndarray,
    ) -> Command:  # fmt: skip
        """The command through the robot's safety layer; a new intervention is an event."""
        c0 = time.perf_counter()
        discs, planes = self._neighbours(rid, fleet)
        verdict = self.safety[rid].check(pose, velocity, cmd, points, discs, planes)
        self.safety_seconds += time.perf_counter() - c0
        last = self._last_intervention[rid]
        if verdict.kind is not None and verdict.kind != last:
            detail = {"free_m": verdict.free, "asked_v": verdict.asked, "v": verdict.command.v}
            self.pilots[rid].emit(verdict.kind, t, detail)
        self._last_intervention[rid] = verdict.kind
        return verdict.command

    def _waits(
        self, obs: Mapping[str, dict[str, np.ndarray]], poses: Mapping[str, Pose2D], t: float
    ) -> dict[str, bool]:
        """Which observed robots give way this tick (see planners.traffic)."""
        if not self.options.traffic:
            return {}
        n = len(self.ids)
        xy, yaw, speed = np.zeros((n, 2)), np.zeros(n), np.zeros(n)
        active = np.zeros(n, dtype=bool)
        for i, rid in enumerate(self.ids):
            if rid in poses:
                p = poses[rid]
                xy[i], yaw[i], active[i] = (p.x, p.y), p.yaw, True
                speed[i] = float(obs[rid]["velocity"][0])
        wait = self._rule.waits(t, self._dt, xy, yaw, self._radii, active, speed, self._accels)
        return {rid: bool(w) for rid, w in zip(self.ids, wait, strict=True) if rid in poses}

    def _find_deadlocks(self, poses: Mapping[str, Pose2D], t: float) -> None:
        """Log each new pair of stalled robots next to each other as a deadlock."""
        for rid, p in poses.items():
            self.pilots[rid].position = (p.x, p.y)
        stalled = [rid for rid in self.ids if rid in poses and self.pilots[rid].stalled]
        for i, a in enumerate(stalled):
            for b in stalled[i + 1 :]:
                pa, pb = poses[a], poses[b]
                gap = math.hypot(pa.x - pb.x, pa.y - pb.y) - (
                    self.pilots[a].spec.radius + self.pilots[b].spec.radius
                )
                pair = (min(a, b), max(a, b))
                if gap < DEADLOCK_GAP and pair not in self._seen:
                    self._seen.add(pair)
                    self.deadlocks += 1
                    for x, y in ((a, b), (b, a)):
                        self.pilots[x].emit(EventKind.DEADLOCK, t, {"with": y, "gap_m": gap})
