"""The parametric warehouse: shelves where the spec says, walls, stations with clearance."""

from __future__ import annotations

import itertools
import math

import pytest
from box_helpers import bounds, distance
from hypothesis import assume, given
from hypothesis import strategies as st

from worlds.scenario import (
    Floor,
    ShelfSize,
    StaticObstacle,
    Station,
    WallSpec,
    WarehouseSpec,
)
from worlds.warehouse import (
    PICK_GAP,
    STATION_CLEARANCE,
    STATION_SPACING,
    generate_warehouse,
    warehouse_extent,
    warehouse_seed,
)

DOC_SPEC = WarehouseSpec(
    blocks=(2, 1),
    rows_per_block=2,
    shelves_per_row=3,
    shelf=ShelfSize(2.0, 1.0, 2.0),
    aisle=2.0,
    cross_aisle=3.0,
    origin=(3.0, 3.0),
    walls=WallSpec(0.2, 2.5),
    stations={"pick": 4, "drop": 2, "charge": 1, "park": 1},
)

DOC_FLOOR = Floor((24.0, 16.0), 0.1)


def overlap_area(a: StaticObstacle, b: StaticObstacle) -> float:
    """Area shared by two boxes' footprints."""
    ax0, ay0, ax1, ay1 = bounds(a)
    bx0, by0, bx1, by1 = bounds(b)
    return max(min(ax1, bx1) - max(ax0, bx0), 0.0) * max(min(ay1, by1) - max(ay0, by0), 0.0)


def check_invariants(
    spec: WarehouseSpec,
    floor: Floor,
    obstacles: tuple[StaticObstacle, ...],
    stations: tuple[Station, ...],
) -> None:
    """Everything a generated warehouse promises, checked with the test's own geometry."""
    shelves = [o for o in obstacles if o.kind == "shelf"]
    cols, rows = spec.blocks
    assert len(shelves) == cols * rows * spec.rows_per_block * spec.shelves_per_row
    assert [s.name for s in shelves] == [f"shelf_{i}" for i in range(1, len(shelves) + 1)]
    for a, b in itertools.combinations(obstacles, 2):
        assert overlap_area(a, b) < 1e-9, (a.name, b.name)
    for ob in obstacles:
        x0, y0, x1, y1 = bounds(ob)
        assert x0 >= -1e-9 and x1 <= floor.size[0] + 1e-9
        assert y0 >= -1e-9 and y1 <= floor.size[1] + 1e-9
    want = {k: spec.stations.get(k, 0) for k in ("pick", "drop", "charge", "park")}
    for kind, n in want.items():
        names = [s.name for s in stations if s.kind == kind]
        assert names == [f"{kind}_{i}" for i in range(1, n + 1)]
    for s in stations:
        assert 0 <= s.position[0] <= floor.size[0]
        assert 0 <= s.position[1] <= floor.size[1]
        assert min(distance(s.position, o) for o in obstacles) >= STATION_CLEARANCE - 1e-9
    for a, b in itertools.combinations(stations, 2):
        assert math.dist(a.position, b.position) >= STATION_SPACING - 1e-9, (a.name, b.name)


def test_doc_example_layout() -> None:
    obstacles, stations = generate_warehouse(DOC_SPEC, DOC_FLOOR, seed=3)
    check_invariants(DOC_SPEC, DOC_FLOOR, obstacles, stations)
    shelves = [o for o in obstacles if o.kind == "shelf"]
    corners = [c for s in shelves for c in bounds(s)[:2]]
    # Row-major: the south row of both blocks first, west to east, then the next row.
    xs = [3.0, 5.0, 7.0, 12.0, 14.0, 16.0]
    want = [c for y in (3.0, 6.0) for x in xs for c in (x, y)]
    assert corners == pytest.approx(want)
    assert all(o.shape.size == (2.0, 1.0, 2.0) for o in shelves)
    assert warehouse_extent(DOC_SPEC) == pytest.approx((18.0, 7.0))


def test_walls_lie_just_inside_the_floor() -> None:
    obstacles, _ = generate_warehouse(DOC_SPEC, DOC_FLOOR, seed=3)
    walls = {o.name: bounds(o) for o in obstacles if o.kind == "wall"}
    assert set(walls) == {"wall_south", "wall_north", "wall_west", "wall_east"}
    assert walls["wall_south"] == pytest.approx((0.0, 0.0, 24.0, 0.2))
    assert walls["wall_north"] == pytest.approx((0.0, 15.8, 24.0, 16.0))
    assert walls["wall_west"] == pytest.approx((0.0, 0.2, 0.2, 15.8))
    assert walls["wall_east"] == pytest.approx((23.8, 0.2, 24.0, 15.8))
    heights = {o.shape.size[2] for o in obstacles if o.kind == "wall"}  # type: ignore[union-attr]
    assert heights == {2.5}


def test_no_walls_when_spec_has_none() -> None:
    spec = WarehouseSpec(**{**DOC_SPEC.__dict__, "walls": None})
    obstacles, stations = generate_warehouse(spec, DOC_FLOOR, seed=3)
    assert not [o for o in obstacles if o.kind == "wall"]
    check_invariants(spec, DOC_FLOOR, obstacles, stations)


def test_deterministic_for_a_seed() -> None:
    a = generate_warehouse(DOC_SPEC, DOC_FLOOR, seed=5)
    b = generate_warehouse(DOC_SPEC, DOC_FLOOR, seed=5)
    assert a == b
    picks = {
        seed: [s.position for s in generate_warehouse(DOC_SPEC, DOC_FLOOR, seed)[1]]
        for seed in range(6)
    }
    assert len({tuple(p) for p in picks.values()}) > 1


