"""Obstacle geometry of the dynamic window planner: the sensed surface (points and the chords
joining neighbours of one obstacle) and the distance from rollout poses to it."""

from __future__ import annotations

import math

import numpy as np

from planners.local_types import LocalObservation


def sensed_surface(
    obs: LocalObservation, reach: float, max_chord: float
) -> tuple[np.ndarray, np.ndarray]:
    """Sensed points within ``reach``, relative to the robot, and the chords joining them.

    Points are put in angular order about the robot; two neighbours with the same cluster
    label and at most ``max_chord`` apart are joined, so the surface between lidar hits is
    not left open. Chords are (C, 2) rows of point indices into the returned points.
    """
    pts = np.asarray(obs.points, dtype=float).reshape(-1, 2)
    rel = pts - (obs.pose.x, obs.pose.y)
    near = np.einsum("ij,ij->i", rel, rel) <= reach * reach
    labels = np.asarray(obs.clusters).reshape(-1)
    if len(labels) != len(pts) or len(pts) < 2:
        return rel[near], np.empty((0, 2), dtype=np.int64)
    order = np.argsort(np.arctan2(rel[:, 1], rel[:, 0]), kind="stable")
    nxt = np.roll(order, -1)
    gap = rel[nxt] - rel[order]
    length2 = np.einsum("ij,ij->i", gap, gap)
    joined = (labels[order] == labels[nxt]) & (length2 > 0.0) & (length2 <= max_chord**2)
    joined &= near[order] & near[nxt]
    index = np.full(len(pts), -1, dtype=np.int64)
    index[near] = np.arange(np.count_nonzero(near))
    chords = np.column_stack([index[order[joined]], index[nxt[joined]]])
    return rel[near], chords


def surface_distance(
    rel: np.ndarray, chords: np.ndarray, poses: np.ndarray, within: float = math.inf
) -> np.ndarray:
    """Distance from each pose (2, P) to the nearest point (N, 2) or chord between points.

    Distances below ``within`` are exact. To save work, chords are measured only where they
    could bring a pose within ``within``, so a pose reported at ``within`` or more is at
    least that far from everything, though perhaps nearer than reported.
    """
    # Offsets ride along as a row of ones, so each family of distances is one matrix
    # product laid out (rows, poses) and every minimum runs down contiguous columns.
    lifted = np.vstack([poses, np.ones(poses.shape[1])])
    # |p - q|^2 = |p|^2 - 2 p.q + |q|^2 for every point q.
    points = np.column_stack([-2.0 * rel, np.einsum("ij,ij->i", rel, rel)])
    d2 = points @ lifted
    d2 += np.einsum("ij,ij->j", poses, poses)
    least = np.sqrt(np.maximum(d2.min(axis=0), 0.0))
    if len(chords) == 0:
        return least
    # Every point of a chord lies within half its length of an end: only chords with an end
    # that near some pose, and only poses that near some point, can change the answer.
    a, b = rel[chords[:, 0]], rel[chords[:, 1]]
    e = b - a
    length = np.hypot(e[:, 0], e[:, 1])
    closest = np.sqrt(np.maximum(d2.min(axis=1), 0.0))
    keep = np.minimum(closest[chords[:, 0]], closest[chords[:, 1]]) < within + 0.5 * length
    if not keep.any():
        return least
    a, e, length = a[keep], e[keep], length[keep]
    band = np.flatnonzero(least < within + 0.5 * float(length.max()))
    if len(band) == 0:
        return least
    u = e / length[:, None]
    n = np.column_stack([-u[:, 1], u[:, 0]])
    ua, na = np.einsum("ij,ij->i", u, a), np.einsum("ij,ij->i", n, a)
    # Rows: how far before the chord's start, how far past its end, and across it.
    rows = np.vstack(
        [
            np.column_stack([-u, ua]),
            np.column_stack([u, -ua - length]),
            np.column_stack([n, -na]),
        ]
    )
    c = len(a)
    m = rows @ lifted[:, band]
    beyond = np.maximum(m[:c], m[c : 2 * c])
    np.maximum(beyond, 0.0, out=beyond)
    beyond *= beyond
    across = m[2 * c :]
    across *= across
    beyond += across
    least[band] = np.minimum(least[band], np.sqrt(beyond.min(axis=0)))
    return least
