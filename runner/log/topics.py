"""The names in an Aisle log: topics, per-robot topics, kinds, frames, metadata, attachments."""

from __future__ import annotations

from planners.outcomes import EventKind

SCHEMA_VERSION = "4"
"""Version of this log layout, stored in the ``aisle`` metadata record; readers check it."""

PROFILE = ""
"""MCAP header profile: none of the well-known ones, as Aisle's log mixes JSON and protobuf."""

METADATA_NAME = "aisle"
"""The metadata record of the run: schema version, seed, scenario, planners, versions."""

SCENARIO_ATTACHMENT = "scenario.yaml"
SCENARIO_MEDIA_TYPE = "application/yaml"

WORLD_FRAME = "world"
"""The fixed frame; each robot and moving obstacle has a frame named by its id."""

TF = "/tf"
SCENE = "/scene"
EVENTS_LOG = "/events/log"
STATE = "/aisle/state"
EVENTS = "/aisle/events"
TIMING = "/aisle/timing"
SUMMARY = "/aisle/summary"
ROBOT_POSE = "/robots/{robot}/pose"
ROBOT_PATH = "/robots/{robot}/path"
ROBOT_SCAN = "/robots/{robot}/scan"

#: Every kind an /aisle/events message may have: the local planners' and the episode's.
EVENT_KINDS: tuple[str, ...] = tuple(EventKind)
#: The planner layers whose wall times /aisle/timing holds.
TIMING_KINDS: tuple[str, ...] = ("global", "local")


def _robot_topic(pattern: str, robot_id: str) -> str:
    """A per-robot topic; ids may not be empty or hold '/'."""
    if not robot_id or "/" in robot_id:
        raise ValueError(f"robot id {robot_id!r} cannot name a topic")
    return pattern.format(robot=robot_id)


def pose_topic(robot_id: str) -> str:
    """``/robots/<id>/pose``."""
    return _robot_topic(ROBOT_POSE, robot_id)


def path_topic(robot_id: str) -> str:
    """``/robots/<id>/path``."""
    return _robot_topic(ROBOT_PATH, robot_id)


def scan_topic(robot_id: str) -> str:
    """``/robots/<id>/scan``."""
    return _robot_topic(ROBOT_SCAN, robot_id)
