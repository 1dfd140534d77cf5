"""The paper's experiment 1 on our deterministic 30 x 30 stand-in map."""

from __future__ import annotations

from planners.metrics import count_turns
from planners.registry import make_planner
from runner.reproduce.global_runs import turn_totals
from worlds.layouts import (
    PAPER_EXP1_PAIRS,
    paper_exp1_cell,
    paper_exp1_grid,
)


def _run(name: str):
    grid = paper_exp1_grid()
    planner = make_planner(name)
    return [planner.plan(grid, paper_exp1_cell(s), paper_exp1_cell(g)) for s, g in PAPER_EXP1_PAIRS]


def test_improved_is_never_longer_and_manhattan_is_strictly_longer_once():
    improved, manhattan = _run("astar-improved"), _run("astar-manhattan")
    assert all(r.ok for r in improved + manhattan)
    for a, b in zip(improved, manhattan, strict=True):
        assert a.cost <= b.cost + 1e-9
    assert any(b.cost > a.cost + 1e-6 for a, b in zip(improved, manhattan, strict=True))


def test_depth_tie_break_turns_less_than_the_literal_cross_track_order():
    improved, literal = _run("astar-improved"), _run("astar-cross-track")
    for a, b in zip(improved, literal, strict=True):
        assert a.cost == b.cost or abs(a.cost - b.cost) < 1e-9
    assert sum(count_turns(r.path) for r in improved) < sum(count_turns(r.path) for r in literal)


def test_tie_break_expands_fewer_nodes_than_plain_octile():
    improved, plain = _run("astar-improved"), _run("astar-octile")
    assert sum(r.expansions for r in improved) < sum(r.expansions for r in plain)


def test_over_a_family_of_random_stand_ins_improved_is_shorter_and_turns_less():
    """Per pair the turn count can go either way; over many maps the direction is clear."""
    totals = turn_totals(40, ("astar-manhattan", "astar-improved"))
    assert totals.maps >= 20
    assert totals.pairs_longer("astar-improved", "astar-manhattan") == 0
    assert totals.total("astar-improved") < totals.total("astar-manhattan")
