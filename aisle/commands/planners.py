"""`aisle planners`: every global and local planner the scenarios and commands accept."""

from __future__ import annotations

import argparse

from planners.local_registry import local_planner_names, local_planner_summary
from planners.registry import make_planner, planner_names


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Register `aisle planners`."""
    p = sub.add_parser("planners", help="list the global planners")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Print the registered global and local planners with one line each."""
    print("global planners (aisle plan, scenario planner.global):")
    for name in planner_names():
        print(f"  {name:20s} {make_planner(name).summary}")
    print("local planners (aisle local, scenario planner.local):")
    for name in local_planner_names():
        print(f"  {name:20s} {local_planner_summary(name)}")
    return 0
