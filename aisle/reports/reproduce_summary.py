"""The reproduction's local runs summarised as `aisle local` summarises them."""

from __future__ import annotations

from dataclasses import dataclass

from aisle.reports.local_report import Summary, summarise
from runner.local_run import LocalRun
from runner.reproduce.experiments import GLOBAL_PATH, TABLE2_MAPS, TRAP_MAPS, Reproduction


@dataclass(frozen=True)
class Summaries:
    """``local[(scenario, global planner)][planner]`` and ``traps[scenario][planner]``."""

    local: dict[tuple[str, str | None], dict[str, Summary]]
    traps: dict[str, dict[str, Summary]]

    def alone(self, scenario: str, planner: str) -> Summary | None:
        """A planner's summary on a Table II map without a global path, if it ran."""
        return self.local[(scenario, None)].get(planner)

    def following(self, scenario: str, planner: str) -> Summary | None:
        """A planner's summary on a Table II map following the global path, if it ran."""
        return self.local[(scenario, GLOBAL_PATH)].get(planner)

    def trap(self, scenario: str, planner: str) -> Summary | None:
        """A planner's summary over a trap's seeds, if it ran."""
        return self.traps[scenario].get(planner)

    def mean_over_maps(self, planner: str, field: str) -> float | None:
        """A figure of the planner alone, averaged over the Table II maps where it is defined."""
        values = [getattr(s, field) for m in TABLE2_MAPS if (s := self.alone(m, planner))]
        values = [v for v in values if v is not None]
        return sum(values) / len(values) if values else None


def _summarise(by_planner: dict[str, list[LocalRun]]) -> dict[str, Summary]:
    """Each planner's runs through :func:`summarise`; a planner with no runs is left out."""
    return {name: summarise(name, runs) for name, runs in by_planner.items() if runs}


def summaries(repro: Reproduction) -> Summaries:
    """Every group of runs of the reproduction, summarised."""
    local = {key: _summarise(by_planner) for key, by_planner in repro.local.items()}
    return Summaries(local, {s: _summarise(repro.traps[s]) for s in TRAP_MAPS})
