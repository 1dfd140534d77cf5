"""The planner stack as a fleet policy: observations in, one command per robot out.

Each robot has a pilot (its improved-A* route and local planner, see
:mod:`runner.policy.pilot`); over the fleet, a coordinator (:mod:`planners.coordination`)
says who waits and, for ``pibt``, which places each robot is cleared through; a wait-for
graph over both the coordinator's and the safety layer's reasons reports deadlocks. The
stack reads only what :class:`runner.env.FleetEnv` observes and reports, plus the world's
map.

In a lifelong episode a robot's task queue grows as orders come: new work always arrives
under a new task index in the environment's info, and a pilot plans whenever the index
changes. An idle robot (info ``work`` is ``idle``) has nothing to plan for: it stands
still, and its pilot does not run (so standing idle is no stall), unless the coordinator
routes it (PIBT moves idle robots out of the way).
"""

from __future__ import annotations

import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from planners import grid_search, safety, smoothing
from planners.coordination import CoordinationStep, Coordinator, FleetView, make_coordinator
from planners.coordination.base import NOBODY
from planners.coordination.waitfor import DeadlockWatch
from planners.local_registry import make_local_planner, warm_up_local_planner
from planners.local_types import STOP, Command
from planners.outcomes import EventKind
from planners.registry import make_planner
from planners.safety import FleetSafety, SafetyLayer, SafetyMap, SafetyParams, verdict_of
from robots.kinematics import UnicycleLimits
from robots.spec import get_spec
from runner.env import FleetEnv
from runner.env.backends import lidar_for
from runner.policy import pilot_tick
from runner.policy.pilot import RobotPilot, Sensed
from runner.policy.pilot_tick import MapCells
from worlds.roadmap import PLACE_MARGIN, Roadmap, build_roadmap
from worlds.scenario import PlannerChoice, Pose2D
from worlds.world import World

