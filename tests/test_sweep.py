"""`aisle sweep`: rows per episode, equal metrics on any number of workers, resume without
duplicates, error rows for failed episodes and dead workers, one-line spec errors."""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pyarrow.csv as pa_csv
import pyarrow.parquet as pq
import pytest

from runner.sweep.rows import FLEET_COLUMNS, OUTCOME_COLUMNS

ROOT = Path(__file__).resolve().parents[1]

SPEC = """\
name: tiny
scenarios: [warehouse_small]
seeds: {from: 0, count: 2}
grid:
  planner.local: [apf-improved, dwa]
  planner.global: [astar-improved, astar-octile]
episode: {max_time: 2, backend: planar}
"""

#: Columns that differ between runs of the same episode.
RUN_COLUMNS = ("wall_s",)


def _sweep(*args: str | Path, timeout: float = 120) -> subprocess.CompletedProcess[str]:
    """Run `aisle sweep` in a fresh process, as a user would."""
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    return subprocess.run(
        [sys.executable, "-m", "aisle", "sweep", *map(str, args)],
        capture_output=True,
        text=True,
        env=env,
        cwd=ROOT,
        timeout=timeout,
    )


def _start(*args: str | Path) -> subprocess.Popen[str]:
    """Start `aisle sweep` without waiting for it."""
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    return subprocess.Popen(
        [sys.executable, "-m", "aisle", "sweep", *map(str, args)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=env,
        cwd=ROOT,
    )


def _journal(out: Path) -> list[dict]:
    """The journal's rows, as written."""
    path = out / "rows.jsonl"
    return [json.loads(line) for line in path.read_text().splitlines()] if path.exists() else []


def _results(out: Path) -> list[dict]:
    """results.parquet's rows."""
    return pq.read_table(out / "results.parquet").to_pylist()


def _metrics(rows: list[dict]) -> dict[str, dict]:
    """Each row by id without the columns that change from run to run."""
    return {r["id"]: {k: v for k, v in r.items() if k not in RUN_COLUMNS} for r in rows}


def _wait_for(condition, timeout: float = 60.0) -> None:
    """Poll until ``condition()`` holds."""
    end = time.monotonic() + timeout
    while not condition():
        assert time.monotonic() < end, "timed out"
        time.sleep(0.05)


@pytest.fixture(scope="module")
def spec(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("spec") / "tiny.yaml"
    path.write_text(SPEC)
    return path


@pytest.fixture(scope="module")
def one_worker(spec: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("sweep") / "one"
    done = _sweep(spec, "--out", out, "--workers", "1")
    assert done.returncode == 0, done.stderr
    return out


def test_a_grid_sweep_has_a_row_per_episode_with_its_columns(one_worker: Path) -> None:
    rows = _results(one_worker)
    assert len(rows) == 8 and len({r["id"] for r in rows}) == 8
    assert all(r["status"] == "ok" and r["error"] is None for r in rows)
    assert list(rows[0])[:4] == ["id", "scenario", "planner.local", "planner.global"]
    assert {"seed", "wall_s", "log", *OUTCOME_COLUMNS, *FLEET_COLUMNS} <= set(rows[0])
    points = [(r["planner.local"], r["planner.global"], r["seed"]) for r in rows]
    assert points == [
        (local, glob, seed)
        for local in ("apf-improved", "dwa")
        for glob in ("astar-improved", "astar-octile")
        for seed in (0, 1)
    ]
    assert all(r["robots"] == 3 and r["outcome_timeout"] + r["outcome_reached"] == 3 for r in rows)
    assert all((one_worker / r["log"]).is_file() for r in rows)


def test_two_workers_give_the_same_metrics_per_episode(spec: Path, one_worker: Path, tmp_path):
    done = _sweep(spec, "--out", tmp_path, "--workers", "2")
    assert done.returncode == 0, done.stderr
    assert _metrics(_results(tmp_path)) == _metrics(_results(one_worker))


def test_the_csv_and_the_parquet_file_hold_the_same_rows(one_worker: Path) -> None:
    table = pq.read_table(one_worker / "results.parquet")
    options = pa_csv.ConvertOptions(column_types=table.schema, strings_can_be_null=True)
    csv = pa_csv.read_csv(one_worker / "results.csv", convert_options=options)
    assert csv.schema == table.schema
    assert csv.to_pylist() == table.to_pylist()


def test_resume_runs_only_what_is_missing_and_never_duplicates(one_worker: Path, tmp_path):
    out = tmp_path / "copy"
    shutil.copytree(one_worker, out)
    rows = _journal(out)
    kept = rows[:5]
    (out / "rows.jsonl").write_text("".join(json.dumps(r) + "\n" for r in kept))
    log = out / kept[0]["log"]
    log.write_bytes(log.read_bytes()[: log.stat().st_size // 2])
    done = _sweep(_spec_path(one_worker), "--out", out, "--resume", "--workers", "2")
    assert done.returncode == 0, done.stderr
    assert "4 run now, 4 done before" in done.stdout
    journal_ids = [r["id"] for r in _journal(out)]
    assert len(journal_ids) == 5 + 4 and len(set(journal_ids)) == 8
    assert _metrics(_results(out)) == _metrics(_results(one_worker))


def _spec_path(one_worker: Path) -> Path:
    """The sweep file the module's fixtures wrote, beside their output folders."""
    return next((one_worker.parents[1]).glob("spec*/tiny.yaml"))


def test_without_resume_a_used_folder_is_refused(spec: Path, one_worker: Path) -> None:
    done = _sweep(spec, "--out", one_worker)
    assert done.returncode == 2
    assert done.stderr.strip().splitlines() == [
        f"aisle: error: {one_worker} already holds a sweep (8 rows in rows.jsonl); pass "
        "--resume to finish it, or choose another --out"
    ]


def test_a_grid_value_that_fails_validation_is_an_error_row(tmp_path: Path) -> None:
    spec = tmp_path / "bad_value.yaml"
    spec.write_text(
        "name: one-bad\nscenarios: [warehouse_small]\nseeds: [3]\n"
        "grid:\n  floor.resolution: [0.1, -1]\nepisode: {max_time: 1, backend: planar}\n"
    )
    done = _sweep(spec, "--out", tmp_path / "out", "--workers", "2")
    assert done.returncode == 1, done.stderr
    good, bad = _results(tmp_path / "out")
    assert good["status"] == "ok" and good["floor.resolution"] == 0.1
    assert bad["status"] == "error" and bad["floor.resolution"] == -1
    assert "--set floor.resolution" in bad["error"] and bad["robots"] is None


@pytest.mark.parametrize(
    ("text", "line", "message"),
    [
        ("name: x\nscenarios: [warehouse_small]\nseeds: [0]\nepisod: {}\n", 4, "episod: unknown"),
        ("name: x\nscenarios: [warehouse_small]\nseeds: [0, -2]\n", 3, "seeds[1]: must be >= 0"),
        ("name: x\nscenarios: [nowhere]\nseeds: [1]\n", 2, "scenarios[0]: no shipped"),
        (
            "name: x\nscenarios: [warehouse_small]\nseeds: [1]\ngrid:\n  flet.count: [3]\n",
            5,
            "grid.flet.count[0]: unknown top-level key 'flet' (did you mean 'fleet'?)",
        ),
        (
            "name: x\nscenarios: [warehouse_small]\nseeds: [1]\ngrid:\n  name.x: [3]\n",
            5,
            "grid.name.x[0]: name is text ('warehouse_small'), not a mapping",
        ),
        (
            "name: x\nscenarios: [warehouse_small]\nseeds: [1]\nepisode:\n  log: all\n",
            5,
            "episode.log: unknown value 'all'",
        ),
        ("name: x\nscenarios: [warehouse_small]\nseeds: [1\n", 4, "(document): invalid YAML"),
    ],
)
def test_a_malformed_sweep_file_is_one_line_naming_its_line(tmp_path, text, line, message):
    spec = tmp_path / "bad.yaml"
    spec.write_text(text)
    done = _sweep(spec, "--out", tmp_path / "out")
    assert done.returncode == 2
    (only,) = done.stderr.strip().splitlines()
    assert only.startswith(f"aisle: error: {spec}:{line} {message}"), only
    assert not (tmp_path / "out" / "rows.jsonl").exists()


def _children(pid: int) -> list[int]:
    """The processes whose parent is ``pid`` (Linux /proc)."""
    out = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[1]) == pid:
            out.append(int(stat.parent.name))
    return out


def _cmdline(pid: int) -> bytes:
    """A process's command line (empty once it is gone)."""
    try:
        return Path(f"/proc/{pid}/cmdline").read_bytes()
    except OSError:
        return b""


LONG_SPEC = """\
name: long
scenarios: [warehouse_small]
seeds: [0, 1, 2]
episode: {max_time: 600, backend: planar}
"""


@pytest.mark.skipif(not Path("/proc").is_dir(), reason="finds the worker through /proc")
def test_a_killed_worker_is_an_error_row_and_the_sweep_goes_on(tmp_path: Path) -> None:
    spec = tmp_path / "long.yaml"
    spec.write_text(LONG_SPEC.replace("[0, 1, 2]", "[0, 1]").replace("600", "3"))
    proc = _start(spec, "--out", tmp_path / "out", "--workers", "1")
    _wait_for(lambda: list((tmp_path / "out" / "logs").glob("*.mcap")))
    workers = [c for c in _children(proc.pid) if b"spawn_main" in _cmdline(c)]
    assert len(workers) == 1
    os.kill(workers[0], signal.SIGKILL)
    proc.communicate(timeout=60)
    assert proc.returncode == 1
    first, second = _results(tmp_path / "out")
    assert first["status"] == "error" and first["error"] == "worker killed by signal SIGKILL"
    assert second["status"] == "ok"


def test_ctrl_c_keeps_the_finished_rows_and_resume_finishes(tmp_path: Path) -> None:
    spec = tmp_path / "long.yaml"
    spec.write_text(LONG_SPEC.replace("600", "60"))
    out = tmp_path / "out"
    proc = _start(spec, "--out", out, "--workers", "1")
    _wait_for(lambda: len(_journal(out)) >= 1)
    proc.send_signal(signal.SIGINT)
    _, stderr = proc.communicate(timeout=60)
    assert proc.returncode == 130, stderr
    rows = _results(out)
    assert rows[0]["status"] == "ok"
    assert len(rows) <= 3
    done = _sweep(spec, "--out", out, "--resume")
    assert done.returncode == 0, done.stderr
    ids = [r["id"] for r in _results(out)]
    assert len(ids) == 3 == len(set(ids))


@pytest.mark.slow
def test_a_killed_sweep_resumes_to_the_full_set(tmp_path: Path) -> None:
    spec = tmp_path / "long.yaml"
    spec.write_text(LONG_SPEC.replace("600", "20"))
    out = tmp_path / "out"
    proc = _start(spec, "--out", out, "--workers", "1")
    _wait_for(lambda: len(_journal(out)) >= 1)
    proc.kill()
    proc.communicate(timeout=30)
    done = _sweep(spec, "--out", out, "--resume", "--workers", "2")
    assert done.returncode == 0, done.stderr
    ids = [r["id"] for r in _results(out)]
    assert len(ids) == 3 == len(set(ids))
    assert all(r["status"] == "ok" for r in _results(out))
