"""Log-writer benchmark: what writing and reading an episode log costs, and what survives SIGKILL.

Run as ``python bench/log_writers.py [--robots 50] [--repeats 5] [--json PATH] [--no-kill]``.
Realistic messages from ``runner.log`` builders (a FrameTransforms of one transform per
robot, a PoseInFrame, a 36-beam LaserScan, a fleet state of every robot) are written with
(a) the ``mcap`` writer and stdlib json, (b) the ``mcap`` writer and orjson, (c) foxglove-sdk's
typed channels (protobuf) and (c') its generic channels fed our JSON, and through our
``Recorder``; then read back, swept over chunk sizes, and killed mid-run in a subprocess.
It prints tables and never fails on timing.
"""

from __future__ import annotations

import argparse
import hashlib
import itertools
import json
import math
import signal
import statistics
import subprocess
import sys
import tempfile
import textwrap
import time
from collections.abc import Callable, Iterator
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from mcap.reader import make_reader
from mcap.records import Chunk, Message
from mcap.stream_reader import StreamReader, breakup_chunk
from mcap.writer import CompressionType, Writer
from timing import environment, gc_paused, progress, save_json

from analysis.text_table import render_table
from runner.log.channels import TOPICS, topic_spec
from runner.log.encoding import encode
from runner.log.messages import fleet_state, frame_transforms, laser_scan, pose_in_frame
from runner.log.metadata import run_metadata
from runner.log.reader import open_log
from runner.log.recorder import Recorder
from runner.log.topics import METADATA_NAME, SCHEMA_VERSION, STATE, TF, pose_topic, scan_topic

try:
    import orjson
except ImportError:
    orjson = None
try:
    import foxglove
    from foxglove import Context, Schema
    from foxglove import channels as fc
    from foxglove import messages as fm
    from foxglove.mcap import MCAPCompression, MCAPWriteOptions
except ImportError:
    foxglove = None

SEED = 11
BEAMS = 36
KINDS = ("tf", "pose", "scan", "state")
VARIANTS = 64  # distinct value sets cycled through, so nothing is cached between messages
CHUNK = 128 * 1024
REPO = Path(__file__).resolve().parents[1]


@dataclass
class Row:
    """One writer on one message kind: median microseconds per message."""

    writer: str
    kind: str
    us_per_message: float
    bytes_per_message: float
    note: str = ""


@dataclass
class Report:
    """Everything measured, as written to ``--json``."""

    environment: dict[str, str]
    robots: int
    write: list[Row] = field(default_factory=list)
    build_us: dict[str, float] = field(default_factory=dict)
    tick: dict[str, float] = field(default_factory=dict)
    chunks: list[dict[str, float]] = field(default_factory=list)
    read: list[dict[str, Any]] = field(default_factory=list)
    kill: list[dict[str, Any]] = field(default_factory=list)
    checks: list[dict[str, Any]] = field(default_factory=list)


# --------------------------------------------------------------------------- data


@dataclass(frozen=True)
class Values:
    """One tick of a seeded fleet as plain arrays."""

    ids: list[str]
    xyyaw: np.ndarray
    motion: np.ndarray  # v, omega, cmd_v, cmd_omega, force_x, force_y, clearance per robot
    ranges: np.ndarray  # (robots, BEAMS), inf where nothing is hit


def fleet_values(robots: int, variants: int = VARIANTS) -> list[Values]:
    """``variants`` ticks of ``robots`` robots on a 60 m x 40 m floor."""
    rng = np.random.default_rng(SEED)
    ids = [f"r{i:02d}" for i in range(robots)]
    out = []
    for _ in range(variants):
        xyyaw = np.column_stack(
            [rng.uniform(0, 60, robots), rng.uniform(0, 40, robots), rng.uniform(-3, 3, robots)]
        )
        motion = rng.uniform(-1, 1, (robots, 7))
        motion[:, 6] = rng.uniform(0.05, 3.0, robots)
        ranges = rng.uniform(0.3, 5.0, (robots, BEAMS))
        ranges[rng.random((robots, BEAMS)) < 0.4] = math.inf
        out.append(Values(ids, xyyaw, motion, ranges))
    return out


