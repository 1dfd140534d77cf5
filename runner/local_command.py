"""`aisle local SCENARIO`: local planners alone, start to goal, side by side.

Each planner drives the scenario's first robot from its start to its first goal, or, with
``--runs N``, over N seeded random start/goal pairs on the scenario's free space. The table
gives arrival rate, collisions, path length, turns, sim time, planner steps, annealing
iterations and planning wall time.
"""

from __future__ import annotations

import argparse
import json
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from runner.arg_types import check_writable, positive_int, positive_number
from runner.text_table import render_table
from worlds.errors import AisleError


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Register `aisle local`."""
    p = sub.add_parser(
        "local",
        help="drive with local planners alone and compare them",
        description="Drive a unicycle robot with each local planner from start to goal (no "
        "global path, no physics), sensing obstacles with a lidar model and checking "
        "collisions with FCL.",
    )
    p.add_argument("scenario", type=Path, metavar="SCENARIO", help="scenario file or name")
    p.add_argument(
        "--planner",
        action="append",
        metavar="NAME",
        help="local planner (repeat; default: all). See `aisle planners`.",
    )
    p.add_argument(
        "--runs",
        type=positive_int,
        metavar="N",
        help="N seeded random start/goal pairs instead of the scenario's own",
    )
    p.add_argument(
        "--seed", type=int, default=None, metavar="S", help="seed (default: the scenario's)"
    )
    p.add_argument(
        "--max-time",
        type=positive_number,
        default=60.0,
        metavar="S",
        help="sim-time limit per run in seconds (default 60)",
    )
    p.add_argument(
        "--global",
        dest="global_planner",
        metavar="NAME",
        help="plan a global path first with this planner (e.g. astar-improved) and follow "
        "it with a lookahead target; default: head straight for the goal",
    )
    p.add_argument("--plot", type=Path, metavar="PNG", help="draw trajectories and minima")
    p.add_argument("--json", action="store_true", help="print JSON instead of a table")
    p.set_defaults(func=run)


@dataclass(frozen=True)
class Summary:
    """One planner's figures over its runs; lengths, turns and times over arrived runs."""

    planner: str
    runs: int
    arrivals: int
    collisions: int
    length_m: float | None
    turns: float | None
    sim_time_s: float | None
    steps: float
    annealing_iterations: float | None
    wall_ms: float

    @property
    def arrival_rate(self) -> float:
        """Share of runs that reached the goal without a collision."""
        return self.arrivals / self.runs if self.runs else 0.0

    def as_json(self) -> dict[str, Any]:
        """The documented JSON keys."""
        return {
            "planner": self.planner,
            "runs": self.runs,
            "arrival_rate": self.arrival_rate,
            "collisions": self.collisions,
            "length_m": self.length_m,
            "turns": self.turns,
            "sim_time_s": self.sim_time_s,
            "steps": self.steps,
            "annealing_iterations": self.annealing_iterations,
            "wall_ms": self.wall_ms,
        }


def summarise(planner: str, runs: list) -> Summary:
    """Aggregate runs of one planner."""
    arrived = [r for r in runs if r.arrived]

    def mean(values: list[float]) -> float | None:
        return float(np.mean(values)) if values else None

    escapes = [r.annealing_iterations / r.escapes for r in runs if r.escapes]
    return Summary(
        planner=planner,
        runs=len(runs),
        arrivals=len(arrived),
        collisions=sum(r.outcome == "collided" for r in runs),
        length_m=mean([r.length_m for r in arrived]),
        turns=mean([float(r.turns) for r in arrived]),
        sim_time_s=mean([r.sim_time_s for r in arrived]),
        steps=float(np.mean([r.steps for r in runs])),
        annealing_iterations=mean(escapes),
        wall_ms=float(np.mean([r.wall_s for r in runs])) * 1e3,
    )


def _fmt(value: float | None, spec: str) -> str:
    return "-" if value is None else format(value, spec)


