"""/aisle/state as protobuf: the fleet's columns, packed, in a schema Foxglove plots.

A fleet state is fixed-size numeric rows, which JSON writes as 17-digit text that compresses
poorly and parses slowly. The columns the metrics are computed from (x, y, v, clearance) are
whole millimetres in zig-zag varints, two or three bytes each: the runner computes its
metrics from the same millimetres (:func:`planners.episode_metrics.sampled`), so a log gives
the live figures bit for bit; a value that is not finite has a marker of its own. The movers'
poses are packed float64, every bit kept. The view-only columns (heading, yaw rate,
commands, potential-field force) are whole milli-units (mrad, mm/s, mrad/s, 1/1000 of a
force unit), one or two bytes each. The wire format is written and read here directly (a
few tags, lengths and numpy buffers), and so is the schema: a FileDescriptorSet as MCAP's
protobuf schema encoding asks for, which Foxglove reads to decode and plot the fields by
name.
"""

from __future__ import annotations

import functools
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

SCHEMA_NAME = "aisle.FleetState"

# Field numbers of aisle.FleetState and google.protobuf.Timestamp.
_TIMESTAMP, _ROBOTS, _MODE, _OBSTACLES = 1, 2, 3, 4
EXACT_COLUMNS: tuple[tuple[str, str], ...] = (
    ("x", "x_mm"),
    ("y", "y_mm"),
    ("v", "v_mm_s"),
    ("clearance", "clearance_mm"),
)
"""Per-robot columns the metrics are computed from, by builder name and field name, in whole
millimetres (mm/s): exactly the numbers the runner's samples hold."""
_MM = 1000.0
#: Markers of values that are not finite in a millimetre column: +inf, -inf and NaN.
_MM_INF, _MM_NEG_INF, _MM_NAN = 2**40, -(2**40), -(2**40) - 1
MILLI_COLUMNS: tuple[tuple[str, str], ...] = (
    ("yaw", "yaw_mrad"),
    ("omega", "omega_mrad_s"),
    ("cmd_v", "cmd_v_mm_s"),
    ("cmd_omega", "cmd_omega_mrad_s"),
    ("force_x", "force_x_milli"),
    ("force_y", "force_y_milli"),
)
"""Per-robot view-only columns, by builder name and field name, in whole milli-units."""
OBSTACLE_COLUMNS: tuple[str, ...] = ("obstacle_x", "obstacle_y", "obstacle_yaw")
"""Per-mover float64 columns, exact."""

_EXACT_FIELD = dict(EXACT_COLUMNS)
_MMS = {name: 10 + i for i, (name, _) in enumerate(EXACT_COLUMNS)}
_DOUBLES = {name: 10 + len(EXACT_COLUMNS) + i for i, name in enumerate(OBSTACLE_COLUMNS)}
_MILLIS = {name: 20 + i for i, (name, _) in enumerate(MILLI_COLUMNS)}
_MILLI_FIELD = dict(MILLI_COLUMNS)
_MILLI_LIMIT = 2**31 - 1
#: Up to this many values a message's varints are written in plain Python: quicker than
#: numpy's fixed cost per call for a small fleet.
_FEW = 256
"""sint32's range: a milli-unit beyond it (or not finite) is written as 0."""


# ----------------------------------------------------------------------------- the wire
def _varint(value: int) -> bytes:
    """An unsigned base-128 varint."""
    out = bytearray()
    while value >= 0x80:
        out.append((value & 0x7F) | 0x80)
        value >>= 7
    out.append(value)
    return bytes(out)


def _key(number: int, wire_type: int) -> bytes:
    """A field's tag."""
    return _varint(number << 3 | wire_type)


def _bytes_field(number: int, data: bytes) -> bytes:
    """A length-delimited field: bytes, a string, a packed array or a nested message."""
    return _key(number, 2) + _varint(len(data)) + data


def _int_field(number: int, value: int) -> bytes:
    """A varint field (left out when 0, as proto3 does)."""
    return _key(number, 0) + _varint(value) if value else b""


@functools.lru_cache(maxsize=4096)
def _string_field(number: int, value: str) -> bytes:
    """One string of a repeated field, encoded once: ids and modes repeat every tick."""
    return _bytes_field(number, value.encode())


