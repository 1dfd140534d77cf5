"""Fleet metrics of lifelong episodes: known answers on hand-made events and ticks, and the
same figures live and recomputed from a log written through the real Recorder."""

from __future__ import annotations

import json
import math
from dataclasses import asdict
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from aisle.cli import main
from analysis.load import load
from analysis.metrics import analyse, live_differences
from analysis.report import fleet_line, to_json
from planners.episode_metrics import FleetMetrics, fleet_metrics, robot_metrics, running_samples
from planners.fleet_metrics import (
    WAIT_SPEED,
    Event,
    RobotTicks,
    deadlocks_from_events,
    holdings,
    idle_while_waiting,
    orders_from_events,
    throughput_series,
    utilisation,
    wait_positions,
    wait_share,
)
from planners.outcomes import FLEET_EVENT
from tests.fleet_log_helpers import simulate_shift, write_shift

END = 100.0
TICKS = np.arange(0.0, END + 0.5, 1.0)  # 101 ticks, dt = 1 s


def handmade_events() -> list[Event]:
    """Four orders, a resolved and an unresolved deadlock cycle and the shift's end.

    o1: released 0, a holds it 10 -> 40; o2: released 5, b holds it 5 -> 65;
    o3: released 50, a holds it from 50 to the end; o4: released 90, never assigned.
    """
    ev: list[Event] = []

    def order(kind: str, robot: str, t: float, o: str, **extra: Any) -> None:
        ev.append((kind, robot, t, {"order": o, **extra}))

    for o, t in (("o1", 0.0), ("o2", 5.0), ("o3", 50.0), ("o4", 90.0)):
        order("order_released", FLEET_EVENT, t, o, pick="pick_1", drop="drop_1")
    order("order_assigned", "a", 10.0, "o1", pick="pick_1", drop="drop_1", released_s=0.0)
    order("order_assigned", "b", 5.0, "o2", pick="pick_1", drop="drop_1", released_s=5.0)
    order("order_picked", "a", 20.0, "o1", pick="pick_1")
    order("order_picked", "b", 30.0, "o2", pick="pick_1")
    order("order_done", "a", 40.0, "o1", drop="drop_1", released_s=0.0, service_s=40.0)
    order("order_done", "b", 65.0, "o2", drop="drop_1", released_s=5.0, service_s=60.0)
    order("order_assigned", "a", 50.0, "o3", pick="pick_1", drop="drop_1", released_s=50.0)
    for robot in ("a", "b"):
        ev.append(("deadlock", robot, 70.0, {"members": "a,b", "cycle": "c1", "x": 3.0,
                                             "y": 4.0, "reason": "coordinator"}))  # fmt: skip
        ev.append(("deadlock_resolved", robot, 80.0, {"members": "a,b", "cycle": "c1",
                                                      "duration_s": 10.0}))  # fmt: skip
        ev.append(("deadlock", robot, 95.0, {"members": "a,b", "cycle": "c2", "x": 1.0,
                                             "y": 1.0, "reason": "safety"}))  # fmt: skip
        ev.append(("shift_end", robot, END, {}))
    return ev


def handmade_ticks() -> list[RobotTicks]:
    """a stands still over 20 <= t < 30, b over t < 5 and 60 <= t < 65; the last tick
    shows the outcome (not running)."""
    modes = np.array(["apf"] * (len(TICKS) - 1) + ["shift_end"], dtype=object)
    running = running_samples(modes)
    va = np.where((TICKS >= 20) & (TICKS < 30), 0.0, 1.0)
    vb = np.where((TICKS < 5) | ((TICKS >= 60) & (TICKS < 65)), 0.01, -0.8)  # |v| counts
    va[-1] = vb[-1] = 0.0
    return [
        RobotTicks("a", TICKS, TICKS * 0.1, np.zeros_like(TICKS), va, running),
        RobotTicks("b", TICKS, np.zeros_like(TICKS), TICKS * 0.2, vb, running),
    ]