def test_station_sides() -> None:
    obstacles, stations = generate_warehouse(DOC_SPEC, DOC_FLOOR, seed=3)
    top = warehouse_extent(DOC_SPEC)[1]
    shelves = [o for o in obstacles if o.kind == "shelf"]
    for s in stations:
        x, y = s.position
        if s.kind == "drop":
            assert 0.2 < y < DOC_SPEC.origin[1]
        elif s.kind in ("charge", "park"):
            assert top < y < 15.8
        else:
            # A pick station faces one shelf unit, half a depth plus the gap off its face.
            offset = DOC_SPEC.shelf.depth / 2 + PICK_GAP
            facing = [
                o
                for o in shelves
                if bounds(o)[0] < x < bounds(o)[2]
                and min(abs(y - bounds(o)[1]), abs(y - bounds(o)[3])) == pytest.approx(offset)
            ]
            assert facing, s


def test_drop_stations_spread_along_the_south_side() -> None:
    spec = WarehouseSpec(**{**DOC_SPEC.__dict__, "stations": {"drop": 4}})
    _, stations = generate_warehouse(spec, DOC_FLOOR, seed=0)
    xs = [s.position[0] for s in stations]
    assert xs == sorted(xs)
    gaps = [b - a for a, b in itertools.pairwise(xs)]
    assert gaps == pytest.approx([gaps[0]] * 3)
    assert len({s.position[1] for s in stations}) == 1


def test_seed_comes_from_the_spec_when_given() -> None:
    assert warehouse_seed(DOC_SPEC, 9) == 9
    assert warehouse_seed(WarehouseSpec(seed=4), 9) == 4


@pytest.mark.parametrize(
    ("change", "floor", "message"),
    [
        ({"origin": (10.0, 3.0)}, DOC_FLOOR, "does not fit the floor"),
        ({"origin": (0.1, 3.0)}, DOC_FLOOR, "does not fit the floor"),
        ({}, Floor((17.0, 16.0)), "does not fit the floor"),
        ({"blocks": (0, 1)}, DOC_FLOOR, "blocks"),
        ({"rows_per_block": 0}, DOC_FLOOR, "rows_per_block"),
        ({"shelves_per_row": 0}, DOC_FLOOR, "shelves_per_row"),
        ({"shelf": ShelfSize(0.0, 1.0, 2.0)}, DOC_FLOOR, "shelf"),
        ({"aisle": 0.0}, DOC_FLOOR, "aisle"),
        ({"cross_aisle": -1.0}, DOC_FLOOR, "cross_aisle"),
        ({"walls": WallSpec(0.0, 2.5)}, DOC_FLOOR, "wall"),
        ({"stations": {"pick": 200}}, DOC_FLOOR, "pick station"),
        ({"stations": {"dock": 1}}, DOC_FLOOR, "unknown station kind"),
        ({"stations": {"drop": -1}}, DOC_FLOOR, ">= 0"),
        ({"stations": {"drop": 30}}, DOC_FLOOR, "closer than"),
        ({"origin": (3.0, 1.0), "stations": {"drop": 1}}, DOC_FLOOR, "no room"),
        ({"origin": (3.0, 11.0), "stations": {"park": 1}}, DOC_FLOOR, "no room"),
    ],
)
def test_impossible_specs_raise(change: dict, floor: Floor, message: str) -> None:
    spec = WarehouseSpec(**{**DOC_SPEC.__dict__, **change})
    with pytest.raises(ValueError, match=message):
        generate_warehouse(spec, floor, seed=0)


def test_narrow_aisles_leave_no_pick_slots_inside() -> None:
    # Aisles of 1 m cannot hold a station 0.6 m clear of both rows; only outer faces remain.
    spec = WarehouseSpec(
        **{**DOC_SPEC.__dict__, "aisle": 1.0, "rows_per_block": 3, "stations": {"pick": 6}}
    )
    obstacles, stations = generate_warehouse(spec, DOC_FLOOR, seed=1)
    check_invariants(spec, DOC_FLOOR, obstacles, stations)


@given(
    cols=st.integers(1, 3),
    rows=st.integers(1, 2),
    rpb=st.integers(1, 3),
    spr=st.integers(1, 4),
    length=st.sampled_from([1.5, 2.0, 3.0]),
    depth=st.sampled_from([0.8, 1.0, 1.2]),
    aisle=st.sampled_from([2.0, 2.5, 3.0]),
    cross=st.sampled_from([2.5, 3.0, 4.0]),
    picks=st.integers(0, 6),
    seed=st.integers(0, 1000),
)
def test_generated_warehouses_keep_their_promises(
    cols: int,
    rows: int,
    rpb: int,
    spr: int,
    length: float,
    depth: float,
    aisle: float,
    cross: float,
    picks: int,
    seed: int,
) -> None:
    spec = WarehouseSpec(
        blocks=(cols, rows),
        rows_per_block=rpb,
        shelves_per_row=spr,
        shelf=ShelfSize(length, depth, 2.0),
        aisle=aisle,
        cross_aisle=cross,
        origin=(3.0, 3.0),
        stations={"pick": picks, "drop": 2, "charge": 1, "park": 1},
    )
    ex, ey = warehouse_extent(spec)
    floor = Floor((ex + 3.0, ey + 3.0))
    try:
        obstacles, stations = generate_warehouse(spec, floor, seed)
    except ValueError as exc:
        # Small layouts may lack room for that many picks; nothing else may fail.
        assert "pick station" in str(exc)
        assume(False)
    check_invariants(spec, floor, obstacles, stations)
    assert generate_warehouse(spec, floor, seed) == (obstacles, stations)
