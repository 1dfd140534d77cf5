"""`aisle run`: one episode of a scenario in PyBullet, its per-robot table and its MCAP log."""

from __future__ import annotations

import argparse
import json
import math
import sys
from collections.abc import Callable
from dataclasses import asdict
from pathlib import Path
from typing import Any, TextIO

from aisle.arg_types import InRange, check_writable, episode_seconds, seed_number
from analysis.report import RUN_COLUMNS, fleet_line, plain, robot_table
from planners.coordination.shift_ideal import ShiftIdeal
from planners.local_registry import local_planner_names
from planners.registry import planner_names
from runner.env.backends import BACKENDS
from runner.episode import EpisodeOptions, EpisodeResult, Progress, run_episode
from runner.ideal import fleet_ideal
from runner.scenarios import load, resolve
from worlds.errors import AisleError
from worlds.limits import MAX_EPISODE_S, MAX_SEED, MIN_EPISODE_S
from worlds.overrides import SET_HELP, logged_text, parse_assignments
from worlds.scenario import COORDINATORS, LOG_DETAILS
from worlds.world import World

EXIT_FAILED = 1
EXIT_INTERRUPTED = 130


class RunOptionError(AisleError):
    """A flag of `aisle run` that names something that does not exist."""


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Register `aisle run`."""
    p = sub.add_parser(
        "run",
        help="run a scenario's fleet in PyBullet and log the episode as MCAP",
        description=(
            "Run one episode: every robot plans globally and locally, FCL checks every "
            "contact and clearance, and the episode is written to an MCAP file that opens in "
            "Foxglove. Exit 0 when every robot reached its goals without a collision, 1 "
            "otherwise, 2 for bad input, 130 when interrupted (the log is still complete)."
        ),
    )
    p.add_argument("scenario", help="scenario file, or a shipped name such as warehouse_small")
    p.add_argument(
        "--seed", type=seed_number, help=f"episode seed, 0 to {MAX_SEED} (default: the scenario's)"
    )
    p.add_argument(
        "--out", type=Path, help="MCAP log path (default: logs/<scenario>-seed<seed>.mcap)"
    )
    p.add_argument("--gui", action="store_true", help="open a PyBullet window (runs in real time)")
    p.add_argument(
        "--max-time",
        type=episode_seconds,
        metavar="S",
        help=f"sim-time limit in seconds, {MIN_EPISODE_S:g} to {MAX_EPISODE_S:g}",
    )
    p.add_argument(
        "--planner",
        action="append",
        metavar="NAME",
        help="global and/or local planner for every robot, e.g. --planner astar-octile "
        "--planner dwa (see `aisle planners`)",
    )
    p.add_argument(
        "--drive",
        choices=("kinematic", "wheels"),
        default="kinematic",
        help="kinematic: integrate the unicycle model (default, deterministic); wheels: "
        "velocity motors on the wheel joints",
    )
    p.add_argument(
        "--no-safety",
        dest="safety",
        action="store_false",
        default=None,
        help="switch the safety layer off (it slows or stops any command that could lead to "
        "contact), to study a planner's raw behaviour",
    )
    p.add_argument(
        "--backend",
        choices=BACKENDS,
        default="pybullet",
        help="pybullet: the full simulation (default); planar: a plane with a geometric "
        "lidar and the kinematic drive, no GUI, for large fleets",
    )
    p.add_argument(
        "--log",
        choices=LOG_DETAILS,
        default=None,
        help="what the log holds: full (every topic), fleet (no scans or paths, for "
        "sweeps), summary (metadata, scenario, events and the summary only); default: the "
        "scenario's episode.log, full unless it says otherwise",
    )
    p.add_argument("--set", action="append", metavar="KEY=VALUE", help=SET_HELP, default=None)
    p.add_argument(
        "--coordination",
        choices=COORDINATORS,
        help="how the fleet's robots are coordinated (the same as --set coordination=NAME)",
    )
    p.add_argument(
        "--no-ideal",
        dest="ideal",
        action="store_false",
        help="do not compute the roadmap's ideal throughput of a lifelong episode",
    )
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.add_argument("--quiet", action="store_true", help="no progress on stderr")
    p.add_argument(
        "--progress-every",
        type=InRange(0.0, MAX_EPISODE_S),
        default=None,
        metavar="S",
        help=argparse.SUPPRESS,
    )
    p.set_defaults(func=run)


def split_planners(names: list[str] | None) -> tuple[str | None, str | None]:
    """(global, local) planner names from --planner values, each from its own registry."""
    chosen_global: str | None = None
    chosen_local: str | None = None
    for name in names or []:
        if name in planner_names():
            if chosen_global is not None:
                raise RunOptionError(f"--planner: two global planners ({chosen_global}, {name})")
            chosen_global = name
        elif name in local_planner_names():
            if chosen_local is not None:
                raise RunOptionError(f"--planner: two local planners ({chosen_local}, {name})")
            chosen_local = name
        else:
            known = ", ".join([*planner_names(), *local_planner_names()])
            raise RunOptionError(f"--planner: unknown planner {name!r} (known: {known})")
    return chosen_global, chosen_local


def result_table(result: EpisodeResult) -> str:
    """The per-robot table and the fleet line, as `aisle analyse` writes them, fewer columns."""
    return (
        robot_table(result.robots, RUN_COLUMNS) + "\n" + fleet_line(result.fleet, with_rate=False)
    )


def result_json(result: EpisodeResult) -> dict[str, Any]:
    """The result as plain JSON values."""
    return plain(
        {
            "scenario": result.scenario,
            "seed": result.seed,
            "success": result.success,
            "interrupted": result.interrupted,
            "sim_time_s": result.sim_time,
            "wall_s": result.wall_s,
            "log": str(result.log_path) if result.log_path else None,
            "robots": [asdict(r) for r in result.robots],
            "fleet": asdict(result.fleet),
        }
    )


def _progress_printer(stream: TextIO, every: float) -> tuple[Callable[[Progress], None], bool]:
    """A progress callback: one line per ``every`` s of sim time, or a live line on a tty."""
    live = stream.isatty()
    last = [-math.inf]

    def show(p: Progress) -> None:
        """Write one progress line, or rewrite the live one."""
        if not live and p.sim_time - last[0] < every - 1e-9:
            return
        last[0] = p.sim_time
        speed = p.sim_time / p.wall_s if p.wall_s > 0 else math.inf
        text = (
            f"[run] t = {p.sim_time:6.1f} / {p.max_time:g} s   robots done {p.done}/{p.robots}"
            f"   {speed:5.1f}x real time"
        )
        if live:
            stream.write("\r" + text)
        else:
            stream.write(text + "\n")
        stream.flush()

    return show, live


def _ideal(world: World, seed: int, result: EpisodeResult) -> ShiftIdeal:
    """The roadmap's ideal over the same sim time, orders and seed."""
    return fleet_ideal(world, seed, max(result.sim_time, MIN_EPISODE_S))


