"""`aisle sweep --ray` on a local Ray: the pool's per-episode metrics, resume without lost or
duplicated rows, a crashed task as one error row. Slow: a local Ray takes seconds to start."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
import uuid
from pathlib import Path

import pyarrow.parquet as pq
import pytest

pytest.importorskip("ray")
pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parents[1]

SPEC = """\
name: tiny
scenarios: [warehouse_small]
seeds: {from: 0, count: 2}
grid:
  planner.local: [apf-improved, dwa]
episode: {max_time: 2, backend: planar}
"""


def _env(mark: str = "") -> dict[str, str]:
    """The test's environment; ``mark`` tags every process it starts (Ray's workers too)."""
    return {**os.environ, "PYTHONPATH": str(ROOT), "AISLE_TEST_MARK": mark}


def _sweep(*args: str | Path) -> subprocess.CompletedProcess[str]:
    """Run `aisle sweep` in a fresh process."""
    return subprocess.run(
        [sys.executable, "-m", "aisle", "sweep", *map(str, args)],
        capture_output=True, text=True, env=_env(), cwd=ROOT, timeout=300,
    )  # fmt: skip


def _metrics(out: Path) -> dict[str, dict]:
    """results.parquet's rows by id, without the wall time."""
    rows = pq.read_table(out / "results.parquet").to_pylist()
    return {r["id"]: {k: v for k, v in r.items() if k != "wall_s"} for r in rows}


def _journal_ids(out: Path) -> list[str]:
    """The journal's ids, in order."""
    return [json.loads(line)["id"] for line in (out / "rows.jsonl").read_text().splitlines()]


def test_ray_gives_the_pools_metrics_and_resumes_without_duplicates(tmp_path: Path) -> None:
    spec = tmp_path / "tiny.yaml"
    spec.write_text(SPEC)
    pool = _sweep(spec, "--out", tmp_path / "pool", "--workers", "2")
    assert pool.returncode == 0, pool.stderr
    ray = _sweep(spec, "--out", tmp_path / "ray", "--ray", "--workers", "2")
    assert ray.returncode == 0, ray.stderr
    assert _metrics(tmp_path / "ray") == _metrics(tmp_path / "pool")
    assert all((tmp_path / "ray" / r["log"]).is_file() for r in _metrics(tmp_path / "ray").values())
    assert (tmp_path / "ray" / "report.md").is_file()
    noise = [line for line in ray.stderr.splitlines() if not line.startswith("[sweep]")]
    assert noise == [], ray.stderr

    journal = tmp_path / "ray" / "rows.jsonl"
    journal.write_text("".join(journal.read_text().splitlines(keepends=True)[:2]))
    resumed = _sweep(spec, "--out", tmp_path / "ray", "--ray", "--resume", "--workers", "2")
    assert resumed.returncode == 0, resumed.stderr
    assert "2 run now, 2 done before" in resumed.stdout
    ids = _journal_ids(tmp_path / "ray")
    assert len(ids) == 4 == len(set(ids))
    assert _metrics(tmp_path / "ray") == _metrics(tmp_path / "pool")


def _marked(mark: str) -> list[int]:
    """The Ray task processes started with ``mark`` in their environment."""
    out = []
    for environ in Path("/proc").glob("[0-9]*/environ"):
        try:
            if f"AISLE_TEST_MARK={mark}".encode() not in environ.read_bytes().split(b"\0"):
                continue
            cmdline = (environ.parent / "cmdline").read_bytes()
        except OSError:
            continue
        if cmdline.startswith(b"ray::run_detached"):
            out.append(int(environ.parent.name))
    return out


@pytest.mark.skipif(not Path("/proc").is_dir(), reason="finds the task through /proc")
def test_a_crashed_ray_task_is_one_error_row(tmp_path: Path) -> None:
    spec = tmp_path / "long.yaml"
    spec.write_text(
        "name: long\nscenarios: [warehouse_small]\nseeds: [0, 1]\n"
        "episode: {max_time: 4, backend: planar}\n"
    )
    mark = uuid.uuid4().hex
    proc = subprocess.Popen(
        [sys.executable, "-m", "aisle", "sweep", str(spec), "--out", str(tmp_path / "out"),
         "--ray", "--workers", "1"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=_env(mark), cwd=ROOT,
    )  # fmt: skip
    end = time.monotonic() + 120
    while not (tasks := _marked(mark)):
        assert time.monotonic() < end and proc.poll() is None, "no Ray task started"
        time.sleep(0.1)
    os.kill(tasks[0], signal.SIGKILL)
    _, stderr = proc.communicate(timeout=180)
    assert proc.returncode == 1, stderr
    rows = pq.read_table(tmp_path / "out" / "results.parquet").to_pylist()
    assert [r["status"] for r in rows] == ["error", "ok"]
    assert rows[0]["error"] == "worker crashed (killed, or died running the episode)"
    assert len(_journal_ids(tmp_path / "out")) == 2
