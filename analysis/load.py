"""Reading an episode log into an :class:`~analysis.episode.Episode`, streaming with flat memory.

Only the topics analysis needs are decoded (/scene, /aisle/state, /aisle/events,
/aisle/timing, /aisle/summary); the Foxglove topics are skipped undecoded. Fleet states
(protobuf, their columns decoded as numpy buffers) go straight into compact typed arrays
(8 bytes a number, 2 bytes a mode) and no message is kept,
so memory grows with the robot-ticks of the episode and not with the size of the file.

Times: the runner's clock is ``tick * control_dt`` and the log stores it rounded to integer
nanoseconds; where a log time is such a rounded tick, the exact tick time is restored, so
figures recomputed from the log equal the runner's live ones to the last bit.
"""

from __future__ import annotations

import json
import math
from array import array
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from analysis.episode import Episode, LoggedEvent, PlanningCalls, RobotInfo, Trajectory
from analysis.scene import apply_update, map_shapes
from runner.log.errors import CorruptLogError, LogError
from runner.log.reader import LogReader, open_log
from runner.log.topics import EVENTS, SCENARIO_ATTACHMENT, SCENE, STATE, SUMMARY, TIMING

TOPICS = (SCENE, STATE, EVENTS, TIMING, SUMMARY)
"""What analysis reads; every other topic is skipped without decoding."""

_FIELDS = ("x", "y", "yaw", "v", "omega", "cmd_v", "cmd_omega", "clearance")
"""The state columns a trajectory keeps: x, y, v and clearance as the runner sampled them (to
the millimetre; an infinite clearance, nothing in range, is logged as inf), the others to the
milli-unit."""
_VIEW_FIELDS = frozenset(("yaw", "omega", "cmd_v", "cmd_omega"))
"""The view-only columns, written at the view rate: a tick without them holds the last ones
(NaN before the first)."""


def tick_times(t_ns: np.ndarray, dt: float | None) -> np.ndarray:
    """Simulation seconds of integer-ns log times: the exact ``tick * dt`` where the time is
    the runner's rounding of a tick, ``t_ns / 1e9`` otherwise."""
    t = np.asarray(t_ns, dtype=np.int64)
    secs = t / 1e9
    if not dt or dt <= 0 or not math.isfinite(dt):
        return secs
    exact = np.rint(t / (dt * 1e9)) * dt
    return np.where(np.rint(exact * 1e9) == t, exact, secs)


class _States:
    """The fleet states so far, as flat tick-major typed arrays."""

    def __init__(self, path: Path) -> None:
        self.path = path
        self.robots: list[str] | None = None
        self.t_ns = array("q")
        self.columns = [(name, array("d")) for name in _FIELDS]
        self.codes = array("H")
        self.modes: dict[str, int] = {}

    def add(self, t_ns: int, msg: Mapping[str, Any]) -> None:
        """Append one /aisle/state message."""
        robots = msg["robots"]
        if robots != self.robots:
            if self.robots is not None:
                raise CorruptLogError(
                    f"log file '{self.path}': the fleet's robots change at t = {t_ns / 1e9:g} s"
                )
            self.robots = list(robots)
        n = len(robots)
        for name, col in self.columns:
            values = msg[name]
            if len(values) == 0 and n and name in _VIEW_FIELDS:
                col.extend(col[-n:] if len(col) >= n else [math.nan] * n)
                continue
            if len(values) != n:
                raise CorruptLogError(
                    f"log file '{self.path}': /aisle/state at t = {t_ns / 1e9:g} s has "
                    f"{len(values)} {name} values for {n} robots"
                )
            col.frombytes(values.tobytes())
        modes = msg["mode"]
        if len(modes) != n:
            raise CorruptLogError(f"log file '{self.path}': /aisle/state modes do not match robots")
        try:
            self.codes.extend([self.modes[m] for m in modes])
        except KeyError:
            for m in modes:
                self.modes.setdefault(m, len(self.modes))
            self.codes.extend([self.modes[m] for m in modes])
        self.t_ns.append(t_ns)

    def trajectories(self, dt: float | None) -> dict[str, Trajectory]:
        """Per-robot views of the arrays."""
        robots = self.robots or []
        n = len(robots)
        t = tick_times(np.frombuffer(self.t_ns, dtype=np.int64), dt)
        cols = {
            name: np.frombuffer(col, dtype=float).reshape(-1, n or 1) for name, col in self.columns
        }
        codes = np.frombuffer(self.codes, dtype=np.uint16).reshape(-1, n or 1)
        names = tuple(self.modes)
        return {
            robot: Trajectory(robot, t, *(cols[f][:, j] for f in _FIELDS), codes[:, j], names)
            for j, robot in enumerate(robots)
        }


class _Calls:
    """Planning wall times so far, per robot and kind."""

    def __init__(self) -> None:
        self.seconds: dict[tuple[str, str], array] = {}

    def add(self, msg: Mapping[str, Any]) -> None:
        """Append one /aisle/timing message (one tick's calls of one kind)."""
        kind = msg["kind"]
        for robot, seconds in zip(msg["robots"], msg["seconds"], strict=True):
            col = self.seconds.get((robot, kind))
            if col is None:
                col = self.seconds[robot, kind] = array("d")
            col.append(seconds)

    def by_robot(self, robots: list[str]) -> dict[str, PlanningCalls]:
        """Each robot's calls (robots that only appear in timings come last)."""
        every = list(dict.fromkeys([*robots, *(r for r, _ in self.seconds)]))
        empty = array("d")
        return {
            r: PlanningCalls(
                r,
                np.frombuffer(self.seconds.get((r, "global"), empty), dtype=float),
                np.frombuffer(self.seconds.get((r, "local"), empty), dtype=float),
            )
            for r in every
        }


