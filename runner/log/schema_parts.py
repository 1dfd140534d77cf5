"""The JSON Schema pieces Foxglove's and Aisle's message schemas are built of."""

from __future__ import annotations

from typing import Any

Schema = dict[str, Any]
"""A JSON Schema, or a part of one."""


def typed(kind: str | list[str], description: str, **extra: Any) -> Schema:
    """A scalar property, as Foxglove's generated schemas write it."""
    return {"type": kind, "description": description, **extra}


def object_schema(title: str, description: str, properties: Schema) -> Schema:
    """An object whose every property is required, like Foxglove's generated schemas."""
    return {
        "title": title,
        "description": description,
        "type": "object",
        "properties": properties,
        "required": list(properties),
    }


def array_schema(items: Schema, description: str) -> Schema:
    """An array property."""
    return {"type": "array", "items": items, "description": description}


def time_schema(description: str) -> Schema:
    """Foxglove's ``time``: seconds and nanoseconds."""
    return {
        "type": "object",
        "title": "time",
        "properties": {
            "sec": {"type": "integer", "minimum": 0},
            "nsec": {"type": "integer", "minimum": 0, "maximum": 999999999},
        },
        "description": description,
    }


def numbers(description: str) -> Schema:
    """A list of numbers, one per robot or obstacle; null where a value is not finite."""
    return array_schema({"type": ["number", "null"]}, description)


def strings(description: str) -> Schema:
    """A list of strings."""
    return array_schema({"type": "string"}, description)


def maybe_number(description: str) -> Schema:
    """A number that is null when not finite or not known."""
    return typed(["number", "null"], description)
