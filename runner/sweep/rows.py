"""One row per episode: what it ran, how it ended, its fleet metrics, where its log is.

The fleet metrics are named as the ``fleet`` object of ``aisle analyse --json`` names them
(the fields of FleetMetrics), so a sweep's table and an analysed log read alike.
"""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import asdict, fields
from pathlib import Path
from typing import Any

from planners.episode_metrics import FleetMetrics
from planners.outcomes import OUTCOMES
from runner.episode import EpisodeResult
from runner.sweep.episodes import SweepEpisode

Row = dict[str, Any]

STATUS_OK = "ok"
STATUS_ERROR = "error"

#: The columns of each outcome's robot count.
OUTCOME_COLUMNS: tuple[str, ...] = tuple(f"outcome_{o.value}" for o in OUTCOMES)
#: The fleet metrics' columns, in FleetMetrics' order.
FLEET_COLUMNS: tuple[str, ...] = tuple(f.name for f in fields(FleetMetrics))
#: The columns after the grid's: the episode's result.
RESULT_COLUMNS: tuple[str, ...] = (
    "seed",
    "status",
    "error",
    *OUTCOME_COLUMNS,
    *FLEET_COLUMNS,
    "sim_time_s",
    "wall_s",
    "log",
)


def columns(grid_keys: tuple[str, ...]) -> tuple[str, ...]:
    """Every column of a sweep's rows, in order: id, scenario, one per grid key, results."""
    return ("id", "scenario", *grid_keys, *RESULT_COLUMNS)


def _finite(value: object) -> object:
    """Non-finite floats as None, as the JSON of `aisle analyse` writes them."""
    return None if isinstance(value, float) and not math.isfinite(value) else value


def _head(episode: SweepEpisode) -> Row:
    """The columns that say which episode a row is."""
    return {"id": episode.id, "scenario": episode.scenario, **dict(episode.overrides)}


def ok_row(episode: SweepEpisode, result: EpisodeResult, wall_s: float, log: Path) -> Row:
    """The row of an episode that ran to its end (an interrupted one is an error); ``log``
    is relative to the sweep's folder, so the folder can move."""
    counts = Counter(str(r.outcome) for r in result.robots)
    row = _head(episode)
    row.update(
        seed=episode.seed,
        status=STATUS_ERROR if result.interrupted else STATUS_OK,
        error=f"interrupted at {result.sim_time:.1f} s" if result.interrupted else None,
    )
    row.update({c: counts.get(o.value, 0) for c, o in zip(OUTCOME_COLUMNS, OUTCOMES, strict=True)})
    row.update({k: _finite(v) for k, v in asdict(result.fleet).items()})
    row.update(sim_time_s=result.sim_time, wall_s=wall_s, log=str(log))
    return row


def error_row(episode: SweepEpisode, message: str, wall_s: float, log: Path | None) -> Row:
    """The row of an episode that failed: its scenario did not validate, it raised, or its
    worker died."""
    row = _head(episode)
    row.update(seed=episode.seed, status=STATUS_ERROR, error=message)
    row.update(dict.fromkeys((*OUTCOME_COLUMNS, *FLEET_COLUMNS, "sim_time_s")))
    row.update(wall_s=wall_s, log=str(log) if log is not None else None)
    return row