@functools.lru_cache(maxsize=64)
def _strings_cached(number: int, values: tuple[str, ...]) -> bytes:
    """A whole repeated string field, encoded once per distinct list (the robots' ids)."""
    return b"".join(_string_field(number, v) for v in values)


def _strings(number: int, values: Sequence[str]) -> bytes:
    """A repeated string field."""
    return b"".join(_string_field(number, str(v)) for v in values)


def _zigzag_varints(values: np.ndarray) -> bytes:
    """Packed sint32 or sint64 values: zig-zag, then base-128 varints, vectorised."""
    return _varint_bytes(np.asarray(values, dtype=np.int64))[0].tobytes()


def _varint_bytes(values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The zig-zag varint bytes of int64 values, one after another, and each one's length."""
    z = ((values << 1) ^ (values >> 63)).astype(np.uint64)
    if not len(z) or int(z.max()) < 0x80:
        return z.astype(np.uint8), np.ones(len(z), dtype=np.int64)
    width = 1 + int(z.max()).bit_length() // 7
    groups = np.stack([(z >> np.uint64(7 * k)) & np.uint64(0x7F) for k in range(width)], axis=1)
    length = np.ones(len(z), dtype=np.int64)
    for k in range(1, width):
        length += z >= np.uint64(1 << (7 * k))
    more = np.arange(width)[None, :] < (length[:, None] - 1)
    out = (groups | (more.astype(np.uint64) << np.uint64(7))).astype(np.uint8)
    return out[np.arange(width)[None, :] < length[:, None]], length


def _packed_fields(fields: Sequence[tuple[int, np.ndarray]]) -> list[bytes]:
    """Packed zig-zag varint fields of int64 columns, all encoded in one vectorised pass
    (a small fleet's columns are a few values each, where numpy's cost is per call)."""
    if not fields:
        return []
    if sum(len(c) for _, c in fields) <= _FEW:
        return [
            _bytes_field(n, b"".join(_varint((v << 1) ^ (v >> 63)) for v in c.tolist()))
            for n, c in fields
        ]
    data, lengths = _varint_bytes(np.concatenate([column for _, column in fields]))
    ends = np.concatenate([[0], np.cumsum(lengths)])[np.cumsum([0, *(len(c) for _, c in fields)])]
    raw = data.tobytes()
    return [
        _bytes_field(number, raw[a:b])
        for (number, _), a, b in zip(fields, ends[:-1].tolist(), ends[1:].tolist(), strict=True)
    ]


def _read_varint(data: bytes, pos: int) -> tuple[int, int]:
    """A varint at ``pos`` and the position after it."""
    value, shift = 0, 0
    while True:
        byte = data[pos]
        pos += 1
        value |= (byte & 0x7F) << shift
        if byte < 0x80:
            return value, pos
        shift += 7
        if shift > 63:
            raise ValueError("varint too long")


def _unzigzag(data: bytes) -> np.ndarray:
    """Packed zig-zag varints as int64."""
    raw = np.frombuffer(data, dtype=np.uint8)
    if not len(raw):
        return np.zeros(0, dtype=np.int64)
    if raw.max() < 0x80:
        z = raw.astype(np.int64)
    else:
        ends = np.flatnonzero(raw < 0x80)
        starts = np.concatenate([[0], ends[:-1] + 1])
        index = np.arange(len(raw)) - np.repeat(starts, ends - starts + 1)
        parts = (raw & 0x7F).astype(np.int64) << (7 * index)
        z = np.add.reduceat(parts, starts)
    return (z >> 1) ^ -(z & 1)


# ----------------------------------------------------------------------------- the message
def _whole_mm(values: np.ndarray) -> np.ndarray:
    """Whole millimetres as int64, as :func:`planners.episode_metrics.sampled` rounds them
    (half to even); inf, -inf and NaN as their markers."""
    v = np.asarray(values, dtype=float)
    with np.errstate(invalid="ignore", over="ignore"):
        mm = np.where(np.isfinite(v), np.rint(v * _MM), 0.0).astype(np.int64)
    mm[np.isposinf(v)] = _MM_INF
    mm[np.isneginf(v)] = _MM_NEG_INF
    mm[np.isnan(v)] = _MM_NAN
    return mm


def _from_mm(mm: np.ndarray) -> np.ndarray:
    """Metres (m/s) from whole millimetres and their markers."""
    out = mm / _MM
    out[mm == _MM_INF] = np.inf
    out[mm == _MM_NEG_INF] = -np.inf
    out[mm == _MM_NAN] = np.nan
    return out


def _milli(values: np.ndarray) -> np.ndarray:
    """Whole milli-units as int64; a value beyond sint32 or not finite becomes 0."""
    with np.errstate(invalid="ignore", over="ignore"):
        scaled = np.rint(values * 1000.0)
        ok = np.isfinite(scaled) & (np.abs(scaled) <= _MILLI_LIMIT)
    return np.where(ok, scaled, 0.0).astype(np.int64)


@dataclass(frozen=True, eq=False)
class FleetState:
    """One /aisle/state message, built by :func:`runner.log.messages.fleet_state`.

    ``doubles`` holds the metric columns (written as whole millimetres) and the movers' poses,
    ``millis`` the view-only ones (float64, encoded as whole milli-units); each per-robot
    column has one value per robot, in ``robots`` order.
    """

    t_ns: int
    robots: tuple[str, ...]
    mode: tuple[str, ...]
    obstacles: tuple[str, ...]
    doubles: dict[str, np.ndarray]
    millis: dict[str, np.ndarray]

    def encode(self) -> bytes:
        """The protobuf bytes; the same state always gives the same bytes."""
        sec, nsec = divmod(int(self.t_ns), 1_000_000_000)
        parts = [
            _bytes_field(_TIMESTAMP, _int_field(1, sec) + _int_field(2, nsec)),
            _strings_cached(_ROBOTS, self.robots),
            _strings(_MODE, self.mode),
            _strings(_OBSTACLES, self.obstacles),
        ]
        mms = [(n, self.doubles[name]) for name, n in _MMS.items() if len(self.doubles[name])]
        millis = [(n, self.millis[name]) for name, n in _MILLIS.items() if len(self.millis[name])]
        ints = []
        if mms:
            whole = _whole_mm(np.concatenate([c for _, c in mms]))
            cuts = np.cumsum([len(c) for _, c in mms])[:-1]
            ints += [(n, part) for (n, _), part in zip(mms, np.split(whole, cuts), strict=True)]
        parts.extend(_packed_fields(ints))
        for name, number in _DOUBLES.items():
            column = self.doubles[name]
            if len(column):
                parts.append(_bytes_field(number, column.astype("<f8").tobytes()))
        ints = []
        if millis:
            scaled = _milli(np.concatenate([c for _, c in millis]))
            cuts = np.cumsum([len(c) for _, c in millis])[:-1]
            ints = [(n, p) for (n, _), p in zip(millis, np.split(scaled, cuts), strict=True)]
        parts.extend(_packed_fields(ints))
        return b"".join(parts)


def decode_fleet_state(data: bytes) -> dict[str, object]:
    """A /aisle/state message's fields by builder name: float64 arrays (the view-only ones
    back in their units), lists of strings, and the timestamp as sec and nsec. Every packed
    integer column is unpacked in one numpy pass, as a state is read for every tick."""
    out: dict[str, object] = {"robots": [], "mode": [], "obstacles": []}
    stamp = {"sec": 0, "nsec": 0}
    packed: list[tuple[str, bool, bytes]] = []  # (name, whole mm?, body)
    pos, end = 0, len(data)
    while pos < end:
        key = data[pos]
        if key < 0x80:
            pos += 1
        else:
            key, pos = _read_varint(data, pos)
        number, wire = key >> 3, key & 7
        if wire == 0:
            _, pos = _read_varint(data, pos)
            continue
        if wire != 2:
            raise ValueError(f"unexpected wire type {wire} in field {number}")
        size = data[pos] if pos < end else 0x80
        if size < 0x80:
            pos += 1
        else:
            size, pos = _read_varint(data, pos)
        body = data[pos : pos + size]
        if len(body) != size:
            raise ValueError("message cut short")
        pos += size
        name = _STRING_NAMES.get(number)
        if name is not None:
            out[name].append(body.decode())  # type: ignore[union-attr]
        elif number in _MM_NAMES:
            packed.append((_MM_NAMES[number], True, body))
        elif number in _MILLI_NAMES:
            packed.append((_MILLI_NAMES[number], False, body))
        elif number in _DOUBLE_NAMES:
            out[_DOUBLE_NAMES[number]] = np.frombuffer(body, dtype="<f8").astype(float)
        elif number == _TIMESTAMP:
            p = 0
            while p < len(body):
                k, p = _read_varint(body, p)
                v, p = _read_varint(body, p)
                stamp["sec" if k >> 3 == 1 else "nsec"] = v
    if packed:
        values = _unzigzag(b"".join(body for _, _, body in packed))
        counts = [sum(1 for byte in body if byte < 0x80) for _, _, body in packed]
        for (name, mm, _), column in zip(packed, np.split(values, np.cumsum(counts)[:-1]),
                                         strict=True):  # fmt: skip
            out[name] = _from_mm(column) if mm else column / 1000.0
    out["timestamp"] = stamp
    empty = np.zeros(0)
    for name in (*_MMS, *_DOUBLES, *_MILLIS):
        out.setdefault(name, empty)
    return out


_STRING_NAMES = {_ROBOTS: "robots", _MODE: "mode", _OBSTACLES: "obstacles"}
_MM_NAMES = {n: name for name, n in _MMS.items()}
_MILLI_NAMES = {n: name for name, n in _MILLIS.items()}
_DOUBLE_NAMES = {n: name for name, n in _DOUBLES.items()}


# ----------------------------------------------------------------------------- the schema
_DOUBLE, _STRING, _MESSAGE, _SINT32, _SINT64, _INT64, _INT32 = 1, 9, 11, 17, 18, 3, 5
_OPTIONAL, _REPEATED = 1, 3


def _field(name: str, number: int, kind: int, label: int = _OPTIONAL, type_name: str = "") -> bytes:
    """A FieldDescriptorProto (name 1, number 3, label 4, type 5, type_name 6, json_name 10)."""
    body = _bytes_field(1, name.encode()) + _int_field(3, number) + _int_field(4, label)
    body += _int_field(5, kind)
    if type_name:
        body += _bytes_field(6, type_name.encode())
    return body


def _message_type(name: str, fields: Sequence[bytes]) -> bytes:
    """A DescriptorProto: its name (1) and fields (2)."""
    return _bytes_field(1, name.encode()) + b"".join(_bytes_field(2, f) for f in fields)


def _file(name: str, package: str, messages: Sequence[bytes], deps: Sequence[str] = ()) -> bytes:
    """A proto3 FileDescriptorProto: name 1, package 2, dependency 3, message_type 4, syntax 12."""
    body = _bytes_field(1, name.encode()) + _bytes_field(2, package.encode())
    body += b"".join(_bytes_field(3, d.encode()) for d in deps)
    body += b"".join(_bytes_field(4, m) for m in messages)
    return body + _bytes_field(12, b"proto3")


def fleet_state_schema() -> bytes:
    """The FileDescriptorSet of aisle.FleetState (with google.protobuf.Timestamp), the schema
    data of an MCAP protobuf channel."""
    timestamp = _file(
        "google/protobuf/timestamp.proto",
        "google.protobuf",
        [_message_type("Timestamp", [_field("seconds", 1, _INT64), _field("nanos", 2, _INT32)])],
    )
    fields = [
        _field("timestamp", _TIMESTAMP, _MESSAGE, type_name=".google.protobuf.Timestamp"),
        _field("robots", _ROBOTS, _STRING, _REPEATED),
        _field("mode", _MODE, _STRING, _REPEATED),
        _field("obstacles", _OBSTACLES, _STRING, _REPEATED),
    ]
    fields += [_field(_EXACT_FIELD[name], n, _SINT64, _REPEATED) for name, n in _MMS.items()]
    fields += [_field(name, n, _DOUBLE, _REPEATED) for name, n in _DOUBLES.items()]
    fields += [_field(_MILLI_FIELD[name], n, _SINT32, _REPEATED) for name, n in _MILLIS.items()]
    state = _file(
        "aisle/fleet_state.proto",
        "aisle",
        [_message_type("FleetState", fields)],
        ["google/protobuf/timestamp.proto"],
    )
    return _bytes_field(1, timestamp) + _bytes_field(1, state)
