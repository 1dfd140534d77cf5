"""A real lifelong episode: its log recomputes the live fleet figures exactly."""

from __future__ import annotations

import pytest

from analysis import load
from analysis.metrics import analyse
from runner.episode import EpisodeOptions, run_episode
from runner.scenarios import load as load_world

SHIFT = {"fleet.count": 8, "orders.rate_per_hour": 4000, "episode.max_time": 45}


@pytest.mark.parametrize(
    "coordination", ["pibt", pytest.param("right-of-way", marks=pytest.mark.slow)]
)
def test_a_shift_agrees_live_and_from_its_log(tmp_path, coordination) -> None:
    world = load_world("warehouse_shift", overrides={**SHIFT, "coordination": coordination})
    out = tmp_path / "shift.mcap"
    live = run_episode(world, EpisodeOptions(), out)
    f = live.fleet
    assert f.lifelong and f.orders_released > 0 and f.orders_done > 0
    assert f.collisions == 0
    assert all(r.outcome == "shift_end" for r in live.robots)
    a = analyse(load(out))
    assert a.fleet == f and a.robots == live.robots and a.live_differences == ()
