"""The deadlock watch: cycles of the wait-for graph and robots without progress."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from planners.coordination.waitfor import CYCLE_MIN_S, NO_PROGRESS_S, DeadlockWatch, cycles
from planners.outcomes import EventKind


def _brute_cycles(w: list[int]) -> set[tuple[int, ...]]:
    out = set()
    for s in range(len(w)):
        seen, v = [], s
        while 0 <= v < len(w) and v not in seen:
            seen.append(v)
            v = w[v]
        if v == s:
            k = seen.index(min(seen))
            out.add(tuple(seen[k:] + seen[:k]))
    return out


@given(st.lists(st.integers(-1, 9), min_size=1, max_size=10))
@settings(max_examples=200, deadline=None)
def test_cycles_are_every_cycle_of_the_graph(w) -> None:
    w = [v if v < len(w) else -1 for v in w]
    assert set(cycles(np.array(w))) == _brute_cycles(w)


def test_a_lasting_cycle_is_reported_once_then_resolved_with_its_duration() -> None:
    ids = ["a", "b", "c"]
    watch = DeadlockWatch(3, ids)
    xy = np.zeros((3, 2))
    busy = np.ones(3, dtype=bool)
    loop = np.array([1, 0, -1])
    events = []
    for k in range(40):
        t = k * 0.05
        events += watch.update(t, loop, ["pibt"] * 3, xy + np.array([[k * 0.01, 0.0]] * 3), busy)
    found = [e for e in events if e.kind == EventKind.DEADLOCK]
    assert {e.robot for e in found} == {0, 1}
    assert found[0].detail["members"] == "a,b"
    assert watch.deadlocks == 1 and watch.unresolved() == 1
    t_end = 40 * 0.05
    out = watch.update(t_end, np.array([-1, -1, -1]), ["pibt"] * 3, xy, busy)
    resolved = [e for e in out if e.kind == EventKind.DEADLOCK_RESOLVED]
    assert len(resolved) == 2
    assert abs(resolved[0].detail["duration_s"] - t_end) < 1e-9
    assert watch.unresolved() == 0


def test_a_short_cycle_is_robots_passing_not_a_deadlock() -> None:
    watch = DeadlockWatch(2, ["a", "b"])
    xy, busy = np.zeros((2, 2)), np.ones(2, dtype=bool)
    ticks = int(CYCLE_MIN_S / 0.05) - 2
    for k in range(ticks):
        watch.update(k * 0.05, np.array([1, 0]), ["safety"] * 2, xy + k * 0.05, busy)
    watch.update(ticks * 0.05, np.array([-1, -1]), ["safety"] * 2, xy, busy)
    assert watch.deadlocks == 0


def test_a_robot_with_work_that_does_not_move_is_reported_and_its_recovery_too() -> None:
    watch = DeadlockWatch(2, ["a", "b"])
    busy = np.array([True, False])
    xy = np.zeros((2, 2))
    events = []
    for k in range(int(NO_PROGRESS_S / 0.5) + 2):
        events += watch.update(k * 0.5, np.array([-1, -1]), ["none"] * 2, xy, busy)
    stuck = [e for e in events if e.kind == EventKind.NO_PROGRESS]
    assert [e.robot for e in stuck] == [0]
    moved = xy + np.array([[1.0, 0.0], [0.0, 0.0]])
    out = watch.update(30.0, np.array([-1, -1]), ["none"] * 2, moved, busy)
    assert [e.kind for e in out] == [EventKind.PROGRESS_RESUMED]
    assert out[0].detail["duration_s"] == 30.0
