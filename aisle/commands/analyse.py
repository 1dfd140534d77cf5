"""`aisle analyse`: per-robot and fleet figures of episode logs, from the logs alone."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from analysis.logs import Problem, expand, read, unique_stems
from analysis.metrics import analyse
from analysis.report import to_csv, to_json, to_text
from worlds.errors import AisleError

EXIT_BAD_LOG = 2


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Register `aisle analyse`."""
    p = sub.add_parser(
        "analyse",
        help="figures, tables and plots of MCAP episode logs",
        description=(
            "Recompute every robot's and the fleet's figures from episode logs (poses, events "
            "and timings; no simulator or scenario file needed) and print a table per log. A "
            "folder stands for every *.mcap in it. A truncated log is analysed as far as it "
            "goes. Exit 0, or 2 when any log could not be read (the others are still reported)."
        ),
    )
    p.add_argument("logs", nargs="+", metavar="LOG", help="episode log (.mcap) or folder of logs")
    fmt = p.add_mutually_exclusive_group()
    fmt.add_argument(
        "--json",
        action="store_true",
        help="print JSON: an object for one LOG file, a list of them for several or a folder",
    )
    fmt.add_argument("--csv", action="store_true", help="print CSV: one row per robot per log")
    p.add_argument(
        "--plot",
        type=Path,
        metavar="DIR",
        help="write <log>-trajectories.png and <log>-speed-clearance.png per log into DIR",
    )
    p.set_defaults(func=run)


def _plot_dir(folder: Path) -> None:
    """Make the plot folder, or fail before reading any log."""
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise AisleError(f"--plot {folder}: cannot make the folder ({exc.strerror})") from None
    if not folder.is_dir():
        raise AisleError(f"--plot {folder}: not a folder")


def run(args: argparse.Namespace) -> int:
    """Analyse each log in turn; 2 when any could not be read, else 0."""
    if args.plot is not None:
        _plot_dir(args.plot)
    items = expand(args.logs)
    stems = iter(unique_stems([i for i in items if isinstance(i, Path)]))
    scripted = args.json or args.csv
    notes = sys.stderr if scripted else sys.stdout
    results = []
    bad = 0
    for item in items:
        stem = next(stems) if isinstance(item, Path) else ""
        episode = read(item)
        if isinstance(episode, Problem):
            bad += 1
            print(f"aisle: error: {episode.message}", file=sys.stderr)
            continue
        result = analyse(episode)
        if not scripted:
            if results:
                print()
            print(to_text(result))
        if args.plot is not None:
            from analysis.plots import plot_episode  # matplotlib only when a plot is asked for

            written = plot_episode(episode, result, args.plot, stem)
            print("plots written: " + ", ".join(str(w) for w in written), file=notes)
        results.append(result)
        del episode
    if args.json:
        single = len(args.logs) == 1 and not Path(args.logs[0]).is_dir()
        payload = to_json(results[0]) if single and results else [to_json(a) for a in results]
        if results or not single:
            json.dump(payload, sys.stdout, indent=2, allow_nan=False)
            print()
    elif args.csv:
        sys.stdout.write(to_csv(results))
    return EXIT_BAD_LOG if bad else 0
