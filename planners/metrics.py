"""Path metrics, defined once: length, turns and smoothness of a polyline in metres.

The runner and the analysis call these same functions on planned paths and on logged
trajectories; definitions follow PAPER-NOTES (turns after merging collinear steps,
smoothness as the mean of (1 + cos dpsi)/2 along an arc-length resampling).
"""

from __future__ import annotations

import math

import numpy as np

#: Smallest heading change counted as a turn on a planned polyline (radians).
TURN_ANGLE = math.radians(1.0)
#: Arc-length spacing of the resampling behind :func:`smoothness` (metres).
SMOOTHNESS_SPACING = 0.5
#: Driven trajectories: heading changes above 10 degrees over a 0.25 m resampling are turns,
#: so control-tick jitter does not count.
TRAJECTORY_TURN_ANGLE = math.radians(10.0)
TRAJECTORY_TURN_SPACING = 0.25


def _as_path(path: np.ndarray) -> np.ndarray:
    """``path`` as an (N, 2) float array, or a ValueError naming its shape."""
    p = np.asarray(path, dtype=float)
    if p.ndim != 2 or p.shape[1] != 2:
        raise ValueError(f"a path is an (N, 2) array, got shape {p.shape}")
    return p


def path_length(path: np.ndarray) -> float:
    """Sum of segment lengths (metres); 0 for fewer than two points."""
    p = _as_path(path)
    if len(p) < 2:
        return 0.0
    return float(np.sum(np.linalg.norm(np.diff(p, axis=0), axis=1)))


def _headings(p: np.ndarray) -> np.ndarray:
    """Heading (rad) of each segment of non-zero length (repeated points have none)."""
    seg = np.diff(p, axis=0)
    keep = np.linalg.norm(seg, axis=1) > 1e-12
    seg = seg[keep]
    return np.arctan2(seg[:, 1], seg[:, 0])


def _wrap(a: np.ndarray) -> np.ndarray:
    """Angles wrapped into [-pi, pi), so a turn is measured the short way round."""
    return (a + math.pi) % (2.0 * math.pi) - math.pi


def resample(path: np.ndarray, spacing: float) -> np.ndarray:
    """Points every ``spacing`` metres of arc length along the path, ending at its last point."""
    p = _as_path(path)
    if spacing <= 0:
        raise ValueError(f"spacing must be > 0, got {spacing}")
    if len(p) < 2:
        return p.copy()
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(p, axis=0), axis=1))])
    total = s[-1]
    if total == 0:
        return p[:1].copy()
    stations = np.arange(0.0, total, spacing)
    if total - stations[-1] > 1e-9:
        stations = np.append(stations, total)
    return np.stack([np.interp(stations, s, p[:, 0]), np.interp(stations, s, p[:, 1])], axis=1)


def count_turns(
    path: np.ndarray, min_angle: float = TURN_ANGLE, spacing: float | None = None
) -> int:
    """Vertices where the heading changes by more than ``min_angle`` radians.

    Zero-length and collinear steps merge, so a straight run counts nothing. For executed
    trajectories pass ``spacing`` (metres): the path is resampled first so sensor-scale
    jitter does not count as turning.
    """
    p = _as_path(path)
    if spacing is not None:
        p = resample(p, spacing)
    if len(p) < 3:
        return 0
    psi = _headings(p)
    if len(psi) < 2:
        return 0
    return int(np.count_nonzero(np.abs(_wrap(np.diff(psi))) > min_angle))


def trajectory_turns(trajectory: np.ndarray) -> int:
    """Turns of a driven (sampled) trajectory: the one definition the runner and analysis use."""
    return count_turns(trajectory, TRAJECTORY_TURN_ANGLE, TRAJECTORY_TURN_SPACING)


def smoothness(path: np.ndarray, spacing: float = SMOOTHNESS_SPACING) -> float:
    """Mean of (1 + cos dpsi)/2 over interior points of the resampled path; 1 is straight."""
    p = resample(_as_path(path), spacing)
    if len(p) < 3:
        return 1.0
    psi = _headings(p)
    if len(psi) < 2:
        return 1.0
    return float(np.mean((1.0 + np.cos(np.diff(psi))) / 2.0))
