"""The builders of every log message but the scene: the runner writes these, never dicts.

A message's ``timestamp`` equals its log time; speeds are m/s and rad/s. Aisle's numeric
fields write ``null`` for a value that is not finite (an infinite clearance with nothing
around). A laser beam that hits nothing (inf or NaN) is written as range 0, which no hit can
have as beams start outside the robot (:func:`scan_ranges` turns misses back into ``inf``);
intensities are left empty, as a simulated lidar has none to give.

/aisle/timing holds one message a tick for each planner layer, one wall time per call (a robot
may appear more than once), so a 50-robot fleet's timings do not cost 50 messages a tick;
/aisle/summary is written once, when the episode ends or is interrupted.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import asdict
from typing import Any

import numpy as np

from planners.episode_metrics import OUTCOMES, FleetMetrics, RobotMetrics
from planners.outcomes import WARNING_EVENTS
from runner.log.encoding import Message
from runner.log.foxglove import LOG_LEVELS
from runner.log.proto import EXACT_COLUMNS, MILLI_COLUMNS, OBSTACLE_COLUMNS, FleetState
from runner.log.topics import EVENT_KINDS, TIMING_KINDS, WORLD_FRAME
from runner.log.values import finite, floor_pose, plain, stamp

SCAN_DECIMALS = 2
"""A logged scan range is rounded to the centimetre."""
TIMING_DECIMALS = 6
"""A logged planning wall time is rounded to the microsecond (its noise is larger)."""

Numbers = Sequence[float] | np.ndarray
"""A column of numbers, one per robot or obstacle."""


def frame_transforms(
    t_ns: int, frames: Mapping[str, Sequence[float]], parent: str = WORLD_FRAME
) -> Message:
    """One FrameTransforms: ``parent`` to each child frame at its (x, y, yaw), to the
    millimetre and the quaternion to 1e-4 (0.2 mrad): it is only drawn, and short numbers
    compress far better than 17 digits."""
    ts = stamp(t_ns)
    poses = np.asarray(list(frames.values()), dtype=float).reshape(len(frames), 3)
    if not np.isfinite(poses).all():
        raise ValueError(f"frame poses must be finite, got {poses[~np.isfinite(poses).all(1)]}")
    half = 0.5 * poses[:, 2]
    poses = np.column_stack(
        [np.round(poses[:, :2], 3), np.round(np.sin(half), 4), np.round(np.cos(half), 4)]
    )
    return {
        "transforms": [
            {
                "timestamp": ts,
                "parent_frame_id": parent,
                "child_frame_id": child,
                "translation": {"x": x, "y": y, "z": 0.0},
                "rotation": {"x": 0.0, "y": 0.0, "z": qz, "w": qw},
            }
            for child, (x, y, qz, qw) in zip(frames, poses.tolist(), strict=True)
        ]
    }


def pose_in_frame(
    t_ns: int, x: float, y: float, yaw: float, frame_id: str = WORLD_FRAME
) -> Message:
    """A PoseInFrame on the floor plane."""
    return {"timestamp": stamp(t_ns), "frame_id": frame_id, "pose": floor_pose(x, y, yaw)}


def poses_in_frame(
    t_ns: int, points: np.ndarray | Sequence[Sequence[float]], frame_id: str = WORLD_FRAME
) -> Message:
    """A PosesInFrame from (N, 2) waypoints, headed along the path, or (N, 3) x, y, yaw."""
    pts = np.asarray(points, dtype=float)
    if pts.size == 0:
        pts = pts.reshape(0, 3)
    if pts.ndim == 2 and pts.shape[1] == 2:
        step = np.diff(pts, axis=0)
        heading = np.arctan2(step[:, 1], step[:, 0]) if len(step) else np.zeros(0)
        yaw = np.append(heading, heading[-1] if len(heading) else 0.0)
        pts = np.column_stack([pts, yaw])
    if pts.ndim != 2 or pts.shape[1] != 3:
        raise ValueError(f"path points must be (N, 2) or (N, 3), got {pts.shape}")
    poses = [floor_pose(x, y, yaw) for x, y, yaw in pts.tolist()]
    return {"timestamp": stamp(t_ns), "frame_id": frame_id, "poses": poses}


#: The pose of a frame's own origin (a scan's, in its robot's frame).
_ORIGIN = floor_pose(0.0, 0.0)


def laser_scan(
    t_ns: int,
    frame_id: str,
    ranges: Numbers,
    start_angle: float = 0.0,
    end_angle: float | None = None,
) -> Message:
    """A LaserScan in ``frame_id``, beams evenly spaced (by default over a full turn), its
    ranges to the centimetre, misses as 0 and no intensities: a scan is only drawn."""
    r = np.asarray(ranges, dtype=float).reshape(-1)
    if end_angle is None:
        end_angle = start_angle + 2.0 * math.pi * (len(r) - 1) / max(len(r), 1)
    cm = np.round(r, SCAN_DECIMALS)
    cm[~np.isfinite(cm)] = 0.0
    return {
        "timestamp": stamp(t_ns),
        "frame_id": frame_id,
        "pose": _ORIGIN,
        "start_angle": finite(start_angle, "start_angle"),
        "end_angle": finite(end_angle, "end_angle"),
        # A miss is the integer 0, two characters shorter than 0.0 in every scan.
        "ranges": [v or 0 for v in cm.tolist()],
        "intensities": [],
    }


def scan_ranges(message: Mapping[str, Any]) -> np.ndarray:
    """A LaserScan message's ranges with ``inf`` for beams that hit nothing."""
    r = np.asarray(message["ranges"], dtype=float)
    return np.where(r > 0, r, np.inf)


