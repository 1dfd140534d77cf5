"""Named global planners: each name is a configuration of one of two searches, the grid
search (:class:`SearchConfig`) or the search over (cell, heading) (:class:`TurnSearchConfig`)."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

from planners.grid_search import Heuristic, SearchConfig, TieBreak, grid_search
from planners.grid_search import warm_up as warm_up_grid_search
from planners.turn_search import TurnSearchConfig, turn_search
from planners.turn_search import warm_up as warm_up_turn_search
from planners.types import PlanResult
from worlds.errors import AisleError
from worlds.grid import Cell, OccupancyGrid


class UnknownPlannerError(AisleError):
    """A planner name that is not in the registry."""


@dataclass(frozen=True)
class SearchPlanner:
    """A named configuration of a search; start and goal are given per call (an
    :class:`~planners.interfaces.GlobalPlanner`)."""

    name: str
    config: SearchConfig | TurnSearchConfig
    summary: str
    #: Fields of ``config`` that make this variant what it is, so no override may change them.
    fixed: frozenset[str] = frozenset()

    def plan(self, grid: OccupancyGrid, start: Cell, goal: Cell) -> PlanResult:
        """Plan on ``grid`` from ``start`` to ``goal`` (cells ``(ix, iy)``)."""
        if isinstance(self.config, TurnSearchConfig):
            return turn_search(grid, start, goal, self.config, self.name)
        return grid_search(grid, start, goal, self.config, self.name)

    def warm_up(self) -> None:
        """Load this planner's compiled kernel now, so none compiles inside a timed region."""
        if isinstance(self.config, TurnSearchConfig):
            warm_up_turn_search()
        else:
            warm_up_grid_search()


#: Metres of travel one turn of ``astar-turn-cost`` weighs as, unless ``turn_cost`` is given.
DEFAULT_TURN_COST = 1.0

_REGISTRY: dict[str, SearchPlanner] = {
    p.name: p
    for p in (
        SearchPlanner(
            "astar-manhattan",
            SearchConfig(Heuristic.MANHATTAN, TieBreak.NONE),
            "the paper's 'original A*': Manhattan heuristic on the 8-grid (inadmissible)",
        ),
        SearchPlanner(
            "astar-euclidean",
            SearchConfig(Heuristic.EUCLIDEAN, TieBreak.NONE),
            "A* with the Euclidean heuristic (eq. 3)",
        ),
        SearchPlanner(
            "astar-octile",
            SearchConfig(Heuristic.OCTILE, TieBreak.NONE),
            "A* with the octile heuristic (eq. 4), no tie-break",
        ),
        SearchPlanner(
            "astar-improved",
            SearchConfig(Heuristic.OCTILE, TieBreak.DEPTH_CROSS_TRACK),
            "improved A*: octile heuristic, f-ties to smaller h, then nearer the start-goal line",
        ),
        SearchPlanner(
            "astar-cross-track",
            SearchConfig(Heuristic.OCTILE, TieBreak.CROSS_TRACK),
            "octile heuristic, f-ties nearest the start-goal line first (the draw rule literally)",
        ),
        SearchPlanner(
            "astar-paper",
            SearchConfig(Heuristic.PAPER_ANGLE, TieBreak.NONE, reopen=True),
            "eq. (6) literally: f = g + alpha*theta*h' (closed nodes reopened)",
        ),
        SearchPlanner(
            "astar-fewest-turns",
            TurnSearchConfig(weighted=False),
            "A* over (cell, heading): a shortest path with the fewest turns, exactly",
            frozenset({"weighted", "turn_cost"}),
        ),
        SearchPlanner(
            "astar-turn-cost",
            TurnSearchConfig(weighted=True, turn_cost=DEFAULT_TURN_COST),
            "A* over (cell, heading): least length + turn_cost x turns (turn_cost metres, "
            "default 1)",
            frozenset({"weighted"}),
        ),
        SearchPlanner(
            "dijkstra",
            SearchConfig(Heuristic.ZERO, TieBreak.NONE),
            "Dijkstra: zero heuristic",
        ),
    )
}


def planner_names() -> list[str]:
    """The registered global planner names, in registry order."""
    return list(_REGISTRY)


def planner_params(name: str) -> tuple[str, ...]:
    """The parameters ``make_planner(name, ...)`` accepts: its configuration's fields but the
    ones that make the variant."""
    base = make_planner(name)
    return tuple(f.name for f in dataclasses.fields(base.config) if f.name not in base.fixed)


def make_planner(name: str, **overrides: Any) -> SearchPlanner:
    """Build a registered planner, optionally overriding fields of its configuration."""
    try:
        base = _REGISTRY[name]
    except KeyError:
        known = ", ".join(_REGISTRY)
        raise UnknownPlannerError(f"unknown planner {name!r} (known: {known})") from None
    if not overrides:
        return base
    bad = sorted(set(overrides) - set(planner_params(name)))
    if bad:
        raise UnknownPlannerError(f"planner {name!r} has no parameter {bad[0]!r}")
    try:
        config = dataclasses.replace(base.config, **overrides)
    except (TypeError, ValueError) as exc:
        raise UnknownPlannerError(f"planner {name!r}: {exc}") from None
    return dataclasses.replace(base, config=config)
