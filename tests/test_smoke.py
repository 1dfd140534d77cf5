"""`aisle smoke`: JUnit XML per scenario, thresholds that fail, one-line bad input."""

from __future__ import annotations

import os
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _smoke(*args: str | Path, timeout: float = 120) -> subprocess.CompletedProcess[str]:
    """Run `aisle smoke` in a fresh process, as CI would."""
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    return subprocess.run(
        [sys.executable, "-m", "aisle", "smoke", *map(str, args)],
        capture_output=True,
        text=True,
        env=env,
        cwd=ROOT,
        timeout=timeout,
    )


def test_a_passing_run_exits_0_and_writes_one_testcase_per_scenario(tmp_path: Path) -> None:
    report = tmp_path / "smoke.xml"
    out = tmp_path / "out"
    done = _smoke("warehouse_small", "trap_single", "--junit", report, "--out", out)
    assert done.returncode == 0, done.stderr
    assert "PASS  warehouse_small" in done.stdout
    assert "2 passed, 0 failed, 0 errors" in done.stdout
    suite = ET.parse(report).getroot()
    assert suite.tag == "testsuite" and suite.get("name") == "aisle smoke"
    cases = suite.findall("testcase")
    assert [c.get("name") for c in cases] == ["warehouse_small", "trap_single"]
    for case in cases:
        assert float(case.get("time", "-1")) >= 0
        assert case.find("failure") is None and case.find("error") is None
        logs = [p.get("value") for p in case.iter("property") if p.get("name") == "log"]
        assert len(logs) == 1 and Path(str(logs[0])).is_file()


def test_an_impossible_threshold_fails_with_the_metric_and_keeps_the_logs(tmp_path: Path) -> None:
    criteria = tmp_path / "criteria.yaml"
    criteria.write_text('warehouse_small:\n  makespan_s: "<= 0.1"\n', encoding="utf-8")
    report = tmp_path / "smoke.xml"
    done = _smoke("warehouse_small", "--criteria", criteria, "--junit", report, "--max-time", "5")
    assert done.returncode == 1, done.stderr
    assert "FAIL  warehouse_small" in done.stdout
    failure = ET.parse(report).getroot().find("testcase/failure")
    assert failure is not None
    assert "makespan_s = " in failure.get("message", "")
    assert "expected <= 0.1" in failure.get("message", "")
    log = next(p.get("value") for p in ET.parse(report).iter("property") if p.get("name") == "log")
    assert Path(str(log)).is_file()


def test_a_malformed_criteria_file_is_one_line_with_its_line_and_exit_2(tmp_path: Path) -> None:
    criteria = tmp_path / "criteria.yaml"
    criteria.write_text(
        'warehouse_small:\n  makespan_s: "<= 30"\n  makespan: "~ 3"\n', encoding="utf-8"
    )
    done = _smoke("warehouse_small", "--criteria", criteria)
    assert done.returncode == 2
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1, done.stderr
    assert lines[0].startswith(f"aisle: error: {criteria}:3 warehouse_small.makespan:")
    assert "makespan_s" in lines[0]


def test_a_bad_operator_names_its_line(tmp_path: Path) -> None:
    criteria = tmp_path / "criteria.yaml"
    criteria.write_text('warehouse_small:\n  collisions: "=< 1"\n', encoding="utf-8")
    done = _smoke("warehouse_small", "--criteria", criteria)
    assert done.returncode == 2
    assert done.stderr.strip().splitlines() == [
        f"aisle: error: {criteria}:2 warehouse_small.collisions: expected an operator "
        "(>=, <=, ==, >, <) and a number, got '=< 1'"
    ]


def test_an_unknown_scenario_is_one_line_and_exit_2() -> None:
    done = _smoke("warehouse_smol")
    assert done.returncode == 2
    assert done.stderr.strip().splitlines() == [
        "aisle: error: no shipped scenario or scenario file 'warehouse_smol'"
    ]


def test_a_threshold_replaces_the_default_check_on_its_metric(tmp_path: Path) -> None:
    from runner.smoke.criteria import load_criteria
    from runner.smoke.plan import smoke_cases
    from runner.smoke.verdict import Status, judge

    criteria = tmp_path / "criteria.yaml"
    criteria.write_text('warehouse_small: {collisions: "<= 2"}\n', encoding="utf-8")
    checks = load_criteria(criteria, {"warehouse_small"})["warehouse_small"]
    case = smoke_cases(["warehouse_small"], None)[0]
    row = {"status": "ok", "robots": 3, "arrived": 3, "collisions": 2, "unresolved_deadlocks": 0}
    row["outcome_stuck"] = 0
    assert judge(case, row).failures == ("collisions = 2, expected == 0",)
    assert judge(case, row, checks).status is Status.PASS


def test_a_scenario_that_fails_validation_is_an_error_case_and_the_rest_still_run(
    tmp_path: Path,
) -> None:
    bad = tmp_path / "bad_floor.yaml"
    text = (ROOT / "worlds" / "scenarios" / "trap_single.yaml").read_text(encoding="utf-8")
    bad.write_text(text.replace("resolution: 0.05", "resolution: -1"), encoding="utf-8")
    report = tmp_path / "smoke.xml"
    done = _smoke(bad, "trap_single", "--junit", report)
    assert done.returncode == 1, done.stderr
    assert "ERROR bad_floor" in done.stdout or "ERROR  bad_floor" in done.stdout
    assert "PASS  trap_single" in done.stdout
    cases = {c.get("name"): c for c in ET.parse(report).getroot().findall("testcase")}
    assert cases["bad_floor"].find("error") is not None
    assert cases["trap_single"].find("error") is None


def test_a_missing_criteria_file_is_one_line_and_exit_2(tmp_path: Path) -> None:
    done = _smoke("trap_single", "--criteria", tmp_path / "nope.yaml")
    assert done.returncode == 2
    assert done.stderr.strip().count("\n") == 0 and "no such criteria file" in done.stderr