def two_robots() -> list:
    """Two robots that worked until the shift ended, one slowed twice by the safety layer."""
    square = np.array([[0.0, 0.0], [1.0, 0.0]])
    events = [("safety_slow", {}), ("safety_stop", {})]
    return [
        robot_metrics("a", "shift_end", square, END, [], 0, np.ones(2), events),
        robot_metrics("b", "shift_end", square, END, [], 0, np.ones(2), []),
    ]


def test_orders_are_rebuilt_from_their_events() -> None:
    orders = {o.order: o for o in orders_from_events(handmade_events())}
    assert list(orders) == ["o1", "o2", "o3", "o4"]
    o1, o3, o4 = orders["o1"], orders["o3"], orders["o4"]
    assert (o1.robot, o1.assigned_s, o1.picked_s, o1.done_s) == ("a", 10.0, 20.0, 40.0)
    assert (o1.pick, o1.drop, o1.service_s) == ("pick_1", "drop_1", 40.0)
    assert (o3.robot, o3.done_s, o3.service_s) == ("a", None, None)
    assert (o4.robot, o4.assigned_s, o4.released_s) == (None, None, 90.0)


def test_every_fleet_figure_has_its_known_value() -> None:
    f = fleet_metrics(two_robots(), END, handmade_events(), handmade_ticks())
    assert f.lifelong
    assert (f.orders_released, f.orders_done) == (4, 2)
    assert f.throughput_per_hour == 2 * 3600 / END
    assert f.service_median_s == 50.0
    assert f.service_p95_s == pytest.approx(40.0 + 0.95 * 20.0)
    # a: 10 -> 40 and 50 -> 100, b: 5 -> 65
    assert f.utilisation == pytest.approx((30 + 50 + 60) / (2 * END))
    # a works 80 ticks (10..39, 50..99) and stands 10 of them; b works 60 (5..64), stands 5
    assert f.wait_share == pytest.approx(15 / 140)
    assert (f.deadlocks, f.unresolved_deadlocks) == (2, 1)
    assert f.deadlock_time_s == pytest.approx(10.0 + (END - 95.0))
    assert (f.interventions, f.collisions) == (2, 0)
    # o1 waited 0 -> 10 with a (and b until 5) idle; o4 waits 90 -> 100 with b idle.
    assert f.idle_while_waiting_s == 10.0


def test_an_order_waiting_while_every_robot_is_busy_is_no_idle_wait() -> None:
    ev: list[Event] = [
        ("order_assigned", "a", 0.0, {"order": "o1", "released_s": 0.0}),
        ("order_done", "a", 50.0, {"order": "o1", "released_s": 0.0}),
        ("order_assigned", "a", 50.0, {"order": "o2", "released_s": 10.0}),
        ("order_done", "a", 80.0, {"order": "o2", "released_s": 10.0}),
    ]
    ends = {"a": 100.0}
    orders, held = orders_from_events(ev), holdings(ev, ends)
    assert idle_while_waiting(orders, held, ends, 100.0) == 0.0
    # A second robot idle all along makes o2's whole wait an idle one.
    ends["b"] = 100.0
    assert idle_while_waiting(orders, held, ends, 100.0) == 40.0
    # ... unless it stopped running before o2 came.
    ends["b"] = 5.0
    assert idle_while_waiting(orders, held, ends, 100.0) == 0.0


def test_wait_positions_are_the_waiting_ticks_with_work() -> None:
    ticks = handmade_ticks()
    held = holdings(handmade_events(), {"a": END, "b": END})
    xy = wait_positions(ticks, held)
    assert len(xy) == 15
    a_waits = np.arange(20.0, 30.0) * 0.1
    assert sorted(xy[:, 0].tolist())[-10:] == pytest.approx(sorted(a_waits.tolist()))
    assert sorted(xy[xy[:, 0] == 0.0][:, 1].tolist()) == pytest.approx(
        (np.arange(60.0, 65.0) * 0.2).tolist()
    )


