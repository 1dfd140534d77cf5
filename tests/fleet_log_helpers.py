"""A synthetic lifelong shift: robots serving a stream of pick -> drop orders, waiting,
deadlocking and being slowed by the safety layer, with what the runner measures live at its
end, written through the real message builders and Recorder as an episode log."""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from planners.episode_metrics import (
    FleetMetrics,
    RobotMetrics,
    robot_metrics,
    run_samples,
    sampled,
)
from planners.outcomes import FLEET_EVENT
from runner.env.state import RobotEvent
from runner.episode import Sample, episode_fleet_metrics
from runner.episode_log import ns
from runner.log import messages, topics
from runner.log.metadata import run_metadata
from runner.log.recorder import Recorder
from runner.log.scene import initial_scene
from worlds.scenario import BoxShape, Pose2D, StaticObstacle

FLOOR = (60.0, 40.0)
SHELF = BoxShape((8.0, 1.0, 2.0))
SHELVES = tuple(
    StaticObstacle(f"shelf_{i}_{j}", SHELF, Pose2D(8.0 + 12.0 * i, 8.0 + 4.0 * j))
    for i in range(4)
    for j in range(7)
)
PICKS = tuple((f"pick_{i}", (4.0 + 4.0 * i, 36.0)) for i in range(13))
DROPS = tuple((f"drop_{i}", (6.0 + 8.0 * i, 2.0)) for i in range(7))
SPEED = 1.0


@dataclass
class Shift:
    """A simulated shift: per-tick samples and events as the runner keeps them, and the
    robots' and fleet's metrics computed from them the runner's way."""

    robots: list[str]
    dt: float
    ticks: int
    history: dict[str, list[Sample]] = field(default_factory=dict)
    events: list[RobotEvent] = field(default_factory=list)
    metrics: tuple[RobotMetrics, ...] = ()
    fleet: FleetMetrics | None = None

    @property
    def end(self) -> float:
        """The shift's last tick time."""
        return (self.ticks - 1) * self.dt


@dataclass
class _Robot:
    """One simulated robot: where it is, what it does."""

    rid: str
    x: float
    y: float
    order: tuple[str, str, str, float] | None = None
    target: tuple[float, float] | None = None
    phase: str = "idle"
    hold: int = 0


def _step(r: _Robot, dt: float) -> float:
    """Drive towards the target at SPEED; the speed this tick."""
    if r.target is None:
        return 0.0
    dx, dy = r.target[0] - r.x, r.target[1] - r.y
    d = math.hypot(dx, dy)
    if d <= SPEED * dt:
        r.x, r.y = r.target
        return d / dt
    r.x += dx / d * SPEED * dt
    r.y += dy / d * SPEED * dt
    return SPEED


