"""Throughput against fleet size for each coordinator on a lifelong scenario.

Runs ``warehouse_shift`` (or another lifelong scenario) with ``--set fleet.count=N`` for each
N, coordinator and seed, each episode in its own process on the planar backend (the
geometric lidar; robots drive kinematically either way, so the planners see the same
world), and reports orders per hour, collisions, deadlocks and the share of the roadmap's
ideal (``aisle fleet-ideal``) as a table, a JSON file (with each episode's orders done per
minute) and a plot.

    .venv/bin/python bench/fleet_sweep.py --counts 25 50 100 150 --seeds 0 1 2 --time 180
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path

COORDINATORS = ("pibt", "right-of-way", "none")


def episode(scenario: str, count: int, coordination: str, seed: int, horizon: float) -> dict:
    """One planar episode of ``horizon`` seconds; its fleet figures."""
    from planners.fleet_metrics import orders_from_events, plain_events, throughput_series
    from planners.outcomes import EventKind
    from runner.env import FleetEnv
    from runner.ideal import fleet_ideal
    from runner.policy.stack import PlannerStack, StackOptions, robot_generators
    from runner.scenarios import load

    overrides = {"fleet.count": count, "coordination": coordination, "seed": seed}
    world = load(scenario, overrides=overrides)
    env = FleetEnv(world, backend="planar", max_time=horizon)
    wall0 = time.perf_counter()
    obs, infos = env.reset()
    stack = PlannerStack(env, StackOptions(), robot_generators(env.seed, len(env.possible_agents)))
    ticks = 0
    while env.agents:
        decision = stack.act(obs, infos)
        for rid in decision.give_up:
            env.retire(rid)
        obs, _, _, _, infos = env.step(decision.actions)
        ticks += 1
    events = [e for s in env.states for e in s.events]
    per_minute = throughput_series(orders_from_events(plain_events(events)), env.time, 60.0)[1]
    kinds = [e.kind for e in events]
    kinds += [e.kind for p in stack.pilots.values() for e in p.events]
    done = kinds.count(EventKind.ORDER_DONE)
    ideal = fleet_ideal(world, seed, horizon)
    per_hour = done * 3600.0 / env.time
    return {
        "scenario": scenario, "robots": count, "coordination": coordination, "seed": seed,
        "sim_s": env.time, "orders_done": done, "throughput_per_hour": per_hour,
        "ideal_per_hour": ideal.throughput_per_hour,
        "share_of_ideal": per_hour / ideal.throughput_per_hour if ideal.orders_done else 0.0,
        "collisions": kinds.count(EventKind.COLLISION),
        "deadlocks": stack.deadlocks, "unresolved_deadlocks": stack.watch.unresolved(),
        "stuck": sum(s.status == "stuck" for s in env.states),
        "coordination_ms_per_tick": 1000.0 * stack.coordination_seconds / max(ticks, 1),
        "wall_s": time.perf_counter() - wall0,
        # Orders done in each minute: a fleet that jams shows it here before its mean does.
        "orders_per_minute": [int(c) for c in per_minute],
    }  # fmt: skip


def main() -> int:
    """Run the grid, print the table, write JSON and the plot."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", default="warehouse_shift")
    ap.add_argument("--counts", type=int, nargs="+", default=[25, 50, 100, 150])
    ap.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    ap.add_argument("--coordinators", nargs="+", default=list(COORDINATORS))
    ap.add_argument("--time", type=float, default=180.0, help="sim seconds per episode")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", type=Path, default=Path("bench/results/fleet_sweep.json"))
    ap.add_argument(
        "--reuse", type=Path, default=None,
        help="an earlier run's JSON: its rows of coordinators not run now are kept (for a "
        "change that touched one coordinator only); their ideal is the new run's",
    )  # fmt: skip
    args = ap.parse_args()
    if args.reuse is not None and not args.reuse.is_file():
        ap.error(f"--reuse {args.reuse}: no such file")
    grid = [
        (args.scenario, n, c, s, args.time)
        for n in sorted(args.counts, reverse=True) for c in args.coordinators for s in args.seeds
    ]  # fmt: skip
    rows = []
    with ProcessPoolExecutor(args.workers) as pool:
        futures = [pool.submit(episode, *g) for g in grid]
        for k, f in enumerate(as_completed(futures), 1):
            row = f.result()
            rows.append(row)
            print(
                f"[{k}/{len(grid)}] N={row['robots']:3d} {row['coordination']:12s} "
                f"seed {row['seed']}: {row['throughput_per_hour']:6.0f}/h "
                f"({100 * row['share_of_ideal']:3.0f}% of ideal), {row['collisions']} collisions, "
                f"{row['deadlocks']} deadlocks ({row['unresolved_deadlocks']} open), "
                f"{row['wall_s']:.0f} s",
                file=sys.stderr,
            )
    if args.reuse is not None:
        rows += reused(json.loads(args.reuse.read_text()), rows, set(args.coordinators))
    rows.sort(key=lambda r: (r["robots"], r["coordination"], r["seed"]))
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(rows, indent=1))
    print(table(rows))
    plot(rows, args.out.with_suffix(".png"))
    return 0


