"""The rasterised, inflated grid agrees with exact FCL geometry.

Rasterisation blocks every cell whose closed square meets a footprint, so footprints lie
inside the blocked squares, and inflation by a robot radius r blocks every centre closer than
r to a blocked square. Hence:

- a FREE centre is at least r from every footprint: the robot's disc there is collision-free
  in FCL, exactly (no tolerance);
- a BLOCKED centre c is closer than r to some blocked square S, and S meets the footprint
  somewhere, at worst at its far corner, so c is within r + res*sqrt(2) of an obstacle.
  Half a cell diagonal (res*sqrt(2)/2) is not enough once r > 0: c may lie diagonally off
  one corner of S while the footprint only touches the opposite corner
  (see test_half_diagonal_allowance_is_too_small). A cylinder's footprint polygon may reach
  CIRCLE_TOLERANCE_CELLS * res beyond the circle, and FCL's GJK distance is good to about
  1e-6 m, so the allowance on FCL's ``nearest_static`` surface distance is
  res*sqrt(2) + CIRCLE_TOLERANCE_CELLS*res + 1e-5.
"""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from worlds.raster import CIRCLE_TOLERANCE_CELLS, grid_shape, rasterise
from worlds.scenario import (
    BoxShape,
    CylinderShape,
    Floor,
    PolygonShape,
    Pose2D,
    StaticObstacle,
)
from worlds.shapes import footprint_polygons, polygon_ring
from worlds.static_scene import StaticScene

HEIGHT = 0.4
GJK_SLACK = 1e-5


@st.composite
def obstacle(draw: st.DrawFn, name: str, size: tuple[float, float]) -> StaticObstacle:
    """A random box, cylinder or star-shaped polygon with random yaw, inside the floor."""
    kind = draw(st.sampled_from(["box", "cylinder", "polygon"]))
    yaw = draw(st.floats(-math.pi, math.pi))
    if kind == "box":
        sx, sy = draw(st.floats(0.02, 1.5)), draw(st.floats(0.02, 1.5))
        shape: BoxShape | CylinderShape | PolygonShape = BoxShape((sx, sy, 1.0))
        reach = math.hypot(sx, sy) / 2
    elif kind == "cylinder":
        radius = draw(st.floats(0.02, 0.8))
        shape, reach = CylinderShape(radius, 1.0), radius
    else:
        k = draw(st.integers(3, 8))
        gaps = np.array(draw(st.lists(st.floats(0.3, 1.0), min_size=k, max_size=k)))
        angles = np.cumsum(gaps) / gaps.sum() * 2 * math.pi
        radii = draw(st.lists(st.floats(0.1, 0.8), min_size=k, max_size=k))
        points = tuple(
            (r * math.cos(a), r * math.sin(a)) for r, a in zip(radii, angles, strict=True)
        )
        shape, reach = PolygonShape(points, 1.0), max(radii)
    x = draw(st.floats(reach, size[0] - reach))
    y = draw(st.floats(reach, size[1] - reach))
    return StaticObstacle(name, shape, Pose2D(x, y, yaw))


@st.composite
def worlds(draw: st.DrawFn) -> tuple[list[StaticObstacle], Floor, float]:
    """A small floor, one to four obstacles on it and a robot radius."""
    res = draw(st.sampled_from([0.1, 0.15, 0.2, 0.25]))
    size = (draw(st.floats(2.5, 4.5)), draw(st.floats(2.5, 4.5)))
    n = draw(st.integers(1, 4))
    obstacles = [draw(obstacle(f"ob{i}", size)) for i in range(n)]
    radius = draw(st.floats(0.05, 0.6))
    return obstacles, Floor(size, res), radius


def cell_centres(shape: tuple[int, int], res: float) -> np.ndarray:
    """(N, 2) centres of every cell of a (height, width) grid, row-major like ``occupied``."""
    iy, ix = np.indices(shape)
    return np.c_[(ix.ravel() + 0.5) * res, (iy.ravel() + 0.5) * res]


def boundary_samples(ob: StaticObstacle, per_edge: int = 25) -> np.ndarray:
    """Points on the obstacle's true outline (not its footprint polygons), in world xy."""
    shape, pose = ob.shape, ob.pose
    if isinstance(shape, CylinderShape):
        t = np.linspace(0, 2 * math.pi, 200, endpoint=False)
        return np.c_[pose.x + shape.radius * np.cos(t), pose.y + shape.radius * np.sin(t)]
    if isinstance(shape, BoxShape):
        hx, hy = shape.size[0] / 2, shape.size[1] / 2
        ring = np.array([[-hx, -hy], [hx, -hy], [hx, hy], [-hx, hy]])
    else:
        ring = polygon_ring(shape)
    c, s = math.cos(pose.yaw), math.sin(pose.yaw)
    ring = ring @ np.array([[c, s], [-s, c]]) + (pose.x, pose.y)
    t = np.linspace(0.0, 1.0, per_edge)[:, None, None]
    nxt = np.roll(ring, -1, axis=0)
    return (ring + t * (nxt - ring)).reshape(-1, 2)