def _json_field(path: Path, run: Mapping[str, str], key: str) -> Any:
    """A JSON-valued metadata field, None when absent."""
    if key not in run:
        return None
    try:
        return json.loads(run[key])
    except ValueError as err:
        raise CorruptLogError(f"log file '{path}': metadata field '{key}' is not JSON") from err


def _number(path: Path, run: Mapping[str, str], key: str, kind: type) -> Any:
    """A numeric metadata field, None when absent."""
    if key not in run:
        return None
    try:
        return kind(run[key])
    except ValueError as err:
        raise CorruptLogError(f"log file '{path}': metadata field '{key}' is not a number") from err


def _infos(path: Path, robots: Any) -> dict[str, RobotInfo]:
    """Robot descriptions from the ``robots`` metadata field."""
    if robots is None:
        return {}
    try:
        return {
            rid: RobotInfo(
                rid,
                str(r.get("spec", "")),
                float(r.get("radius", math.nan)),
                tuple((str(name), (float(p[0]), float(p[1]))) for name, p in r.get("tasks", [])),
            )
            for rid, r in robots.items()
        }
    except (AttributeError, TypeError, ValueError, IndexError) as err:
        raise CorruptLogError(f"log file '{path}': metadata field 'robots' is malformed") from err


def _scenario_text(reader: LogReader) -> str:
    """The attached scenario YAML, or '' for a log without one."""
    for a in reader.attachments:
        if a.name == SCENARIO_ATTACHMENT:
            return a.data.decode("utf-8", errors="replace")
    return ""


@dataclass
class _Streams:
    """What the log's topics hold, gathered in one pass over its messages."""

    states: _States
    calls: _Calls = field(default_factory=_Calls)
    events: list[tuple[int, Mapping[str, Any]]] = field(default_factory=list)
    entities: dict[str, Mapping[str, Any]] = field(default_factory=dict)
    summary: Mapping[str, Any] | None = None


def _read(reader: LogReader) -> _Streams:
    """Every message of the topics analysis reads, sorted into streams."""
    streams = _Streams(_States(reader.path))
    topic = ""
    t_ns = 0
    try:
        for topic, t_ns, msg in reader.messages(TOPICS):
            if topic == STATE:
                streams.states.add(t_ns, msg)
            elif topic == TIMING:
                streams.calls.add(msg)
            elif topic == EVENTS:
                streams.events.append((t_ns, msg))
            elif topic == SCENE:
                apply_update(streams.entities, msg)
            else:
                streams.summary = msg
    except (KeyError, TypeError, ValueError, AttributeError) as err:
        raise CorruptLogError(
            f"log file '{reader.path}': malformed {topic} message at t = {t_ns / 1e9:g} s ({err!r})"
        ) from err
    return streams


def _events(raw: list[tuple[int, Mapping[str, Any]]], dt: float) -> tuple[LoggedEvent, ...]:
    """The logged events, their times on the control ticks."""
    times = tick_times(np.array([t for t, _ in raw], dtype=np.int64), dt)
    return tuple(
        LoggedEvent(
            m["kind"], m.get("robot", ""), float(te), m.get("x"), m.get("y"),
            dict(m.get("detail") or {}),
        )
        for (_, m), te in zip(raw, times.tolist(), strict=True)
    )  # fmt: skip


def load(path: str | Path) -> Episode:
    """Read one episode log; LogError (naming the file) for a file that cannot be one."""
    reader = open_log(path)
    p = reader.path
    run = reader.run
    if run.get("log_detail") == "summary":
        raise LogError(
            f"log file '{p}' was written with --log summary: it holds the events and the live "
            "summary but no fleet state, so no figure can be recomputed from it"
        )
    dt = _number(p, run, "control_dt", float)
    streams = _read(reader)
    infos = _infos(p, _json_field(p, run, "robots"))
    robots = list(streams.states.robots or infos)
    floor = _json_field(p, run, "floor")
    state_t = np.frombuffer(streams.states.t_ns, dtype=np.int64)
    end = float(tick_times(state_t[-1:], dt)[0]) if len(state_t) else 0.0
    last = reader.last_log_time_ns
    return Episode(
        path=p,
        scenario=run.get("scenario", ""),
        scenario_text=_scenario_text(reader),
        metadata=dict(run),
        seed=_number(p, run, "seed", int),
        control_dt=dt,
        max_time=_number(p, run, "max_time", float),
        floor=(float(floor[0]), float(floor[1])) if floor else None,
        planners=_json_field(p, run, "planners") or {},
        robots=tuple(robots),
        infos=infos,
        trajectories=streams.states.trajectories(dt),
        events=_events(streams.events, dt),
        timings=streams.calls.by_robot(robots),
        scene=map_shapes(streams.entities),
        truncated=reader.truncated,
        last_log_time_s=None if last is None else last / 1e9,
        end_time_s=end,
        message_count=reader.message_count,
        live_summary=streams.summary,
    )
