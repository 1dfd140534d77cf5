"""The lifelong keys of a scenario file: fleet, orders, assign, coordination and on_done: park,
their problems at FILE:LINE, the robots a fleet generates, and stations for many robots."""

from __future__ import annotations

import itertools
import math
import textwrap
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from runner.scenarios import catalog, load
from worlds.scenario import DEFAULT_COORDINATION, Floor, OrderSpec, ShelfSize, WarehouseSpec
from worlds.scenario_checks import load_world
from worlds.scenario_fields import ScenarioError
from worlds.scenario_generated import SPREAD_GAP, generated_ids
from worlds.warehouse import (
    STATION_CLEARANCE,
    STATION_ROW_PITCH,
    STATION_SPACING,
    box_clearance,
    generate_warehouse,
)
from worlds.world import World

#: A small warehouse whose four generated robots spread over the floor and work orders.
BASE = """\
name: lifelong
seed: 4
floor: {size: [20.0, 14.0], resolution: 0.1}
warehouse:
  blocks: [2, 1]
  rows_per_block: 2
  shelves_per_row: 2
  shelf: {length: 2.0, depth: 1.0, height: 2.0}
  aisle: 2.5
  cross_aisle: 3.0
  origin: [4.0, 4.0]
  stations: {pick: 4, drop: 2, charge: 0, park: 4}
fleet: {count: 6, spec: diffbot, start: spread}
orders: {rate_per_hour: 3000, pick: any, drop: any}
assign: nearest-idle
coordination: pibt
moving:
  - {name: cart, box: [1.0, 0.6, 1.0], waypoints: [[2.0, 11.0], [18.0, 11.0]], speed: 0.8}
episode: {on_done: park}
"""
CATALOG = catalog()
DIFFBOT = CATALOG.footprints["diffbot"]


def write(tmp_path: Path, text: str, name: str = "f.yaml") -> Path:
    path = tmp_path / name
    path.write_text(textwrap.dedent(text))
    return path


def world_of(tmp_path: Path, text: str, count: int | None = None) -> World:
    """The built world of a file, with ``fleet.count`` set as ``--set`` does."""
    overrides = {} if count is None else {"fleet.count": count}
    return load_world(write(tmp_path, text), CATALOG, overrides)


def problems(tmp_path: Path, text: str) -> list[str]:
    """Every problem line of a file, its path shown as F."""
    path = write(tmp_path, text)
    with pytest.raises(ScenarioError) as info:
        load_world(path, CATALOG)
    return [line.replace(str(path), "F") for line in str(info.value).splitlines()]


def line_of(text: str, needle: str) -> int:
    return next(i for i, t in enumerate(text.splitlines(), 1) if needle in t)


def test_the_lifelong_keys_become_the_model(tmp_path):
    sc = world_of(tmp_path, BASE).scenario
    assert sc.lifelong and sc.orders == OrderSpec(3000.0, None, None, None)
    assert (sc.assign, sc.coordination, sc.episode.on_done) == ("nearest-idle", "pibt", "park")
    assert sc.fleet is not None and (sc.fleet.count, sc.fleet.spec, sc.fleet.start) == (
        6,
        "diffbot",
        "spread",
    )
    assert [r.id for r in sc.robots] == [f"r00{i}" for i in range(1, 7)]
    assert all(r.tasks == () and r.spec == "diffbot" for r in sc.robots)


def test_defaults_and_named_stations(tmp_path):
    text = (
        BASE.replace("fleet: {count: 6, spec: diffbot, start: spread}", "fleet: {count: 2}")
        .replace("pick: any, drop: any", "pick: [pick_2, pick_4], drop: [drop_1]")
        .replace("assign: nearest-idle\ncoordination: pibt\n", "")
        .replace("rate_per_hour: 3000", "count: 40")
    )
    sc = world_of(tmp_path, text).scenario
    assert sc.orders == OrderSpec(None, 40, ("pick_2", "pick_4"), ("drop_1",))
    assert (sc.assign, sc.coordination) == ("nearest-idle", DEFAULT_COORDINATION)
    assert sc.fleet is not None and (sc.fleet.spec, sc.fleet.start) == ("diffbot", "spread")


