"""What an episode writes to its MCAP log, tick by tick, through the recorder.

The scenario file is attached and the run's metadata written first; then the scene once,
every control tick the fleet state, at the view rate the frame transforms and each robot's
newest scan, paths when a robot (re)plans, events as they happen, planning wall times on
their own topic, and the summary at the end. The detail (:data:`worlds.scenario.LogDetail`)
leaves topics out: ``fleet`` the per-robot view topics (scans, paths), ``summary`` all but the
events and the summary. The log only reads the environment's and the stack's state. With no
output path nothing is written (the episode still runs), so tests and benchmarks can measure
with and without it.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path
from types import TracebackType

from planners.episode_metrics import FleetMetrics, RobotMetrics
from runner.env import FleetEnv
from runner.env.state import RobotEvent
from runner.log import messages, topics
from runner.log.metadata import run_metadata
from runner.log.recorder import Recorder
from runner.log.scene import initial_scene, scene_update
from runner.policy.stack import PlannerStack
from worlds.scenario import LogDetail

#: The Foxglove view (/tf and the scans) is written at up to this rate (Hz): enough to watch
#: (Foxglove interpolates the frames between transforms), a quarter of the 20 Hz control
#: loop's messages and half a 10 Hz lidar's; /aisle/state keeps every tick.
VIEW_RATE_HZ = 5.0
#: Chunks of up to 1 MiB compress about 10 % smaller than 128 KiB ones; closing each after at
#: most 4 s of sim time keeps what a SIGKILL can lose to 4 s of the episode, whatever the fleet.
CHUNK_SIZE = 1024 * 1024
CHUNK_SECONDS = 4.0

#: The topics each detail leaves out (per-robot topics by their pattern).
OMITTED: dict[str, frozenset[str]] = {
    "full": frozenset(),
    "fleet": frozenset({topics.ROBOT_SCAN, topics.ROBOT_PATH}),
    "summary": frozenset({topics.ROBOT_SCAN, topics.ROBOT_PATH, topics.SCENE, topics.TF,
                          topics.STATE, topics.TIMING}),
}  # fmt: skip


def ns(t: float) -> int:
    """Simulation seconds as integer nanoseconds (the log's time)."""
    return round(t * 1e9)


class EpisodeLog:
    """The episode's log writer; a no-op when ``path`` is None."""

    def __init__(
        self,
        path: Path | None,
        env: FleetEnv,
        stack: PlannerStack,
        scenario_text: str = "",
        detail: LogDetail = "full",
    ) -> None:
        """Open the file and write the attachment and metadata (nothing else yet)."""
        if detail not in OMITTED:
            raise ValueError(f"log detail {detail!r} is not one of {', '.join(OMITTED)}")
        self.detail = detail
        self._omit = OMITTED[detail]
        self._env = env
        self._stack = stack
        self._ids = list(env.possible_agents)
        self._rec: Recorder | None = None
        #: Ticks logged so far (counted without a file too).
        self.ticks = 0
        #: Events already written, per robot: (from the environment, from the pilot).
        self._written = {rid: (0, 0) for rid in self._ids}
        #: Fleet events (orders released) already written.
        self._fleet_written = 0
        self._gone: set[str] = set()
        self._scan_topics = {rid: topics.scan_topic(rid) for rid in self._ids}
        self._view_every = max(1, round(1.0 / (env.dt * VIEW_RATE_HZ)))
        #: When each robot's scan was last written (sim ns), for the view rate.
        self._scan_ns: dict[str, int] = {}
        self._scan_period_ns = round(1e9 / VIEW_RATE_HZ)
        if path is None:
            return
        self._rec = Recorder(
            path, chunk_size=CHUNK_SIZE, chunk_seconds=CHUNK_SECONDS, overwrite=True
        )
        self._rec.metadata(topics.METADATA_NAME, self._metadata())
        if scenario_text:
            self._rec.attach(
                topics.SCENARIO_ATTACHMENT,
                scenario_text.encode("utf-8"),
                topics.SCENARIO_MEDIA_TYPE,
            )

    def _metadata(self) -> dict[str, str]:
        """Seed, planners, timing and each robot's spec and tasks."""
        env = self._env
        meta = run_metadata(env.seed, env.world.scenario.name, self._stack.choices)
        meta.update(
            log_detail=self.detail,
            control_dt=repr(env.dt),
            max_time=repr(float(env.max_time)),
            floor=json.dumps(list(env.world.scenario.floor.size)),
            robots=json.dumps(
                {
                    s.id: {
                        "spec": s.spec.name,
                        "radius": s.spec.radius,
                        "tasks": [[t.name, list(t.point)] for t in s.tasks],
                    }
                    for s in env.states
                }
            ),
        )
        return meta

    def __enter__(self) -> EpisodeLog:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()

    def close(self) -> None:
        """Finish the file (its summary and index), whatever happened."""
        if self._rec is not None:
            self._rec.close()

    @property
    def messages(self) -> int:
        """Messages written so far."""
        return self._rec.stats.messages if self._rec is not None else 0

    @property
    def write_seconds(self) -> float:
        """Wall time spent inside the recorder's writes."""
        return self._rec.stats.write_seconds if self._rec is not None else 0.0

    # ----------------------------------------------------------------- per tick
    def start(self) -> None:
        """The scene at t = 0, then the first tick."""
        if self._rec is not None and topics.SCENE not in self._omit:
            w = self._env.world
            robots = {s.id: (s.spec.radius, s.spec.height) for s in self._env.states}
            scene = initial_scene(0, w.scenario.obstacles, robots, self._env.moving, w.meshes)
            self._rec.write(topics.SCENE, 0, scene)
        self.tick()

    def tick(self) -> None:
        """The fleet state, transforms and poses now, and whatever happened since."""
        self.ticks += 1
        if self._rec is None:
            return
        t_ns = ns(self._env.time)
        omit = self._omit
        if topics.STATE not in omit:
            self._state(t_ns)
        if topics.TF not in omit and (self.ticks - 1) % self._view_every == 0:
            self._view(t_ns)
        if topics.SCENE not in omit:
            self._left(t_ns)
        if topics.ROBOT_SCAN not in omit:
            self._scans(t_ns)
        self._paths_and_events(t_ns)
        if topics.TIMING not in omit:
            self._timings(t_ns)

    def _state(self, t_ns: int) -> None:
        """Every robot's pose, motion, command, mode, force and clearance; every mover."""
        assert self._rec is not None
        env, stack, states = self._env, self._stack, self._env.states
        modes = [stack.mode(s.id) if s.active else s.status for s in states]
        movers = env.mover_poses
        view = {}
        if (self.ticks - 1) % self._view_every == 0:
            forces = [stack.force(s.id) for s in states]
            view = dict(
                yaw=[s.pose.yaw for s in states],
                omega=[s.velocity.omega for s in states],
                cmd_v=[s.command.v for s in states],
                cmd_omega=[s.command.omega for s in states],
                force_x=[f[0] for f in forces],
                force_y=[f[1] for f in forces],
            )
        state = messages.fleet_state(
            t_ns,
            self._ids,
            x=[s.pose.x for s in states],
            y=[s.pose.y for s in states],
            v=[s.velocity.v for s in states],
            mode=modes,
            clearance=[float(g) for g in env.clearance],
            obstacles=list(movers),
            obstacle_x=[p.x for p in movers.values()],
            obstacle_y=[p.y for p in movers.values()],
            obstacle_yaw=[p.yaw for p in movers.values()],
            **view,
        )
        self._rec.write(topics.STATE, t_ns, state)

    def _view(self, t_ns: int) -> None:
        """The Foxglove view: the frame transforms of every robot and mover (each robot's
        pose is there and, exact, in the fleet state, so it has no topic of its own)."""
        assert self._rec is not None
        frames = {s.id: (s.pose.x, s.pose.y, s.pose.yaw) for s in self._env.states}
        frames.update({name: (p.x, p.y, p.yaw) for name, p in self._env.mover_poses.items()})
        self._rec.write(topics.TF, t_ns, messages.frame_transforms(t_ns, frames))

    def _left(self, t_ns: int) -> None:
        """Robots that left the floor disappear from the 3-D scene."""
        assert self._rec is not None
        gone = [s.id for s in self._env.states if s.left and s.id not in self._gone]
        if gone:
            self._gone.update(gone)
            self._rec.write(topics.SCENE, t_ns, scene_update(t_ns, deleted_ids=gone))

    def _scans(self, t_ns: int) -> None:
        """The sweeps made this tick, each in its robot's frame, at most one a robot per view
        period (a 10 Hz lidar's every other sweep at the 5 Hz view rate)."""
        assert self._rec is not None
        due = t_ns - self._scan_period_ns + self._scan_period_ns // 10
        for rid in self._ids:
            if rid in self._env.fresh and self._scan_ns.get(rid, -self._scan_period_ns) <= due:
                self._scan_ns[rid] = t_ns
                scan = self._env.scans[rid]
                msg = messages.laser_scan(t_ns, rid, scan.ranges, float(scan.angles[0]))
                self._rec.write(self._scan_topics[rid], t_ns, msg)

    def _paths_and_events(self, t_ns: int) -> None:
        """New global paths, and every event since the last tick (the fleet's last)."""
        assert self._rec is not None
        for s in self._env.states:
            pilot = self._stack.pilots[s.id]
            if pilot.new_path and pilot.path is not None and topics.ROBOT_PATH not in self._omit:
                self._rec.write(
                    topics.path_topic(s.id), t_ns, messages.poses_in_frame(t_ns, pilot.path)
                )
            done_env, done_pilot = self._written[s.id]
            if len(s.events) != done_env or len(pilot.events) != done_pilot:
                self._events([*s.events[done_env:], *pilot.events[done_pilot:]])
                self._written[s.id] = (len(s.events), len(pilot.events))
        fleet = self._env.fleet_events
        self._events(fleet[self._fleet_written :])
        self._fleet_written = len(fleet)

    def _events(self, events: Sequence[RobotEvent]) -> None:
        """Events on the events topic and, as text, on the log topic."""
        assert self._rec is not None
        for e in events:
            e_ns = ns(e.time)
            msg = messages.event(e_ns, e.kind, e.robot, e.position[0], e.position[1], e.detail)
            self._rec.write(topics.EVENTS, e_ns, msg)
            self._rec.write(topics.EVENTS_LOG, e_ns, messages.event_log(msg))

    def _timings(self, t_ns: int) -> None:
        """This tick's planner calls, one message per planner layer."""
        assert self._rec is not None
        pilots = self._stack.pilots
        for kind in topics.TIMING_KINDS:
            calls = [(rid, sec) for rid in self._ids for k, sec in pilots[rid].timings if k == kind]
            if calls:
                robots, seconds = zip(*calls, strict=True)
                self._rec.write(topics.TIMING, t_ns, messages.timing(t_ns, kind, robots, seconds))

    def finish(
        self, t: float, robots: Sequence[RobotMetrics], fleet: FleetMetrics, interrupted: bool
    ) -> None:
        """The episode summary, as the runner measured it live."""
        if self._rec is not None:
            t_ns = ns(t)
            self._rec.write(
                topics.SUMMARY, t_ns, messages.summary(t_ns, robots, fleet, interrupted)
            )
