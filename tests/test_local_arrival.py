"""The full stack's arrival on the paper's Table II maps, over seeded random start/goal pairs.

The full stack is the global path (astar-improved) followed by the improved potential field
with annealing and the virtual target. Every run must end reached or, at worst, stopped
short; none may touch an obstacle. Pairs and run seeds are drawn as `aisle local --runs N`
draws them, so the first N of the 200 pairs are the runs of `aisle local --runs N`.
"""

from __future__ import annotations

import numpy as np
import pytest

from robots.spec import get_spec
from runner.local_run import LocalRun, drive, sample_pairs
from runner.scenarios import load

MAPS = ["paper_minor", "paper_moderate", "paper_multiple"]
PLANNER = "apf-improved-sa-vtp"
GLOBAL = "astar-improved"


def _runs(scenario: str, count: int) -> list[LocalRun]:
    """``count`` full-stack drives on ``scenario``, seeded from the scenario's seed."""
    world = load(scenario)
    spec = get_spec(world.scenario.robots[0].spec)
    pair_seq, run_seq = np.random.SeedSequence(world.scenario.seed).spawn(2)
    pairs = sample_pairs(world, spec.radius, count, np.random.default_rng(pair_seq))
    return [
        drive(world, spec, PLANNER, start, goal, np.random.default_rng(seed),
              global_planner=GLOBAL)
        for (start, goal), seed in zip(pairs, run_seq.spawn(count), strict=True)
    ]  # fmt: skip


def _check(runs: list[LocalRun]) -> None:
    """No run touched an obstacle, and at least 95 % reached the goal."""
    outcomes = [r.outcome for r in runs]
    assert "collided" not in outcomes
    assert sum(r.arrived for r in runs) >= 0.95 * len(runs)


@pytest.mark.parametrize("scenario", MAPS)
def test_full_stack_arrives_on_the_first_40_pairs_without_collisions(scenario):
    _check(_runs(scenario, 40))


@pytest.mark.slow
@pytest.mark.parametrize("scenario", MAPS)
def test_full_stack_arrives_in_at_least_95_percent_of_200_pairs_without_collisions(scenario):
    _check(_runs(scenario, 200))
