"""Typed readers for scenario values that collect problems instead of stopping at the first.

Each reader takes the value at a key path, checks its type and range, and returns the
converted value, or ``None`` after recording one :class:`Problem` for that path.
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Callable, Collection, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TypeVar

from worlds.errors import AisleError
from worlds.limits import MAX_PLANNER_PARAM
from worlds.yaml_lines import KeyPath, YamlDocument, format_path

T = TypeVar("T")


@dataclass(frozen=True)
class Bound:
    """The closed range [low, high] of one number, and where a limit comes from if not fixed."""

    low: float
    high: float
    note: str = ""


@dataclass(frozen=True)
class Problem:
    """One thing wrong with a scenario file, at a line and key path."""

    file: str
    line: int
    path: KeyPath
    message: str
    #: Where the value came from when not the file: ``--set KEY`` (with the key path inside
    #: it, when deeper), which the message names instead of the line.
    origin: str = ""

    def __str__(self) -> str:
        if self.origin:
            return f"{self.file} {self.origin}: {self.message}"
        return f"{self.file}:{self.line} {format_path(self.path)}: {self.message}"


class ScenarioError(AisleError):
    """Every problem found in one scenario file, in line order; ``str()`` is a line each."""

    def __init__(self, problems: list[Problem]) -> None:
        self.problems = sorted(problems, key=lambda p: p.line)
        super().__init__("\n".join(str(p) for p in self.problems))


def _finite(value: int | float) -> float | None:
    """The value as a finite float, or None (NaN, infinity, or an integer past float range)."""
    try:
        number = float(value)
    except OverflowError:
        return None
    return number if math.isfinite(number) else None


def _shown(value: object) -> str:
    """A value as a problem message quotes it: huge integers shortened to their magnitude."""
    if isinstance(value, int) and not isinstance(value, bool) and abs(value) >= 10**16:
        return f"{'-' if value < 0 else ''}about 1e{len(str(abs(value))) - 1}"
    return str(value)


def _yaml_hint(value: object) -> str:
    """Why text that reads as a number is text: YAML 1.1 wants a dot and a signed exponent."""
    try:
        finite = isinstance(value, str) and math.isfinite(float(value))
    except ValueError:
        finite = False
    return f" {value!r} (YAML reads it as text: write 1.0e+3, not 1e3)" if finite else ""


def _type_name(value: object) -> str:
    """How the type of a value is named in a problem message."""
    if value is None:
        return "nothing"
    if isinstance(value, bool):
        return "true/false"
    if isinstance(value, (int, float)):
        return "a number"
    if isinstance(value, str):
        return "text"
    if isinstance(value, list):
        return "a list"
    if isinstance(value, dict):
        return "a mapping"
    return type(value).__name__


@dataclass
class Fields:
    """Problem collector and typed readers over one parsed scenario document."""

    file: str
    doc: YamlDocument
    base_dir: Path
    problems: list[Problem] = field(default_factory=list)

    def add(self, path: KeyPath, message: str) -> None:
        """Record a problem at ``path`` (its line comes from the document, or the
        ``--set`` flag that gave the value)."""
        origin = ""
        overridden = self.doc.override_of(path)
        if overridden is not None:
            at, key = overridden
            inner = "" if at == path else f" ({format_path(path)})"
            origin = f"--set {key}{inner}"
        self.problems.append(Problem(self.file, self.doc.line(path), path, message, origin))

    def mapping(
        self,
        path: KeyPath,
        value: object,
        allowed: Collection[str],
        required: Collection[str] = (),
    ) -> dict[str, object] | None:
        """A mapping with only ``allowed`` keys and all ``required`` ones."""
        if not isinstance(value, dict):
            self.add(path, f"expected a mapping, got {_type_name(value)}")
            return None
        for key in value:
            if key not in allowed:
                near = difflib.get_close_matches(key, list(allowed), n=1)
                hint = f" (did you mean '{near[0]}'?)" if near else ""
                self.add((*path, key), f"unknown key{hint}")
        for key in required:
            if key not in value:
                self.add(path, f"missing required key '{key}'")
        return value

    def sequence(self, path: KeyPath, value: object, min_len: int = 0) -> list[object] | None:
        """A list of at least ``min_len`` items."""
        if not isinstance(value, list):
            self.add(path, f"expected a list, got {_type_name(value)}")
            return None
        if len(value) < min_len:
            self.add(path, f"expected at least {min_len} item{'s' if min_len != 1 else ''}")
            return None
        return value

    def number(
        self,
        path: KeyPath,
        value: object,
        low: float | None = None,
        high: float | None = None,
        note: str = "",
    ) -> float | None:
        """A finite number in [low, high].

        ``note`` says where a bound comes from, in the message of a value beyond it.
        """
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            self.add(path, f"expected a number, got {_type_name(value)}{_yaml_hint(value)}")
            return None
        number = _finite(value)
        if number is None:
            self.add(path, f"expected a finite number, got {_shown(value)}")
            return None
        why = f" ({note})" if note else ""
        if low is not None and number < low:
            self.add(path, f"must be >= {low:g}{why}, got {_shown(value)}")
            return None
        if high is not None and number > high:
            self.add(path, f"must be <= {high:g}{why}, got {_shown(value)}")
            return None
        return number

    def integer(
        self, path: KeyPath, value: object, low: int | None = None, high: int | None = None
    ) -> int | None:
        """A whole number in [low, high]."""
        whole = value
        if isinstance(value, float) and math.isfinite(value) and value.is_integer():
            whole = int(value)
        if isinstance(whole, bool) or not isinstance(whole, int):
            self.add(path, f"expected a whole number, got {_type_name(value)}")
            return None
        if low is not None and whole < low:
            self.add(path, f"must be >= {low}, got {_shown(value)}")
            return None
        if high is not None and whole > high:
            self.add(path, f"must be <= {high}, got {_shown(value)}")
            return None
        return whole

    def text(
        self, path: KeyPath, value: object, choices: Collection[str] | None = None
    ) -> str | None:
        """Non-empty text, optionally one of ``choices``."""
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            value = str(value)
        if not isinstance(value, str) or not value.strip():
            self.add(path, f"expected a name, got {_type_name(value)}")
            return None
        if choices is not None and value not in choices:
            near = difflib.get_close_matches(value, list(choices), n=1)
            hint = f" (did you mean '{near[0]}'?)" if near else ""
            self.add(path, f"unknown value {value!r}{hint}; expected one of {', '.join(choices)}")
            return None
        return value

    def boolean(self, path: KeyPath, value: object) -> bool | None:
        """true or false."""
        if not isinstance(value, bool):
            self.add(path, f"expected true or false, got {_type_name(value)}")
            return None
        return value

    def vector(
        self,
        path: KeyPath,
        value: object,
        bounds: Sequence[Bound],
        lengths: Collection[int] | None = None,
    ) -> tuple[float, ...] | None:
        """A list of numbers, item ``i`` within ``bounds[i]``; ``lengths`` defaults to all."""
        items = self.sequence(path, value)
        if items is None:
            return None
        allowed = lengths or (len(bounds),)
        if len(items) not in allowed:
            sizes = " or ".join(str(n) for n in sorted(allowed))
            self.add(path, f"expected {sizes} numbers, got {len(items)}")
            return None
        out = [
            self.number((*path, i), v, b.low, b.high, note=b.note)
            for i, (v, b) in enumerate(zip(items, bounds, strict=False))
        ]
        if any(v is None for v in out):
            return None
        return tuple(float(v) for v in out if v is not None)

    def params(self, path: KeyPath, value: object) -> dict[str, object] | None:
        """Planner parameters: a mapping of names to plain values, every number bounded."""
        if value is None:
            return {}
        if not isinstance(value, dict):
            self.add(path, f"expected a mapping of parameters, got {_type_name(value)}")
            return None
        before = len(self.problems)
        self._param_numbers(path, value)
        return dict(value) if len(self.problems) == before else None

    def _param_numbers(self, path: KeyPath, value: object) -> None:
        """Check every number inside a parameter value, however nested."""
        if isinstance(value, dict):
            for key, item in value.items():
                self._param_numbers((*path, key), item)
        elif isinstance(value, list):
            for i, item in enumerate(value):
                self._param_numbers((*path, i), item)
        elif isinstance(value, (int, float)) and not isinstance(value, bool):
            self.number(path, value, -MAX_PLANNER_PARAM, MAX_PLANNER_PARAM)

    def file_path(self, path: KeyPath, value: object) -> Path | None:
        """A file path, relative to the scenario file's folder unless absolute."""
        name = self.text(path, value)
        if name is None:
            return None
        p = Path(name)
        return p if p.is_absolute() else self.base_dir / p


def unique_names(fields: Fields, items: Mapping[KeyPath, str], what: str) -> None:
    """Report every repeated name among ``items`` (key path -> name)."""
    seen: dict[str, KeyPath] = {}
    for path, name in items.items():
        if name in seen:
            fields.add(path, f"duplicate {what} {name!r} (first at {format_path(seen[name])})")
        else:
            seen[name] = path


def parse_entries(
    fields: Fields,
    top: Mapping[str, object],
    key: str,
    read: Callable[[Fields, KeyPath, object], T | None],
    min_len: int = 0,
    limit: int | None = None,
) -> dict[int, T]:
    """Each entry of the top-level list ``key`` that ``read`` accepts, by its index.

    An absent key gives nothing; more than ``limit`` entries is one problem and nothing.
    """
    if key not in top:
        return {}
    items = fields.sequence((key,), top[key], min_len) or []
    if limit is not None and len(items) > limit:
        fields.add((key,), f"{len(items)} {key}; at most {limit} are supported")
        return {}
    entries: dict[int, T] = {}
    for i, item in enumerate(items):
        entry = read(fields, (key, i), item)
        if entry is not None:
            entries[i] = entry
    return entries
