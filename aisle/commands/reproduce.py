"""`aisle reproduce [--out DIR] [--quick]`: the seed paper's experiments rebuilt as a report,
DIR/report.md with figures, each table with the paper's figures beside Aisle's."""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Callable
from pathlib import Path

from aisle.arg_types import add_workers_flag, writing
from aisle.reports.reproduce_claims import claims
from aisle.reports.reproduce_report import ARRIVAL_FIGURE, EXP1_FIGURE, EXP1_MAP, markdown
from aisle.reports.reproduce_summary import summaries
from runner.reproduce.experiments import FULL, QUICK, Reproduction, reproduce
from runner.sweep.engine import default_workers
from worlds.errors import AisleError
from worlds.layouts import paper_exp1_grid
from worlds.mapfiles import to_movingai_text

#: Where the report goes without --out (logs/ is the project's git-ignored output folder).
DEFAULT_OUT = Path("logs/reproduce")
REPORT = "report.md"


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Register `aisle reproduce`."""
    p = sub.add_parser(
        "reproduce",
        help="rerun the seed paper's experiments and write a report beside its figures",
        description="Rerun the seed paper's experiments (Table I on the stand-in map, turn "
        "totals over random maps, planning times, local planners on the Table II maps and the "
        "traps) and write DIR/report.md with figures, each claim marked reproduced, not "
        "reproduced or not testable. The local runs go to a pool of worker processes.",
    )
    p.add_argument(
        "--out", type=Path, default=DEFAULT_OUT, metavar="DIR",
        help=f"report folder (default {DEFAULT_OUT})",
    )  # fmt: skip
    p.add_argument(
        "--quick", action="store_true",
        help=f"small sizes ({QUICK.pairs} pairs per map, against {FULL.pairs}): about a "
        "minute here, where the full run takes about 20",
    )  # fmt: skip
    add_workers_flag(p, default_workers(), "; 1 runs the local runs in this process")
    p.set_defaults(func=run)


def check_out_dir(out: Path) -> None:
    """Fail before any work when ``out`` cannot be the report's folder."""
    if out.exists() and not out.is_dir():
        raise AisleError(f"--out {out}: exists and is not a folder")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise AisleError(f"--out {out}: cannot create the folder ({exc.strerror})") from None


def progress(started: float) -> Callable[[int, int], None]:
    """A progress line on stderr about every 2 % of the local runs, with the time left."""

    def show(done: int, total: int) -> None:
        """Print where the runs are."""
        step = max(1, total // 50)
        if done % step and done != total:
            return
        elapsed = time.perf_counter() - started
        left = elapsed / done * (total - done)
        print(f"[reproduce] local runs {done}/{total}, {elapsed:.0f} s, about {left:.0f} s "
              "left", file=sys.stderr, flush=True)  # fmt: skip

    return show


def write_report(repro: Reproduction, out: Path, how: str) -> Path:
    """DIR/report.md, the stand-in map for `aisle plan` and the figures; the report's path."""
    from aisle.reports.reproduce_plot import plot_arrival, plot_exp1  # matplotlib here only

    s = summaries(repro)
    with writing(out, "--out"):
        (out / EXP1_MAP).write_text(to_movingai_text(paper_exp1_grid()), encoding="utf-8")
        plot_exp1(repro, out / EXP1_FIGURE)
        plot_arrival(repro, s, out / ARRIVAL_FIGURE)
        report = out / REPORT
        report.write_text(markdown(repro, s, claims(repro, s), how) + "\n", encoding="utf-8")
    return report


def run(args: argparse.Namespace) -> int:
    """Run the experiments and write the report; 0 when every run ran, 1 otherwise."""
    check_out_dir(args.out)
    sizes = QUICK if args.quick else FULL
    workers = int(args.workers or default_workers())
    started = time.perf_counter()
    repro = reproduce(sizes, workers, on_done=progress(started))
    wall = time.perf_counter() - started
    how = (
        f"Written by `aisle reproduce{' --quick' if args.quick else ''}` in {wall:.0f} s on "
        f"{workers} worker process{'es' if workers > 1 else ''}."
    )
    report = write_report(repro, args.out, how)
    print(f"report written to {report} ({wall:.0f} s)")
    for error in repro.errors:
        print(f"aisle: run failed: {error}", file=sys.stderr)
    return 1 if repro.errors else 0
