"""Held places: a robot frees the places it has left once nobody entering them can touch it on
the rest of its way, never its target; its corridor brings it back onto its lane; and PIBT
says whom a waiting robot waits for (nobody when a person holds it up)."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from planners.coordination.base import NOBODY, FleetView
from planners.coordination.holds import FREE, LANE_TOLERANCE, Holds
from planners.coordination.pibt import PibtCoordinator
from worlds.grid import OccupancyGrid
from worlds.roadmap import build_roadmap

RADIUS = 0.3
#: Centre-to-centre distance at which a robot entering a place cannot touch one leaving it.
CLEAR = 2 * RADIUS + 0.05


@pytest.fixture(scope="module")
def open_floor():
    """An empty 8 m x 6 m floor: a plain lattice of places."""
    grid = OccupancyGrid(np.zeros((60, 80), dtype=bool), 0.1, (0.0, 0.0), name="open")
    return build_roadmap(grid, (8.0, 6.0), [], RADIUS)


def _place(rm, i: int, j: int) -> int:
    p = rm.place_at((i, j))
    assert p >= 0
    return p


def _holds_along(rm, cells: list[tuple[int, int]]) -> Holds:
    holds = Holds(rm, 1)
    for c in cells:
        holds.grant(0, _place(rm, *c))
    return holds


def test_places_round_a_corner_are_freed_once_the_robot_is_clear(open_floor) -> None:
    rm = open_floor
    holds = _holds_along(rm, [(2, 2), (3, 2), (3, 3)])
    a, b, c = holds.held[0]
    # At the corner's far end the robot is clear of the first two places.
    holds.release_behind(0, rm.centres[c], CLEAR)
    assert holds.held[0] == [c]
    assert holds.holder[a] == FREE and holds.holder[b] == FREE and holds.holder[c] == 0


def test_a_place_is_kept_while_the_robot_is_still_near_it(open_floor) -> None:
    rm = open_floor
    holds = _holds_along(rm, [(2, 2), (3, 2)])
    a, b = holds.held[0]
    near = rm.centres[a] + 0.5 * CLEAR * (rm.centres[b] - rm.centres[a]) / np.hypot(
        *(rm.centres[b] - rm.centres[a])
    )
    holds.release_behind(0, near, CLEAR)
    assert holds.held[0] == [a, b]
    assert holds.holder[a] == 0


@given(x=st.floats(0.0, 8.0), y=st.floats(0.0, 6.0))
@settings(max_examples=60, deadline=None)
def test_the_target_is_never_freed(open_floor, x: float, y: float) -> None:
    holds = _holds_along(open_floor, [(2, 2), (3, 2), (4, 2)])
    target = holds.target(0)
    holds.release_behind(0, np.array([x, y]), CLEAR)
    assert holds.target(0) == target
    assert holds.holder[target] == 0


def _release_on_a_turning_way(rm, x: float, y: float):
    """A robot on a way with a turn releases behind it at (x, y): the places it held, those
    it keeps, the index of its stretch and the way still ahead of it."""
    holds = _holds_along(rm, [(2, 2), (3, 2), (3, 3), (4, 3)])
    before = list(holds.held[0])
    xy = np.array([x, y])
    at = holds.progress(0, xy)
    holds.release_behind(0, xy, CLEAR)
    ahead = [xy, *(rm.centres[p] for p in before[at + 1 :])]
    return before, holds.held[0], at, ahead


def _gaps(c: np.ndarray, ahead: list[np.ndarray]) -> list[float]:
    """Distance from c to each stretch of the way ahead (a point where it has none)."""
    gaps = []
    for s, e in itertools.pairwise(ahead):
        f = np.clip(np.dot(c - s, e - s) / max(np.dot(e - s, e - s), 1e-12), 0, 1)
        gaps.append(float(np.hypot(*(c - (s + f * (e - s))))))
    return gaps or [float(np.hypot(*(ahead[0] - c)))]


@given(x=st.floats(0.0, 8.0), y=st.floats(0.0, 6.0))
@settings(max_examples=60, deadline=None)
def test_a_freed_place_is_clear_of_the_robot_and_of_the_way_ahead(
    open_floor, x: float, y: float
) -> None:
    before, kept, _, ahead = _release_on_a_turning_way(open_floor, x, y)
    for p in set(before) - set(kept):
        c = open_floor.centres[p]
        assert np.hypot(*(ahead[0] - c)) >= CLEAR - 1e-9
        assert min(_gaps(c, ahead)) >= CLEAR - 1e-9


@given(x=st.floats(0.0, 8.0), y=st.floats(0.0, 6.0))
@settings(max_examples=60, deadline=None)
def test_a_passed_place_is_kept_only_while_the_way_ahead_comes_near_it(
    open_floor, x: float, y: float
) -> None:
    before, kept, at, ahead = _release_on_a_turning_way(open_floor, x, y)
    for p in set(before[: at + 1]) & set(kept):
        assert min(_gaps(open_floor.centres[p], ahead)) < CLEAR + 1e-9


#: Four separate ways over the open floor's lattice, one per robot (a robot holding two
#: places, round a turn, among them).
WAYS = (
    ((0, 0), (1, 0), (1, 1), (2, 1)),
    ((4, 0), (5, 0), (6, 0)),
    ((0, 3), (0, 4), (1, 4), (2, 4), (2, 5)),
    ((5, 3), (5, 4)),
)


@given(xy=st.lists(st.tuples(st.floats(0.0, 8.0), st.floats(0.0, 6.0)), min_size=1, max_size=4))
@settings(max_examples=60, deadline=None)
def test_freeing_many_robots_at_once_matches_one_at_a_time(open_floor, xy) -> None:
    rm = open_floor
    n = len(xy)
    one, many = Holds(rm, n), Holds(rm, n)
    for r in range(n):
        for c in WAYS[r]:
            one.grant(r, _place(rm, *c))
            many.grant(r, _place(rm, *c))
    at = np.array(xy, dtype=float)
    for r in range(n):
        one.release_behind(r, at[r], CLEAR)
    many.release_behind_many(np.arange(n), at, np.full(n, CLEAR))
    assert one.held == many.held
    assert np.array_equal(one.holder, many.holder)
    assert np.array_equal(one.counts, many.counts)


def test_a_robot_off_its_lane_is_steered_back_onto_it(open_floor) -> None:
    rm = open_floor
    holds = _holds_along(rm, [(2, 2), (3, 2)])
    a, b = (rm.centres[p] for p in holds.held[0])
    beside = a + 0.3 * (b - a) + np.array([0.0, 0.15])
    corridor = holds.corridor(0, beside, None)
    assert np.allclose(corridor[0], beside)
    on_lane = corridor[1]
    assert abs(on_lane[1] - a[1]) < 1e-9 and a[0] < on_lane[0] < b[0]
    assert np.allclose(corridor[-1], b)
    # A robot on the lane's line drives straight on to the next place.
    on_line = a + 0.3 * (b - a) + np.array([0.0, LANE_TOLERANCE / 2])
    assert len(holds.corridor(0, on_line, None)) == 2


def _view(xy, goals, movers=None, time: float = 0.0) -> FleetView:
    n = len(xy)
    return FleetView(
        time, np.asarray(xy, dtype=float), np.zeros(n), np.zeros(n), np.full(n, RADIUS),
        np.ones(n), np.ones(n, dtype=bool), np.ones(n, dtype=bool),
        np.asarray(goals, dtype=float), np.ones(n, dtype=bool),
        np.zeros((0, 4)) if movers is None else np.asarray(movers, dtype=float),
    )  # fmt: skip


@pytest.fixture(scope="module")
def corridor():
    """A one-lane corridor 8 m long: a single row of places, no way round."""
    occupied = np.ones((30, 80), dtype=bool)
    occupied[14:16, :] = False  # free only about y = 1.45 m (the grid is inflated)
    grid = OccupancyGrid(occupied, 0.1, (0.0, 0.0), name="corridor")
    rm = build_roadmap(grid, (8.0, 3.0), [], RADIUS)
    assert rm.size > 5 and len(np.unique(rm.cells[:, 1])) == 1, "not one row of places"
    return rm


def _row(rm) -> list[int]:
    return [int(p) for p in np.argsort(rm.centres[:, 0])]


def test_a_robot_held_up_by_a_person_waits_for_no_robot(corridor) -> None:
    rm = corridor
    row = _row(rm)
    behind, here, goal = row[0], row[1], row[-1]
    person = rm.centres[here] + np.array([1.6, 0.0])
    coord = PibtCoordinator(rm, np.random.default_rng(0))
    # Robot 0 heads east behind a person walking east on the lane; robot 1 stands on its
    # goal behind robot 0.
    view = _view(
        [rm.centres[here], rm.centres[behind]], [rm.centres[goal], rm.centres[behind]],
        [[*person, 0.0, 0.3]],
    )  # fmt: skip
    coord.reset(view)
    step = coord.step(view)
    assert step.waiting[0]
    assert step.waits_for[0] == NOBODY


def test_a_robot_pushed_out_of_the_way_keeps_to_its_new_place(corridor) -> None:
    rm = corridor
    row = _row(rm)
    # Robot 1 stands on its goal; robot 0, behind it, has a goal beyond it.
    coord = PibtCoordinator(rm, np.random.default_rng(0))
    xy = [rm.centres[row[0]], rm.centres[row[1]]]
    view = _view(xy, [rm.centres[row[-1]], rm.centres[row[1]]])
    coord.reset(view)
    coord.step(view)
    assert coord.holds.target(1) == row[2], "robot 1 was not pushed on"
    # Stopped a little way along (close enough to ask for its next place), it does not
    # turn back onto its goal behind it.
    xy[1] = rm.centres[row[1]] + 0.4 * (rm.centres[row[2]] - rm.centres[row[1]])
    view = _view(xy, [rm.centres[row[-1]], rm.centres[row[1]]])
    for _ in range(3):
        coord.step(view)
        assert coord.holds.target(1) == row[2]


def test_a_robot_driving_onto_its_goal_is_not_pushed_off_it(corridor) -> None:
    rm = corridor
    row = _row(rm)
    # Robot 1 is 0.4 m short of its goal, on the place it is cleared to; robot 0, on the
    # place behind, has a goal beyond it.
    coord = PibtCoordinator(rm, np.random.default_rng(0))
    short = rm.centres[row[2]] - np.array([0.4, 0.0])
    goals = [rm.centres[row[-1]], rm.centres[row[2]]]
    for t in (0.0, 1.0, coord.params.arrive_s):
        view = _view([rm.centres[row[1]], short], goals, time=t)
        if t == 0.0:
            coord.reset(view)
        step = coord.step(view)
        assert coord.holds.target(1) == row[2], "robot 1 was pushed off its goal"
        assert step.waiting[0] and step.waits_for[0] == 1
    # Held up short of its goal for longer than that, it is pushed on like any robot.
    coord.step(_view([rm.centres[row[1]], short], goals, time=coord.params.arrive_s + 0.5))
    assert coord.holds.target(1) == row[3], "robot 1, held up short of its goal, stayed"


def test_a_robot_on_its_goal_is_pushed_on(corridor) -> None:
    rm = corridor
    row = _row(rm)
    coord = PibtCoordinator(rm, np.random.default_rng(0))
    view = _view(
        [rm.centres[row[1]], rm.centres[row[2]]], [rm.centres[row[-1]], rm.centres[row[2]]]
    )
    coord.reset(view)
    coord.step(view)
    assert coord.holds.target(1) == row[3], "robot 1, on its goal, was not pushed on"


def test_a_robot_at_a_station_off_the_roadmap_holds_the_places_it_reaches_into(
    open_floor,
) -> None:
    rm = open_floor
    here, beside = _place(rm, 3, 3), _place(rm, 2, 3)
    # A station 0.4 m from its place toward the next one: a robot standing there is
    # closer than two radii to that place.
    station = rm.centres[here] + 0.4 * (rm.centres[beside] - rm.centres[here]) / np.hypot(
        *(rm.centres[beside] - rm.centres[here])
    )
    far = rm.centres[_place(rm, 6, 1)]
    coord = PibtCoordinator(rm, np.random.default_rng(0))
    view = _view([rm.centres[here], rm.centres[beside]], [station, rm.centres[beside]])
    coord.reset(view)
    step = coord.step(view)
    # Robot 1 stands beside: robot 0 waits on its place for it, not at the station.
    assert step.waiting[0] and step.waits_for[0] == 1
    end = coord.holds.corridor(0, view.xy[0], None)[-1]
    assert np.allclose(end, rm.centres[here])
    # Robot 1 has gone: robot 0 holds the place beside and is cleared onto the station.
    view = _view([rm.centres[here], far], [station, far])
    coord.holds.release_all(1)
    step = coord.step(view)
    assert coord.holds.holder[beside] == 0 and beside in coord.holds.side[0]
    assert np.allclose(step.corridors[0][-1], station)
    # Back on its place after the station, it lets the place beside go.
    view = _view([rm.centres[here], far], [rm.centres[_place(rm, 3, 4)], far])
    coord.step(view)
    assert coord.holds.holder[beside] != 0 and not coord.holds.side[0]


def test_a_robot_waiting_beside_a_station_for_it_is_pushed_aside(open_floor) -> None:
    rm = open_floor
    here, beside = _place(rm, 3, 3), _place(rm, 2, 3)
    station = rm.centres[here] + 0.4 * (rm.centres[beside] - rm.centres[here]) / np.hypot(
        *(rm.centres[beside] - rm.centres[here])
    )
    coord = PibtCoordinator(rm, np.random.default_rng(0))
    xy = [rm.centres[here], rm.centres[beside]]
    view = _view(xy, [station, rm.centres[beside]])
    coord.reset(view)
    coord.step(view)
    # A second later robot 1, beside, wants the same station: it waits for robot 0's
    # place, and robot 0, on it and first in line, needs the place robot 1 stands on.
    for k in range(1, 8):
        view = _view(xy, [station, station], time=float(k))
        step = coord.step(view)
        assert coord.holds.holder[here] == 0, "robot 0 was pushed off the station's place"
        if 0 in step.corridors and np.allclose(step.corridors[0][-1], station):
            break
        xy = [rm.centres[coord.holds.target(i)] for i in range(2)]
    else:
        pytest.fail("robot 0 never drove onto its station")
    assert coord.holds.holder[beside] == 0


def test_a_diagonal_is_taken_only_with_its_corners_held(open_floor) -> None:
    rm = open_floor
    start, goal = _place(rm, 2, 2), _place(rm, 5, 5)
    coord = PibtCoordinator(rm, np.random.default_rng(0))
    view = _view([rm.centres[start]], [rm.centres[goal]])
    coord.reset(view)
    coord.step(view)
    target = coord.holds.target(0)
    assert tuple(rm.cells[target]) == (3, 3), "the free diagonal toward the goal was not taken"
    corners = {_place(rm, 3, 2), _place(rm, 2, 3)}
    assert set(coord.holds.side[0]) == corners
    assert all(coord.holds.holder[c] == 0 for c in corners)
    # At the far end of the lane the robot is clear of both corners: they are free again.
    view = _view([rm.centres[target]], [rm.centres[goal]])
    coord.step(view)
    assert all(coord.holds.holder[c] == FREE for c in corners)


def test_no_diagonal_next_to_another_robot(open_floor) -> None:
    rm = open_floor
    start, goal = _place(rm, 2, 2), _place(rm, 5, 5)
    other = _place(rm, 4, 3)  # one step from the diagonal's far end
    coord = PibtCoordinator(rm, np.random.default_rng(0))
    view = _view([rm.centres[start], rm.centres[other]], [rm.centres[goal], rm.centres[other]])
    coord.reset(view)
    coord.step(view)
    assert tuple(rm.cells[coord.holds.target(0)]) in {(3, 2), (2, 3)}
    assert not coord.holds.side[0]


def test_a_robot_never_steps_into_the_way_of_a_person(open_floor) -> None:
    rm = open_floor
    start, goal = _place(rm, 1, 3), _place(rm, 7, 3)
    # A person stands two places east of the robot, facing it.
    person = rm.centres[_place(rm, 3, 3)]
    coord = PibtCoordinator(rm, np.random.default_rng(0))
    view = _view([rm.centres[start]], [rm.centres[goal]], [[*person, np.pi, 0.3]])
    coord.reset(view)
    coord.step(view)
    bubble = coord._mover_bubbles(view)
    assert bubble[coord.holds.target(0)] == 0


def test_a_robot_a_person_walks_toward_turns_back_to_the_place_behind_it(open_floor) -> None:
    rm = open_floor
    behind, here, goal = _place(rm, 3, 2), _place(rm, 3, 3), _place(rm, 3, 5)
    # A person two places east walks west along the robot's row; robots that cannot be
    # pushed stand north and west of it, so the only way out of the person's way is back.
    person = [*rm.centres[_place(rm, 5, 3)], np.pi, 0.3]
    others = [rm.centres[_place(rm, 3, 4)], rm.centres[_place(rm, 2, 3)]]
    coord = PibtCoordinator(rm, np.random.default_rng(0))
    xy = [rm.centres[behind] + 0.3 * (rm.centres[here] - rm.centres[behind]), *others]
    view = _view(xy, [rm.centres[goal], *others], [person])
    view.active[1:] = False
    coord.reset(view)
    coord.holds.release_all(0)
    coord.holds.grant(0, behind)
    coord.holds.grant(0, here)
    bubble = coord._mover_bubbles(view)
    assert bubble[here] == 2 and bubble[behind] == 1
    step = coord.step(view)
    assert coord.holds.target(0) == behind
    assert np.allclose(step.corridors[0][-1], rm.centres[behind])
    # Once clear of the place it turned away from, it lets it go.
    view = _view([rm.centres[behind], *others], [rm.centres[goal], *others], [person])
    view.active[1:] = False
    coord.step(view)
    assert coord.holds.holder[here] != 0
