"""Reading scenario files: YAML to a :class:`Scenario`, every problem reported at once.

Parsing checks keys, types and ranges section by section: the floor and what stands on it
in :mod:`worlds.scenario_layout`, the fleet and the episode in :mod:`worlds.scenario_fleet`,
generated robots and orders in :mod:`worlds.scenario_orders`, all with the readers of
:mod:`worlds.scenario_fields`. :mod:`worlds.scenario_checks` then checks the geometry
(robots in obstacles, reachability) on the built world. Either stage's problems come back
together as one ScenarioError.
"""

from __future__ import annotations

from collections.abc import Collection, Mapping
from dataclasses import dataclass
from pathlib import Path

from worlds.limits import MAX_FLOOR_M, MAX_GRID_CELLS, MAX_OBSTACLES, MAX_ROBOTS, MAX_SEED
from worlds.scenario import RobotFootprint, Scenario
from worlds.scenario_fields import Fields, Problem, ScenarioError
from worlds.scenario_fleet import parse_episode, parse_moving, parse_planner, parse_robots
from worlds.scenario_layout import parse_floor, parse_layout
from worlds.scenario_orders import (
    check_lifelong,
    parse_assign,
    parse_coordination,
    parse_fleet,
    parse_orders,
)
from worlds.scenario_shapes import SHAPE_KEYS
from worlds.yaml_lines import YamlDocument, YamlSyntaxError, parse_yaml

__all__ = [
    "MAX_FLOOR_M",
    "MAX_GRID_CELLS",
    "MAX_OBSTACLES",
    "MAX_ROBOTS",
    "SHAPE_KEYS",
    "TOP_KEYS",
    "Catalog",
    "parse_document",
    "parse_scenario",
    "read_document",
]

TOP_KEYS = (
    "name", "seed", "floor", "warehouse", "grid_map", "obstacles", "stations", "robots",
    "fleet", "orders", "assign", "coordination", "moving", "episode", "planner",
)  # fmt: skip


@dataclass(frozen=True)
class Catalog:
    """What the loader must know from the layers above: robot footprints, planner names.

    A ``None`` planner collection skips that check.
    """

    footprints: Mapping[str, RobotFootprint]
    global_planners: Collection[str] | None = None
    local_planners: Collection[str] | None = None


def read_document(path: Path, what: str = "scenario file") -> tuple[str, YamlDocument]:
    """Read and parse a YAML file of Aisle's (``what`` names it in messages: a scenario,
    sweep or criteria file); unreadable or malformed YAML is a ScenarioError."""
    label = str(path)
    fields = Fields(label, YamlDocument(None, {}), path.parent)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        fields.add((), f"no such {what}")
        raise ScenarioError(fields.problems) from None
    except IsADirectoryError:
        fields.add((), f"is a directory, not a {what}")
        raise ScenarioError(fields.problems) from None
    except UnicodeDecodeError:
        fields.add((), "not a text file (not UTF-8)")
        raise ScenarioError(fields.problems) from None
    except OSError as exc:
        fields.add((), f"cannot read ({exc.strerror})")
        raise ScenarioError(fields.problems) from None
    try:
        return label, parse_yaml(text)
    except YamlSyntaxError as exc:
        fields.problems.append(Problem(label, exc.line, (), f"invalid YAML: {exc}"))
        raise ScenarioError(fields.problems) from None


def parse_scenario(path: Path, catalog: Catalog) -> tuple[Scenario | None, Fields]:
    """Parse a scenario file into the model, collecting every schema problem."""
    label, doc = read_document(path)
    f = Fields(label, doc, path.parent)
    return parse_document(f, catalog, path), f


def parse_document(f: Fields, catalog: Catalog, source: Path | None = None) -> Scenario | None:
    """The model of the parsed document in ``f``, or None with its problems added to ``f``."""
    top = f.mapping((), f.doc.value, TOP_KEYS, ("name", "seed", "floor"))
    if top is None:
        return None
    if "robots" not in top and "fleet" not in top:
        f.add((), "missing required key 'robots' (or 'fleet', for generated robots)")
    name = f.text(("name",), top.get("name")) if "name" in top else None
    seed = f.integer(("seed",), top.get("seed"), 0, MAX_SEED) if "seed" in top else None
    floor = parse_floor(f, top)
    before = len(f.problems)
    obstacles, stations = parse_layout(f, top, floor, seed or 0)
    layout = stations if floor is not None and len(f.problems) == before else None
    planner = parse_planner(f, top, catalog)
    robots = parse_robots(f, top, catalog)
    fleet = parse_fleet(f, top, catalog)
    orders = parse_orders(f, top, layout)
    assign = parse_assign(f, top)
    coordination = parse_coordination(f, top)
    moving = parse_moving(f, top, floor)
    episode = parse_episode(f, top)
    check_lifelong(f, top, layout, fleet, episode)
    if f.problems or name is None or seed is None or floor is None:
        return None
    if assign is None or coordination is None:
        return None
    return Scenario(
        name=name,
        seed=seed,
        floor=floor,
        obstacles=tuple(obstacles),
        stations=tuple(stations),
        robots=tuple(robots),
        moving=tuple(moving),
        episode=episode,
        planner=planner,
        source=source,
        fleet=fleet,
        orders=orders,
        assign=assign,
        coordination=coordination,
    )
