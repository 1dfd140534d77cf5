"""`aisle validate FILE...`: every problem of every scenario file, one line each."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from runner.roadmap_check import EMPTY, roadmap_notes
from runner.scenarios import load, resolve
from worlds.overrides import SET_HELP, parse_assignments
from worlds.scenario_fields import ScenarioError

EXIT_PROBLEMS = 2


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Register `aisle validate`."""
    p = sub.add_parser(
        "validate",
        help="check scenario files and list every problem",
        description="Check scenario files: keys, types, ranges, geometry and reachability. "
        "Prints one line per problem as FILE:LINE key.path: message; exit 2 on any problem.",
    )
    p.add_argument(
        "files",
        nargs="+",
        type=Path,
        metavar="FILE",
        help="scenario YAML files (or names of shipped scenarios)",
    )
    p.add_argument("--set", action="append", metavar="KEY=VALUE", help=SET_HELP, default=None)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Validate each file; 0 when all are valid, 2 otherwise."""
    bad = 0
    overrides = parse_assignments(args.set)
    for file in args.files:
        try:
            world = load(file, overrides)
        except ScenarioError as exc:
            bad += 1
            for problem in exc.problems:
                print(problem)
            continue
        sc = world.scenario
        notes = roadmap_notes(world)
        if EMPTY in notes:
            bad += 1
            print(f"{resolve(file)}: {EMPTY}")
            continue
        print(
            f"{resolve(file)}: ok ({len(sc.robots)} robots, {len(sc.obstacles)} obstacles, "
            f"{len(sc.stations)} stations, {len(sc.moving)} moving)"
        )
        for note in notes:
            print(f"{resolve(file)}: note: {note}")
    if bad:
        print(f"aisle: {bad} of {len(args.files)} scenario files have problems", file=sys.stderr)
        return EXIT_PROBLEMS
    return 0
