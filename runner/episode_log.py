"""What an episode writes to its MCAP log, tick by tick, through the recorder.

The scenario file is attached and the run's metadata written first; then the scene once,
and every control tick the fleet state, the frame transforms and a pose per robot; scans
when a robot's lidar fires, paths when a robot (re)plans, events as they happen, planning
wall times on their own topic, and the summary at the end. With no output path nothing is
written (the episode still runs), so tests and benchmarks can measure with and without it.
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from pathlib import Path
from types import TracebackType

from planners.episode_metrics import FleetMetrics, RobotMetrics
from robots.lidar import Scan
from runner.agent import RobotAgent
from runner.log import messages, topics
from runner.log.metadata import run_metadata
from runner.log.recorder import Recorder
from runner.log.scene import initial_scene, scene_update
from worlds.scenario import PlannerChoice, Pose2D
from worlds.world import World

#: The Foxglove view (/tf and each robot's pose) is written at up to this rate (Hz): smooth
#: to watch, and half the messages of a 20 Hz control loop; /aisle/state keeps every tick.
VIEW_RATE_HZ = 10.0


def ns(t: float) -> int:
    """Simulation seconds as integer nanoseconds (the log's time)."""
    return round(t * 1e9)


class EpisodeLog:
    """The episode's log writer; a no-op when ``path`` is None."""

    def __init__(
        self,
        path: Path | None,
        world: World,
        agents: Sequence[RobotAgent],
        seed: int,
        planners: Mapping[str, PlannerChoice],
        scenario_text: str,
        dt: float,
        max_time: float,
    ) -> None:
        """Open the file and write the attachment and metadata (nothing else yet)."""
        self._world = world
        self._agents = list(agents)
        self._ids = [a.id for a in agents]
        self._rec: Recorder | None = None
        #: Ticks logged so far (counted without a file too).
        self.ticks = 0
        self._view_every = max(1, round(1.0 / (dt * VIEW_RATE_HZ)))
        if path is None:
            return
        self._rec = Recorder(path, overwrite=True)
        meta = run_metadata(seed, world.scenario.name, planners)
        meta.update(
            control_dt=repr(dt),
            max_time=repr(float(max_time)),
            floor=json.dumps(list(world.scenario.floor.size)),
            robots=json.dumps(
                {
                    a.id: {
                        "spec": a.spec.name,
                        "radius": a.spec.radius,
                        "tasks": [[t.name, list(t.point)] for t in a.tasks],
                    }
                    for a in agents
                }
            ),
        )
        self._rec.metadata(topics.METADATA_NAME, meta)
        if scenario_text:
            self._rec.attach(
                topics.SCENARIO_ATTACHMENT,
                scenario_text.encode("utf-8"),
                topics.SCENARIO_MEDIA_TYPE,
            )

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
    def start(self, movers: Mapping[str, Pose2D], clearance: Sequence[float]) -> None:
        """The scene at t = 0, then the first tick."""
        if self._rec is None:
            return
        w = self._world
        robots = {a.id: (a.spec.radius, a.spec.height) for a in self._agents}
        scene = initial_scene(0, w.scenario.obstacles, robots, w.scenario.moving, w.meshes)
        self._rec.write(topics.SCENE, 0, scene)
        self.tick(0.0, movers, clearance)

    def left(self, t: float, robot_ids: Sequence[str]) -> None:
        """Robots that left the floor disappear from the 3-D scene."""
        if self._rec is not None and robot_ids:
            t_ns = ns(t)
            self._rec.write(topics.SCENE, t_ns, scene_update(t_ns, deleted_ids=list(robot_ids)))

    def scan(self, t: float, agent: RobotAgent, scan: Scan) -> None:
        """One robot's lidar sweep, in its own frame."""
        if self._rec is not None:
            t_ns = ns(t)
            msg = messages.laser_scan(t_ns, agent.id, scan.ranges, float(scan.angles[0]))
            self._rec.write(topics.scan_topic(agent.id), t_ns, msg)

    def tick(self, t: float, movers: Mapping[str, Pose2D], clearance: Sequence[float]) -> None:
        """The fleet state, transforms and poses at ``t``, and whatever the agents queued."""
        self.ticks += 1
        if self._rec is None:
            for a in self._agents:
                a.timings.clear()
                a.new_path = False
            return
        rec, t_ns, agents = self._rec, ns(t), self._agents
        state = messages.fleet_state(
            t_ns,
            self._ids,
            x=[a.pose.x for a in agents],
            y=[a.pose.y for a in agents],
            yaw=[a.pose.yaw for a in agents],
            v=[a.velocity.v for a in agents],
            omega=[a.velocity.omega for a in agents],
            cmd_v=[a.command.v for a in agents],
            cmd_omega=[a.command.omega for a in agents],
            mode=[a.mode for a in agents],
            force_x=[a.force[0] for a in agents],
            force_y=[a.force[1] for a in agents],
            clearance=clearance,
            obstacles=list(movers),
            obstacle_x=[p.x for p in movers.values()],
            obstacle_y=[p.y for p in movers.values()],
            obstacle_yaw=[p.yaw for p in movers.values()],
        )
        rec.write(topics.STATE, t_ns, state)
        if (self.ticks - 1) % self._view_every == 0:
            frames = {a.id: (a.pose.x, a.pose.y, a.pose.yaw) for a in agents}
            frames.update({name: (p.x, p.y, p.yaw) for name, p in movers.items()})
            rec.write(topics.TF, t_ns, messages.frame_transforms(t_ns, frames))
            for a in agents:
                pose = messages.pose_in_frame(t_ns, a.pose.x, a.pose.y, a.pose.yaw)
                rec.write(topics.pose_topic(a.id), t_ns, pose)
        for a in agents:
            if a.new_path and a.path is not None:
                rec.write(topics.path_topic(a.id), t_ns, messages.poses_in_frame(t_ns, a.path))
                a.new_path = False
            for e in a.events[a.logged_events :]:
                e_ns = ns(e.time)
                msg = messages.event(e_ns, e.kind, e.robot, e.position[0], e.position[1], e.detail)
                rec.write(topics.EVENTS, e_ns, msg)
                rec.write(topics.EVENTS_LOG, e_ns, messages.event_log(msg))
            a.logged_events = len(a.events)
        for kind in topics.TIMING_KINDS:
            calls = [(a.id, sec) for a in agents for k, sec in a.timings if k == kind]
            if calls:
                robots, seconds = zip(*calls, strict=True)
                rec.write(topics.TIMING, t_ns, messages.timing(t_ns, kind, robots, seconds))
        for a in agents:
            a.timings.clear()

    def finish(
        self, t: float, robots: Sequence[RobotMetrics], fleet: FleetMetrics, interrupted: bool
    ) -> None:
        """The episode summary, as the runner measured it live."""
        if self._rec is not None:
            t_ns = ns(t)
            self._rec.write(
                topics.SUMMARY, t_ns, messages.summary(t_ns, robots, fleet, interrupted)
            )
