"""Writing an episode log: one MCAP file, finished however the run ends.

Writer, chosen by ``bench/log_writers.py`` (figures and the full comparison in
``bench/README.md``): the ``mcap`` package's own writer, JSON messages encoded by orjson and
the fleet state as protobuf (:mod:`runner.log.proto`), on a write-through stream. stdlib
json was three to four times slower on large messages; foxglove-sdk's writer keeps completed
chunks in a user-space buffer (killed, it lost messages beyond the open chunk; this recorder
none) and is a 54 MB dependency beside the ``mcap`` package that reading needs anyway.

The writer keeps a chunk in memory until it passes ``chunk_size`` uncompressed bytes (or,
with ``chunk_seconds``, spans that much log time) and then writes the compressed chunk and
its message indexes straight to the OS, so a process killed with SIGKILL leaves every
completed chunk on disk and loses at most the open one (an episode's: 1 MiB or 4 s of sim
time). On close, on an exception and on Ctrl-C in the caller's with-block, and at
interpreter exit for a recorder never closed, the file is finished with its summary and
index; a Ctrl-C that arrives during a write or the finish is held until it is done, so it
cannot tear a record.

Channels are registered from :mod:`runner.log.channels` on a topic's first message. Log and
publish times are the given simulation time; each channel numbers its messages.
"""

from __future__ import annotations

import io
import operator
import os
import signal
import threading
import time
import weakref
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from types import FrameType, TracebackType
from typing import Any

from mcap.writer import LIBRARY_IDENTIFIER, CompressionType, Writer

from runner.log.channels import topic_spec
from runner.log.encoding import encode
from runner.log.errors import LogError
from runner.log.proto import FleetState
from runner.log.topics import PROFILE, SCHEMA_VERSION

DEFAULT_CHUNK_SIZE = 128 * 1024
"""Uncompressed bytes per chunk: what a SIGKILL can lose at most, and the unit of reading."""

LIBRARY = f"aisle log schema {SCHEMA_VERSION}; {LIBRARY_IDENTIFIER}"
_COMPRESSION = {
    "zstd": CompressionType.ZSTD,
    "lz4": CompressionType.LZ4,
    "none": CompressionType.NONE,
}


@dataclass(frozen=True)
class RecorderStats:
    """What a recorder has written so far and the wall time its calls took."""

    messages: int
    message_bytes: int
    file_bytes: int
    write_seconds: float


class _WriteThrough:
    """The stream mcap's writer writes to: every write goes straight to the OS."""

    def __init__(self, raw: io.FileIO) -> None:
        """Write to ``raw``, counting the bytes."""
        self._raw = raw
        self._position = 0

    def write(self, data: bytes) -> int:
        """Write all of ``data`` with no user-space buffer in between."""
        view = memoryview(data)
        while view:
            view = view[self._raw.write(view) :]
        self._position += len(data)
        return len(data)

    def tell(self) -> int:
        """Bytes written so far (mcap's writer records offsets with it)."""
        return self._position

    def flush(self) -> None:
        """Nothing is held back, so there is nothing to flush."""

    def close(self) -> None:
        """Close the file."""
        self._raw.close()


class _HeldInterrupt:
    """Holds Ctrl-C (SIGINT) while a record is being written and raises it right after."""

    def __init__(self) -> None:
        """Take over SIGINT, if this is the main thread and nobody else has."""
        self._busy = False
        self._pending = False
        self._previous: Any = None
        self._installed = (
            threading.current_thread() is threading.main_thread()
            and signal.getsignal(signal.SIGINT) is signal.default_int_handler
        )
        if self._installed:
            self._previous = signal.signal(signal.SIGINT, self._handle)

    def _handle(self, signum: int, frame: FrameType | None) -> None:
        """Raise at once between records; note it for later while one is being written."""
        if not self._busy:
            raise KeyboardInterrupt
        self._pending = True

    def __enter__(self) -> None:
        """A record is being written: hold Ctrl-C."""
        self._busy = True

    def __exit__(self, *exc: object) -> None:
        """The record is whole: raise a Ctrl-C that came meanwhile."""
        self._busy = False
        if self._pending:
            self._pending = False
            raise KeyboardInterrupt

    def restore(self) -> None:
        """Put the previous SIGINT handler back."""
        if self._installed and signal.getsignal(signal.SIGINT) == self._handle:
            signal.signal(signal.SIGINT, self._previous)
        self._installed = False


def _log_time(value: int) -> int:
    """A log time as a plain int: non-negative integer nanoseconds (numpy integers too)."""
    try:
        t = operator.index(value)
    except TypeError:
        t = -1
    if isinstance(value, bool) or t < 0:
        raise ValueError(f"log times are non-negative integer nanoseconds, got {value!r}")
    return t


def _finish(writer: Writer, stream: _WriteThrough) -> None:
    """Write the last chunk, the summary and the footer, then close the file."""
    try:
        writer.finish()
    finally:
        stream.close()


def _open_new(path: Path, overwrite: bool) -> io.FileIO:
    """Open ``path`` for writing, or raise a LogError that names it; nothing is written."""
    parent = path.parent
    if not parent.is_dir():
        why = "is not a directory" if parent.exists() else "does not exist"
        raise LogError(f"log file '{path}': directory '{parent}' {why}")
    if path.is_dir():
        raise LogError(f"log file '{path}' is a directory")
    if path.exists() and not overwrite:
        raise LogError(f"log file '{path}' already exists (pass overwrite=True to replace it)")
    try:
        return io.FileIO(path, "w" if overwrite else "x")
    except OSError as err:
        raise LogError(f"log file '{path}' cannot be written: {err.strerror or err}") from err


