"""What a robot of the fleet environment observes and how it is commanded, as gymnasium
spaces, and the observation built from its state."""

from __future__ import annotations

import math

import numpy as np
from gymnasium import spaces

from robots.spec import RobotSpec

#: How far (m) outside the floor a pose may be observed: a robot ends when it touches the
#: floor's edge, so the pose it is last seen at lies within one step of it.
FLOOR_MARGIN = 1.0


def observation_space(spec: RobotSpec, floor: tuple[float, float]) -> spaces.Dict:
    """A robot's observation: its lidar ranges (the lidar's range where a beam hits nothing),
    pose (x, y, yaw), velocity (v, omega) and the point of its current task."""
    w, h = floor
    lo_xy = np.array([-FLOOR_MARGIN, -FLOOR_MARGIN])
    hi_xy = np.array([w + FLOOR_MARGIN, h + FLOOR_MARGIN])
    v, omega = float(spec.max_speed), float(spec.max_yaw_rate)
    return spaces.Dict(
        {
            "scan": spaces.Box(0.0, float(spec.lidar.range), (int(spec.lidar.beams),), np.float64),
            "pose": spaces.Box(
                np.append(lo_xy, -math.pi), np.append(hi_xy, math.pi), dtype=np.float64
            ),
            "velocity": spaces.Box(np.array([-v, -omega]), np.array([v, omega]), dtype=np.float64),
            "goal": spaces.Box(lo_xy, hi_xy, dtype=np.float64),
        }
    )


def action_space(spec: RobotSpec) -> spaces.Box:
    """A unicycle command (v m/s, omega rad/s) within the robot's top speeds; the robot's
    acceleration limits then shape how fast it gets there."""
    v, omega = float(spec.max_speed), float(spec.max_yaw_rate)
    return spaces.Box(np.array([-v, -omega]), np.array([v, omega]), dtype=np.float64)
