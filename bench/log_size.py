"""What an episode log costs on disk: MB per robot-hour of sim time, in all and per topic.

A topic's compressed size is its messages' data alone cut into chunks of the recorder's size
and compressed as the recorder does (zstd), so the topics add up to about the file's
message bytes; the file's own size includes the records' framing, indexes and summary.

    .venv/bin/python bench/log_size.py logs/large.mcap logs/shift.mcap [--json out.json]
"""

from __future__ import annotations

import argparse
import json
import re
import sys
from collections import defaultdict
from dataclasses import asdict, dataclass, field
from pathlib import Path

import zstandard
from mcap.reader import make_reader

from runner.log.recorder import DEFAULT_CHUNK_SIZE

_ROBOT = re.compile(r"/robots/[^/]+/")


@dataclass
class TopicSize:
    """One topic (per-robot topics merged): messages, raw and compressed bytes."""

    messages: int = 0
    raw_bytes: int = 0
    compressed_bytes: int = 0
    mb_per_robot_hour: float = 0.0


@dataclass
class LogSize:
    """A log's size against its robot-hours of sim time."""

    path: str
    robots: int
    sim_s: float
    file_bytes: int
    mb_per_robot_hour: float
    topics: dict[str, TopicSize] = field(default_factory=dict)


def _compressed(datas: list[bytes], chunk_size: int) -> int:
    """zstd bytes of ``datas`` cut into chunks of about ``chunk_size`` raw bytes."""
    total, chunk, held = 0, [], 0
    for d in datas:
        chunk.append(d)
        held += len(d)
        if held >= chunk_size:
            total += len(zstandard.compress(b"".join(chunk)))
            chunk, held = [], 0
    if chunk:
        total += len(zstandard.compress(b"".join(chunk)))
    return total


def measure(path: Path, chunk_size: int = DEFAULT_CHUNK_SIZE) -> LogSize:
    """Sizes of one log, per topic and in all, per robot-hour."""
    datas: dict[str, list[bytes]] = defaultdict(list)
    with path.open("rb") as f:
        reader = make_reader(f)
        run = {m.name: m.metadata for m in reader.iter_metadata()}.get("aisle", {})
        robots = len(json.loads(run.get("robots", "{}")))
        end = 0
        for _, channel, message in reader.iter_messages(log_time_order=False):
            datas[_ROBOT.sub("/robots/*/", channel.topic)].append(message.data)
            end = max(end, message.log_time)
    robot_hours = max(robots, 1) * (end / 1e9) / 3600.0 or 1.0
    size = path.stat().st_size
    out = LogSize(str(path), robots, end / 1e9, size, size / 1e6 / robot_hours)
    for topic in sorted(datas):
        d = datas[topic]
        comp = _compressed(d, chunk_size)
        out.topics[topic] = TopicSize(len(d), sum(map(len, d)), comp, comp / 1e6 / robot_hours)
    return out


def main() -> int:
    """Print each log's table; optionally write JSON."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("logs", nargs="+", type=Path)
    ap.add_argument("--chunk-size", type=int, default=DEFAULT_CHUNK_SIZE)
    ap.add_argument("--json", type=Path)
    args = ap.parse_args()
    results = [measure(p, args.chunk_size) for p in args.logs]
    for r in results:
        print(
            f"{r.path}: {r.robots} robots x {r.sim_s:.1f} s, {r.file_bytes / 1e6:.2f} MB, "
            f"{r.mb_per_robot_hour:.2f} MB per robot-hour"
        )
        print(f"  {'topic':24} {'messages':>9} {'raw MB':>8} {'zstd MB':>8} {'MB/robot-h':>10}")
        for topic, t in sorted(r.topics.items(), key=lambda kv: -kv[1].compressed_bytes):
            print(
                f"  {topic:24} {t.messages:9d} {t.raw_bytes / 1e6:8.2f} "
                f"{t.compressed_bytes / 1e6:8.2f} {t.mb_per_robot_hour:10.3f}"
            )
    if args.json:
        args.json.write_text(json.dumps([asdict(r) for r in results], indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