class Recorder:
    """An open episode log: ``with Recorder(path) as rec: rec.write(topic, t_ns, message)``."""

    def __init__(
        self,
        path: str | os.PathLike[str],
        chunk_size: int = DEFAULT_CHUNK_SIZE,
        compression: str = "zstd",
        *,
        overwrite: bool = False,
        chunk_seconds: float | None = None,
    ) -> None:
        """Create the file (replacing one only with ``overwrite``) and write its header; with
        ``chunk_seconds``, a chunk is also closed once it spans that much log time, so large
        chunks (which compress better) still bound what a SIGKILL can lose in time."""
        if compression not in _COMPRESSION:
            raise ValueError(f"compression must be one of {', '.join(_COMPRESSION)}")
        if isinstance(chunk_size, bool) or not isinstance(chunk_size, int) or chunk_size <= 0:
            raise ValueError(f"chunk_size must be a positive int, got {chunk_size!r}")
        self.path = Path(path)
        self._stream = _WriteThrough(_open_new(self.path, overwrite))
        self._writer = Writer(
            self._stream,  # type: ignore[arg-type]
            chunk_size=chunk_size,
            compression=_COMPRESSION[compression],
        )
        if chunk_seconds is not None and not chunk_seconds > 0:
            raise ValueError(f"chunk_seconds must be positive, got {chunk_seconds!r}")
        self._chunk_span_ns = None if chunk_seconds is None else round(chunk_seconds * 1e9)
        self._chunk_opened_ns: int | None = None
        self._schemas: dict[str, int] = {}
        self._channels: dict[str, int] = {}
        self._sequence: dict[int, int] = {}
        self._messages = 0
        self._message_bytes = 0
        self._seconds = 0.0
        self._closed = False
        self._interrupt = _HeldInterrupt()
        self._finish = weakref.finalize(self, _finish, self._writer, self._stream)
        with self._interrupt:
            self._writer.start(profile=PROFILE, library=LIBRARY)

    def __enter__(self) -> Recorder:
        """The open recorder."""
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        """Finish the file however the block ended; the block's exception goes on."""
        self.close()

    @property
    def closed(self) -> bool:
        """True once the file is finished."""
        return self._closed

    @property
    def stats(self) -> RecorderStats:
        """Messages and bytes written so far and the wall time spent in this recorder."""
        return RecorderStats(
            self._messages, self._message_bytes, self._stream.tell(), self._seconds
        )

    def _check_open(self) -> None:
        """Refuse to write to a finished file."""
        if self._closed:
            raise LogError(f"log file '{self.path}' is already closed")

    def _channel(self, topic: str) -> int:
        """The channel id of ``topic``, registering its schema and channel the first time."""
        spec = topic_spec(topic)
        schema_id = self._schemas.get(spec.schema_name)
        if schema_id is None:
            schema_id = self._writer.register_schema(
                spec.schema_name, spec.schema_encoding, spec.schema_data
            )
            self._schemas[spec.schema_name] = schema_id
        channel_id = self._writer.register_channel(topic, spec.message_encoding, schema_id)
        self._channels[topic] = channel_id
        self._sequence[channel_id] = 0
        return channel_id

    def write(self, topic: str, log_time_ns: int, message: Mapping[str, Any] | FleetState) -> None:
        """Log one message (from a runner.log builder: a dict, or the fleet state) at
        simulation time ``log_time_ns``."""
        start = time.perf_counter()
        self._check_open()
        log_time_ns = _log_time(log_time_ns)
        data = message.encode() if isinstance(message, FleetState) else encode(message)
        with self._interrupt:
            channel_id = self._channels.get(topic)
            if channel_id is None:
                channel_id = self._channel(topic)
            sequence = self._sequence[channel_id] + 1
            self._sequence[channel_id] = sequence
            self._close_old_chunk(log_time_ns)
            self._writer.add_message(channel_id, log_time_ns, data, log_time_ns, sequence)
            self._messages += 1
            self._message_bytes += len(data)
            self._seconds += time.perf_counter() - start

    def _close_old_chunk(self, log_time_ns: int) -> None:
        """Close the open chunk when it spans ``chunk_seconds`` of log time by now."""
        span, opened = self._chunk_span_ns, self._chunk_opened_ns
        if span is None:
            return
        if opened is not None and log_time_ns - opened >= span:
            self._writer.flush()
            opened = None
        if opened is None:
            self._chunk_opened_ns = log_time_ns

    def attach(self, name: str, data: bytes, media_type: str, log_time_ns: int = 0) -> None:
        """Store a file (the scenario YAML, say) in the log; it is on disk when this returns."""
        start = time.perf_counter()
        self._check_open()
        log_time_ns = _log_time(log_time_ns)
        with self._interrupt:
            self._writer.add_attachment(log_time_ns, log_time_ns, name, media_type, bytes(data))
            self._seconds += time.perf_counter() - start

    def metadata(self, name: str, values: Mapping[str, str]) -> None:
        """Store a named record of string pairs; it is on disk when this returns."""
        start = time.perf_counter()
        self._check_open()
        bad = [k for k, v in values.items() if not isinstance(k, str) or not isinstance(v, str)]
        if bad:
            raise ValueError(f"metadata {name!r} values must be strings: {bad}")
        with self._interrupt:
            self._writer.add_metadata(name, dict(values))
            self._seconds += time.perf_counter() - start

    def close(self) -> None:
        """Write the last chunk, the summary and the footer, and close the file (idempotent)."""
        if self._closed:
            return
        start = time.perf_counter()
        self._closed = True
        try:
            with self._interrupt:
                self._finish()
        finally:
            self._interrupt.restore()
            self._seconds += time.perf_counter() - start
