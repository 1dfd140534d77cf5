"""A planar lidar over 2-D obstacle footprints, for runs without the physics simulator.

The static world is the edges of every obstacle's footprint polygons
(:func:`worlds.shapes.footprint_polygons`), the same geometry the occupancy grid and the FCL
scene are built from; moving obstacles come per scan as extra circles or segments. Rays start
at the pose given, beam 0 along its heading and the others evenly spaced counter-clockwise
over 360 degrees; each beam reports the nearest surface within range, seen from either side.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numba
import numpy as np

from robots.spec import LidarSpec
from worlds.scenario import Pose2D, StaticObstacle
from worlds.shapes import DEFAULT_CIRCLE_TOLERANCE, footprint_polygons

_PARALLEL_EPS = 1e-12


@dataclass(frozen=True)
class Scan:
    """One lidar sweep.

    ``angles`` (B,) are beam angles in the robot frame (0 along the heading, counter-clockwise);
    ``ranges`` (B,) the distance to the first hit, or the ``no_hit`` value (inf by default);
    ``points`` (N, 2) the hit points in the world frame and ``beam_index`` (N,) their beams,
    in increasing beam order.
    """

    angles: np.ndarray
    ranges: np.ndarray
    points: np.ndarray
    beam_index: np.ndarray


def _as_segments(segments: np.ndarray | Sequence[Sequence[float]], name: str) -> np.ndarray:
    """Segments as a finite float (S, 4) array of x0, y0, x1, y1."""
    arr = np.asarray(segments, dtype=float)
    if arr.size == 0:
        return np.empty((0, 4))
    if arr.ndim != 2 or arr.shape[1] != 4:
        raise ValueError(f"{name} must be an (S, 4) array of x0, y0, x1, y1, got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite")
    return arr


def _as_circles(circles: np.ndarray | Sequence[Sequence[float]]) -> np.ndarray:
    """Circles as a finite float (K, 3) array of x, y, radius with positive radii."""
    arr = np.asarray(circles, dtype=float)
    if arr.size == 0:
        return np.empty((0, 3))
    if arr.ndim != 2 or arr.shape[1] != 3:
        raise ValueError(f"extra_circles must be a (K, 3) array of x, y, radius, got {arr.shape}")
    if not np.all(np.isfinite(arr)) or np.any(arr[:, 2] <= 0):
        raise ValueError("extra_circles must be finite with positive radii")
    return arr


def polygon_edges(polygons: Iterable[np.ndarray]) -> np.ndarray:
    """Every edge of every closed (k, 2) polygon as (S, 4) segments, shared edges once."""
    parts = []
    for poly in polygons:
        p = np.asarray(poly, dtype=float).reshape(-1, 2)
        if len(p) >= 2:
            parts.append(np.hstack([p, np.roll(p, -1, axis=0)]))
    if not parts:
        return np.empty((0, 4))
    edges = np.vstack(parts)
    # One orientation per edge, so an edge shared by two triangles is cast against once.
    flip = (edges[:, 0] > edges[:, 2]) | (
        (edges[:, 0] == edges[:, 2]) & (edges[:, 1] > edges[:, 3])
    )
    edges[flip] = edges[flip][:, [2, 3, 0, 1]]
    edges = edges[(edges[:, 0] != edges[:, 2]) | (edges[:, 1] != edges[:, 3])]
    return np.unique(edges, axis=0)


def _segment_hits(
    ox: float, oy: float, dx: np.ndarray, dy: np.ndarray, seg: np.ndarray
) -> np.ndarray:
    """Distance along each ray (B,) to its nearest segment (S, 4), inf when none is hit."""
    if len(seg) == 0:
        return np.full(len(dx), np.inf)
    ex = seg[:, 2] - seg[:, 0]
    ey = seg[:, 3] - seg[:, 1]
    wx = seg[:, 0] - ox
    wy = seg[:, 1] - oy
    # o + t d = p + u e  =>  t = (w x e) / (d x e),  u = (w x d) / (d x e)
    denom = dx[:, None] * ey[None, :] - dy[:, None] * ex[None, :]
    t_num = (wx * ey - wy * ex)[None, :]
    u_num = wx[None, :] * dy[:, None] - wy[None, :] * dx[:, None]
    with np.errstate(divide="ignore", invalid="ignore"):
        t = t_num / denom
        u = u_num / denom
    ok = (np.abs(denom) > _PARALLEL_EPS) & (t >= 0.0) & (u >= 0.0) & (u <= 1.0)
    return np.where(ok, t, np.inf).min(axis=1)


def _circle_hits(
    ox: float, oy: float, dx: np.ndarray, dy: np.ndarray, circles: np.ndarray
) -> np.ndarray:
    """Distance along each ray (B,) to the nearest circle outline (K, 3), inf when none."""
    if len(circles) == 0:
        return np.full(len(dx), np.inf)
    fx = ox - circles[:, 0]
    fy = oy - circles[:, 1]
    b = dx[:, None] * fx[None, :] + dy[:, None] * fy[None, :]
    c = (fx * fx + fy * fy - circles[:, 2] ** 2)[None, :]
    disc = b * b - c
    root = np.sqrt(np.maximum(disc, 0.0))
    near, far = -b - root, -b + root
    t = np.where(near >= 0.0, near, far)
    return np.where((disc >= 0.0) & (t >= 0.0), t, np.inf).min(axis=1)


class LidarModel:
    """Ray casting against fixed segments plus, per scan, moving circles and segments."""

    def __init__(self, segments: np.ndarray) -> None:
        """Keep the (S, 4) segments and their bounding boxes for the range prefilter."""
        self.segments = _as_segments(segments, "segments")
        s = self.segments
        self._lo = np.minimum(s[:, :2], s[:, 2:])
        self._hi = np.maximum(s[:, :2], s[:, 2:])

    @classmethod
    def from_obstacles(
        cls, obstacles: Iterable[StaticObstacle], tolerance: float = DEFAULT_CIRCLE_TOLERANCE
    ) -> LidarModel:
        """The model of a static world: the edges of every obstacle's footprint polygons."""
        polygons = [poly for ob in obstacles for poly in footprint_polygons(ob, tolerance)]
        return cls(polygon_edges(polygons))

    def segments_near(self, x: float, y: float, reach: float) -> np.ndarray:
        """The segments whose bounding box meets the square of half-side ``reach`` at (x, y)."""
        keep = (
            (self._lo[:, 0] <= x + reach)
            & (self._hi[:, 0] >= x - reach)
            & (self._lo[:, 1] <= y + reach)
            & (self._hi[:, 1] >= y - reach)
        )
        return self.segments[keep]

    def first_hits(
        self,
        offsets: np.ndarray,
        origins: np.ndarray,
        cos: np.ndarray,
        sin: np.ndarray,
        reach: np.ndarray,
        slack: float = 0.0,
    ) -> np.ndarray:
        """Distance along each ray to its first fixed segment (inf: none), in one compiled
        pass: rays ``offsets[k]`` to ``offsets[k + 1]`` start at ``origins[k]`` and test only
        the segments within ``reach[k]`` of it; (``cos``, ``sin``) is each ray's direction.
        ``slack`` (m) lengthens every segment at both ends, so a ray through a corner is
        never missed by rounding (0: the segments exactly, as :meth:`scan` tests them)."""
        return _static_hits(
            np.ascontiguousarray(offsets, dtype=np.int64),
            np.ascontiguousarray(origins, dtype=float), np.ascontiguousarray(cos, dtype=float),
            np.ascontiguousarray(sin, dtype=float), np.ascontiguousarray(reach, dtype=float),
            self.segments, self._lo, self._hi, float(slack),
        )  # fmt: skip

    def scan(
        self,
        pose: Pose2D,
        spec: LidarSpec,
        extra_circles: np.ndarray | Sequence[Sequence[float]] = (),
        extra_segments: np.ndarray | Sequence[Sequence[float]] = (),
        no_hit: float = math.inf,
    ) -> Scan:
        """One sweep from ``pose``: the first hit of each beam within ``spec.range``.

        ``extra_circles`` (K, 3) x, y, radius and ``extra_segments`` (M, 4) add moving
        obstacles for this scan only. Beams that hit nothing report ``no_hit`` (inf, or pass
        ``spec.range`` for the ROS-style maximum) and give no point.
        """
        beams = int(spec.beams)
        if beams <= 0:
            raise ValueError(f"lidar beams must be positive, got {spec.beams}")
        max_range = float(spec.range)
        if not (math.isfinite(max_range) and max_range > 0):
            raise ValueError(f"lidar range must be positive, got {spec.range}")
        ox, oy = float(pose.x), float(pose.y)
        angles = np.arange(beams) * (2.0 * math.pi / beams)
        world = pose.yaw + angles
        dx, dy = np.cos(world), np.sin(world)
        t = _segment_hits(ox, oy, dx, dy, self.segments_near(ox, oy, max_range))
        extra = _as_segments(extra_segments, "extra_segments")
        if len(extra):
            t = np.minimum(t, _segment_hits(ox, oy, dx, dy, extra))
        circles = _as_circles(extra_circles)
        if len(circles):
            t = np.minimum(t, _circle_hits(ox, oy, dx, dy, circles))
        hit = t <= max_range
        index = np.flatnonzero(hit)
        points = np.column_stack([ox + t[index] * dx[index], oy + t[index] * dy[index]])
        ranges = np.where(hit, t, float(no_hit))
        return Scan(angles, ranges, points.reshape(-1, 2), index.astype(np.int64))


