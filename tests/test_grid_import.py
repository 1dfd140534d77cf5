"""Grid maps as box worlds: merged rectangles that cover exactly the blocked cells."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from worlds.grid import OccupancyGrid
from worlds.grid_import import blocked_rectangles, grid_obstacles
from worlds.mapfiles import load_map
from worlds.scenario import BoxShape, StaticObstacle

ROOT = Path(__file__).resolve().parent.parent
MAPS = [*sorted((ROOT / "tests" / "data").glob("*.map")), ROOT / "worlds/maps/warehouse_96x46.map"]


def rasterise(obstacles: tuple[StaticObstacle, ...], like: OccupancyGrid) -> np.ndarray:
    """Cells of ``like`` whose centre lies inside a box, counting how many boxes hold it."""
    xs = (np.arange(like.width) + 0.5) * like.resolution + like.origin[0]
    ys = (np.arange(like.height) + 0.5) * like.resolution + like.origin[1]
    count = np.zeros((like.height, like.width), dtype=int)
    for ob in obstacles:
        assert isinstance(ob.shape, BoxShape)
        assert ob.pose.yaw == 0.0
        hx, hy = ob.shape.size[0] / 2, ob.shape.size[1] / 2
        inside_x = np.abs(xs - ob.pose.x) < hx
        inside_y = np.abs(ys - ob.pose.y) < hy
        count += inside_y[:, None] & inside_x[None, :]
    return count


def assert_exact_cover(grid: OccupancyGrid, obstacles: tuple[StaticObstacle, ...]) -> None:
    """Every blocked cell in exactly one box, no free cell in any."""
    count = rasterise(obstacles, grid)
    assert np.array_equal(count > 0, grid.occupied)
    assert count.max(initial=0) <= 1
    area = sum(o.shape.size[0] * o.shape.size[1] for o in obstacles)  # type: ignore[union-attr]
    assert area == pytest.approx(grid.occupied.sum() * grid.resolution**2)


@pytest.mark.parametrize("path", MAPS, ids=lambda p: p.name)
def test_shipped_and_benchmark_maps_round_trip(path: Path) -> None:
    grid = load_map(path)
    obstacles = grid_obstacles(grid)
    assert_exact_cover(grid, obstacles)
    # Merging keeps the box count far below the blocked-cell count.
    assert len(obstacles) * 10 < grid.occupied.sum()


def test_a_256_map_gives_hundreds_of_boxes() -> None:
    rng = np.random.default_rng(0)
    occ = np.zeros((256, 256), dtype=bool)
    for _ in range(300):
        x, y = rng.integers(0, 240, size=2)
        w, h = rng.integers(2, 16, size=2)
        occ[y : y + h, x : x + w] = True
    grid = OccupancyGrid(occ, 0.25, (-3.0, 2.0))
    obstacles = grid_obstacles(grid)
    assert_exact_cover(grid, obstacles)
    assert len(obstacles) < 2000 < occ.sum()


def test_runs_merge_along_y_only_when_identical() -> None:
    rows = [
        "##..",
        "##..",
        "###.",
        "....",
        ".#.#",
    ]
    occ = np.array([[c == "#" for c in r] for r in reversed(rows)])
    rects = blocked_rectangles(occ)
    assert rects == [(1, 0, 1, 1), (3, 0, 1, 1), (0, 2, 3, 1), (0, 3, 2, 2)]


def test_names_height_and_frame() -> None:
    occ = np.zeros((3, 4), dtype=bool)
    occ[1, 1:3] = True
    grid = OccupancyGrid(occ, 0.5, (10.0, 20.0))
    (box,) = grid_obstacles(grid, height=2.5, prefix="rack")
    assert box.name == "rack_1"
    assert box.shape == BoxShape((1.0, 0.5, 2.5))
    assert (box.pose.x, box.pose.y, box.pose.yaw) == pytest.approx((11.0, 20.75, 0.0))


def test_empty_and_full_grids() -> None:
    assert grid_obstacles(OccupancyGrid(np.zeros((5, 7), dtype=bool))) == ()
    full = OccupancyGrid(np.ones((5, 7), dtype=bool), 2.0)
    (box,) = grid_obstacles(full)
    assert box.shape == BoxShape((14.0, 10.0, 1.0))


def test_height_must_be_positive() -> None:
    with pytest.raises(ValueError, match="height"):
        grid_obstacles(OccupancyGrid(np.ones((2, 2), dtype=bool)), height=0.0)


@given(
    occ=arrays(bool, st.tuples(st.integers(1, 24), st.integers(1, 24))),
    resolution=st.sampled_from([0.05, 0.1, 0.5, 1.0]),
    origin=st.tuples(st.sampled_from([0.0, -2.5, 7.0]), st.sampled_from([0.0, 1.5])),
)
def test_any_grid_round_trips(
    occ: np.ndarray, resolution: float, origin: tuple[float, float]
) -> None:
    grid = OccupancyGrid(occ, resolution, origin)
    obstacles = grid_obstacles(grid)
    assert_exact_cover(grid, obstacles)
    assert grid_obstacles(grid) == obstacles
