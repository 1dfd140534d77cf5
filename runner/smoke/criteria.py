"""Pass criteria: thresholds such as ``makespan_s: "<= 30"`` on a row's fleet metrics, and
the criteria file that sets them per scenario (every problem one ``FILE:LINE key: ...``)."""

from __future__ import annotations

import difflib
import math
import operator
import re
from collections.abc import Callable, Collection
from dataclasses import dataclass
from pathlib import Path

from runner.sweep.rows import FLEET_COLUMNS
from worlds.errors import AisleError
from worlds.scenario_fields import Fields, ScenarioError
from worlds.scenario_file import read_document

#: The comparisons a threshold may use, longest first so ``>=`` is not read as ``>``.
OPERATORS: dict[str, Callable[[float, float], bool]] = {
    ">=": operator.ge,
    "<=": operator.le,
    "==": operator.eq,
    ">": operator.gt,
    "<": operator.lt,
}
_THRESHOLD = re.compile(r"^\s*(>=|<=|==|>|<)\s*(\S+)\s*$")


class CriteriaError(AisleError):
    """Every problem of one criteria file, a ``FILE:LINE key: what is wrong`` line each."""


@dataclass(frozen=True)
class Check:
    """One threshold on one metric of a row: ``metric op value``."""

    metric: str
    op: str
    value: float

    def passes(self, actual: object) -> bool:
        """True when the row's value meets the threshold (a missing value never does)."""
        if isinstance(actual, bool) or not isinstance(actual, (int, float)):
            return False
        return OPERATORS[self.op](float(actual), self.value)

    def describe(self, actual: object) -> str:
        """How the row missed: ``collisions = 2, expected == 0``."""
        return f"{self.metric} = {_shown(actual)}, expected {self.op} {_shown(self.value)}"


def _shown(value: object) -> str:
    """A number as a person reads it (whole floats without ``.0``, None as n/a)."""
    if value is None:
        return "n/a"
    if isinstance(value, float):
        return str(int(value)) if value.is_integer() else f"{value:.4g}"
    return str(value)


def parse_threshold(metric: str, text: str) -> Check | str:
    """``">= 2000"`` as a Check on ``metric``, or why it is not one."""
    match = _THRESHOLD.match(text)
    if match is None:
        return f"expected an operator ({', '.join(OPERATORS)}) and a number, got {text!r}"
    try:
        value = float(match.group(2))
    except ValueError:
        return f"{match.group(2)!r} is not a number"
    if not math.isfinite(value):
        return f"{match.group(2)!r} is not a finite number"
    return Check(metric, match.group(1), value)


def load_criteria(path: Path, scenarios: Collection[str]) -> dict[str, tuple[Check, ...]]:
    """Each scenario's checks from a criteria file; a scenario name not in ``scenarios`` (the
    shipped ones and those of this run) or a metric not in FleetMetrics is a problem."""
    try:
        label, doc = read_document(path, "criteria file")
    except ScenarioError as exc:
        raise CriteriaError(str(exc)) from None
    f = Fields(label, doc, path.parent)
    out: dict[str, tuple[Check, ...]] = {}
    top = doc.value if doc.value is not None else {}
    if not isinstance(top, dict):
        f.add((), "expected a mapping of scenario names to metric thresholds")
        top = {}
    for name, metrics in top.items():
        if name not in scenarios:
            near = difflib.get_close_matches(name, list(scenarios), n=1)
            hint = f" (did you mean '{near[0]}'?)" if near else ""
            f.add((name,), f"no shipped scenario or scenario of this run by that name{hint}")
            continue
        table = f.mapping((name,), metrics, FLEET_COLUMNS)
        checks = []
        for metric, text in (table or {}).items():
            if metric not in FLEET_COLUMNS:
                continue
            if not isinstance(text, str):
                f.add((name, metric), f'expected a quoted threshold such as ">= 1", got {text!r}')
                continue
            check = parse_threshold(metric, text)
            if isinstance(check, str):
                f.add((name, metric), check)
            else:
                checks.append(check)
        out[name] = tuple(checks)
    if f.problems:
        raise CriteriaError("\n".join(str(p) for p in sorted(f.problems, key=lambda p: p.line)))
    return out