#: Potential-field robots in a fleet brake for things coming at them this fast (m/s).
FLEET_APPROACH_SPEED = 1.0
#: How close (m) a robot the coordinator routes drives to the end of its corridor.
ROUTED_GOAL_TOLERANCE = 0.05
#: A robot the safety layer stopped waits for the nearest robot ahead within this surface
#: gap (m), for the wait-for graph.
SAFETY_WAIT_GAP = 1.0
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
    #: Coordination between robots; off, robots meet as obstacles (coordinator ``none``).
    traffic: bool = True
    #: The coordinator by name (planners.coordination); None keeps the scenario's.
    coordination: str | None = None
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
        cells = MapCells.of(env.world)
        self.coordination = self._coordination_name(sc.coordination)
        routed = self.coordination == "pibt"
        for robot, rng in zip(env.robot_configs, rngs, strict=True):
            spec = get_spec(robot.spec)
            choice = self._choice(robot.planner or sc.planner, routed)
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
                map_cells=cells,
            )  # fmt: skip
        self.safety: dict[str, SafetyLayer] = {}
        if options.safety:
            shared = SafetyMap(lidar_for(env.world).segments)
            self.safety = {
                rid: SafetyLayer(p.spec.radius, p.limits, env.dt, SafetyParams(), shared)
                for rid, p in self.pilots.items()
            }
        self._fleet_safety = FleetSafety(list(self.safety.values())) if self.safety else None
        #: Each robot's last scan and what it sensed in it (see :meth:`_sensed`).
        self._scans: dict[str, tuple[object, Sensed]] = {}
        self._last_intervention: dict[str, EventKind | None] = dict.fromkeys(self.ids)
        #: What each robot works on, from the environment's last info (see ``mode``).
        self._work: dict[str, str] = dict.fromkeys(self.ids, "task")
        #: Wall seconds the safety layers and the coordinator have taken, for the
        #: benchmark's breakdown.
        self.safety_seconds = 0.0
        self.coordination_seconds = 0.0
        self._radii = np.array([p.spec.radius for p in self.pilots.values()])
        self._accels = np.array([p.spec.max_accel for p in self.pilots.values()])
        self._index = {rid: i for i, rid in enumerate(self.ids)}
        self.roadmap = (
            fleet_roadmap(env.world, self._radii) if self.coordination == "pibt" else None
        )
        self.coordinator: Coordinator = make_coordinator(
            self.coordination, env.dt, self.roadmap, coordinator_generator(sc.seed)
        )
        for p in self.pilots.values():
            p.routed = routed
        self.watch = DeadlockWatch(len(self.ids), self.ids)
        self._stopped: set[str] = set()
        self._started = False

    @property
    def deadlocks(self) -> int:
        """Deadlocks the wait-for graph reported so far."""
        return self.watch.deadlocks

    def _coordination_name(self, scenario: str) -> str:
        """The coordinator this fleet runs: the options' or the scenario's; a fleet of one
        robot needs none (it keeps its own global path)."""
        if not self.options.traffic or len(self.ids) < 2 or not self.options.planning:
            return "none"
        return self.options.coordination or scenario

    def _choice(self, scenario: PlannerChoice, routed: bool = False) -> PlannerChoice:
        """The planners a robot runs: the scenario's, with the options' overrides. A robot
        the coordinator routes drives onto each place's centre (so the places behind it
        come free), not just near it."""
        o = self.options
        local = o.local_planner or scenario.local_planner
        if o.local_params is not None:
            params = dict(o.local_params)
        else:
            params = dict(scenario.local_params) if o.local_planner is None else {}
        if local.startswith("apf") and o.approach_speed is not None:
            params = {"approach_speed": o.approach_speed, **params}
        if routed:
            params = {"goal_tolerance": ROUTED_GOAL_TOLERANCE, **params}
        glob = o.global_planner or scenario.global_planner
        gparams = dict(scenario.global_params) if o.global_planner is None else {}
        return PlannerChoice(glob, local, gparams, params)

    def warm_up(self) -> None:
        """Load every compiled kernel now, so none compiles inside a timed tick."""
        grid_search.warm_up()
        smoothing.warm_up()
        safety.warm_up()
        pilot_tick.warm_up()
        self.coordinator.warm_up()
        for name in {c.global_planner for c in self.choices.values()}:
            make_planner(name).warm_up()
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
        """Each observed robot's command for this tick: every pilot, then every safety layer
        in one call for the fleet."""
        self.begin_tick()
        live = [rid for rid in self.ids if rid in obs]
        if not live:
            return Decision({})
        t = float(infos[live[0]]["time"])
        fleet = infos[live[0]]["fleet"]
        view = self._view(t, obs, infos, fleet)
        plan = self._coordinate(view)
        actions: dict[str, Command] = {}
        give_up: list[str] = []
        guarded: list[tuple[str, list[float], Command, Sensed]] = []
        self._stopped.clear()
        waiting, replan, holds = plan.waiting, plan.replan, plan.hold
        for rid in live:
            i = self._index[rid]
            pilot, o, info = self.pilots[rid], obs[rid], infos[rid]
            work = self._work[rid] = str(info.get("work", "task"))
            if work == "idle" and not pilot.routed:
                pilot.holding = pilot.stalled = False
                actions[rid] = STOP
                continue
            state = o["pose"].tolist()
            pose = Pose2D(*state)
            vel = o["velocity"].tolist()
            velocity = Command(vel[0], vel[1])
            goal_xy = o["goal"].tolist()
            goal = (goal_xy[0], goal_xy[1])
            sensed = self._sensed(rid, info, int(pilot.spec.lidar.beams))
            pilot.waiting = bool(waiting[i]) if waiting is not None else False
            if replan[i]:
                pilot.find_another_way(t, pose, goal, sensed.points)
            cmd = pilot.act(t, pose, velocity, goal, int(info["task"]), sensed, bool(holds[i]))
            actions[rid] = cmd
            if rid in self.safety:
                guarded.append((rid, [*state, *vel], cmd, sensed))
            if pilot.gave_up:
                give_up.append(rid)
        if guarded:
            self._guard(t, guarded, fleet, actions)
        self._watch(t, view, plan.waits_for, fleet)
        return Decision(actions, give_up)

    def _sensed(self, rid: str, info: Mapping[str, Any], beams: int) -> Sensed:
        """What the robot senses: its scan clustered, once per scan (a scan that is not
        fresh is the one of an earlier tick)."""
        scan, fresh = info["scan"], bool(info["scan_fresh"])
        last = self._scans.get(rid)
        if last is not None and last[0] is scan and not fresh:
            seen = last[1]
            return seen if not seen.fresh else Sensed(seen.points, seen.clusters, False)
        sensed = Sensed.of(info, beams)
        self._scans[rid] = (scan, sensed)
        return sensed

    def _view(
        self, t: float, obs: Mapping[str, dict[str, np.ndarray]], infos: Mapping[str, Any],
        fleet: np.ndarray,
    ) -> FleetView:  # fmt: skip
        """The fleet as the coordinator reads it: the robots observed this tick are the
        active ones; a robot's goal is NaN when it has no task left."""
        n = len(self.ids)
        goals = np.full((n, 2), np.nan)
        active = np.zeros(n, dtype=bool)
        busy = np.zeros(n, dtype=bool)
        speed = fleet[:, 3].copy()
        for rid, o in obs.items():
            i = self._index[rid]
            info = infos[rid]
            active[i] = True
            speed[i] = float(o["velocity"][0])
            work = info.get("work", "task")
            if int(info["task"]) < int(info["tasks"]) and work != "idle":
                goals[i] = o["goal"]
                busy[i] = work in ("task", "order")
        movers = next(iter(infos.values())).get("movers", np.zeros((0, 4)))
        return FleetView(
            t, fleet[:, :2].copy(), fleet[:, 2].copy(), speed, self._radii, self._accels,
            active, fleet[:, 5] > 0, goals, busy, movers,
        )  # fmt: skip

    def _coordinate(self, view: FleetView) -> CoordinationStep:
        """The coordinator's decisions this tick (timed: the coordinator's cost); new
        corridors go to their pilots (their own planning)."""
        c0 = time.perf_counter()
        if not self._started:
            self.coordinator.reset(view)
            self._started = True
        plan = self.coordinator.step(view)
        self.coordination_seconds += time.perf_counter() - c0
        for i, corridor in plan.corridors.items():
            self.pilots[self.ids[i]].follow(corridor)
        return plan

    def _watch(self, t: float, view: FleetView, waits_for: np.ndarray, fleet: np.ndarray) -> None:
        """The wait-for graph: the coordinator's edges, then the safety layer's for robots
        it stopped; its reports become events of their robots."""
        waits = waits_for.copy()
        reasons = [self.coordination] * len(self.ids)
        for rid in self._stopped:
            i = self._index[rid]
            if waits[i] == NOBODY:
                waits[i] = self._ahead(i, fleet)
                reasons[i] = "safety"
        for e in self.watch.update(t, waits, reasons, view.xy, view.busy & view.active):
            self.pilots[self.ids[e.robot]].emit(e.kind, t, e.detail)

    def _ahead(self, i: int, fleet: np.ndarray) -> int:
        """The nearest robot in front of robot ``i`` within :data:`SAFETY_WAIT_GAP`."""
        d = fleet[:, :2] - fleet[i, :2]
        gap = np.hypot(d[:, 0], d[:, 1]) - fleet[:, 4] - fleet[i, 4]
        front = d[:, 0] * np.cos(fleet[i, 2]) + d[:, 1] * np.sin(fleet[i, 2]) > 0
        ok = front & (gap < SAFETY_WAIT_GAP) & (fleet[:, 5] > 0)
        ok[i] = False
        return int(np.where(ok, gap, np.inf).argmin()) if ok.any() else NOBODY

    def _guard(
        self, t: float, guarded: Sequence[tuple[str, list[float], Command, Sensed]],
        fleet: np.ndarray, actions: dict[str, Command],
    ) -> None:  # fmt: skip
        """Every guarded robot's command through its safety layer (one compiled call for
        the fleet); a new intervention is an event of its robot."""
        assert self._fleet_safety is not None
        c0 = time.perf_counter()
        rows = np.array([self._index[rid] for rid, _, _, _ in guarded], dtype=np.int64)
        states = np.array([[*state, cmd.v, cmd.omega] for _, state, cmd, _ in guarded])
        clouds = [sensed.points for _, _, _, sensed in guarded]
        offsets = np.zeros(len(clouds) + 1, dtype=np.int64)
        np.cumsum([len(c) for c in clouds], out=offsets[1:])
        points = np.concatenate(clouds) if offsets[-1] else np.empty((0, 2))
        out = self._fleet_safety.check(rows, states, points, offsets, fleet, NEIGHBOUR_RANGE)
        self.safety_seconds += time.perf_counter() - c0
        kinds = out[:, 0].tolist()
        for j, (rid, _, cmd, _) in enumerate(guarded):
            last = self._last_intervention[rid]
            if kinds[j] == 0:
                self._last_intervention[rid] = None
                continue
            verdict = verdict_of(cmd, out[j])
            if verdict.kind is EventKind.SAFETY_STOP:
                self._stopped.add(rid)
            if verdict.kind != last:
                detail = {"free_m": verdict.free, "asked_v": verdict.asked, "v": verdict.command.v}
                self.pilots[rid].emit(verdict.kind, t, detail)
            self._last_intervention[rid] = verdict.kind
            actions[rid] = verdict.command


def coordinator_generator(seed: int) -> np.random.Generator:
    """The coordinator's own generator (its tie-breaks), apart from every robot's."""
    return np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(1 << 20,)))


def fleet_roadmap(world: World, radii: np.ndarray) -> Roadmap:
    """The roadmap for the fleet's largest robot over the world's map."""
    r = float(np.max(radii)) if len(radii) else 0.3
    sc = world.scenario
    return build_roadmap(world.inflated_grid(r + PLACE_MARGIN), sc.floor.size, sc.stations, r)
