"""Recorder and message builders: every topic read back by mcap's own reader, kills, interrupts."""

from __future__ import annotations

import hashlib
import json
import math
import os
import signal
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from mcap.reader import make_reader
from mcap.writer import MCAP0_MAGIC, Writer

from planners.episode_metrics import fleet_metrics, robot_metrics
from runner.log import topics
from runner.log.channels import TOPICS, topic_spec
from runner.log.encoding import encode
from runner.log.messages import (
    event,
    event_log,
    fleet_state,
    frame_transforms,
    laser_scan,
    log_entry,
    pose_in_frame,
    poses_in_frame,
    scan_ranges,
    summary,
    timing,
)
from runner.log.metadata import run_metadata
from runner.log.reader import open_log
from runner.log.recorder import Recorder
from runner.log.scene import initial_scene
from runner.log.values import stamp
from worlds.errors import AisleError
from worlds.scenario import (
    BoxShape,
    CylinderShape,
    MovingObstacle,
    PlannerChoice,
    PolygonShape,
    Pose2D,
    StaticObstacle,
)

REPO = Path(__file__).resolve().parents[1]
MS = 1_000_000
OBSTACLES = (
    StaticObstacle("shelf-1", BoxShape((2.0, 1.0, 2.0)), Pose2D(3.0, 4.0, 0.5), kind="shelf"),
    StaticObstacle("post", CylinderShape(0.25, 1.5), Pose2D(1.0, 1.0)),
    StaticObstacle("wedge", PolygonShape(((0.0, 0.0), (1.0, 0.0), (0.0, 1.0)), 0.5), Pose2D(5, 5)),
)
MOVING = (MovingObstacle("walker", CylinderShape(0.3, 1.7), ((0.0, 0.0), (4.0, 0.0)), 1.0),)


def sample_messages() -> list[tuple[str, int, dict[str, Any]]]:
    """One message of every topic kind, at distinct simulation times."""
    ids = ["r1", "r2"]
    state = fleet_state(
        100 * MS,
        ids,
        x=np.array([1.0, 2.5]),
        y=[0.5, -1.25],
        yaw=[0.1, math.pi],
        v=[0.4, 0.0],
        omega=[0.05, -0.2],
        cmd_v=[0.5, 0.0],
        cmd_omega=[0.0, -0.3],
        mode=["apf", "annealing"],
        force_x=[0.3, -1.0],
        force_y=[0.0, 2.0],
        clearance=[0.8, math.inf],
        obstacles=["walker"],
        obstacle_x=[2.0],
        obstacle_y=[0.0],
        obstacle_yaw=[0.0],
    )
    evt = event(150 * MS, "local_minimum", "r2", 2.5, -1.25, {"force": np.float64(0.01)})
    square = np.array([[0, 0], [2, 0], [2, 2], [0, 2], [0, 0]], dtype=float)
    outcome = robot_metrics("r1", "reached", square, 40.05, [40.05], 1, np.array([0.31]), [])
    stuck = robot_metrics("r2", "stuck", square[:2], 4.0, [], 2, np.array([]), [("collision", {})])
    fleet = fleet_metrics([outcome, stuck], 40.05)
    return [
        (topics.SCENE, 0, initial_scene(0, OBSTACLES, {"r1": (0.3, 0.4)}, MOVING)),
        (
            topics.TF,
            50 * MS,
            frame_transforms(50 * MS, {"r1": (1.0, 0.5, 0.1), "walker": (2, 0, 0)}),
        ),
        (topics.pose_topic("r1"), 50 * MS, pose_in_frame(50 * MS, 1.0, 0.5, 0.1)),
        (topics.path_topic("r1"), 60 * MS, poses_in_frame(60 * MS, [(1, 0.5), (2, 0.5), (2, 3)])),
        (topics.scan_topic("r1"), 100 * MS, laser_scan(100 * MS, "r1", [1.5, math.inf, 0.75, 2.0])),
        (topics.STATE, 100 * MS, state),
        (topics.EVENTS, 150 * MS, evt),
        (topics.EVENTS_LOG, 150 * MS, event_log(evt)),
        (topics.TIMING, 150 * MS, timing(150 * MS, "local", ["r2"], [0.0012])),
        (
            topics.SUMMARY,
            2 * 10**9,
            summary(2 * 10**9, [outcome, stuck], fleet, False),
        ),
    ]


