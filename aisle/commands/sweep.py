"""`aisle sweep`: scenarios x grid x seeds on a pool of worker processes, one row each."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import TextIO

from aisle.arg_types import InRange, check_writable
from runner.sweep.engine import SweepProgress, default_workers, run_sweep
from runner.sweep.journal import JOURNAL_NAME
from runner.sweep.results import CSV_NAME, PARQUET_NAME
from runner.sweep.spec import load_spec

EXIT_FAILED = 1
EXIT_INTERRUPTED = 130
#: Most worker processes one sweep may ask for.
MAX_WORKERS = 256


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Register `aisle sweep`."""
    p = sub.add_parser(
        "sweep",
        help="run a sweep file's scenarios x grid x seeds in parallel, one results row each",
        description=(
            "Run every episode of a sweep file (scenarios x grid points x seeds), each in a "
            "worker process, each logged under DIR/logs/; rows go to DIR/rows.jsonl as "
            "episodes end, and to DIR/results.csv and DIR/results.parquet. Exit 0 when every "
            "episode ran, 1 when any is an error row, 2 for bad input, 130 when interrupted "
            "(finished rows are kept; --resume finishes the sweep). See docs/sweeps.md."
        ),
    )
    p.add_argument("spec", type=Path, help="the sweep file (YAML)")
    p.add_argument("--out", type=Path, required=True, metavar="DIR", help="the output folder")
    p.add_argument(
        "--workers",
        type=InRange(1, MAX_WORKERS, whole=True),
        default=None,
        metavar="N",
        help=f"worker processes (default: the machine's cores, {default_workers()} here)",
    )
    p.add_argument(
        "--resume",
        action="store_true",
        help="skip the episodes with an ok row and a complete log in DIR, run the rest",
    )
    p.add_argument("--quiet", action="store_true", help="no progress on stderr")
    p.set_defaults(func=run)


def _clock(seconds: float | None) -> str:
    """Seconds as h:mm:ss (or ? when unknown)."""
    if seconds is None:
        return "?"
    s = round(seconds)
    return f"{s // 3600}:{s // 60 % 60:02d}:{s % 60:02d}"


class _ProgressLine:
    """Progress on stderr: one line rewritten in place on a terminal, else a line per episode."""

    def __init__(self, stream: TextIO) -> None:
        """Write to ``stream``."""
        self.stream = stream
        self.live = stream.isatty()

    def __call__(self, p: SweepProgress) -> None:
        """Show the sweep's progress after an episode ended."""
        text = (
            f"[sweep] {p.done}/{p.total} episodes, {p.errors} errors, elapsed "
            f"{_clock(p.elapsed_s)}, left ~{_clock(p.remaining_s)}"
        )
        if self.live:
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


def run(args: argparse.Namespace) -> int:
    """Run the sweep; 0 when every episode ran, 1 with any error row, 130 when interrupted."""
    spec = load_spec(args.spec)
    check_writable(args.out / JOURNAL_NAME, "--out")
    line = None if args.quiet else _ProgressLine(sys.stderr)
    result = run_sweep(spec, args.out, args.workers, args.resume, line)
    if line is not None:
        line.end()
    total = len(result.rows)
    print(
        f"{spec.name}: {total} rows ({result.ran} run now, {result.skipped} done before), "
        f"{result.errors} errors" + (", interrupted" if result.interrupted else "")
    )
    print(f"results: {args.out / CSV_NAME}, {args.out / PARQUET_NAME}; logs: {args.out / 'logs'}")
    if result.interrupted:
        return EXIT_INTERRUPTED
    return EXIT_FAILED if result.errors else 0
