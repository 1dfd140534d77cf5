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
    #: A robot of a lifelong episode (orders) still working when the shift ended.
    SHIFT_END = "shift_end"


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
    #: A wait-for cycle (or a robot without progress) ended: its members move again.
    DEADLOCK_RESOLVED = "deadlock_resolved"
    #: A robot with work made no progress for longer than the threshold, and when it did.
    NO_PROGRESS = "no_progress"
    PROGRESS_RESUMED = "progress_resumed"
    #: The order stream: released (a fleet event), given to a robot, picked, dropped.
    ORDER_RELEASED = "order_released"
    ORDER_ASSIGNED = "order_assigned"
    ORDER_PICKED = "order_picked"
    ORDER_DONE = "order_done"
    #: The shift (a lifelong episode's time limit) ended with the robot still working.
    SHIFT_END = "shift_end"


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
    EventKind.SHIFT_END: Outcome.SHIFT_END,
}

#: The ``robot`` of an event that belongs to the fleet, not one robot (an order released).
FLEET_EVENT = ""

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
        EventKind.NO_PROGRESS,
    }
)