def test_listed_robots_come_first_and_generated_ids_skip_theirs(tmp_path):
    text = BASE + (
        "robots:\n"
        "  - {id: r003, spec: diffbot, start: [1.0, 7.0], goal: pick_1}\n"
        "  - {id: a, spec: diffbot, start: [19.0, 7.0, 180], tasks: [pick_2, drop_1]}\n"
    )
    robots = world_of(tmp_path, text).scenario.robots
    assert [r.id for r in robots] == ["r003", "a", "r004", "r005", "r006", "r007", "r008", "r009"]
    assert robots[0].tasks == ("pick_1",)
    for a, b in itertools.combinations(robots, 2):
        assert math.dist((a.start.x, a.start.y), (b.start.x, b.start.y)) >= 2 * 0.3 + SPREAD_GAP


def test_ids_take_more_digits_past_999():
    assert generated_ids((), 2) == ["r001", "r002"]
    assert generated_ids((), 1000)[-1] == "r1000" and generated_ids((), 1000)[0] == "r0001"


@pytest.mark.parametrize(
    ("old", "new", "at", "message"),
    [
        ("count: 6, ", "count: 0, ", "fleet:", "fleet.count: must be >= 1, got 0"),
        ("count: 6, ", "", "fleet:", "fleet: missing required key 'count'"),
        ("spec: diffbot,", "spec: dirtbot,", "fleet:", "fleet.spec: unknown value 'dirtbot'"),
        ("start: spread}", "start: corner}", "fleet:", "fleet.start: unknown value 'corner'"),
        ("start: spread}", "start: park}", "fleet:",
         "fleet.start: park needs a park station per generated robot: 6 robots, 4 park stations"),
        ("rate_per_hour: 3000,", "rate_per_hour: 0,", "orders:",
         "orders.rate_per_hour: must be >= 0.01, got 0"),
        ("rate_per_hour: 3000,", "rate_per_hour: 200000,", "orders:",
         "orders.rate_per_hour: must be <= 100000, got 200000"),
        ("rate_per_hour: 3000,", "count: 0,", "orders:", "orders.count: must be >= 1, got 0"),
        ("rate_per_hour: 3000,", "rate_per_hour: 3000, count: 5,", "orders:",
         "orders: needs exactly one of 'rate_per_hour' (a Poisson stream) or 'count'"),
        ("rate_per_hour: 3000, ", "", "orders:", "orders: needs exactly one of"),
        ("pick: any", "pick: [pick_9]", "orders:", "orders.pick[0]: no station named 'pick_9'"),
        ("pick: any", "pick: [drop_1]", "orders:",
         "orders.pick[0]: station 'drop_1' is a drop station, not a pick station"),
        ("pick: any", "pick: []", "orders:", "orders.pick: expected at least 1 item"),
        ("pick: any", "pick: [pick_1, pick_1]", "orders:",
         "orders.pick[1]: duplicate station 'pick_1' (first at orders.pick[0])"),
        ("drop: any", "drop: all", "orders:", "orders.drop: expected a list, got text"),
        ("pick: any", "pick: any, due: 3", "orders:", "orders.due: unknown key"),
        ("drop: 2,", "drop: 0,", "orders:",
         "orders.drop: orders need a drop station; there is none"),
        ("assign: nearest-idle", "assign: random", "assign:",
         "assign: unknown value 'random'; expected one of nearest-idle"),
        ("coordination: pibt", "coordination: pibtt", "coordination:",
         "coordination: unknown value 'pibtt' (did you mean 'pibt'?)"),
        ("park: 4}", "park: 0}", "episode:",
         "episode.on_done: park needs at least one park station; there is none"),
        ("orders: {rate_per_hour: 3000, pick: any, drop: any}\n", "", "fleet:",
         "fleet: generated robots have no tasks of their own; add an orders: section"),
        ("fleet: {count: 6, spec: diffbot, start: spread}\n", "", "name:",
         "(document): missing required key 'robots' (or 'fleet', for generated robots)"),
    ],
)  # fmt: skip
def test_each_bad_lifelong_key_is_one_problem_at_its_line(tmp_path, old, new, at, message):
    assert old in BASE
    text = BASE.replace(old, new, 1)
    got = problems(tmp_path, text)
    assert len(got) == 1, got
    assert got[0].startswith(f"F:{line_of(text, at)} {message}"), got