def _share(result: EpisodeResult, ideal: ShiftIdeal) -> float:
    """The run's throughput as a share of the roadmap's ideal (0 when the ideal is 0)."""
    best = ideal.throughput_per_hour
    return result.fleet.throughput_per_hour / best if best > 0 else 0.0


def run(args: argparse.Namespace) -> int:
    """Run the episode; 0 when every robot arrived without a collision, 1 otherwise."""
    global_name, local_name = split_planners(args.planner)
    path = resolve(args.scenario)
    sets = [
        *(args.set or []),
        *([f"coordination={args.coordination}"] if args.coordination else []),
    ]
    world = load(path, parse_assignments(sets))
    seed = world.scenario.seed if args.seed is None else args.seed
    out = args.out or Path("logs") / f"{world.scenario.name}-seed{seed}.mcap"
    check_writable(out, "--out")
    options = EpisodeOptions(
        seed=seed,
        max_time=args.max_time,
        global_planner=global_name,
        local_planner=local_name,
        gui=args.gui,
        drive=args.drive,
        realtime=args.gui,
        safety=args.safety,
        backend=args.backend,
        log_detail=args.log,
    )
    progress, live = (None, False)
    if not args.quiet:
        every = args.progress_every if args.progress_every else 10.0
        progress, live = _progress_printer(sys.stderr, every)
    text = logged_text(Path(path).read_text(encoding="utf-8"), sets)
    result = run_episode(world, options, out, text, progress)
    if live:
        sys.stderr.write("\n")
    ideal = _ideal(world, seed, result) if result.fleet.lifelong and args.ideal else None
    if args.json:
        out = result_json(result)
        if ideal is not None:
            out["ideal"] = {
                "throughput_per_hour": ideal.throughput_per_hour,
                "orders_done": ideal.orders_done,
                "share": _share(result, ideal),
            }
        json.dump(plain(out), sys.stdout, indent=2)
        print()
    else:
        speed = result.sim_time / result.wall_s if result.wall_s > 0 else math.inf
        print(
            f"{result.scenario} (seed {result.seed}): {result.sim_time:.1f} s simulated in "
            f"{result.wall_s:.1f} s ({speed:.0f}x real time)"
            + (", interrupted" if result.interrupted else "")
        )
        print(result_table(result))
        if ideal is not None:
            print(
                f"roadmap ideal (aisle fleet-ideal): {ideal.throughput_per_hour:.0f}/h; this "
                f"fleet served {100 * _share(result, ideal):.0f}% of it"
            )
        print(f"log written to {out} ({result.messages} messages)")
        print(f"open it in Foxglove, or: aisle analyse {out} --plot logs")
    if result.interrupted:
        return EXIT_INTERRUPTED
    return 0 if result.success else EXIT_FAILED
