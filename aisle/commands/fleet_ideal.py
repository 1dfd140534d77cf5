"""`aisle fleet-ideal SCENARIO`: the throughput the scenario's roadmap allows, from its own
orders served by PIBT in lockstep with no physics or local planning."""

from __future__ import annotations

import argparse
import json
import sys
import time

from aisle.arg_types import episode_seconds, seed_number
from runner.ideal import fleet_ideal
from runner.scenarios import load, resolve
from worlds.overrides import SET_HELP, parse_assignments


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Register `aisle fleet-ideal`."""
    p = sub.add_parser(
        "fleet-ideal",
        help="the throughput a lifelong scenario's roadmap allows",
        description="Serve the scenario's orders (same seed, same assignment rule) with PIBT "
        "on its roadmap in lockstep: no physics, no local planning, every hop at full speed. "
        "`aisle run` reports a fleet's throughput as a share of this.",
    )
    p.add_argument("scenario", help="scenario file, or a shipped name such as warehouse_shift")
    p.add_argument("--seed", type=seed_number, help="episode seed (default: the scenario's)")
    p.add_argument(
        "--max-time", type=episode_seconds, metavar="S",
        help="horizon in seconds (default: the scenario's episode.max_time)",
    )  # fmt: skip
    p.add_argument("--set", action="append", metavar="KEY=VALUE", help=SET_HELP, default=None)
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Print the ideal's orders done and throughput."""
    world = load(resolve(args.scenario), parse_assignments(args.set))
    t0 = time.perf_counter()
    ideal = fleet_ideal(world, args.seed, args.max_time)
    wall = time.perf_counter() - t0
    sc = world.scenario
    if args.json:
        out = {
            "scenario": sc.name, "robots": len(sc.robots), "duration_s": ideal.duration_s,
            "hop_s": ideal.step_s, "orders_released": ideal.orders_released,
            "orders_done": ideal.orders_done, "throughput_per_hour": ideal.throughput_per_hour,
            "service_median_s": ideal.service_median_s, "wall_s": wall,
        }  # fmt: skip
        json.dump(out, sys.stdout, indent=2)
        print()
        return 0
    print(
        f"{sc.name}: {len(sc.robots)} robots on the roadmap for {ideal.duration_s:.0f} s "
        f"(hops of {ideal.step_s:.2f} s): {ideal.orders_done} of {ideal.orders_released} "
        f"orders done, {ideal.throughput_per_hour:.0f}/h ({wall:.1f} s to compute)"
    )
    return 0
