"""`aisle smoke`: JUnit XML per scenario (read as CI reads it, with junitparser), thresholds
that fail, one seed and one backend for every scenario, one-line bad input."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

from junitparser import Error, Failure, JUnitXml, Properties, TestCase, TestSuite

ROOT = Path(__file__).resolve().parents[1]


def _suite(report: Path) -> TestSuite:
    """The report's one test suite (junitparser reads a lone testsuite as a JUnitXml of one,
    older versions as the suite itself)."""
    xml = JUnitXml.fromfile(str(report))
    if isinstance(xml, TestSuite):
        return xml
    (suite,) = list(xml)
    assert isinstance(suite, TestSuite)
    return suite


def _cases(report: Path) -> dict[str, TestCase]:
    """The report's test cases by name, in the report's order."""
    return {case.name: case for case in _suite(report)}


def _property(case: TestCase, name: str) -> str:
    """A test case's property."""
    props = case.child(Properties)
    assert props is not None
    values = [p.value for p in props if p.name == name]
    assert len(values) == 1
    return str(values[0])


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
    suite = _suite(report)
    assert suite.name == "aisle smoke"
    assert (suite.tests, suite.failures, suite.errors) == (2, 0, 0)
    cases = _cases(report)
    assert list(cases) == ["warehouse_small", "trap_single"]
    for case in cases.values():
        assert case.time >= 0 and case.is_passed
        assert Path(_property(case, "log")).is_file()


def test_an_impossible_threshold_fails_with_the_metric_and_keeps_the_logs(tmp_path: Path) -> None:
    criteria = tmp_path / "criteria.yaml"
    criteria.write_text('warehouse_small:\n  makespan_s: "<= 0.1"\n', encoding="utf-8")
    report = tmp_path / "smoke.xml"
    done = _smoke("warehouse_small", "--criteria", criteria, "--junit", report, "--max-time", "5")
    assert done.returncode == 1, done.stderr
    assert "FAIL  warehouse_small" in done.stdout
    case = _cases(report)["warehouse_small"]
    assert case.is_failure
    (failure,) = case.result
    assert isinstance(failure, Failure)
    assert "makespan_s = " in failure.message and "expected <= 0.1" in failure.message
    assert Path(_property(case, "log")).is_file()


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
    cases = _cases(report)
    assert cases["bad_floor"].is_error
    (error,) = cases["bad_floor"].result
    assert isinstance(error, Error) and "resolution" in (error.message or "")
    assert cases["trap_single"].is_passed


def test_a_missing_criteria_file_is_one_line_and_exit_2(tmp_path: Path) -> None:
    done = _smoke("trap_single", "--criteria", tmp_path / "nope.yaml")
    assert done.returncode == 2
    assert done.stderr.strip().count("\n") == 0 and "no such criteria file" in done.stderr


def test_seed_and_backend_apply_to_every_scenario(tmp_path: Path) -> None:
    from runner.smoke.plan import smoke_cases

    cases = smoke_cases(["warehouse_small", "trap_single"], 1.0, seed=42, backend="planar")
    assert [(c.episode.seed, c.episode.settings.backend) for c in cases] == [(42, "planar")] * 2
    own = smoke_cases(["warehouse_small"], 1.0)[0].episode
    assert (own.seed, own.settings.backend) == (7, "pybullet")
    out = tmp_path / "out"
    done = _smoke("trap_single", "--seed", "42", "--backend", "planar", "--out", out)
    assert done.returncode == 0, done.stderr
    from analysis import load

    episode = load(out / "logs" / "trap_single.mcap")
    assert episode.seed == 42


def test_a_bad_seed_or_backend_is_one_line_and_exit_2() -> None:
    for args in (("--seed", "-1"), ("--backend", "bullet")):
        done = _smoke("trap_single", *args)
        assert done.returncode == 2
        assert done.stderr.count("\n") == 1 and args[0] in done.stderr, done.stderr
