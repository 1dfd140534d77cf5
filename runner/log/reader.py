"""Reading an episode log back: streaming, one chunk in memory at a time, and tolerant of a
run that was killed.

A finished log is opened through its summary (header, metadata and attachment indexes,
statistics). A log without a valid footer, as a killed run leaves it, is scanned record by
record up to the damage: it is ``truncated``, and :meth:`LogReader.messages` yields every
message of every complete chunk and stops cleanly where the file ends. Damage anywhere but at
the end of the file, a file that is not MCAP, and an MCAP file without Aisle's metadata each
raise one LogError naming the file.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterable, Iterator, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO, Any, NamedTuple

from mcap.reader import SeekingReader
from mcap.records import Attachment, Channel, Chunk, DataEnd, Header, Message, Metadata
from mcap.stream_reader import StreamReader, breakup_chunk
from mcap.well_known import MessageEncoding
from mcap.writer import MCAP0_MAGIC

from runner.log.encoding import decode
from runner.log.errors import CorruptLogError, ForeignLogError, LogError
from runner.log.proto import decode_fleet_state
from runner.log.topics import METADATA_NAME, SCHEMA_VERSION, STATE

RECORD_SIZE_LIMIT = 1 << 30
"""No record of an Aisle log comes near 1 GiB; a longer length field is damage."""


@dataclass(frozen=True)
class LogHeader:
    """The MCAP header: profile and the writing library."""

    profile: str
    library: str


@dataclass(frozen=True)
class LogAttachment:
    """A file stored in the log, such as the scenario YAML."""

    name: str
    media_type: str
    log_time_ns: int
    data: bytes


class LogMessage(NamedTuple):
    """One decoded message: its topic, log time (simulation ns) and content (the JSON object,
    or for /aisle/state :func:`runner.log.proto.decode_fleet_state`'s fields)."""

    topic: str
    log_time_ns: int
    message: dict[str, Any]


@dataclass(frozen=True)
class _Contents:
    """What opening a log learns before any message is read."""

    header: LogHeader
    metadata: dict[str, dict[str, str]]
    attachments: tuple[LogAttachment, ...]
    truncated: bool
    last_log_time_ns: int | None
    message_count: int | None
    channels: dict[int, Channel] = field(default_factory=dict)
    chunk_channels: dict[int, frozenset[int]] = field(default_factory=dict)


def _attachment(record: Attachment) -> LogAttachment:
    """Our frozen view of an attachment record."""
    return LogAttachment(record.name, record.media_type, record.log_time, bytes(record.data))


def _at_end(f: IO[bytes]) -> bool:
    """True when the reader has consumed the whole file: damage there is a cut-off tail."""
    return f.tell() >= os.fstat(f.fileno()).st_size


def _records(f: IO[bytes]) -> Iterator[Any]:
    """Top-level records from the start, chunks left whole."""
    f.seek(0)
    return StreamReader(f, emit_chunks=True, record_size_limit=RECORD_SIZE_LIMIT).records


def _from_summary(f: IO[bytes], size: int) -> _Contents | None:
    """The contents of a finished log from its summary section, or None if it has none."""
    if size < 2 * len(MCAP0_MAGIC):
        return None
    f.seek(size - len(MCAP0_MAGIC))
    if f.read(len(MCAP0_MAGIC)) != MCAP0_MAGIC:
        return None
    f.seek(0)
    try:
        reader = SeekingReader(f, record_size_limit=RECORD_SIZE_LIMIT)
        header = reader.get_header()
        summary = reader.get_summary()
        if summary is None:
            return None
        metadata = {m.name: dict(m.metadata) for m in reader.iter_metadata()}
        attachments = tuple(_attachment(a) for a in reader.iter_attachments())
    except Exception:
        return None  # a broken summary: the scan decides what the file is
    stats = summary.statistics
    count = stats.message_count if stats is not None else None
    last = stats.message_end_time if stats is not None and stats.message_count else None
    chunks = {
        c.chunk_start_offset + c.chunk_length: frozenset(c.message_index_offsets)
        for c in summary.chunk_indexes
    }
    head = LogHeader(header.profile, header.library)
    return _Contents(head, metadata, attachments, False, last, count, summary.channels, chunks)


def _scan(f: IO[bytes], path: Path) -> _Contents:
    """The contents of a log read record by record, up to its end or to a cut-off tail."""
    records = _records(f)
    header: Header | None = None
    metadata: dict[str, dict[str, str]] = {}
    attachments: list[LogAttachment] = []
    last: int | None = None
    truncated = True
    while True:
        try:
            record = next(records)
        except StopIteration:
            truncated = False
            break
        except Exception as err:
            if header is not None and _at_end(f):
                break
            raise CorruptLogError(
                f"log file '{path}' is damaged ({err or type(err).__name__})"
            ) from err
        if header is None and not isinstance(record, Header):
            raise CorruptLogError(f"log file '{path}' does not start with an MCAP header")
        if isinstance(record, Header):
            header = record
        elif isinstance(record, Metadata):
            metadata.setdefault(record.name, dict(record.metadata))
        elif isinstance(record, Attachment):
            attachments.append(_attachment(record))
        elif isinstance(record, Chunk):
            last = max(last or 0, record.message_end_time)
        elif isinstance(record, DataEnd):
            truncated = False
            break
    if header is None:
        raise CorruptLogError(f"log file '{path}' has no MCAP header")
    head = LogHeader(header.profile, header.library)
    return _Contents(head, metadata, tuple(attachments), truncated, last, None)


class LogReader:
    """An opened Aisle log: header, metadata, attachments, and its messages on demand."""

    def __init__(self, path: str | os.PathLike[str]) -> None:
        """Read all but the messages; a LogError if the file is not an Aisle log of this version."""
        self.path = Path(path)
        with self._open() as f:
            size = os.fstat(f.fileno()).st_size
            if f.read(len(MCAP0_MAGIC)) != MCAP0_MAGIC:
                raise ForeignLogError(f"log file '{self.path}' is not an MCAP file")
            contents = _from_summary(f, size) or _scan(f, self.path)
        self.header = contents.header
        self.metadata = contents.metadata
        self.attachments = contents.attachments
        self.truncated = contents.truncated
        self.last_log_time_ns = contents.last_log_time_ns
        self.message_count = contents.message_count
        self._channels = contents.channels
        self._chunk_channels = contents.chunk_channels
        run = self.metadata.get(METADATA_NAME)
        if run is None or "schema_version" not in run:
            raise ForeignLogError(
                f"log file '{self.path}' is MCAP but not an Aisle log (no '{METADATA_NAME}' "
                "metadata with a schema_version)"
            )
        self.schema_version = run["schema_version"]
        if self.schema_version != SCHEMA_VERSION:
            raise LogError(
                f"log file '{self.path}' has log schema version {self.schema_version!r}; "
                f"this Aisle reads version {SCHEMA_VERSION!r}"
            )

    def _open(self) -> IO[bytes]:
        """The file opened for reading, or a LogError naming it."""
        try:
            return open(self.path, "rb")
        except FileNotFoundError as err:
            raise LogError(f"log file '{self.path}' not found") from err
        except OSError as err:
            raise LogError(f"log file '{self.path}' cannot be read: {err.strerror}") from err

    @property
    def run(self) -> dict[str, str]:
        """The ``aisle`` metadata record: schema version, seed, scenario, planners, versions."""
        return self.metadata[METADATA_NAME]

    def attachment(self, name: str) -> bytes:
        """The data of the attachment called ``name``."""
        for a in self.attachments:
            if a.name == name:
                return a.data
        raise LogError(f"log file '{self.path}' has no attachment '{name}'")

    def messages(self, topics: Iterable[str] | None = None) -> Iterator[LogMessage]:
        """Every message, or those on ``topics``, in file order, up to a cut-off tail."""
        table = _Topics(self.path, None if topics is None else set(topics))
        for channel in self._channels.values():
            table.note(channel)
        with self._open() as f:
            records = _records(f)
            while True:
                try:
                    record = next(records)
                except StopIteration:
                    return
                except Exception as err:
                    if self.truncated and _at_end(f):
                        return
                    raise _damaged(self.path, err) from err
                if isinstance(record, DataEnd):
                    return
                if not isinstance(record, Chunk):
                    items = [record]
                elif table.skips(self._chunk_channels.get(f.tell())):
                    continue
                else:
                    try:
                        items = breakup_chunk(record, validate_crc=True)
                    except Exception as err:
                        raise _damaged(self.path, err) from err
                for item in items:
                    if isinstance(item, Channel):
                        table.note(item)
                    elif isinstance(item, Message) and (topic := table.topic(item)) is not None:
                        try:
                            message = table.decode(item)
                        except (ValueError, IndexError, UnicodeDecodeError) as err:
                            raise _damaged(self.path, err) from err
                        yield LogMessage(topic, item.log_time, message)


def _damaged(path: Path, err: BaseException) -> CorruptLogError:
    """The error for damage found while reading messages."""
    return CorruptLogError(f"log file '{path}' is damaged ({err or type(err).__name__})")


class _Topics:
    """Channel ids to topics while reading, None for channels the caller did not ask for."""

    def __init__(self, path: Path, wanted: set[str] | None) -> None:
        """No channels known yet; ``wanted`` None keeps every topic."""
        self._path = path
        self._wanted = wanted
        self._topics: dict[int, str | None] = {}
        self._decoders: dict[int, Callable[[bytes], Mapping[str, Any]]] = {}

    def note(self, channel: Channel) -> None:
        """Learn a channel: JSON, or protobuf for the fleet state alone."""
        expected = MessageEncoding.Protobuf if channel.topic == STATE else MessageEncoding.JSON
        if channel.message_encoding != expected:
            raise ForeignLogError(
                f"log file '{self._path}': topic {channel.topic} is encoded as "
                f"{channel.message_encoding!r}, not {expected}"
            )
        keep = self._wanted is None or channel.topic in self._wanted
        self._topics[channel.id] = channel.topic if keep else None
        self._decoders[channel.id] = decode_fleet_state if channel.topic == STATE else decode

    def decode(self, message: Message) -> dict[str, Any]:
        """A message's content by its channel's encoding."""
        return self._decoders[message.channel_id](message.data)  # type: ignore[return-value]

    def skips(self, held: frozenset[int] | None) -> bool:
        """True for a chunk that the summary says holds no message on a wanted topic."""
        if self._wanted is None or held is None:
            return False
        return not any(self._topics.get(i) is not None for i in held)

    def topic(self, message: Message) -> str | None:
        """The topic of a message, None if unwanted; a message on no known channel is damage."""
        if message.channel_id not in self._topics:
            raise CorruptLogError(
                f"log file '{self._path}' has a message on unknown channel {message.channel_id}"
            )
        return self._topics[message.channel_id]


def open_log(path: str | os.PathLike[str]) -> LogReader:
    """Open an Aisle log for reading; LogError (naming the file) if it cannot be one."""
    return LogReader(path)
