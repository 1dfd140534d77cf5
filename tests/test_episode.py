"""Whole episodes with the real simulator, real FCL checks and real MCAP files read back."""

from __future__ import annotations

import hashlib
import itertools
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from mcap.reader import make_reader

from aisle.cli import main
from runner.env import FleetEnv
from runner.episode import EpisodeOptions, EpisodeResult, run_episode
from runner.log import topics
from runner.log.proto import decode_fleet_state
from runner.log.reader import open_log
from runner.policy.stack import PlannerStack, StackOptions, robot_generators
from runner.scenarios import load, resolve, shipped_scenarios

HEAD_ON = """
name: head_on
seed: 3
floor: {size: [12.0, 6.0], resolution: 0.1}
robots:
  - {id: a, spec: diffbot, start: [3.0, 3.0, 0], goal: [9.0, 3.0]}
  - {id: b, spec: diffbot, start: [9.0, 3.0, 180], goal: [3.0, 3.0]}
episode: {max_time: 10}
"""


def _episode(name: str, out: Path | None, **options: object) -> EpisodeResult:
    path = resolve(name)
    return run_episode(load(path), EpisodeOptions(**options), out, Path(path).read_text())


def test_every_robot_of_warehouse_small_reaches_its_goals_without_collision(small_run):
    result, _ = small_run
    assert [r.outcome for r in result.robots] == ["reached"] * 3
    assert [r.tasks_done for r in result.robots] == [r.tasks_total for r in result.robots]
    assert result.fleet.collisions == 0 and result.success
    assert all(r.min_clearance_m > 0 for r in result.robots)
    assert all(r.length_m > 5.0 for r in result.robots)


