"""Logs of one scenario side by side (two planners, two seeds, ...) and what differs.

Logs are labelled A, B, C, ... in the order given. Every per-robot and fleet figure gets a
row with one value per log and the label of the best where "better" means something (fewer
turns, sooner arrival, more clearance). Path and time figures compete only between logs where
the robot arrived (a robot that crashed early did not "drive a shorter path"), makespan and
sum of costs only between logs where every robot did. Then plain sentences name the
differences that matter at a glance.
"""

from __future__ import annotations

import math
import string
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

from analysis.metrics import Analysis
from analysis.report import planner_label
from analysis.text_table import render_table
from planners.episode_metrics import FleetMetrics, RobotMetrics
from worlds.errors import AisleError


class NotComparableError(AisleError):
    """Logs that cannot be put side by side: other scenarios or other robots."""


@dataclass(frozen=True)
class Entry:
    """One log to compare: its label, its analysis and the scenario text it carries."""

    label: str
    analysis: Analysis
    scenario_text: str


@dataclass(frozen=True)
class Metric:
    """A compared figure: its name, how to read it from the analysis, which way is better
    (+1 higher, -1 lower, 0 neither), its format, the phrase for the better log, and
    whether only logs where the robot (or every robot) arrived compete for best."""

    name: str
    get: Callable[[Any], Any]
    better: int
    digits: int
    phrase: str = ""
    unit: str = ""
    arrived_only: bool = False


@dataclass(frozen=True)
class Row:
    """One figure of one robot (or the fleet) across the logs, and the best log's label."""

    subject: str
    metric: str
    values: tuple[Any, ...]
    text: tuple[str, ...]
    best: str
    digits: int


@dataclass(frozen=True)
class Comparison:
    """Rows, difference sentences and notes for logs of one scenario."""

    scenario: str
    entries: tuple[Entry, ...]
    rows: tuple[Row, ...]
    differences: tuple[str, ...]
    notes: tuple[str, ...]


ROBOT_METRICS: tuple[Metric, ...] = (
    Metric("outcome", lambda r: r.outcome, 0, 0),
    Metric("tasks done", lambda r: r.tasks_done, +1, 0, "did more tasks", "tasks"),
    Metric("length (m)", lambda r: r.length_m, -1, 2, "drove a shorter path", "m", True),
    Metric("turns", lambda r: r.turns, -1, 0, "turned less", "turns", True),
    Metric("smoothness", lambda r: r.smoothness, +1, 3, arrived_only=True),
    Metric("time (s)", lambda r: r.time_s, -1, 2, "arrived sooner", "s", True),
    Metric("collisions", lambda r: r.collisions, -1, 0, "collided less", "collisions"),
    Metric("min clearance (m)", lambda r: r.min_clearance_m, +1, 2, "kept more clearance", "m"),
    Metric("mean clearance (m)", lambda r: r.mean_clearance_m, +1, 2),
    Metric("local minima", lambda r: r.local_minima, -1, 0),
    Metric("escapes", lambda r: r.escapes, 0, 0),
    Metric("annealing iterations", lambda r: r.annealing_iterations, 0, 0),
    Metric("virtual targets", lambda r: r.virtual_targets, 0, 0),
    Metric("replans", lambda r: r.replans, -1, 0),
    Metric("safety slowdowns", lambda r: r.safety_slowdowns, -1, 0),
    Metric("safety stops", lambda r: r.safety_stops, -1, 0),
)
PLANNING_METRICS: tuple[Metric, ...] = (
    Metric("global plan median (ms)", lambda p: p.global_median_s * 1e3, -1, 2),
    Metric("local plan median (ms)", lambda p: p.local_median_s * 1e3, -1, 3),
    Metric("local plan p99 (ms)", lambda p: p.local_p99_s * 1e3, -1, 3),
)
FLEET_METRICS: tuple[Metric, ...] = (
    Metric("arrived", lambda f: f.arrived, +1, 0, "had more robots arrive", "robots"),
    Metric("makespan (s)", lambda f: f.makespan_s, -1, 2, "finished sooner", "s", True),
    Metric(
        "sum of costs (s)", lambda f: f.sum_of_costs_s, -1, 2, "had a lower sum of costs", "s", True
    ),
    Metric("tasks per hour", lambda f: f.tasks_per_hour, +1, 0),
    Metric("collisions", lambda f: f.collisions, -1, 0, "collided less", "collisions"),
    Metric("deadlocks", lambda f: f.deadlocks, -1, 0, "had fewer deadlocks", "deadlocks"),
    Metric("deadlock time (s)", lambda f: f.deadlock_time_s, -1, 1),
    Metric("safety interventions", lambda f: f.interventions, -1, 0),
)
#: The order stream's figures, compared when any of the logs had orders.
ORDER_METRICS: tuple[Metric, ...] = (
    Metric("orders released", lambda f: f.orders_released, 0, 0),
    Metric("orders done", lambda f: f.orders_done, +1, 0, "did more orders", "orders"),
    Metric(
        "throughput (orders/h)", lambda f: f.throughput_per_hour, +1, 0,
        "had a higher throughput", "orders/h",
    ),
    Metric("service median (s)", lambda f: f.service_median_s, -1, 1, "served orders sooner", "s"),
    Metric("service p95 (s)", lambda f: f.service_p95_s, -1, 1),
    Metric("utilisation", lambda f: f.utilisation, 0, 3),
    Metric("wait share", lambda f: f.wait_share, -1, 3, "waited less", "of robot-ticks with work"),
    Metric("unresolved deadlocks", lambda f: f.unresolved_deadlocks, -1, 0),
    Metric("longest idle wait (s)", lambda f: f.idle_while_waiting_s, -1, 1),
)  # fmt: skip