def test_holding_ends_with_the_robot_and_moves_with_a_reassignment() -> None:
    ev: list[Event] = [
        ("order_assigned", "a", 10.0, {"order": "o1", "released_s": 0.0}),
        ("order_assigned", "b", 30.0, {"order": "o1", "released_s": 0.0}),
        ("order_done", "b", 50.0, {"order": "o1", "released_s": 0.0}),
        ("order_assigned", "c", 20.0, {"order": "o2", "released_s": 0.0}),
    ]
    held = holdings(ev, {"a": 100.0, "b": 100.0, "c": 40.0})  # c collided at 40
    spans = {(h.robot, h.order): (h.start_s, h.end_s) for h in held}
    assert spans == {("a", "o1"): (10.0, 30.0), ("b", "o1"): (30.0, 50.0), ("c", "o2"): (20, 40)}
    assert utilisation(held, 3, 100.0) == pytest.approx((20 + 20 + 20) / 300)
    twice = (*held, held[0])  # a span counted twice is still one span of time
    assert utilisation(twice, 3, 100.0) == utilisation(held, 3, 100.0)


def test_an_episode_without_orders_keeps_its_figures_and_has_none_of_the_new() -> None:
    robots = two_robots()
    f = fleet_metrics(robots, END, [("safety_slow", "a", 3.0, {})], handmade_ticks())
    assert not f.lifelong
    assert (f.orders_released, f.orders_done, f.throughput_per_hour) == (0, 0, 0.0)
    assert (f.service_median_s, f.service_p95_s, f.utilisation, f.wait_share) == (None,) * 4
    assert f.idle_while_waiting_s is None
    assert (f.deadlocks, f.deadlock_time_s, f.unresolved_deadlocks) == (0, 0.0, 0)
    assert f.sum_of_costs_s == 2 * END and f.interventions == 2
    assert "orders:" not in fleet_line(f)


def test_older_pairwise_deadlocks_count_but_have_no_time() -> None:
    ev: list[Event] = [
        ("deadlock", "a", 5.0, {"with": "b", "gap_m": 0.1}),
        ("deadlock", "b", 5.0, {"with": "a", "gap_m": 0.1}),
        ("deadlock", "a", 9.0, {"with": "c", "gap_m": 0.1}),
    ]
    cycles = deadlocks_from_events(ev)
    assert [c.members for c in cycles] == [("a", "b"), ("a", "c")]
    f = fleet_metrics(two_robots(), END, ev)
    assert (f.deadlocks, f.deadlock_time_s, f.unresolved_deadlocks) == (2, 0.0, 0)


def test_throughput_series_counts_orders_per_bin() -> None:
    orders = orders_from_events(handmade_events())
    edges, counts = throughput_series(orders, END, 30.0)
    assert edges.tolist() == [0.0, 30.0, 60.0, 90.0, 100.0]
    assert counts.tolist() == [0, 1, 1, 0]  # done at 40 and 65
    edges, counts = throughput_series(orders, 65.0, 65.0)  # done at the very end: last bin
    assert edges.tolist() == [0.0, 65.0] and counts.tolist() == [2]
    with pytest.raises(ValueError, match="bin_s"):
        throughput_series(orders, END, 0.0)


@given(st.randoms(use_true_random=False))
def test_figures_do_not_depend_on_the_order_events_come_in(rnd) -> None:
    events = handmade_events()
    shuffled = list(events)
    rnd.shuffle(shuffled)
    a = fleet_metrics(two_robots(), END, events, handmade_ticks())
    b = fleet_metrics(two_robots(), END, shuffled, handmade_ticks())
    assert a == b
    assert orders_from_events(events) == orders_from_events(shuffled)


def test_wait_share_counts_only_running_ticks_with_work() -> None:
    ticks = handmade_ticks()
    stopped = RobotTicks("a", TICKS, TICKS, TICKS, np.zeros_like(TICKS), np.zeros(101, bool))
    held = holdings(handmade_events(), {"a": END, "b": END})
    assert wait_share([stopped, ticks[1]], held) == pytest.approx(5 / 60)  # a off the floor
    assert wait_share(ticks, ()) is None
    assert WAIT_SPEED == 0.05


@pytest.fixture(scope="module")
def shift_log(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Any]:
    """A 30-robot shift of 80 s, logged through the real Recorder."""
    shift = simulate_shift(30, 800, seed=3)
    path = tmp_path_factory.mktemp("shift") / "shift.mcap"
    write_shift(path, shift)
    return path, shift