def build(kind: str, v: Values, t_ns: int) -> dict[str, Any]:
    """Our message dict of one kind, built from a tick's arrays."""
    if kind == "tf":
        return frame_transforms(t_ns, dict(zip(v.ids, v.xyyaw, strict=True)))
    if kind == "pose":
        x, y, yaw = v.xyyaw[0]
        return pose_in_frame(t_ns, x, y, yaw)
    if kind == "scan":
        return laser_scan(t_ns, v.ids[0], v.ranges[0])
    m = v.motion
    return fleet_state(
        t_ns,
        v.ids,
        x=v.xyyaw[:, 0],
        y=v.xyyaw[:, 1],
        yaw=v.xyyaw[:, 2],
        v=m[:, 0],
        omega=m[:, 1],
        cmd_v=m[:, 2],
        cmd_omega=m[:, 3],
        mode=["apf"] * len(v.ids),
        force_x=m[:, 4],
        force_y=m[:, 5],
        clearance=m[:, 6],
    )


def topic(kind: str, v: Values) -> str:
    """The topic a message kind goes to."""
    return {
        "tf": TF,
        "pose": pose_topic(v.ids[0]),
        "scan": scan_topic(v.ids[0]),
        "state": STATE,
    }[kind]


def tick_messages(v: Values, tick: int) -> Iterator[tuple[str, dict[str, Any]]]:
    """One control tick of the fleet: /tf, every pose, half the scans (10 Hz lidar), state."""
    t_ns = tick * 50_000_000
    yield TF, build("tf", v, t_ns)
    for rid, (x, y, yaw) in zip(v.ids, v.xyyaw, strict=True):
        yield pose_topic(rid), pose_in_frame(t_ns, x, y, yaw)
    for i in range(tick % 2, len(v.ids), 2):
        yield scan_topic(v.ids[i]), laser_scan(t_ns, v.ids[i], v.ranges[i])
    yield STATE, build("state", v, t_ns)


# --------------------------------------------------------------------------- writers


def _timed(run: Callable[[], float], repeats: int) -> float:
    """Median of ``repeats`` runs, each returning its own seconds."""
    run()
    with gc_paused():
        return statistics.median(run() for _ in range(repeats))


def mcap_writer(path: Path, chunk: int = CHUNK) -> tuple[Writer, dict[str, int]]:
    """The plain mcap writer on a buffered file it opens itself (and closes on finish)."""
    w = Writer(str(path), chunk_size=chunk, compression=CompressionType.ZSTD)
    w.start()
    return w, {}


def mcap_channel(w: Writer, ids: dict[str, int], name: str) -> int:
    """Register a topic's schema and channel on first use."""
    if name not in ids:
        spec = topic_spec(name)
        key = "schema " + spec.schema_name
        if key not in ids:
            ids[key] = w.register_schema(spec.schema_name, spec.schema_encoding, spec.schema_data)
        ids[name] = w.register_channel(name, spec.message_encoding, ids[key])
    return ids[name]


def time_mcap(path: Path, dumps: Callable[[Any], bytes], msgs: list[tuple[str, Any]]) -> float:
    """Seconds to encode and add every message with the plain mcap writer."""
    w, ids = mcap_writer(path)
    start = time.perf_counter()
    for i, (name, msg) in enumerate(msgs):
        w.add_message(mcap_channel(w, ids, name), i * 50_000_000, dumps(msg), i * 50_000_000)
    took = time.perf_counter() - start
    w.finish()
    return took


def time_recorder(path: Path, msgs: list[tuple[str, Any]], chunk: int = CHUNK) -> float:
    """Seconds inside Recorder.write for every message."""
    path.unlink(missing_ok=True)
    with Recorder(path, chunk_size=chunk) as rec:
        rec.metadata(METADATA_NAME, run_metadata(SEED, "bench", {}))
        start = time.perf_counter()
        for i, (name, msg) in enumerate(msgs):
            rec.write(name, i * 50_000_000, msg)
        took = time.perf_counter() - start
    return took


def json_dumps(msg: Any) -> bytes:
    """The stdlib encoder, compact and refusing NaN."""
    return json.dumps(msg, separators=(",", ":"), allow_nan=False).encode()


def orjson_dumps(msg: Any) -> bytes:
    """orjson's encoder (it writes NaN as null instead of refusing it)."""
    return orjson.dumps(msg)


