"""Local-planner runs as jobs for the sweep's worker pool: one job is one planner driving one
start/goal pair, exactly as `aisle local` drives it."""

from __future__ import annotations

import functools
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

from robots.spec import RobotSpec, get_spec
from runner.local_run import LocalRun, LocalTrial, drive, local_trials
from runner.scenarios import load, resolve
from runner.stop import StopOnInterrupt
from runner.sweep.pool import JobKind, WorkerPool
from worlds.world import World

#: `aisle local`'s sim-time limit per run (seconds).
MAX_TIME_S = 60.0


@dataclass(frozen=True)
class LocalJob:
    """One run: ``planner`` on pair ``index`` of ``scenario``'s trials from ``seed``,
    following a ``global_planner`` path when one is named."""

    scenario: str
    planner: str
    global_planner: str | None
    seed: int
    index: int
    trial: LocalTrial
    max_time: float = MAX_TIME_S

    @property
    def group(self) -> tuple[str, str | None, str]:
        """The runs summarised together: scenario, global planner, local planner."""
        return (self.scenario, self.global_planner, self.planner)


@dataclass(frozen=True)
class LocalJobResult:
    """A job's run, or why there is none."""

    job: LocalJob
    run: LocalRun | None
    error: str | None
    wall_s: float


@functools.cache
def _world(scenario: str) -> tuple[World, RobotSpec]:
    """A shipped scenario's world and its first robot's spec, loaded once per process."""
    world = load(resolve(scenario))
    return world, get_spec(world.scenario.robots[0].spec)


def run_local_job(job: LocalJob, out_dir: Path) -> LocalJobResult:
    """Drive one job (``out_dir`` is unused: a local run writes nothing)."""
    start = time.perf_counter()
    world, spec = _world(job.scenario)
    t = job.trial
    run = drive(world, spec, job.planner, t.start, t.goal, t.rng(),
                max_time=job.max_time, global_planner=job.global_planner)  # fmt: skip
    return LocalJobResult(job, run, None, time.perf_counter() - start)


def local_job_failed(job: LocalJob, message: str, wall_s: float) -> LocalJobResult:
    """The result of a job whose worker died or was stopped."""
    return LocalJobResult(job, None, message, wall_s)


#: Local runs on the worker pool.
LOCAL_JOBS: JobKind[LocalJob, LocalJobResult] = JobKind(run_local_job, local_job_failed)


def local_jobs(
    scenario: str,
    planners: Sequence[str],
    global_planner: str | None,
    runs: int | None,
    seed: int,
) -> list[LocalJob]:
    """Every planner on the trials `aisle local SCENARIO [--runs N] --seed S` drives."""
    world, spec = _world(scenario)
    trials = local_trials(world, spec.radius, runs, seed)
    return [
        LocalJob(scenario, name, global_planner, seed, k, trial)
        for name in planners
        for k, trial in enumerate(trials)
    ]


def _key(job: LocalJob) -> tuple[tuple[str, str | None, str], int, int]:
    """What tells jobs apart (a result comes back from a worker as a copy of its job)."""
    return (job.group, job.seed, job.index)


def run_local_jobs(
    jobs: Sequence[LocalJob],
    workers: int,
    on_done: Callable[[int, int], None] | None = None,
) -> list[LocalJobResult]:
    """Run every job, in this process (``workers`` 1) or on the worker pool, and return the
    results in the jobs' order; ``on_done(done, total)`` after each. A Ctrl-C stops the
    pool's workers and raises KeyboardInterrupt."""
    results: dict[tuple[tuple[str, str | None, str], int, int], LocalJobResult] = {}

    def keep(result: LocalJobResult) -> None:
        """File a result under its job and report progress."""
        results[_key(result.job)] = result
        if on_done is not None:
            on_done(len(results), len(jobs))

    if workers <= 1:
        for job in jobs:
            keep(run_local_job(job, Path()))
    else:
        with StopOnInterrupt() as stop:
            if not WorkerPool(workers, Path(), LOCAL_JOBS).run(jobs, keep, stop):
                raise KeyboardInterrupt
    return [results[_key(job)] for job in jobs]