def record(path: Path, messages: list[tuple[str, int, dict[str, Any]]], **kw: Any) -> None:
    """A finished log of ``messages`` with Aisle's metadata and the scenario attachment."""
    with Recorder(path, **kw) as rec:
        planners = {"r1": PlannerChoice(global_params={"w": 1.5})}
        rec.metadata(topics.METADATA_NAME, run_metadata(7, "demo", planners, {"mcap": "1"}))
        rec.attach(topics.SCENARIO_ATTACHMENT, b"name: demo\n", topics.SCENARIO_MEDIA_TYPE)
        for topic, t, msg in messages:
            rec.write(topic, t, msg)


def conformance(schema: dict[str, Any], value: Any, where: str = "$") -> list[str]:
    """Where ``value`` breaks the JSON Schema subset Aisle's schemas use."""
    kinds = {
        "number": (int, float),
        "integer": (int,),
        "string": (str,),
        "boolean": (bool,),
        "object": (dict,),
        "array": (list,),
        "null": (type(None),),
    }
    if "oneOf" in schema:
        return [] if value in [o["const"] for o in schema["oneOf"]] else [f"{where}: {value!r}"]
    allowed = schema.get("type")
    allowed = [allowed] if isinstance(allowed, str) else allowed or []
    if allowed and not any(
        isinstance(value, kinds[k]) and not (k != "boolean" and isinstance(value, bool))
        for k in allowed
    ):
        return [f"{where}: {type(value).__name__} is not {allowed}"]
    problems = []
    if "enum" in schema and value not in schema["enum"]:
        problems.append(f"{where}: {value!r} not in enum")
    if isinstance(value, dict):
        props = schema.get("properties", {})
        problems += [f"{where}.{k}: missing" for k in schema.get("required", []) if k not in value]
        for k, v in value.items():
            sub = props.get(k, schema.get("additionalProperties"))
            if sub is None and props:
                problems.append(f"{where}.{k}: not in the schema")
            elif isinstance(sub, dict):
                problems += conformance(sub, v, f"{where}.{k}")
    if isinstance(value, list) and "items" in schema:
        for i, v in enumerate(value):
            problems += conformance(schema["items"], v, f"{where}[{i}]")
    return problems


def test_every_topic_round_trips_through_mcaps_own_reader(tmp_path: Path) -> None:
    path = tmp_path / "all.mcap"
    sent = sample_messages()
    record(path, sent)
    with open(path, "rb") as f:
        got = list(make_reader(f).iter_messages())
    assert [c.topic for _, c, _ in got] == [t for t, _, _ in sent]
    for (schema, channel, message), (topic, t, msg) in zip(got, sent, strict=True):
        spec = topic_spec(topic)
        assert (message.log_time, message.publish_time) == (t, t)
        assert schema.data == spec.schema_data and schema.name == spec.schema_name
        if topic == topics.STATE:
            assert (channel.message_encoding, schema.encoding) == ("protobuf", "protobuf")
            assert message.data == msg.encode()
            continue
        assert json.loads(message.data) == msg
        assert channel.message_encoding == "json"
        assert schema.encoding == "jsonschema"
        assert schema.name == json.loads(schema.data)["title"]
    names = {s.name for s, _, _ in got}
    assert names == {
        "foxglove.SceneUpdate",
        "foxglove.FrameTransforms",
        "foxglove.PoseInFrame",
        "foxglove.PosesInFrame",
        "foxglove.LaserScan",
        "foxglove.Log",
        "aisle.FleetState",
        "aisle.Event",
        "aisle.Timing",
        "aisle.Summary",
    }
    reader = open_log(path)
    back = list(reader.messages())
    assert [(m.topic, m.log_time_ns) for m in back] == [(t, n) for t, n, _ in sent]
    assert [m.message for m in back if m.topic != topics.STATE] == [
        msg for t, _, msg in sent if t != topics.STATE
    ]
    (state,) = [m.message for m in back if m.topic == topics.STATE]
    assert state["clearance"].tolist() == [0.8, math.inf] and state["x"].tolist() == [1.0, 2.5]
    assert state["mode"] == ["apf", "annealing"] and state["obstacles"] == ["walker"]
    assert state["timestamp"] == {"sec": 0, "nsec": 100 * MS}
    assert reader.attachment("scenario.yaml") == b"name: demo\n"
    assert reader.attachments[0].media_type == "application/yaml"
    assert json.loads(reader.run["planners"])["r1"]["global_params"] == {"w": 1.5}
    assert reader.run["seed"] == "7" and reader.run["schema_version"] == topics.SCHEMA_VERSION