def log_entry(t_ns: int, text: str, level: str = "info", name: str = "aisle") -> Message:
    """A foxglove.Log line for people reading the log."""
    if level not in LOG_LEVELS:
        raise ValueError(f"log level {level!r} is not one of {', '.join(LOG_LEVELS)}")
    return {
        "timestamp": stamp(t_ns),
        "level": LOG_LEVELS[level],
        "message": text,
        "name": name,
        "file": "",
        "line": 0,
    }


def fleet_state(
    t_ns: int,
    robots: Sequence[str],
    *,
    x: Numbers,
    y: Numbers,
    v: Numbers,
    mode: Sequence[str],
    clearance: Numbers,
    yaw: Numbers = (),
    omega: Numbers = (),
    cmd_v: Numbers = (),
    cmd_omega: Numbers = (),
    force_x: Numbers = (),
    force_y: Numbers = (),
    obstacles: Sequence[str] = (),
    obstacle_x: Numbers = (),
    obstacle_y: Numbers = (),
    obstacle_yaw: Numbers = (),
) -> FleetState:
    """The /aisle/state message of one control tick: per-robot columns in ``robots`` order,
    x, y, v and clearance to the millimetre, the movers' poses exact. The view-only columns
    (heading, yaw rate, commands, force; to the milli-unit) are all given or all left out:
    the runner writes them at the view rate only, as nothing is computed from them."""
    stamp(t_ns)
    n, k = len(robots), len(obstacles)
    modes = tuple(str(m) for m in mode)
    if len(modes) != n:
        raise ValueError(f"mode has {len(modes)} values, expected {n}")
    columns = _columns(dict(x=x, y=y, v=v, clearance=clearance), n)
    view = dict(yaw=yaw, omega=omega, cmd_v=cmd_v, cmd_omega=cmd_omega, force_x=force_x,
                force_y=force_y)  # fmt: skip
    if all(len(c) == 0 for c in view.values()):
        columns.update({name: np.zeros(0) for name in view})
    else:
        columns.update(_columns(view, n))
    columns.update(_columns(dict(obstacle_x=obstacle_x, obstacle_y=obstacle_y,
                                 obstacle_yaw=obstacle_yaw), k))  # fmt: skip
    exact = (name for name, _ in EXACT_COLUMNS)
    doubles = {name: columns[name] for name in (*exact, *OBSTACLE_COLUMNS)}
    millis = {name: columns[name] for name, _ in MILLI_COLUMNS}
    return FleetState(
        int(t_ns), tuple(str(r) for r in robots), modes, tuple(str(o) for o in obstacles),
        doubles, millis,
    )  # fmt: skip


