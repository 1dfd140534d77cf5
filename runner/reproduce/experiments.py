"""All of the paper's experiments at one size: quick for a check, full for the report."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

from planners.local_registry import local_planner_names
from runner.local_run import LocalRun
from runner.reproduce.global_runs import (
    IMPROVED,
    ORIGINAL,
    TURN_PLANNERS,
    Exp1Pair,
    PlanTimes,
    TurnTotals,
    exp1_pairs,
    plan_times,
    turn_totals,
)
from runner.reproduce.local_jobs import LocalJob, LocalJobResult, local_jobs, run_local_jobs
from runner.reproduce.paper import TABLE1_RUNS

#: The three Table II maps, as shipped scenarios.
TABLE2_MAPS: tuple[str, ...] = ("paper_minor", "paper_moderate", "paper_multiple")
#: The two local-minimum traps.
TRAP_MAPS: tuple[str, ...] = ("trap_single", "trap_multi")
#: The global path the local planners follow in the "with a global path" runs.
GLOBAL_PATH = IMPROVED
#: The seed of the random start/goal pairs on the Table II maps.
PAIR_SEED = 0


@dataclass(frozen=True)
class Sizes:
    """How much to run: random pairs per Table II map, random stand-ins for the turn totals,
    seeds per trap."""

    pairs: int
    random_maps: int
    trap_seeds: int


QUICK = Sizes(pairs=10, random_maps=400, trap_seeds=5)
FULL = Sizes(pairs=200, random_maps=4000, trap_seeds=20)


@dataclass(frozen=True)
class Reproduction:
    """Every experiment's raw results; ``local[(scenario, global planner)][planner]`` and
    ``traps[scenario][planner]`` are runs in trial order."""

    sizes: Sizes
    planners: tuple[str, ...]
    exp1: list[Exp1Pair]
    turns: TurnTotals
    times: list[PlanTimes]
    local: dict[tuple[str, str | None], dict[str, list[LocalRun]]]
    traps: dict[str, dict[str, list[LocalRun]]]
    errors: tuple[str, ...]


def _jobs(sizes: Sizes, planners: Sequence[str]) -> list[LocalJob]:
    """The Table II runs (alone and with a global path) and the trap runs, in that order."""
    jobs = [
        job
        for scenario in TABLE2_MAPS
        for global_planner in (None, GLOBAL_PATH)
        for job in local_jobs(scenario, planners, global_planner, sizes.pairs, PAIR_SEED)
    ]
    for scenario in TRAP_MAPS:
        for seed in range(sizes.trap_seeds):
            jobs += local_jobs(scenario, planners, None, None, seed)
    return jobs


def _group(results: list[LocalJobResult]) -> dict[tuple[str, str | None, str], list[LocalRun]]:
    """Runs by (scenario, global planner, local planner), in job order."""
    out: dict[tuple[str, str | None, str], list[LocalRun]] = {}
    for r in results:
        if r.run is not None:
            out.setdefault(r.job.group, []).append(r.run)
    return out


def reproduce(
    sizes: Sizes,
    workers: int,
    planners: Sequence[str] | None = None,
    on_done: Callable[[int, int], None] | None = None,
) -> Reproduction:
    """Run every experiment; local runs on ``workers`` processes (1: in this one)."""
    names = tuple(planners or local_planner_names())
    results = run_local_jobs(_jobs(sizes, names), workers, on_done)
    groups = _group(results)
    local = {
        (s, g): {n: groups.get((s, g, n), []) for n in names}
        for s in TABLE2_MAPS
        for g in (None, GLOBAL_PATH)
    }
    traps = {s: {n: groups.get((s, None, n), []) for n in names} for s in TRAP_MAPS}
    errors = tuple(
        f"{r.job.scenario} {r.job.planner} pair {r.job.index}: {r.error}"
        for r in results
        if r.error is not None
    )
    return Reproduction(
        sizes=sizes,
        planners=names,
        exp1=exp1_pairs((ORIGINAL, IMPROVED)),
        turns=turn_totals(sizes.random_maps, TURN_PLANNERS),
        times=plan_times(TABLE1_RUNS, (ORIGINAL, IMPROVED)),
        local=local,
        traps=traps,
        errors=errors,
    )
