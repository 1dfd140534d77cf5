"""runner.log.reader: streaming in file order, cut-off logs, damage, foreign files, flat memory."""

from __future__ import annotations

import itertools
import json
import tracemalloc
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from mcap.reader import make_reader
from mcap.records import Chunk, Message
from mcap.stream_reader import StreamReader, breakup_chunk
from mcap.writer import Writer

from runner.log.errors import CorruptLogError, ForeignLogError, LogError
from runner.log.messages import event, fleet_state, pose_in_frame
from runner.log.metadata import run_metadata
from runner.log.proto import FleetState, decode_fleet_state
from runner.log.reader import open_log
from runner.log.recorder import Recorder
from runner.log.topics import (
    EVENTS,
    METADATA_NAME,
    SCENARIO_ATTACHMENT,
    SCENARIO_MEDIA_TYPE,
    STATE,
    pose_topic,
)
from worlds.errors import AisleError

MS = 1_000_000
IDS = ["r1", "r2", "r3"]


def state(i: int, ids: list[str]) -> dict[str, Any]:
    """The fleet state at tick ``i``."""
    n = len(ids)
    xs = np.arange(n) + 0.01 * i
    values = {k: np.full(n, 0.1 * i) for k in ("v", "omega", "cmd_v", "cmd_omega")}
    return fleet_state(
        i * 50 * MS, ids, x=xs, y=np.ones(n), yaw=np.zeros(n), mode=["apf"] * n,
        force_x=np.zeros(n), force_y=np.zeros(n), clearance=np.full(n, 0.5), **values,
    )  # fmt: skip


def tick(i: int, ids: list[str] = IDS) -> list[tuple[str, int, dict[str, Any]]]:
    """One control tick: poses, the fleet state, and an event every 25th tick."""
    t = i * 50 * MS
    xs = np.arange(len(ids)) + 0.01 * i
    out = [(pose_topic(r), t, pose_in_frame(t, x, 1.0, 0.1)) for r, x in zip(ids, xs, strict=True)]
    out.append((STATE, t, state(i, ids)))
    if i % 25 == 0:
        out.append((EVENTS, t, event(t, "replan", "r1", float(i), 0.0, {"tick": i})))
    return out


def write_log(path: Path, ticks: int, chunk_size: int = 2048, ids: list[str] = IDS) -> list[Any]:
    """A finished log of ``ticks`` ticks; returns what was written, in order."""
    sent = [m for i in range(ticks) for m in tick(i, ids)]
    with Recorder(path, chunk_size=chunk_size) as rec:
        rec.metadata(METADATA_NAME, run_metadata(3, "reader", {}, {}))
        rec.attach(SCENARIO_ATTACHMENT, b"name: reader\n", SCENARIO_MEDIA_TYPE)
        for topic, t, msg in sent:
            rec.write(topic, t, msg)
    return sent


def comparable(m: Any) -> tuple[str, int, Any]:
    """A (topic, time, message) with a fleet state (built or read back) as plain lists."""
    topic, t, msg = m
    if topic == STATE:
        if isinstance(msg, FleetState):
            msg = msg.encode()
        fields = decode_fleet_state(msg) if isinstance(msg, bytes) else msg
        msg = {k: v.tolist() if isinstance(v, np.ndarray) else v for k, v in fields.items()}
    return (topic, t, msg)


def independent(path: Path, topics: list[str] | None = None) -> list[tuple[str, int, Any]]:
    """The messages as mcap's own reader sees them, JSON by stdlib json."""
    with open(path, "rb") as f:
        return [
            comparable((c.topic, m.log_time, m.data if c.topic == STATE else json.loads(m.data)))
            for _, c, m in make_reader(f).iter_messages(topics=topics, log_time_order=False)
        ]


def test_messages_stream_in_file_order_and_filter_by_topic(tmp_path: Path) -> None:
    path = tmp_path / "run.mcap"
    sent = write_log(path, 200)
    reader = open_log(path)
    assert not reader.truncated and reader.message_count == len(sent)
    assert reader.last_log_time_ns == 199 * 50 * MS
    got = [comparable(m) for m in reader.messages()]
    assert got == [comparable(m) for m in sent] == independent(path)
    for topics in ([EVENTS], [STATE, pose_topic("r2")], ["/not/there"]):
        want = [m for m in got if m[0] in topics]
        assert [comparable(m) for m in reader.messages(topics)] == want == independent(path, topics)
    assert len(want := [m for m in got if m[0] == EVENTS]) == 8 and want[1][2]["detail"] == {
        "tick": 25
    }


def chunk_ends(path: Path) -> list[tuple[int, int]]:
    """(end offset, messages up to there) of every chunk, by mcap's own stream reader."""
    ends, total = [], 0
    with open(path, "rb") as f:
        for record in StreamReader(f, emit_chunks=True).records:
            if isinstance(record, Chunk):
                total += sum(isinstance(r, Message) for r in breakup_chunk(record))
                ends.append((f.tell(), total))
    return ends


