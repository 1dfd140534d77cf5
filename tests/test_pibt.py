"""PIBT on the roadmap, in lockstep: robots never share a place, move only along lanes, and
every robot keeps reaching goals (no deadlock, no livelock) on a warehouse roadmap."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from planners.coordination.ideal import run_lockstep
from planners.coordination.pibt import PibtCoordinator, PibtParams
from runner.scenarios import load
from worlds.roadmap import PLACE_MARGIN, build_roadmap

RADIUS = 0.3


@pytest.fixture(scope="module")
def roadmap():
    world = load("warehouse_small")
    sc = world.scenario
    return build_roadmap(
        world.inflated_grid(RADIUS + PLACE_MARGIN), sc.floor.size, sc.stations, RADIUS
    )


class Goals:
    """Lifelong goals: a robot standing on its goal place draws the next one."""

    def __init__(self, roadmap, n: int, rng: np.random.Generator) -> None:
        self.rm, self.rng = roadmap, rng
        self.goal = rng.integers(0, roadmap.size, n)
        self.reached = np.zeros(n, dtype=np.int64)

    def __call__(self, t: float, xy: np.ndarray):
        here = np.array([self.rm.nearest(p) for p in xy])
        done = here == self.goal
        self.reached += done
        self.goal[done] = self.rng.integers(0, self.rm.size, int(done.sum()))
        return self.rm.centres[self.goal], np.ones(len(xy), dtype=bool)


def _run(roadmap, n: int, seed: int, steps: int):
    rng = np.random.default_rng(seed)
    starts = roadmap.centres[rng.choice(roadmap.size, n, replace=False)]
    goals = Goals(roadmap, n, rng)
    coord = PibtCoordinator(roadmap, np.random.default_rng(seed + 1))
    result = run_lockstep(roadmap, coord, starts, goals, steps, 1.0, RADIUS)
    return result, goals, coord


@given(seed=st.integers(0, 10_000), n=st.integers(2, 40))
@settings(max_examples=12, deadline=None)
def test_robots_never_share_a_place_and_move_one_lane_at_a_time(roadmap, seed, n) -> None:
    result, _, _ = _run(roadmap, n, seed, 60)
    assert result.most_on_one_place == 1
    # Each step is along one lane: to a neighbouring place, straight or diagonal.
    lanes = {(int(a), int(b)) for a, row in enumerate(roadmap.neighbours) for b in row if b >= 0}
    lanes |= {(int(a), int(b)) for a, row in enumerate(roadmap.diagonals) for b in row if b >= 0}
    place = {tuple(c): k for k, c in enumerate(roadmap.centres.tolist())}
    corners = {
        (int(a), int(roadmap.diagonals[a, d])): [int(c) for c in roadmap.corners[a, d] if c >= 0]
        for a, d in zip(*np.nonzero(roadmap.diagonals >= 0), strict=True)
    }
    for before, after in zip(result.positions[:-1], result.positions[1:], strict=True):
        at = {place[tuple(p)] for p in before.tolist()} | {place[tuple(q)] for q in after.tolist()}
        for p, q in zip(before.tolist(), after.tolist(), strict=True):
            lane = (place[tuple(p)], place[tuple(q)])
            assert p == q or lane in lanes
            # Nobody stands beside a diagonal while a robot crosses it.
            assert not at.intersection(corners.get(lane, []))
    # No two robots ever stand closer than neighbouring places allow.
    for frame in result.positions:
        d = np.hypot(*(frame[:, None] - frame[None]).transpose(2, 0, 1))
        np.fill_diagonal(d, np.inf)
        assert d.min() >= 2 * RADIUS + 0.1


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_a_dense_lifelong_fleet_keeps_reaching_goals(roadmap, seed) -> None:
    n = 60  # about one robot per six places
    _result, goals, _ = _run(roadmap, n, seed, 400)
    assert goals.reached.min() >= 1, "a robot never reached a goal"
    assert goals.reached.sum() >= 3 * n


def test_same_seed_same_moves(roadmap) -> None:
    a, _, _ = _run(roadmap, 20, 5, 50)
    b, _, _ = _run(roadmap, 20, 5, 50)
    assert np.array_equal(a.positions, b.positions)


@pytest.mark.parametrize(
    ("field", "value"),
    [("ready_margin", -0.1), ("mover_gap", float("nan")), ("diagonal_sparse", -0.01),
     ("diagonal_sparse", float("inf")), ("diagonal_quiet", -1), ("diagonal_quiet", 1.5),
     ("arrive_s", -1.0)],
)  # fmt: skip
def test_parameters_that_make_no_rule_are_refused_by_name(field: str, value: float) -> None:
    with pytest.raises(ValueError, match=f"PibtParams.{field} "):
        PibtParams(**{field: value})
