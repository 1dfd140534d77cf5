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
from pathlib import Path

import numpy as np

from aisle.arg_types import InRange, check_writable, episode_seconds, seed_number, writing
from aisle.reports.local_report import Summary, summarise, table
from planners.local_registry import local_planner_names, warm_up_local_planner
from planners.registry import make_planner
from robots.kinematics import UnicycleLimits
from robots.spec import RobotSpec, get_spec
from runner.local_run import LocalRun, drive, sample_pairs
from runner.scenarios import load, resolve
from worlds.errors import AisleError
from worlds.limits import MAX_EPISODE_S, MAX_LOCAL_RUNS, MAX_SEED, MIN_EPISODE_S
from worlds.scenario import Pose2D
from worlds.world import World

#: A run's start pose and goal point.
Pair = tuple[Pose2D, tuple[float, float]]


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
        type=InRange(1, MAX_LOCAL_RUNS, whole=True),
        metavar="N",
        help=f"N seeded random start/goal pairs instead of the scenario's own, 1 to "
        f"{MAX_LOCAL_RUNS}",
    )
    p.add_argument(
        "--seed",
        type=seed_number,
        default=None,
        metavar="S",
        help=f"seed, 0 to {MAX_SEED} (default: the scenario's)",
    )
    p.add_argument(
        "--max-time",
        type=episode_seconds,
        default=60.0,
        metavar="S",
        help=f"sim-time limit per run in seconds, {MIN_EPISODE_S:g} to {MAX_EPISODE_S:g} "
        "(default 60)",
    )
    p.add_argument(
        "--global",
        dest="global_planner",
        metavar="NAME",
        help="plan a global path first with this planner (e.g. astar-improved) and follow "
        "it with a lookahead target; default: head straight for the goal",
    )
    p.add_argument(
        "--no-safety",
        dest="safety",
        action="store_false",
        help="switch the safety layer off: the local planner's commands reach the wheels as "
        "they are",
    )
    p.add_argument("--plot", type=Path, metavar="PNG", help="draw trajectories and minima")
    p.add_argument("--json", action="store_true", help="print JSON instead of a table")
    p.set_defaults(func=run)


def _pairs(
    args: argparse.Namespace, world: World, spec: RobotSpec, seed: np.random.SeedSequence
) -> list[Pair]:
    """The scenario's first robot's start and first goal, or ``--runs`` seeded random pairs."""
    if not args.runs:
        robot = world.scenario.robots[0]
        return [(robot.start, world.scenario.task_points(robot)[0])]
    try:
        return sample_pairs(world, spec.radius, args.runs, np.random.default_rng(seed))
    except ValueError as exc:
        raise AisleError(f"{args.scenario}: {exc}") from None


def _drive_all(
    args: argparse.Namespace,
    world: World,
    spec: RobotSpec,
    names: list[str],
    pairs: list[Pair],
    seed: np.random.SeedSequence,
) -> dict[str, list[LocalRun]]:
    """Every planner over every pair, each run with its own generator; progress on stderr."""
    run_seeds = seed.spawn(len(pairs))
    show = sys.stderr.isatty() or len(pairs) > 1
    results: dict[str, list[LocalRun]] = {}
    for name in names:
        runs = []
        for k, (start, goal) in enumerate(pairs):
            rng = np.random.default_rng(run_seeds[k])
            run_k = drive(
                world, spec, name, start, goal, rng,
                max_time=args.max_time, global_planner=args.global_planner,
                safety=args.safety,
            )  # fmt: skip
            runs.append(run_k)
            if show and (k + 1) % 20 == 0:
                print(f"[local] {name}: {k + 1}/{len(pairs)} runs", file=sys.stderr)
        results[name] = runs
    return results


def _plot(args: argparse.Namespace, world: World, results: dict[str, list[LocalRun]]) -> Path:
    """Draw every planner's runs into ``--plot``."""
    from aisle.reports.local_plot import plot_local  # matplotlib only when a plot is asked for

    how = (
        f"local planners following {args.global_planner} paths"
        if args.global_planner
        else "local planners alone"
    )
    with writing(args.plot, "--plot"):
        return plot_local(world, results, args.plot, how)


def _print_table(
    args: argparse.Namespace,
    world: World,
    spec: RobotSpec,
    pairs: list[Pair],
    seed: int,
    rows: list[Summary],
) -> None:
    """The line saying what was driven, then the table."""
    robot = world.scenario.robots[0]
    what = (
        f"{len(pairs)} random start/goal pairs (seed {seed})"
        if args.runs
        else (
            f"robot {robot.id} from ({robot.start.x:g}, {robot.start.y:g}) to "
            f"({pairs[0][1][0]:g}, {pairs[0][1][1]:g})"
        )
    )
    how = f", following {args.global_planner} paths" if args.global_planner else ""
    print(f"{world.scenario.name}: {what}, {spec.name} (radius {spec.radius:g} m){how}")
    print(table(rows))


def run(args: argparse.Namespace) -> int:
    """Drive every requested planner; 0 when every run arrived, 1 otherwise."""
    names = args.planner or local_planner_names()
    world = load(resolve(args.scenario))
    if args.plot is not None:
        check_writable(args.plot, "--plot")
    spec = get_spec(world.scenario.robots[0].spec)
    limits = UnicycleLimits.from_spec(spec)
    for name in names:  # fail on a bad name before any driving, and compile kernels
        warm_up_local_planner(name, limits, spec.radius)
    if args.global_planner is not None:
        make_planner(args.global_planner)
    seed = world.scenario.seed if args.seed is None else args.seed
    pair_seq, run_seq = np.random.SeedSequence(seed).spawn(2)
    pairs = _pairs(args, world, spec, pair_seq)
    results = _drive_all(args, world, spec, names, pairs, run_seq)
    rows = [summarise(name, runs) for name, runs in results.items()]
    out = _plot(args, world, results) if args.plot is not None else None
    if args.json:
        json.dump([r.as_json() for r in rows], sys.stdout, indent=2)
        print()
    else:
        _print_table(args, world, spec, pairs, seed, rows)
        if out is not None:
            print(f"plot written to {out}")
    return 0 if all(r.arrivals == r.runs for r in rows) else 1