def test_the_log_recomputes_the_live_fleet_figures_exactly(shift_log) -> None:
    path, shift = shift_log
    a = analyse(load(path))
    f = shift.fleet
    assert f.lifelong and f.orders_done > 10 and f.orders_released > f.orders_done
    assert 0.0 < f.wait_share < 1.0 and 0.0 < f.utilisation <= 1.0
    assert (f.deadlocks, f.unresolved_deadlocks) == (2, 1) and f.interventions > 0
    assert a.fleet == f  # every FleetMetrics field, exactly
    assert a.robots == shift.metrics
    assert a.live_differences == ()


def test_aisle_analyse_prints_the_fleet_figures(shift_log, capsys) -> None:
    path, shift = shift_log
    capsys.readouterr()
    assert main(["analyse", str(path), "--json"]) == 0
    fleet = json.loads(capsys.readouterr().out)["fleet"]
    for name in (
        "orders_released", "orders_done", "throughput_per_hour", "service_median_s",
        "service_p95_s", "utilisation", "wait_share", "deadlocks", "deadlock_time_s",
        "unresolved_deadlocks", "interventions", "collisions", "makespan_s",
    ):  # fmt: skip
        assert fleet[name] == asdict(shift.fleet)[name], name
    assert main(["analyse", str(path)]) == 0
    text = capsys.readouterr().out
    assert f"orders: {shift.fleet.orders_released} released, {shift.fleet.orders_done} done" in text
    assert "2 deadlocks (" in text and "1 unresolved" in text


def test_an_older_summary_without_the_fleet_figures_still_agrees(shift_log) -> None:
    a = analyse(load(shift_log[0]))
    old = {k: v for k, v in to_json(a)["fleet"].items() if k in FleetMetrics.__annotations__}
    for key in ("orders_released", "wait_share", "utilisation", "deadlock_time_s"):
        old.pop(key)
    summary = {"robots": to_json(a)["robots"], "fleet": old}
    assert live_differences(summary, a.robots, a.fleet) == ()
    old["orders_done"] = 0
    assert live_differences(summary, a.robots, a.fleet) == (
        f"fleet.orders_done: live 0, log {a.fleet.orders_done}",
    )


def _inject_orders(monkeypatch: pytest.MonkeyPatch) -> None:
    """Each robot of a fixed-task run holds one order from t = 0 to its last task."""
    from runner.env.fleet_env import FleetEnv
    from runner.env.state import RobotEvent, RobotState

    reset, task_done = FleetEnv.reset, RobotState.task_done

    def with_orders(self: FleetEnv, *args: Any, **kwargs: Any) -> Any:
        out = reset(self, *args, **kwargs)
        for s in self.states:
            detail = {"order": f"o-{s.id}", "pick": s.tasks[0].name, "drop": s.tasks[-1].name}
            s.events.append(RobotEvent("order_released", FLEET_EVENT, 0.0, (0.0, 0.0), detail))
            s.emit("order_assigned", 0.0, {**detail, "released_s": 0.0})
        return out

    def done(self: RobotState, t: float) -> None:
        index = self.task_index
        task_done(self, t)
        if index == 0:
            self.emit("order_picked", t, {"order": f"o-{self.id}", "pick": self.tasks[0].name})
        if index == len(self.tasks) - 1:
            detail = {"order": f"o-{self.id}", "drop": self.tasks[-1].name, "released_s": 0.0}
            self.emit("order_done", t, {**detail, "service_s": t})

    monkeypatch.setattr(FleetEnv, "reset", with_orders)
    monkeypatch.setattr(RobotState, "task_done", done)


def test_a_real_episode_with_orders_agrees_live_and_from_its_log(tmp_path, monkeypatch) -> None:
    from runner.episode import EpisodeOptions, run_episode
    from runner.scenarios import load as load_world

    _inject_orders(monkeypatch)
    out = tmp_path / "orders.mcap"
    live = run_episode(load_world("warehouse_small"), EpisodeOptions(max_time=12.0), out)
    f = live.fleet
    assert f.lifelong and f.orders_released == 3 and f.utilisation > 0
    assert f.wait_share is not None and math.isfinite(f.wait_share)
    a = analyse(load(out))
    assert a.fleet == f and a.robots == live.robots and a.live_differences == ()
