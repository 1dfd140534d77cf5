"""`aisle analyse` output: a text table per log, and JSON and CSV for scripts.

JSON of one log is an object: ``log``, ``scenario``, ``seed``, ``planners``, ``truncated``,
``truncated_at_s``, ``robots`` (one object per robot: every RobotMetrics field, ``arrived``
and the planning times), ``fleet`` (every FleetMetrics field: arrivals, makespan, safety,
and the order stream's throughput, service times, utilisation, wait share and deadlocks) and
``live_summary_agrees``.
Non-finite numbers are null. CSV has one row per robot of every log, with the log's fields
and its fleet figures (prefixed ``fleet_``) repeated on each row.
"""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Callable, Sequence
from dataclasses import asdict
from typing import Any

from analysis.metrics import Analysis, PlanningTimes
from analysis.text_table import render_table
from planners.episode_metrics import FleetMetrics, RobotMetrics


def plain(value: Any) -> Any:
    """JSON-ready values: tuples as lists, non-finite floats as None."""
    if isinstance(value, dict):
        return {k: plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [plain(v) for v in value]
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def _planning(p: PlanningTimes) -> dict[str, Any]:
    """Planning figures without the robot id."""
    d = asdict(p)
    d.pop("robot")
    return d


def to_json(a: Analysis) -> dict[str, Any]:
    """One log's analysis as plain JSON values."""
    robots = [
        {**asdict(r), "arrived": r.arrived, **_planning(p)}
        for r, p in zip(a.robots, a.planning, strict=True)
    ]
    agrees = None if a.live_differences is None else not a.live_differences
    return plain(
        {
            "log": a.log,
            "scenario": a.scenario,
            "seed": a.seed,
            "planners": dict(a.planners),
            "truncated": a.truncated,
            "truncated_at_s": a.truncated_at_s,
            "robots": robots,
            "fleet": asdict(a.fleet),
            "live_summary_agrees": agrees,
            "live_summary_differences": list(a.live_differences or ()),
        }
    )


def csv_rows(a: Analysis) -> list[dict[str, Any]]:
    """One flat row per robot: the log's fields, the robot's, then its fleet's."""
    d = to_json(a)
    head = {
        "log": a.log,
        "scenario": a.scenario,
        "seed": a.seed,
        "truncated": a.truncated,
        "truncated_at_s": a.truncated_at_s,
    }
    fleet = {f"fleet_{k}": v for k, v in d["fleet"].items()}
    rows = []
    for r in d["robots"]:
        r = {**r, "task_times_s": " ".join(repr(t) for t in r["task_times_s"])}
        rows.append({**head, **r, **fleet})
    return rows


def to_csv(analyses: Sequence[Analysis]) -> str:
    """The CSV of every log's robots (header only when there are none)."""
    rows = [row for a in analyses for row in csv_rows(a)]
    out = io.StringIO()
    if rows:
        writer = csv.DictWriter(out, fieldnames=list(rows[0]), lineterminator="\n")
        writer.writeheader()
        writer.writerows({k: "" if v is None else v for k, v in row.items()} for row in rows)
    return out.getvalue()


def _num(value: float, digits: int = 2) -> str:
    """A number, or '-' when not finite."""
    return f"{value:.{digits}f}" if math.isfinite(value) else "-"


def _ms(median: float, p99: float, most: float, calls: int) -> str:
    """'median / p99 / max (calls)' in milliseconds."""
    if not calls:
        return "-"
    return f"{median * 1e3:.2f} / {p99 * 1e3:.2f} / {most * 1e3:.2f} ({calls})"


#: Every per-robot column of the text table, by key: its header and how it shows a robot.
ROBOT_COLUMNS: dict[str, tuple[str, Callable[[RobotMetrics], str]]] = {
    "robot": ("robot", lambda r: r.robot),
    "outcome": ("outcome", lambda r: r.outcome),
    "tasks": ("tasks", lambda r: f"{r.tasks_done}/{r.tasks_total}"),
    "length": ("length (m)", lambda r: _num(r.length_m)),
    "turns": ("turns", lambda r: str(r.turns)),
    "smooth": ("smooth", lambda r: _num(r.smoothness, 3)),
    "time": ("time (s)", lambda r: _num(r.time_s)),
    "collisions": ("collisions", lambda r: str(r.collisions)),
    "min_clear": ("min clear (m)", lambda r: _num(r.min_clearance_m)),
    "mean_clear": ("mean clear (m)", lambda r: _num(r.mean_clearance_m)),
    "minima": ("minima", lambda r: str(r.local_minima)),
    "escapes": ("escapes (iter)", lambda r: f"{r.escapes} ({r.annealing_iterations})"),
    "virtual": ("virtual", lambda r: str(r.virtual_targets)),
    "replans": ("replans", lambda r: str(r.replans)),
    "safety": ("safety slow/stop", lambda r: f"{r.safety_slowdowns}/{r.safety_stops}"),
}

#: The shorter table `aisle run` prints as an episode ends: progress, motion and safety.
RUN_COLUMNS = (
    "robot", "outcome", "tasks", "length", "turns", "time", "collisions", "min_clear", "replans",
    "minima", "safety",
)  # fmt: skip


def robot_table(
    robots: Sequence[RobotMetrics], columns: Sequence[str] = tuple(ROBOT_COLUMNS)
) -> str:
    """One row per robot with the ``columns`` named (keys of ROBOT_COLUMNS), in that order."""
    picked = [ROBOT_COLUMNS[key] for key in columns]
    rows = [[show(r) for _, show in picked] for r in robots]
    return render_table([head for head, _ in picked], rows)


def _share(value: float | None) -> str:
    """A share as a percentage, '-' when there is none."""
    return "-" if value is None else f"{100 * value:.1f}%"


def _seconds(value: float | None) -> str:
    """Seconds with one decimal, '-' when there are none."""
    return "-" if value is None else f"{value:.1f} s"


def deadlock_text(f: FleetMetrics) -> str:
    """'2 deadlocks (14.5 s, 1 unresolved)'; the time only when the cycles were timed."""
    text = f"{f.deadlocks} deadlocks"
    if f.deadlock_time_s > 0 or f.unresolved_deadlocks:
        text += f" ({f.deadlock_time_s:.1f} s, {f.unresolved_deadlocks} unresolved)"
    return text


def orders_line(f: FleetMetrics) -> str:
    """The order stream's figures on one line: released, done, throughput, service time,
    utilisation, wait share and the longest an order waited while a robot was idle."""
    return (
        f"orders: {f.orders_released} released, {f.orders_done} done "
        f"({f.throughput_per_hour:.0f}/h), service median {_seconds(f.service_median_s)}, "
        f"p95 {_seconds(f.service_p95_s)}, utilisation {_share(f.utilisation)}, "
        f"wait share {_share(f.wait_share)}, longest idle wait "
        f"{_seconds(f.idle_while_waiting_s)}"
    )


#: A note lists this many of the live summary's differences (a fleet can have hundreds).
NOTE_ITEMS = 6


def fleet_line(f: FleetMetrics, with_rate: bool = True) -> str:
    """The fleet's figures on one line, and the orders' on a second when the episode had
    an order stream; ``with_rate`` adds the share of robots that arrived."""
    rate = f" ({100 * f.arrival_rate:.0f}%)" if with_rate else ""
    if f.lifelong:
        line = (
            f"fleet: {f.robots} robots over {f.duration_s:.0f} s, {f.tasks_done} stops, "
            f"{f.collisions} collisions, {deadlock_text(f)}, {f.interventions} safety "
            "interventions"
        )
        return line + "\n" + orders_line(f)
    line = (
        f"fleet: {f.arrived}/{f.robots} arrived{rate}, makespan {f.makespan_s:.2f} s, "
        f"sum of costs {f.sum_of_costs_s:.2f} s, {f.tasks_done} tasks "
        f"({f.tasks_per_hour:.0f}/h), {f.collisions} collisions, {deadlock_text(f)}, "
        f"{f.interventions} safety interventions"
    )
    return line


def planner_label(planners: dict[str, Any]) -> str:
    """'global / local' for a fleet that runs one pair, else every distinct pair."""
    pairs = sorted({f"{p.get('global', '?')} / {p.get('local', '?')}" for p in planners.values()})
    return ", ".join(pairs) if pairs else "planners unknown"


def to_text(a: Analysis) -> str:
    """The tables of one log: motion and safety, then goals and planning, then the fleet."""
    seed = "seed ?" if a.seed is None else f"seed {a.seed}"
    lines = [
        f"{a.log}: {a.scenario or 'unnamed scenario'} ({seed}), "
        f"{planner_label(dict(a.planners))}, {a.fleet.duration_s:.2f} s simulated"
    ]
    if a.truncated:
        at = "?" if a.truncated_at_s is None else f"{a.truncated_at_s:.2f} s"
        lines.append(
            f"truncated at t = {at}: the run was cut off; robots without an ending "
            "are 'running' and the figures cover what the log holds"
        )
    lines.append(robot_table(a.robots))
    head2 = [
        "robot",
        "task times (s)",
        "global plan ms: median / p99 / max (calls)",
        "local plan ms: median / p99 / max (calls)",
    ]
    rows2 = [
        [
            r.robot,
            ", ".join(f"{t:.2f}" for t in r.task_times_s) or "-",
            _ms(p.global_median_s, p.global_p99_s, p.global_max_s, p.global_calls),
            _ms(p.local_median_s, p.local_p99_s, p.local_max_s, p.local_calls),
        ]
        for r, p in zip(a.robots, a.planning, strict=True)
    ]
    lines.append("")
    lines.append(render_table(head2, rows2, left=2))
    lines.append(fleet_line(a.fleet))
    if a.live_differences:
        shown, more = a.live_differences[:NOTE_ITEMS], len(a.live_differences) - NOTE_ITEMS
        lines.append(
            "note: the log's live summary differs from these figures: "
            + "; ".join(shown)
            + (f"; and {more} more (all in --json)" if more > 0 else "")
        )
    return "\n".join(lines)