def test_the_fleet_and_listed_robots_share_the_robot_limit(tmp_path):
    text = BASE.replace("count: 6,", "count: 1999,") + (
        "robots:\n"
        "  - {id: a, spec: diffbot, start: [1.0, 7.0], goal: pick_1}\n"
        "  - {id: b, spec: diffbot, start: [19.0, 7.0], goal: pick_1}\n"
    )
    assert problems(tmp_path, text) == [
        f"F:{line_of(text, 'fleet:')} fleet.count: 1999 generated and 2 listed robots; at most "
        "2000 in all"
    ]


def test_too_few_free_places_is_one_problem_at_the_fleet(tmp_path):
    got = problems(tmp_path, BASE.replace("count: 6,", "count: 400,"))
    assert len(got) == 1
    assert got[0].startswith(f"F:{line_of(BASE, 'fleet:')} fleet: room for only ")
    assert "of 400 robots spread over the floor (places 1 m apart" in got[0]


def test_a_park_start_inside_an_obstacle_names_the_generated_robot(tmp_path):
    text = BASE.replace("start: spread}", "start: park}").replace("count: 6,", "count: 5,") + (
        "stations:\n  - {name: park_x, kind: park, position: [5.0, 4.5]}\n"
    )
    got = problems(tmp_path, text)
    assert got == [
        f"F:{line_of(text, 'fleet:')} fleet.start: generated robot 'r005': inside obstacle "
        "'shelf_1'"
    ]


def test_an_order_station_out_of_reach_is_a_problem(tmp_path):
    walled = BASE + (
        "obstacles:\n"
        "  - {name: cage_s, box: [3.0, 0.2, 1.0], pose: [17.5, 1.0]}\n"
        "  - {name: cage_n, box: [3.0, 0.2, 1.0], pose: [17.5, 3.4]}\n"
        "  - {name: cage_w, box: [0.2, 2.6, 1.0], pose: [16.1, 2.2]}\n"
        "  - {name: cage_e, box: [0.2, 2.6, 1.0], pose: [18.9, 2.2]}\n"
        "stations:\n  - {name: caged, kind: pick, position: [17.5, 2.2]}\n"
    )
    text = walled.replace("pick: any", "pick: [pick_1, caged]")
    got = problems(tmp_path, text)
    assert got == [
        f"F:{line_of(text, 'orders:')} orders.pick: pick station 'caged' is unreachable from "
        "the start of robot 'r001' and 5 more on the planning grid"
    ]


def test_park_starts_stand_on_the_park_stations_facing_the_floor(tmp_path):
    sc = world_of(tmp_path, BASE.replace("start: spread}", "start: park}"), count=4).scenario
    parks = [s for s in sc.stations if s.kind == "park"]
    assert [(r.start.x, r.start.y) for r in sc.robots] == [s.position for s in parks]
    # Away from the nearest floor edge: the west wall, the north wall twice, the east wall.
    assert [s.position for s in parks] == [
        (2.65, 11.15),
        (7.55, 11.15),
        (12.45, 11.15),
        (17.35, 11.15),
    ]
    assert [r.start.yaw for r in sc.robots] == pytest.approx(
        [0, -math.pi / 2, -math.pi / 2, math.pi]
    )


def spread(tmp_path: Path, seed: int, count: int = 6) -> list[tuple[float, float]]:
    text = BASE.replace("seed: 4", f"seed: {seed}")
    robots = world_of(tmp_path, text, count=count).scenario.robots
    return [(r.start.x, r.start.y) for r in robots]


def test_spread_starts_are_the_same_for_the_same_seed_and_differ_for_another(tmp_path):
    first = spread(tmp_path, 4)
    assert spread(tmp_path, 4) == first
    assert spread(tmp_path, 5) != first


def test_spread_starts_are_free_distinct_and_away_from_stations_and_movers(tmp_path):
    world = world_of(tmp_path, BASE, count=30)
    sc = world.scenario
    starts = np.array([(r.start.x, r.start.y) for r in sc.robots])
    assert len(starts) == 30
    clearance = box_clearance(starts, sc.obstacles)
    assert np.all(clearance >= DIFFBOT.radius + 0.15 - 1e-9)
    for a, b in itertools.combinations(starts, 2):
        assert math.dist(a, b) >= 2 * DIFFBOT.radius + SPREAD_GAP - 1e-9
    for station in sc.stations:
        assert np.all(np.hypot(*(starts - station.position).T) >= 1.0)
    assert np.all(np.abs(starts[:, 1] - 11.0) >= DIFFBOT.radius + math.hypot(0.5, 0.3) + SPREAD_GAP)
    assert np.all((starts > DIFFBOT.radius) & (starts < np.array(sc.floor.size) - DIFFBOT.radius))


