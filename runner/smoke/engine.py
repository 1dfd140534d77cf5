"""Running a smoke run's cases on the sweep's worker pool and judging each row as it ends."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from runner.smoke.criteria import Check
from runner.smoke.plan import SmokeCase
from runner.smoke.verdict import Status, Verdict, judge
from runner.stop import StopOnInterrupt
from runner.sweep.pool import WorkerPool
from runner.sweep.rows import Row


@dataclass(frozen=True)
class SmokeResult:
    """The verdicts of the cases that ran, in the cases' order, and whether Ctrl-C stopped
    the run first."""

    verdicts: tuple[Verdict, ...]
    interrupted: bool

    @property
    def passed(self) -> bool:
        """True when every case ran and passed."""
        return not self.interrupted and all(v.status is Status.PASS for v in self.verdicts)


def run_smoke(
    cases: list[SmokeCase],
    out_dir: Path,
    workers: int,
    criteria: dict[str, tuple[Check, ...]],
    on_verdict: Callable[[Verdict], None] | None = None,
) -> SmokeResult:
    """Run every case into ``out_dir`` (logs/<name>.mcap), ``workers`` at a time."""
    by_id = {c.episode.id: c for c in cases}
    verdicts: dict[str, Verdict] = {}

    def on_row(row: Row) -> None:
        """Judge the row and report its verdict."""
        case = by_id[row["id"]]
        verdict = judge(case, row, criteria.get(case.name, ()))
        verdicts[case.name] = verdict
        if on_verdict is not None:
            on_verdict(verdict)

    out_dir.mkdir(parents=True, exist_ok=True)
    with StopOnInterrupt() as stop:
        try:
            finished = WorkerPool(workers, out_dir).run([c.episode for c in cases], on_row, stop)
        except KeyboardInterrupt:
            finished = False
    ordered = tuple(verdicts[c.name] for c in cases if c.name in verdicts)
    return SmokeResult(ordered, not finished)
