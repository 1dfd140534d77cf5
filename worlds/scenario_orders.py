"""Reading the sections of a lifelong fleet: generated robots, the order stream, how orders
go to robots and how robots are coordinated.

Covers ``fleet:``, ``orders:``, ``assign:`` and ``coordination:``, and the checks that tie
them to the stations (orders need pick and drop stations, ``start: park`` and
``on_done: park`` need park stations). The robots themselves are generated once the world is
built (:mod:`worlds.scenario_generated`).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING

from worlds.limits import MAX_ORDER_RATE_PER_H, MAX_ORDERS, MAX_ROBOTS, MIN_ORDER_RATE_PER_H
from worlds.scenario import (
    ASSIGNERS,
    COORDINATORS,
    DEFAULT_COORDINATION,
    EpisodeSettings,
    FleetSpec,
    OrderSpec,
    Station,
)
from worlds.scenario_fields import Fields, unique_names
from worlds.yaml_lines import KeyPath

if TYPE_CHECKING:
    from worlds.scenario_file import Catalog

#: The station choice of ``orders.pick`` and ``orders.drop`` that means every one of a kind.
ANY = "any"


def parse_fleet(f: Fields, top: Mapping[str, object], catalog: Catalog) -> FleetSpec | None:
    """The ``fleet:`` section: how many robots of which spec, started how. With the listed
    robots they are at most :data:`MAX_ROBOTS`."""
    if "fleet" not in top:
        return None
    p: KeyPath = ("fleet",)
    m = f.mapping(p, top["fleet"], ("count", "spec", "start"), ("count",))
    if m is None or "count" not in m:
        return None
    d = FleetSpec(1)
    listed = len(top["robots"]) if isinstance(top.get("robots"), list) else 0
    count = f.integer((*p, "count"), m["count"], 1, MAX_ROBOTS)
    spec = f.text((*p, "spec"), m.get("spec", d.spec), sorted(catalog.footprints))
    start = f.text((*p, "start"), m.get("start", d.start), ("spread", "park"))
    if count is None or spec is None or start is None:
        return None
    if count + listed > MAX_ROBOTS:
        f.add(
            (*p, "count"),
            f"{count} generated and {listed} listed robots; at most {MAX_ROBOTS} in all",
        )
        return None
    return FleetSpec(count, spec, start)  # type: ignore[arg-type]


def parse_orders(
    f: Fields, top: Mapping[str, object], stations: Sequence[Station] | None
) -> OrderSpec | None:
    """The ``orders:`` section: a rate or a count, and the pick and drop stations they use.

    ``stations`` None (the layout has problems of its own) skips the station checks."""
    if "orders" not in top:
        return None
    p: KeyPath = ("orders",)
    m = f.mapping(p, top["orders"], ("rate_per_hour", "count", "pick", "drop"))
    if m is None:
        return None
    if ("rate_per_hour" in m) == ("count" in m):
        f.add(
            p,
            "needs exactly one of 'rate_per_hour' (a Poisson stream) or 'count' "
            "(released at t = 0)",
        )
        return None
    rate = count = None
    if "rate_per_hour" in m:
        rate = f.number(
            (*p, "rate_per_hour"), m["rate_per_hour"], MIN_ORDER_RATE_PER_H, MAX_ORDER_RATE_PER_H
        )
    else:
        count = f.integer((*p, "count"), m["count"], 1, MAX_ORDERS)
    pick = _stations(f, p, m, "pick", stations)
    drop = _stations(f, p, m, "drop", stations)
    if (rate is None and count is None) or pick is False or drop is False:
        return None
    return OrderSpec(rate, count, pick, drop)  # type: ignore[arg-type]


def _stations(
    f: Fields, p: KeyPath, m: Mapping[str, object], kind: str, stations: Sequence[Station] | None
) -> tuple[str, ...] | bool | None:
    """``any`` (None: every station of the kind) or a list of station names of that kind;
    False after a problem."""
    value = m.get(kind, ANY)
    if value == ANY:
        if stations is not None and not any(s.kind == kind for s in stations):
            f.add((*p, kind) if kind in m else p, f"orders need a {kind} station; there is none")
            return False
        return None
    items = f.sequence((*p, kind), value, min_len=1)
    if items is None:
        return False
    kinds = None if stations is None else {s.name: s.kind for s in stations}
    names: dict[KeyPath, str] = {}
    for i, item in enumerate(items):
        path: KeyPath = (*p, kind, i)
        name = f.text(path, item)
        if name is None:
            continue
        if kinds is None:
            names[path] = name
        elif name not in kinds:
            f.add(path, f"no station named {name!r}")
        elif kinds[name] != kind:
            f.add(path, f"station {name!r} is a {kinds[name]} station, not a {kind} station")
        else:
            names[path] = name
    if len(names) < len(items):
        return False
    before = len(f.problems)
    unique_names(f, names, "station")
    return tuple(names.values()) if len(f.problems) == before else False


def parse_assign(f: Fields, top: Mapping[str, object]) -> str | None:
    """The ``assign:`` rule, by name (``nearest-idle`` by default)."""
    return f.text(("assign",), top.get("assign", ASSIGNERS[0]), ASSIGNERS)


def parse_coordination(f: Fields, top: Mapping[str, object]) -> str | None:
    """The ``coordination:`` of the fleet, by name (``pibt`` by default)."""
    return f.text(("coordination",), top.get("coordination", DEFAULT_COORDINATION), COORDINATORS)


def check_lifelong(
    f: Fields,
    top: Mapping[str, object],
    stations: Sequence[Station] | None,
    fleet: FleetSpec | None,
    episode: EpisodeSettings,
) -> None:
    """What the lifelong keys ask of each other and of the stations (skipped when
    ``stations`` is None: the layout has problems of its own)."""
    if fleet is not None and "orders" not in top:
        f.add(
            ("fleet",),
            "generated robots have no tasks of their own; add an orders: section to give them work",
        )
    if stations is None:
        return
    parks = sum(1 for s in stations if s.kind == "park")
    if fleet is not None and fleet.start == "park" and fleet.count > parks:
        f.add(
            ("fleet", "start"),
            f"park needs a park station per generated robot: {fleet.count} robots, "
            f"{parks} park station{'s' if parks != 1 else ''}",
        )
    if episode.on_done == "park" and parks == 0:
        f.add(("episode", "on_done"), "park needs at least one park station; there is none")
