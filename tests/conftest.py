"""Shared test settings: a deterministic hypothesis profile, and the one logged run of
warehouse_small that several test modules read."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import pytest
from hypothesis import HealthCheck, settings

if TYPE_CHECKING:
    from runner.episode import EpisodeResult

settings.register_profile(
    "aisle",
    derandomize=True,
    deadline=None,
    max_examples=60,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.load_profile("aisle")


@pytest.fixture(scope="session")
def small_run(tmp_path_factory: pytest.TempPathFactory) -> tuple[EpisodeResult, Path]:
    """warehouse_small at its own seed, logged once for every test that reads it."""
    from runner.episode import EpisodeOptions, run_episode
    from runner.scenarios import load, resolve

    path = resolve("warehouse_small")
    out = tmp_path_factory.mktemp("episode") / "small.mcap"
    return run_episode(load(path), EpisodeOptions(), out, Path(path).read_text()), out
