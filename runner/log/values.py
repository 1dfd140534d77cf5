"""The values log messages are made of: times, finite numbers, vectors, poses, plain JSON.

Times are simulation time in integer nanoseconds; lengths are metres, angles radians. JSON has
no infinity or NaN: Foxglove's fields must be finite (a ValueError says which is not), and
Aisle's own fields write ``null`` for a value that is not finite.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from runner.log.encoding import Message


def stamp(t_ns: int) -> dict[str, int]:
    """Foxglove's time from integer nanoseconds of simulation time."""
    if isinstance(t_ns, bool) or not isinstance(t_ns, int | np.integer) or t_ns < 0:
        raise ValueError(f"times are non-negative integer nanoseconds, got {t_ns!r}")
    sec, nsec = divmod(int(t_ns), 1_000_000_000)
    return {"sec": sec, "nsec": nsec}


def finite(value: float, name: str) -> float:
    """A finite float, or a ValueError naming the field: Foxglove's JSON has no inf or NaN."""
    out = float(value)
    if not math.isfinite(out):
        raise ValueError(f"{name} must be finite, got {value!r}")
    return out


def vector3(x: float, y: float, z: float = 0.0) -> dict[str, float]:
    """A Vector3 or Point3 dict."""
    return {"x": finite(x, "x"), "y": finite(y, "y"), "z": finite(z, "z")}


def yaw_quaternion(yaw: float) -> dict[str, float]:
    """The quaternion of a turn by ``yaw`` about +z."""
    half = 0.5 * finite(yaw, "yaw")
    return {"x": 0.0, "y": 0.0, "z": math.sin(half), "w": math.cos(half)}


def floor_pose(x: float, y: float, yaw: float = 0.0, z: float = 0.0) -> Message:
    """A Foxglove Pose on the floor plane."""
    return {"position": vector3(x, y, z), "orientation": yaw_quaternion(yaw)}


def plain(value: Any) -> Any:
    """Plain JSON values from numpy scalars, arrays, tuples; non-finite floats become None."""
    if isinstance(value, Mapping):
        return {str(k): plain(v) for k, v in value.items()}
    if isinstance(value, np.ndarray):
        return plain(value.tolist())
    if isinstance(value, list | tuple):
        return [plain(v) for v in value]
    if isinstance(value, np.generic):
        return plain(value.item())
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if value is None or isinstance(value, bool | int | str):
        return value
    raise ValueError(f"cannot log a value of type {type(value).__name__}: {value!r}")