def table(rows: list[Summary]) -> str:
    """Aligned text table of the summaries."""
    head = ["planner", "runs", "arrival", "collisions", "length (m)", "turns", "time (s)",
            "steps", "SA iters/escape", "wall (ms)"]  # fmt: skip
    body = [
        [
            s.planner,
            str(s.runs),
            f"{100 * s.arrival_rate:.1f} %",
            str(s.collisions),
            _fmt(s.length_m, ".2f"),
            _fmt(s.turns, ".1f"),
            _fmt(s.sim_time_s, ".1f"),
            f"{s.steps:.0f}",
            _fmt(s.annealing_iterations, ".1f"),
            f"{s.wall_ms:.2f}",
        ]
        for s in rows
    ]
    return render_table(head, body)


def run(args: argparse.Namespace) -> int:
    """Drive every requested planner; 0 when every run arrived, 1 otherwise."""
    from planners.local_registry import local_planner_names, warm_up_local_planner
    from planners.registry import make_planner
    from robots.kinematics import UnicycleLimits
    from robots.spec import get_spec
    from runner.local_run import drive, lidar_for, sample_pairs
    from runner.scenarios import load, resolve

    names = args.planner or local_planner_names()
    world = load(resolve(args.scenario))
    if args.plot is not None:
        check_writable(args.plot, "--plot")
    sc = world.scenario
    robot = sc.robots[0]
    spec = get_spec(robot.spec)
    limits = UnicycleLimits.from_spec(spec)
    for name in names:  # fail on a bad name before any driving, and compile kernels
        warm_up_local_planner(name, limits, spec.radius)
    if args.global_planner is not None:
        make_planner(args.global_planner)
    seed = sc.seed if args.seed is None else args.seed
    root = np.random.SeedSequence(seed)
    pair_seq, run_seq = root.spawn(2)
    if args.runs:
        try:
            pairs = sample_pairs(world, spec.radius, args.runs, np.random.default_rng(pair_seq))
        except ValueError as exc:
            raise AisleError(f"{args.scenario}: {exc}") from None
    else:
        pairs = [(robot.start, sc.task_points(robot)[0])]
    lidar = lidar_for(world)
    run_seeds = run_seq.spawn(len(pairs))
    results: dict[str, list] = {}
    show = sys.stderr.isatty() or len(pairs) > 1
    for name in names:
        runs = []
        for k, (start, goal) in enumerate(pairs):
            rng = np.random.default_rng(run_seeds[k])
            run_k = drive(
                world, lidar, spec, name, start, goal, rng,
                max_time=args.max_time, global_planner=args.global_planner,
            )  # fmt: skip
            runs.append(run_k)
            if show and (k + 1) % 20 == 0:
                print(f"[local] {name}: {k + 1}/{len(pairs)} runs", file=sys.stderr)
        results[name] = runs
    rows = [summarise(name, runs) for name, runs in results.items()]
    if args.plot is not None:
        from runner.local_plot import plot_local

        try:
            how = (
                f"local planners following {args.global_planner} paths"
                if args.global_planner
                else "local planners alone"
            )
            out = plot_local(world, results, args.plot, how)
        except OSError as exc:
            raise AisleError(f"--plot {args.plot}: cannot write ({exc.strerror})") from None
    if args.json:
        json.dump([r.as_json() for r in rows], sys.stdout, indent=2)
        print()
    else:
        what = (
            f"{len(pairs)} random start/goal pairs (seed {seed})"
            if args.runs
            else (
                f"robot {robot.id} from ({robot.start.x:g}, {robot.start.y:g}) to "
                f"({pairs[0][1][0]:g}, {pairs[0][1][1]:g})"
            )
        )
        how = f", following {args.global_planner} paths" if args.global_planner else ""
        print(f"{sc.name}: {what}, {spec.name} (radius {spec.radius:g} m){how}")
        print(table(rows))
        if args.plot is not None:
            print(f"plot written to {out}")
    return 0 if all(r.arrivals == r.runs for r in rows) else 1
