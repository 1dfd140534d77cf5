"""The planar lidar model: analytic ranges, beam layout, moving obstacles and clustering."""

from __future__ import annotations

import math

import numpy as np
import pytest

from robots.lidar import LidarModel, cluster_points, polygon_edges, static_ranges
from robots.spec import LidarSpec
from worlds.scenario import BoxShape, CylinderShape, PolygonShape, Pose2D, StaticObstacle

SPEC = LidarSpec(beams=36, range=10.0)


def box(x: float, y: float, sx: float, sy: float, yaw: float = 0.0) -> StaticObstacle:
    """A box obstacle of footprint sx x sy centred at (x, y)."""
    return StaticObstacle("box", BoxShape((sx, sy, 1.0)), Pose2D(x, y, yaw))


def room(width: float, depth: float, wall: float = 0.2) -> list[StaticObstacle]:
    """Four walls whose inner faces bound [0, width] x [0, depth]."""
    return [
        box(width / 2, -wall / 2, width + 2 * wall, wall),
        box(width / 2, depth + wall / 2, width + 2 * wall, wall),
        box(-wall / 2, depth / 2, wall, depth),
        box(width + wall / 2, depth / 2, wall, depth),
    ]


def room_range(x: float, y: float, angle: float, width: float, depth: float) -> float:
    """Distance from (x, y) inside the room to its inner wall along ``angle``."""
    c, s = math.cos(angle), math.sin(angle)
    options = []
    if c > 1e-12:
        options.append((width - x) / c)
    if c < -1e-12:
        options.append(-x / c)
    if s > 1e-12:
        options.append((depth - y) / s)
    if s < -1e-12:
        options.append(-y / s)
    return min(options)


# --------------------------------------------------------------------------- geometry


@pytest.mark.parametrize("yaw", [0.0, 0.4, -2.0])
def test_ranges_in_a_square_room(yaw: float) -> None:
    lidar = LidarModel.from_obstacles(room(4.0, 3.0))
    scan = lidar.scan(Pose2D(1.0, 1.2, yaw), SPEC)
    np.testing.assert_allclose(scan.angles, np.arange(36) * (2 * math.pi / 36))
    expected = [room_range(1.0, 1.2, yaw + a, 4.0, 3.0) for a in scan.angles]
    np.testing.assert_allclose(scan.ranges, expected, atol=1e-9)
    assert len(scan.points) == 36
    np.testing.assert_array_equal(scan.beam_index, np.arange(36))
    world = yaw + scan.angles
    np.testing.assert_allclose(
        scan.points, np.c_[1.0 + scan.ranges * np.cos(world), 1.2 + scan.ranges * np.sin(world)]
    )


def test_box_in_front_at_a_known_distance_and_no_hit_beams_are_inf() -> None:
    lidar = LidarModel.from_obstacles([box(3.0, 0.0, 1.0, 1.0)])
    scan = lidar.scan(Pose2D(0.0, 0.0, 0.0), SPEC)
    assert scan.ranges[0] == pytest.approx(2.5)
    np.testing.assert_allclose(scan.points[scan.beam_index == 0], [[2.5, 0.0]], atol=1e-12)
    # 10 degrees either side still meets the front face; 20 degrees misses the box.
    assert scan.ranges[1] == pytest.approx(2.5 / math.cos(math.radians(10)))
    assert scan.ranges[35] == pytest.approx(scan.ranges[1])
    assert sorted(scan.beam_index.tolist()) == [0, 1, 35]
    missed = np.setdiff1d(np.arange(36), [0, 1, 35])
    assert np.all(np.isinf(scan.ranges[missed]))


def test_beams_start_at_the_heading() -> None:
    heading = 1.0
    ahead = box(3.0 * math.cos(heading), 3.0 * math.sin(heading), 1.0, 1.0, yaw=heading)
    scan = LidarModel.from_obstacles([ahead]).scan(Pose2D(0.0, 0.0, heading), SPEC)
    assert scan.ranges[0] == pytest.approx(2.5)
    assert scan.beam_index[np.argmin(scan.ranges[scan.beam_index])] == 0
    turned = LidarModel.from_obstacles([ahead]).scan(Pose2D(0.0, 0.0, heading + math.pi), SPEC)
    assert turned.ranges[18] == pytest.approx(2.5)


