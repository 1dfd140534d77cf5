"""Compiled (numba) kernels of the APF planner's scan geometry, cached next to the source.

Both run once or more every control tick over every sensed point; compiled, a call costs
its dispatch (about 1 us), where the same work in numpy takes a dozen array calls.
"""

from __future__ import annotations

import math

import numba
import numpy as np


@numba.njit(cache=True)
def densify_kernel(
    points: np.ndarray, labels: np.ndarray, spacing: float, join: float
) -> tuple[np.ndarray, np.ndarray]:
    """Points and labels with the surface between scan neighbours of one obstacle filled in.

    One function because its two passes (count the filled-in points to size the output,
    then write them) must agree on which neighbours are joined: neighbours with the same
    label and less than ``join`` apart, the last point wrapping round to the first when
    there are more than two.
    """
    n = points.shape[0]
    total = n
    for i in range(n):
        j = (i + 1) % n
        if labels[i] == labels[j] and (j != 0 or n > 2):
            d = math.hypot(points[j, 0] - points[i, 0], points[j, 1] - points[i, 1])
            if d < join:
                total += max(math.ceil(d / spacing) - 1, 0)
    out = np.empty((total, 2), np.float64)
    out_labels = np.empty(total, np.int64)
    k = 0
    for i in range(n):
        out[k, 0] = points[i, 0]
        out[k, 1] = points[i, 1]
        out_labels[k] = labels[i]
        k += 1
        j = (i + 1) % n
        if labels[i] == labels[j] and (j != 0 or n > 2):
            d = math.hypot(points[j, 0] - points[i, 0], points[j, 1] - points[i, 1])
            m = max(math.ceil(d / spacing) - 1, 0) if d < join else 0
            for q in range(1, m + 1):
                t = q / (m + 1)
                out[k, 0] = points[i, 0] + t * (points[j, 0] - points[i, 0])
                out[k, 1] = points[i, 1] + t * (points[j, 1] - points[i, 1])
                out_labels[k] = labels[i]
                k += 1
    return out, out_labels


@numba.njit(cache=True)
def free_along_kernel(
    x: float,
    y: float,
    ux: float,
    uy: float,
    reach: float,
    points: np.ndarray,
    radius: float,
) -> float:
    """How far (up to ``reach``) a disc of ``radius`` at (x, y) moves along the unit vector
    (ux, uy) before it touches a point; points behind it or beside its track are ignored."""
    first = reach
    r2 = radius * radius
    for i in range(points.shape[0]):
        rx = points[i, 0] - x
        ry = points[i, 1] - y
        along = rx * ux + ry * uy
        if along <= 0.0:
            continue
        across = rx * uy - ry * ux
        a2 = across * across
        if a2 >= r2:
            continue
        d = along - math.sqrt(r2 - a2)
        if d < first:
            first = d
    return max(0.0, first)
