"""Argument types of the command line: each turns bad text into one clear argparse error."""

from __future__ import annotations

import argparse
import math
import os
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from worlds.errors import AisleError


def xy_cells(text: str) -> tuple[int, int]:
    """``X,Y``: two integers (map cell coordinates)."""
    parts = text.split(",")
    try:
        if len(parts) == 2:
            return int(parts[0]), int(parts[1])
    except ValueError:
        pass
    raise argparse.ArgumentTypeError(f"expected X,Y (two integers), got {text!r}")


def _number(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"expected a finite number, got {text!r}")
    return value


def non_negative_number(text: str) -> float:
    """A finite number >= 0."""
    value = _number(text)
    if value < 0:
        raise argparse.ArgumentTypeError(f"expected a number >= 0, got {text!r}")
    return value


def positive_number(text: str) -> float:
    """A finite number > 0."""
    value = _number(text)
    if value <= 0:
        raise argparse.ArgumentTypeError(f"expected a number > 0, got {text!r}")
    return value


def positive_int(text: str) -> int:
    """A whole number >= 1."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected a number >= 1, got {text!r}")
    return value


def check_writable(path: Path, flag: str) -> None:
    """Fail before any long work when ``path`` cannot be written (its folder is made)."""
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise AisleError(f"{flag} {path}: cannot write ({exc.strerror})") from None
    if path.is_dir() or not os.access(path.parent, os.W_OK):
        raise AisleError(f"{flag} {path}: cannot write (not a writable file path)")


@contextmanager
def writing(path: Path, flag: str) -> Iterator[None]:
    """Turn an OSError while writing ``path`` into one AisleError line that names ``flag``."""
    try:
        yield
    except OSError as exc:
        raise AisleError(f"{flag} {path}: cannot write ({exc.strerror})") from None