def _columns(columns: Mapping[str, Any], n: int) -> dict[str, np.ndarray]:
    """Equal-length float64 columns, in one numpy call as this runs every tick."""
    try:
        arr = np.array(list(columns.values()), dtype=float).reshape(len(columns), -1)
    except ValueError:
        arr = np.empty((0, 0))
    if arr.shape == (len(columns), n):
        return dict(zip(columns, arr, strict=True))
    out = {}
    for name, values in columns.items():
        col = np.asarray(values, dtype=float).reshape(-1)
        if col.shape != (n,):
            raise ValueError(f"{name} has {col.size} values, expected {n}")
        out[name] = col
    return out


def _maybe_float(value: float | None) -> float | None:
    """A float, or None when not finite or not given."""
    if value is None:
        return None
    out = float(value)
    return out if math.isfinite(out) else None


def event(
    t_ns: int,
    kind: str,
    robot: str = "",
    x: float | None = None,
    y: float | None = None,
    detail: Mapping[str, Any] | None = None,
) -> Message:
    """An /aisle/events message; ``robot`` is empty and x, y None for fleet events."""
    if kind not in EVENT_KINDS:
        raise ValueError(f"event kind {kind!r} is not one of {', '.join(EVENT_KINDS)}")
    return {
        "timestamp": stamp(t_ns),
        "kind": kind,
        "robot": robot,
        "time": int(t_ns) / 1e9,
        "x": _maybe_float(x),
        "y": _maybe_float(y),
        "detail": plain(dict(detail or {})),
    }


def event_log(message: Mapping[str, Any]) -> Message:
    """The human-readable foxglove.Log line of an /aisle/events message."""
    t_ns = message["timestamp"]["sec"] * 1_000_000_000 + message["timestamp"]["nsec"]
    where = ""
    if message["x"] is not None and message["y"] is not None:
        where = f" at ({message['x']:.2f}, {message['y']:.2f})"
    who = f"{message['robot']}: " if message["robot"] else ""
    extra = " ".join(f"{k}={v}" for k, v in message["detail"].items())
    text = f"{who}{message['kind']}{where}" + (f" {extra}" if extra else "")
    level = "warning" if message["kind"] in WARNING_EVENTS else "info"
    return log_entry(t_ns, text, level)


def timing(t_ns: int, kind: str, robots: Sequence[str], seconds: Sequence[float]) -> Message:
    """An /aisle/timing message: the wall times of one tick's global or local planning calls."""
    if kind not in TIMING_KINDS:
        raise ValueError(f"timing kind {kind!r} is not one of {', '.join(TIMING_KINDS)}")
    if len(robots) != len(seconds):
        raise ValueError(f"{len(robots)} robots but {len(seconds)} timings")
    return {
        "timestamp": stamp(t_ns),
        "kind": kind,
        "robots": [str(r) for r in robots],
        "seconds": [round(finite(v, "seconds"), TIMING_DECIMALS) for v in seconds],
    }


def summary(
    t_ns: int,
    robots: Sequence[RobotMetrics],
    fleet: FleetMetrics,
    interrupted: bool,
) -> Message:
    """The /aisle/summary message: every robot's and the fleet's metrics, measured live (the
    fleet's every FleetMetrics field, its order and deadlock figures included; None for a
    figure the episode does not have)."""
    outcomes = []
    for r in robots:
        if r.outcome not in OUTCOMES:
            raise ValueError(f"outcome {r.outcome!r} is not one of {', '.join(OUTCOMES)}")
        outcomes.append(plain(asdict(r)))
    plain_fleet = plain(asdict(fleet))
    return {
        "timestamp": stamp(t_ns),
        "interrupted": bool(interrupted),
        "robots": outcomes,
        "fleet": plain_fleet,
    }
