"""Coordination cost per tick: what the fleet coordinator alone takes, tick by tick.

Run as ``python bench/coordination.py [--before REF] [--counts 150] [--seeds 0 1]
[--time 60] [--coordinators pibt right-of-way] [--json PATH]``. Each episode is
warehouse_shift with ``fleet.count`` robots on the planar backend (the coordinator reads
the same fleet either way), in its own process, with every compiled kernel loaded first as
``aisle run`` does. Per tick it times the coordinator's reset and step (the stack's
``coordination_seconds``) and reports the mean with the first tick apart, the 99th
percentile, the longest tick after the first, and the first. With ``--before REF`` the
same episodes run, interleaved, on a checkout of that revision, and each mean is also given
as a ratio to it. It prints, and never fails on timing.

The issue's targets at 150 robots: under 1 ms a tick on average, no tick over 20 ms.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import subprocess
import sys
from dataclasses import asdict, dataclass
from pathlib import Path

from fleet_speed import ROOT, Tree, checkout
from timing import environment, grouped_lines, progress, save_json

TARGET_MEAN_MS = 1.0
TARGET_MAX_MS = 20.0

#: One episode in-process; prints the per-tick coordination times (s) as JSON.
CHILD = """
import json, sys
from runner.env import FleetEnv
from runner.policy.stack import PlannerStack, StackOptions, robot_generators
from runner.scenarios import load
coordination, count, seed = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
horizon = float(sys.argv[4])
world = load("warehouse_shift", overrides={"fleet.count": count, "coordination": coordination,
                                           "seed": seed})
env = FleetEnv(world, backend="planar", max_time=horizon)
obs, infos = env.reset()
stack = PlannerStack(env, StackOptions(), robot_generators(env.seed, len(env.possible_agents)))
stack.warm_up()
ticks = []
while env.agents:
    before = stack.coordination_seconds
    decision = stack.act(obs, infos)
    ticks.append(stack.coordination_seconds - before)
    for rid in decision.give_up:
        env.retire(rid)
    obs, _, _, _, infos = env.step(decision.actions)
print(json.dumps(ticks))
"""


@dataclass
class Row:
    """One episode's coordination cost per tick (ms)."""

    tree: str
    coordinator: str
    robots: int
    seed: int
    ticks: int
    mean_ms: float  # the first tick apart
    p99_ms: float
    max_ms: float  # after the first tick
    first_ms: float


def measure(tree: Tree, coordinator: str, count: int, seed: int, horizon: float) -> Row:
    """One episode of ``tree``'s code in a fresh process."""
    env = {**os.environ, "PYTHONPATH": str(tree.root)}
    args = [sys.executable, "-c", CHILD, coordinator, str(count), str(seed), str(horizon)]
    done = subprocess.run(args, env=env, cwd=tree.root, capture_output=True, text=True,
                          check=False)  # fmt: skip
    if done.returncode != 0:
        raise RuntimeError(f"{tree.label}: {coordinator} at {count} robots failed:\n"
                           f"{done.stderr[-2000:]}")  # fmt: skip
    ticks = [1000.0 * t for t in json.loads(done.stdout.splitlines()[-1])]
    rest = sorted(ticks[1:]) or [0.0]
    return Row(
        tree.label, coordinator, count, seed, len(ticks), sum(rest) / len(rest),
        rest[min(len(rest) - 1, int(0.99 * len(rest)))], rest[-1], ticks[0],
    )  # fmt: skip


def report(rows: list[Row]) -> str:
    """The table, with each mean's ratio to the same episode before when there is one."""
    before = {(r.coordinator, r.robots, r.seed): r for r in rows if r.tree == "before"}
    header = (f"{'tree':>6} {'coordinator':>12} {'robots':>6} {'seed':>4} {'ticks':>5} "
              f"{'mean ms':>8} {'x before':>8} {'p99 ms':>7} {'max ms':>7} "
              f"{'first ms':>8}")  # fmt: skip

    def line(r: Row) -> str:
        b = before.get((r.coordinator, r.robots, r.seed))
        ratio = f"{r.mean_ms / b.mean_ms:.2f}" if b is not None and r.tree != "before" else ""
        return (f"{r.tree:>6} {r.coordinator:>12} {r.robots:>6} {r.seed:>4} {r.ticks:>5} "
                f"{r.mean_ms:>8.2f} {ratio:>8} {r.p99_ms:>7.2f} {r.max_ms:>7.1f} "
                f"{r.first_ms:>8.1f}")  # fmt: skip

    ordered = sorted(rows, key=lambda r: (r.coordinator, r.robots, r.seed, r.tree != "before"))
    lines = grouped_lines(header, ordered, lambda r: (r.coordinator, r.robots), line)
    lines += ["", f"targets: mean under {TARGET_MEAN_MS:g} ms a tick, no tick over "
              f"{TARGET_MAX_MS:g} ms (max is after the first tick, first shown apart)"]  # fmt: skip
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    """Measure, print, and optionally write JSON."""
    parser = argparse.ArgumentParser(description="Benchmark coordination cost per tick.")
    parser.add_argument("--before", metavar="REF", help="also measure this git revision")
    parser.add_argument("--counts", type=int, nargs="+", default=[150])
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1])
    parser.add_argument("--time", type=float, default=60.0, help="sim seconds per run (60)")
    parser.add_argument("--coordinators", nargs="+", default=["pibt", "right-of-way"])
    parser.add_argument("--json", type=Path, help="also write every figure as JSON here")
    args = parser.parse_args(argv)
    if args.time <= 0 or min(args.counts) < 1:
        parser.error("--time and --counts must be above 0")
    rows: list[Row] = []
    with contextlib.ExitStack() as stack:
        trees = [Tree("now", ROOT)]
        if args.before:
            trees.insert(0, Tree("before", stack.enter_context(checkout(args.before))))
        for tree in trees:
            progress(f"{tree.label}: warm the numba caches")
            for coordinator in args.coordinators:
                measure(tree, coordinator, 5, 0, 1.0)
        for coordinator in args.coordinators:
            for count in args.counts:
                for seed in args.seeds:
                    for tree in trees:
                        progress(f"{tree.label}: {coordinator}, {count} robots, seed {seed}")
                        rows.append(measure(tree, coordinator, count, seed, args.time))
    print(report(rows))
    save_json(args.json, {"environment": environment(["numba", "numpy"]),
                          "rows": [asdict(r) for r in rows]})  # fmt: skip
    return 0


if __name__ == "__main__":
    sys.exit(main())
