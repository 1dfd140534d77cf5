"""Running a sweep's episodes as Ray tasks: on a local Ray started for the sweep, or on a
cluster by its address (``ray://HOST:PORT`` for Ray Client, ``auto`` or ``HOST:PORT`` on
one of its nodes).

Each task runs one episode in a scratch folder of its node and returns its row and its
log's bytes; the driver writes the log under the sweep's folder and the row to the journal,
so no node needs the sweep's disk and a row is never written twice. Ray is optional: the
module is imported only for ``--ray``, and without Ray installed that is one clear error.
"""

from __future__ import annotations

import importlib
import logging
import os
import re
import time
from collections import deque
from collections.abc import Callable, Sequence
from pathlib import Path
from types import ModuleType, TracebackType
from typing import Any

from runner.stop import StopOnInterrupt
from runner.sweep.episodes import SweepEpisode
from runner.sweep.rows import Row, error_row
from runner.sweep.worker import run_detached
from worlds.errors import AisleError

#: What `--ray` without an address means: a Ray started on this machine for the sweep.
LOCAL = "local"
#: Seconds a stopped sweep waits for its running tasks before cancelling them by force.
STOP_GRACE_S = 30.0
#: Seconds between checks of the stop flag while every task runs.
POLL_S = 0.2
#: The install line a missing Ray points to.
RAY_EXTRA = "pip install 'aisle-testbed[ray]'"
_ADDRESS = re.compile(r"^(auto|local|ray://[^\s/]+(:\d+)?|[A-Za-z0-9.\-\[\]:]+:\d+)$")


class RayUnavailableError(AisleError):
    """Ray is not installed, or the cluster cannot be reached."""


def valid_address(text: str) -> bool:
    """True for ``local``, ``auto``, ``ray://HOST[:PORT]`` or ``HOST:PORT``."""
    return _ADDRESS.match(text) is not None


def import_ray() -> ModuleType:
    """The ray module, or a RayUnavailableError that says how to install it."""
    try:
        return importlib.import_module("ray")
    except ImportError:
        raise RayUnavailableError(f"--ray needs Ray, an optional extra: {RAY_EXTRA}") from None


def _first_line(exc: BaseException) -> str:
    """An exception's message on one line."""
    text = str(exc).strip().splitlines()
    return text[0] if text else type(exc).__name__


def _failure(ray: ModuleType, exc: BaseException) -> str:
    """The error row's message for a task Ray could not finish."""
    errors = ray.exceptions
    if isinstance(exc, errors.TaskCancelledError):
        return "stopped: the task was cancelled before its episode ended"
    if isinstance(exc, errors.OutOfMemoryError):
        return "worker killed by Ray's memory monitor (out of memory)"
    if isinstance(exc, errors.WorkerCrashedError):
        return "worker crashed (killed, or died running the episode)"
    if isinstance(exc, errors.NodeDiedError):
        return "the node running the episode died"
    return f"{type(exc).__name__}: {_first_line(exc)}"


