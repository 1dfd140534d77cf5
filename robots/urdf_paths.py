"""Where each robot spec's URDF model lives, and the wheel geometry the wheels drive mode needs.

Every spec in :data:`robots.spec.SPECS` has ``robots/urdf/<name>.urdf``: a body cylinder of
the spec's radius and height (the footprint disc, a little above the floor), two driven wheels
on ``left_wheel_joint`` and ``right_wheel_joint`` (axis +y, so a positive wheel speed drives
forward), frictionless front and rear ball casters and a ``lidar_link`` at the lidar's mount
height. The model's frame sits on the floor under the robot's centre, x forward, y left.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from worlds.errors import AisleError

#: The robot models' directory, shipped as package data.
URDF_DIR = Path(__file__).resolve().parent / "urdf"

#: The driven joints, left then right.
WHEEL_JOINTS: tuple[str, str] = ("left_wheel_joint", "right_wheel_joint")

#: Height (m) of the body cylinder's bottom above the floor, so only wheels and casters touch it.
GROUND_CLEARANCE = 0.01


class RobotModelError(AisleError):
    """A robot spec has no URDF model or no wheel geometry."""


@dataclass(frozen=True)
class WheelGeometry:
    """A differential drive: wheel radius, track (between wheel centres), motor torque limit.

    Lengths are metres and the torque N m; the URDFs state the same numbers.
    """

    radius: float
    track: float
    max_torque: float


#: The wheels of every spec's model, as its URDF describes them.
WHEELS: dict[str, WheelGeometry] = {
    "diffbot": WheelGeometry(0.05, 0.44, 2.0),
    "picker": WheelGeometry(0.08, 0.60, 8.0),
    "tugger": WheelGeometry(0.10, 0.84, 15.0),
    "point": WheelGeometry(0.03, 0.22, 0.3),
}


def urdf_path(spec_name: str) -> Path:
    """The URDF file of a robot spec; RobotModelError naming the spec when there is none."""
    path = URDF_DIR / f"{spec_name}.urdf"
    if path.parent != URDF_DIR or not path.is_file():
        raise RobotModelError(f"no URDF model for robot spec {spec_name!r} in {URDF_DIR}")
    return path


def wheel_geometry(spec_name: str) -> WheelGeometry:
    """The wheels of a spec's model; RobotModelError naming the spec when it has none."""
    try:
        return WHEELS[spec_name]
    except KeyError:
        raise RobotModelError(f"no wheel geometry for robot spec {spec_name!r}") from None
