"""`aisle plan` and `aisle planners`: table, JSON, plot, and one-line errors with exit 2."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from aisle.cli import main

DATA = Path(__file__).parent / "data"
WAREHOUSE = DATA / "warehouse-10-20-10-2-1.map"
SHIPPED = Path(__file__).parents[1] / "worlds" / "maps" / "warehouse_96x46.map"


def run_cli(capsys, *args: str) -> tuple[int, str, str]:
    code = main(list(args))
    out, err = capsys.readouterr()
    return code, out, err


def test_json_lists_one_object_per_planner_with_the_documented_keys(capsys):
    code, out, _ = run_cli(
        capsys,
        "plan",
        str(WAREHOUSE),
        "--start",
        "143,57",
        "--goal",
        "10,16",
        "--planner",
        "astar-improved",
        "--planner",
        "astar-manhattan",
        "--json",
        "--smooth",
    )
    assert code == 0
    rows = json.loads(out)
    assert [r["planner"] for r in rows] == ["astar-improved", "astar-manhattan"]
    for r in rows:
        assert {"planner", "status", "length_m", "turns", "expansions", "time_ms"} <= set(r)
        assert r["status"] == "ok"
        assert r["path"][0] == [143, 57] and r["path"][-1] == [10, 16]
        assert r["smoothed"]["length_m"] <= r["length_m"] + 1e-9
    # The scenario file's optimal length is 160.52691193.
    assert rows[0]["length_m"] == pytest.approx(160.52691193, abs=1e-6)
    assert rows[1]["length_m"] >= rows[0]["length_m"]


def plan_shipped(capsys, *extra: str) -> tuple[int, str, str]:
    """Plan corner to corner across the shipped warehouse map with extra flags."""
    return run_cli(capsys, "plan", str(SHIPPED), "--start", "1,44", "--goal", "94,1", *extra)


def test_table_names_every_planner_by_default(capsys):
    code, out, _ = plan_shipped(capsys)
    assert code == 0
    for name in ("astar-manhattan", "astar-improved", "astar-paper", "dijkstra"):
        assert name in out
    assert "length (m)" in out and "expansions" in out and "time (ms)" in out


def test_plot_is_written(tmp_path, capsys):
    out_png = tmp_path / "sub" / "plan.png"
    flags = ["--smooth", "--planner", "astar-improved", "--planner", "dijkstra"]
    code, out, _ = plan_shipped(capsys, *flags, "--plot", str(out_png))
    assert code == 0
    assert out_png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert out_png.stat().st_size > 10_000
    assert str(out_png) in out


def test_robot_radius_inflates_and_can_close_the_way(capsys):
    code, out, _ = plan_shipped(capsys, "--json", "--planner", "astar-improved", "--radius", "0.4")
    assert code == 0
    assert json.loads(out)[0]["status"] == "ok"
    code, out, _ = plan_shipped(capsys, "--json", "--planner", "astar-improved", "--radius", "2")
    assert code == 1
    assert json.loads(out)[0]["status"] != "ok"


def test_planner_status_failure_exits_one(tmp_path, capsys):
    m = tmp_path / "walled.txt"
    m.write_text("..#..\n..#..\n..#..\n")
    code, out, _ = run_cli(capsys, "plan", str(m), "--start", "0,0", "--goal", "4,0", "--json")
    assert code == 1
    assert {r["status"] for r in json.loads(out)} == {"no path"}
    code, out, _ = run_cli(capsys, "plan", str(m), "--start", "2,0", "--goal", "4,0", "--json")
    assert code == 1
    assert {r["status"] for r in json.loads(out)} == {"start occupied"}


def test_planners_lists_the_registry(capsys):
    code, out, _ = run_cli(capsys, "planners")
    assert code == 0
    assert "astar-improved" in out and "dijkstra" in out


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["plan", "missing.map", "--start", "0,0", "--goal", "1,1"], "missing.map: no such map"),
        (["plan", "{bad}", "--start", "0,0", "--goal", "1,1"], "bad.txt:2: unknown cell"),
        (["plan", "{map}", "--start", "999,0", "--goal", "1,1"], "--start 999,0 is off the map"),
        (["plan", "{map}", "--start", "0,0", "--goal", "0,2"], "--goal 0,2 is off the map"),
        (["plan", "{map}", "--start", "0,0", "--goal", "0,-1"], "--goal: expected X,Y"),
        (
            ["plan", "{map}", "--start", "0,0", "--goal", "1,1", "--planner", "rrt"],
            "unknown planner 'rrt'",
        ),
        (["plan", "{map}", "--start", "zero", "--goal", "1,1"], "--start: expected X,Y"),
        (["plan", "{map}", "--start", "0,0"], "--goal"),
        (
            ["plan", "{map}", "--start", "0,0", "--goal", "1,1", "--resolution", "0"],
            "--resolution: expected a number from 0.005 to 100, got '0'",
        ),
        (
            ["plan", "{map}", "--start", "0,0", "--goal", "1,1", "--radius", "-1"],
            "--radius: expected a number from 0 to 50, got '-1'",
        ),
        (
            ["plan", "{map}", "--start", "0,0", "--goal", "1,1", "--plot", "/proc/x/y.png"],
            "--plot /proc/x/y.png: cannot write",
        ),
        (["fly"], "invalid choice: 'fly'"),
    ],
)
def test_bad_input_is_one_line_and_exit_two(tmp_path, capsys, args, needle):
    bad = tmp_path / "bad.txt"
    bad.write_text("...\n.x.\n")
    good = tmp_path / "good.txt"
    good.write_text("...\n...\n")
    argv = [a.replace("{bad}", str(bad)).replace("{map}", str(good)) for a in args]
    code, out, err = run_cli(capsys, *argv)
    assert code == 2
    assert out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("aisle: error: ")
    assert needle in lines[0]


def test_console_script_runs_in_a_real_process(tmp_path):
    exe = Path(sys.executable).with_name("aisle")
    done = subprocess.run(
        [str(exe), "plan", str(tmp_path / "nope.map"), "--start", "0,0", "--goal", "1,1"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 2
    assert "Traceback" not in done.stderr
    assert done.stderr.count("\n") == 1
    ok = subprocess.run(
        [
            str(exe),
            "plan",
            str(SHIPPED),
            "--start",
            "1,44",
            "--goal",
            "94,1",
            "--json",
            "--planner",
            "astar-improved",
        ],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert ok.returncode == 0, ok.stderr
    assert json.loads(ok.stdout)[0]["status"] == "ok"


def test_param_reaches_the_planners_that_have_it(capsys):
    code, out, _ = plan_shipped(
        capsys,
        "--planner",
        "astar-fewest-turns",
        "--planner",
        "astar-turn-cost",
        "--param",
        "turn_cost=3",
        "--json",
    )
    assert code == 0
    fewest, weighted = json.loads(out)
    assert weighted["turns"] < fewest["turns"]
    assert weighted["length_m"] > fewest["length_m"]


@pytest.mark.parametrize(
    ("flags", "message"),
    [
        (
            ("--planner", "astar-turn-cost", "--param", "turn_cost=-1"),
            "planner 'astar-turn-cost': turn_cost must be a number of metres >= 0, got -1",
        ),
        (
            ("--planner", "astar-improved", "--param", "turn_cost=1"),
            "--param turn_cost: none of the chosen planners has it (astar-improved)",
        ),
        (("--param", "turn_cost"), "expected NAME=VALUE, e.g. turn_cost=0.5, got 'turn_cost'"),
    ],
)
def test_a_bad_param_is_one_line_and_exit_2(capsys, flags, message):
    code, out, err = plan_shipped(capsys, *flags)
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and message in err
