"""Running a sweep: its episodes on an executor (the worker pool or Ray), each row to the
journal as it ends (written here, by the driver, whichever runs the episodes), the results
files from the journal at the end (also after a Ctrl-C); ``resume`` skips what is done
already."""

from __future__ import annotations

import os
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from runner.log.errors import LogError
from runner.log.reader import open_log
from runner.stop import StopOnInterrupt
from runner.sweep.episodes import SweepEpisode, sweep_episodes
from runner.sweep.executor import Executor
from runner.sweep.journal import JOURNAL_NAME, Journal, read_rows
from runner.sweep.pool import WorkerPool
from runner.sweep.results import write_results
from runner.sweep.rows import STATUS_ERROR, STATUS_OK, Row
from runner.sweep.spec import SweepSpec
from worlds.errors import AisleError

#: The length of MCAP's magic, which opens and closes a finished file.
_MAGIC_BYTES = 8


class SweepDirError(AisleError):
    """An output folder that already holds a sweep's rows, without --resume."""


@dataclass(frozen=True)
class SweepProgress:
    """Where a running sweep is: episodes done (of this run's total), errors, time spent,
    and the row that just ended (None for the report at the start)."""

    done: int
    total: int
    errors: int
    elapsed_s: float
    row: Row | None
    #: Episodes skipped as done by an earlier run (--resume).
    skipped: int = 0
    #: Episodes at a time.
    workers: int = 1

    @property
    def remaining_s(self) -> float | None:
        """The time left at the pace so far (None before the first episode ends)."""
        if self.done == 0:
            return None
        return self.elapsed_s / self.done * (self.total - self.done)


@dataclass(frozen=True)
class SweepResult:
    """What a sweep did: its rows (one per episode, in the sweep's order), what it ran now,
    what it skipped as done, and whether a Ctrl-C stopped it."""

    rows: tuple[Row, ...]
    ran: int
    skipped: int
    interrupted: bool

    @property
    def errors(self) -> int:
        """Rows whose episode did not run to its end."""
        return sum(1 for r in self.rows if r.get("status") == STATUS_ERROR)


def default_workers() -> int:
    """The machine's cores."""
    return os.cpu_count() or 1


def _ends_as_it_starts(log: Path) -> bool:
    """True when the file ends with the magic bytes it starts with, as a finished MCAP file
    does (a file cut at a record boundary reads as whole but lacks them)."""
    try:
        with open(log, "rb") as f:
            head = f.read(_MAGIC_BYTES)
            f.seek(max(0, os.fstat(f.fileno()).st_size - _MAGIC_BYTES))
            return len(head) == _MAGIC_BYTES and f.read(_MAGIC_BYTES) == head
    except OSError:
        return False


def is_done(row: Row | None, log: Path) -> bool:
    """True when a journal row is ok and its log is complete (readable, not truncated)."""
    if row is None or row.get("status") != STATUS_OK or not _ends_as_it_starts(log):
        return False
    try:
        return not open_log(log).truncated
    except LogError:
        return False


def run_sweep(
    spec: SweepSpec,
    out_dir: Path,
    executor: Executor | None = None,
    resume: bool = False,
    progress: Callable[[SweepProgress], None] | None = None,
) -> SweepResult:
    """Run the sweep into ``out_dir``: logs/, rows.jsonl, results.csv and results.parquet;
    the episodes run on ``executor`` (default: a worker pool as large as the machine)."""
    journal_path = out_dir / JOURNAL_NAME
    previous = read_rows(journal_path)
    if previous and not resume:
        raise SweepDirError(
            f"{out_dir} already holds a sweep ({len(previous)} rows in {JOURNAL_NAME}); "
            "pass --resume to finish it, or choose another --out"
        )
    episodes = sweep_episodes(spec)
    todo = [e for e in episodes if not is_done(previous.get(e.id), e.log_path(out_dir))]
    chosen = executor if executor is not None else WorkerPool(default_workers(), out_dir)
    start = time.perf_counter()
    counts = {"done": 0, "errors": 0}
    skipped = len(episodes) - len(todo)
    out_dir.mkdir(parents=True, exist_ok=True)

    def report(row: Row | None) -> None:
        """Tell ``progress`` where the sweep is."""
        if progress is not None:
            elapsed = time.perf_counter() - start
            done, errors = counts["done"], counts["errors"]
            workers = chosen.workers
            progress(SweepProgress(done, len(todo), errors, elapsed, row, skipped, workers))

    with StopOnInterrupt() as stop, Journal(journal_path) as journal:

        def on_row(row: Row) -> None:
            """Keep the row, then report progress."""
            journal.append(row)
            counts["done"] += 1
            counts["errors"] += row.get("status") == STATUS_ERROR
            report(row)

        report(None)
        try:
            finished = chosen.run(todo, on_row, stop)
        except KeyboardInterrupt:
            finished = False
    rows = _ordered(episodes, read_rows(journal_path))
    write_results(rows, spec.grid_keys, out_dir)
    return SweepResult(tuple(rows), counts["done"], skipped, not finished)


def _ordered(episodes: list[SweepEpisode], rows: dict[str, Row]) -> list[Row]:
    """The journal's rows of this sweep's episodes, in the sweep's order."""
    return [rows[e.id] for e in episodes if e.id in rows]