def sdk_typed(kind: str, v: Values, t_ns: int) -> Any:
    """foxglove-sdk's typed message of one kind from the same arrays."""
    sec, nsec = divmod(t_ns, 1_000_000_000)
    ts = fm.Timestamp(sec=sec, nsec=nsec)

    def quat(yaw: float) -> Any:
        return fm.Quaternion(x=0.0, y=0.0, z=math.sin(yaw / 2), w=math.cos(yaw / 2))

    if kind == "tf":
        return fm.FrameTransforms(
            transforms=[
                fm.FrameTransform(
                    timestamp=ts,
                    parent_frame_id="world",
                    child_frame_id=rid,
                    translation=fm.Vector3(x=x, y=y, z=0.0),
                    rotation=quat(yaw),
                )
                for rid, (x, y, yaw) in zip(v.ids, v.xyyaw.tolist(), strict=True)
            ]
        )
    if kind == "pose":
        x, y, yaw = v.xyyaw[0].tolist()
        pose = fm.Pose(position=fm.Vector3(x=x, y=y, z=0.0), orientation=quat(yaw))
        return fm.PoseInFrame(timestamp=ts, frame_id="world", pose=pose)
    r = v.ranges[0]
    hit = np.isfinite(r)
    return fm.LaserScan(
        timestamp=ts,
        frame_id=v.ids[0],
        pose=fm.Pose(position=fm.Vector3(x=0, y=0, z=0), orientation=quat(0.0)),
        start_angle=0.0,
        end_angle=2 * math.pi * (BEAMS - 1) / BEAMS,
        ranges=np.where(hit, r, 0.0).tolist(),
        intensities=hit.astype(float).tolist(),
    )


SDK_CHANNELS = {
    "tf": "FrameTransformsChannel",
    "pose": "PoseInFrameChannel",
    "scan": "LaserScanChannel",
}


def sdk_options(chunk: int = CHUNK) -> Any:
    """The SDK's MCAP options matching ours: chunk size, zstd, single-threaded compression."""
    return MCAPWriteOptions(
        chunk_size=chunk, compression=MCAPCompression.Zstd, profile="", compression_threads=0
    )


def time_sdk_typed(path: Path, kind: str, values: list[Values], n: int) -> float:
    """Seconds to build and log ``n`` typed messages through foxglove-sdk."""
    path.unlink(missing_ok=True)
    ctx = Context()
    writer = foxglove.open_mcap(path, context=ctx, writer_options=sdk_options())
    if kind == "state":
        spec = TOPICS[STATE]
        ch = foxglove.Channel(STATE, schema=json.loads(spec.schema_data), context=ctx)
    else:
        ch = getattr(fc, SDK_CHANNELS[kind])(topic(kind, values[0]), context=ctx)
    start = time.perf_counter()
    for i in range(n):
        v, t = values[i % len(values)], i * 50_000_000
        msg = build(kind, v, t) if kind == "state" else sdk_typed(kind, v, t)
        ch.log(msg, log_time=t)
    took = time.perf_counter() - start
    writer.close()
    return took


def time_sdk_raw(path: Path, msgs: list[tuple[str, Any]]) -> float:
    """Seconds to encode our JSON and log it on the SDK's generic channels."""
    path.unlink(missing_ok=True)
    ctx = Context()
    writer = foxglove.open_mcap(path, context=ctx, writer_options=sdk_options())
    chans: dict[str, Any] = {}
    start = time.perf_counter()
    for i, (name, msg) in enumerate(msgs):
        ch = chans.get(name)
        if ch is None:
            spec = topic_spec(name)
            schema = Schema(name=spec.schema_name, encoding="jsonschema", data=spec.schema_data)
            ch = chans[name] = foxglove.Channel(
                name, schema=schema, message_encoding="json", context=ctx
            )
        ch.log(encode(msg), log_time=i * 50_000_000)
    took = time.perf_counter() - start
    writer.close()
    return took


