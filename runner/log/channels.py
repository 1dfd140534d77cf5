"""Each topic's channel: its schema and encodings, as the recorder registers them: JSON for
every topic but /aisle/state, which is protobuf (:mod:`runner.log.proto`)."""

from __future__ import annotations

import json
import re
from dataclasses import dataclass

from mcap.well_known import MessageEncoding, SchemaEncoding

from runner.log import proto
from runner.log.foxglove import foxglove_schemas
from runner.log.schemas import aisle_schemas
from runner.log.topics import (
    EVENTS,
    EVENTS_LOG,
    ROBOT_PATH,
    ROBOT_POSE,
    ROBOT_SCAN,
    SCENE,
    STATE,
    SUMMARY,
    TF,
    TIMING,
)


@dataclass(frozen=True)
class TopicSpec:
    """One channel layout: a topic (``{robot}`` stands for a robot id) and its schema."""

    topic: str
    schema_name: str
    schema_data: bytes
    message_encoding: str = MessageEncoding.JSON
    schema_encoding: str = SchemaEncoding.JSONSchema


LAYOUT: dict[str, str] = {
    TF: "foxglove.FrameTransforms",
    SCENE: "foxglove.SceneUpdate",
    EVENTS_LOG: "foxglove.Log",
    ROBOT_POSE: "foxglove.PoseInFrame",
    ROBOT_PATH: "foxglove.PosesInFrame",
    ROBOT_SCAN: "foxglove.LaserScan",
    STATE: proto.SCHEMA_NAME,
    EVENTS: "aisle.Event",
    TIMING: "aisle.Timing",
    SUMMARY: "aisle.Summary",
}
"""The schema name of every topic or topic pattern of an Aisle log."""


def _specs() -> dict[str, TopicSpec]:
    """Every topic of an Aisle log with its schema: compact JSON Schema bytes, or for the
    fleet state protobuf's FileDescriptorSet."""
    schemas = {**foxglove_schemas(), **aisle_schemas()}
    specs = {
        topic: TopicSpec(topic, name, json.dumps(schemas[name], separators=(",", ":")).encode())
        for topic, name in LAYOUT.items()
        if name in schemas
    }
    specs[STATE] = TopicSpec(
        STATE,
        proto.SCHEMA_NAME,
        proto.fleet_state_schema(),
        MessageEncoding.Protobuf,
        SchemaEncoding.Protobuf,
    )
    return specs


TOPICS: dict[str, TopicSpec] = _specs()
_ROBOT_TOPIC = re.compile(r"/robots/([^/]+)/(pose|path|scan)")


def topic_spec(topic: str) -> TopicSpec:
    """The layout of a concrete topic such as ``/tf`` or ``/robots/r1/scan``."""
    spec = TOPICS.get(topic)
    if spec is not None and "{" not in topic:
        return spec
    match = _ROBOT_TOPIC.fullmatch(topic)
    if match is None:
        raise ValueError(f"unknown log topic {topic!r}")
    return TOPICS["/robots/{robot}/" + match.group(2)]
