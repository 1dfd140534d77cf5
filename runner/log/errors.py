"""What goes wrong with a log file, each error naming the file."""

from __future__ import annotations

from worlds.errors import AisleError


class LogError(AisleError):
    """A log that cannot be written or read; the message names the file."""


class CorruptLogError(LogError):
    """An MCAP file damaged somewhere other than at its end, or with undecodable messages."""


class ForeignLogError(LogError):
    """A file that is not MCAP, or an MCAP file that Aisle did not write."""
