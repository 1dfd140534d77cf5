"""A log message's bytes: compact JSON, the same bytes for the same message.

orjson, as measured in bench/log_writers.py: 13 us for a 50-transform /tf where stdlib json
takes 210 us. It writes a NaN or inf that got past the builders as null.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import orjson

Message = dict[str, Any]
"""A message as the builders make it and the reader returns it: a JSON object."""


def encode(message: Mapping[str, Any]) -> bytes:
    """Compact UTF-8 JSON by orjson; the same message always gives the same bytes."""
    return orjson.dumps(message, option=orjson.OPT_SERIALIZE_NUMPY)


def decode(data: bytes) -> Message:
    """A message dict from its JSON bytes."""
    return orjson.loads(data)