def test_a_cut_log_yields_every_complete_chunk_and_stops_cleanly(tmp_path: Path) -> None:
    whole = tmp_path / "whole.mcap"
    sent = write_log(whole, 120)
    data = whole.read_bytes()
    ends = chunk_ends(whole)
    assert len(ends) > 20
    first_end = ends[0][0]
    cuts = sorted(
        {first_end - 1, first_end, first_end + 3}
        | {(a + b) // 2 for (a, _), (b, _) in itertools.pairwise(ends[5:10])}
        | {ends[-1][0] - 10, ends[-1][0]}
    )
    for cut in cuts:
        path = tmp_path / f"cut-{cut}.mcap"
        path.write_bytes(data[:cut])
        reader = open_log(path)
        assert reader.truncated, cut
        expect = sent[: max([n for end, n in ends if end <= cut], default=0)]
        assert reader.last_log_time_ns == (expect[-1][1] if expect else None)
        assert [comparable(m) for m in reader.messages()] == [comparable(m) for m in expect], cut
        events = [comparable(m) for m in expect if m[0] == EVENTS]
        assert [comparable(m) for m in reader.messages([EVENTS])] == events
        assert reader.run["scenario"] == "reader"
        assert reader.attachment("scenario.yaml") == b"name: reader\n"


def test_a_log_cut_after_its_data_section_is_not_truncated(tmp_path: Path) -> None:
    whole = tmp_path / "whole.mcap"
    sent = write_log(whole, 40)
    with open(whole, "rb") as f:
        f.seek(-(8 + 29), 2)  # the footer record before the closing magic
        footer = f.read(29)
    summary_start = int.from_bytes(footer[9:17], "little")
    path = tmp_path / "no-summary.mcap"
    path.write_bytes(whole.read_bytes()[: summary_start + 5])
    reader = open_log(path)
    assert not reader.truncated
    assert len(list(reader.messages())) == len(sent)


def flip(data: bytes, at: int) -> bytes:
    """``data`` with the byte at ``at`` inverted."""
    return data[:at] + bytes([data[at] ^ 0xFF]) + data[at + 1 :]


def test_damage_inside_the_log_raises_a_clear_error(tmp_path: Path) -> None:
    whole = tmp_path / "whole.mcap"
    write_log(whole, 120)
    data = whole.read_bytes()
    ends = chunk_ends(whole)
    inside = (ends[4][0] + ends[5][0]) // 2  # compressed data of the sixth chunk

    bad = tmp_path / "bad-chunk.mcap"
    bad.write_bytes(flip(data, inside))
    reader = open_log(bad)  # the summary is intact; the damage shows when reading
    with pytest.raises(CorruptLogError, match=r"bad-chunk\.mcap' is damaged"):
        list(reader.messages())

    cut_and_bad = tmp_path / "cut-and-bad.mcap"
    cut_and_bad.write_bytes(flip(data, inside)[: ends[-3][0] + 7])
    reader = open_log(cut_and_bad)
    assert reader.truncated
    with pytest.raises(CorruptLogError, match=r"cut-and-bad\.mcap' is damaged"):
        list(reader.messages())

    torn = tmp_path / "torn.mcap"
    at = ends[4][0]  # the opcode and length of the record after the fifth chunk
    torn.write_bytes(data[:at] + b"\xff" * 9 + data[at + 9 : ends[-3][0]])
    with pytest.raises(CorruptLogError, match=r"torn\.mcap' is damaged"):
        open_log(torn)

    garbage = tmp_path / "garbage.mcap"
    garbage.write_bytes(data[:8] + bytes(range(7, 250)) * 40)
    with pytest.raises(CorruptLogError, match=r"garbage\.mcap' is damaged"):
        open_log(garbage)

    headless = tmp_path / "headless.mcap"
    data_end = bytes([0x0F]) + (4).to_bytes(8, "little") + bytes(4)
    headless.write_bytes(data[:8] + data_end + data[8:])
    with pytest.raises(CorruptLogError, match=r"headless\.mcap' does not start with an MCAP"):
        open_log(headless)


def test_foreign_and_missing_files_raise_one_clear_error(tmp_path: Path) -> None:
    text = tmp_path / "notes.txt"
    text.write_text("not a log\n")
    empty = tmp_path / "empty.mcap"
    empty.write_bytes(b"")
    plain = tmp_path / "plain.mcap"
    with open(plain, "wb") as f:
        w = Writer(f)
        w.start()
        w.add_metadata("other", {"x": "1"})
        w.finish()
    for path, kind, words in (
        (text, ForeignLogError, "is not an MCAP file"),
        (empty, ForeignLogError, "is not an MCAP file"),
        (plain, ForeignLogError, "is MCAP but not an Aisle log"),
        (tmp_path / "absent.mcap", LogError, "not found"),
    ):
        with pytest.raises(kind, match=words) as caught:
            open_log(path)
        assert isinstance(caught.value, AisleError)
        assert f"'{path}'" in str(caught.value) and "\n" not in str(caught.value)

    future = tmp_path / "future.mcap"
    with Recorder(future) as rec:
        rec.metadata(METADATA_NAME, {"schema_version": "99"})
    with pytest.raises(LogError, match="schema version '99'"):
        open_log(future)


def test_reading_streams_with_flat_memory(tmp_path: Path) -> None:
    path = tmp_path / "big.mcap"
    ids = [f"r{i:02d}" for i in range(50)]
    with Recorder(path, chunk_size=128 * 1024) as rec:
        rec.metadata(METADATA_NAME, run_metadata(3, "big", {}, {}))
        for i in range(2400):
            rec.write(STATE, i * 50 * MS, state(i, ids))
        written = rec.stats.message_bytes
    assert written > 3_000_000

    def peak(read: Any) -> int:
        tracemalloc.start()
        try:
            read()
            return tracemalloc.get_traced_memory()[1]
        finally:
            tracemalloc.stop()

    def count() -> int:
        return sum(len(m.message["x"]) for m in open_log(path).messages())

    streamed = peak(count)
    kept = peak(lambda: list(open_log(path).messages()))
    assert streamed < 2_000_000 < written < kept
