"""What a sweep's executor costs per episode: the same N short episodes one after another in
this process, then as a sweep on the worker pool (1 and 2 workers) and on a local Ray (1 and
2 CPUs), each into its own scratch folder.

For each way it reports the wall time, the speed-up over the serial loop, the efficiency
(speed-up per worker) and the overhead per episode, (workers x wall - serial) / N: the
CPU-seconds per episode the executor spends beyond the episode itself (process start,
imports, transfer of rows and logs). Ray's start (ray.init) is timed apart. It also checks
that every way gives the same per-episode metrics as the serial loop.

    .venv/bin/python bench/sweep_overhead.py --episodes 16 --max-time 10
    .venv/bin/python bench/sweep_overhead.py --no-ray --json bench/results/sweep_overhead.json
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import tempfile
import time
from dataclasses import asdict, dataclass
from pathlib import Path

from runner.sweep.engine import run_sweep
from runner.sweep.episodes import sweep_episodes
from runner.sweep.pool import WorkerPool
from runner.sweep.spec import SweepSpec, load_spec
from runner.sweep.worker import run_one

SPEC = """\
name: overhead
scenarios: [{scenario}]
seeds: {{from: 0, count: {episodes}}}
episode: {{max_time: {max_time}, log: fleet, backend: planar}}
"""
#: Columns that differ between runs of the same episode.
RUN_COLUMNS = ("wall_s",)


@dataclass(frozen=True)
class Timing:
    """One way of running the episodes: its wall time (median over repeats) and start."""

    way: str
    workers: int
    wall_s: float
    start_s: float = 0.0
    same_metrics: bool = True


def _metrics(rows: list[dict]) -> dict[str, dict]:
    """Rows by id without the columns that change from run to run."""
    return {r["id"]: {k: v for k, v in r.items() if k not in RUN_COLUMNS} for r in rows}


def serial(spec: SweepSpec, scratch: Path) -> tuple[float, dict[str, dict]]:
    """Every episode in this process, one after another; the wall time and the rows."""
    episodes = sweep_episodes(spec)
    run_one(episodes[0], scratch / "warm-up")  # imports and compiled kernels, as a sweep's
    start = time.perf_counter()
    rows = [run_one(e, scratch / "serial") for e in episodes]
    return time.perf_counter() - start, _metrics(rows)


def on_pool(spec: SweepSpec, out: Path, workers: int) -> tuple[float, float, dict[str, dict]]:
    """The sweep on a worker pool; no start apart (workers start as episodes need them)."""
    start = time.perf_counter()
    result = run_sweep(spec, out, WorkerPool(workers, out))
    return time.perf_counter() - start, 0.0, _metrics(list(result.rows))


def on_ray(spec: SweepSpec, out: Path, workers: int) -> tuple[float, float, dict[str, dict]]:
    """The sweep on a local Ray of ``workers`` CPUs; ray.init timed apart."""
    from runner.sweep.ray_backend import RayExecutor

    begin = time.perf_counter()
    with RayExecutor(out, workers=workers) as executor:
        started = time.perf_counter()
        result = run_sweep(spec, out, executor)
        wall = time.perf_counter() - started
    return wall, started - begin, _metrics(list(result.rows))


def measure(args: argparse.Namespace, spec: SweepSpec, scratch: Path) -> list[Timing]:
    """Every way, ``--repeats`` times each; medians."""
    runs: dict[tuple[str, int], list[tuple[float, float, bool]]] = {}
    base_walls, base = [], None
    ways = [("pool", 1), ("pool", 2)] + ([] if args.no_ray else [("ray", 1), ("ray", 2)])
    for r in range(args.repeats):
        wall, rows = serial(spec, scratch / f"serial-{r}")
        base_walls.append(wall)
        base = base or rows
        print(f"[bench] serial: {wall:.2f} s", file=sys.stderr)
        for way, workers in ways:
            out = scratch / f"{way}{workers}-{r}"
            run = on_pool if way == "pool" else on_ray
            wall, start, rows = run(spec, out, workers)
            runs.setdefault((way, workers), []).append((wall, start, rows == base))
            print(f"[bench] {way} x{workers}: {wall:.2f} s (+{start:.2f} s start)", file=sys.stderr)
    out = [Timing("serial", 1, statistics.median(base_walls))]
    for (way, workers), got in runs.items():
        wall = statistics.median(g[0] for g in got)
        start = statistics.median(g[1] for g in got)
        out.append(Timing(way, workers, wall, start, all(g[2] for g in got)))
    return out


def table(timings: list[Timing], episodes: int) -> str:
    """The Markdown table of the timings against the serial loop."""
    serial_s = timings[0].wall_s
    lines = [
        "| way | workers | wall (s) | start (s) | speed-up | efficiency | overhead / episode (ms) "
        "| same metrics |",
        "| --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for t in timings:
        speed = serial_s / t.wall_s
        overhead = (t.workers * t.wall_s - serial_s) / episodes * 1000
        start = f"{t.start_s:.2f}" if t.way == "ray" else "-"
        lines.append(
            f"| {t.way} | {t.workers} | {t.wall_s:.2f} | {start} | {speed:.2f} | "
            f"{speed / t.workers:.2f} | {overhead:.0f} | {'yes' if t.same_metrics else 'NO'} |"
        )
    return "\n".join(lines)


def main() -> int:
    """Run the benchmark and print its table."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--episodes", type=int, default=16, help="episodes (seeds 0..N-1)")
    parser.add_argument("--max-time", type=float, default=10.0, help="sim seconds each")
    parser.add_argument("--scenario", default="warehouse_small", help="a shipped scenario")
    parser.add_argument("--repeats", type=int, default=1, help="runs of each way (median)")
    parser.add_argument("--no-ray", action="store_true", help="the pool only")
    parser.add_argument("--json", type=Path, help="also write the timings here")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory(prefix="aisle-bench-sweep-") as tmp:
        scratch = Path(tmp)
        path = scratch / "spec.yaml"
        text = SPEC.format(scenario=args.scenario, episodes=args.episodes, max_time=args.max_time)
        path.write_text(text, encoding="utf-8")
        spec = load_spec(path)
        timings = measure(args, spec, scratch)
    per = timings[0].wall_s / args.episodes
    print(
        f"{args.episodes} episodes of {args.scenario} ({args.max_time:g} s sim, planar), "
        f"{per:.2f} s each one after another"
    )
    print(table(timings, args.episodes))
    if args.json is not None:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps([asdict(t) for t in timings], indent=2) + "\n")
    return 0 if all(t.same_metrics for t in timings) else 1


if __name__ == "__main__":
    sys.exit(main())
