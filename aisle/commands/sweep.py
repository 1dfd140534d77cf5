"""`aisle sweep`: scenarios x grid x seeds on a pool of worker processes or on Ray, one row
each, and a report of the results (also rebuilt from a sweep's folder alone)."""

from __future__ import annotations

import argparse
import contextlib
import sys
from pathlib import Path
from typing import TextIO

from aisle.arg_types import add_workers_flag, check_writable
from analysis.sweep_report import write_report
from runner.sweep.engine import SweepProgress, SweepResult, default_workers, run_sweep
from runner.sweep.executor import Executor
from runner.sweep.journal import JOURNAL_NAME
from runner.sweep.pool import WorkerPool
from runner.sweep.ray_backend import LOCAL, RayExecutor, valid_address
from runner.sweep.results import CSV_NAME, PARQUET_NAME
from runner.sweep.spec import SweepSpec, load_spec
from worlds.errors import AisleError

EXIT_FAILED = 1
EXIT_INTERRUPTED = 130


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Register `aisle sweep`."""
    p = sub.add_parser(
        "sweep",
        help="run a sweep file's scenarios x grid x seeds in parallel, one results row each",
        description=(
            "Run every episode of a sweep file (scenarios x grid points x seeds), each in a "
            "worker process (or a Ray task with --ray), each logged under DIR/logs/; rows go "
            "to DIR/rows.jsonl as episodes end, then to DIR/results.csv, DIR/results.parquet "
            "and DIR/report.md (means and 95 %% intervals per grid point, plots in "
            "DIR/plots/). `aisle sweep --report DIR` rebuilds the report from DIR's results "
            "alone. Exit 0 when every episode ran, 1 when any is an error row, 2 for bad "
            "input, 130 when interrupted (finished rows are kept; --resume finishes the "
            "sweep). See docs/sweeps.md."
        ),
    )
    p.add_argument("spec", type=Path, nargs="?", help="the sweep file (YAML)")
    p.add_argument("--out", type=Path, metavar="DIR", help="the output folder")
    add_workers_flag(p, default_workers())
    p.add_argument(
        "--resume",
        action="store_true",
        help="skip the episodes with an ok row and a complete log in DIR, run the rest",
    )
    p.add_argument(
        "--ray",
        nargs="?",
        const=LOCAL,
        default=None,
        type=_ray_address,
        metavar="ADDRESS",
        help="run the episodes as Ray tasks: on a local Ray (no ADDRESS), or on the cluster "
        "at ADDRESS (ray://HOST:PORT, HOST:PORT or auto); needs the ray extra",
    )
    p.add_argument(
        "--report",
        type=Path,
        metavar="DIR",
        help="rebuild DIR/report.md and DIR/plots/ from a sweep's results, running nothing",
    )
    p.add_argument("--quiet", action="store_true", help="no progress on stderr")
    p.set_defaults(func=run)


def _ray_address(text: str) -> str:
    """A --ray address, refused with the forms it takes (a sweep file given after a bare
    --ray is caught here)."""
    if not valid_address(text):
        raise argparse.ArgumentTypeError(
            f"expected ray://HOST:PORT, HOST:PORT or auto, got {text!r} (put the sweep file "
            "before --ray)"
        )
    return text


def _clock(seconds: float | None) -> str:
    """Seconds as h:mm:ss (or ? when unknown)."""
    if seconds is None:
        return "?"
    s = round(seconds)
    return f"{s // 3600}:{s // 60 % 60:02d}:{s % 60:02d}"


def _bar(done: int, total: int, width: int = 20) -> str:
    """``[#####...............]``: the share of episodes done."""
    filled = width * done // total if total else width
    return "[" + "#" * filled + "." * (width - filled) + "]"


class _ProgressLine:
    """Progress on stderr: one line rewritten in place on a terminal, else a line per episode."""

    def __init__(self, stream: TextIO) -> None:
        """Write to ``stream``."""
        self.stream = stream
        self.live = stream.isatty()

    def __call__(self, p: SweepProgress) -> None:
        """Show the sweep's progress at its start and after each episode."""
        text = (
            f"[sweep] {_bar(p.done, p.total)} {p.done}/{p.total} episodes, {p.errors} errors, "
            f"elapsed {_clock(p.elapsed_s)}, left ~{_clock(p.remaining_s)}"
        )
        if p.row is None:
            before = f", {p.skipped} done before" if p.skipped else ""
            self.stream.write(f"[sweep] {p.total} episodes to run, {p.workers} at a time{before}\n")
        elif self.live:
            self.stream.write("\r" + text + "\033[K")
        else:
            status = p.row.get("status")
            error = f": {p.row.get('error')}" if status != "ok" else ""
            self.stream.write(f"{text}  ({p.row.get('id')} {status}{error})\n")
        self.stream.flush()

    def end(self) -> None:
        """End the live line."""
        if self.live:
            self.stream.write("\n")
            self.stream.flush()


def _executor(args: argparse.Namespace) -> contextlib.AbstractContextManager[Executor]:
    """The worker pool, or Ray when --ray asks for it."""
    if args.ray is None:
        return contextlib.nullcontext(WorkerPool(args.workers or default_workers(), args.out))
    return RayExecutor(args.out, args.ray, args.workers)


def _rebuild(args: argparse.Namespace) -> int:
    """`--report DIR`: the report from the folder's results, nothing run."""
    options = (
        ("SPEC", args.spec),
        ("--out", args.out),
        ("--ray", args.ray),
        ("--resume", args.resume),
        ("--workers", args.workers),
    )
    given = [name for name, value in options if value]
    if given:
        raise AisleError(f"aisle sweep: --report DIR takes no {', '.join(given)}")
    files = write_report(args.report)
    print(f"report: {files.report}; plots: {len(files.plots)} in {files.report.parent / 'plots'}")
    return 0


def run(args: argparse.Namespace) -> int:
    """Run the sweep (or rebuild a report); 0 when every episode ran, 1 with any error row,
    130 when interrupted."""
    if args.report is not None:
        return _rebuild(args)
    if args.spec is None or args.out is None:
        missing = [n for n, v in (("SPEC", args.spec), ("--out DIR", args.out)) if v is None]
        raise AisleError(f"aisle sweep: {' and '.join(missing)} needed (or --report DIR)")
    spec = load_spec(args.spec)
    check_writable(args.out / JOURNAL_NAME, "--out")
    line = None if args.quiet else _ProgressLine(sys.stderr)
    with _executor(args) as executor:
        result = run_sweep(spec, args.out, executor, args.resume, line)
    if line is not None:
        line.end()
    return _finish(spec, args.out, result)


def _finish(spec: SweepSpec, out: Path, result: SweepResult) -> int:
    """Write the report, print the summary; the exit status."""
    files = write_report(out)
    total = len(result.rows)
    print(
        f"{spec.name}: {total} rows ({result.ran} run now, {result.skipped} done before), "
        f"{result.errors} errors" + (", interrupted" if result.interrupted else "")
    )
    print(f"results: {out / CSV_NAME}, {out / PARQUET_NAME}; logs: {out / 'logs'}")
    print(f"report: {files.report}")
    if result.interrupted:
        return EXIT_INTERRUPTED
    return EXIT_FAILED if result.errors else 0