@given(worlds())
def test_inflated_grid_agrees_with_fcl(world: tuple[list[StaticObstacle], Floor, float]) -> None:
    """Free centres are collision-free in FCL; blocked ones are near an obstacle (see top)."""
    obstacles, floor, radius = world
    res = floor.resolution
    inflated = rasterise(obstacles, floor).inflated(radius)
    scene = StaticScene(obstacles)
    centres = cell_centres(inflated.occupied.shape, res)
    blocked = inflated.occupied.ravel()
    allowance = res * math.sqrt(2) + CIRCLE_TOLERANCE_CELLS * res + GJK_SLACK
    for xy in centres[~blocked]:
        assert scene.static_hits(radius, HEIGHT, xy) == [], f"free centre {xy} collides"
    for xy in centres[blocked]:
        near = scene.nearest_static(radius, HEIGHT, xy)
        assert near.distance <= allowance, f"blocked centre {xy} is {near.distance} m clear"


@given(worlds())
def test_footprints_lie_in_blocked_cells(world: tuple[list[StaticObstacle], Floor, float]) -> None:
    """Every outline point and footprint vertex lies in a blocked cell's closed square.

    A point on a grid line belongs to the squares on both sides, and only one of them need be
    blocked: a footprint that merely touches a square does not block it.
    """
    obstacles, floor, _ = world
    grid = rasterise(obstacles, floor)
    res = floor.resolution
    for ob in obstacles:
        vertices = np.vstack(footprint_polygons(ob, CIRCLE_TOLERANCE_CELLS * res))
        for pts in (boundary_samples(ob), vertices):
            covered = np.zeros(len(pts), dtype=bool)
            outside = np.ones(len(pts), dtype=bool)
            for dx in (-1e-7, 1e-7):
                for dy in (-1e-7, 1e-7):
                    cells = grid.world_to_cell(pts + np.array([dx, dy]))
                    ok = (
                        (cells >= 0).all(1)
                        & (cells[:, 0] < grid.width)
                        & (cells[:, 1] < grid.height)
                    )
                    outside &= ~ok
                    hit = np.zeros(len(pts), dtype=bool)
                    hit[ok] = grid.occupied[cells[ok, 1], cells[ok, 0]]
                    covered |= hit
            assert (covered | outside).all(), ob


def test_half_diagonal_allowance_is_too_small() -> None:
    """A blocked centre may lie beyond r + res*sqrt(2)/2 of the obstacle, within r + res*sqrt(2)."""
    res, radius = 0.1, 0.1
    # A 4 mm box overlapping the lower-right corner (1.1, 1.0) of cell (10, 10) by 0.1 mm.
    speck = StaticObstacle("speck", BoxShape((0.004, 0.004, 1.0)), Pose2D(1.1019, 0.9981))
    floor = Floor((2.0, 2.0), res)
    grid = rasterise([speck], floor)
    assert grid.occupied[10, 10] and grid.occupied.sum() == 4
    inflated = grid.inflated(radius)
    assert inflated.occupied[11, 9]  # centre (0.95, 1.15): 0.0707 from cell (10, 10)
    near = StaticScene([speck]).nearest_static(radius, HEIGHT, (0.95, 1.15))
    assert res * math.sqrt(2) / 2 < near.distance < res * math.sqrt(2)


def test_grid_size_and_exact_cells() -> None:
    floor = Floor((24.0, 16.0), 0.1)
    assert grid_shape(floor) == (160, 240)  # 24 / 0.1 is 240.00000000000003 in floats
    assert grid_shape(Floor((1.05, 1.0), 0.1)) == (10, 11)
    inner = StaticObstacle("inner", BoxShape((0.08, 0.08, 1.0)), Pose2D(0.5, 0.5))
    grid = rasterise([inner], Floor((2.0, 2.0), 0.1))
    assert np.argwhere(grid.occupied).tolist() == [[4, 4], [4, 5], [5, 4], [5, 5]]
    edge = StaticObstacle("edge", BoxShape((0.2, 0.2, 1.0)), Pose2D(0.5, 0.5))
    grid = rasterise([edge], Floor((2.0, 2.0), 0.1))
    assert grid.occupied.sum() == 4  # edges on grid lines block only the cells inside
    off = StaticObstacle("off", BoxShape((1.0, 1.0, 1.0)), Pose2D(-5.0, 0.5))
    assert not rasterise([off], Floor((2.0, 2.0), 0.1)).occupied.any()
