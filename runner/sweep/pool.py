"""A pool of worker processes, one job at a time each: a worker that dies is one error
result and a fresh worker, never the end of the pool (as it is for ProcessPoolExecutor).

A job is a sweep episode by default; any other picklable job runs the same way given a
:class:`JobKind`, a module-level function that runs it and one that says it failed."""

from __future__ import annotations

import contextlib
import multiprocessing
import os
import signal
import time
from collections import deque
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from multiprocessing.connection import Connection, wait
from multiprocessing.process import BaseProcess
from pathlib import Path
from typing import Any, Generic, TypeVar

from runner.stop import StopOnInterrupt
from runner.sweep.episodes import SweepEpisode
from runner.sweep.rows import Row, error_row
from runner.sweep.worker import run_one, worker_main

#: Seconds a stopped sweep waits for its busy workers to finish their logs before killing them.
STOP_GRACE_S = 30.0
#: Seconds between checks of the stop flag while every worker is busy.
POLL_S = 0.2

J = TypeVar("J")
R = TypeVar("R")


@dataclass(frozen=True)
class JobKind(Generic[J, R]):
    """How a pool runs one kind of job: ``run(job, out_dir)`` in a worker (a module-level
    function, so a spawned process can import it) and ``failed(job, message, wall_s)`` for
    the result of a job whose worker died or was stopped."""

    run: Callable[[J, Path], R]
    failed: Callable[[J, str, float], R]


def _episode_failed(episode: SweepEpisode, message: str, wall_s: float) -> Row:
    """The error row of an episode whose worker died."""
    return error_row(episode, message, wall_s, None)


#: Sweep episodes, each into one row: what `aisle sweep` and `aisle smoke` run.
EPISODES: JobKind[SweepEpisode, Row] = JobKind(run_one, _episode_failed)


@dataclass
class _Slot:
    """One worker process, its end of the pipe, and the job it runs (None: idle)."""

    process: BaseProcess
    conn: Connection
    episode: Any = None
    started: float = 0.0


def _death(process: BaseProcess) -> str:
    """How a worker ended, for its job's failure."""
    process.join(timeout=5)
    code = process.exitcode
    if code is not None and code < 0:
        return f"worker killed by signal {signal.Signals(-code).name}"
    return f"worker exited with code {code}"


class WorkerPool(Generic[J, R]):
    """``workers`` spawned processes that run jobs (episodes by default) and hand back
    their results."""

    def __init__(
        self,
        workers: int,
        out_dir: Path,
        kind: JobKind[J, R] = EPISODES,  # type: ignore[assignment]
    ) -> None:
        """No process is started until a job needs one."""
        self.workers = max(1, workers)
        self.out_dir = out_dir
        self.kind = kind
        self._context = multiprocessing.get_context("spawn")
        self._slots: list[_Slot] = []

    def _start(self) -> _Slot:
        """A fresh worker process."""
        parent, child = self._context.Pipe()
        process = self._context.Process(
            target=worker_main,
            args=(child, self.out_dir, self.kind.run),
            name="aisle-sweep-worker",
            daemon=True,
        )
        process.start()
        child.close()
        return _Slot(process, parent)

    def run(
        self, episodes: Sequence[J], on_row: Callable[[R], None], stop: StopOnInterrupt
    ) -> bool:
        """Run every job, calling ``on_row`` as each finishes; True when all ran, False
        when ``stop`` was asked for first (the busy workers get SIGINT and finish their logs,
        the rest are not started)."""
        pending = deque(episodes)
        stopping_since: float | None = None
        try:
            while pending or self._busy():
                if stop.requested and stopping_since is None:
                    stopping_since = time.monotonic()
                    pending.clear()
                    self._interrupt_busy()
                if stopping_since is None:
                    self._fill(pending)
                elif time.monotonic() - stopping_since > STOP_GRACE_S:
                    self._kill_busy(on_row, "stopped: the worker did not finish in time")
                    break
                self._collect(on_row)
        finally:
            self.close()
        return stopping_since is None

    def _busy(self) -> list[_Slot]:
        """The slots running an episode."""
        return [s for s in self._slots if s.episode is not None]

    def _fill(self, pending: deque[J]) -> None:
        """Give every idle worker (and new ones, up to the pool's size) a job."""
        while pending and len(self._slots) < self.workers:
            self._slots.append(self._start())
        for slot in self._slots:
            if pending and slot.episode is None:
                slot.episode = pending.popleft()
                slot.started = time.perf_counter()
                with contextlib.suppress(OSError):
                    slot.conn.send(slot.episode)

    def _collect(self, on_row: Callable[[R], None]) -> None:
        """Wait a little for results and deaths; hand each on, replace each dead worker."""
        busy = self._busy()
        if not busy:
            return
        wait([s.conn for s in busy] + [s.process.sentinel for s in busy], timeout=POLL_S)
        for slot in busy:
            row = self._row(slot)
            if row is None and slot.process.is_alive():
                continue
            episode = slot.episode
            assert episode is not None
            slot.episode = None
            if row is None:
                wall = time.perf_counter() - slot.started
                row = self.kind.failed(episode, _death(slot.process), wall)
                self._replace(slot)
            on_row(row)

    def _row(self, slot: _Slot) -> R | None:
        """The result the slot's worker sent, if it sent one."""
        try:
            if slot.conn.poll():
                row: R = slot.conn.recv()
                return row
        except (EOFError, OSError):
            return None
        return None

    def _replace(self, slot: _Slot) -> None:
        """Drop a dead worker's slot; the next fill starts a fresh one."""
        slot.conn.close()
        self._slots.remove(slot)

    def _interrupt_busy(self) -> None:
        """SIGINT to each busy worker: its episode stops at a tick's end and finishes its log."""
        for slot in self._busy():
            if slot.process.pid is not None and slot.process.is_alive():
                with contextlib.suppress(ProcessLookupError):
                    os.kill(slot.process.pid, signal.SIGINT)

    def _kill_busy(self, on_row: Callable[[R], None], message: str) -> None:
        """Kill each busy worker and record its job as failed."""
        for slot in self._busy():
            slot.process.kill()
            episode = slot.episode
            assert episode is not None
            slot.episode = None
            on_row(self.kind.failed(episode, message, time.perf_counter() - slot.started))

    def close(self) -> None:
        """Ask idle workers to leave, kill any still busy, and reap them all."""
        for slot in self._slots:
            try:
                if slot.episode is None:
                    slot.conn.send(None)
                else:
                    slot.process.kill()
            except OSError:
                pass
        for slot in self._slots:
            slot.process.join(timeout=5)
            if slot.process.is_alive():
                slot.process.kill()
                slot.process.join(timeout=5)
            slot.conn.close()
        self._slots = []
