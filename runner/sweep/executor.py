"""What runs a sweep's episodes: the worker pool or Ray, behind one small interface, so the
engine (journal, resume, results) is the same whichever runs them."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Protocol

from runner.stop import StopOnInterrupt
from runner.sweep.episodes import SweepEpisode
from runner.sweep.rows import Row


class Executor(Protocol):
    """Runs episodes and hands each row to the driver as it ends; the driver keeps it."""

    #: Episodes at a time, for the progress line.
    workers: int

    def run(
        self, episodes: Sequence[SweepEpisode], on_row: Callable[[Row], None], stop: StopOnInterrupt
    ) -> bool:
        """Run every episode, ``on_row`` once per finished one (its log already in the
        sweep's folder); True when all ran, False when ``stop`` was asked for first."""
        ...