def labels(n: int) -> list[str]:
    """A, B, ..., Z, then L27, L28, ..."""
    return [string.ascii_uppercase[i] if i < 26 else f"L{i + 1}" for i in range(n)]


def check_comparable(entries: Sequence[Entry]) -> tuple[str, ...]:
    """Refuse logs of other scenarios or robots; notes for what differs but still compares."""
    first = entries[0].analysis
    for e in entries[1:]:
        a = e.analysis
        if a.scenario != first.scenario:
            raise NotComparableError(
                f"cannot compare logs of different scenarios: '{first.log}' is "
                f"{first.scenario!r}, '{a.log}' is {a.scenario!r}"
            )
        ids, first_ids = [r.robot for r in a.robots], [r.robot for r in first.robots]
        if ids != first_ids:
            raise NotComparableError(
                f"cannot compare '{first.log}' and '{a.log}': their robots differ "
                f"({', '.join(first_ids)} vs {', '.join(ids)})"
            )
    notes = []
    if len({e.scenario_text for e in entries}) > 1:
        notes.append("the logs carry different versions of the scenario file (same name, robots)")
    notes += [
        f"{e.label} is truncated at t = {e.analysis.truncated_at_s} s"
        for e in entries
        if e.analysis.truncated
    ]
    return tuple(notes)


def _fmt(value: Any, digits: int) -> str:
    """A value for the table; '-' for a missing or non-finite number."""
    if value is None:
        return "-"
    if isinstance(value, float):
        return f"{value:.{digits}f}" if math.isfinite(value) else "-"
    return str(value)


def _best(
    values: Sequence[Any],
    texts: Sequence[str],
    better: int,
    allowed: Sequence[bool],
    names: Sequence[str],
) -> str:
    """The label of the single best value among the allowed ones; '' for none, or for a tie
    at the precision shown."""
    pool = [
        (v, t, n)
        for v, t, ok, n in zip(values, texts, allowed, names, strict=True)
        if ok and isinstance(v, int | float) and math.isfinite(v)
    ]
    if better == 0 or len(pool) < 2:
        return ""
    _, t, n = max(pool, key=lambda p: p[0] * better)
    return n if sum(t == other for _, other, _ in pool) == 1 else ""


def _row(
    subject: str, m: Metric, items: Sequence[Any], names: Sequence[str], allowed: Sequence[bool]
) -> Row:
    """One compared figure."""
    values = tuple(m.get(x) for x in items)
    text = tuple(_fmt(v, m.digits) for v in values)
    best = _best(values, text, m.better, allowed, names)
    return Row(subject, m.name, values, text, best, m.digits)


