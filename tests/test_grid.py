"""OccupancyGrid: frame conversions, bounds, constructor checks and Euclidean inflation."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from worlds.grid import OccupancyGrid, inflate

FAST = settings(derandomize=True, max_examples=150, deadline=None)

coords = st.integers(min_value=-1000, max_value=1000)
resolutions = st.floats(min_value=0.01, max_value=10.0, allow_nan=False, allow_infinity=False)
origins = st.tuples(
    st.floats(min_value=-500.0, max_value=500.0, allow_nan=False, allow_infinity=False),
    st.floats(min_value=-500.0, max_value=500.0, allow_nan=False, allow_infinity=False),
)


def picture(rows: list[str]) -> np.ndarray:
    """A boolean array from rows drawn top row first ('#' blocked), as occupied[iy, ix]."""
    return np.flipud(np.array([[ch == "#" for ch in row] for row in rows], dtype=bool))


# --------------------------------------------------------------------------- frames


def test_cell_to_world_exact_values() -> None:
    g = OccupancyGrid(np.zeros((4, 6), dtype=bool), resolution=0.5, origin=(-1.0, 2.0))
    assert g.cell_to_world((0, 0)).tolist() == [-0.75, 2.25]
    assert g.cell_to_world((5, 3)).tolist() == [1.75, 3.75]
    cells = np.array([[0, 0], [1, 2], [-2, 7]])
    assert g.cell_to_world(cells).tolist() == [[-0.75, 2.25], [-0.25, 3.25], [-1.75, 5.75]]


def test_world_to_cell_exact_values_and_not_clipped() -> None:
    g = OccupancyGrid(np.zeros((4, 6), dtype=bool), resolution=0.5, origin=(-1.0, 2.0))
    # The origin is the lower-left corner of cell (0, 0).
    assert g.world_to_cell((-1.0, 2.0)).tolist() == [0, 0]
    assert g.world_to_cell((-0.51, 2.49)).tolist() == [0, 0]
    assert g.world_to_cell((-0.5, 2.5)).tolist() == [1, 1]
    assert g.world_to_cell((-1.01, 1.99)).tolist() == [-1, -1]
    assert g.world_to_cell((100.0, 2.1)).tolist() == [202, 0]
    pts = np.array([[-1.0, 2.0], [0.0, 3.0], [1.99, 3.99]])
    out = g.world_to_cell(pts)
    assert out.dtype == np.int64
    assert out.tolist() == [[0, 0], [2, 2], [5, 3]]


@FAST
@given(ix=coords, iy=coords, res=resolutions, origin=origins)
def test_cell_centre_round_trip(ix: int, iy: int, res: float, origin: tuple[float, float]) -> None:
    g = OccupancyGrid(np.zeros((2, 3), dtype=bool), resolution=res, origin=origin)
    centre = g.cell_to_world((ix, iy))
    assert centre[0] == pytest.approx(origin[0] + (ix + 0.5) * res, rel=1e-12, abs=1e-9)
    assert centre[1] == pytest.approx(origin[1] + (iy + 0.5) * res, rel=1e-12, abs=1e-9)
    assert g.world_to_cell(centre).tolist() == [ix, iy]


@FAST
@given(
    ix=coords,
    iy=coords,
    fx=st.floats(min_value=0.001, max_value=0.999),
    fy=st.floats(min_value=0.001, max_value=0.999),
    res=resolutions,
    origin=origins,
)
def test_any_point_inside_a_cell_maps_to_it(
    ix: int, iy: int, fx: float, fy: float, res: float, origin: tuple[float, float]
) -> None:
    g = OccupancyGrid(np.zeros((1, 1), dtype=bool), resolution=res, origin=origin)
    point = (origin[0] + (ix + fx) * res, origin[1] + (iy + fy) * res)
    assert g.world_to_cell(point).tolist() == [ix, iy]


@FAST
@given(
    cells=arrays(np.int64, st.tuples(st.integers(1, 20), st.just(2)), elements=coords),
    res=resolutions,
    origin=origins,
)
def test_array_round_trip(cells: np.ndarray, res: float, origin: tuple[float, float]) -> None:
    g = OccupancyGrid(np.zeros((3, 3), dtype=bool), resolution=res, origin=origin)
    world = g.cell_to_world(cells)
    assert world.shape == cells.shape
    assert np.array_equal(g.world_to_cell(world), cells)


def test_top_left_conversion_exact_values() -> None:
    g = OccupancyGrid(np.zeros((5, 7), dtype=bool))
    assert g.from_top_left(0, 0) == (0, 4)
    assert g.from_top_left(6, 4) == (6, 0)
    assert g.from_top_left(3, 1) == (3, 3)
    assert g.to_top_left((0, 4)) == (0, 0)
    assert g.to_top_left((6, 0)) == (6, 4)
    assert g.to_top_left((3, 3)) == (3, 1)


@FAST
@given(h=st.integers(1, 50), w=st.integers(1, 50), data=st.data())
def test_top_left_round_trip(h: int, w: int, data: st.DataObject) -> None:
    g = OccupancyGrid(np.zeros((h, w), dtype=bool))
    x = data.draw(st.integers(0, w - 1))
    y = data.draw(st.integers(0, h - 1))
    cell = g.from_top_left(x, y)
    assert cell == (x, h - 1 - y)
    assert g.in_bounds(cell)
    assert g.to_top_left(cell) == (x, y)
    assert g.from_top_left(*g.to_top_left(cell)) == cell


# --------------------------------------------------------------------------- bounds


def test_width_height_in_bounds_and_is_free() -> None:
    occ = np.zeros((3, 4), dtype=bool)  # 3 rows (y), 4 columns (x)
    occ[0, 3] = True  # cell (3, 0)
    occ[2, 1] = True  # cell (1, 2)
    g = OccupancyGrid(occ)
    assert (g.width, g.height) == (4, 3)
    inside = [(0, 0), (3, 0), (0, 2), (3, 2), (1, 1)]
    outside = [(-1, 0), (0, -1), (4, 0), (0, 3), (4, 3), (-1, -1), (100, 1)]
    assert all(g.in_bounds(c) for c in inside)
    assert not any(g.in_bounds(c) for c in outside)
    assert not g.is_free((3, 0))
    assert not g.is_free((1, 2))
    assert g.is_free((0, 3)) is False  # out of bounds, not the transposed (3, 0)
    assert g.is_free((2, 1)) is True  # the transposed (1, 2) is free
    assert not any(g.is_free(c) for c in outside)  # negative indices must not wrap round
    free = {(ix, iy) for ix in range(4) for iy in range(3)} - {(3, 0), (1, 2)}
    assert all(g.is_free(c) for c in free)


def test_constructor_normalises_inputs() -> None:
    g = OccupancyGrid(np.array([[0, 2], [1, 0]]), resolution=2, origin=(1, -3))
    assert g.occupied.dtype == bool
    assert g.occupied.tolist() == [[False, True], [True, False]]
    assert g.origin == (1.0, -3.0)
    assert all(type(v) is float for v in g.origin)
    assert g.resolution == 2
    assert not g.occupied.flags.writeable
    with pytest.raises(ValueError):
        g.occupied[0, 0] = True


@pytest.mark.parametrize(
    "shape",
    [(0,), (5,), (0, 3), (3, 0), (0, 0), (2, 2, 2)],
)
def test_bad_occupancy_shape_raises(shape: tuple[int, ...]) -> None:
    with pytest.raises(ValueError, match="non-empty 2-D"):
        OccupancyGrid(np.zeros(shape, dtype=bool))


@pytest.mark.parametrize("res", [0.0, -1.0, -0.1, math.nan, math.inf, -math.inf])
def test_bad_resolution_raises(res: float) -> None:
    with pytest.raises(ValueError, match="resolution"):
        OccupancyGrid(np.zeros((2, 2), dtype=bool), resolution=res)


@pytest.mark.parametrize("radius", [-1e-9, -1.0, math.nan, math.inf])
def test_bad_inflation_radius_raises(radius: float) -> None:
    g = OccupancyGrid(np.zeros((2, 2), dtype=bool))
    with pytest.raises(ValueError, match="radius"):
        g.inflated(radius)


def test_equal_grids_compare_equal() -> None:
    a = OccupancyGrid(picture(["#.", ".."]), resolution=0.5, origin=(1.0, 2.0), name="a")
    b = OccupancyGrid(picture(["#.", ".."]), resolution=0.5, origin=(1.0, 2.0), name="b")
    c = OccupancyGrid(picture([".#", ".."]), resolution=0.5, origin=(1.0, 2.0), name="a")
    assert a == b  # the name is not compared
    assert a != c


def test_grid_does_not_alias_the_callers_array() -> None:
    base = np.zeros((4, 4), dtype=bool)
    g = OccupancyGrid(base[1:3])  # a contiguous view of the caller's array
    base[1, 1] = True
    assert not g.occupied[0, 1], "a frozen grid changed when the caller edited its own array"
    mine = np.zeros((2, 2), dtype=bool)
    OccupancyGrid(mine)
    mine[0, 0] = True  # the caller's array stays writable
    assert mine[0, 0]


# --------------------------------------------------------------------------- inflation


def brute_force_inflation(
    occ: np.ndarray, resolution: float, origin: tuple[float, float], radius: float
) -> tuple[np.ndarray, np.ndarray]:
    """Reference: block a cell when its centre is closer than ``radius`` to any blocked square.

    Works in metres. For every cell centre and every blocked cell's square it takes the nearest
    point of the square (clamping the centre into it) and the squared Euclidean distance to it.
    Returns the expected grid and the minimum squared distance per cell (inf if none blocked).
    """
    h, w = occ.shape
    ox, oy = origin
    iy, ix = np.mgrid[0:h, 0:w]
    cx = ox + (ix + 0.5) * resolution  # centres, (h, w)
    cy = oy + (iy + 0.5) * resolution
    by, bx = np.nonzero(occ)
    if bx.size == 0:
        return occ.copy(), np.full(occ.shape, np.inf)
    x0 = ox + bx * resolution  # square corners, (k,)
    x1 = ox + (bx + 1) * resolution
    y0 = oy + by * resolution
    y1 = oy + (by + 1) * resolution
    nx = np.clip(cx[..., None], x0, x1)  # nearest point, (h, w, k)
    ny = np.clip(cy[..., None], y0, y1)
    d2 = ((cx[..., None] - nx) ** 2 + (cy[..., None] - ny) ** 2).min(axis=-1)
    return occ | (d2 < radius * radius), d2


@st.composite
def small_grids(draw: st.DrawFn, min_height: int = 1, max_side: int = 7) -> np.ndarray:
    """Boolean grids up to ``max_side`` square, sparse and dense, every cell drawn."""
    h = draw(st.integers(min_height, max_side))
    w = draw(st.integers(1, max_side))
    p = draw(st.sampled_from([0.05, 0.15, 0.3, 0.6]))
    bits = draw(st.lists(st.floats(0.0, 1.0), min_size=h * w, max_size=h * w))
    return np.array(bits).reshape(h, w) < p


@FAST
@given(
    occ=small_grids(),
    k=st.integers(0, 48),
    res=st.sampled_from([0.125, 0.25, 0.5, 1.0, 2.0, 4.0]),
    ox=st.integers(-32, 32),
    oy=st.integers(-32, 32),
)
def test_inflation_matches_brute_force_on_exact_lattice(
    occ: np.ndarray, k: int, res: float, ox: int, oy: int
) -> None:
    """Radii of k/8 cells and power-of-two resolutions: all arithmetic is exact, ties included.

    At a tie (distance equal to the radius, e.g. radius 1.5 cells and the cell two steps along
    an axis) the cell must stay free, since the test is strict.
    """
    origin = (ox / 4, oy / 4)
    radius = k / 8 * res
    g = OccupancyGrid(occ, resolution=res, origin=origin)
    expected, _ = brute_force_inflation(occ, res, origin, radius)
    got = g.inflated(radius)
    assert got.occupied.tolist() == expected.tolist()
    assert (got.resolution, got.origin) == (res, origin)


@FAST
@given(
    occ=small_grids(),
    radius_cells=st.floats(min_value=0.0, max_value=6.0, allow_nan=False),
    res=resolutions,
    origin=origins,
)
def test_inflation_matches_brute_force_any_float(
    occ: np.ndarray, radius_cells: float, res: float, origin: tuple[float, float]
) -> None:
    """Any radius and resolution: every cell not within rounding error of a tie must agree."""
    radius = radius_cells * res
    expected, d2 = brute_force_inflation(occ, res, origin, radius)
    got = OccupancyGrid(occ, resolution=res, origin=origin).inflated(radius).occupied
    # A cell is a near-tie when its distance is within rounding error of the radius; only
    # those may differ from the reference.
    near_tie = np.abs(d2 - radius * radius) <= 1e-8 * max(radius * radius, res * res)
    mismatch = (got != expected) & ~near_tie
    assert not mismatch.any(), np.argwhere(mismatch).tolist()


def test_inflation_single_cell_exact_shapes() -> None:
    occ = np.zeros((9, 9), dtype=bool)
    occ[4, 4] = True
    g = OccupancyGrid(occ)
    # radius 0.5: a neighbour's centre is exactly 0.5 from the square, strict < keeps it free.
    assert g.inflated(0.5).occupied.tolist() == occ.tolist()
    # radius 0.6: the four edge neighbours (0.5) only; diagonals are at sqrt(0.5) ~ 0.707.
    plus = picture(
        [
            ".........",
            ".........",
            ".........",
            "....#....",
            "...###...",
            "....#....",
            ".........",
            ".........",
            ".........",
        ]
    )
    assert g.inflated(0.6).occupied.tolist() == plus.tolist()
    # radius 1.2: diagonals (0.707) join; two steps along an axis is 1.5 > 1.2.
    square = picture(
        [
            ".........",
            ".........",
            ".........",
            "...###...",
            "...###...",
            "...###...",
            ".........",
            ".........",
            ".........",
        ]
    )
    assert g.inflated(1.2).occupied.tolist() == square.tolist()
    # radius 1.5: (2, 0) is exactly 1.5 away, so still free: same as 1.2.
    assert g.inflated(1.5).occupied.tolist() == square.tolist()
    # radius 1.6: (2, 0) at 1.5 and (2, 1) at sqrt(2.5) ~ 1.581 are blocked, but the
    # (2, 2) offset at sqrt(4.5) ~ 2.121 is free: a disc, not a 5x5 square dilation.
    disc = picture(
        [
            ".........",
            ".........",
            "...###...",
            "..#####..",
            "..#####..",
            "..#####..",
            "...###...",
            ".........",
            ".........",
        ]
    )
    assert g.inflated(1.6).occupied.tolist() == disc.tolist()
    assert int(g.inflated(1.6).occupied.sum()) == 21
    # radius 2.55: (2, 2) at 2.121, (3, 0) at 2.5 and (3, 1) at sqrt(6.5) ~ 2.5495 are
    # blocked; (3, 2) at sqrt(8.5) ~ 2.915 is free.
    big = picture(
        [
            ".........",
            "...###...",
            "..#####..",
            ".#######.",
            ".#######.",
            ".#######.",
            "..#####..",
            "...###...",
            ".........",
        ]
    )
    assert g.inflated(2.55).occupied.tolist() == big.tolist()
    assert int(g.inflated(2.55).occupied.sum()) == 37


@pytest.mark.parametrize("res", [1.0, 0.25, 0.05, 0.1, 3.0])
def test_inflation_is_metric(res: float) -> None:
    """The radius is in metres: the same shape in cells at any resolution."""
    occ = np.zeros((9, 9), dtype=bool)
    occ[4, 4] = True
    g = OccupancyGrid(occ, resolution=res, origin=(-2.0, 7.5))
    disc = OccupancyGrid(occ).inflated(1.6).occupied
    assert g.inflated(1.6 * res).occupied.tolist() == disc.tolist()
    assert int(g.inflated(1.2 * res).occupied.sum()) == 9
    assert int(g.inflated(0.6 * res).occupied.sum()) == 5


def test_inflation_near_the_border_and_keeps_metadata() -> None:
    occ = picture(
        [
            "#.....",
            "......",
            "......",
            "......",
            ".....#",
        ]
    )
    g = OccupancyGrid(occ, resolution=0.5, origin=(3.0, -1.0), name="corner")
    got = g.inflated(0.8)  # 1.6 cells: the (2, 2) offsets (2.121 away) stay free
    expected = picture(
        [
            "###...",
            "###...",
            "##..##",
            "...###",
            "...###",
        ]
    )
    assert got.occupied.tolist() == expected.tolist()
    assert (got.resolution, got.origin, got.name) == (0.5, (3.0, -1.0), "corner")
    assert g.occupied.tolist() == occ.tolist()  # the input is untouched


def test_radius_zero_returns_the_same_grid() -> None:
    occ = picture(["#..", ".#.", "..."])
    g = OccupancyGrid(occ, resolution=0.3, origin=(1.0, 2.0), name="z")
    z = g.inflated(0)
    assert z.occupied.tolist() == occ.tolist()
    assert (z.resolution, z.origin, z.name) == (0.3, (1.0, 2.0), "z")
    assert g.inflated(0.0).occupied.tolist() == occ.tolist()
    assert inflate(occ, 0.0).tolist() == occ.tolist()


@FAST
@given(occ=small_grids(), radius_cells=st.floats(min_value=0.0, max_value=0.5))
def test_radius_up_to_half_a_cell_changes_nothing(occ: np.ndarray, radius_cells: float) -> None:
    g = OccupancyGrid(occ, resolution=0.25)
    assert g.inflated(radius_cells * 0.25).occupied.tolist() == occ.tolist()


@FAST
@given(
    occ=small_grids(min_height=7, max_side=12),
    r1=st.floats(min_value=0.0, max_value=5.0),
    r2=st.floats(min_value=0.0, max_value=5.0),
    res=st.sampled_from([0.05, 0.1, 0.5, 1.0, 2.5]),
)
def test_inflation_is_monotone_in_the_radius(
    occ: np.ndarray, r1: float, r2: float, res: float
) -> None:
    lo, hi = sorted((r1, r2))
    g = OccupancyGrid(occ, resolution=res)
    small = g.inflated(lo * res).occupied
    large = g.inflated(hi * res).occupied
    assert not (occ & ~small).any(), "inflation unblocked a blocked cell"
    assert not (small & ~large).any(), "a larger radius freed a cell"


def test_inflation_of_a_free_grid_is_free() -> None:
    g = OccupancyGrid(np.zeros((6, 5), dtype=bool))
    assert not g.inflated(2.5).occupied.any()


def test_inflation_radius_larger_than_the_grid_height() -> None:
    """A radius that reaches past the top and bottom rows must not crash.

    Two rows, six columns, cell (0, 0) blocked, radius 3 cells. Row 0: x offsets with
    |dx| - 0.5 < 3, so columns 0..3. Row 1 (0.5 up): (|dx| - 0.5)^2 < 9 - 0.25, so again
    columns 0..3. Columns 4 and 5 (3.5 and 4.5 away) stay free.
    """
    occ = np.zeros((2, 6), dtype=bool)
    occ[0, 0] = True
    got = OccupancyGrid(occ).inflated(3.0).occupied
    assert got.tolist() == [[True] * 4 + [False] * 2] * 2
    # The same in a grid three rows high with the blocked cell at the top.
    occ3 = np.zeros((3, 8), dtype=bool)
    occ3[2, 0] = True
    got3 = OccupancyGrid(occ3).inflated(4.0).occupied
    # Rows 2, 1, 0 are 0, 0.5, 1.5 away in y: reach in x is |dx| - 0.5 < 4, < sqrt(15.75)
    # ~ 3.97 and < sqrt(13.75) ~ 3.71, i.e. columns 0..4, 0..4 and 0..4.
    assert got3.tolist() == [[True] * 5 + [False] * 3] * 3