def static_ranges(
    model: LidarModel, poses: Sequence[Pose2D], specs: Sequence[LidarSpec]
) -> list[np.ndarray]:
    """Each pose's ranges against the model's fixed segments alone (inf without a hit): the
    same numbers as :meth:`LidarModel.scan` with no extras, for many robots in one
    compiled pass."""
    beams = np.array([int(s.beams) for s in specs], dtype=np.int64)
    if np.any(beams <= 0):
        raise ValueError(f"lidar beams must be positive, got {beams.tolist()}")
    offsets = np.concatenate([[0], np.cumsum(beams)])
    owner = np.repeat(np.arange(len(specs)), beams)
    angles = (np.arange(offsets[-1]) - offsets[owner]) * (2.0 * math.pi / beams[owner])
    pose = np.array([(p.x, p.y, p.yaw) for p in poses], dtype=float).reshape(-1, 3)
    world = pose[owner, 2] + angles
    reach = np.array([float(s.range) for s in specs], dtype=float)
    t = model.first_hits(offsets, pose[:, :2], np.cos(world), np.sin(world), reach)
    return [np.where(t[a:b] <= r, t[a:b], np.inf)
            for a, b, r in zip(offsets[:-1], offsets[1:], reach, strict=True)]  # fmt: skip


@numba.njit(cache=True)
def _static_hits(
    offsets: np.ndarray,
    origins: np.ndarray,
    dx: np.ndarray,
    dy: np.ndarray,
    reach: np.ndarray,
    seg: np.ndarray,
    lo: np.ndarray,
    hi: np.ndarray,
    slack: float,
) -> np.ndarray:
    """Nearest segment hit per ray, robot by robot over the segments in its range square;
    the arithmetic of :func:`_segment_hits`, term for term (with ``slack`` 0)."""
    out = np.full(len(dx), np.inf)
    near = np.empty(len(seg), dtype=np.int64)
    for k in range(len(offsets) - 1):
        ox, oy, r = origins[k, 0], origins[k, 1], reach[k] + slack
        n = 0
        for j in range(len(seg)):
            if (
                lo[j, 0] <= ox + r
                and hi[j, 0] >= ox - r
                and lo[j, 1] <= oy + r
                and hi[j, 1] >= oy - r
            ):
                near[n] = j
                n += 1
        for i in range(offsets[k], offsets[k + 1]):
            best = np.inf
            for q in range(n):
                s = seg[near[q]]
                ex, ey = s[2] - s[0], s[3] - s[1]
                wx, wy = s[0] - ox, s[1] - oy
                denom = dx[i] * ey - dy[i] * ex
                if not abs(denom) > _PARALLEL_EPS:
                    continue
                t = (wx * ey - wy * ex) / denom
                u = (wx * dy[i] - wy * dx[i]) / denom
                du = slack / np.sqrt(ex * ex + ey * ey) if slack > 0.0 else 0.0
                if t >= 0.0 and u >= -du and u <= 1.0 + du and t < best:
                    best = t
            out[i] = best
    return out


