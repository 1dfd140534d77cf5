"""`aisle compare`: logs of one scenario side by side, and which did better at what."""

from __future__ import annotations

import argparse
import json
import sys

from analysis.compare import Entry, compare, labels, to_json, to_text
from analysis.logs import Problem, expand, read
from analysis.metrics import analyse

EXIT_BAD_LOG = 2


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Register `aisle compare`."""
    p = sub.add_parser(
        "compare",
        help="compare MCAP logs of one scenario (planners, seeds) side by side",
        description=(
            "Put episode logs of the same scenario side by side, labelled A, B, ... in the "
            "order given (a folder stands for every *.mcap in it): every robot's and the "
            "fleet's figures, the best log per figure, and sentences naming who turned less, "
            "arrived sooner or collided less. Logs of other scenarios are refused. Exit 0, or "
            "2 when a log could not be read (the others are still compared) or they differ in "
            "scenario."
        ),
    )
    p.add_argument("logs", nargs="+", metavar="LOG", help="episode log (.mcap) or folder of logs")
    p.add_argument("--json", action="store_true", help="print the comparison as JSON")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Compare the readable logs; 2 when any could not be read."""
    items = expand(args.logs)
    names = iter(labels(len(items)))
    entries = []
    bad = 0
    for item in items:
        episode = read(item)
        if isinstance(episode, Problem):
            bad += 1
            print(f"aisle: error: {episode.message}", file=sys.stderr)
            continue
        entries.append(Entry(next(names), analyse(episode), episode.scenario_text))
        del episode
    comparison = compare(entries)
    if args.json:
        json.dump(to_json(comparison), sys.stdout, indent=2, allow_nan=False)
        print()
    else:
        print(to_text(comparison))
    return EXIT_BAD_LOG if bad else 0