def measure_kind(report: Report, kind: str, values: list[Values], repeats: int, tmp: Path) -> None:
    """Per-message cost of every writer on one message kind."""
    n = {"tf": 400, "pose": 4000, "scan": 2000, "state": 400}[kind]
    progress(f"writing {n} x {kind}")
    msgs = [(topic(kind, values[0]), build(kind, values[i % VARIANTS], i)) for i in range(n)]
    size = statistics.mean(len(encode(m)) for _, m in msgs)

    def build_all() -> float:
        start = time.perf_counter()
        for i in range(n):
            build(kind, values[i % VARIANTS], i * 50_000_000)
        return time.perf_counter() - start

    report.build_us[kind] = _timed(build_all, repeats) / n * 1e6
    path = tmp / f"w-{kind}.mcap"
    rows = [("a: mcap + json", lambda: time_mcap(path, json_dumps, msgs), size, "")]
    if orjson is not None:
        rows.append(("b: mcap + orjson", lambda: time_mcap(path, orjson_dumps, msgs), size, ""))
    rows.append(("recorder (b, write-through)", lambda: time_recorder(path, msgs), size, ""))
    if foxglove is not None:
        typed_size, note = size, "json channel"
        if kind != "state":
            typed = [sdk_typed(kind, values[i], i).encode() for i in range(VARIANTS)]
            typed_size, note = statistics.mean(len(t) for t in typed), "protobuf, built here"

        def sdk_run() -> float:
            return time_sdk_typed(path, kind, values, n)

        rows.append(("c: foxglove-sdk typed", sdk_run, typed_size, note))
        rows.append(("c': sdk + orjson", lambda: time_sdk_raw(path, msgs), size, ""))
    for name, run, nbytes, note in rows:
        us = _timed(run, repeats) / n * 1e6
        report.write.append(Row(name, kind, us, nbytes, note))


def measure_tick(report: Report, values: list[Values], repeats: int, tmp: Path) -> None:
    """A whole 50-robot control tick through the recorder, building included."""
    ticks = 200
    path = tmp / "tick.mcap"

    def run() -> float:
        path.unlink(missing_ok=True)
        with Recorder(path) as rec:
            start = time.perf_counter()
            for tick in range(ticks):
                for name, msg in tick_messages(values[tick % VARIANTS], tick):
                    rec.write(name, tick * 50_000_000, msg)
            took = time.perf_counter() - start
        return took

    progress(f"{ticks} full ticks through the recorder")
    us = _timed(run, repeats) / ticks * 1e6
    per_tick = sum(1 for _ in tick_messages(values[0], 0))
    raw = sum(len(encode(m)) for _, m in tick_messages(values[0], 0))
    report.tick = {
        "messages_per_tick": per_tick,
        "json_bytes_per_tick": raw,
        "us_per_tick": us,
        "share_of_50ms": us / 50_000.0,
        "file_bytes_per_tick": path.stat().st_size / ticks,
    }


def measure_chunks(report: Report, values: list[Values], tmp: Path) -> None:
    """Chunk-size sweep: cost, file size, ticks per chunk (what a SIGKILL can lose), reading."""
    ticks = 400
    msgs = [
        (name, msg)
        for tick in range(ticks)
        for name, msg in tick_messages(values[tick % VARIANTS], tick)
    ]
    per_tick = len(msgs) // ticks
    for kib in (32, 64, 128, 256, 1024):
        progress(f"chunk size {kib} KiB")
        path = tmp / f"chunk-{kib}.mcap"
        with gc_paused():
            took = min(time_recorder(path, msgs, kib * 1024) for _ in range(3))
        with open(path, "rb") as f:
            chunks = make_reader(f).get_summary().statistics.chunk_count
        start = time.perf_counter()
        read = sum(1 for _ in open_log(path).messages())
        read_s = time.perf_counter() - start
        report.chunks.append(
            {
                "chunk_kib": kib,
                "us_per_tick": took / ticks * 1e6,
                "file_bytes_per_tick": path.stat().st_size / ticks,
                "chunks": chunks,
                "ticks_per_chunk": ticks / chunks,
                "read_us_per_tick": read_s / ticks * 1e6,
                "messages": read,
                "messages_per_tick": per_tick,
            }
        )