def test_every_topic_reads_back_with_the_mcap_reader_and_decodes(small_run):
    result, out = small_run
    with out.open("rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        assert summary is not None
        schemas = {c.topic: summary.schemas[c.schema_id].name for c in summary.channels.values()}
        counts: dict[str, int] = {}
        scan_times: list[int] = []
        for _, channel, message in reader.iter_messages():
            if channel.topic == topics.STATE:
                assert decode_fleet_state(message.data)["robots"] == ["r1", "r2", "r3"]
            else:
                json.loads(message.data)
            counts[channel.topic] = counts.get(channel.topic, 0) + 1
            if channel.topic == topics.scan_topic("r1"):
                scan_times.append(message.log_time)
        attachments = list(reader.iter_attachments())
    assert schemas[topics.TF] == "foxglove.FrameTransforms"
    assert schemas[topics.SCENE] == "foxglove.SceneUpdate"
    assert topics.pose_topic("r1") not in schemas  # poses are on /tf and in the state
    assert schemas[topics.STATE] == "aisle.FleetState"
    assert schemas[topics.path_topic("r1")] == "foxglove.PosesInFrame"
    assert schemas[topics.scan_topic("r1")] == "foxglove.LaserScan"
    assert schemas[topics.EVENTS_LOG] == "foxglove.Log"
    ticks = result.ticks + 1  # the first state is at t = 0
    assert counts[topics.STATE] == ticks
    assert counts[topics.TF] == (ticks + 3) // 4  # the 5 Hz view of a 20 Hz loop
    gaps = [b - a for a, b in itertools.pairwise(scan_times)]
    assert len(scan_times) > 20 and min(gaps) == 200_000_000  # every other 10 Hz sweep
    assert counts[topics.SUMMARY] == 1 and counts[topics.SCENE] == 1
    assert counts[topics.EVENTS] == counts[topics.EVENTS_LOG] > 0
    assert sum(counts.values()) == result.messages
    assert [a.name for a in attachments] == [topics.SCENARIO_ATTACHMENT]
    assert b"warehouse_small" in attachments[0].data


def test_log_time_is_sim_time_and_the_summary_matches_the_result(small_run):
    result, out = small_run
    log = open_log(out)
    assert not log.truncated
    assert log.run["seed"] == "7" and log.run["scenario"] == "warehouse_small"
    states = [m for m in log.messages([topics.STATE])]
    dt = float(log.run["control_dt"])
    assert [m.log_time_ns for m in states[:3]] == [0, round(dt * 1e9), round(2 * dt * 1e9)]
    (summary,) = [m.message for m in log.messages([topics.SUMMARY])]
    assert [r["outcome"] for r in summary["robots"]] == ["reached"] * 3
    assert summary["robots"][0]["length_m"] == pytest.approx(result.robots[0].length_m)
    kinds = [m.message["kind"] for m in log.messages([topics.EVENTS])]
    assert kinds.count("task_done") == 6 and kinds.count("goal_reached") == 3


def _content(path: Path) -> str:
    """A digest of every message but the wall-clock timings."""
    digest = hashlib.sha256()
    with path.open("rb") as f:
        for _, channel, message in make_reader(f).iter_messages(log_time_order=False):
            if channel.topic != topics.TIMING:
                digest.update(channel.topic.encode() + message.log_time.to_bytes(8, "little"))
                digest.update(message.data)
    return digest.hexdigest()


def test_same_scenario_and_seed_give_the_same_messages_from_one_shared_world(tmp_path):
    a, b = tmp_path / "a.mcap", tmp_path / "b.mcap"
    world = load("warehouse_small")  # an episode leaves nothing behind in its world
    run_episode(world, EpisodeOptions(max_time=8.0), a)
    run_episode(world, EpisodeOptions(max_time=8.0), b)
    assert _content(a) == _content(b)


def test_each_robot_gets_its_own_generator_from_the_episode_seed():
    world = load("warehouse_small")

    def draws(seed: int) -> list[float]:
        env = FleetEnv(world)
        stack = PlannerStack(env, StackOptions(), robot_generators(seed, 3))
        return [float(p.planner.rng.random()) for p in stack.pilots.values()]

    assert draws(7) == draws(7)
    assert len(set(draws(7))) == 3  # split per robot
    assert draws(7) != draws(8)


def test_an_injected_collision_is_detected_and_logged(tmp_path):
    scenario = tmp_path / "head_on.yaml"
    scenario.write_text(HEAD_ON)
    out = tmp_path / "head_on.mcap"
    options = EpisodeOptions(planning=False, safety=False)
    result = run_episode(load(scenario), options, out, HEAD_ON)
    assert [r.outcome for r in result.robots] == ["collided", "collided"]
    assert result.fleet.collisions == 2 and not result.success
    assert all(r.min_clearance_m <= 0 for r in result.robots)
    events = [m.message for m in open_log(out).messages([topics.EVENTS])]
    hits = {(e["robot"], e["detail"]["with"]) for e in events if e["kind"] == "collision"}
    assert hits == {("a", "b"), ("b", "a")}
    (met,) = {e["time"] for e in events if e["kind"] == "collision"}
    assert 1.0 < met < 4.0  # 5.4 m apart, both at up to 1.2 m/s


def test_the_safety_layer_stops_robots_driven_straight_at_each_other(tmp_path):
    scenario = tmp_path / "head_on.yaml"
    scenario.write_text(HEAD_ON)
    out = tmp_path / "head_on.mcap"
    result = run_episode(load(scenario), EpisodeOptions(planning=False, max_time=8.0), out)
    assert result.fleet.collisions == 0
    assert [r.outcome for r in result.robots] == ["timeout", "timeout"]  # face to face
    assert all(0.0 < r.min_clearance_m < 0.2 for r in result.robots)
    assert all(r.safety_slowdowns + r.safety_stops >= 1 for r in result.robots)
    events = [m.message for m in open_log(out).messages([topics.EVENTS])]
    stops = [e for e in events if e["kind"] in ("safety_slow", "safety_stop")]
    assert {e["robot"] for e in stops} == {"a", "b"}
    assert all(e["detail"]["free_m"] < 2.0 for e in stops)


def test_wheels_drive_moves_the_robots_with_motors():
    result = _episode("warehouse_small", None, max_time=4.0, drive="wheels")
    assert all(r.length_m > 1.0 for r in result.robots)
    assert result.fleet.collisions == 0


def test_aisle_run_prints_the_table_and_exits_zero(tmp_path, capsys):
    out = tmp_path / "run.mcap"
    status = main(["run", "warehouse_small", "--out", str(out), "--quiet"])
    text = capsys.readouterr().out
    assert status == 0
    assert "r1" in text and "reached" in text and str(out) in text
    head = text.splitlines()[1].split("  ")
    assert [h.strip() for h in head if h] == [
        "robot", "outcome", "tasks", "length (m)", "turns", "time (s)", "collisions",
        "min clear (m)", "replans", "minima", "safety slow/stop",
    ]  # fmt: skip
    assert "fleet: 3/3 arrived, makespan" in text
    assert open_log(out).message_count > 1000


def test_aisle_run_json_and_a_failed_run_exit_one(tmp_path, capsys):
    scenario = tmp_path / "short.yaml"
    scenario.write_text(HEAD_ON.replace("max_time: 10", "max_time: 0.5"))
    status = main(["run", str(scenario), "--out", str(tmp_path / "s.mcap"), "--quiet", "--json"])
    doc = json.loads(capsys.readouterr().out)
    assert status == 1
    assert [r["outcome"] for r in doc["robots"]] == ["timeout", "timeout"]
    assert doc["fleet"]["arrival_rate"] == 0.0


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["run", "no_such_scenario"], "no_such_scenario"),
        (["run", "warehouse_small", "--planner", "astar-nope"], "--planner"),
        (["run", "warehouse_small", "--planner", "dwa", "--planner", "apf"], "--planner"),
        (["run", "warehouse_small", "--max-time", "-3"], "--max-time"),
        (["run", "warehouse_small", "--out", "/proc/nope/x.mcap"], "--out"),
        (["run", "warehouse_small", "--drive", "legs"], "--drive"),
    ],
)
def test_bad_input_is_one_line_and_exit_two(args, needle, capsys):
    assert main(args) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and needle in err[0] and err[0].startswith("aisle: error:")