def cluster_points(
    points: np.ndarray, beam_index: np.ndarray, n_beams: int, gap: float
) -> np.ndarray:
    """Obstacle labels 0..M-1 per point: neighbouring beams with hits closer than ``gap`` join.

    Points are taken in beam order; a point joins its predecessor's label when their beams
    are the same or adjacent and the points are less than ``gap`` apart. The last beam is
    adjacent to beam 0, so an obstacle straddling the heading keeps one label. A beam without
    a hit separates obstacles. Labels are numbered in beam order from beam 0.
    """
    pts = np.ascontiguousarray(np.asarray(points, dtype=np.float64).reshape(-1, 2))
    beams = np.ascontiguousarray(np.asarray(beam_index).reshape(-1), dtype=np.int64)
    if len(pts) != len(beams):
        raise ValueError(f"{len(pts)} points but {len(beams)} beam indices")
    if not (math.isfinite(gap) and gap > 0):
        raise ValueError(f"gap must be positive, got {gap}")
    if n_beams <= 0:
        raise ValueError(f"n_beams must be positive, got {n_beams}")
    labels, ok = _cluster_kernel(pts, beams, int(n_beams), float(gap))
    if not ok:
        raise ValueError(f"beam indices must be in [0, {n_beams})")
    return labels


@numba.njit(cache=True)
def _cluster_kernel(
    p: np.ndarray, b: np.ndarray, n_beams: int, gap: float
) -> tuple[np.ndarray, bool]:
    """Labels in the points' own order, and False when a beam index is out of range: one
    compiled call per scan (scans come in beam order, so the stable sort is mostly skipped)."""
    n = p.shape[0]
    ordered = True
    for i in range(n):
        if b[i] < 0 or b[i] >= n_beams:
            return np.empty(0, np.int64), False
        if i > 0 and b[i] < b[i - 1]:
            ordered = False
    if n == 0:
        return np.empty(0, np.int64), True
    if ordered:
        return _cluster_sorted(p, b, n_beams, gap), True
    order = np.argsort(b, kind="mergesort")
    sorted_labels = _cluster_sorted(p[order], b[order], n_beams, gap)
    labels = np.empty(n, np.int64)
    labels[order] = sorted_labels
    return labels, True


@numba.njit(cache=True)
def _cluster_sorted(p: np.ndarray, b: np.ndarray, n_beams: int, gap: float) -> np.ndarray:
    """Labels of points sorted by beam (compiled: every robot clusters every scan)."""
    n = p.shape[0]
    labels = np.zeros(n, dtype=np.int64)
    g2 = gap * gap
    for i in range(1, n):
        dx, dy = p[i, 0] - p[i - 1, 0], p[i, 1] - p[i - 1, 1]
        joined = b[i] - b[i - 1] <= 1 and dx * dx + dy * dy < g2
        labels[i] = labels[i - 1] if joined else labels[i - 1] + 1
    last = labels[n - 1]
    if last > 0 and (b[0] - b[n - 1]) % n_beams <= 1:
        dx, dy = p[0, 0] - p[n - 1, 0], p[0, 1] - p[n - 1, 1]
        if dx * dx + dy * dy < g2:
            for i in range(n):
                if labels[i] == last:
                    labels[i] = 0
    return labels
