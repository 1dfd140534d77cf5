"""`aisle local`: the table and JSON of local planners, random runs, plots and bad input."""

from __future__ import annotations

import json

import pytest

from aisle.cli import main

KEYS = {"planner", "runs", "arrival_rate", "collisions", "length_m", "turns", "sim_time_s",
        "annealing_iterations", "wall_ms"}  # fmt: skip


def _json(capsys, *args: str) -> tuple[int, list[dict]]:
    code = main(["local", *args, "--json"])
    return code, json.loads(capsys.readouterr().out)


def test_trap_single_shows_the_trap_and_the_escape(capsys):
    code, rows = _json(capsys, "trap_single", "--planner", "apf", "--planner", "apf-improved-sa")
    assert code == 1  # not every planner arrived
    by = {r["planner"]: r for r in rows}
    assert all(set(r) >= KEYS for r in rows)
    assert by["apf"]["arrival_rate"] == 0.0 and by["apf"]["length_m"] is None
    assert by["apf-improved-sa"]["arrival_rate"] == 1.0
    assert 0 < by["apf-improved-sa"]["annealing_iterations"] <= 30
    assert by["apf-improved-sa"]["length_m"] > 8.0
    assert all(r["collisions"] == 0 for r in rows)


def test_random_runs_are_seeded_and_repeatable(capsys):
    args = ("paper_minor", "--planner", "apf-improved-sa-vtp", "--runs", "3", "--seed", "9")
    _, first = _json(capsys, *args)
    _, second = _json(capsys, *args)
    for a, b in zip(first, second, strict=True):
        a.pop("wall_ms")
        b.pop("wall_ms")
        assert a == b
    assert first[0]["runs"] == 3


def test_table_and_plot(tmp_path, capsys):
    out = tmp_path / "local.png"
    main(["local", "trap_single", "--planner", "apf-improved-sa", "--plot", str(out)])
    text = capsys.readouterr().out
    assert "trap_single: robot r1 from (1, 5) to (9, 5)" in text
    assert "apf-improved-sa" in text and "100.0 %" in text
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["trap_single", "--planner", "rrt"], "unknown local planner 'rrt'"),
        (["trap_single", "--runs", "0"], "--runs: expected a whole number from 1 to 10000"),
        (["trap_single", "--max-time", "-1"], "--max-time: expected a number from 0.01 to 86400"),
        (["nowhere.yaml"], "nowhere.yaml:1 (document): no such scenario file"),
        (["trap_single", "--plot", "/proc/none/x.png"], "--plot /proc/none/x.png: cannot write"),
        (["trap_single", "--global", "astar-best"], "unknown planner 'astar-best'"),
    ],
)
def test_bad_input_is_one_line_and_exit_two(capsys, args, needle):
    assert main(["local", *args]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and needle in err[0]


def test_following_a_global_path_gets_plain_fields_past_the_trap(capsys):
    code, rows = _json(capsys, "trap_single", "--planner", "apf-improved", "--global",
                       "astar-improved")  # fmt: skip
    assert code == 0
    assert rows[0]["arrival_rate"] == 1.0 and rows[0]["collisions"] == 0
