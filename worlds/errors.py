"""The one exception family of Aisle: misuse and bad input, turned into one line by the CLI."""

from __future__ import annotations


class AisleError(Exception):
    """Base of every error Aisle raises on purpose; the CLI prints it as one line, exit 2."""


class MapError(AisleError):
    """A map file is missing, unreadable or malformed."""
