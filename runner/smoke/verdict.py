"""Judging a smoke episode's row: the default checks (robots done or orders served, no
collision, no unresolved deadlock) with a criteria file's thresholds over them."""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum

from runner.smoke.criteria import Check
from runner.smoke.plan import SmokeCase
from runner.sweep.rows import STATUS_OK, Row


class Status(StrEnum):
    """How a smoke case ended: its checks held, one missed, or its episode did not run."""

    PASS = "PASS"
    FAIL = "FAIL"
    ERROR = "ERROR"


@dataclass(frozen=True)
class Verdict:
    """A case, its row, how it ended, and each check it missed (``collisions = 2, expected
    == 0``) or the error that stopped its episode."""

    case: SmokeCase
    row: Row
    status: Status
    failures: tuple[str, ...] = ()
    error: str | None = None


def default_checks(case: SmokeCase, row: Row) -> list[Check]:
    """The checks every case gets: no collision and no unresolved deadlock; for a lifelong
    scenario an order done; for another, every robot arrived, or (when the smoke limit cut
    its own short) none stuck, so each robot arrived or was still running."""
    checks = [Check("collisions", "==", 0), Check("unresolved_deadlocks", "==", 0)]
    if case.lifelong:
        checks.append(Check("orders_done", ">", 0))
    elif case.cut_short:
        checks.append(Check("outcome_stuck", "==", 0))
    else:
        checks.append(Check("arrived", "==", float(row.get("robots") or 0)))
    return checks


def judge(case: SmokeCase, row: Row, extra: tuple[Check, ...] = ()) -> Verdict:
    """The verdict of one row: ERROR when its episode did not run to its end, else FAIL
    with each check missed (a criteria threshold replaces the default on its metric)."""
    if row.get("status") != STATUS_OK:
        return Verdict(case, row, Status.ERROR, error=str(row.get("error")))
    chosen = {c.metric for c in extra}
    checks = [c for c in default_checks(case, row) if c.metric not in chosen] + list(extra)
    failures = tuple(
        c.describe(row.get(c.metric)) for c in checks if not c.passes(row.get(c.metric))
    )
    return Verdict(case, row, Status.FAIL if failures else Status.PASS, failures)
