"""Analysis benchmark: `aisle analyse` throughput and peak memory against log size.

Run as ``python bench/analyse.py [--robots 20] [--sizes 125000,250000,500000,1000000]
[--json PATH] [--regenerate]``. It writes synthetic but valid episode logs with the runner's
own Recorder and runner.log builders, laid out tick by tick as runner/episode_log.py writes
them (fleet state, /tf, a pose and a local timing per robot every tick, scans at half the
control rate, plans, events with their /events/log lines, and a closing summary computed by
planners.episode_metrics from the same samples), cached in bench/results/. Each log is then
analysed in a fresh interpreter: messages per second end to end (load, figures, table) and
the peak RSS (VmHWM) above the interpreter's with everything imported. It prints figures and
never fails on timing.
"""

from __future__ import annotations

import argparse
import json
import math
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np
from timing import environment, progress, save_json

from analysis.text_table import render_table
from planners.episode_metrics import fleet_metrics, robot_metrics
from runner.log import messages, topics
from runner.log.metadata import run_metadata
from runner.log.recorder import Recorder
from runner.log.scene import initial_scene
from worlds.scenario import BoxShape, Pose2D, StaticObstacle

REPO = Path(__file__).resolve().parents[1]
RESULTS = REPO / "bench" / "results"
DT = 0.05
FLOOR = (40.0, 30.0)
BEAMS = 36
SPEED = 0.5
TASK_EVERY = 400
"""Ticks between a robot's task_done events (20 s of sim time)."""

CHILD = r"""
import json, sys, time
t0 = time.perf_counter()
import io, contextlib
from analysis.load import load
from analysis.metrics import analyse
from analysis.report import to_text
from runner.log.reader import open_log

def peak_kb():
    with open("/proc/self/status") as f:
        return next(int(line.split()[1]) for line in f if line.startswith("VmHWM:"))

path = sys.argv[1]
imported = time.perf_counter()
base = peak_kb()
t1 = time.perf_counter()
episode = load(path)
result = analyse(episode)
text = to_text(result)
t2 = time.perf_counter()
peak = peak_kb()
print(json.dumps({
    "import_s": imported - t0, "analyse_s": t2 - t1, "process_s": t2 - t0,
    "base_kb": base, "peak_kb": peak, "messages": episode.message_count,
    "ticks": len(next(iter(episode.trajectories.values()))),
    "agrees": result.live_differences == (), "table_lines": len(text.splitlines()),
}))
"""

READ_ONLY = r"""
import json, sys, time
from analysis.load import TOPICS
from runner.log.reader import open_log
reader = open_log(sys.argv[1])
t0 = time.perf_counter()
n = sum(1 for _ in reader.messages(TOPICS))
t1 = time.perf_counter()
m = sum(1 for _ in reader.messages())
t2 = time.perf_counter()
print(json.dumps({"selected_s": t1 - t0, "selected": n, "all_s": t2 - t1, "all": m}))
"""


def shelves() -> list[StaticObstacle]:
    """Two rows of shelves the synthetic robots drive round."""
    return [
        StaticObstacle(f"shelf-{i}-{j}", BoxShape((6.0, 1.0, 2.0)), Pose2D(8.0 + 8 * i, y), "shelf")
        for i in range(4)
        for j, y in enumerate((10.0, 20.0))
    ]