def test_range_limit_and_no_hit_value() -> None:
    lidar = LidarModel.from_obstacles([box(7.0, 0.0, 1.0, 1.0)])
    short = LidarSpec(beams=36, range=5.0)
    scan = lidar.scan(Pose2D(0.0, 0.0, 0.0), short)
    assert np.all(np.isinf(scan.ranges)) and scan.points.shape == (0, 2)
    assert len(scan.beam_index) == 0
    capped = lidar.scan(Pose2D(0.0, 0.0, 0.0), short, no_hit=short.range)
    np.testing.assert_array_equal(capped.ranges, 5.0)
    assert lidar.scan(Pose2D(0.0, 0.0, 0.0), SPEC).ranges[0] == pytest.approx(6.5)


def test_cylinder_range_within_the_footprint_tolerance() -> None:
    tolerance = 0.005
    pillar = StaticObstacle("pillar", CylinderShape(0.5, 2.0), Pose2D(3.0, 1.0))
    scan = LidarModel.from_obstacles([pillar], tolerance).scan(Pose2D(0.0, 1.0, 0.0), SPEC)
    assert 2.5 - tolerance - 1e-9 <= scan.ranges[0] <= 2.5


def test_shared_triangle_edges_are_kept_once() -> None:
    square = StaticObstacle(
        "square", PolygonShape(((0, 0), (1, 0), (1, 1), (0, 1)), 1.0), Pose2D(2.0, -0.5)
    )
    lidar = LidarModel.from_obstacles([square])
    assert lidar.segments.shape == (5, 4)  # two triangles: 4 sides and the diagonal once
    assert lidar.scan(Pose2D(0.0, 0.0, 0.0), SPEC).ranges[0] == pytest.approx(2.0)
    assert polygon_edges([]).shape == (0, 4)
    assert LidarModel.from_obstacles([]).scan(Pose2D(0, 0, 0), SPEC).points.shape == (0, 2)


def test_moving_circles_and_segments_are_seen() -> None:
    lidar = LidarModel.from_obstacles([box(5.0, 0.0, 1.0, 4.0)])
    pose = Pose2D(0.0, 0.0, 0.0)
    assert lidar.scan(pose, SPEC).ranges[0] == pytest.approx(4.5)
    person = lidar.scan(pose, SPEC, extra_circles=[(2.0, 0.0, 0.5)])
    assert person.ranges[0] == pytest.approx(1.5)
    assert person.ranges[18] == math.inf
    behind = lidar.scan(pose, SPEC, extra_circles=np.array([[7.0, 0.0, 0.5]]))
    assert behind.ranges[0] == pytest.approx(4.5)  # hidden by the box
    # A circle around the robot is seen from inside, at its rim.
    inside = lidar.scan(pose, SPEC, extra_circles=[(0.0, 0.0, 1.0)])
    np.testing.assert_allclose(inside.ranges, 1.0)
    cart = lidar.scan(pose, SPEC, extra_segments=[(1.0, -1.0, 1.0, 1.0)])
    assert cart.ranges[0] == pytest.approx(1.0)
    assert cart.ranges[4] == pytest.approx(1.0 / math.cos(math.radians(40)))


def test_bad_inputs_are_rejected() -> None:
    with pytest.raises(ValueError, match="segments"):
        LidarModel(np.zeros((3, 3)))
    lidar = LidarModel(np.array([[1.0, -1.0, 1.0, 1.0]]))
    with pytest.raises(ValueError, match="extra_circles"):
        lidar.scan(Pose2D(0, 0, 0), SPEC, extra_circles=[(1.0, 0.0, -0.2)])
    with pytest.raises(ValueError, match="extra_segments"):
        lidar.scan(Pose2D(0, 0, 0), SPEC, extra_segments=[(1.0, 0.0, math.nan, 0.0)])
    with pytest.raises(ValueError, match="beams"):
        lidar.scan(Pose2D(0, 0, 0), LidarSpec(beams=0))


