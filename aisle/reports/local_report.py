"""What `aisle local` reports per local planner: its figures over all its runs, as a table."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from analysis.text_table import render_table
from runner.local_run import LocalRun


@dataclass(frozen=True)
class Summary:
    """One planner's figures over its runs; lengths, turns and times over arrived runs."""

    planner: str
    runs: int
    arrivals: int
    collisions: int
    length_m: float | None
    turns: float | None
    sim_time_s: float | None
    steps: float
    annealing_iterations: float | None
    wall_ms: float

    @property
    def arrival_rate(self) -> float:
        """Share of runs that reached the goal without a collision."""
        return self.arrivals / self.runs if self.runs else 0.0

    def as_json(self) -> dict[str, Any]:
        """The documented JSON keys."""
        return {
            "planner": self.planner,
            "runs": self.runs,
            "arrival_rate": self.arrival_rate,
            "collisions": self.collisions,
            "length_m": self.length_m,
            "turns": self.turns,
            "sim_time_s": self.sim_time_s,
            "steps": self.steps,
            "annealing_iterations": self.annealing_iterations,
            "wall_ms": self.wall_ms,
        }


def summarise(planner: str, runs: Sequence[LocalRun]) -> Summary:
    """Aggregate runs of one planner."""
    arrived = [r for r in runs if r.arrived]

    def mean(values: list[float]) -> float | None:
        """The mean, or None when no run counts."""
        return float(np.mean(values)) if values else None

    escapes = [r.annealing_iterations / r.escapes for r in runs if r.escapes]
    return Summary(
        planner=planner,
        runs=len(runs),
        arrivals=len(arrived),
        collisions=sum(r.outcome == "collided" for r in runs),
        length_m=mean([r.length_m for r in arrived]),
        turns=mean([float(r.turns) for r in arrived]),
        sim_time_s=mean([r.sim_time_s for r in arrived]),
        steps=float(np.mean([r.steps for r in runs])),
        annealing_iterations=mean(escapes),
        wall_ms=float(np.mean([r.wall_s for r in runs])) * 1e3,
    )


def _fmt(value: float | None, spec: str) -> str:
    """A figure, or '-' for a planner none of whose runs it covers."""
    return "-" if value is None else format(value, spec)


def table(rows: Sequence[Summary]) -> str:
    """Aligned text table of the summaries."""
    head = ["planner", "runs", "arrival", "collisions", "length (m)", "turns", "time (s)",
            "steps", "SA iters/escape", "wall (ms)"]  # fmt: skip
    body = [
        [
            s.planner,
            str(s.runs),
            f"{100 * s.arrival_rate:.1f} %",
            str(s.collisions),
            _fmt(s.length_m, ".2f"),
            _fmt(s.turns, ".1f"),
            _fmt(s.sim_time_s, ".1f"),
            f"{s.steps:.0f}",
            _fmt(s.annealing_iterations, ".1f"),
            f"{s.wall_ms:.2f}",
        ]
        for s in rows
    ]
    return render_table(head, body)