def measure_reads(report: Report, tmp: Path) -> None:
    """Reading the 128 KiB sweep file back: mcap's reader with json or orjson, and ours."""
    path = tmp / "chunk-128.mcap"

    def mcap_decode(loads: Callable[[bytes], Any]) -> Callable[[], float]:
        def run() -> float:
            start = time.perf_counter()
            with open(path, "rb") as f:
                for _, _, m in make_reader(f).iter_messages():
                    loads(m.data)
            return time.perf_counter() - start

        return run

    def ours() -> float:
        start = time.perf_counter()
        for _ in open_log(path).messages():
            pass
        return time.perf_counter() - start

    def ours_state() -> float:
        start = time.perf_counter()
        for _ in open_log(path).messages([STATE]):
            pass
        return time.perf_counter() - start

    with open(path, "rb") as f:
        count = make_reader(f).get_summary().statistics.message_count
    runs = [("mcap make_reader + json.loads", mcap_decode(json.loads), count)]
    if orjson is not None:
        runs.append(("mcap make_reader + orjson.loads", mcap_decode(orjson.loads), count))
    runs.append(("reader.messages()", ours, count))
    runs.append(("reader.messages([/aisle/state])", ours_state, 400))
    for name, run, n in runs:
        progress(f"reading: {name}")
        took = _timed(run, 3)
        report.read.append(
            {"reader": name, "messages": n, "us_per_message": took / n * 1e6, "seconds": took}
        )


# --------------------------------------------------------------------------- SIGKILL

KILL_CHILD = textwrap.dedent(
    """
    import sys
    sys.path[:0] = [{bench!r}, {repo!r}]
    from log_writers import kill_child_writer, kill_messages
    write = kill_child_writer({writer!r}, {path!r}, {chunk})
    sent = 0
    for name, t, msg in kill_messages({robots}, {stop}):
        write(name, t, msg)
        sent += 1
    print(sent, flush=True)
    sys.stdin.read()
    """
)


def kill_messages(robots: int, stop: int) -> Iterator[tuple[str, int, dict[str, Any]]]:
    """The first ``stop`` messages of a run, tick after tick: topic, log time, message."""
    values = fleet_values(robots, 8)
    sent = 0
    for tick in itertools.count():
        for name, msg in tick_messages(values[tick % 8], tick):
            if sent == stop:
                return
            yield name, tick * 50_000_000, msg
            sent += 1


def kill_child_writer(writer: str, path: str, chunk: int) -> Callable[[str, int, Any], None]:
    """In the child: a write function for one writer, left open for the kill."""
    if writer == "recorder":
        return Recorder(path, chunk_size=chunk).write
    if writer == "mcap-buffered":
        w, ids = mcap_writer(Path(path), chunk)

        def add(name: str, t: int, msg: Any) -> None:
            w.add_message(mcap_channel(w, ids, name), t, encode(msg), t)

        return add
    ctx = Context()
    keep = foxglove.open_mcap(path, context=ctx, writer_options=sdk_options(chunk))
    chans: dict[str, Any] = {"_writer": keep}

    def log(name: str, t: int, msg: Any) -> None:
        if name not in chans:
            spec = topic_spec(name)
            schema = Schema(name=spec.schema_name, encoding="jsonschema", data=spec.schema_data)
            chans[name] = foxglove.Channel(
                name, schema=schema, message_encoding="json", context=ctx
            )
        chans[name].log(encode(msg), log_time=t)

    return log


def recoverable(path: Path) -> tuple[int, int]:
    """Messages and chunks that a tolerant stream read gets out of a file."""
    messages = chunks = 0
    with open(path, "rb") as f:
        try:
            for record in StreamReader(f, emit_chunks=True).records:
                if isinstance(record, Chunk):
                    inner = breakup_chunk(record, validate_crc=True)
                    chunks += 1
                    messages += sum(isinstance(r, Message) for r in inner)
        except Exception:
            pass  # the cut-off tail: everything before it is counted
    return messages, chunks


def kill_run(writer: str, robots: int, stop: int, chunk: int, path: Path) -> int:
    """Run a child that hands ``stop`` messages to ``writer``, SIGKILL it; messages it sent."""
    path.unlink(missing_ok=True)
    here, repo = str(Path(__file__).parent), str(REPO)
    code = KILL_CHILD.format(
        bench=here, repo=repo, robots=robots, writer=writer, path=str(path), stop=stop, chunk=chunk
    )
    child = subprocess.Popen(
        [sys.executable, "-c", code], stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True
    )
    assert child.stdout is not None
    sent = int(child.stdout.readline())
    child.send_signal(signal.SIGKILL)
    child.wait()
    return sent


