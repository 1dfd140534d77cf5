"""Wall time an episode spends in each stage, for the benchmark's breakdown."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass
class StageTimes:
    """Wall seconds spent moving bodies, sensing, planning, checking and logging; ``safety``
    and ``coordination`` are the parts of planning the safety layer and the fleet's
    coordinator took; ``setup`` is the reset before the first tick (bodies loaded, the
    shift's distance fields computed, the log opened)."""

    physics: float = 0.0
    sensing: float = 0.0
    planning: float = 0.0
    checks: float = 0.0
    logging: float = 0.0
    safety: float = 0.0
    coordination: float = 0.0
    setup: float = 0.0
