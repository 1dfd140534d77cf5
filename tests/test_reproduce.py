"""`aisle reproduce`: its tables hold what `aisle plan` and `aisle local` print for the same
inputs; a bad output folder is one line and exit 2."""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from aisle.cli import main
from aisle.commands.reproduce import write_report
from runner.reproduce.experiments import Sizes, reproduce
from runner.reproduce.global_runs import IMPROVED, ORIGINAL, exp1_cells, random_exp1_grid
from runner.reproduce.local_jobs import local_jobs, run_local_jobs
from worlds.layouts import PAPER_EXP1_PAIRS
from worlds.mapfiles import to_movingai_text

ROOT = Path(__file__).resolve().parents[1]
FULL_STACK = "apf-improved-sa-vtp"
TINY = Sizes(pairs=2, random_maps=3, trap_seeds=1)


def cli_json(capsys: pytest.CaptureFixture[str], *args: str) -> list[dict]:
    """Run one `aisle` command in this process and read its --json output."""
    capsys.readouterr()
    main([*args, "--json"])
    return json.loads(capsys.readouterr().out)


def table(report: str, heading: str) -> list[list[str]]:
    """The body rows of the first Markdown table under ``heading``, as stripped cells."""
    lines = report[report.index(f"{heading}\n") :].splitlines()
    start = next(i for i, line in enumerate(lines) if line.startswith("|"))
    rows = []
    for line in lines[start + 2 :]:
        if not line.startswith("|"):
            break
        rows.append([c.strip() for c in line.strip("|").split("|")])
    return rows


def row(rows: list[list[str]], **cells: str) -> list[str]:
    """The one row whose cells at the given positions (``c0=``, ``c2=``, ...) match."""
    want = {int(k[1:]): v for k, v in cells.items()}
    (found,) = [r for r in rows if all(r[i] == v for i, v in want.items())]
    return found


