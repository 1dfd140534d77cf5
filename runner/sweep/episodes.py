"""A sweep's episodes: scenarios x grid points (the grid's cartesian product, in file order)
x seeds, each with an id that stays the same as long as what it runs does."""

from __future__ import annotations

import hashlib
import itertools
import json
from dataclasses import asdict, dataclass
from pathlib import Path

from runner.sweep.spec import EpisodeSettings, SweepSpec

#: Hex digits of an episode id: short to read, long enough never to collide in a sweep.
ID_LENGTH = 12


@dataclass(frozen=True)
class SweepEpisode:
    """One episode of a sweep: its scenario, its grid point's overrides, its seed."""

    id: str
    scenario: str
    scenario_file: Path
    overrides: tuple[tuple[str, object], ...]
    seed: int
    settings: EpisodeSettings

    def log_path(self, out_dir: Path) -> Path:
        """Where the episode's MCAP log goes under the sweep's folder."""
        return out_dir / "logs" / f"{self.id}.mcap"


def episode_id(
    scenario: str, overrides: tuple[tuple[str, object], ...], seed: int, settings: EpisodeSettings
) -> str:
    """A short hash of what the episode runs, so a resumed sweep finds its rows again."""
    key = json.dumps(
        [scenario, [list(o) for o in overrides], seed, asdict(settings)],
        sort_keys=True,
        default=str,
    )
    return hashlib.sha256(key.encode("utf-8")).hexdigest()[:ID_LENGTH]


def sweep_episodes(spec: SweepSpec) -> list[SweepEpisode]:
    """Every episode of the sweep, in order: scenario, then grid point, then seed (a grid
    value listed twice runs once)."""
    keys = spec.grid_keys
    points = list(itertools.product(*(values for _, values in spec.grid)))
    out: list[SweepEpisode] = []
    seen: set[str] = set()
    for scenario, file in zip(spec.scenarios, spec.scenario_files, strict=True):
        for point in points:
            overrides = tuple(zip(keys, point, strict=True))
            for seed in spec.seeds:
                eid = episode_id(scenario, overrides, seed, spec.episode)
                if eid in seen:
                    continue
                seen.add(eid)
                out.append(SweepEpisode(eid, scenario, file, overrides, seed, spec.episode))
    return out