def reused(old: list[dict], new: list[dict], ran: set[str]) -> list[dict]:
    """The earlier rows of coordinators not run now, each with the ideal of the new run's
    episode of the same scenario, size, seed and horizon (the ideal runs PIBT, which may
    have changed)."""
    ideal = {(r["scenario"], r["robots"], r["seed"], r["sim_s"]): r["ideal_per_hour"] for r in new}
    out = []
    for r in old:
        if r["coordination"] in ran:
            continue
        key = (r["scenario"], r["robots"], r["seed"], r["sim_s"])
        if key in ideal:
            r = {**r, "ideal_per_hour": ideal[key]}
            r["share_of_ideal"] = r["throughput_per_hour"] / r["ideal_per_hour"]
        out.append(r)
    return out


def table(rows: list[dict]) -> str:
    """Mean over seeds per fleet size and coordinator, as a Markdown table."""
    lines = [
        "| robots | coordinator | orders/h (mean, min-max over seeds) | share of ideal | "
        "collisions | deadlocks (open) |",
        "|---:|---|---:|---:|---:|---:|",
    ]
    keys = sorted({(r["robots"], r["coordination"]) for r in rows})
    for n, c in keys:
        rs = [r for r in rows if r["robots"] == n and r["coordination"] == c]
        tp = [r["throughput_per_hour"] for r in rs]
        share = sum(r["share_of_ideal"] for r in rs) / len(rs)
        lines.append(
            f"| {n} | {c} | {sum(tp) / len(tp):.0f} ({min(tp):.0f}-{max(tp):.0f}) | "
            f"{100 * share:.0f} % | {sum(r['collisions'] for r in rs)} | "
            f"{sum(r['deadlocks'] for r in rs)} ({sum(r['unresolved_deadlocks'] for r in rs)}) |"
        )
    return "\n".join(lines)


def plot(rows: list[dict], path: Path) -> None:
    """Orders per hour against fleet size, one line per coordinator, and the ideal."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4.2))
    counts = sorted({r["robots"] for r in rows})
    for c in sorted({r["coordination"] for r in rows}):
        mean = [_mean(rows, n, c, "throughput_per_hour") for n in counts]
        ax.plot(counts, mean, marker="o", label=c)
    ideal = [_mean(rows, n, None, "ideal_per_hour") for n in counts]
    ax.plot(counts, ideal, "k--", label="roadmap ideal (PIBT, no physics)")
    ax.set_xlabel("robots")
    ax.set_ylabel("orders done per hour")
    ax.set_title(f"{rows[0]['scenario']}: throughput against fleet size")
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=120)


def _mean(rows: list[dict], n: int, c: str | None, key: str) -> float:
    """The mean of ``key`` over the rows of fleet size ``n`` (and coordinator ``c``)."""
    vals = [r[key] for r in rows if r["robots"] == n and (c is None or r["coordination"] == c)]
    return sum(vals) / len(vals) if vals else float("nan")


if __name__ == "__main__":
    raise SystemExit(main())