def check_exp1(report: str, out: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """Each pair's rows equal `aisle plan` run with the command the report gives."""
    rows = table(report, "## Table I: experiment 1 on the stand-in map")
    commands = re.findall(r"^    aisle plan (\S+) --start (\S+) --goal (\S+)", report, re.M)
    assert len(commands) == len(PAPER_EXP1_PAIRS)
    for number, (path, start, goal) in enumerate(commands, start=1):
        plans = cli_json(capsys, "plan", str(out / path), "--start", start, "--goal", goal,
                         "--planner", ORIGINAL, "--planner", IMPROVED)  # fmt: skip
        for plan in plans:
            r = row(rows, c0=str(number), c2=plan["planner"])
            assert float(r[4]) == pytest.approx(plan["length_m"], abs=0.005)
            assert int(r[6]) == plan["turns"]
            assert int(r[8]) == plan["expansions"]


def check_turns(report: str, seeds: int, tmp: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """The turn totals equal the sum of `aisle plan`'s turns on every counted random map."""
    rows = table(report, "## Turns over random stand-ins")
    totals = {ORIGINAL: 0, IMPROVED: 0}
    maps = 0
    for seed in range(seeds):
        grid = random_exp1_grid(seed)
        path = tmp / f"random-{seed}.map"
        path.write_text(to_movingai_text(grid), encoding="utf-8")
        found: dict[str, int] = dict.fromkeys(totals, 0)
        counted = True
        for s, g in exp1_cells():
            ends = [",".join(map(str, grid.to_top_left(c))) for c in (s, g)]
            plans = cli_json(capsys, "plan", str(path), "--start", ends[0], "--goal", ends[1],
                             "--planner", ORIGINAL, "--planner", IMPROVED)  # fmt: skip
            counted &= all(p["status"] == "ok" for p in plans)
            for p in plans:
                found[p["planner"]] += p["turns"] or 0
        if counted:
            maps += 1
            totals = {k: totals[k] + found[k] for k in totals}
    for name, total in totals.items():
        r = row(rows, c0=name)
        assert (int(r[1]), int(r[3])) == (maps, total)


def check_local(report: str, capsys: pytest.CaptureFixture[str], pairs: int) -> None:
    """The full stack's row on paper_minor, alone and following a path, and on trap_single,
    equal `aisle local` for the same scenario, runs and seed."""
    rows = table(report, "### paper_minor")
    r = row(rows, c0=FULL_STACK)
    base = ["local", "paper_minor", "--runs", str(pairs), "--seed", "0", "--planner", FULL_STACK]
    for offset, extra in ((2, []), (6, ["--global", IMPROVED])):
        (got,) = cli_json(capsys, *base, *extra)
        assert float(r[offset].rstrip(" %")) == pytest.approx(100 * got["arrival_rate"], abs=0.05)
        assert int(r[offset + 1]) == got["collisions"]
        want = "-" if got["turns"] is None else f"{got['turns']:.1f}"
        assert r[offset + 2] == want
    traps = table(report, "## Local minima")
    t = row(traps, c0="trap_single", c1=FULL_STACK)
    seeds = int(t[3].split("/")[1])
    got = [
        cli_json(capsys, "local", "trap_single", "--seed", str(k), "--planner", FULL_STACK)[0]
        for k in range(seeds)
    ]
    assert t[3] == f"{sum(round(g['arrival_rate']) for g in got)}/{seeds}"
    iterations = [g["annealing_iterations"] for g in got if g["annealing_iterations"] is not None]
    assert t[4] == (f"{np.mean(iterations):.1f}" if iterations else "-")


def test_tables_match_aisle_plan_and_aisle_local(tmp_path, capsys):
    repro = reproduce(TINY, workers=1, planners=(FULL_STACK,))
    report = write_report(repro, tmp_path, "Test run.").read_text(encoding="utf-8")
    assert repro.errors == ()
    for png in ("exp1_paths.png", "arrival.png"):
        assert 0 < (tmp_path / png).stat().st_size < 200_000
    check_exp1(report, tmp_path, capsys)
    check_turns(report, TINY.random_maps, tmp_path, capsys)
    check_local(report, capsys, TINY.pairs)
    verdicts = re.findall(r"\*\*(reproduced|not reproduced|not testable)\*\*", report)
    assert len(verdicts) == len(table(report, "## Claims")) >= 10


def test_local_jobs_on_the_pool_drive_as_in_this_process():
    jobs = local_jobs("trap_single", ["apf-improved"], None, None, 0)
    jobs += local_jobs("trap_multi", ["apf-improved"], None, None, 0)
    here = run_local_jobs(jobs, workers=1)
    pooled = run_local_jobs(jobs, workers=2)
    assert [r.job.scenario for r in pooled] == ["trap_single", "trap_multi"]
    for a, b in zip(here, pooled, strict=True):
        assert a.run is not None and b.run is not None
        assert a.run.outcome == b.run.outcome
        assert np.array_equal(a.run.trajectory, b.run.trajectory)


def test_out_that_is_a_file_is_one_line_and_exit_2(tmp_path, capsys):
    taken = tmp_path / "report.md"
    taken.write_text("not a folder\n")
    assert main(["reproduce", "--quick", "--out", str(taken)]) == 2
    err = capsys.readouterr().err
    assert err.strip().splitlines() == [f"aisle: error: --out {taken}: exists and is not a folder"]


@pytest.mark.slow
def test_quick_cli_run_matches_aisle_plan_and_aisle_local(tmp_path, capsys):
    out = tmp_path / "quick"
    done = subprocess.run(
        [sys.executable, "-m", "aisle", "reproduce", "--quick", "--out", str(out)],
        cwd=ROOT, capture_output=True, text=True, check=False,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    report = (out / "report.md").read_text(encoding="utf-8")
    check_exp1(report, out, capsys)
    pairs = int(re.search(r"aisle local paper_minor --runs (\d+)", report).group(1))  # type: ignore[union-attr]
    check_local(report, capsys, pairs)