def _start(tmp_path: Path, out: Path) -> subprocess.Popen:
    env = {**os.environ, "PYTHONUNBUFFERED": "1"}
    cmd = [sys.executable, "-m", "aisle", "run", "warehouse_large", "--out", str(out)]
    return subprocess.Popen(
        [*cmd, "--max-time", "120", "--quiet"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        cwd=tmp_path,
        env=env,
    )


def _wait_for_bytes(proc: subprocess.Popen, out: Path, size: int) -> None:
    deadline = time.monotonic() + 120
    while not (out.exists() and out.stat().st_size > size):
        assert proc.poll() is None, proc.stderr.read().decode() if proc.stderr else ""
        assert time.monotonic() < deadline, "the run wrote too little"
        time.sleep(0.05)


def test_a_run_killed_with_sigkill_leaves_every_complete_chunk_readable(tmp_path):
    out = tmp_path / "killed.mcap"
    proc = _start(tmp_path, out)
    _wait_for_bytes(proc, out, 400_000)
    proc.send_signal(signal.SIGKILL)
    proc.wait(timeout=30)
    log = open_log(out)
    assert log.truncated
    states = [m.log_time_ns for m in log.messages([topics.STATE])]
    assert len(states) > 20 and states == sorted(states)
    assert log.last_log_time_ns >= states[-1]


def test_a_run_stopped_with_ctrl_c_still_finishes_its_log(tmp_path):
    out = tmp_path / "stopped.mcap"
    proc = _start(tmp_path, out)
    _wait_for_bytes(proc, out, 200_000)
    proc.send_signal(signal.SIGINT)
    stdout, _ = proc.communicate(timeout=60)
    assert proc.returncode == 130
    assert b"interrupted" in stdout
    log = open_log(out)
    assert not log.truncated
    (summary,) = [m.message for m in log.messages([topics.SUMMARY])]
    assert summary["interrupted"] is True


SHARED_GOAL = """
name: shared_goal
seed: 5
floor: {size: [12.0, 8.0], resolution: 0.1}
robots:
  - {id: a, spec: diffbot, start: [3.5, 4.0, 0], goal: [9.0, 4.0]}
  - {id: b, spec: diffbot, start: [1.0, 4.0, 0], goal: [9.0, 4.0]}
episode: {max_time: 40, on_done: ON_DONE}
"""


@pytest.mark.parametrize("on_done", ["stay", "leave"])
def test_robots_that_leave_free_their_station_for_the_next(tmp_path, on_done):
    text = SHARED_GOAL.replace("ON_DONE", on_done)
    scenario = tmp_path / "shared.yaml"
    scenario.write_text(text)
    out = tmp_path / "shared.mcap"
    result = run_episode(load(scenario), EpisodeOptions(), out, text)
    outcomes = [r.outcome for r in result.robots]
    assert result.fleet.collisions == 0
    scenes = [m.message for m in open_log(out).messages([topics.SCENE])]
    if on_done == "leave":
        assert outcomes == ["reached", "reached"]
        deleted = [d["id"] for s in scenes[1:] for d in s["deletions"]]
        assert deleted == ["a", "b"]
    else:
        assert outcomes[0] == "reached" and outcomes[1] != "reached"  # a sits on the goal
        assert len(scenes) == 1


def test_on_done_must_be_stay_or_leave(tmp_path, capsys):
    scenario = tmp_path / "bad.yaml"
    scenario.write_text(SHARED_GOAL.replace("ON_DONE", "vanish"))
    assert main(["run", str(scenario)]) == 2
    err = capsys.readouterr().err
    assert "episode.on_done" in err and "vanish" in err


@pytest.mark.slow
@pytest.mark.parametrize("seed", [0, 1, 2, 6, 13])
def test_the_fifty_robot_warehouse_runs_to_the_end_without_collision(seed):
    """About two minutes a seed: the whole of warehouse_large (``pytest -m slow``), on seeds
    1 and 2, where robots touched before the safety layer, and three more."""
    result = _episode("warehouse_large", None, seed=seed)
    assert result.fleet.collisions == 0
    assert result.fleet.arrived == 50
    assert result.fleet.deadlocks == 0


#: warehouse_small's whole run is the shared ``small_run``; warehouse_large is slow, and
#: warehouse_shift's robots work orders for a whole shift.
QUICK = sorted(
    p.stem
    for p in shipped_scenarios()
    if p.stem not in ("warehouse_large", "warehouse_small", "warehouse_shift")
)


@pytest.mark.parametrize("name", QUICK)
def test_every_shipped_scenario_runs_to_the_end_without_collision(name):
    result = _episode(name, None)
    assert [r.outcome for r in result.robots] == ["reached"] * len(result.robots)
    assert result.fleet.collisions == 0


def test_the_safety_layer_is_a_scenario_key_too(tmp_path):
    text = HEAD_ON.replace("episode: {max_time: 10}", "episode: {max_time: 10, safety: false}")
    assert "safety: false" in text
    scenario = tmp_path / "raw.yaml"
    scenario.write_text(text)
    result = run_episode(load(scenario), EpisodeOptions(planning=False))
    assert result.fleet.collisions == 2  # nothing stood between the commands and the wheels
    bad = tmp_path / "bad.yaml"
    bad.write_text(HEAD_ON.replace("episode: {max_time: 10}", "episode: {safety: maybe}"))
    assert main(["validate", str(bad)]) == 2


@pytest.mark.parametrize(
    ("planner", "message"),
    [
        (
            "{global: astar-paper, global_params: {alpha: 5}}",
            "planner 'astar-paper': alpha must lie in [0, 1], got 5",
        ),
        (
            "{global: astar-turn-cost, global_params: {turn_cost: -0.5}}",
            "planner 'astar-turn-cost': turn_cost must be a number of metres >= 0, got -0.5",
        ),
        (
            "{global: astar-fewest-turns, global_params: {turn_cost: 1}}",
            "planner 'astar-fewest-turns' has no parameter 'turn_cost'",
        ),
    ],
)
def test_a_planner_parameter_out_of_its_range_is_one_line_before_the_run(
    tmp_path, capsys, planner, message
):
    scenario = tmp_path / "bad-param.yaml"
    scenario.write_text(
        HEAD_ON.replace("episode: {max_time: 10}", f"episode: {{max_time: 10}}\nplanner: {planner}")
    )
    assert main(["run", str(scenario), "--quiet"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [f"aisle: error: {message}"]