def _sentence(row: Row, m: Metric, names: Sequence[str]) -> str | None:
    """'r1: B turned less (5 vs A 11 turns)' when the figure differs and has a best."""
    if not m.phrase or not row.best:
        return None
    i = names.index(row.best)
    others = ", ".join(f"{n} {t}" for n, t in zip(names, row.text, strict=True) if n != row.best)
    return f"{row.subject}: {row.best} {m.phrase} ({row.text[i]} vs {others} {m.unit})"


def compare(entries: Sequence[Entry]) -> Comparison:
    """Put logs of one scenario side by side; NotComparableError if they are not."""
    if len(entries) < 2:
        raise NotComparableError("compare needs at least two readable logs of one scenario")
    notes = check_comparable(entries)
    names = [e.label for e in entries]
    rows: list[Row] = []
    sentences: list[str] = []
    for j, robot in enumerate(r.robot for r in entries[0].analysis.robots):
        per: list[RobotMetrics] = [e.analysis.robots[j] for e in entries]
        reached = [r.arrived for r in per]
        outcomes = {r.outcome for r in per}
        if len(outcomes) > 1:
            sentences.append(
                f"{robot}: "
                + ", ".join(f"{r.outcome} in {n}" for r, n in zip(per, names, strict=True))
            )
        for m in ROBOT_METRICS:
            row = _row(robot, m, per, names, reached if m.arrived_only else [True] * len(per))
            rows.append(row)
            if (s := _sentence(row, m, names)) is not None:
                sentences.append(s)
        planning = [e.analysis.planning[j] for e in entries]
        rows += [_row(robot, m, planning, names, [True] * len(per)) for m in PLANNING_METRICS]
    fleets: list[FleetMetrics] = [e.analysis.fleet for e in entries]
    everyone = [f.arrived == f.robots for f in fleets]
    lifelong = any(f.lifelong for f in fleets)
    for m in (*FLEET_METRICS, *(ORDER_METRICS if lifelong else ())):
        row = _row("fleet", m, fleets, names, everyone if m.arrived_only else [True] * len(fleets))
        rows.append(row)
        if (s := _sentence(row, m, names)) is not None:
            sentences.append(s)
    return Comparison(
        entries[0].analysis.scenario, tuple(entries), tuple(rows), tuple(sentences), notes
    )


def _legend(e: Entry) -> str:
    """'A = path (seed 7, astar / apf)'."""
    a = e.analysis
    return f"{e.label} = {a.log} (seed {a.seed}, {planner_label(dict(a.planners))})"


def to_text(c: Comparison) -> str:
    """The side-by-side table, then the differences."""
    names = [e.label for e in c.entries]
    lines = [f"compare: {c.scenario or 'unnamed scenario'}, {len(c.entries)} logs"]
    lines += ["  " + _legend(e) for e in c.entries]
    lines += [f"note: {n}" for n in c.notes]
    two = len(names) == 2
    head = ["robot", "figure", *names, *([f"{names[1]} - {names[0]}"] if two else []), "best"]
    body = []
    last = None
    for r in c.rows:
        delta = []
        if two:
            a, b = r.values
            numeric = all(isinstance(v, int | float) and math.isfinite(v) for v in (a, b))
            delta = [f"{b - a:+.{r.digits}f}" if numeric and a != b else ""]
        body.append([r.subject if r.subject != last else "", r.metric, *r.text, *delta, r.best])
        last = r.subject
    lines += ["", render_table(head, body, left=2), ""]
    if c.differences:
        lines.append("differences:")
        lines += [f"  {s}" for s in c.differences]
    else:
        lines.append("differences: none in outcomes, paths, times or safety")
    return "\n".join(lines)


def to_json(c: Comparison) -> dict[str, Any]:
    """The comparison as plain JSON values (non-finite numbers as null)."""

    def plain(v: Any) -> Any:
        return None if isinstance(v, float) and not math.isfinite(v) else v

    return {
        "scenario": c.scenario,
        "logs": [
            {
                "label": e.label,
                "log": e.analysis.log,
                "seed": e.analysis.seed,
                "planners": dict(e.analysis.planners),
                "truncated": e.analysis.truncated,
            }
            for e in c.entries
        ],
        "rows": [
            {
                "robot": r.subject,
                "figure": r.metric,
                "values": [plain(v) for v in r.values],
                "best": r.best or None,
            }
            for r in c.rows
        ],
        "differences": list(c.differences),
        "notes": list(c.notes),
    }