def test_built_messages_conform_to_their_schemas() -> None:
    for topic, _, msg in sample_messages():
        if topic == topics.STATE:
            continue  # protobuf: tests/test_log_proto.py reads it with the protobuf library
        schema = json.loads(topic_spec(topic).schema_data)
        assert conformance(schema, msg) == [], topic
    bad = pose_in_frame(0, 1.0, 2.0, 0.0)
    del bad["pose"]["orientation"]
    assert conformance(json.loads(TOPICS[topics.ROBOT_POSE].schema_data), bad) != []


def test_builders_write_exact_foxglove_values() -> None:
    tf = frame_transforms(1_500_000_000, {"r1": (1.0123456, -2.0, 0.7)})["transforms"][0]
    assert tf["timestamp"] == {"sec": 1, "nsec": 500_000_000}
    assert (tf["parent_frame_id"], tf["child_frame_id"]) == ("world", "r1")
    assert tf["translation"] == {"x": 1.012, "y": -2.0, "z": 0.0}  # to the millimetre
    q = tf["rotation"]
    assert 2 * math.atan2(q["z"], q["w"]) == pytest.approx(0.7, abs=2e-4)
    assert (q["z"], q["w"]) == (round(math.sin(0.35), 4), round(math.cos(0.35), 4))
    scan = laser_scan(0, "r1", [1.5, math.inf, 0.7549, 2.0])
    assert scan["ranges"] == [1.5, 0.0, 0.75, 2.0]  # to the centimetre
    assert scan["intensities"] == []
    assert scan["end_angle"] == pytest.approx(1.5 * math.pi)
    assert scan_ranges(scan).tolist() == [1.5, math.inf, 0.75, 2.0]
    assert timing(0, "local", ["r1"], [0.00123456789])["seconds"] == [0.001235]
    path = poses_in_frame(0, [(0, 0), (1, 0), (1, 1)])["poses"]
    assert [2 * math.atan2(p["orientation"]["z"], p["orientation"]["w"]) for p in path] == (
        pytest.approx([0.0, math.pi / 2, math.pi / 2])
    )
    state = sample_messages()[5][2]
    assert state.doubles["clearance"].tolist() == [0.8, math.inf]
    assert state.mode == ("apf", "annealing")
    assert event_log(sample_messages()[6][2])["level"] == 2
    with pytest.raises(ValueError, match="finite"):
        pose_in_frame(0, math.nan, 0.0, 0.0)
    with pytest.raises(ValueError, match="expected 2"):
        fleet_state(0, ["a", "b"], **{k: [0.0] for k in ("x", "y", "yaw", "v", "omega")},
                       cmd_v=[0, 0], cmd_omega=[0, 0], mode=["apf", "apf"], force_x=[0, 0],
                       force_y=[0, 0], clearance=[1, 1])  # fmt: skip
    with pytest.raises(ValueError, match="event kind"):
        event(0, "exploded")
    with pytest.raises(ValueError, match="non-negative integer"):
        stamp(1.5)  # type: ignore[arg-type]


