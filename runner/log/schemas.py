"""Aisle's own JSON message schemas (``aisle.*``): what analysis reads back from a log. The
fleet state's schema is protobuf, in :mod:`runner.log.proto`."""

from __future__ import annotations

from planners.episode_metrics import OUTCOMES
from runner.log.schema_parts import (
    Schema,
    array_schema,
    maybe_number,
    numbers,
    object_schema,
    strings,
    time_schema,
    typed,
)
from runner.log.topics import EVENT_KINDS, TIMING_KINDS

_SCALAR: Schema = {"type": ["number", "integer", "string", "boolean", "null"]}


def _event() -> Schema:
    """``aisle.Event``: one thing that happened to a robot or the fleet."""
    return object_schema(
        "aisle.Event",
        "Something that happened to a robot or the fleet",
        {
            "timestamp": time_schema("Simulation time of the event"),
            "kind": typed("string", "Event kind", enum=list(EVENT_KINDS)),
            "robot": typed("string", "Robot id, empty for fleet events"),
            "time": typed("number", "Simulation time, s"),
            "x": maybe_number("Where, m (null for fleet events)"),
            "y": maybe_number("Where, m (null for fleet events)"),
            "detail": {"type": "object", "description": "Kind-specific details"},
        },
    )


def _timing() -> Schema:
    """``aisle.Timing``: the wall times of one tick's planning calls."""
    return object_schema(
        "aisle.Timing",
        "Wall-clock times of the planning calls of one tick, one per listed robot (the "
        "only wall-clock values in a log)",
        {
            "timestamp": time_schema("Simulation time of the calls"),
            "kind": typed("string", "Planner layer", enum=list(TIMING_KINDS)),
            "robots": strings("Robot id of each call"),
            "seconds": numbers("Wall-clock seconds each call spent planning"),
        },
    )


def _robot_metrics() -> Schema:
    """One robot's metrics in ``aisle.Summary``: any further scalar or list field is allowed."""
    return {
        "title": "aisle.RobotMetrics",
        "description": "One robot's metrics as the runner measured them live "
        "(planners.episode_metrics.RobotMetrics; null for a non-finite number)",
        "type": "object",
        "properties": {
            "robot": typed("string", "Robot id"),
            "outcome": typed("string", "One of " + ", ".join(OUTCOMES), enum=list(OUTCOMES)),
            "task_times_s": numbers("Sim time each task was done, s"),
        },
        "required": ["robot", "outcome"],
        "additionalProperties": {"anyOf": [_SCALAR, {"type": "array"}]},
    }


def _fleet_metrics() -> Schema:
    """The fleet's metrics in ``aisle.Summary``: the lifelong fleet's figures are named (a
    log written before them lacks them); any further scalar field is allowed."""
    count, share = ["integer"], ["number", "null"]
    return {
        "title": "aisle.FleetMetrics",
        "description": "Fleet-wide figures as the runner measured them live "
        "(planners.episode_metrics.FleetMetrics; null for a figure an episode does not "
        "have, e.g. service times without orders)",
        "type": "object",
        "properties": {
            "makespan_s": maybe_number("When the last robot arrived (the episode's length "
                                       "when any did not), s"),
            "deadlocks": typed(count, "Deadlock cycles, by cycle id"),
            "orders_released": typed(count, "Orders released"),
            "orders_done": typed(count, "Orders dropped at their drop station"),
            "throughput_per_hour": maybe_number("orders_done * 3600 / duration_s"),
            "service_median_s": maybe_number("Median release-to-drop time of done orders, s"),
            "service_p95_s": maybe_number("95th percentile of the release-to-drop time, s"),
            "utilisation": typed(share, "Time holding an order / (robots x duration)"),
            "wait_share": typed(share, "Share of robot-ticks with an order at |v| < 0.05 m/s"),
            "deadlock_time_s": maybe_number("Seconds in deadlock cycles, unresolved ones to "
                                            "the end"),
            "unresolved_deadlocks": typed(count, "Deadlock cycles never resolved"),
            "idle_while_waiting_s": maybe_number("Longest stretch in which an order waited "
                                                 "for a robot while a robot held none, s"),
        },
        "additionalProperties": _SCALAR,
    }  # fmt: skip


def _summary() -> Schema:
    """``aisle.Summary``: the episode's metrics, written once at its end."""
    return object_schema(
        "aisle.Summary",
        "The final summary of an episode",
        {
            "timestamp": time_schema("Simulation time at the end of the episode"),
            "interrupted": typed("boolean", "Whether the run stopped before its end"),
            "robots": array_schema(_robot_metrics(), "One outcome per robot"),
            "fleet": _fleet_metrics(),
        },
    )


def aisle_schemas() -> dict[str, Schema]:
    """Aisle's own message schemas, by schema name."""
    schemas = [_event(), _timing(), _summary()]
    return {schema["title"]: schema for schema in schemas}
