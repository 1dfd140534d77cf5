"""analysis on hand-made logs with known answers: metrics, times, map, damaged and foreign files."""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from mcap.reader import make_reader
from mcap.writer import Writer

from analysis.load import load, tick_times
from analysis.metrics import RUNNING, analyse, deadlocks, outcome
from analysis.scene import box_corners
from planners.episode_metrics import sampled
from planners.metrics import smoothness
from runner.log.errors import CorruptLogError, ForeignLogError, LogError
from runner.log.messages import event, fleet_state, pose_in_frame, timing
from runner.log.metadata import run_metadata
from runner.log.recorder import Recorder
from runner.log.scene import initial_scene
from runner.log.topics import (
    EVENTS,
    METADATA_NAME,
    SCENARIO_ATTACHMENT,
    SCENARIO_MEDIA_TYPE,
    SCENE,
    STATE,
    TIMING,
    pose_topic,
)
from worlds.errors import AisleError
from worlds.scenario import (
    BoxShape,
    CylinderShape,
    MovingObstacle,
    PolygonShape,
    Pose2D,
    StaticObstacle,
)

DT = 0.1
TICKS = 101  # ticks 0..100
IDS = ["r1", "r2", "r3"]
OBSTACLES = (
    StaticObstacle("shelf", BoxShape((2.0, 1.0, 2.0)), Pose2D(3.0, 4.0, 0.5), kind="shelf"),
    StaticObstacle("post", CylinderShape(0.25, 1.5), Pose2D(1.0, 1.0)),
    StaticObstacle("wedge", PolygonShape(((0.0, 0.0), (1.0, 0.0), (0.0, 1.0)), 0.5), Pose2D(5, 5)),
)
MOVING = (MovingObstacle("walker", CylinderShape(0.3, 1.7), ((0.0, 0.0), (4.0, 0.0)), 1.0),)


def square(k: int) -> tuple[float, float]:
    """Where r1 is at tick k: 0.1 m a tick round the 2 m square from (0, 0) and back, 8 m."""
    leg, r = divmod(min(k, 80), 20)
    r *= 0.1
    return [(r, 0.0), (2.0, r), (2.0 - r, 2.0), (0.0, 2.0 - r), (0.0, 0.0)][leg]


def r1_clearance(k: int) -> float:
    """1 m, except one near pass, one tick with nothing in range and after the end."""
    return {10: 0.25, 11: math.inf, 20: 0.5}.get(k, 1.0) if k <= 80 else 0.01


def tick_ns(k: int) -> int:
    """The runner's log time of tick k."""
    return round(k * DT * 1e9)


def handmade_events() -> dict[int, list[tuple[str, str, dict[str, Any]]]]:
    """Events by tick: (kind, robot, detail)."""
    return {
        0: [("plan", "r1", {"reason": "start"}), ("plan", "r2", {}), ("plan", "r3", {})],
        12: [("local_minimum", "r1", {})],
        13: [("annealing_started", "r1", {}), ("annealing_escaped", "r1", {"iterations": 40})],
        15: [("replan", "r1", {"reason": "blocked"})],
        20: [("deadlock", "r2", {"with": "r3"}), ("deadlock", "r3", {"with": "r2"})],
        25: [("replan", "r1", {"reason": "stall"})],
        30: [
            ("task_done", "r1", {"task": "a", "index": 0.0}),
            ("collision", "r2", {"with": "shelf"}),
        ],
        40: [("local_minimum", "r1", {})],
        41: [("annealing_failed", "r1", {"iterations": 10.0})],
        42: [("virtual_target_set", "r1", {"x": 1.0, "y": 1.0})],
        45: [("virtual_target_released", "r1", {})],
        80: [("task_done", "r1", {"task": "b", "index": 1.0}), ("goal_reached", "r1", {})],
        100: [("timeout", "r3", {})],
    }