def simulate_shift(
    n_robots: int, ticks: int, dt: float = 0.1, seed: int = 0, rate_per_tick: float = 0.05
) -> Shift:
    """A deterministic shift of ``n_robots`` robots over ``ticks`` ticks."""
    rng = np.random.default_rng(seed)
    ids = [f"r{i + 1:03d}" for i in range(n_robots)]
    robots = [
        _Robot(rid, float(rng.uniform(2, FLOOR[0] - 2)), float(rng.uniform(5, 30))) for rid in ids
    ]
    shift = Shift(ids, dt, ticks, {rid: [] for rid in ids})
    queue: list[tuple[str, str, str, float]] = []
    count = 0

    def emit(kind: str, robot: _Robot | None, t: float, detail: dict) -> None:
        pos = (robot.x, robot.y) if robot is not None else (0.0, 0.0)
        who = robot.rid if robot is not None else FLEET_EVENT
        shift.events.append(RobotEvent(kind, who, t, pos, detail))

    for k in range(ticks):
        t = k * dt
        last = k == ticks - 1
        for _ in range(int(rng.poisson(rate_per_tick * max(1, n_robots // 10)))):
            pick, drop = PICKS[rng.integers(len(PICKS))], DROPS[rng.integers(len(DROPS))]
            released = t + (1e-10 if count == 3 else 0.0)  # one release between ticks
            order = (f"o{count:05d}", pick[0], drop[0], released)
            count += 1
            queue.append(order)
            detail = {"order": order[0], "pick": order[1], "drop": order[2]}
            shift.events.append(
                RobotEvent("order_released", FLEET_EVENT, released, pick[1], detail)
            )
        for r in robots:
            if r.order is None and queue and not last:
                r.order = queue.pop(0)
                r.phase, r.target = "to_pick", dict(PICKS)[r.order[1]]
                o, at, to, released = r.order
                detail = {"order": o, "pick": at, "drop": to, "released_s": released}
                emit("order_assigned", r, t, detail)
        for r in robots:
            mode, v = "idle" if r.order is None else "apf", 0.0
            if last:
                mode = "shift_end"
            elif r.hold > 0:
                r.hold -= 1
                mode = "wait"
            elif r.order is not None and rng.random() < 0.01:
                r.hold = int(rng.integers(3, 20))
                mode = "wait"
            elif r.order is not None:
                v = _step(r, dt)
                if (r.x, r.y) == r.target and r.phase == "to_pick":
                    emit("order_picked", r, t, {"order": r.order[0], "pick": r.order[1]})
                    r.phase, r.target, r.hold = "to_drop", dict(DROPS)[r.order[2]], 10
                elif (r.x, r.y) == r.target and r.phase == "to_drop":
                    o, _, to, released = r.order
                    detail = {"order": o, "drop": to, "released_s": released,
                              "service_s": t - released}  # fmt: skip
                    emit("order_done", r, t, detail)
                    r.order, r.target, r.phase = None, None, "idle"
            if v > 0 and rng.random() < 0.02:
                emit("safety_slow", r, t, {"free_m": 0.4, "asked_v": v, "v": 0.5 * v})
            gap = math.inf if rng.random() < 0.02 else float(rng.uniform(0.2, 3.0))
            sample = (t, sampled(r.x), sampled(r.y), sampled(v), sampled(gap), mode)
            shift.history[r.rid].append(sample)
        _deadlocks(shift, robots, k, t, emit)
        if last:
            for r in robots:
                emit("shift_end", r, t, {})
    _measure(shift)
    return shift


def _deadlocks(
    shift: Shift, robots: list[_Robot], k: int, t: float, emit: Callable[..., None]
) -> None:
    """A resolved two-robot cycle early on and an unresolved three-robot one at the end."""
    dt = shift.dt
    cycles = {50: ("c1", robots[:2]), shift.ticks - 30: ("c2", robots[2:5])}
    if k in cycles:
        cycle, members = cycles[k]
        names = ",".join(r.rid for r in members)
        for r in members:
            detail = {"members": names, "cycle": cycle, "x": r.x, "y": r.y, "reason": "safety"}
            emit("deadlock", r, t, detail)
    if k == 90:
        for r in robots[:2]:
            emit("deadlock_resolved", r, t, {"members": "r001,r002", "cycle": "c1",
                                             "duration_s": 90 * dt - 50 * dt})  # fmt: skip


def _measure(shift: Shift) -> None:
    """The robots' and the fleet's metrics, as runner.episode computes them at the end."""
    out = []
    for rid in shift.robots:
        _, xs, ys, _, gaps, modes = zip(*shift.history[rid], strict=True)
        keep = run_samples(modes)
        mine = sorted((e for e in shift.events if e.robot == rid), key=lambda e: e.time)
        out.append(
            robot_metrics(
                rid, "shift_end", np.column_stack([xs, ys])[keep], shift.end, [], 0,
                np.asarray(gaps)[keep], [(e.kind, e.detail) for e in mine],
            )
        )  # fmt: skip
    shift.metrics = tuple(out)
    shift.fleet = episode_fleet_metrics(shift.metrics, shift.history, shift.events, shift.end)


def write_shift(path: Path, shift: Shift) -> None:
    """The shift as an episode log: metadata, scene, a state per tick, events, summary."""
    with Recorder(path) as rec:
        meta = run_metadata(5, "synthetic_shift", {})
        meta.update(
            control_dt=repr(shift.dt),
            max_time=repr(shift.end),
            floor=json.dumps(list(FLOOR)),
            robots=json.dumps(
                {r: {"spec": "diffbot", "radius": 0.3, "tasks": []} for r in shift.robots}
            ),
        )
        rec.metadata(topics.METADATA_NAME, meta)
        radii = {r: (0.3, 0.4) for r in shift.robots}
        rec.write(topics.SCENE, 0, initial_scene(0, SHELVES, radii, ()))
        by_tick: dict[int, list[RobotEvent]] = {}
        for e in shift.events:
            by_tick.setdefault(round(e.time / shift.dt), []).append(e)
        n = len(shift.robots)
        for k in range(shift.ticks):
            cols = [shift.history[r][k] for r in shift.robots]
            t_ns = ns(cols[0][0])
            state = messages.fleet_state(
                t_ns, shift.robots,
                x=[c[1] for c in cols], y=[c[2] for c in cols], yaw=[0.0] * n,
                v=[c[3] for c in cols], omega=[0.0] * n, cmd_v=[c[3] for c in cols],
                cmd_omega=[0.0] * n, mode=[c[5] for c in cols], force_x=[0.0] * n,
                force_y=[0.0] * n, clearance=[c[4] for c in cols],
            )  # fmt: skip
            rec.write(topics.STATE, t_ns, state)
            for e in by_tick.get(k, []):
                e_ns = ns(e.time)
                msg = messages.event(e_ns, e.kind, e.robot, *e.position, e.detail)
                rec.write(topics.EVENTS, e_ns, msg)
        t_ns = ns(shift.end)
        assert shift.fleet is not None
        rec.write(topics.SUMMARY, t_ns, messages.summary(t_ns, shift.metrics, shift.fleet, False))
