"""Local-planner benchmark: one step with 36 sensed points, and whole runs' planning time.

Prints medians for every registered local planner side by side, in one process, and the
ratios to the targets (50 us a step; 5 ms planning for a 10 m run on paper_moderate, where
the paper reports 0.11-0.17 s in MATLAB). It measures; it asserts nothing about time.
"""

from __future__ import annotations

import argparse
import math
import statistics
import sys
import time
from pathlib import Path

import numpy as np
from timing import gc_paused, progress

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from planners.local_registry import local_planner_names, make_local_planner
from planners.local_types import Command, LocalObservation
from robots.kinematics import UnicycleLimits
from robots.spec import get_spec
from runner.local_run import drive, sample_pairs
from runner.scenarios import load
from worlds.scenario import Pose2D

STEP_TARGET_US = 50.0
RUN_TARGET_MS = 5.0
PAPER_RUN_MS = (110.0, 170.0)


def step_times(name: str, repeats: int) -> float:
    """Median microseconds of one planner step with 36 sensed points in 8 obstacles."""
    spec = get_spec("diffbot")
    limits = UnicycleLimits.from_spec(spec)
    rng = np.random.default_rng(3)
    planner = make_local_planner(name, limits, 0.05, rng, spec.radius)
    planner.reset()
    angles = np.linspace(0, 2 * math.pi, 36, endpoint=False)
    ranges = 1.0 + 1.5 * rng.random(36)
    points = np.stack([5 + ranges * np.cos(angles), 5 + ranges * np.sin(angles)], axis=1)
    clusters = np.repeat(np.arange(8), [5, 5, 5, 5, 4, 4, 4, 4])
    obs = LocalObservation(0.0, Pose2D(5.0, 5.0, 0.3), Command(0.5, 0.1), (9.0, 9.0),
                           (9.0, 9.0), points, clusters)  # fmt: skip
    for _ in range(50):
        planner.step(obs)
    samples = []
    with gc_paused():
        for _ in range(repeats):
            t0 = time.perf_counter()
            planner.step(obs)
            samples.append(time.perf_counter() - t0)
    return statistics.median(samples) * 1e6


def run_times(name: str, runs: int) -> tuple[float, float, int]:
    """Median planning ms per 10 m of driving on paper_moderate, mean run length, arrivals."""
    world = load("paper_moderate")
    spec = get_spec(world.scenario.robots[0].spec)
    pairs = sample_pairs(world, spec.radius, runs, np.random.default_rng(11))
    per10, lengths, arrived = [], [], 0
    for k, (start, goal) in enumerate(pairs):
        run = drive(world, spec, name, start, goal, np.random.default_rng(k))
        arrived += run.arrived
        if run.arrived and run.length_m > 1.0:
            per10.append(run.wall_s * 1e3 * 10.0 / run.length_m)
            lengths.append(run.length_m)
    med = statistics.median(per10) if per10 else math.nan
    return med, (statistics.mean(lengths) if lengths else math.nan), arrived


def main(argv: list[str] | None = None) -> int:
    """Run both measurements for every planner and print the table."""
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--repeats", type=int, default=2000, help="timed steps per planner")
    parser.add_argument("--runs", type=int, default=20, help="random runs per planner")
    args = parser.parse_args(argv)
    rows = []
    for name in local_planner_names():
        progress(f"{name}: {args.repeats} steps")
        step_us = step_times(name, args.repeats)
        progress(f"{name}: {args.runs} runs on paper_moderate")
        run_ms, length, arrived = run_times(name, args.runs)
        rows.append((name, step_us, run_ms, length, arrived))
    print("Local planner benchmark (medians; planning time only, no sensing or simulation)")
    print(f"{'planner':20s} {'step (us)':>10s} {'/50 us':>7s} {'10 m run (ms)':>14s} "
          f"{'/5 ms':>7s} {'vs paper':>9s} {'arrived':>8s}")  # fmt: skip
    for name, step_us, run_ms, _length, arrived in rows:
        paper = f"{PAPER_RUN_MS[0] / run_ms:.0f}x" if run_ms == run_ms else "-"
        print(
            f"{name:20s} {step_us:10.1f} {step_us / STEP_TARGET_US:6.2f}x {run_ms:14.2f} "
            f"{run_ms / RUN_TARGET_MS:6.2f}x {paper:>9s} {arrived:>4d}/{args.runs}"
        )
    print("step: one call of step() with 36 sensed points in 8 obstacles (diffbot).")
    print("10 m run: planning wall time of arrived runs, scaled to 10 m of path; 'vs paper' is")
    print("the paper's fastest figure (0.11 s, MATLAB) over ours.")
    return 0


if __name__ == "__main__":
    sys.exit(main())
