"""Robot specs: footprint, speed and turn limits, and the lidar, by name.

Scenario files name a spec (``spec: diffbot``); the world only needs each spec's footprint,
which :func:`footprints` hands to the scenario loader.
"""

from __future__ import annotations

from dataclasses import dataclass

from worlds.limits import (
    MAX_HEIGHT_M,
    MAX_LIDAR_BEAMS,
    MAX_LIDAR_RANGE_M,
    MAX_LIDAR_RATE_HZ,
    MAX_ROBOT_ACCEL,
    MAX_ROBOT_RADIUS_M,
    MAX_ROBOT_SPEED,
    MAX_YAW_ACCEL,
    MAX_YAW_RATE,
)
from worlds.scenario import RobotFootprint


def _positive_up_to(name: str, value: float, high: float) -> None:
    """Raise ValueError unless 0 < value <= high (NaN fails too)."""
    if not 0 < value <= high:
        raise ValueError(f"{name} must be > 0 and <= {high:g}, got {value}")


@dataclass(frozen=True)
class LidarSpec:
    """A planar scanning lidar: beam count over 360 degrees, range and scan rate."""

    beams: int = 36
    range: float = 5.0
    rate_hz: float = 10.0
    mount_height: float = 0.25

    def __post_init__(self) -> None:
        """Refuse a lidar beyond the physical limits of :mod:`worlds.limits`."""
        _positive_up_to("lidar beams", self.beams, MAX_LIDAR_BEAMS)
        _positive_up_to("lidar range", self.range, MAX_LIDAR_RANGE_M)
        _positive_up_to("lidar rate_hz", self.rate_hz, MAX_LIDAR_RATE_HZ)
        _positive_up_to("lidar mount_height", self.mount_height, MAX_HEIGHT_M)


@dataclass(frozen=True)
class RobotSpec:
    """A differential-drive robot: disc footprint, kinematic limits and sensor."""

    name: str
    radius: float
    height: float
    max_speed: float
    max_accel: float
    max_yaw_rate: float
    max_yaw_accel: float
    lidar: LidarSpec = LidarSpec()

    def __post_init__(self) -> None:
        """Refuse a robot beyond the physical limits of :mod:`worlds.limits`."""
        for name, value, high in (
            ("radius", self.radius, MAX_ROBOT_RADIUS_M),
            ("height", self.height, MAX_HEIGHT_M),
            ("max_speed", self.max_speed, MAX_ROBOT_SPEED),
            ("max_accel", self.max_accel, MAX_ROBOT_ACCEL),
            ("max_yaw_rate", self.max_yaw_rate, MAX_YAW_RATE),
            ("max_yaw_accel", self.max_yaw_accel, MAX_YAW_ACCEL),
        ):
            _positive_up_to(f"{self.name} {name}", value, high)

    @property
    def footprint(self) -> RobotFootprint:
        """The disc and height the world's geometry checks use."""
        return RobotFootprint(self.radius, self.height)


SPECS: dict[str, RobotSpec] = {
    s.name: s
    for s in (
        RobotSpec("diffbot", 0.30, 0.40, 1.2, 1.0, 2.0, 4.0),
        RobotSpec("picker", 0.40, 1.20, 1.0, 0.8, 1.5, 3.0, LidarSpec(72, 8.0, 10.0, 0.3)),
        RobotSpec("tugger", 0.55, 0.60, 1.5, 0.6, 1.0, 2.0, LidarSpec(72, 10.0, 10.0, 0.3)),
        RobotSpec("point", 0.15, 0.30, 1.0, 2.0, 3.0, 6.0, LidarSpec(36, 3.0, 10.0, 0.15)),
    )
}


def get_spec(name: str) -> RobotSpec:
    """The spec called ``name`` (KeyError when unknown)."""
    return SPECS[name]


def footprints() -> dict[str, RobotFootprint]:
    """Footprint by spec name, for the scenario loader."""
    return {name: spec.footprint for name, spec in SPECS.items()}