def write_handmade(path: Path, ticks: int = TICKS, full_metadata: bool = True) -> None:
    """Three robots: r1 drives a square and arrives, r2 collides, r3 waits and times out."""
    events = handmade_events()
    with Recorder(path, chunk_size=4096) as rec:
        meta = run_metadata(11, "handmade", {}, {"mcap": "1"})
        if full_metadata:
            tasks = {
                "r1": [["a", [2, 0]], ["b", [0, 2]]],
                "r2": [["c", [9, 5]]],
                "r3": [["d", [1, 1]]],
            }
            meta.update(
                control_dt=repr(DT),
                max_time="10.0",
                floor=json.dumps([10.0, 10.0]),
                robots=json.dumps(
                    {r: {"spec": "diffbot", "radius": 0.3, "tasks": t} for r, t in tasks.items()}
                ),
            )
        rec.metadata(METADATA_NAME, meta)
        rec.attach(SCENARIO_ATTACHMENT, b"name: handmade\n", SCENARIO_MEDIA_TYPE)
        rec.write(SCENE, 0, initial_scene(0, OBSTACLES, {"r1": (0.3, 0.4)}, MOVING))
        for k in range(ticks):
            t = tick_ns(k)
            x1, y1 = square(k) if k <= 80 else (5.0, 5.0)  # after its end r1 is not tracked
            x2 = 0.1 * min(k, 30) if k <= 30 else 9.0
            modes = [
                "apf" if k < 80 else "reached",
                "apf" if k < 30 else "collided",
                "apf" if k < 100 else "timeout",
            ]
            state = fleet_state(
                t,
                IDS,
                x=[x1, x2, 8.0],
                y=[y1, 5.0, 8.0],
                yaw=[0.0] * 3,
                v=[1.0, 1.0, 0.0],
                omega=[0.0] * 3,
                cmd_v=[1.0] * 3,
                cmd_omega=[0.0] * 3,
                mode=modes,
                force_x=[0.0] * 3,
                force_y=[0.0] * 3,
                clearance=[r1_clearance(k), 0.4, 2.0],
            )
            rec.write(STATE, t, state)
            rec.write(pose_topic("r1"), t, pose_in_frame(t, x1, y1, 0.0))
            for kind, robot, detail in events.get(k, []):
                pos = {"r1": (x1, y1), "r2": (x2, 5.0), "r3": (8.0, 8.0)}[robot]
                rec.write(EVENTS, t, event(t, kind, robot, *pos, detail))
            if k == 0:
                rec.write(TIMING, t, timing(t, "global", ["r1"] * 3, [0.1, 0.3, 0.2]))
            if 1 <= k <= 50:
                ms = [2 * (k - 1) + j + 1 for j in range(2)]  # 1 .. 100 ms over the run
                rec.write(TIMING, t, timing(t, "local", ["r1", "r1"], [v / 1000 for v in ms]))


