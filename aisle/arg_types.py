"""Argument types of the command line: each turns bad text into one clear argparse error.

Every number is finite and within a range of :mod:`worlds.limits`, which the error names.
"""

from __future__ import annotations

import argparse
import math
import os
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

from worlds.errors import AisleError
from worlds.limits import MAX_EPISODE_S, MAX_GRID_CELLS, MAX_SEED, MIN_EPISODE_S
from worlds.yaml_lines import YamlSyntaxError, parse_yaml


def xy_cells(text: str) -> tuple[int, int]:
    """``X,Y``: two whole numbers in 0..MAX_GRID_CELLS - 1 (map cell coordinates)."""
    parts = text.split(",")
    try:
        if len(parts) == 2:
            x, y = int(parts[0]), int(parts[1])
            if 0 <= x < MAX_GRID_CELLS and 0 <= y < MAX_GRID_CELLS:
                return x, y
    except ValueError:
        pass
    raise argparse.ArgumentTypeError(
        f"expected X,Y (two whole numbers from 0 to {MAX_GRID_CELLS - 1}), got {text!r}"
    )


@dataclass(frozen=True)
class InRange:
    """An argument type: a finite number in [low, high], a whole one when ``whole``."""

    low: float
    high: float
    whole: bool = False

    def __call__(self, text: str) -> float:
        """The number, or an argparse error that gives the range."""
        try:
            value: float = int(text) if self.whole else float(text)
        except ValueError:
            value = math.nan
        if not self.low <= value <= self.high:
            what = "a whole number" if self.whole else "a number"
            raise argparse.ArgumentTypeError(
                f"expected {what} from {self._show(self.low)} to {self._show(self.high)}, "
                f"got {text!r}"
            )
        return value

    def _show(self, bound: float) -> str:
        """A bound as the error message gives it: whole numbers in full."""
        return str(int(bound)) if self.whole else f"{bound:g}"


def param_assignment(text: str) -> tuple[str, object]:
    """``NAME=VALUE``: a planner parameter, the value read as YAML (``0.5``, ``true``)."""
    name, sep, raw = text.partition("=")
    name = name.strip()
    if not sep or not name:
        raise argparse.ArgumentTypeError(f"expected NAME=VALUE, e.g. turn_cost=0.5, got {text!r}")
    try:
        value = parse_yaml(raw).value
    except YamlSyntaxError:
        raise argparse.ArgumentTypeError(f"{name}: the value {raw!r} is not valid YAML") from None
    return name, value


#: The episode seed of `aisle run` and `aisle local`.
seed_number = InRange(0, MAX_SEED, whole=True)
#: A sim-time limit in seconds, as a scenario's ``episode.max_time``.
episode_seconds = InRange(MIN_EPISODE_S, MAX_EPISODE_S)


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


#: Most worker processes one command may ask for.
MAX_WORKERS = 256


def add_workers_flag(parser: argparse.ArgumentParser, cores: int, note: str = "") -> None:
    """``--workers N``, 1 to :data:`MAX_WORKERS` (default None: ``cores``, said in the help);
    ``note`` is added to the help."""
    parser.add_argument(
        "--workers",
        type=InRange(1, MAX_WORKERS, whole=True),
        default=None,
        metavar="N",
        help=f"worker processes (default: the machine's cores, {cores} here{note})",
    )
