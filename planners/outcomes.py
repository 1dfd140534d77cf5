"""The words an episode is told in, defined once: how a robot ends, and what can happen to it.

Runner, log and analysis all use these; as ``StrEnum`` members they are plain strings in the
log's JSON, so older logs read back unchanged.
"""

from __future__ import annotations

from enum import StrEnum


class Outcome(StrEnum):
    """How a robot's run ends; only ``REACHED`` counts as an arrival."""

    REACHED = "reached"
    COLLIDED = "collided"
    STUCK = "stuck"
    TIMEOUT = "timeout"


#: The state of a robot that has not ended (a mode in the log, never an outcome).
RUNNING = "running"

#: Every outcome, in the order tables list them.
OUTCOMES: tuple[Outcome, ...] = tuple(Outcome)


class EventKind(StrEnum):
    """Everything a robot's run can log: the local planners' events, then the episode's."""

    LOCAL_MINIMUM = "local_minimum"
    ANNEALING_STARTED = "annealing_started"
    ANNEALING_ESCAPED = "annealing_escaped"
    ANNEALING_FAILED = "annealing_failed"
    VIRTUAL_TARGET_SET = "virtual_target_set"
    VIRTUAL_TARGET_RELEASED = "virtual_target_released"
    GOAL_REACHED = "goal_reached"
    GAVE_UP = "gave_up"
    PLAN = "plan"
    REPLAN = "replan"
    STALLED = "stalled"
    COLLISION = "collision"
    STUCK = "stuck"
    TASK_DONE = "task_done"
    TIMEOUT = "timeout"
    DEADLOCK = "deadlock"
    SAFETY_SLOW = "safety_slow"
    SAFETY_STOP = "safety_stop"


#: The safety layer's interventions: a command slowed, or stopped, before it could lead to
#: contact.
SAFETY_EVENTS: frozenset[EventKind] = frozenset({EventKind.SAFETY_SLOW, EventKind.SAFETY_STOP})

#: The kinds a local planner may emit from its ``step``.
LOCAL_EVENT_KINDS: tuple[EventKind, ...] = (
    EventKind.LOCAL_MINIMUM,
    EventKind.ANNEALING_STARTED,
    EventKind.ANNEALING_ESCAPED,
    EventKind.ANNEALING_FAILED,
    EventKind.VIRTUAL_TARGET_SET,
    EventKind.VIRTUAL_TARGET_RELEASED,
    EventKind.GOAL_REACHED,
    EventKind.GAVE_UP,
)

#: The event that ends a robot, and the outcome it ends with.
ENDINGS: dict[EventKind, Outcome] = {
    EventKind.GOAL_REACHED: Outcome.REACHED,
    EventKind.COLLISION: Outcome.COLLIDED,
    EventKind.STUCK: Outcome.STUCK,
    EventKind.TIMEOUT: Outcome.TIMEOUT,
}

#: Kinds a person reading the log should notice (Foxglove shows them as warnings).
WARNING_EVENTS: frozenset[EventKind] = frozenset(
    {
        EventKind.STALLED,
        EventKind.ANNEALING_FAILED,
        EventKind.COLLISION,
        EventKind.STUCK,
        EventKind.GAVE_UP,
        EventKind.TIMEOUT,
        EventKind.DEADLOCK,
    }
)
