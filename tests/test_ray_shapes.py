"""Closed-form lidar hits on upright discs and boxes, against the 2-D lidar model's geometry."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from robots.lidar import LidarModel
from robots.ray_shapes import nearest_hits
from robots.spec import LidarSpec
from runner.env.backends import box_edges
from worlds.scenario import Pose2D

LIDAR = LidarSpec(beams=72, range=6.0, rate_hz=10.0, mount_height=0.25)
NEAR = 0.32


def _fan(pose: Pose2D, beams: int = LIDAR.beams) -> tuple[np.ndarray, ...]:
    """One robot's rays as nearest_hits takes them."""
    angles = pose.yaw + np.arange(beams) * (2 * math.pi / beams)
    directions = np.column_stack([np.cos(angles), np.sin(angles)])
    centres = np.tile([pose.x, pose.y], (beams, 1))
    return (
        np.array([0, beams]), centres, directions, np.full(beams, NEAR),
        np.full(beams, LIDAR.range), np.full(beams, LIDAR.mount_height),
    )  # fmt: skip


coordinate = st.floats(-5.0, 5.0)


@settings(max_examples=80, deadline=None)
@given(
    st.lists(st.tuples(coordinate, coordinate, st.floats(0.1, 1.0)), min_size=1, max_size=6),
    st.lists(
        st.tuples(coordinate, coordinate, st.floats(-4, 4), st.floats(0.2, 1.5), st.floats(0.2, 1)),
        max_size=3,
    ),
    st.floats(-math.pi, math.pi),
)
def test_hits_match_the_2d_model_for_rays_starting_outside_every_shape(
    discs: list[tuple[float, float, float]],
    boxes: list[tuple[float, float, float, float, float]],
    yaw: float,
) -> None:
    pose = Pose2D(0.0, 0.0, yaw)
    disc_rows = np.array([(x, y, r, 0.0, 1.0) for x, y, r in discs])
    box_rows = np.array([(x, y, a, hx, hy, 0.0, 2.0) for x, y, a, hx, hy in boxes]).reshape(-1, 7)
    got = nearest_hits(*_fan(pose), disc_rows, box_rows)
    edges = [box_edges(Pose2D(x, y, a), 2 * hx, 2 * hy) for x, y, a, hx, hy in boxes]
    model = LidarModel(np.empty((0, 4))).scan(
        pose, LIDAR, extra_circles=discs, extra_segments=np.vstack(edges) if edges else ()
    )
    # Where a ray starts inside a shape the two differ by design: skip those poses' beams.
    angles = yaw + np.arange(LIDAR.beams) * (2 * math.pi / LIDAR.beams)
    starts = NEAR * np.column_stack([np.cos(angles), np.sin(angles)])
    inside = np.zeros(LIDAR.beams, dtype=bool)
    for x, y, r in discs:
        inside |= np.hypot(starts[:, 0] - x, starts[:, 1] - y) <= r + 1e-9
    for x, y, a, hx, hy in boxes:
        c, s = math.cos(a), math.sin(a)
        lx = c * (starts[:, 0] - x) + s * (starts[:, 1] - y)
        ly = -s * (starts[:, 0] - x) + c * (starts[:, 1] - y)
        inside |= (np.abs(lx) <= hx + 1e-9) & (np.abs(ly) <= hy + 1e-9)
    # A shape between the centre and the ray's start is behind the ray: not seen either.
    behind = model.ranges < NEAR
    # Rays that graze an outline or a corner are a hit or a miss by rounding: left out.
    dirs = np.column_stack([np.cos(angles), np.sin(angles)])
    points = [(x, y, r) for x, y, r in discs]
    for x, y, a, hx, hy in boxes:
        points += [(*c, 0.0) for c in box_edges(Pose2D(x, y, a), 2 * hx, 2 * hy)[:, :2]]
    grazing = np.zeros(LIDAR.beams, dtype=bool)
    for x, y, r in points:
        grazing |= np.abs(np.abs(dirs[:, 0] * y - dirs[:, 1] * x) - r) < 1e-6
    keep = ~inside & ~behind & ~grazing
    np.testing.assert_allclose(got[keep], model.ranges[keep], atol=1e-9)


def test_a_ray_starting_inside_a_disc_or_box_does_not_see_it() -> None:
    pose = Pose2D(0.0, 0.0, 0.0)
    disc = np.array([[0.5, 0.0, 0.4, 0.0, 1.0]])  # holds every ray's start along +x
    got = nearest_hits(*_fan(pose, 4), disc, np.empty((0, 7)))
    assert math.isinf(got[0]) and np.isinf(got).all()
    box = np.array([[0.3, 0.0, 0.0, 0.2, 0.2, 0.0, 1.0]])
    assert math.isinf(nearest_hits(*_fan(pose, 4), np.empty((0, 5)), box)[0])


def test_shapes_are_seen_only_at_heights_they_span_and_within_range() -> None:
    pose = Pose2D(0.0, 0.0, 0.0)
    low = np.array([[2.0, 0.0, 0.3, 0.0, 0.2]])  # under the lidar's 0.25 m
    assert np.isinf(nearest_hits(*_fan(pose, 4), low, np.empty((0, 7)))).all()
    tall = np.array([[2.0, 0.0, 0.3, 0.0, 0.3]])
    assert nearest_hits(*_fan(pose, 4), tall, np.empty((0, 7)))[0] == pytest.approx(1.7)
    far = np.array([[LIDAR.range + 0.4, 0.0, 0.3, 0.0, 1.0]])  # its face beyond the range
    assert np.isinf(nearest_hits(*_fan(pose, 4), far, np.empty((0, 7)))).all()


def test_each_robot_sees_the_same_in_a_batch_as_alone() -> None:
    rng = np.random.default_rng(4)
    discs = np.column_stack([rng.uniform(0, 20, (40, 2)), np.full(40, 0.3), np.zeros(40),
                             np.full(40, 0.4)])  # fmt: skip
    poses = [Pose2D(*rng.uniform(0, 20, 2), rng.uniform(-3, 3)) for _ in range(5)]
    fans = [_fan(p) for p in poses]
    offsets = np.arange(0, LIDAR.beams * 6, LIDAR.beams)
    batch = [np.concatenate([f[i] for f in fans]) for i in range(1, 6)]
    together = nearest_hits(offsets, *batch, discs, np.empty((0, 7)))
    for k, fan in enumerate(fans):
        alone = nearest_hits(*fan, discs, np.empty((0, 7)))
        np.testing.assert_array_equal(together[k * LIDAR.beams : (k + 1) * LIDAR.beams], alone)
    assert np.isfinite(together).sum() > 10