def test_scene_turns_boxes_into_cubes_and_other_shapes_into_triangles() -> None:
    scene = initial_scene(0, OBSTACLES, {"r1": (0.3, 0.4)}, MOVING)
    by_id = {e["id"]: e for e in scene["entities"]}
    shelf = by_id["shelf-1"]
    assert shelf["frame_id"] == "world" and len(shelf["cubes"]) == 1
    cube = shelf["cubes"][0]
    assert cube["size"] == {"x": 2.0, "y": 1.0, "z": 2.0}
    assert cube["pose"]["position"] == {"x": 3.0, "y": 4.0, "z": 1.0}
    assert by_id["post"]["cylinders"][0]["size"] == {"x": 0.5, "y": 0.5, "z": 1.5}
    wedge = by_id["wedge"]["triangles"][0]["points"]
    assert len(wedge) % 3 == 0 and len(wedge) >= 3 * 8  # a prism: 2 caps and 3 rectangles
    assert {p["z"] for p in wedge} == {0.0, 0.5}
    assert min(p["x"] for p in wedge) == 5.0 and max(p["x"] for p in wedge) == 6.0
    robot, walker = by_id["r1"], by_id["walker"]
    assert robot["frame_id"] == "r1" and robot["frame_locked"] and robot["texts"][0]["text"] == "r1"
    assert walker["frame_id"] == "walker" and walker["cylinders"]


def test_same_inputs_give_identical_bytes(tmp_path: Path) -> None:
    one, two = tmp_path / "one.mcap", tmp_path / "two.mcap"
    record(one, sample_messages())
    record(two, sample_messages())

    def payloads(path: Path) -> list[bytes]:
        with open(path, "rb") as f:
            return [m.data for _, _, m in make_reader(f).iter_messages()]

    assert payloads(one) == payloads(two)
    assert hashlib.sha256(one.read_bytes()).digest() == hashlib.sha256(two.read_bytes()).digest()
    changed = sample_messages()
    changed[2] = (changed[2][0], changed[2][1], pose_in_frame(50 * MS, 1.0, 0.5, 0.2))
    three = tmp_path / "three.mcap"
    record(three, changed)
    assert payloads(three) != payloads(one)


def finished(path: Path) -> int:
    """Messages in a log whose footer and summary mcap's reader can read."""
    data = path.read_bytes()
    assert data.endswith(MCAP0_MAGIC)
    with open(path, "rb") as f:
        summary = make_reader(f).get_summary()
    assert summary is not None and summary.statistics is not None
    return summary.statistics.message_count


def poses(n: int) -> list[tuple[str, int, dict[str, Any]]]:
    """``n`` poses of one robot, 50 ms apart."""
    return [("/robots/r1/pose", i * 50 * MS, pose_in_frame(i * 50 * MS, i, 0, 0)) for i in range(n)]


def aisle_recorder(path: Path, **kw: Any) -> Recorder:
    """A recorder that has written Aisle's metadata, so our reader accepts the file."""
    rec = Recorder(path, **kw)
    rec.metadata(topics.METADATA_NAME, run_metadata(1, "test", {}, {}))
    return rec


def test_an_exception_in_the_with_block_still_finishes_the_file(tmp_path: Path) -> None:
    path = tmp_path / "boom.mcap"
    with pytest.raises(RuntimeError, match="planner blew up"), Recorder(path) as rec:
        for topic, t, msg in poses(30):
            rec.write(topic, t, msg)
        raise RuntimeError("planner blew up")
    assert rec.closed and finished(path) == 30


