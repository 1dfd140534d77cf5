"""The run's metadata record: schema version, seed, scenario, planners and package versions."""

from __future__ import annotations

import json
import platform
from collections.abc import Mapping
from importlib import metadata as importlib_metadata

from runner.log.topics import SCHEMA_VERSION
from runner.log.values import plain
from worlds.scenario import PlannerChoice


def package_versions() -> dict[str, str]:
    """Versions of Python and the packages that shape a run's numbers."""
    versions = {"python": platform.python_version()}
    for name in ("aisle-testbed", "numpy", "scipy", "numba", "pybullet", "python-fcl", "mcap"):
        try:
            versions[name] = importlib_metadata.version(name)
        except importlib_metadata.PackageNotFoundError:
            versions[name] = "missing"
    return versions


def run_metadata(
    seed: int,
    scenario: str,
    planners: Mapping[str, PlannerChoice],
    versions: Mapping[str, str] | None = None,
) -> dict[str, str]:
    """The ``aisle`` metadata record: schema version, seed, scenario, planners per robot."""
    chosen = {
        robot: {
            "global": p.global_planner,
            "local": p.local_planner,
            "global_params": p.global_params,
            "local_params": p.local_params,
        }
        for robot, p in planners.items()
    }
    return {
        "schema_version": SCHEMA_VERSION,
        "seed": str(int(seed)),
        "scenario": scenario,
        "planners": json.dumps(plain(chosen), sort_keys=True),
        "versions": json.dumps(dict(versions or package_versions()), sort_keys=True),
    }