def held_in_memory(robots: int, stop: int, chunk: int, path: Path) -> int:
    """Messages of the first ``stop`` that a recorder has not yet put in a closed chunk."""
    path.unlink(missing_ok=True)
    with Recorder(path, chunk_size=chunk) as rec:
        for name, t, msg in kill_messages(robots, stop):
            rec.write(name, t, msg)
        return stop - recoverable(path)[0]


def measure_kill(report: Report, robots: int, tmp: Path) -> None:
    """Hand messages to each writer in a child, SIGKILL it, count what can be read back.

    Each writer is killed at three points (after 7700, 7730 and 7760 messages, 100 ticks and
    a part). Only the open chunk should be lost: "open chunk" adds up what a recorder in this
    process still holds in memory at the same points, the least any writer can lose.
    """
    stops = (7700, 7730, 7760)
    writers = ["recorder", "mcap-buffered"] + (["foxglove-sdk"] if foxglove is not None else [])
    for chunk in (CHUNK, 16 * 1024):
        held = sum(held_in_memory(robots, s, chunk, tmp / "held.mcap") for s in stops)
        for writer in writers:
            progress(f"SIGKILL: {writer}, {chunk // 1024} KiB chunks")
            sent = got = 0
            for stop in stops:
                path = tmp / f"kill-{writer}.mcap"
                sent += kill_run(writer, robots, stop, chunk, path)
                got += recoverable(path)[0]
            report.kill.append(
                {
                    "writer": writer,
                    "chunk_kib": chunk // 1024,
                    "sent": sent,
                    "recovered": got,
                    "lost": sent - got,
                    "open_chunk": held,
                    "lost_beyond_open_chunk": sent - got - held,
                }
            )


# --------------------------------------------------------------------------- checks


def file_digest(path: Path) -> str:
    """SHA-256 of a whole file."""
    return hashlib.sha256(path.read_bytes()).hexdigest()


def measure_checks(report: Report, values: list[Values], tmp: Path) -> None:
    """Exact sim-time log times, metadata, attachments and byte-identical reruns per writer."""
    msgs = [(n, m) for tick in range(40) for n, m in tick_messages(values[tick % VARIANTS], tick)]
    times = [i * 50_000_000 for i in range(len(msgs))]

    def rec(path: Path) -> None:
        path.unlink(missing_ok=True)
        with Recorder(path) as r:
            r.metadata("aisle", {"schema_version": SCHEMA_VERSION})
            r.attach("scenario.yaml", b"name: x\n", "application/yaml")
            for (name, msg), t in zip(msgs, times, strict=True):
                r.write(name, t, msg)

    def sdk(path: Path) -> None:
        path.unlink(missing_ok=True)
        ctx = Context()
        w = foxglove.open_mcap(path, context=ctx, writer_options=sdk_options())
        w.write_metadata("aisle", {"schema_version": SCHEMA_VERSION})
        w.attach(log_time=0, create_time=0, name="scenario.yaml", media_type="x", data=b"n")
        chans: dict[str, Any] = {}
        for (name, msg), t in zip(msgs, times, strict=True):
            if name not in chans:
                spec = topic_spec(name)
                schema = Schema(name=spec.schema_name, encoding="jsonschema", data=spec.schema_data)
                chans[name] = foxglove.Channel(
                    name, schema=schema, message_encoding="json", context=ctx
                )
            chans[name].log(encode(msg), log_time=t)
        w.close()

    makers = [("recorder", rec)] + ([("foxglove-sdk", sdk)] if foxglove is not None else [])
    for name, make in makers:
        one, two = tmp / f"check-{name}-1.mcap", tmp / f"check-{name}-2.mcap"
        make(one)
        make(two)
        with open(one, "rb") as f:
            r = make_reader(f)
            got = [(m.log_time, m.publish_time) for _, _, m in r.iter_messages()]
            header = r.get_header()
            meta = len(list(r.iter_metadata()))
            att = len(list(r.iter_attachments()))
        report.checks.append(
            {
                "writer": name,
                "library": header.library,
                "log_time_exact": [t for t, _ in got] == times,
                "publish_equals_log": all(a == b for a, b in got),
                "metadata_records": meta,
                "attachments": att,
                "identical_rerun": file_digest(one) == file_digest(two),
            }
        )


# --------------------------------------------------------------------------- output