def test_keyboard_interrupt_in_the_with_block_still_finishes_the_file(tmp_path: Path) -> None:
    path = tmp_path / "ctrl-c.mcap"
    with pytest.raises(KeyboardInterrupt), aisle_recorder(path, chunk_size=1024) as rec:
        for topic, t, msg in poses(200):
            rec.write(topic, t, msg)
        raise KeyboardInterrupt
    assert finished(path) == 200
    assert not open_log(path).truncated


def test_ctrl_c_during_a_write_or_the_finish_is_held_until_it_is_done(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
    path = tmp_path / "held.mcap"
    add, finish = Writer.add_message, Writer.finish

    def add_interrupted(self: Writer, *args: Any, **kw: Any) -> None:
        os.kill(os.getpid(), signal.SIGINT)
        add(self, *args, **kw)

    def finish_interrupted(self: Writer) -> None:
        os.kill(os.getpid(), signal.SIGINT)
        finish(self)

    rec = Recorder(path)
    rec.write(*poses(1)[0])
    monkeypatch.setattr(Writer, "add_message", add_interrupted)
    with pytest.raises(KeyboardInterrupt):
        rec.write("/robots/r1/pose", 50 * MS, pose_in_frame(50 * MS, 1, 0, 0))
    assert rec.stats.messages == 2  # the interrupted write completed before Ctrl-C was raised
    monkeypatch.setattr(Writer, "finish", finish_interrupted)
    with pytest.raises(KeyboardInterrupt):
        rec.close()
    assert finished(path) == 2
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler


CHILD = """
import sys
from contextlib import nullcontext
from runner.log import topics
from runner.log.messages import pose_in_frame
from runner.log.metadata import run_metadata
from runner.log.recorder import Recorder

rec = Recorder(sys.argv[1], chunk_size=4096)
rec.metadata(topics.METADATA_NAME, run_metadata(1, "kill", {}, {}))
on_disk = rec.stats.file_bytes
with rec if sys.argv[2] == "with" else nullcontext():
    for i in range(10_000_000):
        t = i * 50_000_000
        rec.write("/robots/r1/pose", t, pose_in_frame(t, i * 0.01, 0.0, 0.0))
        if rec.stats.file_bytes > on_disk:
            on_disk = rec.stats.file_bytes
            print(i + 1, flush=True)
"""


def child(path: Path, use: str = "with") -> subprocess.Popen[str]:
    """A real process writing poses (in a with-block, or not) and printing how many are on
    disk after each chunk closes."""
    return subprocess.Popen(
        [sys.executable, "-c", CHILD, str(path), use], cwd=REPO, stdout=subprocess.PIPE, text=True
    )


def wait_for(proc: subprocess.Popen[str], at_least: int) -> int:
    """Read the child's progress lines until it has flushed ``at_least`` messages."""
    assert proc.stdout is not None
    flushed = 0
    while flushed < at_least:
        line = proc.stdout.readline()
        assert line, f"child stopped early (exit {proc.poll()})"
        flushed = int(line)
    return flushed


def test_sigkill_leaves_every_completed_chunk_readable(tmp_path: Path) -> None:
    path = tmp_path / "killed.mcap"
    proc = child(path)
    flushed = wait_for(proc, 400)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    assert proc.returncode == -signal.SIGKILL
    assert not path.read_bytes().endswith(MCAP0_MAGIC)
    reader = open_log(path)
    assert reader.truncated
    got = list(reader.messages())
    assert len(got) >= flushed
    assert [m.log_time_ns for m in got] == [i * 50 * MS for i in range(len(got))]
    assert got[-1].message == pose_in_frame(got[-1].log_time_ns, (len(got) - 1) * 0.01, 0, 0)
    assert reader.last_log_time_ns == got[-1].log_time_ns


@pytest.mark.parametrize("use", ["with", "bare"])
def test_ctrl_c_to_a_running_process_leaves_a_finished_file(tmp_path: Path, use: str) -> None:
    path = tmp_path / "sigint.mcap"
    proc = child(path, use)
    flushed = wait_for(proc, 200)
    proc.send_signal(signal.SIGINT)
    proc.communicate(timeout=30)
    assert proc.returncode in (1, -signal.SIGINT)  # an uncaught KeyboardInterrupt
    count = finished(path)
    assert count >= flushed
    reader = open_log(path)
    assert not reader.truncated and sum(1 for _ in reader.messages()) == count


def test_stats_count_messages_bytes_and_time(tmp_path: Path) -> None:
    path = tmp_path / "stats.mcap"
    sent = poses(500)
    with Recorder(path, chunk_size=2048) as rec:
        for topic, t, msg in sent:
            rec.write(topic, t, msg)
        before = rec.stats
    after = rec.stats
    assert before.messages == 500
    assert before.message_bytes == sum(len(encode(m)) for _, _, m in sent)
    assert 0 < before.file_bytes < after.file_bytes == path.stat().st_size
    assert 0 < before.write_seconds <= after.write_seconds


def test_bad_paths_raise_before_anything_is_written(tmp_path: Path) -> None:
    with pytest.raises(AisleError, match=r"missing.*does not exist"):
        Recorder(tmp_path / "missing" / "run.mcap")
    assert not (tmp_path / "missing").exists()
    plain = tmp_path / "plain.txt"
    plain.write_text("x")
    with pytest.raises(AisleError, match=r"plain\.txt.*is not a directory"):
        Recorder(plain / "run.mcap")
    with pytest.raises(AisleError, match="is a directory"):
        Recorder(tmp_path)
    existing = tmp_path / "old.mcap"
    existing.write_bytes(b"keep me")
    with pytest.raises(AisleError, match=r"old\.mcap' already exists"):
        Recorder(existing)
    assert existing.read_bytes() == b"keep me"
    with Recorder(existing, overwrite=True) as rec:
        rec.write(*poses(1)[0])
    assert finished(existing) == 1


def test_misuse_is_refused(tmp_path: Path) -> None:
    with Recorder(tmp_path / "x.mcap") as rec:
        with pytest.raises(ValueError, match="unknown log topic"):
            rec.write("/nope", 0, {})
        with pytest.raises(ValueError, match="integer nanoseconds"):
            rec.write("/tf", 0.5, {"transforms": []})  # type: ignore[arg-type]
        with pytest.raises(ValueError, match="must be strings"):
            rec.metadata("aisle", {"seed": 1})  # type: ignore[dict-item]
    with pytest.raises(AisleError, match="already closed"):
        rec.write("/tf", 0, {"transforms": []})
    with pytest.raises(ValueError, match="cannot name a topic"):
        topics.pose_topic("a/b")
    with pytest.raises(ValueError, match="compression"):
        Recorder(tmp_path / "y.mcap", compression="gzip")


def test_chunks_close_after_chunk_seconds_of_log_time(tmp_path: Path) -> None:
    """Large chunks still end every chunk_seconds of log time: a kill loses at most that."""
    path = tmp_path / "timed.mcap"
    with Recorder(path, chunk_size=1 << 24, chunk_seconds=1.0) as rec:
        rec.metadata(topics.METADATA_NAME, run_metadata(1, "timed", {}, {}))
        for k in range(51):  # 0 to 5 s, every 0.1 s
            rec.write(topics.EVENTS_LOG, k * 100_000_000, log_entry(k * 100_000_000, f"tick {k}"))
    with path.open("rb") as f:
        chunks = make_reader(f).get_summary().chunk_indexes
    spans = [(c.message_end_time - c.message_start_time) / 1e9 for c in chunks]
    assert len(chunks) >= 5 and max(spans) < 1.0
    assert sum(1 for _ in open_log(path).messages()) == 51
    with pytest.raises(ValueError, match="chunk_seconds"):
        Recorder(tmp_path / "bad.mcap", chunk_seconds=0.0)
