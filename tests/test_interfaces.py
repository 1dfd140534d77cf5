"""Every registered planner has every member the runner reads (planners/interfaces.py)."""

from __future__ import annotations

import numpy as np
import pytest

from planners.apf import Mode
from planners.interfaces import GlobalPlanner, LocalPlanner
from planners.local_registry import local_planner_names, make_local_planner
from planners.local_types import Command, LocalObservation
from planners.outcomes import LOCAL_EVENT_KINDS, EventKind
from planners.registry import make_planner, planner_names
from robots.kinematics import UnicycleLimits
from robots.spec import get_spec
from worlds.grid import OccupancyGrid
from worlds.scenario import Pose2D

SPEC = get_spec("diffbot")
LIMITS = UnicycleLimits.from_spec(SPEC)


def _planner(name: str) -> LocalPlanner:
    """A registered local planner for the diffbot."""
    return make_local_planner(name, LIMITS, 0.05, np.random.default_rng(0), SPEC.radius)


def _check_readings(planner: LocalPlanner) -> None:
    """``mode`` is a string and ``force`` two floats, as the log takes them."""
    assert isinstance(planner.mode, str)
    fx, fy = planner.force
    assert type(fx) is float and type(fy) is float


@pytest.mark.parametrize("name", local_planner_names())
def test_local_planners_have_mode_and_force_before_and_after_a_step(name):
    planner = _planner(name)
    assert isinstance(planner, LocalPlanner)
    planner.reset()
    _check_readings(planner)
    points = np.array([[1.0, 0.5], [1.0, 0.6], [1.0, 0.7]])
    obs = LocalObservation(0.0, Pose2D(0.0, 0.0, 0.0), Command(0.0, 0.0), (3.0, 0.0),
                           (3.0, 0.0), points, np.zeros(3, dtype=np.int64))  # fmt: skip
    planner.step(obs)
    _check_readings(planner)
    if name == "dwa":
        assert (planner.mode, planner.force) == ("dwa", (0.0, 0.0))
    else:
        assert planner.mode is Mode.APF and str(planner.mode) == "apf"
        assert planner.force != (0.0, 0.0)


@pytest.mark.parametrize("name", local_planner_names())
def test_local_planners_emit_event_kinds(name):
    planner = _planner(name)
    obs = LocalObservation(0.0, Pose2D(1.0, 1.0), Command(0.0, 0.0), (1.05, 1.0), (1.05, 1.0))
    _, events = planner.step(obs)
    assert [e.kind for e in events] == [EventKind.GOAL_REACHED]
    assert all(isinstance(e.kind, EventKind) and e.kind in LOCAL_EVENT_KINDS for e in events)


@pytest.mark.parametrize("name", planner_names())
def test_global_planners_have_name_summary_and_plan(name):
    planner = make_planner(name)
    assert isinstance(planner, GlobalPlanner)
    assert planner.name == name and planner.summary
    result = planner.plan(OccupancyGrid(np.zeros((4, 4), dtype=bool), 1.0), (0, 0), (3, 3))
    assert result.ok and result.planner == name
