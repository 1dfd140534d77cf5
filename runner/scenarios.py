"""Loading scenario files with everything the layers know: robot specs and planner names."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

from planners.local_registry import local_planner_names
from planners.registry import planner_names
from robots.spec import footprints
from worlds.scenario_checks import load_world
from worlds.scenario_file import Catalog
from worlds.world import World

#: Where the shipped scenarios live.
SCENARIO_DIR = Path(__file__).resolve().parents[1] / "worlds" / "scenarios"


def catalog() -> Catalog:
    """Robot footprints from robots/, global and local planner names from planners/."""
    return Catalog(footprints(), planner_names(), local_planner_names())


def resolve(name_or_path: str | Path) -> Path:
    """A path as given, or a shipped scenario's name (``warehouse_small``)."""
    p = Path(name_or_path)
    if p.exists() or p.suffix:
        return p
    shipped = SCENARIO_DIR / f"{p.name}.yaml"
    return shipped if shipped.exists() else p


def load(name_or_path: str | Path, overrides: Mapping[str, object] | None = None) -> World:
    """Load, validate and build a scenario (a file path or a shipped name), with keys set by
    dotted path first (``{"fleet.count": 120}``, as ``--set`` does)."""
    return load_world(resolve(name_or_path), catalog(), overrides)


def shipped_scenarios() -> list[Path]:
    """Every scenario file shipped with Aisle, sorted by name."""
    return sorted(SCENARIO_DIR.glob("*.yaml"))