def test_two_separate_boxes_get_two_labels() -> None:
    lidar = LidarModel.from_obstacles([box(0.0, 3.0, 1.0, 1.0), box(-3.0, 0.0, 1.0, 1.0)])
    scan = lidar.scan(Pose2D(0.0, 0.0, 0.0), SPEC)
    labels = cluster_points(scan.points, scan.beam_index, 36, gap=0.8)
    assert labels.dtype == np.int64 and sorted(set(labels.tolist())) == [0, 1]
    north = scan.points[:, 1] > 1.0
    assert len(set(labels[north].tolist())) == 1 and len(set(labels[~north].tolist())) == 1
    assert labels[north][0] != labels[~north][0]


def test_an_obstacle_across_the_heading_keeps_one_label() -> None:
    lidar = LidarModel.from_obstacles([box(2.0, 0.0, 0.4, 2.0), box(-2.0, 2.0, 1.0, 1.0)])
    scan = lidar.scan(Pose2D(0.0, 0.0, 0.0), SPEC)
    labels = cluster_points(scan.points, scan.beam_index, 36, gap=0.8)
    front = scan.points[:, 0] > 1.0
    assert {0, 35} <= set(scan.beam_index[front].tolist())
    assert set(labels[front].tolist()) == {0}
    assert set(labels[~front].tolist()) == {1}


def test_clustering_rules() -> None:
    angles = np.radians(np.arange(0, 360, 10))
    ring = np.c_[np.cos(angles), np.sin(angles)]  # 17 cm between neighbours
    every = np.arange(36)
    assert set(cluster_points(ring, every, 36, gap=0.2).tolist()) == {0}
    assert set(cluster_points(ring, every, 36, gap=0.1).tolist()) == set(range(36))
    # A beam without a hit splits, and the wrap joins only the last beam with beam 0.
    some = np.array([0, 1, 2, 5, 6, 34, 35])
    labels = cluster_points(ring[some], some, 36, gap=0.2)
    assert labels.tolist() == [0, 0, 0, 1, 1, 0, 0]
    gapped = np.array([0, 1, 33, 34])
    assert cluster_points(ring[gapped], gapped, 36, gap=0.2).tolist() == [0, 0, 1, 1]
    # Input order does not matter: labels follow the points.
    shuffled = np.array([6, 35, 0, 5, 2, 34, 1])
    out = cluster_points(ring[shuffled], shuffled, 36, gap=0.2)
    assert out.tolist() == [1, 0, 0, 1, 0, 0, 0]
    assert cluster_points(np.empty((0, 2)), np.empty(0, dtype=int), 36, 0.5).shape == (0,)


def test_clustering_rejects_bad_inputs() -> None:
    pts = np.zeros((2, 2))
    with pytest.raises(ValueError, match="beam"):
        cluster_points(pts, np.array([0, 36]), 36, 0.5)
    with pytest.raises(ValueError, match="points"):
        cluster_points(pts, np.array([0]), 36, 0.5)
    with pytest.raises(ValueError, match="gap"):
        cluster_points(pts, np.array([0, 1]), 36, 0.0)


def test_static_ranges_of_many_robots_equal_each_robot_s_own_scan() -> None:
    """The batched, compiled static sweep gives the very numbers of one scan per robot."""
    rng = np.random.default_rng(8)
    boxes = [
        StaticObstacle(f"b{i}", BoxShape((rng.uniform(0.5, 3), rng.uniform(0.3, 1), 1.0)),
                       Pose2D(*rng.uniform(0, 20, 2), rng.uniform(-3, 3)))
        for i in range(25)
    ]  # fmt: skip
    model = LidarModel.from_obstacles(boxes)
    specs = [LidarSpec(36, 3.5), LidarSpec(72, 8.0), LidarSpec(5, 30.0)] * 4
    poses = [Pose2D(*rng.uniform(-2, 22, 2), rng.uniform(-4, 4)) for _ in specs]
    batched = static_ranges(model, poses, specs)
    for pose, spec, ranges in zip(poses, specs, batched, strict=True):
        np.testing.assert_array_equal(ranges, model.scan(pose, spec).ranges)
    assert sum(np.isfinite(r).sum() for r in batched) > 50