def _write_log(path: Path, data: bytes) -> None:
    """Write a log a task sent back (to a temporary name first, so it is whole or absent)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    scratch = path.with_name(path.name + ".tmp")
    scratch.write_bytes(data)
    os.replace(scratch, path)


class RayExecutor:
    """``with RayExecutor(out_dir, address, workers) as ex: run_sweep(..., ex)``: episodes
    as Ray tasks, ``workers`` in flight (default: the local machine's cores, or the
    cluster's CPUs when the sweep starts)."""

    def __init__(self, out_dir: Path, address: str = LOCAL, workers: int | None = None) -> None:
        """Nothing is started until the executor is entered."""
        self.out_dir = out_dir
        self.address = address
        self.requested = workers
        self.workers = workers or os.cpu_count() or 1
        self._ray: ModuleType | None = None
        self._owned = False
        self._task: Any = None

    def _init_options(self) -> dict[str, Any]:
        """ray.init's options: quiet (no worker output, dashboard or log setup of Ray's),
        a local Ray as large as ``workers``, or the cluster at ``address``."""
        quiet: dict[str, Any] = {
            "log_to_driver": False,
            "configure_logging": False,
            "logging_level": logging.ERROR,
        }
        if self.address == LOCAL:
            return {**quiet, "num_cpus": self.workers, "include_dashboard": False}
        return {**quiet, "address": self.address}

    def __enter__(self) -> RayExecutor:
        """Start or join Ray (one already running in this process is used as it is)."""
        ray = import_ray()
        os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")
        if not ray.is_initialized():
            # A Ctrl-C while Ray starts can be lost inside ray.init; it is kept as a flag
            # and honoured once Ray is up.
            with StopOnInterrupt() as stop:
                try:
                    ray.init(**self._init_options())
                except Exception as exc:
                    where = "start a local Ray"
                    if self.address != LOCAL:
                        where = f"reach {self.address}"
                    message = f"--ray: cannot {where}: {_first_line(exc)}"
                    raise RayUnavailableError(message) from None
            self._owned = True
            if stop.requested:
                ray.shutdown()
                self._owned = False
                raise KeyboardInterrupt
        self._ray = ray
        if self.requested is None and self.address != LOCAL:
            self.workers = max(1, int(ray.cluster_resources().get("CPU", 1)))
        self._task = ray.remote(num_cpus=1, max_retries=0)(run_detached)
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        """Shut down the Ray this executor started."""
        if self._owned and self._ray is not None:
            self._ray.shutdown()
        self._ray, self._owned = None, False

    def run(
        self, episodes: Sequence[SweepEpisode], on_row: Callable[[Row], None], stop: StopOnInterrupt
    ) -> bool:
        """Run every episode, ``workers`` tasks in flight, calling ``on_row`` as each ends;
        True when all ran, False when ``stop`` was asked for first (running tasks are
        cancelled, which interrupts their episodes; the rest are not submitted)."""
        ray = self._ray
        assert ray is not None, "enter the executor first"
        pending = deque(episodes)
        running: dict[Any, tuple[SweepEpisode, float]] = {}
        stopping_since: float | None = None
        try:
            while pending or running:
                if stop.requested and stopping_since is None:
                    stopping_since = time.monotonic()
                    pending.clear()
                    for ref in running:
                        ray.cancel(ref, force=False)
                if stopping_since is None:
                    while pending and len(running) < self.workers:
                        episode = pending.popleft()
                        running[self._task.remote(episode)] = (episode, time.perf_counter())
                elif time.monotonic() - stopping_since > STOP_GRACE_S:
                    self._abandon(running, on_row)
                    break
                ready, _ = ray.wait(list(running), num_returns=1, timeout=POLL_S)
                for ref in ready:
                    episode, started = running.pop(ref)
                    on_row(self._row(ref, episode, started))
        finally:
            for ref in running:
                ray.cancel(ref, force=True)
        return stopping_since is None

    def _row(self, ref: Any, episode: SweepEpisode, started: float) -> Row:
        """A finished task's row, its log written under the sweep's folder; an error row
        when Ray could not finish the task (its worker crashed, it was cancelled, ...)."""
        ray = self._ray
        assert ray is not None
        try:
            row, data = ray.get(ref)
        except ray.exceptions.RayError as exc:
            return error_row(episode, _failure(ray, exc), time.perf_counter() - started, None)
        if data is not None and row.get("log"):
            _write_log(self.out_dir / str(row["log"]), data)
        return row

    def _abandon(self, running: dict[Any, tuple[SweepEpisode, float]], on_row: Callable) -> None:
        """Cancel the tasks still running by force and record their episodes as errors."""
        ray = self._ray
        assert ray is not None
        for ref, (episode, started) in list(running.items()):
            ray.cancel(ref, force=True)
            message = "stopped: the task did not finish in time"
            on_row(error_row(episode, message, time.perf_counter() - started, None))
        running.clear()
