"""The full stack's arrival on the paper's Table II maps: 200 seeded random pairs each.

The full stack is the global path (astar-improved) followed by the improved potential field
with annealing and the virtual target. Every run must end reached or, at worst, stopped
short; none may touch an obstacle.
"""

from __future__ import annotations

import json

import pytest

from aisle.cli import main


@pytest.mark.parametrize("scenario", ["paper_minor", "paper_moderate", "paper_multiple"])
def test_full_stack_arrives_in_at_least_95_percent_without_collisions(capsys, scenario):
    main(["local", scenario, "--runs", "200", "--global", "astar-improved",
          "--planner", "apf-improved-sa-vtp", "--json"])  # fmt: skip
    (row,) = json.loads(capsys.readouterr().out)
    assert row["runs"] == 200
    assert row["collisions"] == 0
    assert row["arrival_rate"] >= 0.95
