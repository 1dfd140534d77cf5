"""`aisle analyse`: per-robot and fleet figures of episode logs, from the logs alone."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from analysis.episode import Episode
from analysis.logs import Problem, expand, read, unique_stems
from analysis.metrics import Analysis, analyse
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
    p.add_argument("logs", nargs="*", metavar="LOG", help="episode log (.mcap) or folder of logs")
    fmt = p.add_mutually_exclusive_group()
    fmt.add_argument(
        "--json",
        action="store_true",
        help="print JSON: an object for one LOG file, a list of them for several or a folder",
    )
    fmt.add_argument("--csv", action="store_true", help="print CSV: one row per robot per log")
    p.add_argument(
        "--plot",
        nargs="?",
        const=NEXT_TO_LOG,
        type=Path,
        metavar="DIR",
        help="write PNGs per log (<log>-trajectories, -speed-clearance, -waits and, with "
        "orders, -throughput) into DIR, or next to each log without DIR",
    )
    p.add_argument("--out", type=Path, metavar="DIR", help="where --plot writes (implies --plot)")
    who = p.add_mutually_exclusive_group()
    who.add_argument(
        "--per-robot", action="store_true", help="plots: one speed and clearance line per robot"
    )
    who.add_argument(
        "--robots",
        type=robot_list,
        metavar="IDS",
        help="plots: one line each for these robots, e.g. r01,r07 (the others in grey)",
    )
    p.set_defaults(func=run)


#: The value of a bare --plot (not a string, so argparse keeps it): PNGs next to each log.
NEXT_TO_LOG = True


def robot_list(text: str) -> list[str]:
    """``ID,ID,...``: robot ids, none empty."""
    ids = [part.strip() for part in text.split(",")]
    if not ids or any(not i for i in ids):
        raise argparse.ArgumentTypeError(f"expected robot ids separated by commas, got {text!r}")
    return ids


def _plot_dir(folder: Path, flag: str) -> None:
    """Make the plot folder, or fail before reading any log."""
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise AisleError(f"{flag} {folder}: cannot make the folder ({exc.strerror})") from None
    if not folder.is_dir():
        raise AisleError(f"{flag} {folder}: not a folder")


def _plot_folder(args: argparse.Namespace) -> tuple[bool, Path | None]:
    """Whether to plot, and where: --out or the --plot folder, None for next to each log. A
    log file given right after a bare --plot is a log, not the folder."""
    plot: Path | bool | None = args.plot
    if isinstance(plot, Path) and (plot.suffix == ".mcap" or plot.is_file()):
        args.logs.insert(0, str(plot))
        plot = NEXT_TO_LOG
    if args.out is not None:
        if isinstance(plot, Path) and plot != args.out:
            raise AisleError(f"--out {args.out}: --plot already names the folder {plot}")
        plot = args.out
    if (args.per_robot or args.robots) and plot is None:
        flag = "--per-robot" if args.per_robot else "--robots"
        raise AisleError(f"{flag}: only with --plot (it chooses the plots' robot lines)")
    if isinstance(plot, Path):
        _plot_dir(plot, "--out" if args.out is not None else "--plot")
        return True, plot
    return plot is not None, None


def _plots(
    args: argparse.Namespace, folder: Path | None, episode: Episode, result: Analysis, stem: str
) -> list[Path]:
    """Every plot of one log, in ``folder`` or (None) next to the log."""
    from analysis.plots import plot_episode  # matplotlib only when a plot is asked for

    where = episode.path.parent if folder is None else folder
    robots = list(episode.robots) if args.per_robot else args.robots
    return list(plot_episode(episode, result, where, stem, robots))


def run(args: argparse.Namespace) -> int:
    """Analyse each log in turn; 2 when any could not be read, else 0."""
    plotting, folder = _plot_folder(args)
    if not args.logs:
        raise AisleError("aisle analyse: the following arguments are required: LOG")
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
        if plotting:
            try:
                written = _plots(args, folder, episode, result, stem)
            except AisleError as err:
                bad += 1
                print(f"aisle: error: {err}", file=sys.stderr)
            else:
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