def print_report(report: Report) -> None:
    """The tables."""
    env = ", ".join(f"{k} {v}" for k, v in report.environment.items())
    print(f"# log writers, {report.robots} robots ({env})\n")
    print("Building our message dicts from numpy values (us/message):")
    print("  " + ", ".join(f"{k} {v:.1f}" for k, v in report.build_us.items()) + "\n")
    head = ["writer", *(f"{k} us" for k in KINDS), *(f"{k} B" for k in KINDS), "note"]
    rows = []
    for name in dict.fromkeys(r.writer for r in report.write):
        mine = {r.kind: r for r in report.write if r.writer == name}
        rows.append(
            [
                name,
                *(f"{mine[k].us_per_message:.1f}" for k in KINDS),
                *(f"{mine[k].bytes_per_message:.0f}" for k in KINDS),
                "; ".join(dict.fromkeys(r.note for r in mine.values() if r.note)),
            ]
        )
    print("Per-message write cost (median; encode + write, chunking and zstd amortised):")
    print(render_table(head, rows))
    t = report.tick
    print(
        f"\nA full tick ({t['messages_per_tick']} messages, {t['json_bytes_per_tick']} B of JSON)"
        f" built and written through the recorder: {t['us_per_tick']:.0f} us"
        f" ({100 * t['share_of_50ms']:.1f}% of a 50 ms tick), "
        f"{t['file_bytes_per_tick']:.0f} B on disk per tick\n"
    )
    head = ["chunk KiB", "us/tick", "file B/tick", "chunks", "ticks/chunk", "read us/tick"]
    rows = [
        [
            str(c["chunk_kib"]),
            f"{c['us_per_tick']:.0f}",
            f"{c['file_bytes_per_tick']:.0f}",
            str(c["chunks"]),
            f"{c['ticks_per_chunk']:.1f}",
            f"{c['read_us_per_tick']:.0f}",
        ]
        for c in report.chunks
    ]
    print("Chunk size (400 ticks through the recorder; a SIGKILL loses at most one chunk):")
    print(render_table(head, rows) + "\n")
    head = ["reader", "messages", "us/message", "seconds"]
    rows = [
        [r["reader"], str(r["messages"]), f"{r['us_per_message']:.1f}", f"{r['seconds']:.3f}"]
        for r in report.read
    ]
    print("Reading back the 128 KiB file:")
    print(render_table(head, rows) + "\n")
    if report.kill:
        keys = ["chunk_kib", "sent", "recovered", "lost", "open_chunk", "lost_beyond_open_chunk"]
        head = ["writer", "chunk KiB", "sent", "recovered", "lost", "open chunk", "beyond"]
        rows = [[k["writer"], *(str(k[c]) for c in keys)] for k in report.kill]
        print("SIGKILL at three points after the messages were handed to the writer (summed):")
        print(render_table(head, rows) + "\n")
    head = ["writer", "library", "exact log time", "publish=log", "metadata", "attach", "rerun"]
    rows = [
        [
            c["writer"],
            c["library"],
            str(c["log_time_exact"]),
            str(c["publish_equals_log"]),
            str(c["metadata_records"]),
            str(c["attachments"]),
            "identical" if c["identical_rerun"] else "differs",
        ]
        for c in report.checks
    ]
    print("Requirements, checked by reading the files back with mcap's reader:")
    print(render_table(head, rows))


def main(argv: list[str] | None = None) -> int:
    """Measure, print, and optionally write JSON."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robots", type=int, default=50)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--json", type=Path, default=None)
    parser.add_argument("--no-kill", action="store_true", help="skip the SIGKILL subprocesses")
    args = parser.parse_args(argv)
    packages = ["mcap", "zstandard"] + (["orjson"] if orjson else [])
    packages += ["foxglove-sdk"] if foxglove else []
    report = Report(environment(packages), args.robots)
    values = fleet_values(args.robots)
    with tempfile.TemporaryDirectory(prefix="aisle-bench-") as d:
        tmp = Path(d)
        for kind in KINDS:
            measure_kind(report, kind, values, args.repeats, tmp)
        measure_tick(report, values, args.repeats, tmp)
        measure_chunks(report, values, tmp)
        measure_reads(report, tmp)
        if not args.no_kill:
            measure_kill(report, args.robots, tmp)
        measure_checks(report, values, tmp)
    print_report(report)
    save_json(args.json, asdict(report))
    return 0


if __name__ == "__main__":
    sys.exit(main())
