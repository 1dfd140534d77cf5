"""`aisle sweep`'s report: written at the sweep's end, rebuilt alike from the results alone,
means with t-based 95 % intervals and n per grid point, errors counted apart, metrics that
mean nothing for the episodes left out; bad input is one line and exit 2."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from scipy import stats

from analysis.sweep_stats import METRICS, ORDER_METRICS, TASK_METRICS, applies, mean_ci
from analysis.sweep_table import JOURNAL_NAME, RESULTS_NAME, read_sweep
from planners.episode_metrics import FleetMetrics
from runner.sweep import journal, results

ROOT = Path(__file__).resolve().parents[1]

SPEC = """\
name: report
scenarios: [warehouse_small]
seeds: {from: 0, count: 3}
grid:
  planner.local: [apf-improved, dwa]
  floor.resolution: [0.1, -1]
episode: {max_time: 2, backend: planar}
"""


def _aisle(*args: str | Path, env: dict | None = None) -> subprocess.CompletedProcess[str]:
    """Run `aisle` in a fresh process, as a user would."""
    return subprocess.run(
        [sys.executable, "-m", "aisle", *map(str, args)],
        capture_output=True,
        text=True,
        env=env or {**os.environ, "PYTHONPATH": str(ROOT)},
        cwd=ROOT,
        timeout=180,
    )


@pytest.fixture(scope="module")
def swept(tmp_path_factory: pytest.TempPathFactory) -> Path:
    folder = tmp_path_factory.mktemp("report")
    (folder / "spec.yaml").write_text(SPEC)
    done = _aisle("sweep", folder / "spec.yaml", "--out", folder / "out", "--workers", "2")
    assert done.returncode == 1, done.stderr  # the resolution -1 points are error rows
    assert f"report: {folder / 'out' / 'report.md'}" in done.stdout
    return folder / "out"


def test_the_file_names_are_the_sweeps() -> None:
    assert (RESULTS_NAME, JOURNAL_NAME) == (results.PARQUET_NAME, journal.JOURNAL_NAME)


def test_every_fleet_metric_is_placed() -> None:
    names = {f for f in FleetMetrics.__dataclass_fields__}
    assert set(ORDER_METRICS) | set(TASK_METRICS) <= names
    assert set(METRICS) == names - {"robots"}


def test_the_interval_is_students_t() -> None:
    values = [3.0, 4.5, 5.0, 7.25]
    ci = mean_ci(values)
    low, high = stats.t.interval(0.95, 3, loc=ci.mean, scale=stats.sem(values))
    assert ci.n == 4 and ci.mean == pytest.approx(4.9375)
    assert (ci.low, ci.high) == (pytest.approx(low), pytest.approx(high))
    assert mean_ci([2.0]).low is None and mean_ci([]).n == 0
    assert (mean_ci([1.0, 1.0]).low, mean_ci([1.0, 1.0]).high) == (1.0, 1.0)


def test_order_figures_only_for_lifelong_episodes_and_arrivals_only_for_the_rest() -> None:
    lifelong, fixed = {"utilisation": 0.5}, {"utilisation": None}
    assert applies("throughput_per_hour", lifelong) and not applies("throughput_per_hour", fixed)
    assert applies("makespan_s", fixed) and not applies("makespan_s", lifelong)
    assert applies("collisions", fixed) and applies("collisions", lifelong)


def test_the_report_has_n_means_intervals_and_errors_per_grid_point(swept: Path) -> None:
    text = (swept / "report.md").read_text()
    assert "12 episodes, 6 ok, 6 errors, over 4 grid points" in text
    assert "| apf-improved | 0.1 | 3 | 3 | 0 |" in text
    assert "| dwa | -1.0 | 3 | 0 | 3 |" in text
    assert "## Errors" in text and text.count("--set floor.resolution") == 6
    section = text.split("### `makespan_s`")[1].split("###")[0]
    assert "| apf-improved | 0.1 | 3 | 2.00 | [2.00, 2.00] |" in section
    assert "| dwa | -1.0 | 0 | - | - |" in section
    assert "`throughput_per_hour`:" not in text and "nan" not in text.lower()
    assert "Left out" in text and "`service_median_s`" in text.split("Left out")[1]
    for name in ("means", "box-tasks_per_hour", "box-makespan_s"):
        assert f"(plots/{name}.png)" in text
        assert (swept / "plots" / f"{name}.png").stat().st_size > 1000
    assert not (swept / "plots" / "box-throughput_per_hour.png").exists()


def test_report_rebuilds_the_same_file_from_the_results_alone(swept: Path, tmp_path) -> None:
    copy = tmp_path / "copy"
    shutil.copytree(swept, copy)
    shutil.rmtree(copy / "logs")
    (copy / "report.md").unlink()
    shutil.rmtree(copy / "plots")
    done = _aisle("sweep", "--report", copy)
    assert done.returncode == 0, done.stderr
    assert (copy / "report.md").read_text() == (swept / "report.md").read_text().replace(
        "Sweep report: out", "Sweep report: copy"
    )
    assert len(list((copy / "plots").glob("*.png"))) == 3


def test_report_reads_the_journal_when_the_results_are_older_or_missing(swept, tmp_path) -> None:
    copy = tmp_path / "killed"
    shutil.copytree(swept, copy)
    (copy / "results.parquet").unlink()
    table = read_sweep(copy)
    assert table.source.name == "rows.jsonl" and len(table.rows) == 12
    assert table.grid_keys == ("planner.local", "floor.resolution")
    rows = [json.loads(line) for line in (copy / "rows.jsonl").read_text().splitlines()]
    with open(copy / "rows.jsonl", "a") as f:
        f.write(json.dumps({**rows[0], "status": "error", "error": "again"}) + "\n")
        f.write('{"id": "torn')
    table = read_sweep(copy)
    assert len(table.rows) == 12
    assert [r["status"] for r in table.rows if r["id"] == rows[0]["id"]] == ["error"]


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (("--report", "{tmp}"), "--report {tmp}: no results.parquet or rows.jsonl here"),
        (("--report", "{tmp}/nowhere"), "--report {tmp}/nowhere: no such folder"),
        (("--report", "{tmp}", "--workers", "2"), "aisle sweep: --report DIR takes no --workers"),
        (("--out", "{tmp}/x"), "aisle sweep: SPEC needed (or --report DIR)"),
    ],
)
def test_bad_report_input_is_one_line_and_exit_2(tmp_path: Path, args, message) -> None:
    done = _aisle("sweep", *(a.format(tmp=tmp_path) for a in args))
    assert done.returncode == 2
    (line,) = done.stderr.strip().splitlines()
    assert line.startswith("aisle: error: " + message.format(tmp=tmp_path)), line


def test_without_ray_installed_ray_is_one_line_and_exit_2(tmp_path: Path) -> None:
    (tmp_path / "spec.yaml").write_text(SPEC)
    hide = tmp_path / "no_ray" / "ray"
    hide.mkdir(parents=True)
    (hide / "__init__.py").write_text("raise ImportError('No module named ray')\n")
    env = {**os.environ, "PYTHONPATH": f"{hide.parent}{os.pathsep}{ROOT}"}
    done = _aisle("sweep", tmp_path / "spec.yaml", "--out", tmp_path / "out", "--ray", env=env)
    assert done.returncode == 2
    assert done.stderr.strip().splitlines() == [
        "aisle: error: --ray needs Ray, an optional extra: pip install 'aisle-testbed[ray]'"
    ]
    assert not (tmp_path / "out" / "rows.jsonl").exists()


def test_a_sweep_file_after_a_bare_ray_is_named_in_the_error(tmp_path: Path) -> None:
    done = _aisle("sweep", "--out", tmp_path, "--ray", "sweep.yaml")
    assert done.returncode == 2
    (line,) = done.stderr.strip().splitlines()
    assert "--ray: expected ray://HOST:PORT, HOST:PORT or auto, got 'sweep.yaml'" in line