@pytest.fixture(scope="module")
def handmade(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("handmade") / "handmade.mcap"
    write_handmade(path)
    return path


def test_square_path_figures_are_known(handmade: Path) -> None:
    ep = load(handmade)
    a = analyse(ep)
    r1, r2, r3 = a.robots
    assert [r.robot for r in a.robots] == IDS
    assert r1.outcome == "reached" and r1.arrived
    assert r1.turns == 3
    assert r1.length_m == pytest.approx(8.0, abs=1e-9)
    # The fleet state keeps positions to the millimetre: the figures are of those samples.
    path = np.array([[sampled(c) for c in square(k)] for k in range(81)])
    assert r1.smoothness == smoothness(path)
    assert r1.time_s == 80 * DT  # the runner's tick time, not the rounded log time
    assert r1.task_times_s == (30 * DT, 80 * DT)
    assert (r1.tasks_done, r1.tasks_total) == (2, 2)
    finite = [c for c in (r1_clearance(k) for k in range(81)) if math.isfinite(c)]
    assert r1.min_clearance_m == 0.25
    assert r1.mean_clearance_m == pytest.approx(float(np.mean(finite)))
    assert (r1.local_minima, r1.escapes, r1.annealing_iterations) == (2, 1, 50)
    assert (r1.virtual_targets, r1.replans, r1.collisions) == (1, 2, 0)

    assert (r2.outcome, r2.time_s, r2.collisions, r2.arrived) == ("collided", 30 * DT, 1, False)
    assert r2.length_m == pytest.approx(3.0) and r2.turns == 0
    assert (r3.outcome, r3.time_s, r3.length_m, r3.tasks_total) == ("timeout", 100 * DT, 0.0, 1)


def test_fleet_figures_are_known(handmade: Path) -> None:
    f = analyse(load(handmade)).fleet
    assert (f.robots, f.arrived, f.tasks_done, f.collisions, f.deadlocks) == (3, 1, 2, 1, 1)
    assert f.arrival_rate == pytest.approx(1 / 3)
    assert f.duration_s == 100 * DT
    assert f.makespan_s == 100 * DT  # not all arrived: the episode's length
    assert f.sum_of_costs_s == pytest.approx(80 * DT + 30 * DT + 100 * DT)
    assert f.tasks_per_hour == pytest.approx(2 * 3600 / (100 * DT))


def test_planning_times_are_known(handmade: Path) -> None:
    a = analyse(load(handmade))
    p1, p2 = a.planning[0], a.planning[1]
    assert (p1.global_calls, p1.global_median_s, p1.global_max_s) == (3, 0.2, 0.3)
    assert p1.local_calls == 100
    assert p1.local_median_s == pytest.approx(0.0505)
    assert p1.local_p99_s == pytest.approx(0.09901)
    assert p1.local_max_s == 0.1
    assert p2.global_calls == 0 and math.isnan(p2.global_median_s)


def test_episode_holds_trajectories_events_and_metadata(handmade: Path) -> None:
    ep = load(handmade)
    assert ep.scenario == "handmade" and ep.seed == 11 and ep.scenario_text == "name: handmade\n"
    assert ep.control_dt == DT and ep.floor == (10.0, 10.0) and ep.max_time == 10.0
    assert not ep.truncated and ep.live_summary is None
    assert ep.infos["r1"].tasks == (("a", (2.0, 0.0)), ("b", (0.0, 2.0)))
    tr = ep.trajectories["r1"]
    assert len(tr) == TICKS and tr.t[80] == 80 * DT
    assert list(tr.modes[79:82]) == ["apf", "reached", "reached"]
    assert tr.clearance[11] == math.inf and tr.cmd_v[0] == 1.0
    assert tr.xy.shape == (TICKS, 2)
    kinds = [e.kind for e in ep.robot_events("r1")]
    assert kinds[:3] == ["plan", "local_minimum", "annealing_started"]
    assert ep.timings["r1"].local_s.shape == (100,)


def test_outcomes_come_from_the_first_ending_event() -> None:
    from analysis.episode import LoggedEvent as E

    assert outcome([E("plan", "a", 0.0, 0, 0), E("stuck", "a", 4.0, 0, 0)]) == ("stuck", 4.0)
    assert outcome([E("collision", "a", 1.0, 0, 0), E("timeout", "a", 9, 0, 0)]) == (
        "collided",
        1.0,
    )
    assert outcome([E("task_done", "a", 2.0, 0, 0)]) == (RUNNING, None)
    two_ways = [
        E("deadlock", "a", 1, 0, 0, {"with": "b"}),
        E("deadlock", "b", 1, 0, 0, {"with": "a"}),
    ]
    assert deadlocks(two_ways) == 1
    assert deadlocks([*two_ways, E("deadlock", "a", 5, 0, 0, {"with": "c"})]) == 2


def test_tick_times_restore_the_runners_clock() -> None:
    ks = np.arange(0, 5000)
    t_ns = np.array([round(k * 0.05 * 1e9) for k in ks])
    exact = tick_times(t_ns, 0.05)
    assert all(exact[k] == k * 0.05 for k in ks)  # k * dt, bit for bit
    assert not all(t_ns / 1e9 == ks * 0.05)  # which the plain division would not give
    assert tick_times(np.array([123_456_789]), 0.05)[0] == 0.123456789  # not a tick
    assert tick_times(t_ns[:3], None).tolist() == [0.0, 0.05, 0.1]


def test_map_comes_from_the_logs_scene(handmade: Path) -> None:
    s = load(handmade).scene
    assert s.names == ("shelf", "post", "wedge")  # robots and movers are not the map
    assert s.boxes.tolist() == [pytest.approx([3.0, 4.0, 0.5, 2.0, 1.0])]
    assert s.circles.tolist() == [pytest.approx([1.0, 1.0, 0.25])]
    assert len(s.triangles) >= 2
    assert s.triangles[..., 0].min() == pytest.approx(5.0)
    assert s.triangles[..., 1].max() == pytest.approx(6.0)
    corners = box_corners(s.boxes)[0]
    assert corners.mean(axis=0) == pytest.approx([3.0, 4.0])
    c, sn = math.cos(0.5), math.sin(0.5)
    assert corners[1] == pytest.approx([3.0 + c * 1.0 + sn * 0.5, 4.0 + sn * 1.0 - c * 0.5])


def test_sparse_metadata_still_analyses(tmp_path: Path) -> None:
    path = tmp_path / "sparse.mcap"
    write_handmade(path, full_metadata=False)
    ep = load(path)
    assert ep.control_dt is None and ep.floor is None and ep.infos == {}
    r1 = analyse(ep).robots[0]
    assert r1.time_s == 8.0 and r1.tasks_total == 2  # log times; tasks counted from events
    assert r1.turns == 3


def middle_of_data(path: Path) -> int:
    """A byte offset inside the middle chunk of a finished log."""
    with open(path, "rb") as f:
        chunks = make_reader(f).get_summary().chunk_indexes
    mid = chunks[len(chunks) // 2]
    return mid.chunk_start_offset + mid.chunk_length // 2


def test_a_cut_handmade_log_analyses_what_is_there(tmp_path: Path, handmade: Path) -> None:
    data = handmade.read_bytes()
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(data[: middle_of_data(handmade)])
    ep = load(cut)
    a = analyse(ep)
    assert ep.truncated and a.truncated and a.truncated_at_s is not None
    ticks = len(ep.trajectories["r1"])
    assert 0 < ticks < TICKS
    assert a.truncated_at_s == pytest.approx((ticks - 1) * DT)
    assert a.robots[0].outcome == RUNNING and a.robots[0].time_s == (ticks - 1) * DT


def flip(data: bytes, at: int) -> bytes:
    """``data`` with the byte at ``at`` inverted."""
    return data[:at] + bytes([data[at] ^ 0xFF]) + data[at + 1 :]


def test_bad_files_raise_one_line_naming_the_file(tmp_path: Path, handmade: Path) -> None:
    text = tmp_path / "notes.mcap"
    text.write_text("not a log\n")
    empty = tmp_path / "empty.mcap"
    empty.write_bytes(b"")
    plain = tmp_path / "plain.mcap"
    with open(plain, "wb") as f:
        w = Writer(f)
        w.start()
        w.add_metadata("other", {"x": "1"})
        w.finish()
    damaged = tmp_path / "damaged.mcap"
    data = handmade.read_bytes()
    for at in range(len(data) // 3, 2 * len(data) // 3, 97):  # the middle third, throughout
        data = flip(data, at)
    damaged.write_bytes(data)
    for path, kind in (
        (text, ForeignLogError),
        (empty, ForeignLogError),
        (plain, ForeignLogError),
        (damaged, CorruptLogError),
        (tmp_path / "absent.mcap", LogError),
    ):
        with pytest.raises(kind) as caught:
            load(path)
        assert isinstance(caught.value, AisleError)
        assert f"'{path}'" in str(caught.value) and "\n" not in str(caught.value)


def test_malformed_state_is_a_corrupt_log(tmp_path: Path) -> None:
    path = tmp_path / "odd.mcap"
    with Recorder(path) as rec:
        rec.metadata(METADATA_NAME, run_metadata(1, "odd", {}, {}))
        msg = fleet_state(
            0,
            ["a"],
            x=[0],
            y=[0],
            yaw=[0],
            v=[0],
            omega=[0],
            cmd_v=[0],
            cmd_omega=[0],
            mode=["apf"],
            force_x=[0],
            force_y=[0],
            clearance=[1],
        )
        rec.write(STATE, 0, msg)
        two_xs = {**msg.doubles, "x": np.array([0.0, 1.0])}
        rec.write(STATE, 50_000_000, dataclasses.replace(msg, t_ns=50_000_000, doubles=two_xs))
    with pytest.raises(CorruptLogError, match=r"odd\.mcap.*2 x values for 1 robots"):
        load(path)
