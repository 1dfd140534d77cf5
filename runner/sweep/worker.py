"""A worker process: it takes jobs (episodes, unless told otherwise) from its pipe, runs
each, and sends back its result.

Workers leave the terminal's process group, so a Ctrl-C reaches the sweep alone and the
sweep passes one SIGINT to each busy worker (whose episode then finishes its log); on Linux
they also die with the sweep, so a killed sweep leaves no episode writing on.
"""

from __future__ import annotations

import contextlib
import ctypes
import json
import os
import signal
import sys
import tempfile
import time
from collections.abc import Callable
from multiprocessing.connection import Connection
from pathlib import Path
from typing import Any

from runner.episode import EpisodeOptions, run_episode
from runner.scenarios import load
from runner.sweep.episodes import SweepEpisode
from runner.sweep.rows import Row, error_row, ok_row
from worlds.errors import AisleError
from worlds.overrides import logged_text

#: prctl's option that sends the child a signal when its parent dies (Linux).
_PR_SET_PDEATHSIG = 1


def run_one(episode: SweepEpisode, out_dir: Path) -> Row:
    """Run one episode and return its row; a scenario that fails validation, or any error
    the episode raises, is an error row with the message."""
    start = time.perf_counter()
    log = episode.log_path(out_dir)
    try:
        world = load(episode.scenario_file, dict(episode.overrides))
        log.parent.mkdir(parents=True, exist_ok=True)
        options = EpisodeOptions(
            seed=episode.seed,
            max_time=episode.settings.max_time,
            backend=episode.settings.backend,
            log_detail=episode.settings.log,
        )
        sets = [f"{key}={_yaml(value)}" for key, value in episode.overrides]
        text = logged_text(episode.scenario_file.read_text(encoding="utf-8"), sets)
        result = run_episode(world, options, log, text)
    except AisleError as exc:
        return error_row(episode, " / ".join(str(exc).splitlines()), _since(start), None)
    except Exception as exc:
        return error_row(episode, f"{type(exc).__name__}: {exc}", _since(start), None)
    return ok_row(episode, result, _since(start), log.relative_to(out_dir))


def run_detached(episode: SweepEpisode) -> tuple[Row, bytes | None]:
    """Run one episode in a scratch folder and return its row and its log's bytes, for a
    worker that may not share a disk with the sweep (a Ray node): the driver writes both."""
    with tempfile.TemporaryDirectory(prefix="aisle-sweep-") as scratch:
        row = run_one(episode, Path(scratch))
        log = Path(scratch) / str(row["log"]) if row.get("log") else None
        data = log.read_bytes() if log is not None and log.is_file() else None
    return row, data


def _since(start: float) -> float:
    """Wall seconds since ``start``."""
    return time.perf_counter() - start


def _yaml(value: object) -> str:
    """A grid value as ``--set`` would be given it (JSON is YAML)."""
    return json.dumps(value)


def _detach() -> None:
    """Leave the terminal's process group and ask to die with the parent (Linux only)."""
    os.setpgrp()
    if sys.platform.startswith("linux"):
        with contextlib.suppress(OSError, AttributeError):
            ctypes.CDLL(None, use_errno=True).prctl(_PR_SET_PDEATHSIG, signal.SIGKILL)


def worker_main(conn: Connection, out_dir: Path, run: Callable[[Any, Path], Any] = run_one) -> None:
    """Serve jobs from ``conn`` with ``run`` until it closes or sends None."""
    _detach()
    while True:
        try:
            episode = conn.recv()
        except (EOFError, OSError, KeyboardInterrupt):
            return
        if episode is None:
            return
        try:
            conn.send(run(episode, out_dir))
        except (BrokenPipeError, OSError, KeyboardInterrupt):
            return