def loop_poses(robots: int, ticks: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """x, y, yaw (ticks, robots): each robot drives an ellipse round the shelves with a wobble."""
    t = np.arange(ticks)[:, None] * DT
    phase = np.linspace(0.0, 2.0 * math.pi, robots, endpoint=False)[None, :]
    a, b = 16.0 - 0.1 * np.arange(robots)[None, :], 12.0 - 0.1 * np.arange(robots)[None, :]
    w = SPEED / ((a + b) / 2.0)
    ang = phase + w * t
    x = 20.0 + a * np.cos(ang) + 0.05 * np.sin(3.1 * t)
    y = 15.0 + b * np.sin(ang) + 0.05 * np.cos(2.3 * t)
    yaw = np.arctan2(b * np.cos(ang), -a * np.sin(ang))
    return x, y, yaw


def ticks_for(messages: int, robots: int) -> int:
    """Ticks whose messages add up to about ``messages``."""
    per_tick = 2 + robots * 2 + robots / 2
    return max(2, round(messages / per_tick))


def write_log(path: Path, robots: int, ticks: int, seed: int = 5) -> int:
    """A finished synthetic episode log; returns how many messages it holds."""
    rng = np.random.default_rng(seed)
    ids = [f"r{i + 1}" for i in range(robots)]
    x, y, yaw = loop_poses(robots, ticks)
    v = np.full((ticks, robots), SPEED)
    omega = np.gradient(np.unwrap(yaw, axis=0), DT, axis=0)
    clearance = rng.uniform(0.3, 3.0, (ticks, robots))
    clearance[rng.random((ticks, robots)) < 0.05] = math.inf
    # The fleet state keeps these to the millimetre, and the live figures are of those.
    x, y, v, clearance = (np.where(np.isfinite(a), np.rint(a * 1000.0) / 1000.0, a)
                          for a in (x, y, v, clearance))  # fmt: skip
    modes = np.full((ticks, robots), "apf", dtype=object)
    modes[-1] = "reached"
    tasks = {r: [[f"t{k}", [1.0, 1.0]] for k in range(1, ticks // TASK_EVERY + 1)] for r in ids}
    events: list[list[tuple[str, dict[str, Any]]]] = [[] for _ in ids]
    meta = run_metadata(seed, "bench_loop", {}, {"bench": "analyse"})
    meta.update(
        control_dt=repr(DT),
        max_time=repr(ticks * DT),
        floor=json.dumps(list(FLOOR)),
        robots=json.dumps({r: {"spec": "diffbot", "radius": 0.3, "tasks": tasks[r]} for r in ids}),
    )
    with Recorder(path, overwrite=True) as rec:
        rec.metadata(topics.METADATA_NAME, meta)
        rec.attach(topics.SCENARIO_ATTACHMENT, b"name: bench_loop\n", topics.SCENARIO_MEDIA_TYPE)
        rec.write(topics.SCENE, 0, initial_scene(0, shelves(), {r: (0.3, 0.4) for r in ids}))
        for k in range(ticks):
            t = k * DT
            t_ns = round(t * 1e9)
            rec.write(
                topics.STATE,
                t_ns,
                messages.fleet_state(
                    t_ns,
                    ids,
                    x=x[k],
                    y=y[k],
                    yaw=yaw[k],
                    v=v[k],
                    omega=omega[k],
                    cmd_v=v[k],
                    cmd_omega=omega[k],
                    mode=list(modes[k]),
                    force_x=np.zeros(robots),
                    force_y=np.zeros(robots),
                    clearance=clearance[k],
                ),
            )
            frames = {r: (x[k, j], y[k, j], yaw[k, j]) for j, r in enumerate(ids)}
            rec.write(topics.TF, t_ns, messages.frame_transforms(t_ns, frames))
            for r in ids:
                rec.write(topics.pose_topic(r), t_ns, messages.pose_in_frame(t_ns, *frames[r]))
            for j, r in enumerate(ids):
                if (k + j) % 2 == 0:
                    beams = rng.uniform(0.2, 8.0, BEAMS)
                    rec.write(topics.scan_topic(r), t_ns, messages.laser_scan(t_ns, r, beams))
                happened: list[tuple[str, dict[str, Any]]] = []
                if k == 0 or (k % TASK_EVERY == 0 and k < ticks - 1):
                    happened.append(("plan", {"reason": "start" if k == 0 else "next_task"}))
                    ahead = np.column_stack([x[k : k + 40, j], y[k : k + 40, j]])
                    rec.write(topics.path_topic(r), t_ns, messages.poses_in_frame(t_ns, ahead))
                    rec.write(topics.TIMING, t_ns, messages.timing(t_ns, "global", [r], [0.002]))
                if 0 < k < ticks - 1 and k % TASK_EVERY == 0:
                    happened.append(("task_done", {"task": f"t{k // TASK_EVERY}", "index": 0.0}))
                if (k + 37 * j) % 997 == 0:
                    happened.append(("local_minimum", {"force": 0.01}))
                if k == ticks - 1:
                    happened.append(("goal_reached", {}))
                for kind, detail in happened:
                    msg = messages.event(t_ns, kind, r, x[k, j], y[k, j], detail)
                    rec.write(topics.EVENTS, t_ns, msg)
                    rec.write(topics.EVENTS_LOG, t_ns, messages.event_log(msg))
                events[j] += happened
                rec.write(
                    topics.TIMING,
                    t_ns,
                    messages.timing(t_ns, "local", [r], [rng.uniform(1e-4, 1e-3)]),
                )
        end = (ticks - 1) * DT
        figures = [
            robot_metrics(
                r,
                "reached",
                np.column_stack([x[:, j], y[:, j]]),
                end,
                [k * DT for k in range(TASK_EVERY, ticks - 1, TASK_EVERY)],
                len(tasks[r]),
                clearance[:, j],
                events[j],
            )
            for j, r in enumerate(ids)
        ]
        t_ns = round(end * 1e9)
        rec.write(
            topics.SUMMARY,
            t_ns,
            messages.summary(t_ns, figures, fleet_metrics(figures, end), False),
        )
        return rec.stats.messages


def child(code: str, path: Path) -> dict[str, Any]:
    """Run a snippet in a fresh interpreter on ``path`` and parse its JSON line."""
    out = subprocess.run(
        [sys.executable, "-c", code, str(path)],
        capture_output=True,
        text=True,
        cwd=REPO,
        check=True,
    )
    return json.loads(out.stdout.strip().splitlines()[-1])


def main() -> None:
    """Generate (or reuse) the logs, measure each, print the table."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--robots", type=int, default=20)
    p.add_argument("--sizes", default="125000,250000,500000,1000000", help="messages per log")
    p.add_argument("--json", type=Path, help="also write every figure here")
    p.add_argument("--regenerate", action="store_true", help="rewrite the cached logs")
    args = p.parse_args()
    RESULTS.mkdir(parents=True, exist_ok=True)
    rows, report = [], []
    for size in (int(s) for s in args.sizes.split(",")):
        ticks = ticks_for(size, args.robots)
        path = RESULTS / f"analyse-{args.robots}r-{ticks}t.mcap"
        if args.regenerate or not path.exists():
            progress(f"writing {path.name} ({ticks} ticks of {args.robots} robots)")
            t0 = time.perf_counter()
            write_log(path, args.robots, ticks)
            progress(f"  written in {time.perf_counter() - t0:.1f} s")
        progress(f"analysing {path.name}")
        got = child(CHILD, path)
        read = child(READ_ONLY, path)
        mb = path.stat().st_size / 1e6
        n = got["messages"]
        growth = (got["peak_kb"] - got["base_kb"]) / 1024
        robot_ticks = ticks * args.robots
        figures = {
            "log": path.name,
            "messages": n,
            "ticks": got["ticks"],
            "file_mb": mb,
            "analyse_s": got["analyse_s"],
            "msgs_per_s": n / got["analyse_s"],
            "process_s": got["process_s"],
            "msgs_per_s_process": n / got["process_s"],
            "import_s": got["import_s"],
            "read_selected_msgs_per_s": n / read["selected_s"],
            "read_all_msgs_per_s": read["all"] / read["all_s"],
            "base_mb": got["base_kb"] / 1024,
            "peak_mb": got["peak_kb"] / 1024,
            "growth_mb": growth,
            "bytes_per_robot_tick": growth * 2**20 / robot_ticks,
            "agrees": got["agrees"],
        }
        report.append(figures)
        rows.append(
            [
                f"{n:,}",
                f"{mb:.1f}",
                f"{figures['msgs_per_s']:,.0f}",
                f"{figures['msgs_per_s_process']:,.0f}",
                f"{figures['read_selected_msgs_per_s']:,.0f}",
                f"{figures['read_all_msgs_per_s']:,.0f}",
                f"{figures['peak_mb']:.0f}",
                f"{growth:.1f}",
                f"{figures['bytes_per_robot_tick']:.0f}",
                "yes" if got["agrees"] else "NO",
            ]
        )
    head = [
        "messages",
        "file MB",
        "analyse msg/s",
        "incl. start msg/s",
        "read 5 topics msg/s",
        "read all msg/s",
        "peak RSS MB",
        "growth MB",
        "B/robot-tick",
        "live agrees",
    ]
    print(f"{args.robots} robots, 20 Hz; analyse = load + figures + table in a fresh process")
    print(render_table(head, rows, left=0))
    env = environment(["numpy", "mcap", "orjson"])
    save_json(args.json, {"environment": env, "runs": report})


if __name__ == "__main__":
    main()
