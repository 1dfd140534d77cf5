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

from aisle.arg_types import InRange, check_writable, episode_seconds, seed_number, writing
from aisle.reports.local_report import Summary, summarise, table
from planners.local_registry import local_planner_names, warm_up_local_planner
from planners.registry import make_planner
from robots.kinematics import UnicycleLimits
from robots.spec import RobotSpec, get_spec
from runner.local_run import LocalRun, LocalTrial, drive, local_trials
from runner.scenarios import load, resolve
from worlds.errors import AisleError
from worlds.limits import MAX_EPISODE_S, MAX_LOCAL_RUNS, MAX_SEED, MIN_EPISODE_S
from worlds.world import World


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


def _trials(args: argparse.Namespace, world: World, spec: RobotSpec, seed: int) -> list[LocalTrial]:
    """The scenario's first robot's start and first goal, or ``--runs`` seeded random pairs."""
    try:
        return local_trials(world, spec.radius, args.runs or None, seed)
    except ValueError as exc:
        raise AisleError(f"{args.scenario}: {exc}") from None


def _drive_all(
    args: argparse.Namespace,
    world: World,
    spec: RobotSpec,
    names: list[str],
    trials: list[LocalTrial],
) -> dict[str, list[LocalRun]]:
    """Every planner over every pair, each run with its pair's generator; progress on stderr."""
    show = sys.stderr.isatty() or len(trials) > 1
    results: dict[str, list[LocalRun]] = {}
    for name in names:
        runs = []
        for k, trial in enumerate(trials):
            run_k = drive(
                world, spec, name, trial.start, trial.goal, trial.rng(),
                max_time=args.max_time, global_planner=args.global_planner,
                safety=args.safety,
            )  # fmt: skip
            runs.append(run_k)
            if show and (k + 1) % 20 == 0:
                print(f"[local] {name}: {k + 1}/{len(trials)} runs", file=sys.stderr)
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
    trials: list[LocalTrial],
    seed: int,
    rows: list[Summary],
) -> None:
    """The line saying what was driven, then the table."""
    robot = world.scenario.robots[0]
    what = (
        f"{len(trials)} random start/goal pairs (seed {seed})"
        if args.runs
        else (
            f"robot {robot.id} from ({robot.start.x:g}, {robot.start.y:g}) to "
            f"({trials[0].goal[0]:g}, {trials[0].goal[1]:g})"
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
    trials = _trials(args, world, spec, seed)
    results = _drive_all(args, world, spec, names, trials)
    rows = [summarise(name, runs) for name, runs in results.items()]
    out = _plot(args, world, results) if args.plot is not None else None
    if args.json:
        json.dump([r.as_json() for r in rows], sys.stdout, indent=2)
        print()
    else:
        _print_table(args, world, spec, trials, seed, rows)
        if out is not None:
            print(f"plot written to {out}")
    return 0 if all(r.arrivals == r.runs for r in rows) else 1