def test_a_count_set_from_the_command_line_generates_that_many(tmp_path):
    path = write(tmp_path, BASE)
    world = load(path, overrides={"fleet.count": 9})
    assert world.scenario.fleet is not None and world.scenario.fleet.count == 9
    assert len(world.scenario.robots) == 9


def test_a_built_world_is_not_expanded_twice(tmp_path):
    from worlds.world import build_world

    world = world_of(tmp_path, BASE)
    again = build_world(world.scenario, CATALOG.footprints)
    assert again.scenario.robots == world.scenario.robots


def test_warehouse_shift_loads_with_eighty_robots():
    sc = load("warehouse_shift").scenario
    assert len(sc.robots) == 80 and all(not r.tasks for r in sc.robots)
    assert sc.orders is not None and sc.orders.rate_per_hour == 6000
    expected = ("pibt", "nearest-idle", "park")
    assert (sc.coordination, sc.assign, sc.episode.on_done) == expected
    assert sc.episode.max_time == 1800 and sc.floor.size == (60.0, 40.0)
    assert sum(s.kind == "park" for s in sc.stations) == 20
    assert {m.kind for m in sc.moving} == {"person", "forklift"} and len(sc.moving) == 4


def test_eighty_park_stations_fit_warehouse_shift_in_two_lines():
    world = load(
        "warehouse_shift", overrides={"warehouse.stations.park": 80, "fleet.start": "park"}
    )
    sc = world.scenario
    parks = [s for s in sc.stations if s.kind == "park"]
    assert len(parks) == 80 and len(sc.robots) == 80
    lines = sorted({s.position[1] for s in parks})
    assert len(lines) == 2 and lines[1] - lines[0] == pytest.approx(STATION_ROW_PITCH)


SPEC = WarehouseSpec(
    blocks=(2, 1),
    rows_per_block=2,
    shelves_per_row=2,
    shelf=ShelfSize(2.0, 1.0, 2.0),
    aisle=2.5,
    cross_aisle=3.0,
    origin=(2.0, 2.0),
)


@pytest.mark.parametrize(("parks", "lines"), [(8, 1), (13, 1), (20, 2), (30, 3)])
def test_park_stations_take_more_lines_when_one_is_too_short(parks, lines):
    spec = WarehouseSpec(**{**SPEC.__dict__, "stations": {"pick": 2, "drop": 2, "park": parks}})
    floor = Floor((17.0, 16.0), 0.1)
    obstacles, stations = generate_warehouse(spec, floor, seed=3)
    north = [s for s in stations if s.kind == "park"]
    assert len(north) == parks and len({s.position[1] for s in north}) == lines
    pts = np.array([s.position for s in stations])
    assert np.all(box_clearance(pts, obstacles) >= STATION_CLEARANCE - 1e-9)
    for a, b in itertools.combinations(pts, 2):
        assert math.dist(a, b) >= STATION_SPACING - 1e-9


def test_too_many_park_stations_say_how_many_fit():
    spec = WarehouseSpec(**{**SPEC.__dict__, "stations": {"park": 60}})
    with pytest.raises(
        ValueError, match=r"holds 4 line\(s\) of at most 13 \(2.4 m apart\), 52 in all"
    ):
        generate_warehouse(spec, Floor((17.0, 16.0), 0.1), seed=3)


@settings(max_examples=12)
@given(seed=st.integers(0, 2**32), count=st.integers(1, 30))
def test_any_seed_spreads_any_count_on_free_distinct_places(tmp_path_factory, seed, count):
    tmp_path = tmp_path_factory.mktemp("spread")
    world = world_of(tmp_path, BASE.replace("seed: 4", f"seed: {seed}"), count=count)
    starts = [(r.start.x, r.start.y) for r in world.scenario.robots]
    assert len(starts) == len(set(starts)) == count
    for xy in starts:
        assert not world.collision.static_hits(DIFFBOT.radius + 0.1, DIFFBOT.height, xy)
