"""Artificial potential fields in the plane: attraction and classic or improved repulsion.

Section III.B of the paper, as PAPER-NOTES reads it:

- attraction (eqs. 7-9): ``U_att = k_att |x - T|^2 / 2``, force ``-k_att (x - T)``;
- classic repulsion (eqs. 10-11, the standard form with the ``-1/R`` term): inside the range
  R, ``U = k_rep (1/rho - 1/R)^2 / 2`` and force ``k_rep (1/rho - 1/R) / rho^2`` away from
  the obstacle; zero outside;
- improved repulsion (eq. 15, given a length scale sigma so the exponent has no unit):
  ``U = k_rep exp(-(rho/sigma)^2) / 2`` inside R and the constant ``k_rep exp(-(R/sigma)^2) / 2``
  outside, continuous at R; the force is minus the gradient inside and zero outside;
- potentials and forces add over obstacles (eqs. 13-14).

``rho`` is measured from the robot's disc to the nearest sensed point of each obstacle
(:func:`nearest_per_obstacle`): ``rho = |x - p| - radius``, floored at ``min_rho``. Below the
floor the potential is constant, but the force keeps its value at ``min_rho`` and still points
away from the obstacle, so a robot in contact is pushed out instead of feeling nothing.

The improved repulsion is bounded: its force peaks at ``rho = sigma / sqrt(2)`` with
``k_rep e^(-1/2) / (sigma sqrt(2))`` and falls to zero at contact, so on its own it cannot keep
a robot off an obstacle. The paper makes that trade to remove the minimum a single obstacle
forms in front of the goal.

Speed: one control tick evaluates the field at a handful of points, so the two hot loops
(nearest point per obstacle, and the repulsion sum) are small numba kernels compiled once and
cached next to the source; per call the cost is the dispatch, about 1 us each, where the
same work in numpy takes some 20 numpy calls (~20 us) for 36 points in 8 obstacles.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

import numba
import numpy as np

Repulsion = Literal["classic", "improved"]
REPULSION_KINDS: tuple[str, ...] = ("classic", "improved")

Point = np.ndarray | Sequence[float]


@dataclass(frozen=True)
class FieldParams:
    """Gains and ranges of the potential field; validated on construction."""

    #: Attraction gain K_att (per second squared, or force per metre).
    k_att: float = 1.0
    #: Repulsion gain K_rep.
    k_rep: float = 1.0
    #: Range of repulsion R in metres (``inf`` is allowed: every obstacle repels).
    influence: float = 1.5
    #: Length scale of the improved repulsion, exp(-(rho/sigma)^2), metres.
    sigma: float = 1.0
    #: ``"classic"`` (eqs. 10-11) or ``"improved"`` (eq. 15).
    repulsion: Repulsion = "improved"
    #: Robot radius subtracted from centre distances, metres.
    radius: float = 0.0
    #: Floor on rho, metres, so the classic field stays finite at contact.
    min_rho: float = 0.02

    def __post_init__(self) -> None:
        """Reject values that make no field, naming it; store every number as a float."""
        for name in ("k_att", "k_rep", "influence", "sigma", "radius", "min_rho"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, numbers.Real) or value != value:
                raise ValueError(f"FieldParams.{name} must be a number, got {value!r}")
            value = float(value)
            object.__setattr__(self, name, value)  # floats only, so the kernel compiles once
            if name != "influence" and math.isinf(value):
                raise ValueError(f"FieldParams.{name} must be finite, got {value!r}")
            if name != "radius" and not value > 0:
                raise ValueError(f"FieldParams.{name} must be > 0, got {value!r}")
        if self.radius < 0:
            raise ValueError(f"FieldParams.radius must be >= 0, got {self.radius!r}")
        if self.repulsion not in REPULSION_KINDS:
            raise ValueError(
                f"FieldParams.repulsion must be one of {', '.join(REPULSION_KINDS)}, "
                f"got {self.repulsion!r}"
            )
        if self.min_rho >= self.influence:
            raise ValueError(
                f"FieldParams.min_rho must be below influence ({self.influence!r}), "
                f"got {self.min_rho!r}"
            )


# --------------------------------------------------------------------------- kernels
@numba.njit(cache=True)
def _nearest_kernel(x0: float, x1: float, points: np.ndarray, clusters: np.ndarray) -> np.ndarray:
    """Nearest point of each label, labels ascending; ties go to the earlier point."""
    n = points.shape[0]
    ordered = True
    for k in range(1, n):
        if clusters[k] < clusters[k - 1]:
            ordered = False
            break
    order = np.arange(n) if ordered else np.argsort(clusters, kind="mergesort")
    out = np.empty((n, 2))
    m = -1
    label = 0
    best = 0.0
    for k in range(n):
        i = order[k]
        dx = points[i, 0] - x0
        dy = points[i, 1] - x1
        d2 = dx * dx + dy * dy
        if m < 0 or clusters[i] != label:
            m += 1
            label = clusters[i]
            best = d2
            out[m, 0] = points[i, 0]
            out[m, 1] = points[i, 1]
        elif d2 < best:
            best = d2
            out[m, 0] = points[i, 0]
            out[m, 1] = points[i, 1]
    return out[: m + 1]


@numba.njit(cache=True)
def _repulsion_kernel(
    x0: float,
    x1: float,
    nearest: np.ndarray,
    k_rep: float,
    influence: float,
    sigma: float,
    radius: float,
    min_rho: float,
    improved: bool,
) -> tuple[float, float, float]:
    """Summed repulsive force (fx, fy) and potential over the rows of ``nearest``."""
    fx = 0.0
    fy = 0.0
    u = 0.0
    inv_s2 = 1.0 / (sigma * sigma)
    inv_r = 1.0 / influence
    u_out = 0.5 * k_rep * math.exp(-influence * influence * inv_s2) if improved else 0.0
    for i in range(nearest.shape[0]):
        dx = x0 - nearest[i, 0]
        dy = x1 - nearest[i, 1]
        d = math.hypot(dx, dy)
        rho = d - radius
        if rho < min_rho:
            rho = min_rho
        if rho > influence:
            u += u_out
            continue
        if improved:
            e = math.exp(-rho * rho * inv_s2)
            u += 0.5 * k_rep * e
            mag = k_rep * rho * inv_s2 * e
        else:
            a = 1.0 / rho - inv_r
            u += 0.5 * k_rep * a * a
            mag = k_rep * a / (rho * rho)
        if d > 0.0:
            fx += mag * dx / d
            fy += mag * dy / d
    return fx, fy, u


# --------------------------------------------------------------------------- public API
def nearest_per_obstacle(x: Point, points: np.ndarray, clusters: np.ndarray) -> np.ndarray:
    """The sensed point nearest to x of each obstacle label, ``(M, 2)``, labels ascending.

    Row k belongs to the k-th label of ``np.unique(clusters)``; rho is measured to these
    points, not to obstacle centres. Among equally near points the earlier one wins.
    """
    pts = np.ascontiguousarray(points, dtype=np.float64)
    labels = np.ascontiguousarray(clusters, dtype=np.int64)
    if pts.ndim != 2 or pts.shape[1] != 2:
        raise ValueError(f"points must be an (N, 2) array, got shape {pts.shape}")
    if labels.shape != (pts.shape[0],):
        raise ValueError(f"clusters must be ({pts.shape[0]},) labels, got shape {labels.shape}")
    return _nearest_kernel(float(x[0]), float(x[1]), pts, labels)


def _rows(nearest: np.ndarray) -> np.ndarray:
    """Obstacle points as a C-contiguous float64 ``(M, 2)`` array, checked."""
    rows = np.ascontiguousarray(nearest, dtype=np.float64)
    if rows.ndim != 2 or rows.shape[1] != 2:
        raise ValueError(f"nearest must be an (M, 2) array, got shape {rows.shape}")
    return rows


def _repulsion(
    x0: float, x1: float, nearest: np.ndarray, params: FieldParams
) -> tuple[float, float, float]:
    """The repulsion kernel called with the parameters unpacked."""
    return _repulsion_kernel(
        x0,
        x1,
        _rows(nearest),
        params.k_rep,
        params.influence,
        params.sigma,
        params.radius,
        params.min_rho,
        params.repulsion == "improved",
    )


def attractive_potential(x: Point, target: Point, params: FieldParams) -> float:
    """Eq. (7): ``k_att |x - T|^2 / 2``."""
    dx = float(x[0]) - float(target[0])
    dy = float(x[1]) - float(target[1])
    return 0.5 * params.k_att * (dx * dx + dy * dy)


def attractive_force(x: Point, target: Point, params: FieldParams) -> np.ndarray:
    """Eqs. (8)-(9) as the gradient: ``-k_att (x - T)``, shape ``(2,)``."""
    k = params.k_att
    return np.array((k * (float(target[0]) - float(x[0])), k * (float(target[1]) - float(x[1]))))


def repulsive_potential(x: Point, nearest: np.ndarray, params: FieldParams) -> float:
    """Sum over obstacles of the classic or improved repulsive potential (eq. 13's sum)."""
    return _repulsion(float(x[0]), float(x[1]), nearest, params)[2]


def repulsive_force(x: Point, nearest: np.ndarray, params: FieldParams) -> np.ndarray:
    """Sum over obstacles of the repulsive force (eq. 14's sum), shape ``(2,)``."""
    fx, fy, _ = _repulsion(float(x[0]), float(x[1]), nearest, params)
    return np.array((fx, fy))


def potential(x: Point, target: Point, nearest: np.ndarray, params: FieldParams) -> float:
    """Eq. (13): attraction to the target plus repulsion from every obstacle point."""
    x0 = float(x[0])
    x1 = float(x[1])
    dx = x0 - float(target[0])
    dy = x1 - float(target[1])
    return 0.5 * params.k_att * (dx * dx + dy * dy) + _repulsion(x0, x1, nearest, params)[2]


def force(x: Point, target: Point, nearest: np.ndarray, params: FieldParams) -> np.ndarray:
    """Eq. (14): the resultant force at x, shape ``(2,)``; one numba call for the repulsion."""
    x0 = float(x[0])
    x1 = float(x[1])
    fx, fy, _ = _repulsion(x0, x1, nearest, params)
    k = params.k_att
    return np.array((fx - k * (x0 - float(target[0])), fy - k * (x1 - float(target[1]))))


def potential_and_force(
    x: Point, target: Point, nearest: np.ndarray, params: FieldParams
) -> tuple[float, np.ndarray]:
    """Potential and force at x from one pass over the obstacles."""
    x0 = float(x[0])
    x1 = float(x[1])
    dx = x0 - float(target[0])
    dy = x1 - float(target[1])
    fx, fy, u = _repulsion(x0, x1, nearest, params)
    k = params.k_att
    return 0.5 * k * (dx * dx + dy * dy) + u, np.array((fx - k * dx, fy - k * dy))
